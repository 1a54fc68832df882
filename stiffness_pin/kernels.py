"""Compiled kernels (numba) for the batched small-matrix algebra of :mod:`stiffness_pin.congruence`.

Optional: :func:`stiffness_pin.congruence.congruence_stiffness` uses them for stacks of at least
``KERNEL_MIN_ROWS`` rows when numba is installed, and the numpy path otherwise (or with the
environment variable ``STIFFNESS_PIN_NUMBA=0``). They compute the same formulas with the same
screening, row by row, in one compiled loop instead of numpy's batched ``solve`` (about 1.5 µs
of overhead per 6×6–7×7 matrix):

- square ``J`` (``m = n``): ``Jᵀ = P L U`` (partial pivoting), ``κ₁(Jᵀ) = ‖Jᵀ‖₁ ‖J⁻ᵀ‖₁``, then
  ``X = J⁻ᵀ A`` and ``K_C = (J⁻ᵀ Xᵀ)ᵀ = J⁻ᵀ A J⁻¹`` (two solves, never an explicit inverse in the
  product);
- compliance form (``n > m``, the CCT [G] (32) as ``C = J A⁻¹ Jᵀ``): ``A = P L U``,
  ``X = A⁻¹ Jᵀ``, ``κ₁(A)`` unless the row is certified, ``C = J X``, ``K_C = C⁻¹`` with
  ``κ₁(C) = ‖C‖₁ ‖K_C‖₁``.

A row that fails a screening (or is exactly singular) is only flagged: the caller recomputes it
with the numpy path, which owns the ``singular`` policies and the error messages. Tested equal
to the numpy path (tests/test_kernels.py). Compiled on first use and cached on disk.
"""

from __future__ import annotations

import numba
import numpy as np

_JIT = {"cache": True, "nogil": True}


@numba.njit(**_JIT)
def _lu(M, piv):
    """In-place LU with partial pivoting (``P M = L U``, unit ``L``); False when exactly
    singular (a zero pivot)."""
    n = M.shape[0]
    for k in range(n):
        p = k
        big = abs(M[k, k])
        for i in range(k + 1, n):
            v = abs(M[i, k])
            if v > big:
                big = v
                p = i
        piv[k] = p
        if big == 0.0:
            return False
        if p != k:
            for j in range(n):
                t = M[k, j]
                M[k, j] = M[p, j]
                M[p, j] = t
        inv = 1.0 / M[k, k]
        for i in range(k + 1, n):
            M[i, k] *= inv
            f = M[i, k]
            if f != 0.0:
                for j in range(k + 1, n):
                    M[i, j] -= f * M[k, j]
    return True


@numba.njit(**_JIT)
def _lu_solve(LU, piv, B):
    """``B ← M⁻¹ B`` in place from the factors of :func:`_lu`."""
    n, k = B.shape
    for i in range(n):
        p = piv[i]
        if p != i:
            for c in range(k):
                t = B[i, c]
                B[i, c] = B[p, c]
                B[p, c] = t
    for i in range(n):
        for r in range(i):
            f = LU[i, r]
            if f != 0.0:
                for c in range(k):
                    B[i, c] -= f * B[r, c]
    for i in range(n - 1, -1, -1):
        for r in range(i + 1, n):
            f = LU[i, r]
            if f != 0.0:
                for c in range(k):
                    B[i, c] -= f * B[r, c]
        d = LU[i, i]
        for c in range(k):
            B[i, c] /= d


@numba.njit(**_JIT)
def _norm1(M, transposed):
    """``‖M‖₁`` (largest absolute column sum), of ``Mᵀ`` when ``transposed``; NaN propagates."""
    rows, cols = M.shape
    best = 0.0
    for j in range(rows if transposed else cols):
        s = 0.0
        for i in range(cols if transposed else rows):
            s += abs(M[j, i] if transposed else M[i, j])
        if s != s:
            return np.nan
        if s > best:
            best = s
    return best


@numba.njit(**_JIT)
def _identity_into(M):
    M[:, :] = 0.0
    for i in range(M.shape[0]):
        M[i, i] = 1.0


@numba.njit(**_JIT)
def square_rows(J, A, max_condition, K, bad):  # pragma: no cover (compiled)
    """``K_C = J⁻ᵀ A J⁻¹`` per row of ``J`` (B, n, n), ``A`` (B, n, n); ``bad`` where ``Jᵀ``
    fails the screening."""
    B, n, _ = J.shape
    LU = np.empty((n, n))
    piv = np.empty(n, np.int64)
    inv = np.empty((n, n))
    X = np.empty((n, n))
    Y = np.empty((n, n))
    for b in range(B):
        for i in range(n):
            for j in range(n):
                LU[i, j] = J[b, j, i]
        if not _lu(LU, piv):
            bad[b] = True
            continue
        _identity_into(inv)
        _lu_solve(LU, piv, inv)
        if not (_norm1(J[b], True) * _norm1(inv, False) <= max_condition):
            bad[b] = True
            continue
        X[:, :] = A[b]
        _lu_solve(LU, piv, X)  # X = J⁻ᵀ A
        for i in range(n):
            for j in range(n):
                Y[i, j] = X[j, i]
        _lu_solve(LU, piv, Y)  # Y = J⁻ᵀ Xᵀ = K_Cᵀ
        for i in range(n):
            for j in range(n):
                K[b, i, j] = Y[j, i]
        bad[b] = False


@numba.njit(**_JIT)
def compliance_rows(J, A, certified, max_condition, K, C, bad):  # pragma: no cover (compiled)
    """``C = J A⁻¹ Jᵀ`` and ``K_C = C⁻¹`` per row of ``J`` (B, m, n), ``A`` (B, n, n), n > m;
    ``bad`` where ``A`` (unless ``certified``) or ``C`` fails the screening."""
    B, m, n = J.shape
    LU = np.empty((n, n))
    piv = np.empty(n, np.int64)
    X = np.empty((n, m))
    inv = np.empty((n, n))
    LUc = np.empty((m, m))
    pivc = np.empty(m, np.int64)
    Kr = np.empty((m, m))
    for b in range(B):
        LU[:, :] = A[b]
        if not _lu(LU, piv):
            bad[b] = True
            continue
        for i in range(n):
            for j in range(m):
                X[i, j] = J[b, j, i]
        _lu_solve(LU, piv, X)  # X = A⁻¹ Jᵀ
        if not certified[b]:
            _identity_into(inv)
            _lu_solve(LU, piv, inv)
            if not (_norm1(A[b], False) * _norm1(inv, False) <= max_condition):
                bad[b] = True
                continue
        for i in range(m):
            for j in range(m):
                s = 0.0
                for r in range(n):
                    s += J[b, i, r] * X[r, j]
                C[b, i, j] = s
                LUc[i, j] = s
        if not _lu(LUc, pivc):
            bad[b] = True
            continue
        _identity_into(Kr)
        _lu_solve(LUc, pivc, Kr)
        if not (_norm1(C[b], False) * _norm1(Kr, False) <= max_condition):
            bad[b] = True
            continue
        K[b] = Kr
        bad[b] = False


def congruence_rows(J: np.ndarray, A: np.ndarray, certified: np.ndarray | None,
                    max_condition: float):
    """``(K, C, bad)`` for stacks ``J`` (B, m, n), ``A`` (B, n, n) with ``m ≤ n``: ``C`` is
    ``None`` for square ``J``; the rows ``bad`` are left for the numpy path to fill."""
    J = np.ascontiguousarray(J, dtype=np.float64)
    A = np.ascontiguousarray(A, dtype=np.float64)
    B, m, n = J.shape
    K = np.empty((B, m, m))
    bad = np.zeros(B, dtype=np.bool_)
    if m == n:
        square_rows(J, A, float(max_condition), K, bad)
        return K, None, bad
    C = np.empty((B, m, m))
    cert = (np.zeros(B, dtype=np.bool_) if certified is None
            else np.ascontiguousarray(certified, dtype=np.bool_))
    compliance_rows(J, A, cert, float(max_condition), K, C, bad)
    return K, C, bad
