"""Passivity-based variable-stiffness joint control (Sec. VII-B, Lemma 2, Proposition 6).

The closed loop is the rigid-body dynamics (81)

    M(ξ) ξ̈ + C(ξ, ξ̇) ξ̇ + g(ξ) = τ_c + τ_e

under the joint control law (82)/(83) with a configuration-dependent stiffness ``K_ctrl(ξ)``.

**Sign convention.** (83) prints ``τ_c = g(ξ) − D(ξ) ξ̇ + ∫_{ξ0}^{ξ} K_ctrl dξ``. Read with (85) and
Lemma 2 (the elastic force is ``f = −∇V_f``), the integral is the torque an external agent has to
apply to hold the spring at ξ (the sign of τ in the joint-based strategy (68c)); the controller
applies its reaction. With a positive-definite stiffness the restoring torque is therefore

    φ(ξ) = ∫_{ξ0}^{ξ} K_ctrl(ξ) dξ          (85), carried as ODE state: φ̇ = K_ctrl(ξ) ξ̇
    τ_c  = g(ξ) − D(ξ) ξ̇ − φ               (83), implemented

so that ξ0 is a stable rest point and ``V_f`` (``∇V_f = φ``) is bounded below near ξ0; with ``+φ``
the spring would push away from ξ0. ``φ`` is integrated along the actual trajectory, so the law is
well defined even when the integral is path dependent (``K_ctrl`` not exact, (84) fails).

**Energy bookkeeping.** Because ``Ṁ − 2C`` is skew, the kinetic energy obeys
``d/dt(½ ξ̇ᵀMξ̇) = ξ̇ᵀ(τ_c + τ_e − g)``, hence, with ``W_s = ∫ φᵀ ξ̇ dt`` the work of the robot
against the controller spring,

    ΔT + W_s = E_in − E_d,     E_in = ∫ τ_eᵀ ξ̇ dt (supplied),  E_d = ∫ ξ̇ᵀ D ξ̇ dt (dissipated).

When ``K_ctrl`` is symmetric and exact (84), ``φ = ∇V_f`` with the potential
``V_f(ξ) = ∫_0^1 (1 − s) dᵀ K_ctrl(ξ0 + s d) d ds``, ``d = ξ − ξ0`` (the integral form of Taylor's
remainder: the straight-segment path integral of φ, which is path independent), the storage
``W = ½ ξ̇ᵀ M ξ̇ + V_f(ξ)`` of Lemma 2 exists and ``W(t) − W(0) = E_in − E_d ≤ E_in``: the loop is
passive from τ_e to ξ̇. ``W`` is evaluated independently of the integrated energy states (``crba``
for M, Gauss–Legendre quadrature or a closed form for V_f), so the residual of that equality is the
integrator's balance error. When ``K_ctrl`` is not exact no ``V_f`` exists; the same
straight-segment value is then reported as a *candidate* storage, and a closed cycle shows the
inequality failing.
"""

from __future__ import annotations

import ast
import functools
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
import pinocchio as pin
from scipy.integrate import solve_ivp

from ..errors import InvalidInputError, StiffnessPinError
from ..kinematics import SPACE_DIM, SPACE_ROWS, compute_kinematics, task_frame, task_jacobian
from ..properties import FieldReport, check_field
from ..robot import Robot
from ..validation import as_float_array, as_stiffness_matrix, as_vector, check_finite, check_option

StiffnessField = Callable[[np.ndarray], np.ndarray]
#: an external input: ``f(t, ξ, ξ̇) -> array`` (a pure function of time ignores ξ and ξ̇)
Input = Callable[[float, np.ndarray, np.ndarray], np.ndarray]
Method = Literal["DOP853", "RK45", "Radau", "LSODA"]

#: default integrator tolerances (DOP853): measured energy balance ~1e-11 J on runs of ~1 J
DEFAULT_RTOL = 1e-10
DEFAULT_ATOL = 1e-10
_GL_NODES = 16


# -- gravity, the straight-segment integrals ------------------------------------------------

def gravity_torque(robot: Robot, xi) -> np.ndarray:
    """``g(ξ)`` of (81)/(83) with ``pin.computeGeneralizedGravity`` (= ``rnea(q, 0, 0)``)."""
    q = _configuration(robot, as_vector("xi", xi, robot.nv))
    return pin.computeGeneralizedGravity(robot.model, robot.data, q).copy()


@functools.lru_cache(maxsize=8)
def _gauss_legendre(nodes: int) -> tuple[np.ndarray, np.ndarray]:
    s, w = np.polynomial.legendre.leggauss(nodes)
    return 0.5 * (s + 1.0), 0.5 * w


def segment_torque(k_ctrl: StiffnessField, xi0, xi, nodes: int = _GL_NODES) -> np.ndarray:
    """``∫_{ξ0}^{ξ} K_ctrl dξ`` (85) along the straight segment: ``∫_0^1 K(ξ0 + s d) d ds``."""
    xi0 = np.asarray(xi0, dtype=float)
    d = np.asarray(xi, dtype=float) - xi0
    s, w = _gauss_legendre(nodes)
    return sum(wk * (np.asarray(k_ctrl(xi0 + sk * d), dtype=float) @ d)
               for sk, wk in zip(s, w, strict=True))


def segment_potential(k_ctrl: StiffnessField, xi0, xi, nodes: int = _GL_NODES) -> float:
    """``V(ξ) = ∫_0^1 (1 − s) dᵀ K_ctrl(ξ0 + s d) d ds``, ``d = ξ − ξ0``.

    The straight-segment integral of :func:`segment_torque`. It is the potential ``V_f`` of
    Lemma 2 (``∇V_f = φ``, ``∇²V_f = K_ctrl``) exactly when ``K_ctrl`` is symmetric and exact (84);
    otherwise it is only a function of ξ that no path integral of φ matches.
    """
    xi0 = np.asarray(xi0, dtype=float)
    d = np.asarray(xi, dtype=float) - xi0
    s, w = _gauss_legendre(nodes)
    return float(sum(wk * (1.0 - sk) * (d @ np.asarray(k_ctrl(xi0 + sk * d), dtype=float) @ d)
                     for sk, wk in zip(s, w, strict=True)))


# -- the pre-run check (84) ----------------------------------------------------------------

@dataclass(frozen=True)
class FieldCheck:
    """Symmetry and exactness (84) of ``K_ctrl`` at several points (``check_field`` at each)."""

    points: np.ndarray
    reports: tuple[FieldReport, ...]

    @property
    def symmetric(self) -> bool:
        return all(r.symmetric for r in self.reports)

    @property
    def exact(self) -> bool:
        return all(r.exact for r in self.reports)

    @property
    def conservative(self) -> bool:
        """Symmetric and exact at every point: Proposition 6 applies."""
        return self.symmetric and self.exact

    @property
    def max_symmetry_residual(self) -> float:
        return max(r.symmetry_residual for r in self.reports)

    @property
    def max_exactness_residual(self) -> float:
        return max(r.exactness_residual for r in self.reports)

    def summary(self) -> str:
        verdict = ("symmetric and exact: passive by Proposition 6" if self.conservative else
                   "not " + " and not ".join(
                       w for w, ok in (("symmetric", self.symmetric), ("exact", self.exact))
                       if not ok) + ": Proposition 6 does not apply")
        return (f"K_ctrl at {len(self.reports)} points: {verdict} (max |K − Kᵀ| = "
                f"{self.max_symmetry_residual:.3g}, max exactness residual (84) = "
                f"{self.max_exactness_residual:.3g})")

    def as_dict(self) -> dict:
        return {
            "points": self.points, "symmetric": self.symmetric, "exact": self.exact,
            "conservative": self.conservative,
            "symmetry_residuals": [r.symmetry_residual for r in self.reports],
            "exactness_residuals": [r.exactness_residual for r in self.reports],
            "exactness_tolerances": [r.exactness_tolerance for r in self.reports],
        }


def default_check_points(xi0, count: int = 5, spread: float = 0.5,
                         rng: int | np.random.Generator = 0) -> np.ndarray:
    """``ξ0`` and ``count − 1`` points drawn uniformly within ``±spread`` rad around it."""
    xi0 = np.asarray(xi0, dtype=float)
    rng = np.random.default_rng(rng)
    return np.vstack([xi0, xi0 + rng.uniform(-spread, spread, (max(count, 1) - 1, xi0.size))])


def check_control_stiffness(k_ctrl: StiffnessField, points, *, h: float = 1e-5,
                            rtol: float = 1e-6) -> FieldCheck:
    """Check (84), symmetry and exactness of ``K_ctrl``, with :func:`check_field` at ``points``."""
    pts = check_finite("points", as_float_array("points", points))
    if pts.ndim == 1:
        pts = pts[None, :]
    if pts.ndim != 2 or pts.shape[0] == 0:
        raise InvalidInputError(f"points must be an (m, n) array of joint coordinates; got shape "
                                f"{pts.shape}")
    reports = tuple(check_field(k_ctrl, p, h=h, rtol=rtol) for p in pts)
    return FieldCheck(pts, reports)


# -- the controller -------------------------------------------------------------------------

class VariableStiffnessController:
    """The joint control law (83), ``τ_c = g(ξ) − D(ξ) ξ̇ − φ`` with ``φ = ∫_{ξ0}^{ξ} K_ctrl dξ``.

    Parameters
    ----------
    robot:
        The robot; every joint must have one velocity coordinate (revolute, prismatic or
        continuous). ξ are joint coordinates (``Robot.angles_from_configuration``), length nv.
    k_ctrl:
        ``K_ctrl(ξ) -> (nv, nv)``, the commanded joint stiffness (N·m/rad).
    damping:
        ``D``: a scalar, a length-nv vector (diagonal), an (nv, nv) matrix, or a callable
        ``D(ξ)``; it must be positive semidefinite (N·m·s/rad).
    xi0:
        The rest configuration ξ0 (joint coordinates); default the robot's ``q0``.
    potential:
        Optional closed form of ``V_f(ξ)`` (with ``V_f(ξ0) = 0``, ``∇V_f = φ``); otherwise
        :func:`segment_potential` is used when (84) holds.
    gravity_compensation:
        Include ``g(ξ)`` (83). Without it the gravity potential
        (``pin.computePotentialEnergy``) is added to the storage so the bookkeeping stays exact.
    """

    def __init__(self, robot: Robot, k_ctrl: StiffnessField, damping=0.0, xi0=None, *,
                 potential: Callable[[np.ndarray], float] | None = None,
                 gravity_compensation: bool = True):
        bad = [j.name for j in robot.joints if j.nv != 1]
        if bad:
            raise InvalidInputError(
                f"robot: the controller needs one velocity coordinate per joint; "
                f"{', '.join(bad)} have more")
        if not callable(k_ctrl):
            raise InvalidInputError("k_ctrl must be a callable K_ctrl(xi) -> (nv, nv) matrix")
        self.robot = robot
        self.n = robot.nv
        self._k = k_ctrl
        self.xi0 = (robot.angles_from_configuration(robot.q0) if xi0 is None
                    else as_vector("xi0", xi0, self.n))
        if callable(damping):
            self._d = damping
        else:
            D = as_stiffness_matrix("damping", damping, self.n)
            _check_psd("damping", D)
            self._d = lambda xi, D=D: D
        self.potential = potential
        self.gravity_compensation = bool(gravity_compensation)
        self.stiffness(self.xi0)  # fail early on a wrongly shaped field
        _check_psd("damping", self.damping(self.xi0))

    def stiffness(self, xi: np.ndarray) -> np.ndarray:
        K = np.asarray(self._k(xi), dtype=float)
        if K.shape != (self.n, self.n):
            raise InvalidInputError(f"k_ctrl must return an ({self.n}, {self.n}) matrix; got "
                                    f"shape {K.shape}")
        if not np.all(np.isfinite(K)):
            raise StiffnessPinError(f"k_ctrl is not finite at xi = {np.round(xi, 6).tolist()}")
        return K

    def damping(self, xi: np.ndarray) -> np.ndarray:
        D = np.asarray(self._d(xi), dtype=float)
        if D.shape != (self.n, self.n) or not np.all(np.isfinite(D)):
            raise InvalidInputError(f"damping must give a finite ({self.n}, {self.n}) matrix; "
                                    f"got shape {D.shape}")
        return D

    def configuration(self, xi: np.ndarray) -> np.ndarray:
        return _configuration(self.robot, xi)

    def gravity(self, xi: np.ndarray) -> np.ndarray:
        """``g(ξ)``, the gravity cancellation term of (83)."""
        q = self.configuration(np.asarray(xi, dtype=float))
        return pin.computeGeneralizedGravity(self.robot.model, self.robot.data, q).copy()

    def torque(self, xi, v, phi) -> np.ndarray:
        """``τ_c = g(ξ) − D(ξ) ξ̇ − φ`` (83) with the restoring sign (module docstring)."""
        xi, v, phi = (np.asarray(a, dtype=float) for a in (xi, v, phi))
        g = self.gravity(xi) if self.gravity_compensation else 0.0
        return g - self.damping(xi) @ v - phi

    def check(self, points=None) -> FieldCheck:
        """The pre-run check (84) at ``points`` (default :func:`default_check_points`)."""
        pts = default_check_points(self.xi0) if points is None else points
        return check_control_stiffness(self.stiffness, pts)

    def spring_potential(self, xi) -> float:
        """``V_f(ξ)``: the closed form if given, else :func:`segment_potential`."""
        if self.potential is not None:
            return float(self.potential(np.asarray(xi, dtype=float)))
        return segment_potential(self.stiffness, self.xi0, xi)


def _configuration(robot: Robot, xi: np.ndarray) -> np.ndarray:
    if robot.nq == robot.nv:
        return xi
    return pin.integrate(robot.model, pin.neutral(robot.model), xi)


def _check_psd(name: str, D: np.ndarray) -> None:
    S = 0.5 * (D + D.T)
    lo = float(np.linalg.eigvalsh(S).min())
    if lo < -1e-12 * max(1.0, float(np.abs(S).max())):
        raise InvalidInputError(f"{name} must be positive semidefinite; smallest eigenvalue of its "
                                f"symmetric part is {lo:.6g}")


# -- external inputs ------------------------------------------------------------------------

def sinusoid(amplitude, frequency: float, phase: float = 0.0) -> Input:
    """``u(t) = amplitude · sin(2π f t + phase)`` (a vector per component), as an :data:`Input`."""
    a = check_finite("amplitude", as_float_array("amplitude", amplitude)).reshape(-1)
    ph = np.broadcast_to(np.asarray(phase, dtype=float), a.shape).copy()
    w = 2.0 * math.pi * float(frequency)
    return lambda t, xi, v: a * np.sin(w * t + ph)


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
            val = getattr(self, name)
            if not (np.isfinite(val) and val > 0):
                raise InvalidInputError(f"{name} must be a positive number; got {val!r}")
        for name in ("hand_stiffness", "hand_damping"):
            val = getattr(self, name)
            if not (np.isfinite(val) and val >= 0):
                raise InvalidInputError(f"{name} must be a non-negative number; got {val!r}")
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

    def __call__(self, t: float, xi: np.ndarray, v: np.ndarray) -> np.ndarray:
        xr, vr = self.reference(t)
        return self.hand_stiffness * (xr - xi) + self.hand_damping * (vr - v)


# -- the simulation -------------------------------------------------------------------------

@dataclass
class ControlRun:
    """A closed-loop run of (81) under (83) with its energy bookkeeping (module docstring).

    Arrays are sampled at ``t`` (``samples`` points). ``storage`` is ``T + V`` (+ the gravity
    potential without compensation) where ``V`` is ``V_f`` when ``potential_exists``, else the
    straight-segment candidate. ``passivity_margin = E_in − (W − W(0))``: non-negative at every
    sample for a passive loop (it equals ``E_d`` up to the balance error).
    """

    robot: str
    t: np.ndarray
    xi: np.ndarray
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
    xi0: np.ndarray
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
        """The energy figures (J) for reports and ``--format json``."""
        return {
            "robot": self.robot,
            "duration_s": float(self.t[-1] - self.t[0]),
            "xi0_rad": self.xi0, "xi_final_rad": self.xi[-1], "v_final_rad_s": self.v[-1],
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


def simulate(controller: VariableStiffnessController, duration: float, *, xi_init=None,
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
    frame, length 6/3/2 for se3/translation/planar; ``space`` defaults to the robot's).

    Integrator: explicit DOP853 (8th order) by default with ``rtol = atol = 1e-10``; the run's
    ``balance_error`` measures what that costs in energy. Before the run, (84) is checked at
    ``check_points``; ``require_conservative`` raises when it fails. ``progress(fraction)`` is
    called as the integrator advances (for a progress line). More than ``max_evaluations``
    right-hand-side calls (a singular or very stiff loop) raise ``StiffnessPinError``.
    """
    robot = controller.robot
    n = controller.n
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
        if not (np.isfinite(tol) and tol > 0):
            raise InvalidInputError(f"{name} must be a positive number; got {tol!r}")
    space = robot.default_space if space is None else space
    if tip_wrench is not None:
        task_jacobian(robot, robot.q0, frame, space)  # validates frame and space
    xi_start = controller.xi0.copy() if xi_init is None else as_vector("xi_init", xi_init, n)
    v_start = np.zeros(n) if v_init is None else as_vector("v_init", v_init, n)

    fcheck = controller.check(check_points)
    if require_conservative and not fcheck.conservative:
        raise InvalidInputError("k_ctrl fails (84): " + fcheck.summary())
    for p in fcheck.points:  # a D(ξ) callable must stay positive semidefinite (E_d ≥ 0)
        _check_psd("damping", controller.damping(p))

    model, data = robot.model, robot.data
    m_wrench = SPACE_DIM[space]
    jframe, rows = task_frame(frame, space), SPACE_ROWS[space]

    def external(t, xi, v, q):
        tau = np.zeros(n)
        if joint_torque is not None:
            tau = tau + _input_vector("joint_torque", joint_torque(t, xi, v), n)
        if tip_wrench is not None:
            F = _input_vector("tip_wrench", tip_wrench(t, xi, v), m_wrench)
            J, _ = compute_kinematics(robot, q, jframe, False)
            tau = tau + J[rows].T @ F
        return tau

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
        xi, v, phi = y[:n], y[n:2 * n], y[2 * n:3 * n]
        q = controller.configuration(xi)
        K = controller.stiffness(xi)
        D = controller.damping(xi)
        tau_c = -(D @ v) - phi  # (83), restoring sign
        if controller.gravity_compensation:
            tau_c = tau_c + pin.computeGeneralizedGravity(model, data, q)
        tau_e = external(t, xi, v, q)
        a = pin.aba(model, data, q, v, tau_c + tau_e)
        return np.concatenate([v, a, K @ v, [tau_e @ v, v @ D @ v, phi @ v]])

    # φ(0) = the segment integral at the start, so a start off ξ0 is a point of the field
    phi_start = segment_torque(controller.stiffness, controller.xi0, xi_start)
    y0 = np.concatenate([xi_start, v_start, phi_start, np.zeros(3)])
    t_eval = np.linspace(0.0, float(duration), int(samples))
    # an explicit first step: scipy's initial-step guess can probe far off (overflow) when the
    # state scales are disparate (tiny wrist inertias); the step control grows it at once
    sol = solve_ivp(rhs, (0.0, duration), y0, method=method, t_eval=t_eval, rtol=rtol, atol=atol,
                    first_step=min(1e-4, duration / 10))
    if not sol.success:
        raise StiffnessPinError(f"the integrator failed: {sol.message}")
    Y = sol.y.T
    xi, v, phi = Y[:, :n], Y[:, n:2 * n], Y[:, 2 * n:3 * n]
    supplied, dissipated, spring_work = Y[:, 3 * n], Y[:, 3 * n + 1], Y[:, 3 * n + 2]

    kinetic = np.empty(len(t_eval))
    pot = np.empty(len(t_eval))
    seg_err = 0.0
    exists = fcheck.conservative
    for k in range(len(t_eval)):
        q = controller.configuration(xi[k])
        M = pin.crba(model, data, q)
        M = np.triu(M) + np.triu(M, 1).T
        kinetic[k] = 0.5 * v[k] @ M @ v[k]
        # V_f when (84) holds; otherwise the straight-segment candidate (never a closed form
        # that the field does not have)
        pot[k] = (controller.spring_potential(xi[k]) if exists
                  else segment_potential(controller.stiffness, controller.xi0, xi[k]))
        seg = segment_torque(controller.stiffness, controller.xi0, xi[k])
        seg_err = max(seg_err, float(np.abs(phi[k] - seg).max()))
    storage = kinetic + pot
    if not controller.gravity_compensation:
        grav = np.array([pin.computePotentialEnergy(model, data, controller.configuration(x))
                         for x in xi])
        storage = storage + grav
        spring_like = spring_work + (grav - grav[0])
    else:
        spring_like = spring_work
    kin_bal = (kinetic - kinetic[0]) + spring_like - (supplied - dissipated)
    return ControlRun(
        robot=robot.name, t=sol.t, xi=xi, v=v, phi=phi, supplied=supplied,
        dissipated=dissipated, spring_work=spring_work, kinetic=kinetic, potential=pot,
        storage=storage, potential_exists=exists, field_check=fcheck, xi0=controller.xi0.copy(),
        rtol=rtol, atol=atol, method=method, nfev=int(sol.nfev), kinetic_balance_error=kin_bal,
        path_dependence=seg_err)


def _input_vector(name: str, value, size: int) -> np.ndarray:
    arr = np.asarray(value, dtype=float).reshape(-1)
    if arr.shape != (size,):
        raise InvalidInputError(f"{name} must return a vector of length {size}; got shape "
                                f"{np.shape(value)}")
    return arr


# -- stiffness fields: the defaults, and the paper's K4 ----------------------------------------

def hardening_diagonal(k, xi0, alpha: float = 1.0) -> tuple[StiffnessField, Callable]:
    """``K = diag(k_i (1 + α d_i²))``, ``d = ξ − ξ0``: diagonal ``diag(f_i(ξ_i))``, symmetric and
    exact (the simplest law after Proposition 6). Returns ``(K, V_f)`` with the closed form
    ``V_f = Σ k_i (d_i²/2 + α d_i⁴/12)``.
    """
    k = np.asarray(k, dtype=float)
    x0 = np.asarray(xi0, dtype=float)

    def K(xi):
        d = np.asarray(xi) - x0
        return np.diag(k * (1.0 + alpha * d * d))

    def V(xi):
        d = np.asarray(xi) - x0
        return float(np.sum(k * (0.5 * d * d + alpha * d ** 4 / 12.0)))

    return K, V


def coupled_hessian(k, xi0, beta: float) -> tuple[StiffnessField, Callable]:
    """A non-diagonal exact field: the Hessian of
    ``U(ξ) = Σ ½ k_i d_i² + β Σ_{i<n} (1 − cos(d_i − d_{i+1}))``, ``d = ξ − ξ0``:

        K = diag(k) + β Σ_i cos(d_i − d_{i+1}) (e_i − e_{i+1})(e_i − e_{i+1})ᵀ.

    Symmetric and exact (a Hessian), positive definite when ``min k > 4|β|``. ``U`` has zero value
    and gradient at ξ0, so ``V_f = U`` (returned as the closed form).
    """
    k = np.asarray(k, dtype=float)
    x0 = np.asarray(xi0, dtype=float)
    n = k.size

    B = np.eye(n - 1, n) - np.eye(n - 1, n, 1)  # rows e_i − e_{i+1}
    Kd = np.diag(k)

    def K(xi):
        d = np.asarray(xi) - x0
        c = beta * np.cos(B @ d)
        return Kd + (B.T * c) @ B

    def V(xi):
        d = np.asarray(xi) - x0
        return float(0.5 * np.sum(k * d * d) + beta * np.sum(1.0 - np.cos(d[:-1] - d[1:])))

    return K, V


def k4_shifted(shift=(20.0, 10.0)) -> StiffnessField:
    """The two-link K4 of (64), ``diag(10 sin ξ2, 20 cos ξ1)``, plus a constant ``diag(shift)``.

    Symmetric but not exact: ``∂K11/∂ξ2 = 10 cos ξ2 ≠ ∂K12/∂ξ1 = 0``. The shift keeps it positive
    definite near the two-link ``ξ0 = (1.21, −1.09)`` without changing its (non-)exactness.
    """
    s = np.asarray(shift, dtype=float)

    def K(xi):
        return np.diag([s[0] + 10.0 * math.sin(xi[1]), s[1] + 20.0 * math.cos(xi[0])])

    return K


# -- a small, safe expression language for K_ctrl ------------------------------------------------

_FUNCS1: dict[str, Callable[[float], float]] = {
    "sin": np.sin, "cos": np.cos, "tan": np.tan, "exp": np.exp, "log": np.log, "sqrt": np.sqrt,
    "tanh": np.tanh, "sinh": np.sinh, "cosh": np.cosh, "abs": np.abs, "atan": np.arctan,
}
_BINOPS = {ast.Add: np.add, ast.Sub: np.subtract, ast.Mult: np.multiply, ast.Div: np.divide,
           ast.Pow: np.power, ast.MatMult: np.matmul}
_UNOPS = {ast.UAdd: np.positive, ast.USub: np.negative}
EXPRESSION_HELP = (
    "EXPR: a matrix expression in xi1..xin (joint coordinates, rad) and d1..dn (= xi_i − xi0_i); "
    "numbers, pi, + - * / ** @, sin cos tan exp log sqrt tanh sinh cosh abs atan, diag(a1, ..., "
    "an), eye(), nested lists [[..], [..]]. A scalar s means s·I, a list [a1, ..., an] means "
    "diag(a1, ..., an). Example: 'diag(30 + 10*sin(xi2), 20 + 20*cos(xi1))'.")


def parse_stiffness_expression(text: str, n: int, xi0) -> StiffnessField:
    """Compile ``text`` (see :data:`EXPRESSION_HELP`) into ``K_ctrl(ξ) -> (n, n)``.

    The text is parsed with :mod:`ast` and only whitelisted nodes are accepted (numbers, the
    names above, arithmetic, calls of the listed functions, lists); the tree is turned into
    closures, nothing is passed to ``eval``. Errors raise ``InvalidInputError`` naming k_ctrl.
    """
    if not isinstance(text, str) or not text.strip():
        raise InvalidInputError("k_ctrl: expected a non-empty expression")
    if len(text) > 5000:
        raise InvalidInputError("k_ctrl: expression longer than 5000 characters")
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError as exc:
        raise InvalidInputError(f"k_ctrl: syntax error in {text!r}: {exc.msg}") from None
    x0 = as_vector("xi0", xi0, n)
    names = {f"xi{i + 1}": ("xi", i) for i in range(n)} | {f"d{i + 1}": ("d", i) for i in range(n)}
    fn = _compile(tree.body, names, n, text)

    def K(xi):
        xi = np.asarray(xi, dtype=float)
        with np.errstate(all="ignore"):
            val = np.asarray(fn(xi, xi - x0), dtype=float)
        if val.ndim == 0:
            return float(val) * np.eye(n)
        if val.shape == (n,):
            return np.diag(val)
        if val.shape == (n, n):
            return val
        raise InvalidInputError(f"k_ctrl {text!r} must give a scalar, {n} values or an ({n}, {n})"
                                f" matrix; got shape {val.shape}")

    # shape errors and a field undefined at the rest point surface now, not mid-run (values
    # that turn non-finite elsewhere are caught by the controller during the run)
    if not np.all(np.isfinite(K(x0))):
        raise InvalidInputError(f"k_ctrl {text!r} is not finite at xi0 = {x0.tolist()}")
    return K


def _compile(node: ast.AST, names: dict, n: int, text: str):
    def err(what: str):
        return InvalidInputError(
            f"k_ctrl: {what} is not allowed in {text!r} (allowed: numbers, pi, xi1..xi{n}, "
            f"d1..d{n}, + - * / ** @, {', '.join(_FUNCS1)}, diag, eye, [..] lists)")

    if isinstance(node, ast.Constant):
        if isinstance(node.value, bool) or not isinstance(node.value, (int, float)):
            raise err(f"constant {node.value!r}")
        c = float(node.value)
        return lambda xi, d: c
    if isinstance(node, ast.Name):
        if node.id == "pi":
            return lambda xi, d: math.pi
        if node.id not in names:
            raise InvalidInputError(
                f"k_ctrl: unknown name {node.id!r} in {text!r} (variables: xi1..xi{n}, d1..d{n},"
                f" pi)")
        kind, i = names[node.id]
        return (lambda xi, d: xi[i]) if kind == "xi" else (lambda xi, d: d[i])
    if isinstance(node, ast.BinOp) and type(node.op) in _BINOPS:
        op, a, b = _BINOPS[type(node.op)], _compile(node.left, names, n, text), _compile(
            node.right, names, n, text)
        return lambda xi, d: op(np.asarray(a(xi, d)), np.asarray(b(xi, d)))
    if isinstance(node, ast.UnaryOp) and type(node.op) in _UNOPS:
        op, a = _UNOPS[type(node.op)], _compile(node.operand, names, n, text)
        return lambda xi, d: op(np.asarray(a(xi, d)))
    if isinstance(node, (ast.List, ast.Tuple)):
        items = [_compile(e, names, n, text) for e in node.elts]
        return lambda xi, d: np.array([it(xi, d) for it in items], dtype=float)
    if isinstance(node, ast.Call):
        if not isinstance(node.func, ast.Name) or node.keywords:
            raise err("this call")
        name = node.func.id
        args = [_compile(e, names, n, text) for e in node.args]
        if name in _FUNCS1:
            if len(args) != 1:
                raise InvalidInputError(f"k_ctrl: {name}() takes one argument in {text!r}")
            f, a = _FUNCS1[name], args[0]
            return lambda xi, d: f(np.asarray(a(xi, d), dtype=float))
        if name == "diag":
            if len(args) != n:
                raise InvalidInputError(f"k_ctrl: diag() needs {n} arguments (one per joint); "
                                        f"got {len(args)} in {text!r}")
            return lambda xi, d: np.diag([float(a(xi, d)) for a in args])
        if name == "eye":
            if args:
                raise InvalidInputError(f"k_ctrl: eye() takes no argument in {text!r}")
            return lambda xi, d: np.eye(n)
        raise err(f"function {name!r}")
    raise err(f"syntax {type(node).__name__}")


def default_stiffness_expression(n: int, k: float = 20.0) -> str:
    """The documented exact default: ``k·diag(1 + d1**2, ..., 1 + dn**2)`` (N·m/rad)."""
    return f"{k:g}*diag(" + ", ".join(f"1 + d{i + 1}**2" for i in range(n)) + ")"
