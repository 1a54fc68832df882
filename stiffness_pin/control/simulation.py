"""Simulation of the closed loop [G] (81) under the variable-stiffness law [G] (83), with its energy
books.

**Energy bookkeeping.** Because ``Ṁ − 2C`` is skew, the kinetic energy obeys
``d/dt(½ θ̇ᵀMθ̇) = θ̇ᵀ(τ_c + τ_e − g)``, hence, with ``W_s = ∫ φᵀ θ̇ dt`` the work of the robot
against the controller spring,

    ΔT + W_s = E_in − E_d,     E_in = ∫ τ_eᵀ θ̇ dt (supplied),  E_d = ∫ θ̇ᵀ D θ̇ dt (dissipated).

When ``K_ctrl`` is symmetric and exact (84), the potential ``V_f`` of
:func:`~stiffness_pin.control.controller.segment_potential` exists, the storage
``W = ½ θ̇ᵀ M θ̇ + V_f(θ)`` of Lemma 2 exists and ``W(t) − W(0) = E_in − E_d ≤ E_in``: the loop is
passive from τ_e to θ̇. ``W`` is evaluated independently of the integrated energy states (``crba``
for M, Gauss–Legendre quadrature or a closed form for V_f), so the residual of that equality is the
integrator's balance error. When ``K_ctrl`` is not exact no ``V_f`` exists; the same
straight-segment value is then reported as a *candidate* storage, and a closed cycle shows the
inequality failing.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal

import numpy as np
import pinocchio as pin
from scipy.integrate import solve_ivp

from ..errors import ConvergenceError, InvalidInputError
from ..frames import check_wrench_frame, wrench_in_frame
from ..kinematics import compute_kinematics, task_frame
from ..options import FRAME, SPACE_DIM, SPACE_ROWS, SPACES, WRENCH_FRAME, Frame, Space
from ..validation import (
    as_float_array,
    as_vector,
    check_bool,
    check_finite,
    check_frame,
    check_option,
)
from .controller import (
    FieldCheck,
    VariableStiffnessController,
    check_positive_semidefinite,
    segment_potential,
    segment_torque,
)
from .options import (
    DEFAULT_ATOL,
    DEFAULT_RTOL,
    EARLY_CHECK_EVALUATIONS,
    MAX_DURATION,
    MAX_JOINT_SPEED,
    MAX_SAMPLES,
    METHODS,
)

#: an external input: ``f(t, theta, v) -> array`` (a pure function of time ignores both)
Input = Callable[[float, np.ndarray, np.ndarray], np.ndarray]
Method = Literal["DOP853", "RK45", "Radau", "LSODA"]


# -- external inputs ------------------------------------------------------------------------

def sinusoid(amplitude, frequency: float, *, phase=0.0) -> Input:
    """``u(t) = amplitude · sin(2π f t + phase)`` (a vector per component), as an :data:`Input`."""
    a = check_finite("amplitude", as_float_array("amplitude", amplitude)).reshape(-1)
    ph = np.broadcast_to(np.asarray(phase, dtype=float), a.shape).copy()
    w = 2.0 * math.pi * float(frequency)
    return lambda t, theta, v: a * np.sin(w * t + ph)


def smooth_step(u: float) -> tuple[float, float, float]:
    """``s(u) = u − sin(2πu)/(2π)`` on [0, 1] (clamped outside) with ``s'``, ``s''``.

    Zero velocity at both ends, so a reference built on it starts and stops at rest.
    """
    if u <= 0.0:
        return 0.0, 0.0, 0.0
    if u >= 1.0:
        return 1.0, 0.0, 0.0
    c = 2.0 * math.pi
    return u - math.sin(c * u) / c, 1.0 - math.cos(c * u), c * math.sin(c * u)


def _check_number(name: str, value, *, positive: bool) -> None:
    if not (np.isfinite(value) and (value > 0 if positive else value >= 0)):
        kind = "positive" if positive else "non-negative"
        raise InvalidInputError(f"{name} must be a {kind} number; got {value!r}")


@dataclass(frozen=True)
class GuidedCycle:
    """An external agent (a guiding hand) that drives joints ``joints = (i, j)`` around a closed
    loop and back to rest: the reference

        θ_r(t) = θ_c + a [cos θ − 1, ±sin θ] on joints (i, j),  θ = 2π N s(t / T_c),

    ``T_c = cycles · period``, ``s`` the :func:`smooth_step`, then held at θ_c. The agent's torque
    ``τ_e = K_h (θ_r − θ) + D_h (θ̇_r − θ̇)`` is the input of (81); its work is the supplied energy.
    """

    center: np.ndarray
    amplitude: float
    period: float
    cycles: int = 1
    joints: tuple[int, int] = (0, 1)
    hand_stiffness: float = 200.0
    hand_damping: float = 1.0
    direction: Literal[1, -1] = 1

    def __post_init__(self):
        c = check_finite("center", as_float_array("center", self.center))
        if c.ndim != 1:
            raise InvalidInputError(f"center must be a vector of joint coordinates; got shape "
                                    f"{c.shape}")
        object.__setattr__(self, "center", c.copy())
        for name in ("amplitude", "period"):
            _check_number(name, getattr(self, name), positive=True)
        for name in ("hand_stiffness", "hand_damping"):
            _check_number(name, getattr(self, name), positive=False)
        if int(self.cycles) != self.cycles or self.cycles < 1:
            raise InvalidInputError(f"cycles must be a positive integer; got {self.cycles!r}")
        i, j = self.joints
        if i == j or not (0 <= i < c.size and 0 <= j < c.size):
            raise InvalidInputError(f"joints must be two different indices in 0..{c.size - 1}; "
                                    f"got {self.joints!r}")
        if self.direction not in (1, -1):
            raise InvalidInputError(f"direction must be 1 or -1; got {self.direction!r}")

    @property
    def cycle_time(self) -> float:
        return self.cycles * self.period

    def reference(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """``(θ_r(t), θ̇_r(t))``, the reference joint coordinates and their velocities."""
        s, ds, _ = smooth_step(t / self.cycle_time)
        th = 2.0 * math.pi * self.cycles * s
        dth = 2.0 * math.pi * self.cycles * ds / self.cycle_time
        i, j = self.joints
        xr = np.array(self.center, dtype=float)
        vr = np.zeros_like(xr)
        a, sg = self.amplitude, self.direction
        xr[i] += a * (math.cos(th) - 1.0)
        xr[j] += sg * a * math.sin(th)
        vr[i] = -a * math.sin(th) * dth
        vr[j] = sg * a * math.cos(th) * dth
        return xr, vr

    def __call__(self, t: float, theta: np.ndarray, v: np.ndarray) -> np.ndarray:
        xr, vr = self.reference(t)
        return self.hand_stiffness * (xr - theta) + self.hand_damping * (vr - v)


# -- the run and its energy figures -----------------------------------------------------------

@dataclass(frozen=True)
class ControlRun:
    """A closed-loop run of [G] (81) under (83) with its energy bookkeeping (module docstring).

    Arrays are sampled at ``t`` (``samples`` points); ``theta`` and ``v`` are the joint
    coordinates and velocities. ``storage`` is ``T + V`` (+ the gravity potential without
    compensation) where ``V`` is ``V_f`` when ``potential_exists``, else the straight-segment
    candidate. ``passivity_margin = E_in − (W − W(0))``: non-negative at every sample for a
    passive loop (it equals ``E_d`` up to the balance error). ``wrench`` is the applied tip wrench
    at the samples, expressed in ``frame`` (``None`` without one; on the translation and planar
    spaces the task force in world axes).
    """

    robot: str
    t: np.ndarray
    theta: np.ndarray
    v: np.ndarray
    phi: np.ndarray
    supplied: np.ndarray
    dissipated: np.ndarray
    spring_work: np.ndarray
    kinetic: np.ndarray
    potential: np.ndarray
    storage: np.ndarray
    potential_exists: bool
    field_check: FieldCheck
    theta0: np.ndarray
    rtol: float
    atol: float
    method: str
    nfev: int
    #: ``ΔT + W_s − (E_in − E_d)``: the integrator's balance with the integrated spring work
    kinetic_balance_error: np.ndarray
    #: ``max |φ(t) − ∫_{θ0}^{θ(t)} K dθ (segment)|``: zero for exact K_ctrl, path dependence else
    path_dependence: float
    wrench: np.ndarray | None
    wrench_frame: str
    frame: str
    space: str

    @property
    def storage_change(self) -> np.ndarray:
        return self.storage - self.storage[0]

    @property
    def balance_error(self) -> np.ndarray:
        """``W(t) − W(0) − (E_in − E_d)``; meaningful as a balance only when V_f exists."""
        return self.storage_change - (self.supplied - self.dissipated)

    @property
    def passivity_margin(self) -> np.ndarray:
        return self.supplied - self.storage_change

    @property
    def energy_scale(self) -> float:
        """A scale for relative errors: the largest energy magnitude seen in the run."""
        return float(max(np.abs(self.supplied).max(), np.abs(self.dissipated).max(),
                         np.abs(self.storage_change).max(), np.abs(self.spring_work).max(),
                         1e-300))

    @property
    def passive(self) -> bool:
        """``min_t passivity_margin ≥ −tol``, tol = 1e-6 × energy scale (≫ the balance error)."""
        return bool(self.passivity_margin.min() >= -1e-6 * self.energy_scale)

    def summary(self) -> dict:
        """The energy figures (J) as plain numbers, for reports and ``--format json``
        (``theta`` are the joint coordinates)."""
        return {
            "robot": self.robot,
            "duration_s": float(self.t[-1] - self.t[0]),
            "theta0_rad": self.theta0.tolist(), "theta_final_rad": self.theta[-1].tolist(),
            "v_final_rad_s": self.v[-1].tolist(),
            "k_ctrl_check": self.field_check.summary(),
            "potential_exists": self.potential_exists,
            "storage_kind": ("V_f (straight-segment potential)" if self.potential_exists else
                             "candidate: straight-segment value (no V_f: K_ctrl not conservative)"),
            "supplied_J": float(self.supplied[-1]),
            "dissipated_J": float(self.dissipated[-1]),
            "spring_work_J": float(self.spring_work[-1]),
            "kinetic_initial_J": float(self.kinetic[0]), "kinetic_final_J": float(self.kinetic[-1]),
            "potential_initial_J": float(self.potential[0]),
            "potential_final_J": float(self.potential[-1]),
            "storage_change_J": float(self.storage_change[-1]),
            "passivity_margin_final_J": float(self.passivity_margin[-1]),
            "passivity_margin_min_J": float(self.passivity_margin.min()),
            "energy_generated_J": float(max(0.0, -self.passivity_margin.min())),
            "passive": self.passive,
            # with no V_f, ΔW − (E_in − E_d) is the candidate's gap, not an integrator error
            "balance_error_max_J": (float(np.abs(self.balance_error).max())
                                    if self.potential_exists else None),
            "kinetic_balance_error_max_J": float(np.abs(self.kinetic_balance_error).max()),
            "path_dependence_max": float(self.path_dependence),
            "wrench_frame": self.wrench_frame, "frame": self.frame, "space": self.space,
            "wrench_final": None if self.wrench is None else self.wrench[-1].tolist(),
            "integrator": {"method": self.method, "rtol": self.rtol, "atol": self.atol,
                           "nfev": self.nfev},
            "units": {"energy": "J", "theta": "rad", "torque": "N·m",
                      "wrench": "N, N·m ([f; m])"},
        }


# -- the simulation -------------------------------------------------------------------------

def _check_run_options(duration, samples, method, rtol, atol) -> float:
    try:
        duration = float(duration)
    except (TypeError, ValueError):
        raise InvalidInputError(f"duration must be a number of seconds; got {duration!r}") from None
    if not (np.isfinite(duration) and 0 < duration <= MAX_DURATION):
        raise InvalidInputError(f"duration must be a positive number of seconds, at most "
                                f"{MAX_DURATION:g}; got {duration!r}")
    if isinstance(samples, bool) or not isinstance(samples, (int, np.integer)) or not \
            2 <= samples <= MAX_SAMPLES:
        raise InvalidInputError(f"samples must be an integer from 2 to {MAX_SAMPLES}; got "
                                f"{samples!r}")
    check_option("method", method, METHODS)
    for name, tol in (("rtol", rtol), ("atol", atol)):
        _check_number(name, tol, positive=True)
    return duration


def _input_vector(name: str, value, size: int) -> np.ndarray:
    arr = np.asarray(value, dtype=float).reshape(-1)
    if arr.shape != (size,):
        raise InvalidInputError(f"{name} must return a vector of length {size}; got shape "
                                f"{np.shape(value)}")
    return arr


def _wrench_input(wrench, m: int) -> Input | None:
    """``wrench`` as an :data:`Input`: ``None``, a callable, or a constant vector of length m."""
    if wrench is None or callable(wrench):
        return wrench
    F = as_vector("wrench", wrench, m)
    return lambda t, theta, v: F


def _external_torque(robot, joint_torque: Input | None, wrench: Input | None,
                     wrench_frame: str, space: str):
    """``τ_e(t, θ, v, q) = joint_torque + J_Aᵀ F_A``: the wrench in its own frame A (virtual
    work: ``F·V`` is the same in every frame), ``J_A`` the task Jacobian in A."""
    n, m_wrench = robot.nv, SPACE_DIM[space]
    jframe, rows = task_frame(wrench_frame, space), SPACE_ROWS[space]

    def external(t, theta, v, q):
        tau = np.zeros(n)
        if joint_torque is not None:
            tau = tau + _input_vector("joint_torque", joint_torque(t, theta, v), n)
        if wrench is not None:
            F = _input_vector("wrench", wrench(t, theta, v), m_wrench)
            J, _ = compute_kinematics(robot, q, jframe, False)
            tau = tau + J[rows].T @ F
        return tau

    return external


def _closed_loop(controller: VariableStiffnessController, external, duration: float,
                 max_evaluations: int, progress: Callable[[float], None] | None):
    """The right-hand side of the state ``[θ, θ̇, φ, E_in, E_d, W_s]`` (see :func:`simulate`)."""
    n, model, data = controller.n, controller.robot.model, controller.robot.data
    reached = [0.0]  # RK stages probe ahead and steps get rejected: report the furthest t
    calls = [0]

    def rhs(t, y):
        calls[0] += 1
        if calls[0] > max_evaluations:
            raise ConvergenceError(
                f"the integrator needed more than {max_evaluations} evaluations before "
                f"t = {t:.6g} s of {duration:g} s: the closed loop is singular or very stiff there",
                iterations=max_evaluations)
        if calls[0] % EARLY_CHECK_EVALUATIONS == 0:
            _check_progress(calls[0], reached[0], duration, max_evaluations)
        if t > reached[0]:
            reached[0] = t
            if progress is not None:
                progress(t / duration)
        theta, v, phi = y[:n], y[n:2 * n], y[2 * n:3 * n]
        q = controller.configuration(theta)
        K = controller.stiffness(theta)
        tau_c, D = controller.law(q, theta, v, phi)
        tau_e = external(t, theta, v, q)
        a = pin.aba(model, data, q, v, tau_c + tau_e)
        return np.concatenate([v, a, K @ v, [tau_e @ v, v @ D @ v, phi @ v]])

    return rhs


def _check_progress(calls: int, reached: float, duration: float, limit: int) -> None:
    """Stop a run whose pace cannot finish within ``limit`` evaluations: after ``calls`` the
    integrator is at ``reached`` of ``duration``; projected, it would need more than the bound
    (the steps collapsed: a singular or very stiff loop), so fail now rather than at the cap."""
    projected = calls * duration / reached if reached > 0 else float("inf")
    if projected > 2 * limit:
        raise ConvergenceError(
            f"the integrator's steps collapsed: {calls} evaluations reached only t = "
            f"{reached:.6g} s of {duration:g} s (about {projected:.3g} needed, limit {limit}); "
            "the closed loop is singular or very stiff there (a stiff K_ctrl, a tiny inertia)",
            iterations=calls)


def _storage(controller: VariableStiffnessController, theta: np.ndarray, v: np.ndarray,
             phi: np.ndarray, exists: bool) -> tuple[np.ndarray, np.ndarray, float]:
    """``(T, V, max |φ − segment integral|)`` at the samples, independent of the energy states."""
    model, data = controller.robot.model, controller.robot.data
    kinetic = np.empty(len(theta))
    pot = np.empty(len(theta))
    seg_err = 0.0
    for k in range(len(theta)):
        q = controller.configuration(theta[k])
        M = pin.crba(model, data, q)
        M = np.triu(M) + np.triu(M, 1).T
        kinetic[k] = 0.5 * v[k] @ M @ v[k]
        # V_f when (84) holds; otherwise the straight-segment candidate (never a closed form
        # that the field does not have)
        pot[k] = (controller.spring_potential(theta[k]) if exists
                  else segment_potential(theta[k], controller.stiffness, controller.theta0))
        seg = segment_torque(theta[k], controller.stiffness, controller.theta0)
        seg_err = max(seg_err, float(np.abs(phi[k] - seg).max()))
    return kinetic, pot, seg_err


def _applied_wrench(controller, wrench: Input | None, t, theta, v, loads: tuple[str, str, str]):
    """The wrench input at the samples, from ``wrench_frame`` into ``frame`` (se3)."""
    if wrench is None:
        return None
    wrench_frame, frame, space = loads
    robot = controller.robot
    out = np.array([np.asarray(wrench(tk, xk, vk), dtype=float).reshape(-1)
                    for tk, xk, vk in zip(t, theta, v, strict=True)])
    if space != "se3" or wrench_frame == frame:
        return out
    M = [robot.tip_placement(controller.configuration(x)) for x in theta]
    R = np.array([m.rotation for m in M])
    p = np.array([m.translation for m in M])
    return wrench_in_frame(out, R, p, wrench_frame, frame, space)


def _run_from_solution(controller: VariableStiffnessController, sol, fcheck: FieldCheck,
                       settings: tuple[float, float, str], wrench: Input | None,
                       loads: tuple[str, str, str]) -> ControlRun:
    n, model, data = controller.n, controller.robot.model, controller.robot.data
    rtol, atol, method = settings
    Y = sol.y.T
    theta, v, phi = Y[:, :n], Y[:, n:2 * n], Y[:, 2 * n:3 * n]
    supplied, dissipated, spring_work = Y[:, 3 * n], Y[:, 3 * n + 1], Y[:, 3 * n + 2]
    exists = fcheck.conservative
    kinetic, pot, seg_err = _storage(controller, theta, v, phi, exists)
    storage = kinetic + pot
    spring_like = spring_work
    if not controller.gravity_compensation:
        grav = np.array([pin.computePotentialEnergy(model, data, controller.configuration(x))
                         for x in theta])
        storage = storage + grav
        spring_like = spring_work + (grav - grav[0])
    kin_bal = (kinetic - kinetic[0]) + spring_like - (supplied - dissipated)
    return ControlRun(
        robot=controller.robot.name, t=sol.t, theta=theta, v=v, phi=phi, supplied=supplied,
        dissipated=dissipated, spring_work=spring_work, kinetic=kinetic, potential=pot,
        storage=storage, potential_exists=exists, field_check=fcheck,
        theta0=controller.theta0.copy(), rtol=rtol, atol=atol, method=method,
        nfev=int(sol.nfev), kinetic_balance_error=kin_bal, path_dependence=seg_err,
        wrench=_applied_wrench(controller, wrench, sol.t, theta, v, loads),
        wrench_frame=loads[0], frame=loads[1], space=loads[2])


def _loads(robot, wrench_frame, frame, space) -> tuple[str, str, str]:
    """``(wrench_frame, frame, space)`` checked; off se3 both frames are world_aligned."""
    space = robot.default_space if space is None else space
    check_option("space", space, SPACES)
    check_wrench_frame(wrench_frame, space)
    check_frame("frame", frame)
    return wrench_frame, task_frame(frame, space), space


# long: one entry point that validates, checks (84), integrates and books the energy
def simulate(controller: VariableStiffnessController, duration: float, wrench=None, *,
             wrench_frame: Frame = WRENCH_FRAME, frame: Frame = FRAME,
             space: Space | None = None, theta_start=None, v_start=None,
             joint_torque: Input | None = None, samples: int = 401,
             rtol: float = DEFAULT_RTOL, atol: float = DEFAULT_ATOL, method: Method = "DOP853",
             check_points=None, require_conservative: bool = False,
             progress: Callable[[float], None] | None = None,
             max_evaluations: int = 2_000_000) -> ControlRun:
    """Integrate the closed loop [G] (81) under (83) with ``scipy.integrate.solve_ivp``.

    The state is ``[θ, θ̇, φ, E_in, E_d, W_s]``: ``θ̈ = aba(q, θ̇, τ_c + τ_e)`` (Pinocchio's
    articulated-body algorithm, gravity of the model included), ``φ̇ = K_ctrl(θ) θ̇``,
    ``Ė_in = τ_eᵀθ̇``, ``Ė_d = θ̇ᵀDθ̇``, ``Ẇ_s = φᵀθ̇``, with
    ``τ_e = joint_torque(t, θ, θ̇) + J_Aᵀ F_A``.

    Parameters
    ----------
    controller:
        The law (:class:`~stiffness_pin.control.controller.VariableStiffnessController`).
    duration:
        Simulated time, s.
    wrench:
        The tip load: ``None``, a constant vector, or a callable ``F(t, θ, θ̇)``; ``[f; m]``
        (length 6) on se3, the task force in world axes (length 3 or 2) otherwise.
    wrench_frame:
        The frame ``A`` of ``wrench`` (default world_aligned: world axes at the tip point); off
        se3 it must be world_aligned.
    frame:
        The frame of the applied wrench recorded in the result (``ControlRun.wrench``).
    space:
        The task space of the wrench; default ``robot.default_space``.
    theta_start, v_start:
        The start: joint coordinates (default θ0) and velocities (default 0).
    joint_torque:
        A joint torque input ``τ(t, θ, θ̇)`` (length nv), e.g. a :class:`GuidedCycle`.
    samples, rtol, atol, method:
        Output samples and the integrator: explicit DOP853 (8th order) by default with
        ``rtol = atol = 1e-10``; the run's ``balance_error`` measures what that costs in energy.
    check_points, require_conservative:
        (84) is checked at ``check_points`` before the run; ``require_conservative`` raises when
        it fails.
    progress:
        ``progress(fraction)`` as the integrator advances (for a progress line).
    max_evaluations:
        The most right-hand-side calls.

    Returns
    -------
    ControlRun

    Raises
    ------
    ConvergenceError
        The integrator fails, needs more than ``max_evaluations`` calls (a singular or very stiff
        loop), or the field turns non-finite during the run.
    InvalidInputError
        A bad option, input shape, or (with ``require_conservative``) a field that fails (84).
    """
    robot, n = controller.robot, controller.n
    duration = _check_run_options(duration, samples, method, rtol, atol)
    loads = _loads(robot, wrench_frame, frame, space)
    wrench = _wrench_input(wrench, SPACE_DIM[loads[2]])
    require_conservative = check_bool("require_conservative", require_conservative)
    start = (controller.theta0.copy() if theta_start is None
             else as_vector("theta_start", theta_start, n))
    v0 = np.zeros(n) if v_start is None else as_vector("v_start", v_start, n)

    fcheck = controller.check(check_points)
    if require_conservative and not fcheck.conservative:
        raise InvalidInputError("k_theta (K_ctrl) fails (84): " + fcheck.describe())
    for p in fcheck.points:  # a D(θ) callable must stay positive semidefinite (E_d ≥ 0)
        check_positive_semidefinite("damping", controller.damping(p))

    rhs = _closed_loop(controller, _external_torque(robot, joint_torque, wrench, loads[0],
                                                    loads[2]),
                       duration, max_evaluations, progress)
    # φ(0) = the segment integral at the start, so a start off θ0 is a point of the field
    phi_start = segment_torque(start, controller.stiffness, controller.theta0)
    y0 = np.concatenate([start, v0, phi_start, np.zeros(3)])
    t_eval = np.linspace(0.0, duration, int(samples))
    # an explicit first step: scipy's initial-step guess can probe far off (overflow) when the
    # state scales are disparate (tiny wrist inertias); the step control grows it at once
    def diverged(t, y):  # on accepted steps only (a rejected trial stage may overshoot)
        speed = float(np.max(np.abs(y[n:2 * n]))) if n else 0.0
        return MAX_JOINT_SPEED - speed if np.isfinite(speed) else -1.0

    diverged.terminal = True
    sol = solve_ivp(rhs, (0.0, duration), y0, method=method, t_eval=t_eval, rtol=rtol, atol=atol,
                    first_step=min(1e-4, duration / 10), events=diverged)
    if sol.status == 1:
        raise ConvergenceError(
            f"the closed loop diverges: a joint speed passed {MAX_JOINT_SPEED:g} rad/s at t = "
            f"{sol.t_events[0][0]:.6g} s of {duration:g} s (an unstable or indefinite K_ctrl, "
            "too little damping, or a load it cannot hold)", iterations=int(sol.nfev))
    if not sol.success:
        raise ConvergenceError(f"the integrator failed: {sol.message}", iterations=int(sol.nfev))
    return _run_from_solution(controller, sol, fcheck, (rtol, atol, method), wrench, loads)
