"""The stiffness mappings of [G] Table II on arrays: one home per formula.

With ``J`` the task Jacobian (m×n), ``F`` the tip wrench ``[f; m]`` in the frame of ``J`` and
``K_g[:, k] = (∂J/∂ξ^k)ᵀ F`` ([G] (32)), every forward mapping is a congruence of a joint
matrix ``A``:

- CT, the conventional transformation (refs. [17], [18] of [G]: J. K. Salisbury, "Active
  stiffness control of a manipulator in Cartesian coordinates", 1980; C. Gosselin, "Stiffness
  mapping for parallel manipulators", 1990; see :mod:`stiffness_pin.mappings`): ``A = K_θ``;
- CCT [G] (32): ``A = K_θ − K_g``;  symmetric [G] (51): ``A = K_θ + S``;
- ``K_C = J⁻ᵀ A J⁻¹`` for square ``J`` (two solves with ``Jᵀ``, never an explicit inverse);
- the compliance form ``C = J A⁻¹ Jᵀ``, ``K_C = C⁻¹`` when ``n > m``; for ``n < m`` only ``C``
  exists (no finite stiffness in every direction);
- ECT [G] (57) in its virtual-work form [G] (58): ``K_C = K_CCT − c Fᵀ``.

The inverse mappings (:func:`joint_stiffness_from`) undo them. Every function takes one matrix or a
stack ``(B, …)``; the single-configuration API (:mod:`stiffness_pin.mappings`), the batch
(:mod:`stiffness_pin.batch`), the workspace maps, the closed paths, identification and the studies
all call these. Each inverted matrix is screened (:mod:`stiffness_pin.screening`) and a failing
row is handled by ``singular``: ``"raise"`` a :class:`SingularConfigurationError`, ``"pinv"``
Moore–Penrose pseudo-inverses (singular values below ``1/max_condition`` of the largest dropped),
``"mask"`` NaN; ``bad`` flags the rows that were not regular.
"""

from __future__ import annotations

import os
from typing import NamedTuple

import numpy as np

from .options import MAPPINGS, Mapping  # noqa: F401 (re-exported)
from .options import Singular as SingularPolicy
from .screening import kappa1, screened_solve, singular_error, solve_rows

WHAT_J = "the Jacobian"
WHAT_A = "K_θ − K_g (compliance form)"
WHAT_C = "the Cartesian compliance J A⁻¹ Jᵀ"
WHAT_K = "the Cartesian stiffness K_C"


class Congruence(NamedTuple):
    """``K`` (B, m, m) or ``None`` (``n < m``), the compliance ``C`` when it is a by-product of the
    compliance form (else ``None``) and ``bad`` (B,), the rows that needed ``singular``."""

    K: np.ndarray | None
    C: np.ndarray | None
    bad: np.ndarray


def geometric_stiffness_from(dJ: np.ndarray, F: np.ndarray) -> np.ndarray:
    """[G] (32): ``K_g[j, k] = Σ_r ∂J_rj/∂ξ^k F_r`` from ``dJ`` (…, m, n, n) and ``F`` (…, m)."""
    if dJ.ndim == 3 and F.ndim == 1:  # one matrix: a vector–matrix product over (j, k), on a
        m, n = dJ.shape[:2]           # view of dJ in its own memory order (einsum costs 3 µs)
        order = "F" if dJ.flags.f_contiguous else "C"
        return (F @ dJ.reshape(m, n * n, order=order)).reshape(n, n, order=order)
    return np.einsum("...r,...rjk->...jk", F, dJ)


def joint_matrix(mapping: str, k_theta: np.ndarray, k_g: np.ndarray | None = None,
                 S: np.ndarray | None = None, *,
                 gravity_stiffness: np.ndarray | None = None) -> np.ndarray:
    """The joint matrix ``A`` of ``K_C = J⁻ᵀ A J⁻¹``: ``K_θ`` (CT), ``K_θ − K_g`` (CCT [G] (32)
    and ECT [G] (57)), ``K_θ + S`` (symmetric [G] (51)); broadcasts over stacks.

    ``gravity_stiffness`` ``∂g/∂q`` (the link weights, :func:`~stiffness_pin.kinematics.
    gravity_stiffness`) enters the load mappings: ``A = K_θ − K_g + ∂g/∂q``, the tangent of the
    equilibrium ``K_θ (θ − θ0) + g(θ) = Jᵀ F`` (differentiated: ``Jᵀ dF = (K_θ − K_g + ∂g/∂q)
    dθ``; [G] (147) on rigid links). It is ignored by CT and [G] (51), which carry no load term.
    """
    if mapping == "ct" or (k_g is None and gravity_stiffness is None and mapping != "symmetric"):
        return k_theta
    if mapping == "symmetric":
        return k_theta + S
    A = k_theta if k_g is None else k_theta - k_g
    return A if gravity_stiffness is None else A + gravity_stiffness


def ect_stiffness(K: np.ndarray, c: np.ndarray, F: np.ndarray) -> np.ndarray:
    """ECT in the virtual-work form [G] (58): ``K_C = K_CCT − c Fᵀ`` (stacks: ``F`` (B, m))."""
    return K - c[:, None] * F[..., None, :]


def _any(flags: np.ndarray) -> bool:
    """``flags.any()``, a tenth of its cost on a stack of one (the single-configuration API)."""
    return bool(flags[0]) if flags.shape[0] == 1 else bool(flags.any())


def _row(row_offset: int | None, i: int) -> int | None:
    return None if row_offset is None else row_offset + i


def _pinv(M: np.ndarray, max_condition: float) -> np.ndarray:
    return np.linalg.pinv(M, rcond=1.0 / max_condition)


def invert_screened(M: np.ndarray, *, what: str, max_condition: float,
                    singular: SingularPolicy, hint: str = "",
                    row_offset: int | None = 0) -> tuple[np.ndarray, np.ndarray]:
    """``M⁻¹`` of each matrix of a stack (B, m, m), screened; returns ``(M⁻¹, bad)``.

    Errors name row ``row_offset + i`` of the batch (no row for ``row_offset=None``: one matrix).
    """
    X, bad = screened_solve(M, None, max_condition)
    if _any(bad):
        i = int(np.argmax(bad))
        if singular == "raise":
            raise singular_error(what, M[i], max_condition, row=_row(row_offset, i), hint=hint)
        X[bad] = _pinv(M[bad], max_condition) if singular == "pinv" else np.nan
    return X, bad


def compliance_from(J: np.ndarray, A: np.ndarray, *, max_condition: float,
                    singular: SingularPolicy = "raise", certified: np.ndarray | None = None,
                    hint: str = "",
                    row_offset: int | None = 0) -> tuple[np.ndarray, np.ndarray]:
    """``C = J A⁻¹ Jᵀ`` for stacks ``J`` (B, m, n), ``A`` (B, n, n): the Cartesian compliance, as
    conditioned as ``A`` (inverting ``K_C = J⁻ᵀ A J⁻¹`` instead would square ``κ(J)``).

    ``A`` is screened except on the rows ``certified`` already known to pass. Returns ``(C, bad)``.
    """
    JT = np.swapaxes(J, -1, -2)
    if certified is None:  # one LU gives A⁻¹ Jᵀ and the A⁻¹ of the screening
        X, bad = screened_solve(A, JT, max_condition)
    else:
        X = solve_rows(A, JT)
        bad = np.zeros(J.shape[0], dtype=bool)
        if not certified.all():  # (an empty stack still costs a solve's overhead)
            with np.errstate(invalid="ignore"):
                bad[~certified] = ~(kappa1(A[~certified]) <= max_condition)
    C = J @ X
    if _any(bad):
        i = int(np.argmax(bad))
        if singular == "raise":
            raise singular_error(WHAT_A, A[i], max_condition, row=_row(row_offset, i), hint=hint)
        C[bad] = (J[bad] @ _pinv(A[bad], max_condition) @ JT[bad] if singular == "pinv"
                  else np.nan)
    return C, bad


def _square(J: np.ndarray, A: np.ndarray, max_condition: float, singular: SingularPolicy,
            hint: str, row_offset: int | None) -> Congruence:
    """``K_C = J⁻ᵀ A J⁻¹``: ``X = J⁻ᵀ A`` (``Jᵀ`` screened), then ``K_Cᵀ = J⁻ᵀ Xᵀ``."""
    JT = np.swapaxes(J, -1, -2)
    X, bad = screened_solve(JT, A, max_condition)
    if _any(bad) and singular == "raise":
        i = int(np.argmax(bad))
        raise singular_error(WHAT_J, JT[i], max_condition, row=_row(row_offset, i), hint=hint)
    if not _any(bad):
        return Congruence(np.swapaxes(solve_rows(JT, np.swapaxes(X, -1, -2)), -1, -2), None, bad)
    ok = ~bad
    K = np.empty(J.shape[:1] + J.shape[-2:-1] * 2)
    K[ok] = np.swapaxes(np.linalg.solve(JT[ok], np.swapaxes(X[ok], -1, -2)), -1, -2)
    if singular == "pinv":
        Jp = _pinv(J[bad], max_condition)
        K[bad] = np.swapaxes(Jp, -1, -2) @ A[bad] @ Jp
    else:
        K[bad] = np.nan
    return Congruence(K, None, bad)


def congruence_stiffness(J: np.ndarray, A: np.ndarray, *, max_condition: float,
                         singular: SingularPolicy = "raise", certified: np.ndarray | None = None,
                         hint: str = "", row_offset: int | None = 0) -> Congruence:
    """``K_C`` of the joint matrix ``A`` (see :func:`joint_matrix`) for stacks ``J`` (B, m, n).

    Square ``J``: ``K_C = J⁻ᵀ A J⁻¹`` with ``J`` screened. Otherwise the compliance form:
    ``C = J A⁻¹ Jᵀ`` (``A`` screened, except rows ``certified``), then ``K_C = C⁻¹`` (``C``
    screened) for ``n > m``, and ``K = None`` for ``n < m``. With ``singular="raise"`` the error
    names the first row that fails either screening.

    Stacks of at least :data:`KERNEL_MIN_ROWS` rows with ``m ≤ n`` run the compiled kernel of
    :mod:`stiffness_pin.kernels` when numba is installed (same formulas and screening; the rows
    that fail it are redone here, which owns the ``singular`` policies and the messages).
    """
    B, m, n = J.shape
    if A.shape != (B, n, n):
        A = np.broadcast_to(A, (B, n, n))
    kernels = _kernels() if m <= n and B >= KERNEL_MIN_ROWS else None
    if kernels is not None:
        K, C, bad = kernels.congruence_rows(J, A, certified, max_condition)
        if _any(bad):
            _redo_rows(J, A, K, C, bad, max_condition=max_condition, singular=singular,
                       hint=hint, row_offset=row_offset)
        return Congruence(K, C, bad)
    return congruence_numpy(J, A, max_condition=max_condition, singular=singular,
                             certified=certified, hint=hint, row_offset=row_offset)


#: stacks from this many rows take the compiled kernel (when numba is there)
KERNEL_MIN_ROWS = 16
#: ``STIFFNESS_PIN_NUMBA=0`` (or ``False`` here) forces the numpy path; CI runs both
USE_KERNEL = os.environ.get("STIFFNESS_PIN_NUMBA", "1") != "0"


def _kernels():
    """:mod:`stiffness_pin.kernels`, or ``None`` (numba missing, or the numpy path forced);
    imported on first use, for start-up time (numba takes 0.4 s to import)."""
    global USE_KERNEL
    if not USE_KERNEL:
        return None
    try:
        from . import kernels
    except ImportError:  # numba is optional
        USE_KERNEL = False
        return None
    return kernels


def _redo_rows(J, A, K, C, bad, *, max_condition, singular, hint, row_offset) -> None:
    """Recompute the rows ``bad`` of a kernel's result with the numpy path, in place: the
    ``singular`` policy, and with ``"raise"`` the error naming the first failing row."""
    idx = np.flatnonzero(bad)
    sub = congruence_numpy(J[idx], A[idx], max_condition=max_condition,
                            singular="mask" if singular == "raise" else singular, hint=hint,
                            row_offset=None)
    if singular == "raise" and _any(sub.bad):
        i = int(idx[np.argmax(sub.bad)])
        congruence_numpy(J[i:i + 1], A[i:i + 1], max_condition=max_condition, singular="raise",
                          hint=hint, row_offset=_row(row_offset, i))
    K[idx] = sub.K
    if C is not None:
        C[idx] = sub.C
    bad[idx] = sub.bad


def congruence_numpy(J: np.ndarray, A: np.ndarray, *, max_condition: float,
                     singular: SingularPolicy = "raise", certified: np.ndarray | None = None,
                     hint: str = "", row_offset: int | None = 0) -> Congruence:
    """:func:`congruence_stiffness` with numpy (and LAPACK for a stack of one): the path the
    optional numba kernel is tested equal to."""
    B, m, n = J.shape
    if m == n:
        return _square(J, A, max_condition, singular, hint, row_offset)
    inner = "mask" if singular == "raise" else singular
    C, bad_A = compliance_from(J, A, max_condition=max_condition, singular=inner,
                               certified=certified)
    if n < m:
        if _any(bad_A) and singular == "raise":
            i = int(np.argmax(bad_A))
            raise singular_error(WHAT_A, A[i], max_condition, row=_row(row_offset, i), hint=hint)
        return Congruence(None, C, bad_A)
    K, bad_C = invert_screened(np.where(bad_A[:, None, None], np.eye(m), C) if _any(bad_A)
                               else C, what=WHAT_C,
                               max_condition=max_condition, singular=inner)
    bad = bad_A | bad_C
    if _any(bad):
        i = int(np.argmax(bad))
        if singular == "raise":
            what, M = (WHAT_A, A[i]) if bad_A[i] else (WHAT_C, C[i])
            raise singular_error(what, M, max_condition, row=_row(row_offset, i), hint=hint)
        if singular == "pinv":
            K[bad] = _pinv(C[bad], max_condition)
        else:
            K[bad] = C[bad] = np.nan
    return Congruence(K, C, bad)


def joint_stiffness_from(J: np.ndarray, k_cart: np.ndarray, k_g: np.ndarray | None = None,
                         mapping: str = "cct", *, c: np.ndarray | None = None,
                         F: np.ndarray | None = None, S: np.ndarray | None = None) -> np.ndarray:
    """The inverse mappings: the joint stiffness whose Cartesian image is ``k_cart``.

    CT ``K_θ = Jᵀ K_C J``; CCT ``Jᵀ K_C J + K_g`` (inverse of [G] (32));
    ECT ``Jᵀ (K_C + c Fᵀ) J + K_g`` (inverse of [G] (58)); symmetric ``Jᵀ K_C J − S`` (inverse
    of [G] (51)).
    """
    JT = np.swapaxes(J, -1, -2)
    if mapping == "ect":
        k_cart = k_cart + c[:, None] * F[..., None, :]
    out = JT @ k_cart @ J
    if mapping == "symmetric":
        return out - S
    if mapping in ("cct", "ect") and k_g is not None:
        return out + k_g
    return out
