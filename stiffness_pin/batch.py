"""Batched Cartesian stiffness: the mappings of :mod:`stiffness_pin.mappings` on many rows of Q.

Pinocchio runs once per configuration (``computeJointKinematicHessians(q)``, which also fills the
joint Jacobians and placements, then ``getFrameJacobian`` and ``getFrameKinematicHessian``; or
``computeJointJacobians`` alone when ``K_g`` is not needed). All the linear algebra of Table II is
then done on stacks of matrices with numpy (batched ``matmul``, ``solve``, ``svd``), in chunks
that stay in cache:

- CT ``K = J⁻ᵀ K_θ J⁻¹``; CCT (32) ``K = J⁻ᵀ (K_θ − K_g) J⁻¹``; ECT (58) ``K = CCT − c Fᵀ``;
  symmetric (51) ``K = J⁻ᵀ (K_θ + S) J⁻¹``, with ``K_g[:, k] = (∂J/∂ξ^k)ᵀ F`` (32);
- square ``J``: two LU solves with ``Jᵀ``; ``n > m`` (e.g. the 7-dof Panda on se3): the compliance
  form ``C = J A⁻¹ Jᵀ``, ``K = C⁻¹`` with ``A`` the joint matrix above.

Singular rows. Every matrix that is inverted (``Jᵀ`` when square; ``A`` and ``C`` in the compliance
form) is screened with its exact 1-norm condition number ``κ₁ = ‖M‖₁ ‖M⁻¹‖₁`` (the quantity that
LAPACK's ``dgecon`` estimates in the single-configuration path; the estimate never exceeds
``κ₁``). A row with ``κ₁ > max_condition`` (or an exactly singular matrix) is handled by
``singular``: ``"raise"`` raises :class:`SingularConfigurationError` naming the first such row and
the exact 2-norm condition number of the offending matrix; ``"pinv"`` uses Moore–Penrose
pseudo-inverses on that row as :func:`~stiffness_pin.mappings.cartesian_stiffness` does;
``"mask"`` flags the row in ``singular`` and fills its ``K`` and ``compliance`` with NaN.

The compliance form's screening of ``A = K_θ − K_g`` needs no inverse in the usual case: the
Neumann bound ``‖A⁻¹‖₁ ≤ ‖K_θ⁻¹‖₁ / (1 − ‖K_θ⁻¹‖₁ ‖K_g‖₁)`` certifies most rows, and only the
others get the exact ``κ₁``; ``κ₁(C) = ‖C‖₁ ‖K‖₁`` comes free with ``K = C⁻¹``.

As in :class:`~stiffness_pin.mappings.StiffnessResult`, ``compliance`` (when not a by-product)
and ``condition_number`` (2-norm, of ``J``: a batched SVD, the costliest step) are computed on
first access.

Arms with fewer joints than task rows (``n < m``) have no finite Cartesian stiffness; where the
single-configuration API returns ``K=None`` with the compliance, the batch refuses them with
:class:`InvalidInputError` (choose a smaller ``space``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from numbers import Real
from typing import Literal

import numpy as np
import pinocchio as pin

from .errors import InvalidInputError, SingularConfigurationError
from .kinematics import REFERENCE_FRAMES, SPACE_DIM, Frame, Space, task_frame
from .mappings import MAPPINGS, MAX_CONDITION, Mapping, mapping_parameters
from .robot import Robot
from .validation import (
    as_float_array,
    as_stiffness_matrix,
    check_finite,
    check_option,
)

BatchSingular = Literal["raise", "pinv", "mask"]
SINGULAR_POLICIES = ("raise", "pinv", "mask")

#: rows per chunk of the linear algebra: small enough for the temporaries to stay in cache
CHUNK = 1024


@dataclass(frozen=True)
class BatchStiffnessResult:
    """Stacked outcome of :func:`cartesian_stiffness_batch` for ``N`` configurations.

    Row ``i`` of every array is what :func:`~stiffness_pin.mappings.cartesian_stiffness` gives
    for ``Q[i]``. ``singular[i]`` is true where the row needed pseudo-inverses (``"pinv"``) or was
    masked with NaN (``"mask"``); it is all false with ``"raise"``.
    """

    K: np.ndarray  # (N, m, m); NaN rows where masked
    J: np.ndarray  # (N, m, nv) task Jacobians
    k_g: np.ndarray  # (N, nv, nv) geometric stiffness (32)
    wrenches: np.ndarray  # (N, m)
    singular: np.ndarray  # (N,) bool
    mapping: str
    frame: str
    space: str
    k_theta: np.ndarray  # (nv, nv)
    policy: str = "raise"
    c: np.ndarray | None = None
    S: np.ndarray | None = None
    rcond: float = 1.0 / MAX_CONDITION
    _compliance: np.ndarray | None = field(default=None, repr=False)

    def __len__(self) -> int:
        return self.K.shape[0]

    @cached_property
    def compliance(self) -> np.ndarray:
        """``C = K⁻¹`` per row, (N, m, m): NaN where masked, the pseudo-inverse where ``pinv``."""
        if self._compliance is not None:
            return self._compliance
        K = self.K
        m = K.shape[-1]
        C = np.full_like(K, np.nan)
        regular = ~self.singular
        if regular.any():
            C[regular] = _solve_rows(K[regular], np.eye(m))
        if self.policy == "pinv" and self.singular.any():
            C[self.singular] = np.linalg.pinv(K[self.singular], rcond=self.rcond)
        return C

    @cached_property
    def condition_number(self) -> np.ndarray:
        """2-norm condition number of each task Jacobian (N,), by a batched SVD (inf: singular)."""
        return _condition_numbers(self.J)

    @cached_property
    def symmetric(self) -> np.ndarray:
        """``½ (K + Kᵀ)`` per row."""
        return 0.5 * (self.K + self.K.transpose(0, 2, 1))

    @cached_property
    def skew(self) -> np.ndarray:
        """``½ (K − Kᵀ)`` per row: for CCT on SE(3) fixed by the wrench, (44)–(47)."""
        return 0.5 * (self.K - self.K.transpose(0, 2, 1))

    @cached_property
    def translational_block(self) -> np.ndarray:
        """``K[:, :3, :3]`` on se3, all of ``K`` otherwise."""
        return self.K[:, :3, :3] if self.space == "se3" else self.K

    @cached_property
    def _principal(self) -> tuple[np.ndarray, np.ndarray]:
        B = self.translational_block
        w = np.full(B.shape[:2], np.nan)
        V = np.full(B.shape, np.nan)
        ok = np.isfinite(B).all(axis=(1, 2))
        if ok.any():
            Bo = B[ok]
            w[ok], V[ok] = np.linalg.eigh(0.5 * (Bo + Bo.transpose(0, 2, 1)))
        return w, V

    @property
    def principal_stiffnesses(self) -> np.ndarray:
        """(N, 3 or m): ascending eigenvalues of the symmetric part of the translational block."""
        return self._principal[0]

    @property
    def principal_directions(self) -> np.ndarray:
        """(N, k, k): unit eigenvectors as columns, matching :attr:`principal_stiffnesses`."""
        return self._principal[1]


# -- kinematics ---------------------------------------------------------------------------------

def _as_configurations(robot: Robot, Q) -> np.ndarray:
    arr = as_float_array("Q", Q)
    if arr.ndim != 2 or arr.shape[1] != robot.nq or arr.shape[0] == 0:
        raise InvalidInputError(
            f"Q must be an (N, nq={robot.nq}) array of configurations for {robot.name} with "
            f"N >= 1; got shape {arr.shape}")
    return np.ascontiguousarray(check_finite("Q", arr))


def _kinematics_into(robot: Robot, Q: np.ndarray, frame: str, J6: np.ndarray,
                     H: np.ndarray | None) -> None:
    """Fill ``J6`` (B, 6, nv) and, if given, ``H`` (B, 6, nv, nv) raw Hessian buffers."""
    model, data, tip = robot.model, robot.data, robot.tip_id
    rf = REFERENCE_FRAMES[frame]
    get_J = pin.getFrameJacobian
    b = Q.shape[0]
    nv = J6.shape[-1]
    # list comprehensions, then one concatenate into the buffer: cheaper than b item
    # assignments or np.stack
    if H is None:
        jacobians = pin.computeJointJacobians
        np.concatenate([(jacobians(model, data, q), get_J(model, data, tip, rf))[1] for q in Q],
                       out=J6[:b].reshape(b * 6, nv))
        return
    # computeJointKinematicHessians(q) runs computeJointJacobians itself; the frame getters
    # compose the frame placement from the joint's, so no updateFramePlacements is needed
    # (bit-identical to kinematics.compute_kinematics, tested).
    hessians = pin.computeJointKinematicHessians
    get_H = pin.getFrameKinematicHessian
    out = [(hessians(model, data, q), get_J(model, data, tip, rf), get_H(model, data, tip, rf))
           for q in Q]
    np.concatenate([o[1] for o in out], out=J6[:b].reshape(b * 6, nv))
    np.concatenate([o[2] for o in out], out=H[:b].reshape(b * 6, nv, nv))


def _hessian_tensors(H: np.ndarray) -> np.ndarray:
    """Raw (B, 6, nv, nv) getters' output -> ``dJ`` (B, 6, nv, nv), ``dJ[:, r, j, k] = ∂J_rj/∂ξ^k``.

    pin 4.1 hands out the column-major tensor's memory under a C-order header (see
    :func:`stiffness_pin.kinematics._hessian_tensor`): element (r, j, k) sits at flat index
    ``r + 6 j + 6 nv k``, i.e. at ``[k, j, r]`` of a C-order (nv, nv, 6) view.
    """
    B, _, nv, _ = H.shape
    return H.reshape(B, nv, nv, 6).transpose(0, 3, 2, 1)


def kinematics_batch(robot: Robot, Q, frame: Frame = "body",
                     hessian: bool = False) -> tuple[np.ndarray, np.ndarray | None]:
    """Jacobians (N, 6, nv) and, if asked, their derivatives (N, 6, nv, nv) at each row of ``Q``.

    Row by row the same arrays as :func:`stiffness_pin.kinematics.jacobian` and
    :func:`~stiffness_pin.kinematics.jacobian_derivative` (``dJ[i, :, j, k] = ∂J[:, j]/∂ξ^k``).
    """
    check_option("frame", frame, REFERENCE_FRAMES)
    Q = _as_configurations(robot, Q)
    N, nv = Q.shape[0], robot.nv
    J6 = np.empty((N, 6, nv))
    H = np.empty((N, 6, nv, nv)) if hessian else None
    _kinematics_into(robot, Q, frame, J6, H)
    return J6, None if H is None else np.ascontiguousarray(_hessian_tensors(H))


# -- batched linear algebra ---------------------------------------------------------------------

def _condition_numbers(M: np.ndarray) -> np.ndarray:
    """``σ_max / σ_min`` of each matrix of a stack (inf where ``σ_min = 0``)."""
    s = np.linalg.svd(M, compute_uv=False)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(s[:, -1] > 0, s[:, 0] / s[:, -1], np.inf)


def _norm1(M: np.ndarray) -> np.ndarray:
    """The matrix 1-norm (largest absolute column sum) of each matrix of a stack."""
    return np.einsum("...ij->...j", np.abs(M)).max(axis=-1)


def _solve_rows(M: np.ndarray, B: np.ndarray) -> np.ndarray:
    """Batched ``solve(M, B)``; rows whose ``M`` is exactly singular come back as NaN."""
    try:
        return np.linalg.solve(M, B)
    except np.linalg.LinAlgError:  # numpy refuses the whole stack: redo row by row
        Bs = np.broadcast_to(B, M.shape[:1] + B.shape[-2:])
        out = np.full(Bs.shape, np.nan)
        for i in range(M.shape[0]):
            try:
                out[i] = np.linalg.solve(M[i], Bs[i])
            except np.linalg.LinAlgError:
                pass
        return out


def _screened_solve(M: np.ndarray, B: np.ndarray, max_condition: float):
    """``X = M⁻¹ B`` and the rows whose ``κ₁(M) = ‖M‖₁ ‖M⁻¹‖₁`` exceed ``max_condition``.

    ``M⁻¹`` is had from the same LU as ``X`` by appending the identity to the right-hand side.
    """
    n, k = M.shape[-1], B.shape[-1]
    rhs = np.empty(M.shape[:1] + (n, k + n))
    rhs[..., :k] = B
    rhs[..., k:] = np.eye(n)
    Y = _solve_rows(M, rhs)
    with np.errstate(invalid="ignore"):
        bad = ~(_norm1(M) * _norm1(Y[..., k:]) <= max_condition)
    return Y[..., :k], bad


class _Singular(Exception):
    """Internal: the first ill-conditioned row of a chunk (for ``singular="raise"``)."""

    def __init__(self, row: int, what: str, matrix: np.ndarray):
        self.row, self.what, self.matrix = row, what, matrix


_WHAT_J = "the Jacobian"
_WHAT_A = "K_θ − K_g (compliance form)"
_WHAT_C = "the Cartesian compliance J A⁻¹ Jᵀ"


def _kappa1(M: np.ndarray) -> np.ndarray:
    """Exact ``κ₁ = ‖M‖₁ ‖M⁻¹‖₁`` of each matrix of a stack (NaN where exactly singular)."""
    return _norm1(M) * _norm1(_solve_rows(M, np.eye(M.shape[-1])))


def _certified(Kg: np.ndarray, kt_norm: float, kt_inv_norm: float,
               max_condition: float) -> np.ndarray:
    """Rows where ``κ₁(K_θ − K_g) ≤ max_condition`` is certain without inverting it.

    Neumann bound: ``A = K_θ (I − K_θ⁻¹ K_g)`` so, with ``t = ‖K_θ⁻¹‖₁ ‖K_g‖₁ < 1``,
    ``‖A⁻¹‖₁ ≤ ‖K_θ⁻¹‖₁ / (1 − t)``, and ``‖A‖₁ ≤ ‖K_θ‖₁ + ‖K_g‖₁``. The small margin covers
    the rounding of the bound itself.
    """
    g = _norm1(Kg)
    t = kt_inv_norm * g
    with np.errstate(divide="ignore", invalid="ignore"):
        bound = (kt_norm + g) * kt_inv_norm / (1.0 - t)
    return (t < 1.0) & (bound * (1.0 + 1e-9) <= max_condition)


def _chunk_stiffness(J: np.ndarray, A: np.ndarray, policy: str, max_condition: float,
                     K: np.ndarray, C: np.ndarray | None, singular: np.ndarray,
                     A_ok: np.ndarray | None = None) -> None:
    """Fill ``K`` (and ``C`` in the compliance form) and ``singular`` for one chunk.

    ``J`` (B, m, n), ``A`` (B, n, n) the joint matrix (K_θ − K_g, K_θ or K_θ + S); ``A_ok``
    (compliance form only) marks rows already known to pass the screening of ``A``.
    """
    B, m, n = J.shape
    rcond = 1.0 / max_condition
    JT = J.transpose(0, 2, 1)
    if m == n:
        # K = J⁻ᵀ A J⁻¹: X = J⁻ᵀ A, then Kᵀ = J⁻ᵀ Xᵀ
        X, bad = _screened_solve(JT, A, max_condition)
        if policy == "raise" and bad.any():
            i = int(np.argmax(bad))
            raise _Singular(i, _WHAT_J, JT[i])
        ok = ~bad
        if ok.all():
            K[:] = np.linalg.solve(JT, X.transpose(0, 2, 1)).transpose(0, 2, 1)
        else:
            K[ok] = np.linalg.solve(JT[ok], X[ok].transpose(0, 2, 1)).transpose(0, 2, 1)
            if policy == "pinv":
                Jp = np.linalg.pinv(J[bad], rcond=rcond)
                K[bad] = Jp.transpose(0, 2, 1) @ A[bad] @ Jp
            else:
                K[bad] = np.nan
        singular[:] = bad
        return
    # compliance form (n > m): C = J A⁻¹ Jᵀ, K = C⁻¹
    X = _solve_rows(A, JT)
    bad_A = np.zeros(B, dtype=bool)
    unknown = np.ones(B, dtype=bool) if A_ok is None else ~A_ok
    if unknown.any():
        with np.errstate(invalid="ignore"):
            bad_A[unknown] = ~(_kappa1(A[unknown]) <= max_condition)
    if policy == "raise" and bad_A.any():
        first_A = int(np.argmax(bad_A))
    else:
        first_A = B
    ok_A = ~bad_A
    if ok_A.all():
        np.matmul(J, X, out=C)
        K_ok = _solve_rows(C, np.eye(m))
        with np.errstate(invalid="ignore"):
            bad = ~(_norm1(C) * _norm1(K_ok) <= max_condition)
    else:
        C[ok_A] = J[ok_A] @ X[ok_A]
        Cok = C[ok_A]
        K_ok = _solve_rows(Cok, np.eye(m))
        bad = bad_A.copy()
        with np.errstate(invalid="ignore"):
            bad[ok_A] = ~(_norm1(Cok) * _norm1(K_ok) <= max_condition)
    if policy == "raise" and bad.any():
        i = int(np.argmax(bad))
        if i == first_A:
            raise _Singular(i, _WHAT_A, A[i])
        raise _Singular(i, _WHAT_C, C[i])
    if ok_A.all():
        K[:] = K_ok
    else:
        K[ok_A] = K_ok
    if bad.any():
        if policy == "pinv":
            if bad_A.any():
                C[bad_A] = J[bad_A] @ np.linalg.pinv(A[bad_A], rcond=rcond) @ JT[bad_A]
            K[bad] = np.linalg.pinv(C[bad], rcond=rcond)
        else:
            K[bad] = np.nan
            C[bad] = np.nan
    singular[:] = bad


def cartesian_stiffness_batch(robot: Robot, Q, k_theta, wrenches=None, *,
                              mapping: Mapping = "cct", frame: Frame = "body",
                              space: Space = "se3", c=None, S=None,
                              max_condition: float = MAX_CONDITION,
                              singular: BatchSingular = "raise") -> BatchStiffnessResult:
    """:func:`~stiffness_pin.mappings.cartesian_stiffness` at every row of ``Q``, stacked.

    Parameters
    ----------
    Q:
        (N, nq) configurations, one per row.
    k_theta:
        ``K_θ`` shared by all rows: a scalar, a length-nv vector (diagonal) or (nv, nv) matrix.
    wrenches:
        ``None`` (no load), one wrench ``(m,)`` for every row, or ``(N, m)`` one per row:
        ``F = [f; m]`` in ``frame`` on se3, the task force (world axes) on translation/planar.
    mapping, frame, space, c, S, max_condition:
        As for :func:`~stiffness_pin.mappings.cartesian_stiffness` (``c`` and ``S`` shared).
    singular:
        ``"raise"`` | ``"pinv"`` | ``"mask"``: what to do with rows whose inverted matrix has a
        condition number above ``max_condition`` (see the module docstring).
    """
    check_option("mapping", mapping, MAPPINGS)
    check_option("singular", singular, SINGULAR_POLICIES)
    tf = task_frame(frame, space)
    n, m = robot.nv, SPACE_DIM[space]
    if n < m:
        raise InvalidInputError(
            f"{robot.name} has {n} joints for {m} task coordinates of space {space!r}: no finite "
            "Cartesian stiffness in every direction; choose a smaller space (e.g. 'translation' "
            "or 'planar'), or cartesian_stiffness for the compliance alone")
    if isinstance(max_condition, bool) or not isinstance(max_condition, Real) \
            or not max_condition >= 1:
        raise InvalidInputError(f"max_condition must be a number >= 1; got {max_condition!r}")
    Q = _as_configurations(robot, Q)
    N = Q.shape[0]
    Kt = as_stiffness_matrix("k_theta", k_theta, n)
    F = _as_wrenches(wrenches, N, m)
    cv, Sm = mapping_parameters(mapping, c, S, n, m)
    need_hessian = mapping in ("cct", "ect") and bool(F.any())
    if mapping == "symmetric":
        A_const = Kt + Sm
    elif not need_hessian:
        A_const = Kt
    else:
        A_const = None
    A_ok = None
    if m != n:  # compliance form: screen the constant A once, or prepare the Neumann bound
        with np.errstate(invalid="ignore"):
            if A_const is not None:
                A_ok = np.full(min(CHUNK, N), bool(_kappa1(A_const[None])[0] <= max_condition))
            else:
                kt_norm = float(_norm1(Kt))
                kt_inv_norm = float(_norm1(_solve_rows(Kt[None], np.eye(n)))[0])
                kt_inv_norm = kt_inv_norm if np.isfinite(kt_inv_norm) else np.inf

    J_out = np.empty((N, m, n))
    Kg_out = np.zeros((N, n, n))
    K_out = np.empty((N, m, m))
    C_out = np.empty((N, m, m)) if m != n else None
    sing = np.zeros(N, dtype=bool)
    size = min(CHUNK, N)
    J6 = np.empty((size, 6, n))
    H = np.empty((size, 6, n, n)) if need_hessian else None
    for start in range(0, N, CHUNK):
        stop = min(start + CHUNK, N)
        b = stop - start
        J = J_out[start:stop]
        if m == 6:  # se3: the Jacobians go straight into the output
            _kinematics_into(robot, Q[start:stop], tf, J, H)
        else:
            _kinematics_into(robot, Q[start:stop], tf, J6, H)
            J[:] = J6[:b, :m]
        if need_hessian:
            # (32): K_g[j, k] = Σ_r dJ[r, j, k] F[r]; the raw buffer is indexed [k n + j, r]
            raw = H[:b].reshape(b, n * n, 6)[..., :m]
            Kg = Kg_out[start:stop]
            prod = np.matmul(raw.reshape(b, n * n, m), F[start:stop, :, None])
            Kg[:] = prod.reshape(b, n, n).transpose(0, 2, 1)
            A = Kt - Kg
            if m != n:
                A_ok = _certified(Kg, kt_norm, kt_inv_norm, max_condition)
        else:
            A = np.broadcast_to(A_const, (b, n, n))
        try:
            _chunk_stiffness(J, A, singular, max_condition, K_out[start:stop],
                             None if C_out is None else C_out[start:stop], sing[start:stop],
                             None if A_ok is None else A_ok[:b])
        except _Singular as e:
            cond = float(_condition_numbers(e.matrix[None])[0])
            err = SingularConfigurationError(
                f"row {start + e.row} of Q: {e.what} is singular or ill-conditioned (condition "
                f"number {cond:.3g}, limit max_condition={max_condition:.3g}); pass "
                "singular='pinv' or 'mask'", cond, max_condition)
            err.row = start + e.row
            raise err from None
    if mapping == "ect":
        # (58): K = K_CCT − c Fᵀ; masked rows stay NaN
        K_out -= cv[None, :, None] * F[:, None, :]
        C_out = None
    return BatchStiffnessResult(
        K=K_out, J=J_out, k_g=Kg_out, wrenches=F, singular=sing, mapping=mapping, frame=tf,
        space=space, k_theta=Kt, policy=singular, c=cv, S=Sm, rcond=1.0 / max_condition,
        _compliance=C_out)


def _as_wrenches(wrenches, N: int, m: int) -> np.ndarray:
    if wrenches is None:
        return np.zeros((N, m))
    arr = as_float_array("wrenches", wrenches)
    if arr.shape == (m,):
        return np.broadcast_to(check_finite("wrenches", arr), (N, m)).copy()
    if arr.shape != (N, m):
        raise InvalidInputError(
            f"wrenches must be one wrench of length {m} or an (N={N}, {m}) array; got shape "
            f"{arr.shape}")
    return check_finite("wrenches", arr).copy()
