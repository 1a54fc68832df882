"""Force and work along a closed path, joint-based strategy ([G] Sec. VI, (68a–d), (79a–b)).

The tip (or platform) follows a closed path ``x(α)``, ``α ∈ [0, 2π]``, in ``steps`` steps. At each
path point the joint coordinates ``θ`` come from inverse kinematics
(:func:`stiffness_pin.ik.inverse_kinematics_path`, warm-started Newton / damped
least squares with Pinocchio). The joint-based strategy of [G] Sec. VI is then integrated, step
``t`` going from point ``t−1`` to point ``t`` with every matrix taken at point ``t−1``:

- joint side [G] (68c), (68d): ``τ_t = τ_{t−1} + K_θ(θ_{t−1}) dθ`` and
  ``W_t = W_{t−1} + τ_{t−1}ᵀ dθ + ½ dθᵀ K_θ dθ``;
- the wrench of virtual work ``F = J⁻ᵀ τ`` (least squares when ``J`` is not square) is the one used
  inside ``K_g`` [G] (32) and in the ECT term ``c Fᵀ`` [G] (58);
- Cartesian side [G] (68a), (68b): ``f_t = f_{t−1} + K_C dx`` and
  ``W_t = W_{t−1} + f_{t−1}ᵀ dx + ½ dxᵀ K_C dx``, where ``dx`` is the path increment on
  planar/T(3) and ``J dθ`` on SE(3), as in [G] (79a), (79b).

The work uses the force *before* the step (docs/guides/closed-paths.md): with ``f_t`` after the
update, as printed, the sum would gain a spurious ``Σ dxᵀ K_C dx``. The scheme is first order: the
closure of a point function (``f_N − f_0`` for an exact field, the net work for a conservative one)
is an error that halves when the steps double (:func:`convergence`); a non-point function converges
to a non-zero closure.

Everything after the inverse kinematics is vectorized over the path: ``τ`` is a cumulative sum
(``K_θ`` depends on ``θ`` only), and ``F``, ``K_g``, ``K_C`` are batched solves through
:mod:`stiffness_pin.congruence`, the same mappings as :func:`stiffness_pin.cartesian_stiffness`.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
import pinocchio as pin

from ..congruence import (
    congruence_stiffness,
    ect_stiffness,
    geometric_stiffness_from,
    joint_matrix,
)
from ..errors import InvalidInputError, SingularConfigurationError
from ..frames import check_wrench_frame
from ..ik import inverse_kinematics_path
from ..kinematics import compute_kinematics, task_frame
from ..mappings import mapping_parameters
from ..options import (
    MAPPINGS,
    MAX_CONDITION,
    SPACE_DIM,
    SPACE_ROWS,
    SPACES,
    WRENCH_FRAME,
    Frame,
    Mapping,
    Singular,
    Space,
)
from ..quantities import is_symmetric_matrix
from ..robot import Robot
from ..screening import condition_numbers, screened_solve, singular_error
from ..validation import (
    as_float_array,
    as_stiffness_matrix,
    as_vector,
    check_max_condition,
    check_option,
    check_singular,
)

Plane = Literal["xy", "yz", "zx"]
PLANES: dict[str, tuple[int, int]] = {"xy": (0, 1), "yz": (1, 2), "zx": (2, 0)}
#: the plane of each planar space (world axes)
SPACE_PLANES = {"planar": "xy", "planar_xz": "zx", "planar_yz": "yz"}
#: ``singular`` on a closed path: ``"mask"`` is refused (see :func:`integrate_closed_path`)
LOOP_SINGULAR = ("raise", "pinv")


# -- joint stiffness fields ------------------------------------------------------------------

@dataclass(frozen=True)
class JointStiffnessField:
    """A joint stiffness ``K_θ(θ)`` that varies with the joint coordinates.

    ``func`` maps an array of joint coordinates of shape ``(..., n)`` to ``(..., n, n)`` (it is
    evaluated on the whole path at once). ``name`` labels results ("K3").
    """

    name: str
    func: Callable[[np.ndarray], np.ndarray]

    def __call__(self, theta) -> np.ndarray:
        return np.asarray(self.func(np.asarray(theta, dtype=float)), dtype=float)


def diagonal_field(name: str, gains: Sequence[float], coordinates: Sequence[int],
                   functions: Sequence[Callable[[np.ndarray], np.ndarray]]) -> JointStiffnessField:
    """``K_θ(θ) = diag(g_i f_i(θ^{c_i}))``, the form of K3, K4 in [G] (63), (64) and Sec. VI-B."""
    g = np.asarray(gains, dtype=float)
    idx = tuple(int(i) for i in coordinates)
    fns = tuple(functions)
    n = len(g)

    def func(theta: np.ndarray) -> np.ndarray:
        out = np.zeros(theta.shape[:-1] + (n, n))
        for i in range(n):
            out[..., i, i] = g[i] * fns[i](theta[..., idx[i]])
        return out

    return JointStiffnessField(name, func)


def evaluate_stiffness(theta: np.ndarray, k_theta) -> np.ndarray:
    """``K_θ`` at every row of ``theta`` (P, n): shape (P, n, n).

    ``k_theta`` is a scalar, a length-n vector (diagonal), an (n, n) matrix, a
    :class:`JointStiffnessField`, or a plain callable of one point ``θ`` (n,) -> (n, n). A
    constant comes back as a read-only broadcast view of one matrix.
    """
    P, n = theta.shape
    if isinstance(k_theta, JointStiffnessField):
        K = k_theta(theta)
    elif callable(k_theta):
        K = np.stack([np.asarray(k_theta(x), dtype=float) for x in theta])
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
        return getattr(k_theta, "__name__", "K(θ)")
    return "K"


def _symmetric_along(K: np.ndarray) -> bool:
    """Whether every ``K_θ`` of the path is symmetric (the one test,
    :func:`stiffness_pin.quantities.is_symmetric_matrix`); a constant is tested once."""
    if K.strides[0] == 0:
        return is_symmetric_matrix(K[0])
    return all(is_symmetric_matrix(k) for k in K)


# -- the kinematic part of a loop ------------------------------------------------------------

@dataclass(frozen=True)
class ClosedPath:
    """A closed path solved for the joint coordinates: what every (K, mapping) run shares.

    Arrays have one row per path point (``steps + 1`` of them; the last point closes the loop):
    ``alpha`` the path parameter, ``theta`` the joint coordinates (velocity coordinates,
    unwrapped), ``J`` (m, n) and ``dJ`` (m, n, n) with ``dJ[:, j, k] = ∂J[:, j]/∂θ^k`` in ``frame``
    restricted to the rows of ``space``, and ``dx`` (steps, m) the Cartesian increments ([G] (68a):
    path increments; [G] (79a): ``J dθ`` when ``increment == "jacobian"``).
    """

    name: str
    alpha: np.ndarray
    theta: np.ndarray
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
    def dtheta(self) -> np.ndarray:
        return np.diff(self.theta, axis=0)

    @property
    def joint_closure(self) -> float:
        """``|θ_N − θ_0|``: zero when the inverse kinematics brings the joints back."""
        return float(np.linalg.norm(self.theta[-1] - self.theta[0]))

    @property
    def max_condition(self) -> float:
        """The largest 2-norm condition number of ``J`` along the path
        (:func:`stiffness_pin.screening.condition_numbers`)."""
        return float(np.max(condition_numbers(self.J)))


def path_from_arrays(name: str, alpha, theta, J, dJ, *, frame: Frame = "body",
                     space: Space | None = None, dx=None) -> ClosedPath:
    """A :class:`ClosedPath` from arrays; ``dx=None`` means [G] (79a): ``dx_t = J(θ_{t−1}) dθ_t``.

    ``frame`` is the frame of ``J`` (body by default); ``space`` defaults to the space of its row
    count (6: se3, 3: translation, 2: planar).
    """
    alpha, theta, J, dJ = (np.asarray(a, dtype=float) for a in (alpha, theta, J, dJ))
    P = alpha.shape[0]
    if space is None:
        space = {6: "se3", 3: "translation", 2: "planar"}.get(J.shape[1] if J.ndim == 3 else 0)
    check_option("space", space, SPACES)
    if P < 3 or theta.shape[0] != P or J.shape[0] != P or dJ.shape[:2] != (P, J.shape[1]):
        raise InvalidInputError("alpha, theta, J, dJ must share the first axis (steps + 1 >= 3)")
    if dx is None:
        increment = "jacobian"
        dx = np.einsum("pmn,pn->pm", J[:-1], np.diff(theta, axis=0))
    else:
        increment = "path"
        dx = np.asarray(dx, dtype=float)
    return ClosedPath(name, alpha, theta, J, dJ, dx, space, frame, increment)


def robot_path(robot: Robot, alpha, targets, q_start, *, frame: Frame = "body",
               space: Space | None = None, name: str | None = None, tol: float = 1e-12,
               max_iter: int = 50, damping: float = 1e-9,
               progress: Callable[[int], None] | None = None) -> ClosedPath:
    """Solve the inverse kinematics along ``targets`` and collect ``J``, ``dJ`` at each point.

    ``J`` and ``dJ`` come from Pinocchio's frame Jacobian and kinematic Hessian in the task frame
    of ``space`` (``frame`` on se3, world_aligned otherwise;
    :func:`~stiffness_pin.ik.inverse_kinematics_path`). On the positional spaces
    ``dx`` is the increment of the target positions ([G] (68a)); on se3 it is ``J dθ`` ([G]
    (79a)). ``progress(i)`` is called with the number of points solved (about every 1 %).

    Raises
    ------
    ConvergenceError
        A path point the inverse kinematics does not reach.
    """
    space = robot.default_space if space is None else space
    alpha = as_float_array("alpha", alpha)
    if alpha.ndim != 1 or alpha.shape[0] != len(targets) or alpha.shape[0] < 3:
        raise InvalidInputError("alpha must be a vector with one value per target (>= 3)")
    ik = inverse_kinematics_path(robot, targets, q_start=q_start, space=space,
                                 jacobian_frame=frame, tol=tol, max_iter=max_iter,
                                 damping=damping, progress=progress)
    qs, P, n = ik.Q, ik.Q.shape[0], robot.nv
    if robot.nq == n:
        dtheta = np.diff(qs, axis=0)
    else:
        dtheta = np.array([pin.difference(robot.model, qs[i], qs[i + 1]) for i in range(P - 1)])
    theta = np.vstack([robot.theta_from_configuration(qs[0]), np.zeros((P - 1, n))])
    theta[1:] = theta[0] + np.cumsum(dtheta, axis=0)
    dx = None if space == "se3" else np.diff(np.asarray(targets, dtype=float), axis=0)
    path = path_from_arrays(name or robot.name, alpha, theta, ik.J, ik.dJ, frame=ik.frame,
                            space=space, dx=dx)
    return dataclasses.replace(path, q=qs)


def circle_alpha(steps: int) -> np.ndarray:
    """``α_t = 2π t / steps``, t = 0..steps."""
    if isinstance(steps, bool) or not isinstance(steps, (int, np.integer)) or steps < 2:
        raise InvalidInputError(f"steps must be an integer >= 2; got {steps!r}")
    return np.linspace(0.0, 2.0 * np.pi, int(steps) + 1)


def circle_points(center, radius: float, alpha: np.ndarray, axes: tuple[int, int] = (0, 1),
                  dim: int = 2) -> np.ndarray:
    """``c + ρ (cos α e_a + sin α e_b)`` as a (P, dim) array (the circle [G] (60))."""
    pts = np.tile(np.asarray(center, dtype=float), (alpha.shape[0], 1))
    pts[:, axes[0]] += radius * np.cos(alpha)
    pts[:, axes[1]] += radius * np.sin(alpha)
    return pts


def circle_path(robot: Robot, radius: float = 0.05, steps: int = 720, *,
                plane: Plane | None = None, frame: Frame = "body", space: Space | None = None,
                q0=None, progress: Callable[[int], None] | None = None) -> ClosedPath:
    """A circle of ``radius`` centred on the tip position at ``q0`` (default ``robot.q0``).

    On a planar space the circle lies in that space's plane (``planar``: x–y, ``planar_xz``:
    z–x, ``planar_yz``: y–z); otherwise in ``plane`` ("xy" by default, "yz", "zx", world axes).
    On "se3" the orientation is held at its ``q0`` value; on "translation" it is free. The loop
    starts at ``centre + ρ e_a`` (reached by inverse kinematics from ``q0``) and runs once
    counter-clockwise about ``e_a × e_b``. ``space`` defaults to ``robot.default_space``.
    """
    space = robot.default_space if space is None else space
    check_option("space", space, SPACES)
    own = SPACE_PLANES.get(space)
    plane = (own or "xy") if plane is None else plane
    check_option("plane", plane, PLANES)
    if own is not None and plane != own:
        raise InvalidInputError(f"plane must be {own!r} on the {space} space (its plane); "
                                f"got {plane!r}")
    if not (isinstance(radius, (int, float, np.floating)) and np.isfinite(radius)
            and radius > 0):
        raise InvalidInputError(f"radius must be a positive length in m; got {radius!r}")
    q0 = robot.q0 if q0 is None else robot.check_configuration(q0, "q0")
    alpha = circle_alpha(steps)
    M0 = robot.tip_placement(q0)
    pts = circle_points(M0.translation, radius, alpha, PLANES[plane], 3)
    if space == "se3":
        targets = [pin.SE3(M0.rotation, p) for p in pts]
    else:
        targets = pts[:, SPACE_ROWS[space]]
    return robot_path(robot, alpha, targets, q0, frame=frame, space=space,
                      name=f"{robot.name} circle r={radius:g} m ({plane})", progress=progress)


def wrench_torque(robot: Robot, q, wrench, *, wrench_frame: Frame = WRENCH_FRAME,
                  space: Space | None = None) -> np.ndarray:
    """The joint torques ``τ = J_Aᵀ F_A`` of a tip wrench ``F`` given in ``wrench_frame`` A.

    Virtual work ([G] (68c) at the start of a loop: ``τ_0`` of a tip load): the power ``F·V`` is
    the same in every frame, so ``J`` is taken in the frame of ``F`` itself. On se3 ``wrench`` is
    ``[f; m]`` (6,); on the other spaces the task force in world axes (length 3 or 2), where
    ``wrench_frame`` must be ``"world_aligned"``.
    """
    space = robot.default_space if space is None else space
    check_option("space", space, SPACES)
    check_wrench_frame(wrench_frame, space)
    q = robot.check_configuration(q, "q")
    F = as_vector("wrench", wrench, SPACE_DIM[space])
    J6, _ = compute_kinematics(robot, q, task_frame(wrench_frame, space), False)
    return J6[SPACE_ROWS[space]].T @ F


# -- the batched mapping and the integration ------------------------------------------------------

def _step_error(exc: SingularConfigurationError) -> SingularConfigurationError:
    """The screening's error, naming the step of the path instead of a row of ``Q``."""
    return SingularConfigurationError(f"step {exc.row} of the path: {exc.detail}",
                                      exc.condition_number, exc.limit)


def _virtual_work_wrench(J: np.ndarray, tau: np.ndarray, max_condition: float,
                         singular: str) -> np.ndarray:
    """``F = J⁻ᵀ τ`` on stacks: ``Jᵀ`` screened (square), least squares for ``n > m``."""
    Jt = np.swapaxes(J, -1, -2)
    if J.shape[-1] != J.shape[-2]:
        return (np.linalg.pinv(Jt) @ tau[..., None])[..., 0]
    F, bad = screened_solve(Jt, tau[..., None], max_condition)
    F = F[..., 0]
    if bad.any():
        i = int(np.argmax(bad))
        if singular == "raise":
            raise _step_error(singular_error("the Jacobian", Jt[i], max_condition, row=i))
        F[bad] = (np.linalg.pinv(Jt[bad], rcond=1.0 / max_condition) @ tau[bad][..., None])[..., 0]
    return F


def path_stiffness(J: np.ndarray, dJ: np.ndarray, k_theta: np.ndarray, tau: np.ndarray,
                   *, mapping: Mapping = "cct", c=None, S=None,
                   max_condition: float = MAX_CONDITION,
                   singular: Singular = "raise") -> tuple[np.ndarray, np.ndarray]:
    """[G] Table II along a path: ``(K_C, F)`` with ``F = J⁻ᵀ τ`` (virtual work).

    Shapes: ``J`` (P, m, n), ``dJ`` (P, m, n, n), ``k_theta`` (P, n, n), ``tau`` (P, n). The
    mappings and their screening are those of :mod:`stiffness_pin.congruence` (CT, CCT [G] (32),
    ECT [G] (58), symmetric [G] (51) with ``S``); for ``n > m``, ``F`` is the least-squares
    solution of ``Jᵀ F = τ``. ``singular``: ``"raise"`` a :class:`SingularConfigurationError`
    naming the step when ``J`` (or the matrix a compliance form inverts) exceeds
    ``max_condition``; ``"pinv"`` pseudo-inverses on those steps.
    """
    P, m, n = J.shape
    if n < m:
        raise InvalidInputError(
            f"the arm has {n} joints for {m} task coordinates: no finite Cartesian stiffness "
            "along the path (choose a smaller space)")
    F = _virtual_work_wrench(J, tau, max_condition, singular)
    k_g = None if mapping in ("ct", "symmetric") else geometric_stiffness_from(dJ, F)
    A = joint_matrix(mapping, k_theta, k_g, S)
    try:
        K = congruence_stiffness(J, A, max_condition=max_condition, singular=singular).K
    except SingularConfigurationError as e:
        raise _step_error(e) from None
    if mapping == "ect":
        K = ect_stiffness(K, np.asarray(c, dtype=float), F)
    return K, F


@dataclass(frozen=True)
class LoopResult:
    """The time series of a closed-path run and its closure figures.

    Series (one row per path point): ``alpha``; ``theta`` joint coordinates; ``tau`` joint torques
    ([G] (68c)); ``force`` the Cartesian wrench integrated with ``K_C`` ([G] (68a)/(79a))
    (``[f; m]`` in ``frame``, or the task force); ``wrench`` the virtual-work wrench ``J⁻ᵀ τ``
    used inside ``K_g`` and the ECT term; ``W_cartesian`` ([G] (68b)/(79b)) and ``W_joint``
    ([G] (68d)); ``K_cartesian`` the Cartesian stiffness and ``k_theta`` the joint stiffness
    (P, n, n) at each point. ``k_name`` labels the joint stiffness ("K3", "given").
    """

    name: str
    mapping: str
    k_name: str
    c: np.ndarray | None
    space: str
    frame: str
    alpha: np.ndarray
    theta: np.ndarray
    tau: np.ndarray
    force: np.ndarray
    wrench: np.ndarray
    W_cartesian: np.ndarray
    W_joint: np.ndarray
    K_cartesian: np.ndarray = field(repr=False)
    k_theta: np.ndarray = field(repr=False, default=None)
    joint_closure: float = 0.0
    #: whether ``K_θ`` was symmetric at every point (the skew identity [G] (44) needs it)
    k_symmetric: bool = True
    max_condition: float = MAX_CONDITION
    singular: str = "raise"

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
        """The closure figures as plain numbers and strings (the CLI's JSON object)."""
        return {
            "name": self.name, "mapping": self.mapping, "k_name": self.k_name,
            "c": None if self.c is None else [float(v) for v in self.c],
            "steps": self.steps, "space": self.space, "frame": self.frame,
            "max_condition": self.max_condition, "singular": self.singular,
            "force_closure": self.force_closure, "torque_closure": self.torque_closure,
            "work_cartesian": self.work_cartesian, "work_joint": self.work_joint,
            "joint_closure": self.joint_closure,
            "force_start": [float(v) for v in self.force[0]],
            "force_end": [float(v) for v in self.force[-1]],
            "tau_start": [float(v) for v in self.tau[0]],
        }


def _loop_options(mapping, singular, max_condition) -> tuple[str, float]:
    check_option("mapping", mapping, MAPPINGS)
    if check_singular(singular) == "mask":
        raise InvalidInputError(
            "singular='mask' does not apply to a closed path: force and work are cumulative "
            "sums, so a NaN step would void every later point; use 'raise' or 'pinv'")
    return singular, check_max_condition(max_condition)


def integrate_closed_path(path: ClosedPath, k_theta, tau0, *, mapping: Mapping = "cct", c=None,
                          S=None, k_name: str | None = None,
                          max_condition: float = MAX_CONDITION,
                          singular: Singular = "raise") -> LoopResult:
    """Integrate force and work along ``path``: [G] (68a–d) or (79a–b), joint-based strategy.

    Parameters
    ----------
    path:
        The solved path (:func:`circle_path`, :func:`robot_path`, :func:`path_from_arrays`).
    k_theta:
        Joint stiffness: constant (scalar, vector, matrix), a :class:`JointStiffnessField` or a
        callable of ``θ``.
    tau0:
        The joint torques at the first point (``f_0 = J⁻ᵀ τ_0``; :func:`wrench_torque` gives
        them for a tip load).
    mapping, c, S:
        A mapping of [G] Table II (``options.MAPPINGS``) with its parameter: ``c`` (length m)
        for "ect", ``S`` ((n, n) symmetric) for "symmetric".
    k_name:
        The label of ``k_theta`` in the result (default: the field's name).
    max_condition, singular:
        The screening of ``J`` and of the matrices the mapping inverts: ``"raise"`` or
        ``"pinv"``; ``"mask"`` is refused (a cumulative sum cannot skip a step).

    Returns
    -------
    LoopResult

    Raises
    ------
    SingularConfigurationError
        A step whose matrix exceeds ``max_condition`` under ``singular="raise"``.
    InvalidInputError
        A bad stiffness, torque, mapping parameter or option.
    """
    singular, max_condition = _loop_options(mapping, singular, max_condition)
    P, m, n = path.J.shape
    tau0 = as_vector("tau0", tau0, n)
    cv, Sm = mapping_parameters(mapping, c, S, n, m)
    if mapping != "ect" and c is not None:
        raise InvalidInputError(f"c is only used by mapping 'ect' (got mapping {mapping!r})")
    if mapping != "symmetric" and S is not None:
        raise InvalidInputError(f"S is only used by mapping 'symmetric' (got mapping {mapping!r})")
    theta, dtheta, dx = path.theta, path.dtheta, path.dx
    Kt = evaluate_stiffness(theta, k_theta)
    # (68c) with K_θ at the start of each step; τ depends on θ only, so it is a cumulative sum
    dtau = np.einsum("pij,pj->pi", Kt[:-1], dtheta)
    tau = np.vstack([tau0, tau0 + np.cumsum(dtau, axis=0)])
    K, F = path_stiffness(path.J, path.dJ, Kt, tau, mapping=mapping, c=cv, S=Sm,
                          max_condition=max_condition, singular=singular)
    df = np.einsum("pij,pj->pi", K[:-1], dx)
    force = np.vstack([F[0], F[0] + np.cumsum(df, axis=0)])
    # (68b)/(79b) and (68d) with the force before the step (see the module docstring)
    dWc = np.einsum("pi,pi->p", force[:-1], dx) + 0.5 * np.einsum("pi,pij,pj->p", dx, K[:-1], dx)
    dWj = np.einsum("pi,pi->p", tau[:-1], dtheta) + 0.5 * np.einsum("pi,pi->p", dtheta, dtau)
    Wc = np.concatenate([[0.0], np.cumsum(dWc)])
    Wj = np.concatenate([[0.0], np.cumsum(dWj)])
    return LoopResult(path.name, mapping, _field_name(k_theta, k_name), cv, path.space,
                      path.frame, path.alpha, theta, tau, force, F, Wc, Wj, K, Kt,
                      path.joint_closure, _symmetric_along(Kt), max_condition, singular)


def wrench_from_skew_path(result: LoopResult) -> tuple[np.ndarray, float]:
    """[G] Fig. 8: the wrench recovered from ``skew(K_C)`` at each point, [G] (44), body frame.

    Returns ``(recovered (P, 6), d)`` with ``d = max_t |F_rec − F_int| / max_t |F_int|``, the
    largest difference from the integrated wrench ([G] (79a)) relative to the largest wrench on
    the path (a pointwise ratio would blow up where the wrench crosses zero). Needs a CCT run on
    se3, body frame, with a symmetric ``K_θ`` (otherwise ``skew(K_C)`` also holds
    ``J⁻ᵀ skew(K_θ) J⁻¹``).
    """
    from ..properties import wrench_from_skew

    if result.space != "se3" or result.frame != "body" or result.mapping != "cct":
        raise InvalidInputError(
            "the skew identity [G] (44) needs a CCT run on se3 in the body frame; got "
            f"mapping {result.mapping!r}, space {result.space!r}, frame {result.frame!r}")
    if not result.k_symmetric:
        raise InvalidInputError(
            f"the skew identity [G] (44) needs a symmetric joint stiffness; {result.k_name} "
            "is not")
    rec = np.array([wrench_from_skew(K, frame="body") for K in result.K_cartesian])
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

    def summary(self) -> dict:
        """Steps, closures and their ratios as plain numbers."""
        return {"steps": list(self.steps),
                "closures": {q: list(v) for q, v in self.closures.items()},
                "ratios": {q: self.ratio(q) for q in self.closures}}


def convergence(run: Callable[[int], LoopResult], steps: int) -> ConvergenceReport:
    """Run ``run(steps)`` and ``run(2 * steps)`` and compare their closures."""
    a, b = run(int(steps)), run(2 * int(steps))
    return ConvergenceReport(
        (a.steps, b.steps),
        {q: (abs(getattr(a, q)), abs(getattr(b, q))) for q in CLOSURES},
    )


__all__ = [
    "CLOSURES", "LOOP_SINGULAR", "PLANES", "SPACE_PLANES", "ClosedPath",
    "ConvergenceReport", "JointStiffnessField", "LoopResult", "circle_alpha", "circle_path",
    "circle_points", "convergence", "diagonal_field", "evaluate_stiffness",
    "integrate_closed_path", "path_from_arrays", "path_stiffness", "robot_path",
    "wrench_from_skew_path", "wrench_torque",
]
