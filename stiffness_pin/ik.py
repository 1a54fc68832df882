# long: the pose solver (limits, restarts, branches) and the task-target solvers of the closed
# paths share the kinematics pass, the settings checks and the placement parsing
"""Inverse kinematics of the tip on Pinocchio: full poses with joint limits, and task targets.

:func:`inverse_kinematics` solves a full tip pose (``pin.SE3`` or a (4, 4) homogeneous matrix)
by Levenberg–Marquardt on the pose error ``e = log6(M*⁻¹ M(q))`` (Pinocchio's ``log6``, the body
frame of the target), with the Jacobian of the error ``J_e = Jlog6(M*⁻¹ M(q)) J_body(q)`` and the
damped least-squares step ``Δq = −J_eᵀ (J_e J_eᵀ + μ I)⁻¹ e`` (μ = λ², adapted: divided by 10 on
a step that lowers ``|e|``, multiplied by 10 on one that does not), ``q ← q ⊕ Δq``
(``pin.integrate``: continuous joints stay on their circle) and a projection on the joint limits
(a joint at a limit whose step points out of the range leaves the step; continuous joints are
unbounded). Converged when ``‖e‖∞ ≤ tol`` (m and rad, default 1e-10). ``all_solutions=True``
runs the same solve from deterministic starts (a Halton sequence in the joint limits) and keeps
the distinct solutions (equal modulo 2π on the joints whose range spans a turn), sorted.

The damped least squares step is that of Wampler, "Manipulator inverse kinematic solutions based
on vector formulations and damped least-squares methods", IEEE Trans. SMC 16(1), 1986, and
Nakamura and Hanafusa, "Inverse kinematic solutions with singularity robustness for robot
manipulator control", J. Dyn. Syst. Meas. Control 108(3), 1986; the adaptive damping is
Levenberg–Marquardt's (Marquardt, SIAM J. Appl. Math. 11(2), 1963).

:func:`solve_task_position` (one target) and :func:`inverse_kinematics_path` (a sequence solved in
order with a secant warm start: the closed paths of [G] Sec. VI) solve a tip position on the
translation and planar spaces (world axes, the rows of ``space``) or a placement on se3, by
Newton ``J⁻¹ e`` for a square ``J``; for a redundant arm (``nv > m``) damped least squares
``Jᵀ (J Jᵀ + λ² I)⁻¹ e`` (λ = ``damping``) plus a full step towards ``q_start`` in the null space
of ``J``, until that step too is below the tolerance: the solution nearest ``q_start``, so ``q``
is a function of the target and a closed path of targets gives a closed joint path (plain
resolved rates would drift in the null space). These two do not look at the joint limits.

[G]: "A Geometric Framework for Stiffness Mappings of Compliant Robotic Systems on the Special
Euclidean Group" (docs/conventions.md).
"""

from __future__ import annotations

import math
import weakref
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin
from scipy.linalg.lapack import dgesv as _gesv
from scipy.linalg.lapack import dposv as _posv

from .errors import ConvergenceError, InvalidInputError, SingularConfigurationError
from .kinematics import compute_kinematics, task_frame
from .options import MAX_CONDITION, SPACE_DIM, SPACE_ROWS, SPACES, Frame, Space
from .robot import Robot
from .screening import condition_numbers
from .validation import as_float_array, check_bool, check_max_condition, check_option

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


def solve_task_position(robot: Robot, target, *, q_start=None, space: Space | None = None,
                        tol: float = TOLERANCE, max_iter: int = MAX_ITERATIONS,
                        damping: float = DAMPING) -> InverseKinematicsResult:
    """The configuration that puts the tip on ``target`` on the rows of ``space`` (one start).

    The task-space solve of the closed paths (a tip position on translation and the planar
    spaces); a full pose with joint limits, several branches and restarts is
    :func:`inverse_kinematics`.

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


# -- full poses: Levenberg–Marquardt with joint limits, one start or all branches --------------

#: converged when the pose error ``‖log6(M*⁻¹ M(q))‖∞`` is at most this (m and rad)
POSE_TOLERANCE = 1e-10
#: iterations of one start (accepted and rejected Levenberg–Marquardt steps)
POSE_MAX_ITERATIONS = 200
#: initial damping μ = λ² of the Levenberg–Marquardt step
POSE_DAMPING = 1e-3
#: deterministic starts (a Halton sequence in the joint limits) tried after ``q_seed``
STARTS = 64
#: two solutions whose joint coordinates differ by at most this (rad or m, each coordinate,
#: modulo 2π on joints whose range spans a full turn) are the same solution
SAME_SOLUTION = 1e-6
_MU_MIN, _MU_MAX = 1e-14, 1e12
#: a step that lowers |e|² by less than this fraction counts as a stall; that many stalls in a
#: row stop the start (a local minimum of the distance: out of reach, or held by a limit)
_STALL_DECREASE, _STALLS = 1e-9, 8
_AT_LIMIT = 1e-12
_LAST_ROW = np.array([0.0, 0.0, 0.0, 1.0])


@dataclass(frozen=True)
class PoseSolution:
    """One solution of :func:`inverse_kinematics`.

    ``q`` (nq,) inside the joint limits; ``pose_error`` (6,) the remaining
    ``log6(M*⁻¹ M(q))`` ``[v; ω]`` (m, rad; ``‖·‖∞ ≤ tol``); ``iterations`` the
    Levenberg–Marquardt steps of the start that found it; ``condition_number`` cond(J) of the
    tip Jacobian at ``q`` (2-norm).
    """

    q: np.ndarray
    pose_error: np.ndarray
    iterations: int
    condition_number: float

    def summary(self) -> dict:
        """Plain numbers: ``q``, ``pose_error`` (m, rad), its largest entry ``pose_error_max``,
        ``iterations``, ``condition_number``."""
        return {"q": [float(v) for v in self.q],
                "pose_error": [float(v) for v in self.pose_error],
                "pose_error_max": float(np.abs(self.pose_error).max()),
                "iterations": int(self.iterations),
                "condition_number": float(self.condition_number)}


class _Limits:
    """The joint limits of ``robot`` as index arrays: the bounded 1-coordinate joints (clamped)
    and the velocity coordinates whose range spans a turn (compared modulo 2π)."""

    def __init__(self, robot: Robot):
        bq, bv, lo, hi, wrap, fixed_wrap = [], [], [], [], np.zeros(robot.nv, bool), []
        for j in robot.joints:
            if j.nq == 1 and j.nv == 1:
                prismatic = j.type.startswith("JointModelP")
                if np.isfinite(j.lower) or np.isfinite(j.upper):
                    bq.append(j.idx_q)
                    bv.append(j.idx_v)
                    lo.append(j.lower)
                    hi.append(j.upper)
                if not prismatic and j.upper - j.lower >= 2 * np.pi - 1e-9:
                    wrap[j.idx_v] = True
                    fixed_wrap.append((j.idx_q, j.lower, j.upper))
            elif j.nq == 2 and j.nv == 1:  # continuous: (cos, sin)
                wrap[j.idx_v] = True
        self.bounded = bool(bq)
        every = bq == list(range(robot.nq)) and bv == list(range(robot.nv))
        # every coordinate bounded (the usual arm): slices, no gathering copies
        self.bq = slice(None) if every else np.array(bq, dtype=int)
        self.bv = slice(None) if every else np.array(bv, dtype=int)
        self.lo, self.hi = np.array(lo, dtype=float), np.array(hi, dtype=float)
        self.lo_in, self.hi_in = self.lo + _AT_LIMIT, self.hi - _AT_LIMIT
        self.wrap, self.fixed_wrap = wrap, fixed_wrap

    def clamp(self, q: np.ndarray) -> np.ndarray:
        if self.bounded:
            qb = q[self.bq]
            np.minimum(np.maximum(qb, self.lo, out=qb), self.hi, out=qb)
            q[self.bq] = qb
        return q

    def step(self, q: np.ndarray, Je: np.ndarray, e: np.ndarray, mu: float) -> np.ndarray:
        """``Δq = −J_eᵀ (J_e J_eᵀ + μ I)⁻¹ e`` without the columns of the joints held at a
        limit by the step (an active set: removed one round at a time)."""
        free = None
        for _ in range(Je.shape[1] + 1):
            Jf = Je if free is None else Je * free
            A = Jf @ Jf.T
            A.flat[::A.shape[0] + 1] += mu
            y, info = _posv(A, e)[1:]  # LAPACK Cholesky solve: numpy's solve costs ~10 µs
            dq = -(Jf.T @ (y if info == 0 else np.linalg.lstsq(A, e, rcond=None)[0]))
            if not self.bounded:
                return dq
            qb, dv = q[self.bq], dq[self.bv]
            held = ((qb <= self.lo_in) & (dv < 0)) | ((qb >= self.hi_in) & (dv > 0))
            if free is not None:
                held &= free[self.bv] > 0
            if not held.any():
                return dq
            if free is None:
                free = np.ones(Je.shape[1])
            free[np.arange(Je.shape[1])[self.bv][held]] = 0.0
        return dq

    def canonical(self, q: np.ndarray) -> np.ndarray:
        """``q`` with each joint that spans a turn at its angle nearest 0 (modulo 2π) inside
        the limits: one representative of the solutions equal modulo 2π."""
        q = q.copy()
        for iq, lo, hi in self.fixed_wrap:
            cands = q[iq] + 2 * np.pi * np.arange(-3, 4)
            cands = cands[(cands >= lo - _AT_LIMIT) & (cands <= hi + _AT_LIMIT)]
            if cands.size:
                q[iq] = np.clip(cands[np.argmin(np.abs(cands))], lo, hi)
        return q

    def same(self, model: pin.Model, qa: np.ndarray, qb: np.ndarray) -> bool:
        d = pin.difference(model, qa, qb)
        d = np.where(self.wrap, (d + np.pi) % (2 * np.pi) - np.pi, d)
        return bool(np.abs(d).max() <= SAME_SOLUTION)


_LIMITS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _limits(robot: Robot) -> _Limits:
    """The robot's :class:`_Limits`, built once per robot (a robot is immutable)."""
    limits = _LIMITS.get(robot)
    if limits is None:
        limits = _LIMITS[robot] = _Limits(robot)
    return limits


def _pose(pose) -> pin.SE3:
    """``pose`` as a ``pin.SE3``: a ``pin.SE3`` or a finite (4, 4) homogeneous matrix whose
    rotation block is orthonormal with determinant +1 (to 1e-9)."""
    if isinstance(pose, pin.SE3):
        R, p, last = pose.rotation, pose.translation, None
    else:
        M = as_float_array("pose", pose)
        if M.shape != (4, 4):
            raise InvalidInputError("pose must be a pin.SE3 or a (4, 4) homogeneous matrix; "
                                    f"got shape {M.shape}")
        R, p, last = M[:3, :3].copy(), M[:3, 3].copy(), M[3]
    if not (math.isfinite(R.sum()) and math.isfinite(p.sum())
            and (last is None or math.isfinite(last.sum()))):
        raise InvalidInputError("pose must be finite (a pin.SE3 or a (4, 4) matrix)")
    gram = R.T @ R
    gram.flat[::4] -= 1.0
    (a, b, c), (d, e, f), (g, h, i) = R.tolist()
    det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)
    if (np.abs(gram).max() > 1e-9 or det < 0
            or (last is not None and np.abs(last - _LAST_ROW).max() > 1e-12)):
        raise InvalidInputError("pose must be a rigid transformation: an orthonormal rotation "
                                "block (det +1, to 1e-9) and a last row [0, 0, 0, 1]")
    return pose if last is None else pin.SE3(R, p)


def _check_pose_settings(tol, max_iter, damping, starts) -> None:
    _check_settings(tol, max_iter, damping)
    if not damping > 0:
        raise InvalidInputError(f"damping must be a positive number; got {damping!r}")
    if isinstance(starts, bool) or not isinstance(starts, (int, np.integer)) or starts < 0:
        raise InvalidInputError(f"starts must be an integer >= 0; got {starts!r}")


def _error(robot: Robot, q: np.ndarray, target_inv: pin.SE3):
    """``(e, J_body, M*⁻¹ M(q))`` at ``q``: one pass of Pinocchio's kinematics."""
    J, _ = compute_kinematics(robot, q, "body", False)
    rel = target_inv * robot.data.oMf[robot.tip_id]
    return pin.log6(rel).vector, J, rel


def _levenberg_marquardt(robot: Robot, limits: _Limits, q: np.ndarray, target_inv: pin.SE3,
                         tol: float, max_iter: int, mu: float):
    """One start: ``(q, e, J, iterations, converged)`` (``q`` the best reached, ``e`` and the
    body Jacobian ``J`` there)."""
    model, vector = robot.model, robot.nq == robot.nv
    e, J, rel = _error(robot, q, target_inv)
    e2, stalls = float(e @ e), 0
    for it in range(max_iter):
        if np.abs(e).max() <= tol:
            return q, e, J, it, True
        dq = limits.step(q, pin.Jlog6(rel) @ J, e, mu)
        q_new = limits.clamp(q + dq if vector else pin.integrate(model, q, dq))
        e_new, J_new, rel_new = _error(robot, q_new, target_inv)
        e2_new = float(e_new @ e_new)
        if e2_new < e2:
            stalls = stalls + 1 if e2_new > (1.0 - _STALL_DECREASE) * e2 else 0
            q, e, J, rel, e2 = q_new, e_new, J_new, rel_new, e2_new
            mu = max(mu * 0.1, _MU_MIN)
        else:
            stalls, mu = stalls + 1, mu * 10.0
        if mu > _MU_MAX or stalls >= _STALLS:
            break
    return q, e, J, it + 1, bool(np.abs(e).max() <= tol)


def _primes(n: int) -> list[int]:
    out, k = [], 2
    while len(out) < n:
        if all(k % p for p in out):
            out.append(k)
        k += 1
    return out


def _halton(n: int, dim: int) -> np.ndarray:
    """Points 1..n of the Halton sequence in [0, 1)^dim (deterministic, low discrepancy)."""
    out = np.empty((n, dim))
    for d, base in enumerate(_primes(dim)):
        for i in range(n):
            f, r, k = 1.0, 0.0, i + 1
            while k:
                f /= base
                r += f * (k % base)
                k //= base
            out[i, d] = r
    return out


def _starts(robot: Robot, n: int) -> list[np.ndarray]:
    """``n`` deterministic starts: the Halton points mapped into the joint limits (±π where a
    joint is unbounded)."""
    if n == 0:
        return []
    lo, hi = robot.angle_limits()
    lo = np.where(np.isfinite(lo), lo, -np.pi)
    hi = np.where(np.isfinite(hi), hi, np.pi)
    return [robot.configuration_from_theta(lo + u * (hi - lo)) for u in _halton(n, robot.nv)]


def _distance(robot: Robot, q: np.ndarray, target: pin.SE3) -> tuple[float, float]:
    """The position distance (m) and the rotation angle (rad) from the tip at ``q`` to
    ``target``."""
    M = robot.tip_placement(q)
    rot = float(np.linalg.norm(pin.log3(target.rotation.T @ M.rotation)))
    return float(np.linalg.norm(M.translation - target.translation)), rot


def _unreachable(robot: Robot, target: pin.SE3, best, tried: int) -> ConvergenceError:
    q, e, it = best
    dist, angle = _distance(robot, q, target)
    err = ConvergenceError(
        f"inverse kinematics of {robot.name}: the pose is not reached from {tried} start(s) "
        f"within the joint limits; the closest tip is {dist:.6g} m and {angle:.6g} rad away "
        f"(pose error ‖log6‖∞ = {np.abs(e).max():.3g}): out of reach, or reachable only outside "
        "the limits", iterations=it, residual=float(np.abs(e).max()))
    err.distance = (dist, angle)
    err.q = q.copy()
    return err


def _solution(robot: Robot, q: np.ndarray, e: np.ndarray, J: np.ndarray,
              it: int) -> PoseSolution:
    cond = float(condition_numbers(J[None])[0])
    q.setflags(write=False)
    e.setflags(write=False)
    return PoseSolution(q, e, int(it), cond)


# long: the option checks, the local solve with its restarts and the branch collection
def inverse_kinematics(robot: Robot, pose, *, q_seed=None, all_solutions: bool = False,
                       tol: float = POSE_TOLERANCE, max_iter: int = POSE_MAX_ITERATIONS,
                       damping: float = POSE_DAMPING, starts: int = STARTS,
                       max_condition: float = MAX_CONDITION
                       ) -> PoseSolution | tuple[PoseSolution, ...]:
    """The configuration(s) that put the robot's tip frame at ``pose``, inside the joint limits.

    Levenberg–Marquardt on ``e = log6(M*⁻¹ M(q))`` with the step
    ``Δq = −J_eᵀ (J_e J_eᵀ + μ I)⁻¹ e``, ``J_e = Jlog6 · J_body`` (the module docstring),
    ``q ⊕ Δq`` then projected on the limits; converged when ``‖e‖∞ ≤ tol``.

    Parameters
    ----------
    robot:
        The robot; its tip frame (with its tool offset, if any) is placed.
    pose:
        The target placement of the tip frame in the world: ``pin.SE3`` or a (4, 4) homogeneous
        matrix.
    q_seed:
        The first start (nq,), default ``robot.q0``; clamped into the limits. With
        ``all_solutions=False`` the solution is the one this start converges to when it
        converges (a warm start keeps the branch), else the first of the ``starts``
        deterministic starts that converges.
    all_solutions:
        Run every start (``q_seed`` and the ``starts`` Halton points in the limits) and return
        the distinct solutions: equal when every joint coordinate agrees to
        :data:`SAME_SOLUTION` (modulo 2π on continuous joints and on joints whose range spans a
        full turn, which are returned at their angle nearest 0), sorted by their joint
        coordinates. The 8 branches of a UR arm at a generic pose; for a redundant arm a sample
        of its self-motion (one solution per start that lands elsewhere).
    tol, max_iter, damping:
        Tolerance on ``‖e‖∞`` (m and rad), Levenberg–Marquardt steps per start, initial damping
        μ = λ² of the step.
    starts:
        Deterministic starts after ``q_seed`` (0: ``q_seed`` only).
    max_condition:
        Largest accepted cond(J) of the tip Jacobian at a solution; a solution beyond is
        singular: skipped (the next start is tried, or dropped from ``all_solutions``).

    Returns
    -------
    PoseSolution or tuple of PoseSolution
        One solution, or with ``all_solutions=True`` the distinct ones (at least one).

    Raises
    ------
    ConvergenceError
        The pose is not reached from any start: out of reach, or reachable only outside the
        joint limits. The message gives the remaining distance (m and rad) of the closest tip;
        ``residual`` is its ``‖e‖∞``, ``distance`` the pair (m, rad), ``q`` the configuration.
    SingularConfigurationError
        Every solution found has cond(J) above ``max_condition``.
    InvalidInputError
        A bad ``pose``, ``q_seed`` or option (the message names it).
    """
    target = _pose(pose)
    _check_pose_settings(tol, max_iter, damping, starts)
    all_solutions = check_bool("all_solutions", all_solutions)
    max_condition = check_max_condition(max_condition)
    q = robot.q0.copy() if q_seed is None else robot.check_configuration(q_seed, "q_seed")
    if robot.nq != robot.nv:
        q = pin.normalize(robot.model, q)
    limits = _limits(robot)
    target_inv = target.inverse()
    found: list[PoseSolution] = []
    singular: list[float] = []
    best, tried = None, 0
    for k, q_start in enumerate([limits.clamp(q), *_starts(robot, starts)]):
        if k > 0 and found and not all_solutions:
            break
        tried += 1
        q_end, e, J, it, ok = _levenberg_marquardt(robot, limits, q_start, target_inv, tol,
                                                   max_iter, damping)
        if not ok:
            if best is None or np.abs(e).max() < np.abs(best[1]).max():
                best = (q_end, e, it)
            continue
        if all_solutions:
            q_end = limits.canonical(q_end)
            if any(limits.same(robot.model, q_end, s.q) for s in found):
                continue
            e, J, _ = _error(robot, q_end, target_inv)  # the same pose, to rounding
        sol = _solution(robot, q_end, e, J.copy(), it)
        if sol.condition_number > max_condition:
            singular.append(sol.condition_number)
            continue
        found.append(sol)
    if not found:
        if singular:
            raise SingularConfigurationError(
                f"inverse kinematics of {robot.name}: every solution found is singular "
                f"(cond(J) = {min(singular):.3g} > max_condition)", min(singular), max_condition)
        raise _unreachable(robot, target, best, tried)
    if not all_solutions:
        return found[0]
    theta = [np.round(robot.theta_from_configuration(s.q), 9) for s in found]
    order = sorted(range(len(found)), key=lambda i: tuple(theta[i]))
    return tuple(found[i] for i in order)


__all__ = ["DAMPING", "MAX_ITERATIONS", "POSE_DAMPING", "POSE_MAX_ITERATIONS", "POSE_TOLERANCE",
           "SAME_SOLUTION", "STARTS", "TOLERANCE", "InverseKinematicsPath",
           "InverseKinematicsResult", "PoseSolution", "inverse_kinematics",
           "inverse_kinematics_path", "solve_task_position"]
