"""Stiffness along a path of tool poses: the posture chosen over the whole path, the predicted
deflection, the compensated commands.

**States.** At every point ``i`` the target ``M_i`` turned by each φ of the grid about the free
axis (``M_i · exp(φ â)``, :mod:`.pose`) is solved on every inverse-kinematics branch found at the
first point; each solve is warm-started from the same (φ, branch) at the previous point (the
secant of the two previous points once available), else from the neighbouring φ, and a solution
that leaves its branch (a joint step above :data:`~.pose.BRANCH_STEP`), comes closer to a joint
limit than :data:`LIMIT_MARGIN` or exceeds ``max_condition`` is infeasible. Each feasible state
has the index ``c_i = fᵀ C_tt f / |f|²`` (:func:`.pose.compliance_block`).

**Three strategies**, side by side, on one branch (the branch with the best planned objective,
unless ``branch`` names one or ``"any"`` lets the states switch): ``fixed`` (φ = 0 throughout),
``pointwise`` (the smallest ``c_i`` at every point, no continuity term) and ``planned`` (the
dynamic programme of :mod:`.programme`, ``Σ c_i + λ Σ |q_{i+1} ⊖ q_i|²``). For each, per point, the
deflection of the nonlinear equilibrium (:func:`stiffness_pin.static_equilibrium`, the force
a dead load at the tool point, with the weights when ``gravity``).

**Compensation** (``compensate=True``, the planned strategy): the command ``M_cmd,i`` whose loaded
equilibrium puts the tool on the target, by the fixed point ``M_cmd ← M_cmd · (M_loaded⁻¹
M_target)`` from ``M_cmd = M_target``, re-solving the inverse kinematics each time, until the
residual ``log6(M_loaded⁻¹ M_target)`` is at most ``tol`` in m and rad.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from ..errors import ConvergenceError, InvalidInputError
from ..ik import inverse_kinematics
from ..options import MAX_CONDITION, WRENCH_FRAME, Frame
from ..robot import Robot
from ..validation import (
    as_float_array,
    as_stiffness_matrix,
    check_bool,
    check_max_condition,
)
from .pose import (
    BRANCH_STEP,
    CANDIDATE_ERRORS,
    along,
    as_placement,
    check_free_axis,
    check_samples,
    compliance_block,
    joint_limit_margin,
    loaded_deflection,
    phi_grid,
    require_redundancy,
    rotated,
    task_wrench,
)
from .programme import check_smoothness, joint_steps, objective, plan

#: the strategies, in the order they are reported
STRATEGIES = ("fixed", "pointwise", "planned")
#: the default λ relative to the median index of the feasible states, per rad²: a joint jump of
#: 1 rad costs ten typical points' indices (a posture jump is worth it only for a large gain)
SMOOTHNESS_WEIGHT = 10.0
#: the smallest distance (rad, m) of a path state to the joint limits: room for the compensation
#: and for the deflection itself
LIMIT_MARGIN = 1e-2
#: tolerance of the compensation (m and rad) and its iteration limit
COMPENSATION_TOL = 1e-8
COMPENSATION_ITERATIONS = 30


# -- results --------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Strategy:
    """One strategy along the path: the chosen state ``index`` (N,), its ``phi`` and ``branch``,
    the configurations ``q`` (N, nq) that reach the targets unloaded, the index
    ``compliance_along_force`` (N, m/N), the equilibrium's ``deflection`` (N, 3; m, world axes)
    and ``rotation`` (N, 3; rad), the programme's ``objective`` (with the path's λ), the
    ``sum_compliance`` Σ c_i, the ``max_joint_step`` (rad, the largest change of one joint
    between consecutive points) and whether it is ``feasible`` (a fixed φ = 0 may be out of
    reach; its arrays are then NaN)."""

    name: str
    index: np.ndarray
    phi: np.ndarray
    branch: np.ndarray
    q: np.ndarray
    compliance_along_force: np.ndarray
    deflection: np.ndarray
    rotation: np.ndarray
    objective: float
    sum_compliance: float
    max_joint_step: float
    feasible: bool = True

    def summary(self) -> dict:
        """The ``summary`` entry of ``stiffness-pin path --format json``."""
        norm = np.linalg.norm(self.deflection, axis=1)
        return {"feasible": self.feasible, "max_deflection": float(norm.max()),
                "mean_deflection": float(norm.mean()), "max_joint_step": self.max_joint_step,
                "sum_compliance": self.sum_compliance, "objective": self.objective,
                "max_compliance_along_force": float(self.compliance_along_force.max())}


@dataclass(frozen=True)
class Compensation:
    """The compensated commands of the planned strategy: ``poses`` (N, 4, 4) and ``q`` (N, nq)
    whose loaded equilibrium puts the tool on each target, the fixed-point ``iterations`` (N,)
    and the final ``residual`` (N, 2: m, rad)."""

    poses: np.ndarray
    q: np.ndarray
    iterations: np.ndarray
    residual: np.ndarray


@dataclass(frozen=True)
class PathStiffness:
    """The path study. The targets ``poses`` (N, 4, 4), the ``wrench`` per point (N, 6, world
    axes), ``free_axis``, the grid ``phi`` (M,), the states (S of them: ``grid_phi``,
    ``grid_branch``) with their configurations ``grid_q`` (N, S, nq; NaN where infeasible), index
    ``grid_c`` (N, S; inf where infeasible), ``grid_iterations`` (IK) and ``grid_condition``
    (cond J); the ``branch`` the strategies run on (``-1``: switching allowed), ``smoothness``
    λ, the three ``strategies`` and ``compensation`` (``None`` unless asked)."""

    poses: np.ndarray
    wrench: np.ndarray
    free_axis: str | None
    phi: np.ndarray
    grid_phi: np.ndarray
    grid_branch: np.ndarray
    grid_q: np.ndarray
    grid_c: np.ndarray
    grid_iterations: np.ndarray
    grid_condition: np.ndarray
    branch: int
    branches: int
    smoothness: float
    strategies: dict
    compensation: Compensation | None = None
    gravity: bool = False
    links: tuple[str, ...] = ()
    max_condition: float = MAX_CONDITION
    #: the squared joint steps between the states of consecutive points (N-1, S, S)
    steps: np.ndarray | None = field(default=None, repr=False)

    def points(self) -> list[dict]:
        """One dict per point (the ``points`` of ``stiffness-pin path --format json``): the
        planned state, its index and deflection, the other strategies', the compensation."""
        out = []
        plan_s = self.strategies["planned"]
        for i in range(self.poses.shape[0]):
            row = {"index": i, "position": self.poses[i, :3, 3].tolist(),
                   "force": self.wrench[i, :3].tolist(), "q": plan_s.q[i].tolist(),
                   "phi": float(plan_s.phi[i]), "branch": int(plan_s.branch[i]),
                   "compliance_along_force": float(plan_s.compliance_along_force[i]),
                   "deflection": plan_s.deflection[i].tolist(),
                   "deflection_norm": float(np.linalg.norm(plan_s.deflection[i])),
                   "strategies": {s.name: {"phi": float(s.phi[i]),
                                           "compliance_along_force":
                                               float(s.compliance_along_force[i]),
                                           "deflection": s.deflection[i].tolist()}
                                  for s in self.strategies.values()}}
            if self.compensation is not None:
                comp = self.compensation
                row.update(compensated_pose=pose_summary(comp.poses[i]),
                           compensated_q=comp.q[i].tolist(),
                           compensation_iterations=int(comp.iterations[i]),
                           compensation_residual=comp.residual[i].tolist())
            out.append(row)
        return out

    def summary(self) -> dict:
        """Plain numbers: the three strategies side by side, the settings, the compensation."""
        out = {"points": int(self.poses.shape[0]), "free_axis": self.free_axis,
               "samples": int(self.phi.size), "branches": self.branches,
               "branch": self.branch, "smoothness": self.smoothness, "gravity": self.gravity,
               "links": list(self.links), "max_condition": self.max_condition,
               "ik_iterations_mean": float(self.grid_iterations[self.grid_iterations >= 0]
                                           .mean()),
               "infeasible_states": int((~np.isfinite(self.grid_c)).sum()),
               "strategies": {n: s.summary() for n, s in self.strategies.items()}}
        if self.compensation is not None:
            out["compensation"] = {
                "max_iterations": int(self.compensation.iterations.max()),
                "max_residual_translation": float(self.compensation.residual[:, 0].max()),
                "max_residual_rotation": float(self.compensation.residual[:, 1].max())}
        return out


def pose_summary(M: np.ndarray) -> dict:
    """A placement as ``{"position": [x, y, z], "quaternion": [qx, qy, qz, qw]}``."""
    quat = pin.Quaternion(np.asarray(M)[:3, :3]).coeffs()  # x, y, z, w
    return {"position": np.asarray(M)[:3, 3].tolist(), "quaternion": quat.tolist()}


# -- inputs ---------------------------------------------------------------------------------------

def path_wrenches(wrench, N: int, wrench_frame: str) -> np.ndarray:
    """The load of every point (N, 6): one force/wrench for all, or a stack (N, 3|6)."""
    W = as_float_array("wrench", wrench) if wrench is not None else None
    if W is not None and W.ndim == 2:
        if W.shape[0] != N:
            raise InvalidInputError(f"wrench: {W.shape[0]} rows for {N} path points")
        return np.array([task_wrench(w, wrench_frame, f"wrench[{i}]") for i, w in enumerate(W)])
    return np.tile(task_wrench(wrench, wrench_frame), (N, 1))


def _targets(poses) -> list[pin.SE3]:
    if isinstance(poses, pin.SE3):
        raise InvalidInputError("poses must be a sequence of placements, not one pin.SE3")
    targets = [as_placement(p, f"poses[{i}]") for i, p in enumerate(poses)]
    if not targets:
        raise InvalidInputError("poses: the path has no point")
    return targets


# -- the grid of states ---------------------------------------------------------------------------

def _solve(robot, target, seed, max_condition):
    try:
        return inverse_kinematics(robot, target, q_seed=seed, starts=0,
                                  max_condition=max_condition), None
    except CANDIDATE_ERRORS as exc:
        return None, getattr(exc, "residual", None)


def find_branches(robot: Robot, M0: pin.SE3, phis: np.ndarray, free_axis, q_seed,
                  max_condition: float) -> tuple[int, list[np.ndarray]]:
    """``(j0, [q per branch])``: the IK branches at the first point, at the first φ of the grid
    (0, then its neighbours) where the pose is reachable."""
    M = phis.size
    order = [0, *[j for k in range(1, M // 2 + 1) for j in dict.fromkeys((k, M - k))]]
    residual = None
    for j in order[:M]:
        target = rotated(M0, float(phis[j]), free_axis)
        try:
            found = inverse_kinematics(robot, target, q_seed=q_seed, all_solutions=True,
                                       max_condition=max_condition)
        except CANDIDATE_ERRORS as exc:
            residual = getattr(exc, "residual", residual)
            continue
        sols = [np.asarray(r.q, dtype=float) for r in found
                if joint_limit_margin(robot, np.asarray(r.q, dtype=float)) >= -1e-9]
        if sols:
            require_redundancy(robot, sols[0], target, free_axis)
            return j, sols
    shown = "" if residual is None else f" (remaining distance {residual:.3g})"
    raise ConvergenceError(f"path point 0 is out of reach at every rotation{shown}",
                           residual=residual)


class _Grid:
    """The states of the path: configurations, indices and IK iterations per (point, φ, branch)."""

    def __init__(self, robot, targets, phis, free_axis, Kt, W, options):
        self.robot, self.targets, self.phis, self.free_axis = robot, targets, phis, free_axis
        self.Kt, self.W, self.options = Kt, W, options
        N, M = len(targets), phis.size
        self.N, self.M = N, M
        self.residual = np.full(N, np.inf)

    def allocate(self, B: int) -> None:
        N, M, nq = self.N, self.M, self.robot.nq
        self.Q = np.full((N, M, B, nq), np.nan)
        self.c = np.full((N, M, B), np.inf)
        self.cond = np.full((N, M, B), np.nan)
        self.iterations = np.full((N, M, B), -1, dtype=int)

    def state(self, i: int, j: int, b: int, seed: np.ndarray, near: np.ndarray,
              turn: bool = False) -> None:
        """Solve (point i, φ_j, branch b) from ``seed``; keep it if it stays near ``near``
        (within :data:`BRANCH_STEP`, plus twice the grid's step when ``near`` is at the
        neighbouring φ: ``turn``)."""
        robot = self.robot
        target = rotated(self.targets[i], float(self.phis[j]), self.free_axis)
        res, residual = _solve(robot, target, seed, self.options["max_condition"])
        if res is None:
            if residual is not None:
                self.residual[i] = min(self.residual[i], residual)
            return
        q = np.asarray(res.q, dtype=float)
        step = robot.theta_from_configuration(q) - robot.theta_from_configuration(near)
        limit = BRANCH_STEP + (4.0 * np.pi / self.M if turn else 0.0)
        if np.abs(step).max() > limit or joint_limit_margin(robot, q) < LIMIT_MARGIN:
            return
        try:
            C, cond = compliance_block(robot, q, self.Kt, self.W[i], **self.options)
        except CANDIDATE_ERRORS:
            return
        self.Q[i, j, b], self.c[i, j, b] = q, along(C, self.W[i, :3])
        self.cond[i, j, b], self.iterations[i, j, b] = cond, int(res.iterations)

    def first_point(self, j0: int, sols: list[np.ndarray]) -> None:
        for b, q0 in enumerate(sols):
            prev = q0
            for k in range(self.M):
                j = (j0 + k) % self.M
                self.state(0, j, b, prev, prev, turn=k > 0)
                if np.isfinite(self.c[0, j, b]):
                    prev = self.Q[0, j, b]

    def next_point(self, i: int) -> None:
        vector = self.robot.nq == self.robot.nv
        for b in range(self.Q.shape[2]):
            for j in range(self.M):
                prev, turn = self.Q[i - 1, j, b], False
                if np.isnan(prev).any():
                    prev, turn = (self.Q[i, j - 1, b] if j else prev), True
                    if np.isnan(prev).any():
                        continue
                    seed = prev
                else:
                    before = self.Q[i - 2, j, b] if i >= 2 else prev
                    seed = 2 * prev - before if vector and not np.isnan(before).any() else prev
                self.state(i, j, b, seed, prev, turn)


def _grid(robot, targets, phis, free_axis, Kt, W, options, q_seed, progress) -> _Grid:
    j0, sols = find_branches(robot, targets[0], phis, free_axis, q_seed,
                             options["max_condition"])
    grid = _Grid(robot, targets, phis, free_axis, Kt, W, options)
    grid.allocate(len(sols))
    grid.first_point(j0, sols)
    every = max(1, grid.N // 100)
    for i in range(1, grid.N):
        if progress is not None and i % every == 0:
            progress(i)
        grid.next_point(i)
    if progress is not None:
        progress(grid.N)
    reach = np.isfinite(grid.c).any(axis=(1, 2))
    if not reach.all():
        i = int(np.flatnonzero(~reach)[0])
        r = grid.residual[i]
        shown = f" (remaining distance {r:.3g})" if np.isfinite(r) else ""
        raise ConvergenceError(f"path point {i} of {grid.N} is out of reach within the joint "
                               f"limits and max_condition at every rotation and branch{shown}",
                               residual=float(r) if np.isfinite(r) else None)
    return grid


# -- strategies -----------------------------------------------------------------------------------

def _choose_branch(cost, steps, lam, M, B, branch) -> tuple[int, np.ndarray]:
    """The branch of the strategies and the mask of its states (S,)."""
    S = M * B
    if branch == "any":
        return -1, np.ones(S, dtype=bool)
    if branch is not None:
        if isinstance(branch, bool) or not isinstance(branch, (int, np.integer)) \
                or not 0 <= branch < B:
            raise InvalidInputError(f"branch must be None, 'any' or an integer in [0, {B}) "
                                    f"(the IK branches at the first point); got {branch!r}")
        return int(branch), np.arange(S) // M == branch
    best, value = None, np.inf
    for b in range(B):
        mask = np.arange(S) // M == b
        try:
            _, obj = plan(np.where(mask, cost, np.inf), steps, lam)
        except ConvergenceError:
            continue
        if obj < value:
            best, value = b, obj
    if best is None:
        raise ConvergenceError("no single IK branch reaches every point of the path; pass "
                               "branch='any' to let the posture switch branches")
    return best, np.arange(S) // M == best


def _strategy(name, index, robot, grid_q, cost, steps, lam, phis, branch_of, deflect):
    N = cost.shape[0]
    q = grid_q[np.arange(N), index]
    c = cost[np.arange(N), index]
    d, r = zip(*(deflect(i, int(s)) for i, s in enumerate(index)), strict=True)
    theta = np.array([robot.theta_from_configuration(x) for x in q])
    jump = float(np.abs(np.diff(theta, axis=0)).max()) if N > 1 else 0.0
    return Strategy(name=name, index=index, phi=phis[index], branch=branch_of[index], q=q,
                    compliance_along_force=c, deflection=np.array(d), rotation=np.array(r),
                    objective=objective(index, cost, steps, lam), sum_compliance=float(c.sum()),
                    max_joint_step=jump)


def _infeasible(name, N, nq) -> Strategy:
    nan = np.full(N, np.nan)
    return Strategy(name=name, index=np.full(N, -1), phi=nan, branch=np.full(N, -1),
                    q=np.full((N, nq), np.nan), compliance_along_force=nan,
                    deflection=np.full((N, 3), np.nan), rotation=np.full((N, 3), np.nan),
                    objective=np.inf, sum_compliance=np.inf, max_joint_step=np.nan,
                    feasible=False)


def strategies(robot, grid_q, cost, steps, lam, mask, grid_phi, grid_branch, deflect) -> dict:
    """The three strategies on the states of ``mask``: fixed (φ = 0), pointwise (λ = 0) and
    planned (λ), each solved by :func:`.plan.plan`."""
    N, S = cost.shape
    masks = {"fixed": mask & (grid_phi == 0.0), "pointwise": mask, "planned": mask}
    out = {}
    for name in STRATEGIES:
        try:
            index, _ = plan(np.where(masks[name], cost, np.inf), steps,
                            0.0 if name == "pointwise" else lam)
        except ConvergenceError:
            if name != "fixed":
                raise
            out[name] = _infeasible(name, N, robot.nq)
            continue
        out[name] = _strategy(name, index, robot, grid_q, cost, steps, lam, grid_phi,
                              grid_branch, deflect)
    return out


# -- compensation ---------------------------------------------------------------------------------

def loaded_placement(robot: Robot, q, eq) -> pin.SE3:
    """The tool placement of the equilibrium ``eq`` commanded at ``q``."""
    M = robot.tip_placement(q)
    return pin.SE3(pin.exp3(eq.tip_rotation) @ M.rotation, M.translation + eq.tip_translation)


def compensate(robot: Robot, q, k_theta, wrench, *, target,
               wrench_frame: Frame = WRENCH_FRAME, links=None, gravity: bool = False,
               max_condition: float = MAX_CONDITION, tol: float = COMPENSATION_TOL,
               max_iter: int = COMPENSATION_ITERATIONS):
    """The command whose loaded equilibrium puts the tool on ``target`` (``pin.SE3`` or (4, 4)).

    The fixed point ``M_cmd ← M_cmd · (M_loaded⁻¹ M_target)`` from ``M_cmd = M_target``, with the
    inverse kinematics of each command warm-started from the previous one (``q``: a configuration
    that reaches ``target`` unloaded, on the branch to keep).

    Returns
    -------
    tuple
        ``(M_cmd (4, 4), q_cmd (nq,), iterations, residual (2,: m, rad))``.

    Raises
    ------
    ConvergenceError
        No convergence within ``max_iter`` iterations.
    """
    T = as_placement(target, "target")
    W = task_wrench(wrench, wrench_frame)
    Kt = as_stiffness_matrix("k_theta", k_theta, robot.nv)
    M_cmd, q_cmd = T, robot.check_configuration(q, "q")
    opts = {"links": links, "gravity": gravity, "max_condition": max_condition}
    for it in range(max_iter + 1):
        eq = loaded_deflection(robot, q_cmd, Kt, W, **opts)
        r = pin.log6(loaded_placement(robot, q_cmd, eq).actInv(T)).vector
        residual = np.array([np.linalg.norm(r[:3]), np.linalg.norm(r[3:])])
        if residual.max() <= tol:
            return M_cmd.homogeneous.copy(), q_cmd, it, residual
        if it == max_iter:
            break
        M_cmd = M_cmd * pin.exp6(r)
        q_cmd = np.asarray(inverse_kinematics(robot, M_cmd, q_seed=q_cmd, starts=0, tol=tol / 10,
                                              max_condition=max_condition).q, dtype=float)
    raise ConvergenceError(f"the compensation did not converge (residual {residual.max():.3g} "
                           f"after {max_iter} iterations)", iterations=max_iter,
                           residual=float(residual.max()))


# -- the study ------------------------------------------------------------------------------------

def _deflector(robot, grid_q, Kt, W, options):
    cache = {}

    def deflect(i: int, s: int):
        if (i, s) not in cache:
            eq = loaded_deflection(robot, grid_q[i, s], Kt, W[i], **options)
            cache[i, s] = (np.asarray(eq.tip_translation), np.asarray(eq.tip_rotation))
        return cache[i, s]

    return deflect


def _compensation(robot, targets, free_axis, planned, Kt, W, options) -> Compensation:
    out = [compensate(robot, q, Kt, W[i], target=rotated(T, float(phi), free_axis), **options)
           for i, (T, phi, q) in enumerate(zip(targets, planned.phi, planned.q, strict=True))]
    poses, qs, its, res = zip(*out, strict=True)
    return Compensation(np.array(poses), np.array(qs), np.array(its), np.array(res))


# long: the validation of every option, then the grid, the strategies and the compensation
def path_stiffness(robot: Robot, poses: Sequence, k_theta, wrench, *,
                   wrench_frame: Frame = WRENCH_FRAME, free_axis: str | None = None,
                   samples: int = 24, smoothness: float | None = None, branch=None,
                   links=None, gravity: bool = False, compensate: bool = False,
                   max_condition: float = MAX_CONDITION, q_seed=None,
                   progress: Callable[[int], None] | None = None) -> PathStiffness:
    """The stiffness, the posture and the deflection along a path of tool poses (module
    docstring).

    Parameters
    ----------
    robot, poses
        The robot (its tip frame is the tool) and the N target placements (``pin.SE3`` or
        (4, 4), world frame).
    k_theta
        The joint stiffness.
    wrench
        The force (3,) or wrench (6,) on the tool for every point, or one per point (N, 3|6);
        world axes at the tool point, a dead load.
    wrench_frame
        ``"world_aligned"`` (the only frame of a task load).
    free_axis, samples
        The tool axis about which each target may turn, and the number of rotations on the grid
        (``None``: no free axis, one state per branch).
    smoothness
        λ of the programme (m/N per rad²); ``None``: :data:`SMOOTHNESS_WEIGHT` times the median
        index of the feasible states.
    branch
        ``None``: the IK branch with the best planned objective; an integer: that branch (in
        the order of the first point's solutions); ``"any"``: the states may switch branches.
    links, gravity, max_condition
        As :func:`.pose.pose_stiffness`.
    compensate
        Also compute the compensated commands of the planned strategy.
    q_seed
        The start of the first point's multi-start IK (default ``q0``).
    progress
        Called with the number of points solved (about every 1 %) and at the end.

    Returns
    -------
    PathStiffness

    Raises
    ------
    ConvergenceError
        A point out of reach (the message names it; ``residual``), no branch through every point,
        or a compensation that does not converge.
    InvalidInputError
        A bad pose, load (zero force), free axis (no redundancy to use) or option.
    """
    targets = _targets(poses)
    N = len(targets)
    W = path_wrenches(wrench, N, wrench_frame)
    free_axis = check_free_axis(free_axis)
    phis = phi_grid(check_samples(samples, free_axis))
    options = {"links": links, "gravity": check_bool("gravity", gravity),
               "max_condition": check_max_condition(max_condition)}
    compensate = check_bool("compensate", compensate)
    lam = None if smoothness is None else check_smoothness(smoothness)
    Kt = as_stiffness_matrix("k_theta", k_theta, robot.nv)
    seed = robot.q0 if q_seed is None else robot.check_configuration(q_seed, "q_seed")
    grid = _grid(robot, targets, phis, free_axis, Kt, W, options, seed, progress)
    M, B = grid.M, grid.Q.shape[2]
    # states s = b·M + j
    grid_q = grid.Q.transpose(0, 2, 1, 3).reshape(N, B * M, robot.nq)
    cost = grid.c.transpose(0, 2, 1).reshape(N, B * M)
    grid_phi, grid_branch = np.tile(phis, B), np.repeat(np.arange(B), M)
    if lam is None:
        lam = SMOOTHNESS_WEIGHT * float(np.median(cost[np.isfinite(cost)]))
    steps = joint_steps(robot, grid_q)
    chosen, mask = _choose_branch(cost, steps, lam, M, B, branch)
    deflect = _deflector(robot, grid_q, Kt, W, options)
    found = strategies(robot, grid_q, cost, steps, lam, mask, grid_phi, grid_branch, deflect)
    comp = (_compensation(robot, targets, free_axis, found["planned"], Kt, W, options)
            if compensate else None)
    result = PathStiffness(
        poses=np.array([T.homogeneous for T in targets]), wrench=W, free_axis=free_axis,
        phi=phis, grid_phi=grid_phi, grid_branch=grid_branch, grid_q=grid_q, grid_c=cost,
        grid_iterations=grid.iterations.transpose(0, 2, 1).reshape(N, B * M),
        grid_condition=grid.cond.transpose(0, 2, 1).reshape(N, B * M), branch=chosen,
        branches=B, smoothness=lam, strategies=found, compensation=comp,
        gravity=options["gravity"], links=tuple(sorted(links or ())),
        max_condition=options["max_condition"], steps=steps)
    return result


__all__ = ["COMPENSATION_TOL", "STRATEGIES", "SMOOTHNESS_WEIGHT", "Compensation",
           "PathStiffness", "Strategy", "compensate", "loaded_placement",
           "path_stiffness", "pose_summary", "strategies"]
