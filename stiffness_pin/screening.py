"""Screened linear solves: every matrix the mappings invert is checked for conditioning first.

A matrix ``M`` is accepted when its 1-norm condition number ``κ₁ = ‖M‖₁ ‖M⁻¹‖₁`` is at most
``max_condition``; ``M⁻¹`` comes from the same LU factorisation as the solve itself (the identity
is appended to the right-hand side), so the screening costs one wider solve. ``κ₁`` is within a
factor ``n`` of the 2-norm condition number; the errors report the exact 2-norm value
(:func:`condition_number`). Everything works on one matrix ``(n, n)`` or on a stack
``(B, n, n)``, one home for the single-configuration and the batched mappings.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg.lapack import dgesv, dlange

from .errors import SingularConfigurationError

# A stack of one matrix (the single-configuration API) takes LAPACK's dgesv and dlange directly:
# numpy's batched solve costs about 6 µs per call on 6×6–7×7 matrices, its reductions 2 µs,
# dgesv 1.3 µs and dlange 0.6 µs (measured, see the README's performance section). Same
# factorisation (LU with partial pivoting), same exact κ₁, same NaN/bad conventions.


def norm1(M: np.ndarray) -> np.ndarray:
    """The matrix 1-norm (largest absolute column sum) of each matrix of a stack."""
    if M.ndim == 2:  # one matrix: LAPACK's dlange, which propagates NaN as the sum does
        return dlange("1", M)
    return np.abs(M).sum(axis=-2).max(axis=-1)


_IDENTITY: dict[int, np.ndarray] = {}


def identity(n: int) -> np.ndarray:
    """A read-only ``n×n`` identity (a constant, built once per size)."""
    eye = _IDENTITY.get(n)
    if eye is None:
        eye = np.eye(n)
        eye.flags.writeable = False
        _IDENTITY[n] = eye
    return eye


def _solve_one(M: np.ndarray, B: np.ndarray, overwrite: bool = False) -> np.ndarray:
    """``solve(M, B)`` for one matrix by dgesv (which copies ``M``, and ``B`` unless
    ``overwrite``): NaN when exactly singular."""
    _, _, X, info = dgesv(M, B, overwrite_b=overwrite)
    if info != 0:
        return np.full(B.shape, np.nan)
    return X


def solve_rows(M: np.ndarray, B: np.ndarray) -> np.ndarray:
    """Batched ``solve(M, B)``; matrices of the stack that are exactly singular give NaN."""
    if M.ndim == 3 and M.shape[0] == 1 and (B.ndim == 2 or B.ndim == 3 and B.shape[0] == 1):
        return _solve_one(M[0], B.reshape(B.shape[-2:]))[None]
    try:
        return np.linalg.solve(M, B)
    except np.linalg.LinAlgError:  # numpy refuses the whole stack: redo matrix by matrix
        if M.ndim == 2:
            return np.full(B.shape, np.nan)
        Bs = np.broadcast_to(B, M.shape[:1] + B.shape[-2:])
        out = np.full(Bs.shape, np.nan)
        for i in range(M.shape[0]):
            try:
                out[i] = np.linalg.solve(M[i], Bs[i])
            except np.linalg.LinAlgError:
                pass
        return out


def screened_solve(M: np.ndarray, B: np.ndarray,
                   max_condition: float) -> tuple[np.ndarray, np.ndarray]:
    """``X = M⁻¹ B`` for a stack ``M`` (S, n, n), ``B`` (S, n, k), and the rows that fail.

    Returns ``(X, bad)``: ``bad[i]`` is true where ``κ₁(M[i]) > max_condition`` or ``M[i]`` is
    exactly singular (then ``X[i]`` is NaN or unreliable). ``B=None`` asks for ``X = M⁻¹``.
    """
    if M.ndim == 3 and M.shape[0] == 1:
        X, bad = _screened_solve_one(M[0], None if B is None else B.reshape(B.shape[-2:]),
                                     max_condition)
        return X[None], np.array([bad])
    if B is None:
        Y = solve_rows(M, np.broadcast_to(identity(M.shape[-1]), M.shape))
        with np.errstate(invalid="ignore"):
            return Y, ~(norm1(M) * norm1(Y) <= max_condition)
    n, k = M.shape[-1], B.shape[-1]
    rhs = np.empty(M.shape[:-2] + (n, k + n))
    rhs[..., :k] = B
    rhs[..., k:] = np.eye(n)
    Y = solve_rows(M, rhs)
    with np.errstate(invalid="ignore"):
        bad = ~(norm1(M) * norm1(Y[..., k:]) <= max_condition)
    return Y[..., :k], bad


def _screened_solve_one(M: np.ndarray, B: np.ndarray | None,
                        max_condition: float) -> tuple[np.ndarray, bool]:
    """:func:`screened_solve` on one matrix: one dgesv with ``[B | I]`` (or ``I``)."""
    n = M.shape[0]
    if B is None:
        k, rhs = 0, identity(n)
    else:
        k = B.shape[1]
        rhs = np.empty((n, k + n), order="F")
        rhs[:, :k] = B
        rhs[:, k:] = identity(n)
    Y = _solve_one(M, rhs, overwrite=k > 0)  # our own F-ordered rhs: no copy
    inverse = Y[:, k:] if k else Y
    bad = not (dlange("1", M) * dlange("1", inverse) <= max_condition)
    return (Y[:, :k] if k else Y), bad


def kappa1(M: np.ndarray) -> np.ndarray:
    """Exact ``κ₁ = ‖M‖₁ ‖M⁻¹‖₁`` of each matrix of a stack (NaN where exactly singular)."""
    return norm1(M) * norm1(solve_rows(M, np.eye(M.shape[-1])))


def certified_perturbation(K_g: np.ndarray, k_theta_norm: float, k_theta_inv_norm: float,
                           max_condition: float) -> np.ndarray:
    """Rows where ``κ₁(K_θ − K_g) ≤ max_condition`` is certain without inverting the matrix.

    Neumann bound: ``A = K_θ (I − K_θ⁻¹ K_g)`` so, with ``t = ‖K_θ⁻¹‖₁ ‖K_g‖₁ < 1``,
    ``‖A⁻¹‖₁ ≤ ‖K_θ⁻¹‖₁ / (1 − t)`` and ``‖A‖₁ ≤ ‖K_θ‖₁ + ‖K_g‖₁``. The small margin covers
    the rounding of the bound itself.
    """
    g = norm1(K_g)
    t = k_theta_inv_norm * g
    with np.errstate(divide="ignore", invalid="ignore"):
        bound = (k_theta_norm + g) * k_theta_inv_norm / (1.0 - t)
    return (t < 1.0) & (bound * (1.0 + 1e-9) <= max_condition)


def condition_numbers(M: np.ndarray) -> np.ndarray:
    """2-norm condition numbers ``σ_max / σ_min`` of a stack of (m, n) matrices (inf: singular).

    Of a wide or square matrix from the eigenvalues ``σ²`` of ``M Mᵀ`` (half the cost of an
    SVD), whose relative error is about ``ε κ²``; rows with ``κ > 1e3`` are recomputed by SVD,
    so the result agrees with the SVD's ``σ_max / σ_min`` to about 1e-10 everywhere.
    """
    M = np.asarray(M, dtype=float)
    if M.shape[-2] > M.shape[-1]:
        M = np.swapaxes(M, -1, -2)
    lam = np.linalg.eigvalsh(M @ np.swapaxes(M, -1, -2))
    with np.errstate(divide="ignore", invalid="ignore"):
        c = np.sqrt(lam[..., -1] / lam[..., 0])
    redo = ~(c <= 1e3)
    if redo.any():
        sv = np.linalg.svd(M[redo], compute_uv=False)
        with np.errstate(divide="ignore", invalid="ignore"):
            c[redo] = np.where(sv[..., -1] > 0, sv[..., 0] / sv[..., -1], np.inf)
    return c


def condition_number(A: np.ndarray) -> float:
    """The exact 2-norm condition number ``σ_max / σ_min`` of one matrix (``inf`` when singular)."""
    s = np.linalg.svd(A, compute_uv=False)
    return float(s[0] / s[-1]) if s[-1] > 0 else float("inf")


def singular_error(what: str, M: np.ndarray, max_condition: float, *, row: int | None = None,
                   hint: str = "") -> SingularConfigurationError:
    """The error for an ill-conditioned ``M``: names ``what`` (and the row of a batch), carries the
    exact 2-norm condition number and the limit."""
    cond = condition_number(M)
    with np.errstate(all="ignore"):
        screened = float(kappa1(np.asarray(M, dtype=float)[None])[0]) if M.shape[-2] == \
            M.shape[-1] else cond
    if cond <= max_condition < screened:  # the screen's 1-norm measure is over the limit
        detail = (f"{what} is ill-conditioned: its 1-norm condition number {screened:.3g} (the "
                  f"screen's measure; 2-norm {cond:.3g}) exceeds max_condition="
                  f"{max_condition:.3g}{'; ' + hint if hint else ''}")
    elif cond <= max_condition:  # screened out for its scale, not its conditioning: say so
        scale = float(np.max(np.abs(M))) if np.size(M) else 0.0
        detail = (f"{what} is singular to working precision: its entries (largest magnitude "
                  f"{scale:.3g}) are too small or too large for the floating-point range, "
                  f"although its condition number {cond:.3g} is within max_condition="
                  f"{max_condition:.3g}{'; ' + hint if hint else ''}")
    else:
        detail = (f"{what} is singular or ill-conditioned (condition number {cond:.3g}, limit "
                  f"max_condition={max_condition:.3g}){'; ' + hint if hint else ''}")
    where = "" if row is None else f"row {row} of Q: "
    err = SingularConfigurationError(where + detail, cond, max_condition)
    err.row, err.detail = row, detail
    return err


def solve_screened(M: np.ndarray, B: np.ndarray, what: str, max_condition: float) -> np.ndarray:
    """``M⁻¹ B`` for one matrix (n, n) or a stack (S, n, n), raising
    :class:`SingularConfigurationError` naming ``what`` when a matrix fails the screening."""
    M = np.asarray(M, dtype=float)
    B = np.asarray(B, dtype=float)
    vector = B.ndim == M.ndim - 1
    rhs = B[..., None] if vector else B
    single = M.ndim == 2
    X, bad = screened_solve(M[None] if single else M, rhs[None] if single else rhs, max_condition)
    if bad.any():
        i = int(np.argmax(bad))
        raise singular_error(what, M if single else M[i], max_condition,
                             row=None if single else i)
    X = X[0] if single else X
    return X[..., 0] if vector else X
