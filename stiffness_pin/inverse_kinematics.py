"""Inverse kinematics of the tip: Newton / damped least squares on Pinocchio's frame Jacobian.

One target (:func:`inverse_kinematics`) or a sequence of targets solved in order with a secant
warm start (:func:`inverse_kinematics_path`, the closed paths of [G] Sec. VI). A target is a tip
position on the translation and planar spaces (world axes, the rows of ``space``) or a tip
placement (``pin.SE3`` or a (4, 4) homogeneous matrix) on se3, where the error is
``log6(M⁻¹ M*)`` in the body frame (Pinocchio's ``log6``).

Each iteration solves ``J dq = e`` on the rows of ``space``: Newton ``J⁻¹ e`` for a square ``J``;
for a redundant arm (``nv > m``) damped least squares ``Jᵀ (J Jᵀ + λ² I)⁻¹ e`` (λ = ``damping``)
plus a full step towards ``q_start`` in the null space of ``J``, until that step too is below the
tolerance: the solution nearest ``q_start``, so ``q`` is a function of the target and a closed
path of targets gives a closed joint path (plain resolved rates would drift in the null space).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin
from scipy.linalg.lapack import dgesv as _gesv

from .errors import ConvergenceError, InvalidInputError, SingularConfigurationError
from .kinematics import compute_kinematics, task_frame
from .options import SPACE_DIM, SPACE_ROWS, SPACES, Frame, Space
from .robot import Robot
from .validation import as_float_array, check_option

#: default tolerance on the tip error (m, or the norm of ``log6`` on se3)
TOLERANCE = 1e-12
#: default Newton iterations per target
MAX_ITERATIONS = 50
#: default damping λ of the least-squares step of a redundant arm
DAMPING = 1e-9


@dataclass(frozen=True)
class InverseKinematicsResult:
    """One solved target: the configuration ``q`` (nq,), the final error norm ``residual`` and
    the Newton ``iterations`` spent, on ``space``."""

    q: np.ndarray
    residual: float
    iterations: int
    space: str

    def summary(self) -> dict:
        """Plain numbers: ``q``, ``residual``, ``iterations``, ``space``."""
        return {"q": [float(v) for v in self.q], "residual": self.residual,
                "iterations": self.iterations, "space": self.space}


@dataclass(frozen=True)
class InverseKinematicsPath:
    """Targets solved in order: ``Q`` (P, nq), ``residual`` (P,) and ``iterations`` (P,).

    With ``jacobian_frame``, ``J`` (P, m, nv) and ``dJ`` (P, m, nv, nv) (``dJ[:, :, j, k] =
    ∂J[:, j]/∂θ^k``, Pinocchio's kinematic Hessian) on the rows of ``space`` in ``frame`` (the
    task frame: ``jacobian_frame`` on se3, world_aligned otherwise); else ``None``.
    """

    Q: np.ndarray
    residual: np.ndarray
    iterations: np.ndarray
    space: str
    frame: str | None = None
    J: np.ndarray | None = field(default=None, repr=False)
    dJ: np.ndarray | None = field(default=None, repr=False)

    def summary(self) -> dict:
        """Plain numbers: the number of targets, the largest residual and iteration count."""
        return {"points": int(self.Q.shape[0]), "space": self.space, "frame": self.frame,
                "residual_max": float(self.residual.max()),
                "iterations_max": int(self.iterations.max())}


def _check_settings(tol, max_iter, damping) -> None:
    if not (isinstance(tol, (int, float, np.floating)) and np.isfinite(tol) and tol > 0):
        raise InvalidInputError(f"tol must be a positive number; got {tol!r}")
    if isinstance(max_iter, bool) or not isinstance(max_iter, (int, np.integer)) or max_iter < 1:
        raise InvalidInputError(f"max_iter must be an integer >= 1; got {max_iter!r}")
    if not (isinstance(damping, (int, float, np.floating)) and np.isfinite(damping)
            and damping >= 0):
        raise InvalidInputError(f"damping must be a non-negative number; got {damping!r}")


def _placement(target, name: str) -> pin.SE3:
    if isinstance(target, pin.SE3):
        return target
    M = as_float_array(name, target)
    if M.shape != (4, 4) or not np.isfinite(M).all():
        raise InvalidInputError(f"{name} must be a pin.SE3 or a finite (4, 4) homogeneous matrix "
                                f"on space 'se3'; got shape {M.shape}")
    return pin.SE3(M[:3, :3].copy(), M[:3, 3].copy())


def _targets(targets, space: str):
    """The targets as a list of ``pin.SE3`` (se3) or a (P, m) array of positions."""
    if space == "se3":
        if isinstance(targets, pin.SE3):
            raise InvalidInputError("targets must be a sequence of placements, not one pin.SE3")
        return [_placement(t, f"targets[{i}]") for i, t in enumerate(targets)]
    m = SPACE_DIM[space]
    pts = as_float_array("targets", targets)
    if pts.ndim != 2 or pts.shape[1] != m or not np.isfinite(pts).all():
        raise InvalidInputError(f"targets must be a finite (P, {m}) array of tip positions on "
                                f"space {space!r} (world axes); got shape {pts.shape}")
    return pts


def _newton_step(J: np.ndarray, err: np.ndarray, damping: float) -> np.ndarray:
    """``J⁻¹ e`` for a square ``J``, damped least squares ``Jᵀ (J Jᵀ + λ² I)⁻¹ e`` else."""
    m, n = J.shape
    if m == n:
        x, info = _gesv(J, err)[2:]  # LAPACK directly: numpy's solve costs ~10 µs per call here
        if info != 0:
            raise SingularConfigurationError(
                "singular Jacobian in the inverse kinematics (exactly singular: no Newton step)",
                float("inf"), float("inf"))
        return x
    return J.T @ np.linalg.solve(J @ J.T + damping**2 * np.eye(m), err)


class _Solver:
    """The iteration shared by one target and a path (state: the robot, space, tolerances)."""

    def __init__(self, robot: Robot, space: str, q_ref: np.ndarray, tol: float, max_iter: int,
                 damping: float, keep_frame: str | None):
        self.robot, self.space, self.q_ref = robot, space, q_ref
        self.tol2, self.max_iter, self.damping = tol * tol, max_iter, damping
        self.pose = space == "se3"
        self.ik_frame = "body" if self.pose else "world_aligned"
        self.rows = SPACE_ROWS[space]
        self.redundant = robot.nv > SPACE_DIM[space]
        self.vector_joints = robot.nq == robot.nv  # revolute/prismatic: integrate is addition
        self.null_tol2 = max(tol, 1e-10) ** 2      # the null-space iteration converges linearly
        self.keep_frame = keep_frame
        # the Hessian is requested from the second iteration on when its frame is the IK frame:
        # the predictor is usually corrected by one step, so the evaluation that confirms
        # convergence is also the one whose J, dJ are kept (two Pinocchio passes per point)
        self.same = keep_frame == self.ik_frame

    def error(self, target) -> np.ndarray:
        M = self.robot.data.oMf[self.robot.tip_id]
        if self.pose:
            return pin.log6(M.actInv(target)).vector
        return target - M.translation[self.rows]

    def solve(self, q: np.ndarray, target, where: str):
        """``(q, residual, iterations, J6, dJ6)``; ``dJ6`` is ``None`` unless it was computed."""
        robot, model = self.robot, self.robot.model
        for it in range(self.max_iter):
            J6, dJ6 = compute_kinematics(robot, q, self.ik_frame, self.same and it > 0)
            err = self.error(target)
            e2 = float(err @ err)
            Jt = J6[self.rows]
            if self.redundant:
                pull = pin.difference(model, q, self.q_ref)
                null = pull - _newton_step(Jt, Jt @ pull, self.damping)
                if e2 <= self.tol2 and null @ null <= self.null_tol2:
                    return q, float(np.sqrt(e2)), it, J6, dJ6
                dq = _newton_step(Jt, err, self.damping) + null
            elif e2 <= self.tol2:
                return q, float(np.sqrt(e2)), it, J6, dJ6
            else:
                dq = _newton_step(Jt, err, self.damping)
            q = q + dq if self.vector_joints else pin.integrate(model, q, dq)
        raise ConvergenceError(
            f"inverse kinematics did not converge {where} (residual {np.sqrt(e2):.3g} after "
            f"{self.max_iter} iterations): the target is out of reach or at a singularity; try "
            "another target, start or q0", iterations=self.max_iter, residual=float(np.sqrt(e2)))


def _start(robot: Robot, q_start, space, tol, max_iter, damping) -> tuple[np.ndarray, str]:
    space = robot.default_space if space is None else space
    check_option("space", space, SPACES)
    _check_settings(tol, max_iter, damping)
    q = robot.q0.copy() if q_start is None else robot.check_configuration(q_start, "q_start")
    return q, space


def inverse_kinematics(robot: Robot, target, *, q_start=None, space: Space | None = None,
                       tol: float = TOLERANCE, max_iter: int = MAX_ITERATIONS,
                       damping: float = DAMPING) -> InverseKinematicsResult:
    """The configuration that puts the tip on ``target``.

    Parameters
    ----------
    robot:
        The robot.
    target:
        A tip position (length m, world axes: the rows of ``space``) on translation and the planar
        spaces; a tip placement (``pin.SE3`` or (4, 4) homogeneous matrix) on se3.
    q_start:
        The configuration (nq,) the iteration starts from and, for a redundant arm, the one the
        solution is nearest to; default ``robot.q0``.
    space:
        The task space; default ``robot.default_space``.
    tol, max_iter, damping:
        Tolerance on the error norm (m, or ``|log6|``), iterations, and the damping λ of the
        least-squares step of a redundant arm.

    Returns
    -------
    InverseKinematicsResult

    Raises
    ------
    ConvergenceError
        No convergence within ``max_iter`` iterations (out of reach, a singularity).
    SingularConfigurationError
        An exactly singular square Jacobian (no Newton step exists).
    InvalidInputError
        A bad target, start, space or setting.
    """
    q, space = _start(robot, q_start, space, tol, max_iter, damping)
    goal = _placement(target, "target") if space == "se3" else _targets([target], space)[0]
    q, res, it, _, _ = _Solver(robot, space, q.copy(), tol, max_iter, damping, None).solve(
        q, goal, "at the target")
    return InverseKinematicsResult(q.copy(), res, it, space)


def _secant(model: pin.Model, q_prev2: np.ndarray, q_prev: np.ndarray,
            vector_joints: bool) -> np.ndarray:
    """The warm start of the next point: ``q_{i-1}`` plus the last step ``q_{i-1} ⊖ q_{i-2}``."""
    if vector_joints:
        return 2.0 * q_prev - q_prev2
    return pin.integrate(model, q_prev, pin.difference(model, q_prev2, q_prev))


# long: the path loop with its optional Jacobian collection and progress reports
def inverse_kinematics_path(robot: Robot, targets: Sequence, *, q_start=None,
                            space: Space | None = None, jacobian_frame: Frame | None = None,
                            tol: float = TOLERANCE, max_iter: int = MAX_ITERATIONS,
                            damping: float = DAMPING,
                            progress: Callable[[int], None] | None = None
                            ) -> InverseKinematicsPath:
    """Solve ``targets`` in order, each warm-started from the two previous solutions.

    Point 0 starts from ``q_start`` (default ``robot.q0``), point 1 from point 0, then each from
    the secant extrapolation ``q_{i-1} ⊕ (q_{i-1} ⊖ q_{i-2})``. Targets, ``space``, ``tol``,
    ``max_iter`` and ``damping`` as in :func:`inverse_kinematics` (a (P, m) array of positions, or
    a sequence of placements on se3); a redundant arm takes at every point the solution nearest
    ``q_start``.

    Parameters
    ----------
    jacobian_frame:
        Also keep ``J`` and ``dJ`` at every solution, in this frame (on se3; world_aligned
        otherwise); ``None``: do not.
    progress:
        Called with the number of points solved (about every 1 %) and at the end.

    Returns
    -------
    InverseKinematicsPath

    Raises
    ------
    ConvergenceError
        A point that does not converge (the message names it).
    """
    q, space = _start(robot, q_start, space, tol, max_iter, damping)
    goals = _targets(targets, space)
    P, n, m = len(goals), robot.nv, SPACE_DIM[space]
    keep = None if jacobian_frame is None else task_frame(jacobian_frame, space)
    solver = _Solver(robot, space, q.copy(), tol, max_iter, damping, keep)
    Q = np.empty((P, robot.nq))
    residual, iterations = np.empty(P), np.empty(P, dtype=int)
    J = np.empty((P, m, n)) if keep else None
    dJ = np.empty((P, m, n, n)) if keep else None
    every = max(1, P // 100)
    for i in range(P):
        if progress is not None and i % every == 0:
            progress(i)
        if i >= 2:
            q = _secant(robot.model, Q[i - 2], Q[i - 1], solver.vector_joints)
        q, residual[i], iterations[i], J6, dJ6 = solver.solve(q, goals[i],
                                                              f"at path point {i} of {P}")
        Q[i] = q
        if keep:
            if dJ6 is None:
                J6, dJ6 = compute_kinematics(robot, q, keep, True)
            J[i] = J6[solver.rows]
            dJ[i] = dJ6[solver.rows]
    if progress is not None:
        progress(P)
    return InverseKinematicsPath(Q, residual, iterations, space, keep, J, dJ)


__all__ = ["DAMPING", "MAX_ITERATIONS", "TOLERANCE", "InverseKinematicsPath",
           "InverseKinematicsResult", "inverse_kinematics", "inverse_kinematics_path"]
