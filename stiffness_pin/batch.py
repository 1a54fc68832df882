"""Batched Cartesian stiffness: the mappings of :mod:`stiffness_pin.mappings` on many rows of Q.

Pinocchio runs once per configuration (``computeJointKinematicHessians(q)``, which also fills the
joint Jacobians and placements, then ``getFrameJacobian`` and ``getFrameKinematicHessian``; or
``computeJointJacobians`` alone when ``K_g`` is not needed). All the linear algebra of
[G] Table II is then done on stacks of matrices with numpy (batched ``matmul``, ``solve``,
``svd``), in chunks that stay in cache:

- CT ``K = J⁻ᵀ K_θ J⁻¹``; CCT [G] (32) ``K = J⁻ᵀ (K_θ − K_g) J⁻¹``; ECT [G] (58)
  ``K = CCT − c Fᵀ``; symmetric [G] (51) ``K = J⁻ᵀ (K_θ + S) J⁻¹``, with
  ``K_g[:, k] = (∂J/∂ξ^k)ᵀ F`` ([G] (32));
- square ``J``: two LU solves with ``Jᵀ``; ``n > m`` (e.g. the 7-dof Panda on se3): the compliance
  form ``C = J A⁻¹ Jᵀ``, ``K = C⁻¹`` with ``A`` the joint matrix above.

Singular rows. Every matrix that is inverted (``Jᵀ`` when square; ``A`` and ``C`` in the compliance
form) is screened with its exact 1-norm condition number ``κ₁ = ‖M‖₁ ‖M⁻¹‖₁``, as in the single-
configuration path (:mod:`stiffness_pin.screening`). A row with ``κ₁ > max_condition`` (or an
exactly singular matrix) is handled by ``singular``: ``"raise"`` raises
:class:`SingularConfigurationError` naming the first such row and the exact 2-norm condition number
of the offending matrix; ``"pinv"`` uses Moore–Penrose pseudo-inverses on that row as
:func:`~stiffness_pin.mappings.cartesian_stiffness` does; ``"mask"`` flags the row in ``singular``
and fills its ``K`` and ``compliance`` with NaN.

The compliance form's screening of ``A = K_θ − K_g`` needs no inverse in the usual case: the
Neumann bound ``‖A⁻¹‖₁ ≤ ‖K_θ⁻¹‖₁ / (1 − ‖K_θ⁻¹‖₁ ‖K_g‖₁)`` certifies most rows, and only the
others get the exact ``κ₁``; ``κ₁(C) = ‖C‖₁ ‖K‖₁`` comes free with ``K = C⁻¹``.

As in :class:`~stiffness_pin.mappings.StiffnessResult`, ``compliance`` (when not a by-product:
``C = J A⁻¹ Jᵀ``, conditioned like ``A``, not ``K⁻¹``) and ``condition_number`` (2-norm, of ``J``)
are computed on first access.

Arms with fewer joints than task rows (``n < m``) have no finite Cartesian stiffness: as in the
single-configuration API, ``K`` is ``None`` (``finite`` false, ``note`` says why) and only the
compliance ``C = J (K_θ − K_g)⁻¹ Jᵀ`` is returned.

The formulas and the screening are those of :mod:`stiffness_pin.congruence`, applied chunk by
chunk; this module adds the Pinocchio loop and the stacking.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from .congruence import (
    WHAT_K,
    compliance_from,
    congruence_stiffness,
    ect_stiffness,
    geometric_stiffness_from,
    invert_screened,
    joint_matrix,
)
from .errors import InvalidInputError
from .frames import check_wrench_frame, wrench_in_frame
from .kinematics import (
    as_configurations,
    gravity_stiffness_into,
    hessian_tensors,
    kinematics_batch,
    kinematics_into,
    task_frame,
)
from .mappings import check_gravity_mapping, mapping_parameters, resolve_space
from .options import (
    FRAME,
    MAPPINGS,
    MAX_CONDITION,
    SPACE_DIM,
    SPACE_ROWS,
    WRENCH_FRAME,
    Frame,
    Mapping,
    Singular,
    Space,
)
from .quantities import StiffnessQuantities
from .robot import Robot
from .screening import certified_perturbation, condition_numbers, kappa1, norm1, solve_rows
from .validation import (
    as_float_array,
    as_stiffness_matrix,
    check_finite,
    check_max_condition,
    check_option,
    check_singular,
)

__all__ = ["BatchStiffnessResult", "cartesian_stiffness_batch", "kinematics_batch"]

#: rows per chunk of the linear algebra: small enough for the temporaries to stay in cache
CHUNK = 1024


@dataclass(frozen=True, eq=False)
class BatchStiffnessResult(StiffnessQuantities):
    """Stacked outcome of :func:`cartesian_stiffness_batch` for ``N`` configurations (frozen).

    Row ``i`` of every array is what :func:`~stiffness_pin.mappings.cartesian_stiffness` gives
    for ``Q[i]``. ``singular[i]`` is true where the row needed pseudo-inverses (``"pinv"``) or was
    masked with NaN (``"mask"``); it is all false with ``"raise"``. ``wrench`` (N, m) is each
    row's wrench in ``frame``.
    """

    K: np.ndarray | None  # (N, m, m); NaN rows where masked; None when nv < m
    J: np.ndarray  # (N, m, nv) task Jacobians
    k_g: np.ndarray  # (N, nv, nv) geometric stiffness [G] (32)
    wrench: np.ndarray  # (N, m), in frame
    singular: np.ndarray  # (N,) bool
    mapping: str
    frame: str
    space: str
    k_theta: np.ndarray  # (nv, nv)
    #: the ``singular=`` option of the call: ``"raise"``, ``"pinv"`` or ``"mask"``
    policy: str = "mask"
    c: np.ndarray | None = None
    S: np.ndarray | None = None
    max_condition: float = MAX_CONDITION
    note: str = ""
    _compliance: np.ndarray | None = field(default=None, repr=False)
    #: (N, nv, nv) ``∂g/∂q`` of the link weights when ``gravity=True`` (else ``None``)
    k_gravity: np.ndarray | None = None
    #: (N, nq) the configurations
    Q: np.ndarray | None = field(default=None, repr=False)

    def __len__(self) -> int:
        return self.J.shape[0]

    @cached_property
    def compliance(self) -> np.ndarray:
        """``C = K⁻¹`` per row, (N, m, m): NaN where masked, the pseudo-inverse where ``pinv``."""
        if self._compliance is not None:
            return self._compliance
        K = self.require_stiffness()
        regular = ~self.singular
        C = np.full_like(K, np.nan)
        # masked and pseudo-inverted rows are handled below: give them a harmless stand-in
        J = np.where(regular[:, None, None], self.J, np.eye(*self.J.shape[1:]))
        policy = "mask" if self.policy == "pinv" else self.policy
        if self.mapping == "ect":  # [G] (58) has no joint-space form: invert K itself
            Kr = np.where(regular[:, None, None], K, np.eye(K.shape[-1]))
            C, _ = invert_screened(Kr, what=WHAT_K, max_condition=self.max_condition,
                                   singular=policy, hint=_HINT)
        else:
            # C = J A⁻¹ Jᵀ: conditioned like A, while inverting K = J⁻ᵀ A J⁻¹ squares κ(J)
            A = joint_matrix(self.mapping, self.k_theta, self.k_g, self.S,
                             gravity_stiffness=self.k_gravity)
            A = np.where(regular[:, None, None], A, np.eye(A.shape[-1]))
            C, _ = compliance_from(J, A, max_condition=self.max_condition, singular=policy,
                                   hint=_HINT)
        if self.singular.any():
            C[self.singular] = (np.linalg.pinv(K[self.singular], rcond=self.rcond)
                                if self.policy == "pinv" else np.nan)
        return C

    @cached_property
    def condition_number(self) -> np.ndarray:
        """2-norm condition number of each task Jacobian (N,) (inf: singular); see
        :func:`~stiffness_pin.screening.condition_numbers`."""
        return condition_numbers(self.J)

    def summary(self) -> dict:
        """Plain numbers and strings: the rows, how many needed ``singular=``, mapping, frame,
        space and the median and largest condition number of ``J``."""
        cond = self.condition_number
        finite = cond[np.isfinite(cond)]
        return {"rows": len(self), "singular": int(np.count_nonzero(self.singular)),
                "mapping": self.mapping, "frame": self.frame, "space": self.space,
                "policy": self.policy, "max_condition": float(self.max_condition),
                "finite": self.finite, "note": self.note,
                "condition_number_median": float(np.median(finite)) if finite.size else None,
                "condition_number_max": float(cond.max())}


def _validated(robot: Robot, Q, k_theta, wrench, wrench_frame, mapping, frame, space, c, S,
               max_condition, singular):
    check_option("mapping", mapping, MAPPINGS)
    singular = check_singular(singular)
    tf = task_frame(frame, space)
    check_wrench_frame(wrench_frame, space)
    max_condition = check_max_condition(max_condition)
    Q = as_configurations(robot, Q)
    n, m = robot.nv, SPACE_DIM[space]
    Kt = as_stiffness_matrix("k_theta", k_theta, n)
    F = as_wrenches(wrench, Q.shape[0], m)
    cv, Sm = mapping_parameters(mapping, c, S, n, m)
    return tf, max_condition, Q, Kt, F, cv, Sm


# long: the validated options, the preallocated outputs and the chunked hot loop in one frame
def cartesian_stiffness_batch(robot: Robot, Q, k_theta, wrench=None, *,
                              wrench_frame: Frame = WRENCH_FRAME, frame: Frame = FRAME,
                              space: Space | None = None, mapping: Mapping = "cct", c=None,
                              S=None, gravity: bool = False,
                              max_condition: float = MAX_CONDITION,
                              singular: Singular = "mask") -> BatchStiffnessResult:
    """:func:`~stiffness_pin.mappings.cartesian_stiffness` at every row of ``Q``, stacked.

    Parameters
    ----------
    robot, Q:
        The robot and (N, nq) configurations, one per row.
    k_theta:
        ``K_θ`` shared by all rows: a scalar, a length-nv vector (diagonal) or (nv, nv) matrix.
    wrench:
        ``None`` (no load), one wrench ``(m,)`` for every row, or ``(N, m)`` one per row:
        ``F = [f; m]`` on se3, the task force (world axes) on translation/planar.
    wrench_frame:
        The frame of ``wrench`` (default ``"world_aligned"``), carried into ``frame`` at each
        row's tip placement; ``result.wrench`` is the wrench in ``frame``.
    frame, space, mapping, c, S, max_condition:
        As for :func:`~stiffness_pin.mappings.cartesian_stiffness` (``c`` and ``S`` shared;
        ``space=None``: the robot's ``default_space``).
    gravity:
        Count the link weights: ``K = J⁻ᵀ (K_θ − K_g + ∂g/∂q) J⁻¹`` for CCT and ECT, as
        :func:`~stiffness_pin.mappings.cartesian_stiffness` (``∂g/∂q`` per row from
        ``pin.computeGeneralizedGravityDerivatives``, in ``k_gravity``).
    singular:
        ``"mask"`` (default) | ``"pinv"`` | ``"raise"``: what to do with rows whose inverted
        matrix has a condition number above ``max_condition`` (see the module docstring).

    Returns
    -------
    BatchStiffnessResult

    Raises
    ------
    InvalidInputError
        A wrong shape, a non-finite entry, a non-boolean ``gravity`` or an unknown option.
    SingularConfigurationError
        With ``singular="raise"``, naming the first failing row.
    """
    gravity = check_gravity_mapping(gravity, mapping)
    space = resolve_space(robot, space)
    tf, max_condition, Q, Kt, F, cv, Sm = _validated(robot, Q, k_theta, wrench, wrench_frame,
                                                     mapping, frame, space, c, S, max_condition,
                                                     singular)
    N, n, m = Q.shape[0], robot.nv, SPACE_DIM[space]
    loaded = bool(F.any())
    need_hessian = mapping in ("cct", "ect") and loaded
    # the tip placements, where the wrench changes frame
    move = loaded and space == "se3" and wrench_frame != tf
    A_const = None if need_hessian or gravity else joint_matrix(mapping, Kt, None, Sm)
    certify = _certifier(Kt, A_const, m, n, max_condition)
    J_out = np.empty((N, m, n))
    Kg_out = np.zeros((N, n, n))
    G_out = np.empty((N, n, n)) if gravity else None
    K_out = np.empty((N, m, m)) if m <= n else None
    C_out = np.empty((N, m, m)) if m != n else None
    sing = np.zeros(N, dtype=bool)
    size = min(CHUNK, N)
    J6 = np.empty((size, 6, n))
    H = np.empty((size, 6, n, n)) if need_hessian else None
    T = np.empty((size, 4, 4)) if move else None
    for start in range(0, N, CHUNK):
        stop = min(start + CHUNK, N)
        b = stop - start
        J = J_out[start:stop]
        kinematics_into(robot, Q[start:stop], tf, J if m == 6 else J6, H, T)
        if m != 6:
            J[:] = J6[:b, SPACE_ROWS[space]]
        if move:
            F[start:stop] = wrench_in_frame(F[start:stop], T[:b, :3, :3], T[:b, :3, 3],
                                            wrench_frame, tf, space)
        Kg, A, E = Kg_out[start:stop], A_const, Kg_out[start:stop]
        if need_hessian:
            Kg[:] = geometric_stiffness_from(hessian_tensors(H[:b])[:, SPACE_ROWS[space]],
                                             F[start:stop])
            A = joint_matrix(mapping, Kt, Kg, Sm)
        if gravity:  # A = K_θ − K_g + ∂g/∂q: the perturbation of K_θ is E = K_g − ∂g/∂q
            G = G_out[start:stop]
            gravity_stiffness_into(robot, Q[start:stop], G)
            A = joint_matrix(mapping, Kt, Kg if need_hessian else None, Sm, gravity_stiffness=G)
            E = Kg - G
        out = congruence_stiffness(J, A, max_condition=max_condition, singular=singular,
                                   certified=certify(E, b), hint=_HINT, row_offset=start)
        if K_out is not None:
            K_out[start:stop] = out.K
        if C_out is not None:
            C_out[start:stop] = out.C
        sing[start:stop] = out.bad
    note = ""
    if K_out is not None and mapping == "ect":
        K_out = ect_stiffness(K_out, cv, F)  # masked rows stay NaN
        C_out = None
    elif K_out is None:
        note = (f"{robot.name} has {n} joints for {m} task coordinates of space {space!r}: no "
                "finite Cartesian stiffness in every direction; only the compliance is defined "
                "(choose a smaller space, e.g. 'translation' or 'planar')")
    return BatchStiffnessResult(
        K=K_out, J=J_out, k_g=Kg_out, wrench=F, singular=sing, mapping=mapping, frame=tf,
        space=space, k_theta=Kt, policy=singular, c=cv, S=Sm, max_condition=max_condition,
        note=note, _compliance=C_out, k_gravity=G_out, Q=Q)


_HINT = "pass singular='pinv' or 'mask'"


def _certifier(Kt: np.ndarray, A_const: np.ndarray | None, m: int, n: int,
               max_condition: float):
    """``certify(K_g, b)``: the rows of a chunk whose ``A`` needs no screening (compliance form).

    A constant ``A`` is screened once; ``K_θ − K_g`` by the Neumann bound of
    :func:`~stiffness_pin.screening.certified_perturbation`, so only doubtful rows are inverted.
    """
    if m == n:
        return lambda Kg, b: None
    if A_const is not None:
        with np.errstate(invalid="ignore"):
            ok = bool(kappa1(A_const[None])[0] <= max_condition)
        return lambda Kg, b: np.full(b, True) if ok else None
    kt_norm = float(norm1(Kt))
    with np.errstate(invalid="ignore"):
        kt_inv_norm = float(norm1(solve_rows(Kt[None], np.eye(n)))[0])
    kt_inv_norm = kt_inv_norm if np.isfinite(kt_inv_norm) else np.inf
    return lambda Kg, b: certified_perturbation(Kg, kt_norm, kt_inv_norm, max_condition)


def as_wrenches(wrench, N: int, m: int) -> np.ndarray:
    """``wrench`` for ``N`` rows as a fresh (N, m) array: ``None`` (zeros), one wrench ``(m,)``
    for every row or ``(N, m)``; :class:`InvalidInputError` naming ``wrench`` otherwise."""
    if wrench is None:
        return np.zeros((N, m))
    arr = as_float_array("wrench", wrench)
    if arr.shape == (m,):
        return np.broadcast_to(check_finite("wrench", arr), (N, m)).copy()
    if arr.shape != (N, m):
        raise InvalidInputError(
            f"wrench must be a vector of length {m} or an (N={N}, {m}) array; got shape "
            f"{arr.shape}")
    return check_finite("wrench", arr).copy()
