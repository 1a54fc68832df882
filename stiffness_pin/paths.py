"""Force and work along a closed path, joint-based strategy (Sec. VI, (68a–d), (79a–b)).

The tip (or platform) follows a closed path ``x(α)``, ``α ∈ [0, 2π]``, in ``steps`` steps. At each
path point the joint coordinates ``ξ`` come from inverse kinematics (warm-started Newton / damped
least squares with Pinocchio). The joint-based strategy of Sec. VI is then integrated, step
``t`` going from point ``t−1`` to point ``t`` with every matrix taken at point ``t−1``:

- joint side (68c), (68d): ``τ_t = τ_{t−1} + K_θ(ξ_{t−1}) dξ`` and
  ``W_t = W_{t−1} + τ_{t−1}ᵀ dξ + ½ dξᵀ K_θ dξ``;
- the wrench of virtual work ``F = J⁻ᵀ τ`` (least squares when ``J`` is not square) is the one used
  inside ``K_g`` (32) and in the ECT term ``c Fᵀ`` (58);
- Cartesian side (68a), (68b): ``f_t = f_{t−1} + K_C dx`` and
  ``W_t = W_{t−1} + f_{t−1}ᵀ dx + ½ dxᵀ K_C dx``, where ``dx`` is the path increment on
  planar/T(3) and ``J dξ`` on SE(3), as in (79a), (79b).

The work uses the force *before* the step (README, "Closed-path studies"): with ``f_t`` after the
update, as printed, the sum would gain a spurious ``Σ dxᵀ K_C dx``. The scheme is first order: the
closure of a point function (``f_N − f_0`` for an exact field, the net work for a conservative one)
is an error that halves when the steps double (:func:`convergence`); a non-point function converges
to a non-zero closure.

Everything after the inverse kinematics is vectorized over the path: ``τ`` is a cumulative sum
(``K_θ`` depends on ``ξ`` only), and ``F``, ``K_g``, ``K_C`` are batched solves. The batched
mapping reproduces :func:`stiffness_pin.mappings.stiffness_from_arrays` (checked by the tests).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
import pinocchio as pin
from scipy.linalg.lapack import dgesv as _gesv

from .congruence import (
    congruence_stiffness,
    ect_stiffness,
    geometric_stiffness_from,
    joint_matrix,
)
from .errors import InvalidInputError, SingularConfigurationError, StiffnessPinError
from .kinematics import SPACE_DIM, SPACE_ROWS, compute_kinematics, task_frame
from .mappings import MAX_CONDITION, mapping_parameters
from .robot import Robot
from .screening import solve_rows
from .validation import as_float_array, as_stiffness_matrix, as_vector, check_option

LoopMapping = Literal["ct", "cct", "ect"]
LOOP_MAPPINGS = ("ct", "cct", "ect")
Plane = Literal["xy", "yz", "zx"]
PLANES: dict[str, tuple[int, int]] = {"xy": (0, 1), "yz": (1, 2), "zx": (2, 0)}


# -- joint stiffness fields ------------------------------------------------------------------

@dataclass(frozen=True)
class JointStiffnessField:
    """A joint stiffness ``K_θ(ξ)`` that may vary with the joint coordinates.

    ``func`` maps an array of joint coordinates of shape ``(..., n)`` to ``(..., n, n)`` (it is
    evaluated on the whole path at once). ``name`` labels results ("K3").
    """

    name: str
    func: Callable[[np.ndarray], np.ndarray]

    def __call__(self, xi) -> np.ndarray:
        return np.asarray(self.func(np.asarray(xi, dtype=float)), dtype=float)


def diagonal_field(name: str, gains: Sequence[float], coordinates: Sequence[int],
                   functions: Sequence[Callable[[np.ndarray], np.ndarray]]) -> JointStiffnessField:
    """``K_θ(ξ) = diag(g_i f_i(ξ^{c_i}))``, the form of K3, K4 in (63), (64) and Sec. VI-B."""
    g = np.asarray(gains, dtype=float)
    idx = tuple(int(i) for i in coordinates)
    fns = tuple(functions)
    n = len(g)

    def func(xi: np.ndarray) -> np.ndarray:
        out = np.zeros(xi.shape[:-1] + (n, n))
        for i in range(n):
            out[..., i, i] = g[i] * fns[i](xi[..., idx[i]])
        return out

    return JointStiffnessField(name, func)


def evaluate_stiffness(k_theta, xi: np.ndarray) -> np.ndarray:
    """``K_θ`` at every row of ``xi`` (P, n): shape (P, n, n).

    ``k_theta`` is a scalar, a length-n vector (diagonal), an (n, n) matrix, a
    :class:`JointStiffnessField`, or a plain callable of one point ``ξ`` (n,) -> (n, n).
    """
    P, n = xi.shape
    if isinstance(k_theta, JointStiffnessField):
        K = k_theta(xi)
    elif callable(k_theta):
        K = np.stack([np.asarray(k_theta(x), dtype=float) for x in xi])
    else:
        K = np.broadcast_to(as_stiffness_matrix("k_theta", k_theta, n), (P, n, n))
    if K.shape != (P, n, n):
        raise InvalidInputError(
            f"k_theta must give ({n}, {n}) matrices at each point; got shape {K.shape[1:]}")
    if not np.isfinite(K).all():
        raise InvalidInputError("k_theta gave non-finite values along the path")
    return K


def _field_name(k_theta, name: str | None) -> str:
    if name is not None:
        return name
    if isinstance(k_theta, JointStiffnessField):
        return k_theta.name
    if callable(k_theta):
        return getattr(k_theta, "__name__", "K(ξ)")
    return "K"


# -- the kinematic part of a loop ------------------------------------------------------------

@dataclass(frozen=True)
class ClosedPath:
    """A closed path solved for the joint coordinates: what every (K, mapping) run shares.

    Arrays have one row per path point (``steps + 1`` of them; the last point closes the loop):
    ``alpha`` the path parameter, ``xi`` the joint coordinates (velocity coordinates, unwrapped),
    ``J`` (m, n) and ``dJ`` (m, n, n) with ``dJ[:, j, k] = ∂J[:, j]/∂ξ^k`` in ``frame`` restricted
    to the rows of ``space``, and ``dx`` (steps, m) the Cartesian increments ((68a): path
    increments; (79a): ``J dξ`` when ``increment == "jacobian"``).
    """

    name: str
    alpha: np.ndarray
    xi: np.ndarray
    J: np.ndarray
    dJ: np.ndarray
    dx: np.ndarray
    space: str
    frame: str
    increment: str
    #: Pinocchio configurations (serial robots), ``None`` for the Stewart platform
    q: np.ndarray | None = field(default=None, repr=False)

    @property
    def steps(self) -> int:
        return self.alpha.shape[0] - 1

    @property
    def dxi(self) -> np.ndarray:
        return np.diff(self.xi, axis=0)

    @property
    def joint_closure(self) -> float:
        """``|ξ_N − ξ_0|``: zero when the inverse kinematics brings the joints back."""
        return float(np.linalg.norm(self.xi[-1] - self.xi[0]))

    @property
    def max_condition(self) -> float:
        s = np.linalg.svd(self.J, compute_uv=False)
        return float(np.max(s[:, 0] / s[:, -1]))


def path_from_arrays(name: str, alpha, xi, J, dJ, *, space: str, frame: str, dx=None,
                     q=None) -> ClosedPath:
    """A :class:`ClosedPath` from arrays; ``dx=None`` means (79a): ``dx_t = J(ξ_{t−1}) dξ_t``."""
    alpha, xi, J, dJ = (np.asarray(a, dtype=float) for a in (alpha, xi, J, dJ))
    P = alpha.shape[0]
    if P < 3 or xi.shape[0] != P or J.shape[0] != P or dJ.shape[:2] != (P, J.shape[1]):
        raise InvalidInputError("alpha, xi, J, dJ must share the first axis (steps + 1 >= 3)")
    if dx is None:
        increment = "jacobian"
        dx = np.einsum("pmn,pn->pm", J[:-1], np.diff(xi, axis=0))
    else:
        increment = "path"
        dx = np.asarray(dx, dtype=float)
    return ClosedPath(name, alpha, xi, J, dJ, dx, space, frame, increment, q)


# -- inverse kinematics along a path -----------------------------------------------------------

def _dls_step(J: np.ndarray, err: np.ndarray, damping: float) -> np.ndarray:
    """Newton ``J⁻¹ e`` for a square ``J``, damped least squares ``Jᵀ (J Jᵀ + λ² I)⁻¹ e`` else."""
    m, n = J.shape
    if m == n:
        x, info = _gesv(J, err)[2:]  # LAPACK directly: numpy's solve costs ~10 µs per call here
        if info != 0:
            raise SingularConfigurationError("singular Jacobian in the inverse kinematics",
                                             float("inf"), 0.0)
        return x
    return J.T @ np.linalg.solve(J @ J.T + damping**2 * np.eye(m), err)


def solve_ik_path(robot: Robot, targets, q_start, *, space: str = "planar", tol: float = 1e-12,
                  max_iter: int = 50, damping: float = 1e-9) -> np.ndarray:
    """Configurations ``q`` (P, nq) that put the tip on each target, in order.

    ``targets`` is (P, m) tip positions for ``space`` "planar" (world x, y) or "translation"
    (world x, y, z), or a sequence of ``pin.SE3`` tip placements for "se3". Each point starts
    from a secant extrapolation of the two previous solutions (the first from ``q_start``) and
    iterates Newton (square ``J``) on the world_aligned (positions) or body (poses, error
    ``log6(M⁻¹ M*)``) Jacobian until the error (m, or the norm of ``log6``) is below ``tol``.
    A redundant arm (n > m) takes the solution nearest ``q_start``: damped least squares
    (``damping`` λ) plus a full step towards ``q_start`` in the null space of ``J``, until that
    step is below ``max(tol, 1e-10)`` rad too; this makes ``q`` a function of the target, so a
    closed path of targets gives a closed joint path (plain resolved rates would drift in the
    null space).
    """
    return _ik_kinematics(robot, targets, q_start, space, None, tol, max_iter, damping, None)[0]


def _secant_predictor(model: pin.Model, q_prev2: np.ndarray, q_prev: np.ndarray,
                      vector_joints: bool) -> np.ndarray:
    """The start of the next IK point: ``q_{i-1}`` plus the last step ``q_{i-1} ⊖ q_{i-2}``."""
    if vector_joints:
        return 2.0 * q_prev - q_prev2
    return pin.integrate(model, q_prev, pin.difference(model, q_prev2, q_prev))


def _ik_kinematics(robot: Robot, targets, q_start, space: str, frame: str | None, tol: float,
                   max_iter: int, damping: float, progress: Callable[[int], None] | None):
    """The IK loop of :func:`solve_ik_path`; with ``frame``, also ``J``, ``dJ`` at each point.

    The kinematic Hessian is requested from the second iteration of each point on: the
    secant predictor is usually corrected by one Newton step, so the evaluation that confirms
    convergence is also the one whose ``J``, ``dJ`` are kept (two Pinocchio passes per point).
    """
    check_option("space", space, ("planar", "translation", "se3"))
    model, data, fid = robot.model, robot.data, robot.tip_id
    q = robot.check_configuration(q_start, "q_start")
    pose = space == "se3"
    ik_frame = "body" if pose else "world_aligned"
    rows = SPACE_ROWS[space]
    P, n, m = len(targets), robot.nv, SPACE_DIM[space]
    keep = frame is not None
    same = keep and frame == ik_frame
    tol2 = tol * tol
    qs = np.empty((P, robot.nq))
    J = np.empty((P, m, n)) if keep else None
    dJ = np.empty((P, m, n, n)) if keep else None
    vector_joints = robot.nq == n  # revolute/prismatic only: integrate is addition
    # redundant arms: the solution nearest q_start (a function of the target, so the joint
    # path closes), by a full step in the null space of J at each iteration
    redundant = n > m
    q_ref = q.copy()
    null_tol2 = max(tol, 1e-10) ** 2  # the null-space iteration converges linearly
    every = max(1, P // 100)
    for i in range(P):
        target = targets[i]
        if progress is not None and i % every == 0:
            progress(i)
        if i >= 2:
            q = _secant_predictor(model, qs[i - 2], qs[i - 1], vector_joints)
        for it in range(max_iter):
            J6, dJ6 = compute_kinematics(robot, q, ik_frame, same and it > 0)
            if pose:
                err = pin.log6(data.oMf[fid].actInv(target)).vector
            else:
                err = target - data.oMf[fid].translation[rows]
            if redundant:
                Jt = J6[rows]
                pull = pin.difference(model, q, q_ref)
                null = pull - _dls_step(Jt, Jt @ pull, damping)
                if err @ err <= tol2 and null @ null <= null_tol2:
                    break
                dq = _dls_step(Jt, err, damping) + null
            elif err @ err <= tol2:
                break
            else:
                dq = _dls_step(J6[rows], err, damping)
            q = q + dq if vector_joints else pin.integrate(model, q, dq)
        else:
            raise StiffnessPinError(
                f"inverse kinematics did not converge at path point {i} of {P} (residual "
                f"{np.sqrt(err @ err):.3g} after {max_iter} iterations): the path leaves the "
                "workspace or crosses a singularity; try a smaller radius or another q0")
        qs[i] = q
        if keep:
            if dJ6 is None:
                J6, dJ6 = compute_kinematics(robot, q, frame, True)
            J[i] = J6[rows]
            dJ[i] = dJ6[rows]
    if progress is not None:
        progress(P)
    return qs, J, dJ


def robot_path(robot: Robot, alpha, targets, q_start, *, space: str = "planar",
               frame: str = "body", name: str | None = None, tol: float = 1e-12,
               max_iter: int = 50, damping: float = 1e-9,
               progress: Callable[[int], None] | None = None) -> ClosedPath:
    """Solve the inverse kinematics along ``targets`` and collect ``J``, ``dJ`` at each point.

    ``J`` and ``dJ`` come from Pinocchio's frame Jacobian and kinematic Hessian
    (:func:`stiffness_pin.kinematics.compute_kinematics`) in the task frame of ``space``
    (``frame`` on se3, world_aligned otherwise). On planar/translation ``dx`` is the increment of
    the target positions (68a); on se3 it is ``J dξ`` (79a). ``progress(i)`` is called with
    the number of points solved (about every 1 %).
    """
    alpha = as_float_array("alpha", alpha)
    if alpha.ndim != 1 or alpha.shape[0] != len(targets) or alpha.shape[0] < 3:
        raise InvalidInputError("alpha must be a vector with one value per target (>= 3)")
    tf = task_frame(frame, space)
    qs, J, dJ = _ik_kinematics(robot, targets, q_start, space, tf, tol, max_iter, damping,
                               progress)
    model = robot.model
    P, n = len(qs), robot.nv
    if robot.nq == n:
        dxi = np.diff(qs, axis=0)
    else:
        dxi = np.array([pin.difference(model, qs[i], qs[i + 1]) for i in range(P - 1)])
    xi = np.vstack([robot.angles_from_configuration(qs[0]), np.zeros((P - 1, n))])
    xi[1:] = xi[0] + np.cumsum(dxi, axis=0)
    dx = None if space == "se3" else np.diff(np.asarray(targets, dtype=float), axis=0)
    return path_from_arrays(name or robot.name, alpha, xi, J, dJ, space=space, frame=tf,
                            dx=dx, q=qs)


def circle_alpha(steps: int) -> np.ndarray:
    """``α_t = 2π t / steps``, t = 0..steps."""
    if not isinstance(steps, (int, np.integer)) or steps < 2:
        raise InvalidInputError(f"steps must be an integer >= 2; got {steps!r}")
    return np.linspace(0.0, 2.0 * np.pi, int(steps) + 1)


def circle_points(center, radius: float, alpha: np.ndarray, axes: tuple[int, int] = (0, 1),
                  dim: int = 2) -> np.ndarray:
    """``c + ρ (cos α e_a + sin α e_b)`` as a (P, dim) array (the circle (60))."""
    pts = np.tile(np.asarray(center, dtype=float), (alpha.shape[0], 1))
    pts[:, axes[0]] += radius * np.cos(alpha)
    pts[:, axes[1]] += radius * np.sin(alpha)
    return pts


def circle_path(robot: Robot, radius: float = 0.05, steps: int = 720, *,
                plane: Plane = "xy", space: str | None = None, q0=None,
                frame: str = "body",
                progress: Callable[[int], None] | None = None) -> ClosedPath:
    """A circle of ``radius`` centred on the tip position at ``q0`` (default ``robot.q0``).

    On "planar" the circle lies in the world x–y plane; otherwise in ``plane`` ("xy", "yz",
    "zx", world axes). On "se3" the orientation is held at its ``q0`` value; on "translation"
    it is free. The loop starts at ``centre + ρ e_a`` (reached by inverse kinematics from
    ``q0``) and runs once counter-clockwise about ``e_a × e_b``.
    """
    space = robot.default_space if space is None else space
    check_option("space", space, ("planar", "translation", "se3"))
    check_option("plane", plane, PLANES)
    if not (np.isfinite(radius) and radius > 0):
        raise InvalidInputError(f"radius must be a positive length in m; got {radius!r}")
    if space == "planar" and plane != "xy":
        raise InvalidInputError("plane must be 'xy' on the planar space")
    q0 = robot.q0 if q0 is None else robot.check_configuration(q0, "q0")
    alpha = circle_alpha(steps)
    M0 = robot.tip_placement(q0)
    axes = PLANES[plane]
    pts = circle_points(M0.translation, radius, alpha, axes, 3)
    if space == "se3":
        targets = [pin.SE3(M0.rotation, p) for p in pts]
    else:
        targets = pts[:, SPACE_ROWS[space]]
    return robot_path(robot, alpha, targets, q0, space=space, frame=frame,
                      name=f"{robot.name} circle r={radius:g} m ({plane})", progress=progress)


# -- the batched mapping and the integration ------------------------------------------------------

def _solve_transpose(J: np.ndarray, B: np.ndarray) -> np.ndarray:
    """``J⁻ᵀ B`` on stacks (least squares when J is not square); exactly singular rows come
    back as NaN, for the screening of :func:`path_stiffness` to report."""
    Jt = np.swapaxes(J, -1, -2)
    if J.shape[-1] == J.shape[-2]:
        return solve_rows(Jt, B)
    return np.linalg.pinv(Jt) @ B


def path_stiffness(J: np.ndarray, dJ: np.ndarray, k_theta: np.ndarray, tau: np.ndarray,
                   mapping: str = "cct", c=None) -> tuple[np.ndarray, np.ndarray]:
    """Table II along a path: ``(K_C, F)`` with ``F = J⁻ᵀ τ`` (virtual work).

    Shapes: ``J`` (P, m, n), ``dJ`` (P, m, n, n), ``k_theta`` (P, n, n), ``tau`` (P, n).
    The mappings and their screening are those of :mod:`stiffness_pin.congruence` (CT, CCT (32),
    ECT (58)); for ``n > m``, ``F`` is the least-squares solution of ``Jᵀ F = τ``. A path through
    a singular configuration raises :class:`SingularConfigurationError` naming the step.
    """
    P, m, n = J.shape
    if n < m:
        raise InvalidInputError(
            f"the arm has {n} joints for {m} task coordinates: no finite Cartesian stiffness "
            "along the path (choose a smaller space)")
    F = _solve_transpose(J, tau[..., None])[..., 0]
    A = joint_matrix(mapping, k_theta,
                     None if mapping == "ct" else geometric_stiffness_from(dJ, F))
    try:
        K = congruence_stiffness(J, A, max_condition=MAX_CONDITION).K
    except SingularConfigurationError as e:
        raise SingularConfigurationError(f"step {e.row} of the path: {e.detail}",
                                         e.condition_number, e.limit) from None
    if mapping == "ect":
        K = ect_stiffness(K, np.asarray(c, dtype=float), F)
    return K, F


@dataclass(frozen=True)
class LoopResult:
    """The time series of a closed-path run and its closure figures.

    Series (one row per path point): ``alpha``; ``xi`` joint coordinates; ``tau`` joint torques
    (68c); ``force`` the Cartesian wrench integrated with ``K_C`` (68a)/(79a) (``[f; m]`` in
    ``frame``, or the task force); ``wrench`` the virtual-work wrench ``J⁻ᵀ τ`` used inside
    ``K_g`` and the ECT term; ``W_cartesian`` (68b)/(79b) and ``W_joint`` (68d); ``K_cartesian``
    the Cartesian stiffness at each point.
    """

    name: str
    mapping: str
    k: str
    c: np.ndarray | None
    space: str
    frame: str
    alpha: np.ndarray
    xi: np.ndarray
    tau: np.ndarray
    force: np.ndarray
    wrench: np.ndarray
    W_cartesian: np.ndarray
    W_joint: np.ndarray
    K_cartesian: np.ndarray = field(repr=False)
    joint_closure: float = 0.0
    #: whether ``K_θ`` was symmetric at every point (the skew identity (44) needs it)
    k_symmetric: bool = True

    @property
    def steps(self) -> int:
        return self.alpha.shape[0] - 1

    @property
    def force_closure(self) -> float:
        """``|f_N − f_0|`` of the integrated Cartesian force (N, or the wrench norm on se3)."""
        return float(np.linalg.norm(self.force[-1] - self.force[0]))

    @property
    def torque_closure(self) -> float:
        """``|τ_N − τ_0|`` (N·m or N)."""
        return float(np.linalg.norm(self.tau[-1] - self.tau[0]))

    @property
    def work_cartesian(self) -> float:
        """Net Cartesian work over the loop (J)."""
        return float(self.W_cartesian[-1])

    @property
    def work_joint(self) -> float:
        """Net joint-space work over the loop (J)."""
        return float(self.W_joint[-1])

    def summary(self) -> dict:
        """The closure figures as plain values (the CLI's JSON object)."""
        return {
            "name": self.name, "mapping": self.mapping, "k": self.k,
            "c": None if self.c is None else [float(v) for v in self.c],
            "steps": self.steps, "space": self.space, "frame": self.frame,
            "force_closure": self.force_closure, "torque_closure": self.torque_closure,
            "work_cartesian": self.work_cartesian, "work_joint": self.work_joint,
            "joint_closure": self.joint_closure,
            "force_start": self.force[0], "force_end": self.force[-1],
        }


def integrate_closed_path(path: ClosedPath, k_theta, tau0, mapping: LoopMapping = "cct",
                          c=None, *, k_name: str | None = None) -> LoopResult:
    """Integrate force and work along ``path``: (68a–d) or (79a–b), joint-based strategy.

    ``k_theta``: constant (scalar, vector, matrix), a :class:`JointStiffnessField` or a callable
    of ``ξ``; ``tau0``: the joint torques at the first point (``f_0 = J⁻ᵀ τ_0``); ``mapping``
    "ct", "cct" or "ect" (with ``c``, length m).
    """
    check_option("mapping", mapping, LOOP_MAPPINGS)
    P, m, n = path.J.shape
    tau0 = as_vector("tau0", tau0, n)
    cv, _ = mapping_parameters(mapping, c, None, n, m)
    if mapping != "ect" and c is not None:
        raise InvalidInputError(f"c is only used by mapping 'ect' (got mapping {mapping!r})")
    xi, dxi, dx = path.xi, path.dxi, path.dx
    Kt = evaluate_stiffness(k_theta, xi)
    # (68c) with K_θ at the start of each step; τ depends on ξ only, so it is a cumulative sum
    dtau = np.einsum("pij,pj->pi", Kt[:-1], dxi)
    tau = np.vstack([tau0, tau0 + np.cumsum(dtau, axis=0)])
    try:
        K, F = path_stiffness(path.J, path.dJ, Kt, tau, mapping, cv)
    except np.linalg.LinAlgError as exc:
        raise SingularConfigurationError(
            f"singular Jacobian or stiffness along the path ({exc})", float("inf"), 0.0) from None
    df = np.einsum("pij,pj->pi", K[:-1], dx)
    force = np.vstack([F[0], F[0] + np.cumsum(df, axis=0)])
    # (68b)/(79b) and (68d) with the force before the step (see the module docstring)
    dWc = np.einsum("pi,pi->p", force[:-1], dx) + 0.5 * np.einsum("pi,pij,pj->p", dx, K[:-1], dx)
    dWj = np.einsum("pi,pi->p", tau[:-1], dxi) + 0.5 * np.einsum("pi,pi->p", dxi, dtau)
    Wc = np.concatenate([[0.0], np.cumsum(dWc)])
    Wj = np.concatenate([[0.0], np.cumsum(dWj)])
    k_sym = bool(np.abs(Kt - np.swapaxes(Kt, 1, 2)).max() <= 1e-12 * max(np.abs(Kt).max(), 1))
    return LoopResult(path.name, mapping, _field_name(k_theta, k_name), cv, path.space,
                      path.frame, path.alpha, xi, tau, force, F, Wc, Wj, K,
                      path.joint_closure, k_sym)


def wrench_from_skew_path(result: LoopResult) -> tuple[np.ndarray, float]:
    """Fig. 8: the wrench recovered from ``skew(K_C)`` at each point, (44) in the body frame.

    Returns ``(recovered (P, 6), d)`` with ``d = max_t |F_rec − F_int| / max_t |F_int|``, the
    largest difference from the integrated wrench (79a) relative to the largest wrench on the
    path (a pointwise ratio would blow up where the wrench crosses zero). Needs a CCT run on
    se3, body frame, with a symmetric ``K_θ`` (otherwise ``skew(K_C)`` also holds
    ``J⁻ᵀ skew(K_θ) J⁻¹``).
    """
    from .properties import wrench_from_skew

    if result.space != "se3" or result.frame != "body" or result.mapping != "cct":
        raise InvalidInputError(
            "the skew identity (44) needs a CCT run on se3 in the body frame; got "
            f"mapping {result.mapping!r}, space {result.space!r}, frame {result.frame!r}")
    if not result.k_symmetric:
        raise InvalidInputError(
            f"the skew identity (44) needs a symmetric joint stiffness; {result.k} is not")
    rec = np.array([wrench_from_skew(K, "body") for K in result.K_cartesian])
    scale = float(np.linalg.norm(result.force, axis=1).max())
    return rec, float(np.linalg.norm(rec - result.force, axis=1).max() / scale)


# -- convergence ---------------------------------------------------------------------------------

CLOSURES = ("force_closure", "work_cartesian", "work_joint", "torque_closure")


@dataclass(frozen=True)
class ConvergenceReport:
    """Closure figures at ``steps`` and ``2·steps`` and their ratios.

    For a point function the closure is a first-order discretisation error: ratio ≈ 0.5. For a
    non-point function the closure converges to a non-zero value: ratio ≈ 1.
    """

    steps: tuple[int, int]
    closures: dict[str, tuple[float, float]]

    def ratio(self, quantity: str = "force_closure") -> float:
        a, b = self.closures[check_option("quantity", quantity, CLOSURES)]
        return abs(b) / abs(a) if a != 0 else float("nan")

    def point_function(self, quantity: str = "force_closure", threshold: float = 0.75) -> bool:
        """True when the closure shrinks with the step (ratio below ``threshold``)."""
        return self.ratio(quantity) < threshold


def convergence(run: Callable[[int], LoopResult], steps: int) -> ConvergenceReport:
    """Run ``run(steps)`` and ``run(2 * steps)`` and compare their closures."""
    a, b = run(int(steps)), run(2 * int(steps))
    return ConvergenceReport(
        (a.steps, b.steps),
        {q: (abs(getattr(a, q)), abs(getattr(b, q))) for q in CLOSURES},
    )
