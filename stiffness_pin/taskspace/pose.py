"""Stiffness at a tool pose: every inverse-kinematics solution, every rotation about a free axis.

A task gives a tool placement ``M`` (world frame) and a force ``f`` on the tool (world axes, a
dead load at the tool point). The index of a configuration ``q`` that reaches ``M`` is the
compliance along the force ([G] (32) mapped to the tool point)::

    c(q) = fᵀ C_tt(q) f / |f|²        (m/N; smaller is stiffer)

with ``C_tt`` the translational block of the Cartesian compliance ``C = K_C⁻¹`` in world_aligned
axes (the force-only translational compliance: the tool is free to rotate). ``C`` is the CCT
compliance [G] (32) under the task wrench at the unloaded configuration
(:func:`stiffness_pin.cartesian_stiffness`, with ``∂g/∂q`` when ``gravity``); with flexible
``links`` it is the tangent compliance of the loaded equilibrium on the augmented model
([G] (142)/(147), :func:`stiffness_pin.static_equilibrium`). The predicted deflection is always
the nonlinear equilibrium (:func:`stiffness_pin.static_equilibrium`): the tool point's
translation (m, world axes) under the wrench, and the link weights with ``gravity``.

A **free axis** (the spindle axis of a milling tool, about which the task does not care) makes
the target a family ``M · exp(φ â)``, φ on a grid of ``samples`` values from ``0`` (the given
orientation) around the circle; every inverse-kinematics branch at every φ is a candidate, and the
best one has the smallest ``c``, ties broken by the larger distance to the joint limits.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from ..equilibrium import static_equilibrium
from ..errors import (
    ConvergenceError,
    InvalidInputError,
    SingularConfigurationError,
    UnstableEquilibriumError,
)
from ..ik import inverse_kinematics
from ..kinematics import task_jacobian
from ..mappings import cartesian_stiffness
from ..options import MAX_CONDITION, WRENCH_FRAME, Frame
from ..robot import Robot
from ..screening import condition_number
from ..validation import (
    as_float_array,
    as_stiffness_matrix,
    check_bool,
    check_finite,
    check_max_condition,
)
from .options import FREE_AXES, SAMPLES

#: relative tolerance under which two indices tie (then the joint-limit margin decides)
TIE_RTOL = 1e-9
#: largest joint step (rad) between a warm start and its solution on the same branch
BRANCH_STEP = 1.0
#: tolerance on a rotation matrix given as a pose (orthonormal, det +1)
ROTATION_TOL = 1e-9
#: the failures that make a candidate infeasible (IK, a singular Jacobian, a buckled arm)
CANDIDATE_ERRORS = (ConvergenceError, SingularConfigurationError, UnstableEquilibriumError)


# -- inputs ---------------------------------------------------------------------------------------

def as_placement(pose, name: str = "pose") -> pin.SE3:
    """``pose`` (a ``pin.SE3`` or a (4, 4) homogeneous matrix) as a checked ``pin.SE3``."""
    if isinstance(pose, pin.SE3):
        R, p = pose.rotation, pose.translation
    else:
        M = as_float_array(name, pose)
        if M.shape != (4, 4):
            raise InvalidInputError(f"{name} must be a pin.SE3 or a (4, 4) homogeneous matrix; "
                                    f"got shape {M.shape}")
        check_finite(name, M)
        if not np.allclose(M[3], [0, 0, 0, 1], atol=ROTATION_TOL, rtol=0):
            raise InvalidInputError(f"{name}: the last row of a homogeneous matrix is 0, 0, 0, 1")
        R, p = M[:3, :3], M[:3, 3]
    err = np.abs(R.T @ R - np.eye(3)).max()
    if not np.isfinite(err) or err > ROTATION_TOL or np.linalg.det(R) < 0:
        raise InvalidInputError(f"{name}: the rotation is not orthonormal with determinant +1 "
                                f"(|RᵀR − I| = {err:.3g})")
    return pin.SE3(np.array(R, dtype=float), np.array(p, dtype=float))


def task_wrench(wrench, wrench_frame: str, name: str = "wrench") -> np.ndarray:
    """The task load as a (6,) wrench ``[f; m]`` in world_aligned axes: a force (3,) on the tool
    or a wrench (6,); the force must not be zero (the index needs its direction)."""
    if wrench_frame != WRENCH_FRAME:
        raise InvalidInputError(f"wrench_frame must be {WRENCH_FRAME!r} for a task load (a "
                                f"force on the tool in world axes, a dead load); got "
                                f"{wrench_frame!r}")
    if wrench is None:
        raise InvalidInputError(f"{name}: a task needs a force on the tool (the index c = fᵀ "
                                "C_tt f / |f|² is along it)")
    W = as_float_array(name, wrench)
    if W.ndim != 1 or W.shape[0] not in (3, 6):
        raise InvalidInputError(f"{name} must be a force (3,) or a wrench [f; m] (6,) in world "
                                f"axes; got shape {W.shape}")
    W = np.r_[check_finite(name, W), np.zeros(6 - W.shape[0])]
    if not np.linalg.norm(W[:3]) > 0:
        raise InvalidInputError(f"{name}: the force is zero (the index c = fᵀ C_tt f / |f|² "
                                "needs a direction)")
    return W


def check_free_axis(free_axis) -> str | None:
    if free_axis is None:
        return None
    if free_axis not in FREE_AXES:
        raise InvalidInputError(f"free_axis must be None or one of {', '.join(FREE_AXES)} (an "
                                f"axis of the tool frame); got {free_axis!r}")
    return free_axis


def check_samples(samples, free_axis) -> int:
    if isinstance(samples, bool) or not isinstance(samples, (int, np.integer)) or samples < 1:
        raise InvalidInputError(f"samples must be an integer >= 1; got {samples!r}")
    return 1 if free_axis is None else int(samples)


def phi_grid(samples: int) -> np.ndarray:
    """``samples`` rotations ``2π j / samples`` wrapped to ``(−π, π]``: sample 0 is ``φ = 0``
    (the given orientation)."""
    phi = 2.0 * np.pi * np.arange(samples) / samples
    return np.where(phi > np.pi, phi - 2.0 * np.pi, phi)


def rotated(M: pin.SE3, phi: float, free_axis: str | None) -> pin.SE3:
    """``M · exp(φ â)``: the target turned by ``phi`` about its own axis ``free_axis``."""
    if free_axis is None or phi == 0.0:
        return M
    w = np.zeros(3)
    w[FREE_AXES.index(free_axis)] = phi
    return M * pin.SE3(pin.exp3(w), np.zeros(3))


def require_redundancy(robot: Robot, q: np.ndarray, M: pin.SE3, free_axis: str | None) -> None:
    """Refuse a free axis that gives nothing to choose: fewer than six joints, or a tool axis that
    is one joint's axis through the tool point (turning about it turns only that joint, and the
    arm and its compliance stay the same)."""
    if free_axis is None:
        return
    if robot.nv < 6:
        raise InvalidInputError(f"free_axis {free_axis!r}: {robot.name} has {robot.nv} joints, "
                                "fewer than the 6 of a pose: no redundancy to use (give no free "
                                "axis)")
    axis = M.rotation[:, FREE_AXES.index(free_axis)]
    J = task_jacobian(robot, q, frame="world_aligned", space="se3")
    dq = np.linalg.lstsq(J, np.r_[np.zeros(3), axis], rcond=None)[0]
    moving = np.flatnonzero(np.abs(dq) > 1e-6 * np.abs(dq).max())
    if moving.size == 1:
        raise InvalidInputError(
            f"free_axis {free_axis!r}: the tool's {free_axis} axis is the axis of joint "
            f"{robot.joint_names[moving[0]]} through the tool point; turning about it turns only "
            "that joint, so there is no redundancy to use (mount the tool off that axis with a "
            "TCP, or give no free axis)")


def joint_limit_margin(robot: Robot, q: np.ndarray) -> float:
    """The smallest distance (rad or m) of ``q``'s coordinates to their joint limits (negative
    outside)."""
    theta = robot.theta_from_configuration(q)
    lo, hi = robot.angle_limits()
    return float(np.min(np.minimum(theta - lo, hi - theta)))


# -- the index ------------------------------------------------------------------------------------

def compliance_block(robot: Robot, q, k_theta, W, *, links=None, gravity: bool = False,
                     max_condition: float = MAX_CONDITION) -> tuple[np.ndarray, float]:
    """``(C_tt (3, 3), cond(J))`` at ``q`` under ``W`` (world_aligned axes at the tool point):
    the CCT compliance [G] (32) (rigid links), or the equilibrium's tangent compliance with
    ``links`` ([G] (142)/(147)). Raises :class:`SingularConfigurationError` past
    ``max_condition``."""
    if links is None:
        res = cartesian_stiffness(robot, q, k_theta, W, wrench_frame="world_aligned",
                                  frame="world_aligned", space="se3", gravity=gravity,
                                  max_condition=max_condition)
        return res.compliance[:3, :3], res.condition_number
    J = task_jacobian(robot, q, frame="world_aligned", space="se3")
    cond = condition_number(J)
    if not cond <= max_condition:
        raise SingularConfigurationError(
            f"the tool Jacobian's condition number {cond:.3g} exceeds max_condition "
            f"{max_condition:.3g}", cond, max_condition)
    eq = static_equilibrium(robot, q, k_theta, W, wrench_frame="world_aligned",
                            frame="world_aligned", space="se3", links=links, gravity=gravity,
                            max_condition=max_condition)
    return eq.compliance[:3, :3], cond


def along(C: np.ndarray, f: np.ndarray) -> float:
    """``fᵀ C f / |f|²``."""
    return float(f @ C @ f / (f @ f))


def loaded_deflection(robot: Robot, q, k_theta, W, *, links=None, gravity: bool = False,
                      max_condition: float = MAX_CONDITION):
    """The equilibrium under ``W`` (dead load, world axes) and the weights with ``gravity``
    (:func:`stiffness_pin.static_equilibrium`, results in world_aligned axes)."""
    return static_equilibrium(robot, q, k_theta, W, wrench_frame="world_aligned",
                              frame="world_aligned", space="se3", links=links, gravity=gravity,
                              max_condition=max_condition)


# -- the result -----------------------------------------------------------------------------------

@dataclass(frozen=True)
class PoseCandidate:
    """One configuration that reaches the (turned) target: ``q`` (nq), the IK ``pose_error``
    (6, ``log6``), ``iterations``, the rotation ``phi`` (rad) about the free axis, the index
    ``compliance_along_force`` (m/N), ``compliance`` (C_tt, 3×3, m/N, world axes), the
    ``condition_number`` of J, the ``joint_limit_margin`` (rad), and from the equilibrium the
    ``deflection`` (m, world axes, the tool point's translation) and ``rotation`` (rad, world
    axes)."""

    q: np.ndarray
    pose_error: np.ndarray
    iterations: int
    phi: float
    compliance_along_force: float
    compliance: np.ndarray
    condition_number: float
    joint_limit_margin: float
    deflection: np.ndarray
    rotation: np.ndarray

    def summary(self) -> dict:
        """Plain numbers (the ``solutions`` entries of ``stiffness-pin pose --format json``)."""
        return {"q": self.q.tolist(), "pose_error": self.pose_error.tolist(),
                "iterations": int(self.iterations), "phi": float(self.phi),
                "compliance_along_force": self.compliance_along_force,
                "stiffness_along_force": 1.0 / self.compliance_along_force,
                "compliance": self.compliance.tolist(),
                "condition_number": self.condition_number,
                "joint_limit_margin": self.joint_limit_margin,
                "deflection": self.deflection.tolist(),
                "deflection_norm": float(np.linalg.norm(self.deflection)),
                "rotation": self.rotation.tolist()}


@dataclass(frozen=True)
class PoseStiffness:
    """The candidates at one target, best first by index (``candidates``), with the target
    ``pose`` (4×4), the ``wrench`` (6, world axes), ``free_axis``, ``samples``, ``phi`` (the
    grid), ``gravity``, ``links`` (names) and ``max_condition``; ``best`` is ``candidates[0]``."""

    pose: np.ndarray
    wrench: np.ndarray
    free_axis: str | None
    samples: int
    phi: np.ndarray
    candidates: tuple[PoseCandidate, ...]
    gravity: bool = False
    links: tuple[str, ...] = ()
    max_condition: float = MAX_CONDITION
    infeasible: int = field(default=0)

    @property
    def best(self) -> PoseCandidate:
        return self.candidates[0]

    def summary(self) -> dict:
        """Plain numbers: what ``stiffness-pin pose --format json`` prints (with the robot)."""
        return {"pose": self.pose.tolist(), "wrench": self.wrench.tolist(),
                "wrench_frame": "world_aligned", "free_axis": self.free_axis,
                "samples": self.samples, "gravity": self.gravity, "links": list(self.links),
                "max_condition": self.max_condition, "infeasible": self.infeasible,
                "best": 0, "solutions": [c.summary() for c in self.candidates],
                "units": POSE_UNITS}


POSE_UNITS = {"q": "rad (revolute), m (prismatic)", "pose_error": "m, rad (log6)", "phi": "rad",
              "compliance_along_force": "m/N", "stiffness_along_force": "N/m",
              "compliance": "m/N", "deflection": "m (world axes)", "rotation": "rad (world axes)",
              "joint_limit_margin": "rad (revolute), m (prismatic)", "wrench": "N, N·m"}


def rank(candidates: list[PoseCandidate]) -> list[PoseCandidate]:
    """Best first: the smallest index, ties (relative :data:`TIE_RTOL`) by the larger
    joint-limit margin."""
    if not candidates:
        return []
    c_min = min(c.compliance_along_force for c in candidates)
    tied = [c for c in candidates if c.compliance_along_force <= c_min * (1 + TIE_RTOL)]
    first = max(tied, key=lambda c: c.joint_limit_margin)
    rest = sorted((c for c in candidates if c is not first),
                  key=lambda c: (c.compliance_along_force, -c.joint_limit_margin))
    return [first, *rest]


def _evaluate(robot, result, phi, Kt, W, options) -> PoseCandidate | None:
    q = np.asarray(result.q, dtype=float)
    margin = joint_limit_margin(robot, q)
    if margin < -1e-9:
        return None
    try:
        C, cond = compliance_block(robot, q, Kt, W, **options)
        eq = loaded_deflection(robot, q, Kt, W, **options)
    except CANDIDATE_ERRORS:
        return None
    return PoseCandidate(q=q.copy(), pose_error=np.asarray(result.pose_error, dtype=float),
                         iterations=int(result.iterations), phi=float(phi),
                         compliance_along_force=along(C, W[:3]), compliance=C,
                         condition_number=cond, joint_limit_margin=margin,
                         deflection=np.asarray(eq.tip_translation, dtype=float),
                         rotation=np.asarray(eq.tip_rotation, dtype=float))


def pose_stiffness(robot: Robot, pose, k_theta, wrench, *, wrench_frame: Frame = WRENCH_FRAME,
                   free_axis: str | None = None, samples: int = SAMPLES, links=None,
                   gravity: bool = False, max_condition: float = MAX_CONDITION,
                   q_seed=None) -> PoseStiffness:
    """Every configuration that reaches ``pose`` (every IK branch, every rotation about
    ``free_axis``), with its compliance along the force and its loaded deflection.

    Parameters
    ----------
    robot, pose
        The robot (its tip frame is the tool) and the tool's target placement (``pin.SE3`` or
        (4, 4), world frame).
    k_theta
        The joint stiffness (scalar, (nv,) or (nv, nv)).
    wrench
        The force on the tool (3,) or the wrench ``[f; m]`` (6,), world axes at the tool point
        (a dead load); the force must not be zero.
    wrench_frame
        ``"world_aligned"`` (the only frame of a task load).
    free_axis, samples
        An axis of the tool frame (``"x"``, ``"y"``, ``"z"``) about which the target may turn,
        on a grid of ``samples`` rotations from 0; ``None``: the orientation is fixed.
    links, gravity
        Flexible links and the link weights, in the index and the deflection (as
        :func:`stiffness_pin.static_equilibrium`).
    max_condition
        A candidate whose Jacobian (or compliance solve) exceeds it is dropped (the singularity
        guard).
    q_seed
        Where the inverse kinematics starts its multi-start (default the robot's ``q0``).

    Returns
    -------
    PoseStiffness
        The feasible candidates, best first.

    Raises
    ------
    ConvergenceError
        The pose is out of reach (``residual``: the remaining distance), or no candidate is
        feasible (joint limits, singular).
    InvalidInputError
        A bad pose, load, free axis (one with no redundancy to use) or option.
    """
    M = as_placement(pose)
    W = task_wrench(wrench, wrench_frame)
    free_axis = check_free_axis(free_axis)
    samples = check_samples(samples, free_axis)
    options = {"links": links, "gravity": check_bool("gravity", gravity),
               "max_condition": check_max_condition(max_condition)}
    Kt = as_stiffness_matrix("k_theta", k_theta, robot.nv)
    seed = robot.q0 if q_seed is None else robot.check_configuration(q_seed, "q_seed")
    phis = phi_grid(samples)
    found, infeasible, residual, checked = [], 0, np.inf, False
    for phi in phis:
        target = rotated(M, float(phi), free_axis)
        try:
            results = inverse_kinematics(robot, target, q_seed=seed, all_solutions=True,
                                         max_condition=options["max_condition"])
        except ConvergenceError as exc:
            residual = min(residual, getattr(exc, "residual", np.inf) or np.inf)
            continue
        for res in results:
            if not checked:
                require_redundancy(robot, np.asarray(res.q, dtype=float), target, free_axis)
                checked = True
            cand = _evaluate(robot, res, phi, Kt, W, options)
            infeasible += cand is None
            if cand is not None:
                found.append(cand)
    if not found:
        raise ConvergenceError(
            f"no configuration reaches the pose within the joint limits and max_condition "
            f"({infeasible} solutions dropped; remaining distance {residual:.3g})",
            residual=float(residual))
    return PoseStiffness(pose=M.homogeneous.copy(), wrench=W, free_axis=free_axis,
                         samples=samples, phi=phis, candidates=tuple(rank(found)),
                         gravity=options["gravity"], links=tuple(sorted(links or ())),
                         max_condition=options["max_condition"], infeasible=infeasible)


__all__ = ["FREE_AXES", "SAMPLES", "PoseCandidate", "PoseStiffness", "as_placement",
           "joint_limit_margin", "phi_grid", "pose_stiffness", "rank", "rotated"]
