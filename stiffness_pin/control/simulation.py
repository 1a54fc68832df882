"""Simulation of the closed loop (81) under the variable-stiffness law (83), with its energy books.

**Energy bookkeeping.** Because ``Ṁ − 2C`` is skew, the kinetic energy obeys
``d/dt(½ ξ̇ᵀMξ̇) = ξ̇ᵀ(τ_c + τ_e − g)``, hence, with ``W_s = ∫ φᵀ ξ̇ dt`` the work of the robot
against the controller spring,

    ΔT + W_s = E_in − E_d,     E_in = ∫ τ_eᵀ ξ̇ dt (supplied),  E_d = ∫ ξ̇ᵀ D ξ̇ dt (dissipated).

When ``K_ctrl`` is symmetric and exact (84), the potential ``V_f`` of
:func:`~stiffness_pin.control.controller.segment_potential` exists, the storage
``W = ½ ξ̇ᵀ M ξ̇ + V_f(ξ)`` of Lemma 2 exists and ``W(t) − W(0) = E_in − E_d ≤ E_in``: the loop is
passive from τ_e to ξ̇. ``W`` is evaluated independently of the integrated energy states (``crba``
for M, Gauss–Legendre quadrature or a closed form for V_f), so the residual of that equality is the
integrator's balance error. When ``K_ctrl`` is not exact no ``V_f`` exists; the same
straight-segment value is then reported as a *candidate* storage, and a closed cycle shows the
inequality failing.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
import pinocchio as pin
from scipy.integrate import solve_ivp

from ..errors import InvalidInputError, StiffnessPinError
from ..kinematics import SPACE_DIM, SPACE_ROWS, compute_kinematics, task_frame, task_jacobian
from ..options import CONTROL_RTOL
from ..validation import as_float_array, as_vector, check_finite, check_option
from .controller import (
    FieldCheck,
    VariableStiffnessController,
    check_positive_semidefinite,
    segment_potential,
    segment_torque,
)

#: an external input: ``f(t, angles, v) -> array`` (a pure function of time ignores both)
Input = Callable[[float, np.ndarray, np.ndarray], np.ndarray]
Method = Literal["DOP853", "RK45", "Radau", "LSODA"]

#: default integrator tolerances (DOP853): measured energy balance ~1e-11 J on runs of ~1 J
DEFAULT_RTOL = CONTROL_RTOL  # its home is ..options (the CLI's --help reads it)
DEFAULT_ATOL = 1e-10


# -- external inputs ------------------------------------------------------------------------

def sinusoid(amplitude, frequency: float, *, phase=0.0) -> Input:
    """``u(t) = amplitude · sin(2π f t + phase)`` (a vector per component), as an :data:`Input`."""
    a = check_finite("amplitude", as_float_array("amplitude", amplitude)).reshape(-1)
    ph = np.broadcast_to(np.asarray(phase, dtype=float), a.shape).copy()
    w = 2.0 * math.pi * float(frequency)
    return lambda t, angles, v: a * np.sin(w * t + ph)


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

        ξ_r(t) = ξ_c + a [cos θ − 1, ±sin θ] on joints (i, j),  θ = 2π N s(t / T_c),

    ``T_c = cycles · period``, ``s`` the :func:`smooth_step`, then held at ξ_c. The agent's torque
    ``τ_e = K_h (ξ_r − ξ) + D_h (ξ̇_r − ξ̇)`` is the input of (81); its work is the supplied energy.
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
        """``(ξ_r(t), ξ̇_r(t))``, the reference angles and their velocities."""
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

    def __call__(self, t: float, angles: np.ndarray, v: np.ndarray) -> np.ndarray:
        xr, vr = self.reference(t)
        return self.hand_stiffness * (xr - angles) + self.hand_damping * (vr - v)


# -- the run and its energy figures -----------------------------------------------------------

@dataclass
class ControlRun:
    """A closed-loop run of (81) under (83) with its energy bookkeeping (module docstring).

    Arrays are sampled at ``t`` (``samples`` points); ``angles`` and ``v`` are the joint
    coordinates and velocities. ``storage`` is ``T + V`` (+ the gravity potential without
    compensation) where ``V`` is ``V_f`` when ``potential_exists``, else the straight-segment
    candidate. ``passivity_margin = E_in − (W − W(0))``: non-negative at every sample for a
    passive loop (it equals ``E_d`` up to the balance error).
    """

    robot: str
    t: np.ndarray
    angles: np.ndarray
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
    angles0: np.ndarray
    rtol: float
    atol: float
    method: str
    nfev: int
    #: ``ΔT + W_s − (E_in − E_d)``: the integrator's balance with the integrated spring work
    kinetic_balance_error: np.ndarray = field(repr=False, default=None)
    #: ``max |φ(t) − ∫_{ξ0}^{ξ(t)} K dξ (segment)|``: zero for exact K_ctrl, path dependence else
    path_dependence: float = 0.0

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
        """The energy figures (J) for reports and ``--format json`` (keys named as the CLI's
        ``--xi0``: ``xi`` are the joint coordinates)."""
        return {
            "robot": self.robot,
            "duration_s": float(self.t[-1] - self.t[0]),
            "xi0_rad": self.angles0, "xi_final_rad": self.angles[-1], "v_final_rad_s": self.v[-1],
            "k_ctrl_check": self.field_check.as_dict(),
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
            "integrator": {"method": self.method, "rtol": self.rtol, "atol": self.atol,
                           "nfev": self.nfev},
            "units": {"energy": "J", "xi": "rad", "torque": "N·m"},
        }


# -- the simulation -------------------------------------------------------------------------

def _check_run_options(duration, samples, method, rtol, atol) -> float:
    try:
        duration = float(duration)
    except (TypeError, ValueError):
        raise InvalidInputError(f"duration must be a number of seconds; got {duration!r}") from None
    if not (np.isfinite(duration) and duration > 0):
        raise InvalidInputError(f"duration must be a positive number of seconds; got {duration!r}")
    if int(samples) < 2:
        raise InvalidInputError(f"samples must be at least 2; got {samples!r}")
    check_option("method", method, ("DOP853", "RK45", "Radau", "LSODA"))
    for name, tol in (("rtol", rtol), ("atol", atol)):
        _check_number(name, tol, positive=True)
    return duration


def _input_vector(name: str, value, size: int) -> np.ndarray:
    arr = np.asarray(value, dtype=float).reshape(-1)
    if arr.shape != (size,):
        raise InvalidInputError(f"{name} must return a vector of length {size}; got shape "
                                f"{np.shape(value)}")
    return arr


def _external_torque(robot, joint_torque: Input | None, tip_wrench: Input | None, frame: str,
                     space: str):
    """``τ_e(t, angles, v, q) = joint_torque + Jᵀ tip_wrench`` with ``J`` the task Jacobian."""
    n, m_wrench = robot.nv, SPACE_DIM[space]
    jframe, rows = task_frame(frame, space), SPACE_ROWS[space]

    def external(t, angles, v, q):
        tau = np.zeros(n)
        if joint_torque is not None:
            tau = tau + _input_vector("joint_torque", joint_torque(t, angles, v), n)
        if tip_wrench is not None:
            F = _input_vector("tip_wrench", tip_wrench(t, angles, v), m_wrench)
            J, _ = compute_kinematics(robot, q, jframe, False)
            tau = tau + J[rows].T @ F
        return tau

    return external


def _closed_loop(controller: VariableStiffnessController, external, duration: float,
                 max_evaluations: int, progress: Callable[[float], None] | None):
    """The right-hand side of the state ``[ξ, ξ̇, φ, E_in, E_d, W_s]`` (see :func:`simulate`)."""
    n, model, data = controller.n, controller.robot.model, controller.robot.data
    reached = [0.0]  # RK stages probe ahead and steps get rejected: report the furthest t
    calls = [0]

    def rhs(t, y):
        calls[0] += 1
        if calls[0] > max_evaluations:
            raise StiffnessPinError(
                f"the integrator needed more than {max_evaluations} evaluations before "
                f"t = {t:.6g} s of {duration:g} s: the closed loop is singular or very stiff there")
        if progress is not None and t > reached[0]:
            reached[0] = t
            progress(t / duration)
        angles, v, phi = y[:n], y[n:2 * n], y[2 * n:3 * n]
        q = controller.configuration(angles)
        K = controller.stiffness(angles)
        tau_c, D = controller.law(q, angles, v, phi)
        tau_e = external(t, angles, v, q)
        a = pin.aba(model, data, q, v, tau_c + tau_e)
        return np.concatenate([v, a, K @ v, [tau_e @ v, v @ D @ v, phi @ v]])

    return rhs


def _storage(controller: VariableStiffnessController, angles: np.ndarray, v: np.ndarray,
             phi: np.ndarray, exists: bool) -> tuple[np.ndarray, np.ndarray, float]:
    """``(T, V, max |φ − segment integral|)`` at the samples, independent of the energy states."""
    model, data = controller.robot.model, controller.robot.data
    kinetic = np.empty(len(angles))
    pot = np.empty(len(angles))
    seg_err = 0.0
    for k in range(len(angles)):
        q = controller.configuration(angles[k])
        M = pin.crba(model, data, q)
        M = np.triu(M) + np.triu(M, 1).T
        kinetic[k] = 0.5 * v[k] @ M @ v[k]
        # V_f when (84) holds; otherwise the straight-segment candidate (never a closed form
        # that the field does not have)
        pot[k] = (controller.spring_potential(angles[k]) if exists
                  else segment_potential(controller.stiffness, controller.angles0, angles[k]))
        seg = segment_torque(controller.stiffness, controller.angles0, angles[k])
        seg_err = max(seg_err, float(np.abs(phi[k] - seg).max()))
    return kinetic, pot, seg_err


def _run_from_solution(controller: VariableStiffnessController, sol, fcheck: FieldCheck,
                       rtol: float, atol: float, method: str) -> ControlRun:
    n, model, data = controller.n, controller.robot.model, controller.robot.data
    Y = sol.y.T
    angles, v, phi = Y[:, :n], Y[:, n:2 * n], Y[:, 2 * n:3 * n]
    supplied, dissipated, spring_work = Y[:, 3 * n], Y[:, 3 * n + 1], Y[:, 3 * n + 2]
    exists = fcheck.conservative
    kinetic, pot, seg_err = _storage(controller, angles, v, phi, exists)
    storage = kinetic + pot
    spring_like = spring_work
    if not controller.gravity_compensation:
        grav = np.array([pin.computePotentialEnergy(model, data, controller.configuration(x))
                         for x in angles])
        storage = storage + grav
        spring_like = spring_work + (grav - grav[0])
    kin_bal = (kinetic - kinetic[0]) + spring_like - (supplied - dissipated)
    return ControlRun(
        robot=controller.robot.name, t=sol.t, angles=angles, v=v, phi=phi, supplied=supplied,
        dissipated=dissipated, spring_work=spring_work, kinetic=kinetic, potential=pot,
        storage=storage, potential_exists=exists, field_check=fcheck,
        angles0=controller.angles0.copy(), rtol=rtol, atol=atol, method=method,
        nfev=int(sol.nfev), kinetic_balance_error=kin_bal, path_dependence=seg_err)


def simulate(controller: VariableStiffnessController, duration: float, *, angles_init=None,
             v_init=None, joint_torque: Input | None = None, tip_wrench: Input | None = None,
             frame: str = "world_aligned", space: str | None = None, samples: int = 401,
             rtol: float = DEFAULT_RTOL, atol: float = DEFAULT_ATOL, method: Method = "DOP853",
             check_points=None, require_conservative: bool = False,
             progress: Callable[[float], None] | None = None,
             max_evaluations: int = 2_000_000) -> ControlRun:
    """Integrate the closed loop (81) under (83) with ``scipy.integrate.solve_ivp``.

    The state is ``[ξ, ξ̇, φ, E_in, E_d, W_s]``: ``ξ̈ = aba(q, ξ̇, τ_c + τ_e)`` (Pinocchio's
    articulated-body algorithm, gravity of the model included), ``φ̇ = K_ctrl(ξ) ξ̇``,
    ``Ė_in = τ_eᵀξ̇``, ``Ė_d = ξ̇ᵀDξ̇``, ``Ẇ_s = φᵀξ̇``. ``τ_e = joint_torque(t, ξ, ξ̇) +
    Jᵀ tip_wrench(t, ξ, ξ̇)`` with ``J = task_jacobian(robot, q, frame, space)`` (wrench in that
    frame, length 6/3/2 for se3/translation/planar; ``space`` defaults to the robot's). The run
    starts at ``angles_init`` (default ξ0) with joint velocities ``v_init`` (default 0).

    Integrator: explicit DOP853 (8th order) by default with ``rtol = atol = 1e-10``; the run's
    ``balance_error`` measures what that costs in energy. Before the run, (84) is checked at
    ``check_points``; ``require_conservative`` raises when it fails. ``progress(fraction)`` is
    called as the integrator advances (for a progress line). More than ``max_evaluations``
    right-hand-side calls (a singular or very stiff loop) raise ``StiffnessPinError``.
    """
    robot, n = controller.robot, controller.n
    duration = _check_run_options(duration, samples, method, rtol, atol)
    space = robot.default_space if space is None else space
    if tip_wrench is not None:
        task_jacobian(robot, robot.q0, frame, space)  # validates frame and space
    start = (controller.angles0.copy() if angles_init is None
             else as_vector("angles_init", angles_init, n))
    v_start = np.zeros(n) if v_init is None else as_vector("v_init", v_init, n)

    fcheck = controller.check(check_points)
    if require_conservative and not fcheck.conservative:
        raise InvalidInputError("k_ctrl fails (84): " + fcheck.summary())
    for p in fcheck.points:  # a D(ξ) callable must stay positive semidefinite (E_d ≥ 0)
        check_positive_semidefinite("damping", controller.damping(p))

    rhs = _closed_loop(controller, _external_torque(robot, joint_torque, tip_wrench, frame, space),
                       duration, max_evaluations, progress)
    # φ(0) = the segment integral at the start, so a start off ξ0 is a point of the field
    phi_start = segment_torque(controller.stiffness, controller.angles0, start)
    y0 = np.concatenate([start, v_start, phi_start, np.zeros(3)])
    t_eval = np.linspace(0.0, duration, int(samples))
    # an explicit first step: scipy's initial-step guess can probe far off (overflow) when the
    # state scales are disparate (tiny wrist inertias); the step control grows it at once
    sol = solve_ivp(rhs, (0.0, duration), y0, method=method, t_eval=t_eval, rtol=rtol, atol=atol,
                    first_step=min(1e-4, duration / 10))
    if not sol.success:
        raise StiffnessPinError(f"the integrator failed: {sol.message}")
    return _run_from_solution(controller, sol, fcheck, rtol, atol, method)
