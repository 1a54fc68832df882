"""The virtual-joint stiffness of Table III rows 2, 5 and 6: (145), (142) and (147).

On the augmented model (:mod:`.virtual_joints`) the coordinates are the elastic ``θ`` (the
actuated joints with ``K_θ`` and the virtual springs with ``K_link``, block-diagonal ``K``) and
the passive ``q`` (no stiffness). With the tip Jacobian ``J = [J_θ, J_q]`` of the augmented
model in the frame of the wrench ``F`` and ``H = ∂(Jᵀ F)/∂(θ, q)`` (``H[:, k] = (∂J/∂ξ^k)ᵀ F``,
the ``K_g`` of (32) on the augmented model, from Pinocchio's kinematic Hessians), minus
``∂g/∂(θ, q)`` when the link weights count (147)::

    [K_C  *  *]   [0     J_q    J_θ      ]⁻¹
    [ *   *  *] = [J_qᵀ  H_qq   H_qθ     ]          (142), (147)
    [ *   *  *]   [J_θᵀ  H_θq   H_θθ − K ]

and with ``H = 0`` the unloaded (145) ``[[J_θ K⁻¹ J_θᵀ, J_q], [J_qᵀ, 0]]⁻¹``. The elastic
coordinates are eliminated first (``A = K − H_θθ``, screened after a symmetric diagonal
scaling, so that nearly rigid links of 1e16 do not count as ill-conditioned):
``C_θ = J_θ A⁻¹ J_θᵀ``, ``B = J_q + J_θ A⁻¹ H_θq``, ``Dᵀ = J_qᵀ + H_qθ A⁻¹ J_θᵀ``,
``S = H_qq + H_qθ A⁻¹ H_θq``, and ``K_C`` is the top-left block of ``[[C_θ, B], [Dᵀ, S]]⁻¹``.
Without passive joints that is ``K_C = (J_θ A⁻¹ J_θᵀ)⁻¹``, the compliance form of the CCT (32)
on the augmented model (:func:`stiffness_pin.congruence.congruence_stiffness`); rigid links
(``K_link → ∞``) give back :func:`stiffness_pin.cartesian_stiffness`.

Unloaded, the passive joints leave the tip free along the twists ``J_q`` spans: ``K_C J_q = 0``,
and :attr:`VJMResult.zero_stiffness_directions` holds an orthonormal basis of that null space.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from ..batch import BatchStiffnessResult
from ..congruence import WHAT_K, congruence_stiffness, geometric_stiffness_from, invert_screened
from ..errors import InvalidInputError, SingularConfigurationError
from ..kinematics import (
    SPACE_DIM,
    SPACE_ROWS,
    Frame,
    Space,
    as_configurations,
    compute_kinematics,
    gravity_stiffness_from,
    task_frame,
)
from ..mappings import MAX_CONDITION
from ..quantities import StiffnessQuantities
from ..robot import Robot
from ..screening import certified_perturbation, condition_numbers, screened_solve, singular_error
from ..validation import (
    as_float_array,
    as_stiffness_matrix,
    as_vector,
    check_max_condition,
    check_option,
)
from .virtual_joints import FlexibleArm, flexible_arm

#: relative size under which a singular value of K_C counts as a zero stiffness
ZERO_STIFFNESS_RTOL = 1e-10


@dataclass(eq=False)
class VJMResult(StiffnessQuantities):
    """The virtual-joint stiffness at one configuration (:func:`vjm_stiffness`).

    ``K`` (m×m) the Cartesian stiffness; ``J`` (m × n_aug) the tip Jacobian of the augmented
    model; ``k_theta`` its block-diagonal stiffness ``K`` (zero rows/columns on passive joints);
    ``h`` the load term ``H`` (``K_g`` of the augmented model, minus ``∂g/∂ξ`` with gravity);
    ``coordinates`` the augmented coordinate names; ``equation`` ``"(145)"``, ``"(142)"`` or
    ``"(147)"``; ``zero_stiffness_directions`` (m × r) the twists along which the tip is free.
    """

    K: np.ndarray
    J: np.ndarray
    k_theta: np.ndarray
    h: np.ndarray
    wrench: np.ndarray
    frame: str
    space: str
    q: np.ndarray
    q_augmented: np.ndarray
    coordinates: list[str]
    links: tuple[str, ...]
    passive: tuple[str, ...]
    gravity: bool
    equation: str
    zero_stiffness_directions: np.ndarray
    note: str = ""
    max_condition: float = MAX_CONDITION
    mapping: str = "vjm"
    #: as in :class:`~stiffness_pin.mappings.StiffnessResult` (never pseudo-inverses here)
    pseudo_inverse: bool = False
    c: np.ndarray | None = None
    S: np.ndarray | None = None
    _compliance: np.ndarray | None = field(default=None, repr=False)

    @property
    def k_g(self) -> np.ndarray:
        """The load term ``H`` on the augmented coordinates (the ``K_g`` of (32) there, minus
        ``∂g/∂ξ`` with the weights)."""
        return self.h

    @cached_property
    def compliance(self) -> np.ndarray:
        """``C = K⁻¹`` (m×m); :class:`InvalidInputError` when the passive joints leave the tip
        free (no finite compliance)."""
        if self.zero_stiffness_directions.shape[1]:
            raise InvalidInputError(
                f"the passive joints {', '.join(self.passive)} leave the tip free along "
                f"{self.zero_stiffness_directions.shape[1]} direction(s) "
                "(zero_stiffness_directions): no finite compliance")
        if self._compliance is not None:
            return self._compliance
        return invert_screened(self.K[None], what=WHAT_K, max_condition=self.max_condition,
                               singular="raise", row_offset=None)[0][0]

    @cached_property
    def condition_number(self) -> float:
        """The 2-norm condition number of the augmented task Jacobian ``J``."""
        return float(condition_numbers(self.J[None])[0])


def _scaled(A: np.ndarray) -> np.ndarray:
    """``d`` with ``d_i = 1/√|A_ii|`` (1 where zero): ``diag(d) A diag(d)`` has a unit diagonal."""
    a = np.sqrt(np.abs(np.diag(A)))
    return np.where(a > 0, 1.0 / np.where(a > 0, a, 1.0), 1.0)


def _elastic_only(J, H, d, DKD, norms, max_condition) -> tuple[np.ndarray, np.ndarray | None]:
    """``K_C = (J A⁻¹ Jᵀ)⁻¹``, ``A = K − H``, on the scaled arrays ``J D``, ``D A D = D K D −
    D H D`` (core congruence); the Neumann bound on ``D H D`` spares the exact screening of
    ``D A D`` in the usual case."""
    DH = d[:, None] * H * d
    certified = (certified_perturbation(DH[None], norms[0], norms[1], max_condition)
                 if H.any() else np.array([norms[0] * norms[1] * (1 + 1e-9) <= max_condition]))
    out = congruence_stiffness((J * d)[None], (DKD - DH)[None],
                               max_condition=max_condition, row_offset=None, certified=certified,
                               hint="the elastic coordinates of the virtual-joint model")
    if out.K is None:
        raise InvalidInputError(
            f"the model has {J.shape[1]} elastic coordinates for {J.shape[0]} task coordinates: "
            "no finite Cartesian stiffness in every direction (choose a smaller space)")
    return out.K[0], None if out.C is None else out.C[0]


def _with_passive(J, A, H, e, p, max_condition, names) -> np.ndarray:
    """The top-left block of the bordered inverse of (142)/(145), elastic coordinates first."""
    m = J.shape[0]
    Je, Jq = J[:, e], J[:, p]
    Aee = A[np.ix_(e, e)]
    d = _scaled(Aee)
    rhs = np.concatenate([Je.T, H[np.ix_(e, p)]], axis=1) * d[:, None]
    X, bad = screened_solve((d[:, None] * Aee * d)[None], rhs[None], max_condition)
    if bad[0]:
        raise singular_error("K − H on the elastic coordinates of the virtual-joint model",
                             Aee, max_condition)
    X = d[:, None] * X[0]
    X1, X2 = X[:, :m], X[:, m:]
    N = np.block([[Je @ X1, Jq + Je @ X2],
                  [Jq.T + H[np.ix_(p, e)] @ X1, H[np.ix_(p, p)] + H[np.ix_(p, e)] @ X2]])
    rhs = np.zeros((N.shape[0], m))
    rhs[:m] = np.eye(m)
    Z, bad = screened_solve(N[None], rhs[None], max_condition)
    if bad[0]:
        raise singular_error(
            f"the bordered matrix of (145)/(142) with the passive joints {', '.join(names)} "
            "(the arm is a mechanism there: no finite stiffness)", N, max_condition)
    return Z[0][:m]


def zero_stiffness_directions(K: np.ndarray) -> np.ndarray:
    """An orthonormal basis (columns) of the null space of ``K``: singular values below
    ``ZERO_STIFFNESS_RTOL`` times the largest."""
    U, s, Vt = np.linalg.svd(K)
    return Vt[s <= ZERO_STIFFNESS_RTOL * s[0]].T.copy()


def vjm_at(arm: FlexibleArm, qa: np.ndarray, k_theta: np.ndarray, F: np.ndarray, *,
           gravity: bool, frame: str, space: str, max_condition: float,
           q: np.ndarray | None = None) -> VJMResult:
    """(145)/(142)/(147) at the augmented configuration ``qa`` (springs possibly deflected):
    the functional core of :func:`vjm_stiffness` and of the equilibrium's tangent stiffness."""
    aug, rows = arm.augmented, SPACE_ROWS[space]
    loaded = bool(F.any())
    J6, dJ6 = compute_kinematics(aug, qa, frame, hessian=loaded)
    J = J6[rows].copy()
    n = aug.nv
    H = geometric_stiffness_from(dJ6[rows], F) if loaded else np.zeros((n, n))
    if gravity:
        H = H - gravity_stiffness_from(aug, qa)
    K, d, DKD, *norms = arm.elastic(k_theta)
    C = None
    if arm.passive_v.size:
        KC = _with_passive(J, K - H, H, arm.elastic_v, arm.passive_v, max_condition,
                           arm.passive)
    else:
        KC, C = _elastic_only(J, H, d, DKD, norms, max_condition)
    equation = "(147)" if gravity else "(142)" if loaded else "(145)"
    zero = (zero_stiffness_directions(KC) if arm.passive_v.size
            else np.zeros((KC.shape[0], 0)))
    return VJMResult(K=KC, J=J, k_theta=K, h=H, wrench=F, frame=frame, space=space,
                     q=arm.robot_configuration(qa) if q is None else q, q_augmented=qa,
                     coordinates=arm.coordinate_names, links=tuple(lk.name for lk in arm.links),
                     passive=arm.passive, gravity=gravity, equation=equation,
                     zero_stiffness_directions=zero, max_condition=max_condition,
                     _compliance=C)


def vjm_stiffness(robot: Robot, q, k_theta, wrench=None, *, links=None, passive=(),
                  gravity: bool = False, frame: Frame = "body", space: Space = "se3",
                  max_condition: float = MAX_CONDITION) -> VJMResult:
    """The Cartesian stiffness of an arm with flexible links and passive joints (Table III).

    Unloaded (no wrench, ``gravity=False``): (145). Loaded at ``q`` with zero spring deflection
    (the linearisation at the unloaded shape; :func:`~stiffness_pin.flexible.equilibrium.
    static_equilibrium` gives the tangent at the deformed equilibrium): (142) with the wrench,
    (147) when ``gravity=True`` adds the link weights (URDF inertias, ``robot.model.gravity``).

    Parameters
    ----------
    k_theta:
        ``K_θ`` of the robot's joints: scalar, length-nv vector or (nv, nv); the entries of the
        passive joints are ignored.
    wrench:
        ``F = [f; m]`` in ``frame`` (se3), or the task force (translation, planar).
    links:
        Link name → :class:`~stiffness_pin.flexible.beams.Beam` or a symmetric positive
        definite 6×6 stiffness in the virtual coordinates PX, PY, PZ, RX, RY, RZ
        (:mod:`~stiffness_pin.flexible.virtual_joints` says where the springs sit).
    passive:
        Joint names without stiffness; their ``J_q`` enters (145)/(142). The result's
        ``zero_stiffness_directions`` lists the directions they leave free.
    """
    tf = task_frame(frame, space)
    max_condition = check_max_condition(max_condition)
    q = robot.check_configuration(q)
    m = SPACE_DIM[space]
    Kt = as_stiffness_matrix("k_theta", k_theta, robot.nv)
    F = np.zeros(m) if wrench is None else as_vector("wrench", wrench, m)
    if not isinstance(gravity, (bool, np.bool_)):
        raise InvalidInputError(f"gravity must be True or False; got {gravity!r}")
    arm = flexible_arm(robot, links, passive)
    return vjm_at(arm, arm.augmented_configuration(q), Kt, F, gravity=bool(gravity), frame=tf,
                  space=space, max_condition=max_condition, q=q)


def vjm_stiffness_batch(robot: Robot, Q, k_theta, wrenches=None, *, links=None, passive=(),
                        gravity: bool = False, mapping: str = "cct", frame: Frame = "body",
                        space: Space = "se3", max_condition: float = MAX_CONDITION,
                        singular: str = "mask") -> BatchStiffnessResult:
    """:func:`vjm_stiffness` at every row of ``Q`` (N, nq), stacked as a
    :class:`~stiffness_pin.batch.BatchStiffnessResult` (``J`` the augmented task Jacobians,
    ``k_g`` the load terms ``H``, ``compliance`` the rows' ``C``), so that the workspace map can
    sweep it (``stiffness_map(..., evaluator=)``). One configuration at a time (Pinocchio on
    the augmented model, then the algebra of :func:`vjm_at`); ``mapping`` must be ``"cct"``
    (the load mapping the virtual-joint model generalises). Rows that are singular, or where
    passive joints leave the tip free (no finite compliance), are flagged in ``singular`` and
    filled with NaN (``singular="mask"``), or raise (``"raise"``).
    """
    if mapping != "cct":
        raise InvalidInputError(f"the virtual-joint model is a load mapping: mapping must be "
                                f"'cct'; got {mapping!r}")
    check_option("singular", singular, ("raise", "mask"))
    tf = task_frame(frame, space)
    max_condition = check_max_condition(max_condition)
    Q = as_configurations(robot, Q)
    N, m = Q.shape[0], SPACE_DIM[space]
    Kt = as_stiffness_matrix("k_theta", k_theta, robot.nv)
    F = np.zeros((N, m)) if wrenches is None else np.broadcast_to(
        as_float_array("wrenches", wrenches), (N, m))
    arm = flexible_arm(robot, links, passive)
    n = arm.augmented.nv
    K, C = np.full((N, m, m), np.nan), np.full((N, m, m), np.nan)
    J, H = np.empty((N, m, n)), np.zeros((N, n, n))
    bad = np.zeros(N, dtype=bool)
    for i in range(N):
        qa = arm.augmented_configuration(Q[i])
        try:
            res = vjm_at(arm, qa, Kt, F[i], gravity=bool(gravity), frame=tf, space=space,
                         max_condition=max_condition, q=Q[i])
            C[i] = res.compliance
        except (SingularConfigurationError, InvalidInputError):
            if singular == "raise":
                raise
            bad[i] = True
            J[i] = compute_kinematics(arm.augmented, qa, tf, hessian=False)[0][SPACE_ROWS[space]]
            continue
        K[i], J[i], H[i] = res.K, res.J, res.h
    return BatchStiffnessResult(K=K, J=J, k_g=H, wrenches=np.array(F), singular=bad,
                                mapping="vjm", frame=tf, space=space,
                                k_theta=arm.stiffness(Kt), policy=singular,
                                max_condition=max_condition, _compliance=C)
