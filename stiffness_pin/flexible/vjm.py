"""The virtual-joint stiffness of [G] Table III rows 2, 5 and 6: [G] (145), (142) and (147).

On the augmented model (:mod:`stiffness_pin.equilibrium`, the virtual springs of [G] Appendix F)
the coordinates are the elastic ``θ`` (the actuated joints with ``K_θ`` and the virtual springs
with ``K_link``, block-diagonal ``K``) and the passive ``q`` (no stiffness). With the tip
Jacobian ``J = [J_θ, J_q]`` of the augmented model in ``frame`` (the wrench ``F`` carried there
from ``wrench_frame``) and ``H = K_g − ∂g/∂ξ`` (``K_g[:, k] = (∂J/∂ξ^k)ᵀ F``, the geometric
stiffness [G] (32) on the augmented model, from Pinocchio's kinematic Hessians; ``∂g/∂ξ`` when
the link weights count, [G] (147))::

    [K_C  *  *]   [0     J_q    J_θ      ]⁻¹
    [ *   *  *] = [J_qᵀ  H_qq   H_qθ     ]          [G] (142), (147)
    [ *   *  *]   [J_θᵀ  H_θq   H_θθ − K ]

and with ``H = 0`` the unloaded [G] (145) ``[[J_θ K⁻¹ J_θᵀ, J_q], [J_qᵀ, 0]]⁻¹``. The elastic
coordinates are eliminated first (``A = K − H_θθ``, screened after a symmetric diagonal
scaling, so that nearly rigid links of 1e16 do not count as ill-conditioned):
``C_θ = J_θ A⁻¹ J_θᵀ``, ``B = J_q + J_θ A⁻¹ H_θq``, ``Dᵀ = J_qᵀ + H_qθ A⁻¹ J_θᵀ``,
``S = H_qq + H_qθ A⁻¹ H_θq``, and ``K_C`` is the top-left block of ``[[C_θ, B], [Dᵀ, S]]⁻¹``.
Without passive joints that is ``K_C = (J_θ A⁻¹ J_θᵀ)⁻¹``, the compliance form of the CCT (32)
on the augmented model (:func:`stiffness_pin.congruence.congruence_stiffness`); rigid links
(``K_link → ∞``) give back :func:`stiffness_pin.cartesian_stiffness`.

Unloaded, the passive joints leave the tip free along the twists ``J_q`` spans: ``K_C J_q = 0``,
and :attr:`VJMResult.zero_stiffness_directions` holds an orthonormal basis of that null space.
These formulas linearise at the unloaded shape (zero spring deflection);
:func:`stiffness_pin.static_equilibrium` gives the tangent at the deformed equilibrium.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import pinocchio as pin

from ..batch import BatchStiffnessResult, as_wrenches
from ..congruence import WHAT_K, congruence_stiffness, geometric_stiffness_from, invert_screened
from ..equilibrium import (
    STABILITY_RTOL,
    FlexibleArm,
    diagonal_scaling,
    flexible_arm,
    scaled_lowest_eigenvalue,
    unstable_error,
)
from ..errors import InvalidInputError, SingularConfigurationError
from ..frames import check_wrench_frame, tip_placements, wrench_in_frame
from ..kinematics import (
    SPACE_DIM,
    SPACE_ROWS,
    SPACES,
    as_configurations,
    compute_kinematics,
    gravity_stiffness_from,
    task_frame,
)
from ..options import MAX_CONDITION, WRENCH_FRAME, Frame, Singular, Space
from ..quantities import StiffnessQuantities
from ..robot import Robot
from ..screening import certified_perturbation, condition_numbers, screened_solve, singular_error
from ..validation import (
    as_stiffness_matrix,
    as_vector,
    check_bool,
    check_frame,
    check_max_condition,
    check_option,
    check_singular,
)

#: relative size under which a singular value of K_C counts as a zero stiffness
ZERO_STIFFNESS_RTOL = 1e-10


@dataclass(frozen=True, eq=False)
class VJMResult(StiffnessQuantities):
    """The virtual-joint stiffness at one configuration (:func:`vjm_stiffness`).

    Attributes as every stiffness result (docs/conventions.md): ``K`` (m×m, NaN where
    ``singular="mask"`` masked it), ``compliance``, ``J`` (m × n_aug, the tip Jacobian of the
    augmented model in ``frame``), ``k_theta`` the robot's joint stiffness (nv, nv), ``k_g`` the
    geometric stiffness (32) on the augmented coordinates, ``k_gravity`` ``∂g/∂ξ`` (``None``
    without weights), ``wrench`` in ``frame``, ``q``, ``singular``, ``frame``, ``space``,
    ``mapping`` (``"vjm"``), ``max_condition``, ``note``. Besides: ``k_augmented`` the
    block-diagonal ``K`` of ``J``'s coordinates (zero on passive joints), ``coordinates`` their
    names, ``q_augmented``, ``links``, ``passive``, ``gravity``, ``equation`` (``"(145)"``,
    ``"(142)"`` or ``"(147)"``), ``zero_stiffness_directions`` (m × r, the twists along which
    the passive joints leave the tip free) and ``stable`` (the tangent ``K − H`` has no negative
    stiffness: :func:`stiffness_pin.equilibrium.scaled_lowest_eigenvalue` ≥ ``−STABILITY_RTOL``,
    the rule of :func:`stiffness_pin.static_equilibrium`; :func:`vjm_stiffness` raises
    :class:`~stiffness_pin.errors.UnstableEquilibriumError` otherwise, the batch keeps the row),
    ``tool`` (``"rigid"``, ``"flexible"`` or ``None`` without a tool offset) and
    ``zero_length`` (the links the wildcard ``"*"`` left rigid).
    """

    K: np.ndarray
    J: np.ndarray
    k_theta: np.ndarray
    k_g: np.ndarray
    k_gravity: np.ndarray | None
    wrench: np.ndarray
    q: np.ndarray
    frame: str
    space: str
    k_augmented: np.ndarray = field(repr=False)
    q_augmented: np.ndarray = field(repr=False)
    coordinates: tuple[str, ...] = field(repr=False)
    links: tuple[str, ...] = ()
    passive: tuple[str, ...] = ()
    gravity: bool = False
    equation: str = "(145)"
    zero_stiffness_directions: np.ndarray | None = None
    singular: bool = False
    note: str = ""
    mapping: str = "vjm"
    max_condition: float = MAX_CONDITION
    c: np.ndarray | None = None
    S: np.ndarray | None = None
    stable: bool = True
    tool: str | None = None
    zero_length: tuple[str, ...] = ()
    _compliance: np.ndarray | None = field(default=None, repr=False)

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
        if not np.all(np.isfinite(self.K)):
            return np.full_like(self.K, np.nan)
        return invert_screened(self.K[None], what=WHAT_K, max_condition=self.max_condition,
                               singular="pinv" if self.singular else "raise",
                               row_offset=None)[0][0]

    @cached_property
    def condition_number(self) -> float:
        """The 2-norm condition number of the augmented task Jacobian ``J``."""
        return float(condition_numbers(self.J[None])[0])

    def summary(self) -> dict:
        """Plain numbers and strings: the equation, the links, the tool, the links left rigid
        under the wildcard, passive joints, weights, the number of free directions, whether
        ``singular=`` was needed, frame, space, limit."""
        return {"mapping": self.mapping, "equation": self.equation, "links": list(self.links),
                "tool": self.tool, "zero_length": list(self.zero_length),
                "passive": list(self.passive), "gravity": self.gravity,
                "free_directions": int(self.zero_stiffness_directions.shape[1]),
                "singular": self.singular, "frame": self.frame, "space": self.space,
                "max_condition": float(self.max_condition), "note": self.note,
                "condition_number": self.condition_number}


def _elastic_only(J, H, d, DKD, norms, max_condition, singular, hint):
    """``K_C = (J A⁻¹ Jᵀ)⁻¹``, ``A = K − H``, on the scaled arrays ``J D``, ``D A D = D K D −
    D H D`` (core congruence); the Neumann bound on ``D H D`` spares the exact screening of
    ``D A D`` in the usual case. Returns ``(K_C, C or None, bad)``."""
    DH = d[:, None] * H * d
    certified = (certified_perturbation(DH[None], norms[0], norms[1], max_condition)
                 if H.any() else np.array([norms[0] * norms[1] * (1 + 1e-9) <= max_condition]))
    out = congruence_stiffness((J * d)[None], (DKD - DH)[None], max_condition=max_condition,
                               singular=singular, row_offset=None, certified=certified,
                               hint=hint)
    if out.K is None:
        raise InvalidInputError(
            f"the model has {J.shape[1]} elastic coordinates for {J.shape[0]} task coordinates: "
            "no finite Cartesian stiffness in every direction (choose a smaller space)")
    return out.K[0], None if out.C is None else out.C[0], bool(out.bad[0])


def _solve(M, rhs, what, max_condition, singular):
    """``M⁻¹ rhs`` screened; ``(X, bad)`` with the ``singular`` policy on failure."""
    X, bad = screened_solve(M[None], rhs[None], max_condition)
    if not bad[0]:
        return X[0], False
    if singular == "raise":
        raise singular_error(what, M, max_condition)
    if singular == "pinv":
        return np.linalg.pinv(M, rcond=1.0 / max_condition) @ rhs, True
    return np.full(rhs.shape, np.nan), True


def _with_passive(J, A, H, e, p, max_condition, names, singular):
    """The top-left block of the bordered inverse of (142)/(145), elastic coordinates first."""
    m = J.shape[0]
    Je, Jq = J[:, e], J[:, p]
    Aee = A[np.ix_(e, e)]
    d = diagonal_scaling(Aee)
    rhs = np.concatenate([Je.T, H[np.ix_(e, p)]], axis=1) * d[:, None]
    X, bad1 = _solve(d[:, None] * Aee * d, rhs, "K − H on the elastic coordinates of the "
                     "virtual-joint model", max_condition, singular)
    X = d[:, None] * X
    X1, X2 = X[:, :m], X[:, m:]
    N = np.block([[Je @ X1, Jq + Je @ X2],
                  [Jq.T + H[np.ix_(p, e)] @ X1, H[np.ix_(p, p)] + H[np.ix_(p, e)] @ X2]])
    s = _bordered_scaling(N, m)
    rhs = np.zeros((N.shape[0], m))
    rhs[:m] = np.diag(s[:m])
    Z, bad2 = _solve(s[:, None] * N * s, rhs, f"the bordered matrix of (145)/(142) with the "
                     f"passive joints {', '.join(names)} (scaled; the arm is a mechanism there: "
                     "no finite stiffness)", max_condition, singular)
    return s[:m, None] * Z[:m], bad1 or bad2


#: relative size of a passive joint's torque under which it counts as balanced (round-off)
BALANCE_RTOL = 1e-9


def _check_balanced(arm: FlexibleArm, J, F, qa, gravity: bool) -> None:
    """(142)/(147) linearise at an equilibrium: a passive joint carries no torque, so the load
    (and the weights) must leave none on it, ``J_qᵀ F − g_q = 0``; otherwise no equilibrium
    exists at this configuration (:class:`InvalidInputError` naming the joint and the torque)."""
    Jq = J[:, arm.passive_v]
    tau = Jq.T @ F
    scale = np.linalg.norm(Jq, axis=0) * np.linalg.norm(F)
    if gravity:
        aug = arm.augmented
        g = pin.computeGeneralizedGravity(aug.model, aug.data, qa)
        tau, scale = tau - g[arm.passive_v], scale + np.abs(g).max()  # the weights' size
    names = [jt.name for jt in arm.robot.joints if jt.name in arm.passive
             for _ in range(jt.nv)]
    for name, t, sc in zip(names, tau, scale, strict=True):
        if abs(t) > BALANCE_RTOL * max(sc, 1e-300) and abs(t) > 0:
            what = "the wrench and the link weights leave" if gravity else "the wrench leaves"
            raise InvalidInputError(
                f"wrench: {what} a torque of {t:.6g} N·m (N if prismatic) on the passive joint "
                f"{name}: no equilibrium at this configuration (a passive joint carries no "
                "torque; static_equilibrium lets it move to one)")


def _bordered_scaling(N: np.ndarray, m: int) -> np.ndarray:
    """``d`` for ``diag(d) N diag(d)``, ``N = [[C_θ, B], [Dᵀ, S]]``: the compliance rows at a
    unit diagonal (m/N against rad/(N·m)), each passive row and column at most of unit size
    (its ``S_kk`` or its coupling to the scaled compliance rows), so that the screening
    measures the conditioning of the problem, not the mix of units of compliances (1e-6) and
    load stiffnesses (1e3). ``N⁻¹ = diag(d) (diag(d) N diag(d))⁻¹ diag(d)``."""
    d = diagonal_scaling(N[:m, :m])
    out = np.ones(N.shape[0])
    out[:m] = d
    for k in range(m, N.shape[0]):
        size = max(np.sqrt(abs(N[k, k])), float(np.linalg.norm(d * N[:m, k])),
                   float(np.linalg.norm(N[k, :m] * d)))
        out[k] = 1.0 / size if size > 0 else 1.0
    return out


def _hint(arm: FlexibleArm, equation: str) -> str:
    """The clause that says which stiffness has no finite value (the error's end)."""
    model = ("the virtual-joint model with the flexible links "
             + ", ".join(lk.name for lk in arm.links)) if arm.links else "the arm"
    return f"no finite Cartesian stiffness [G] {equation} of {model} at this configuration"


def zero_stiffness_directions(K: np.ndarray) -> np.ndarray:
    """An orthonormal basis (columns) of the null space of ``K``: singular values below
    ``ZERO_STIFFNESS_RTOL`` times the largest (none for a masked, non-finite ``K``)."""
    if not np.all(np.isfinite(K)):
        return np.zeros((K.shape[0], 0))
    U, s, Vt = np.linalg.svd(K)
    return Vt[s <= ZERO_STIFFNESS_RTOL * s[0]].T.copy()


# long: the assembly of one result from the augmented model's kinematics
def vjm_at(arm: FlexibleArm, qa: np.ndarray, k_theta: np.ndarray, F: np.ndarray, *,
           frame: str, space: str, gravity: bool, max_condition: float,
           singular: str = "raise", q: np.ndarray | None = None) -> VJMResult:
    """(145)/(142)/(147) at the augmented configuration ``qa`` (springs possibly deflected), the
    wrench ``F`` in ``frame`` (validated arrays): the functional core of :func:`vjm_stiffness`
    and :func:`vjm_stiffness_batch`."""
    aug, rows = arm.augmented, SPACE_ROWS[space]
    loaded = bool(F.any())
    J6, dJ6 = compute_kinematics(aug, qa, frame, hessian=loaded)
    J = J6[rows].copy()
    n = aug.nv
    Kg = geometric_stiffness_from(dJ6[rows], F) if loaded else np.zeros((n, n))
    dg = gravity_stiffness_from(aug, qa).copy() if gravity else None
    H = Kg if dg is None else Kg - dg
    K, d, DKD, *norms = arm.elastic(k_theta)
    equation = "(147)" if gravity else "(142)" if loaded else "(145)"
    C = None
    if arm.passive_v.size:
        _check_balanced(arm, J, F, qa, gravity)
        KC, bad = _with_passive(J, K - H, H, arm.elastic_v, arm.passive_v, max_condition,
                                arm.passive, singular)
    else:
        KC, C, bad = _elastic_only(J, H, d, DKD, norms, max_condition, singular,
                                   _hint(arm, equation))
    zero = (zero_stiffness_directions(KC) if arm.passive_v.size
            else np.zeros((KC.shape[0], 0)))
    return VJMResult(
        K=KC, J=J, k_theta=np.asarray(k_theta, dtype=float), k_g=Kg, k_gravity=dg, wrench=F,
        q=arm.robot_configuration(qa) if q is None else q, frame=frame, space=space,
        k_augmented=K, q_augmented=qa, coordinates=tuple(arm.coordinate_names),
        links=tuple(lk.name for lk in arm.links), passive=arm.passive, gravity=gravity,
        equation=equation, zero_stiffness_directions=zero, singular=bad,
        max_condition=max_condition, _compliance=C, tool=arm.tool, zero_length=arm.zero_length,
        stable=not (H.any() and scaled_lowest_eigenvalue(K - H) < -STABILITY_RTOL))


def _options(robot, space, frame, wrench_frame, gravity, max_condition, singular):
    space = check_option("space", robot.default_space if space is None else space, SPACES)
    check_frame("frame", frame)
    return (space, task_frame(frame, space), check_wrench_frame(wrench_frame, space),
            check_bool("gravity", gravity), check_max_condition(max_condition),
            check_singular(singular))


def vjm_stiffness(robot: Robot, q, k_theta, wrench=None, *, wrench_frame: Frame = WRENCH_FRAME,
                  frame: Frame = "body", space: Space | None = None, links=None, passive=(),
                  gravity: bool = False, max_condition: float = MAX_CONDITION,
                  singular: Singular = "raise") -> VJMResult:
    """The Cartesian stiffness of an arm with flexible links and passive joints ([G] Table III).

    Unloaded (no wrench, ``gravity=False``): (145). Loaded at ``q`` with zero spring deflection
    (the linearisation at the unloaded shape; :func:`stiffness_pin.static_equilibrium` gives
    the tangent at the deformed equilibrium): (142) with the wrench, (147) when
    ``gravity=True`` adds the link weights (URDF inertias, ``robot.model.gravity``).

    Parameters
    ----------
    robot, q, k_theta
        The robot, a configuration (nq) and ``K_θ`` of the robot's joints (scalar, nv values or
        (nv, nv)); the entries of the passive joints are ignored.
    wrench, wrench_frame
        ``F = [f; m]`` (se3) or the task force (translation, planar), given in
        ``wrench_frame`` (default world_aligned) and carried into ``frame`` at ``q``.
    frame, space
        The frame of the result (default body) and the task space (default: the robot's).
    links
        Link name → :class:`~stiffness_pin.flexible.beams.Beam` or a symmetric positive
        definite 6×6 stiffness in the virtual coordinates PX, PY, PZ, RX, RY, RZ
        (:mod:`stiffness_pin.equilibrium` says where the springs sit and how each link's mass
        is split across its spring); the entry ``"*"`` covers every link on the chain with a
        nonzero segment (named entries override it, zero-length links stay rigid:
        ``zero_length``), the entry ``"tool"`` makes the tool offset a spring (rigid without
        it: ``tool``).
    passive
        Joint names without stiffness; their ``J_q`` enters (145)/(142). The result's
        ``zero_stiffness_directions`` lists the directions they leave free.
    gravity, max_condition, singular
        The link weights (bool); the condition limit; ``"raise"`` (default), ``"pinv"`` or
        ``"mask"`` for a singular matrix (docs/conventions.md).

    Returns
    -------
    VJMResult

    Raises
    ------
    InvalidInputError
        A bad input, or a load that leaves a torque on a passive joint (no equilibrium there).
    SingularConfigurationError
        A singular matrix with ``singular="raise"``.
    UnstableEquilibriumError
        The tangent ``K − H`` has a negative stiffness (the rule of
        :func:`stiffness_pin.static_equilibrium`).
    """
    space, tf, wf, gravity, max_condition, singular = _options(
        robot, space, frame, wrench_frame, gravity, max_condition, singular)
    q = robot.check_configuration(q)
    m = SPACE_DIM[space]
    Kt = as_stiffness_matrix("k_theta", k_theta, robot.nv)
    F = np.zeros(m) if wrench is None else as_vector("wrench", wrench, m)
    arm = flexible_arm(robot, links, passive)
    if F.any() and wf != tf and space == "se3":  # as a stack of one: the rows of the batch
        R, p = tip_placements(robot, q[None])
        F = wrench_in_frame(F[None], R, p, wf, tf, space)[0]
    res = vjm_at(arm, arm.augmented_configuration(q), Kt, F, gravity=gravity, frame=tf,
                 space=space, max_condition=max_condition, q=q, singular=singular)
    if not res.stable:
        raise unstable_error(res.k_augmented - (res.k_g if res.k_gravity is None
                                                else res.k_g - res.k_gravity),
                             arm.passive, f"the loaded configuration ({res.equation})")
    return res


# long: the per-row loop with its masking
def vjm_stiffness_batch(robot: Robot, Q, k_theta, wrench=None, *,
                        wrench_frame: Frame = WRENCH_FRAME, frame: Frame = "body",
                        space: Space | None = None, mapping: str = "cct", links=None,
                        passive=(), gravity: bool = False, max_condition: float = MAX_CONDITION,
                        singular: Singular = "mask") -> BatchStiffnessResult:
    """:func:`vjm_stiffness` at every row of ``Q`` (N, nq), stacked.

    Parameters
    ----------
    robot, Q, k_theta
        The robot, the configurations (N, nq), ``K_θ`` shared by all rows.
    wrench, wrench_frame
        ``None``, one wrench ``(m,)`` for every row or ``(N, m)``, in ``wrench_frame``
        (validated: shape and finiteness, an :class:`InvalidInputError` naming ``wrench``).
    frame, space, links, passive, gravity, max_condition
        As for :func:`vjm_stiffness`.
    mapping
        Must be ``"cct"``: the load mapping the virtual-joint model generalises (so that the
        workspace map can sweep it, ``stiffness_map(..., evaluator=)``).
    singular
        ``"mask"`` (default): rows that are singular, or where passive joints leave the tip free
        (no finite compliance), are flagged in ``singular`` and filled with NaN; ``"raise"``;
        ``"pinv"``.

    Returns
    -------
    BatchStiffnessResult
        ``J`` the augmented task Jacobians, ``k_g`` their geometric stiffness, ``k_gravity``
        ``∂g/∂ξ`` (with the weights), ``wrench`` in ``frame``.
    """
    if mapping != "cct":
        raise InvalidInputError(f"the virtual-joint model is a load mapping: mapping must be "
                                f"'cct'; got {mapping!r}")
    space, tf, wf, gravity, max_condition, singular = _options(
        robot, space, frame, wrench_frame, gravity, max_condition, singular)
    Q = as_configurations(robot, Q)
    N, m = Q.shape[0], SPACE_DIM[space]
    Kt = as_stiffness_matrix("k_theta", k_theta, robot.nv)
    F = as_wrenches(wrench, N, m)
    if space == "se3" and wf != tf and F.any():
        R, p = tip_placements(robot, Q)
        F = wrench_in_frame(F, R, p, wf, tf, space)
    arm = flexible_arm(robot, links, passive)
    n = arm.augmented.nv
    K, C = np.full((N, m, m), np.nan), np.full((N, m, m), np.nan)
    J, Kg = np.empty((N, m, n)), np.zeros((N, n, n))
    G = np.zeros((N, n, n)) if gravity else None
    bad = np.zeros(N, dtype=bool)
    inner = "raise" if singular == "mask" else singular
    for i in range(N):
        qa = arm.augmented_configuration(Q[i])
        try:
            res = vjm_at(arm, qa, Kt, F[i], gravity=gravity, frame=tf, space=space,
                         max_condition=max_condition, q=Q[i], singular=inner)
            C[i] = res.compliance
        except (SingularConfigurationError, InvalidInputError):
            if singular != "mask":
                raise
            bad[i] = True
            J[i] = compute_kinematics(arm.augmented, qa, tf, hessian=False)[0][SPACE_ROWS[space]]
            continue
        K[i], J[i], Kg[i], bad[i] = res.K, res.J, res.k_g, res.singular
        if G is not None:
            G[i] = res.k_gravity
    return BatchStiffnessResult(K=K, J=J, k_g=Kg, wrench=F, singular=bad, mapping="vjm",
                                frame=tf, space=space, k_theta=Kt, policy=singular,
                                max_condition=max_condition, _compliance=C, k_gravity=G, Q=Q)
