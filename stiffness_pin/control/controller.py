"""Passivity-based variable-stiffness joint control ([G] Sec. VII-B, Lemma 2, Proposition 6).

The closed loop is the rigid-body dynamics [G] (81)

    M(θ) θ̈ + C(θ, θ̇) θ̇ + g(θ) = τ_c + τ_e

under the joint control law [G] (82)/(83) with a configuration-dependent stiffness
``K_ctrl(θ)`` (the parameter ``k_theta``); θ are joint coordinates (``theta``, length nv; [G]
writes θ), ``q`` the Pinocchio configuration (length nq).

**Sign convention.** [G] (83) prints ``τ_c = g(θ) − D(θ) θ̇ + ∫_{θ0}^{θ} K_ctrl dθ``. Read with
(85) and Lemma 2 (the elastic force is ``f = −∇V_f``), the integral is the torque an external agent
has to apply to hold the spring at θ (the sign of τ in the joint-based strategy (68c)); the
controller applies its reaction. With a positive-definite stiffness the restoring torque is

    φ(θ) = ∫_{θ0}^{θ} K_ctrl(θ) dθ          (85), carried as ODE state: φ̇ = K_ctrl(θ) θ̇
    τ_c  = g(θ) − D(θ) θ̇ − φ               (83), implemented

so that θ0 is a stable rest point and ``V_f`` (``∇V_f = φ``) is bounded below near θ0; with ``+φ``
the spring would push away from θ0. ``φ`` is integrated along the actual trajectory (see
:mod:`stiffness_pin.control.simulation`), so the law is well defined even when the integral is
path dependent (``K_ctrl`` not exact, (84) fails).

When ``K_ctrl`` is symmetric and exact (84), ``φ = ∇V_f`` with the potential
``V_f(θ) = ∫_0^1 (1 − s) dᵀ K_ctrl(θ0 + s d) d ds``, ``d = θ − θ0`` (the integral form of Taylor's
remainder: the straight-segment path integral of φ, which is path independent).
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..errors import ConvergenceError, InvalidInputError
from ..properties import FieldReport, check_field
from ..quantities import symmetric_part
from ..robot import Robot
from ..validation import (
    as_float_array,
    as_stiffness_matrix,
    as_vector,
    check_bool,
    check_finite,
)

#: a commanded joint stiffness ``K_ctrl(theta) -> (nv, nv)``
StiffnessField = Callable[[np.ndarray], np.ndarray]
_GL_NODES = 16


# -- gravity, the straight-segment integrals ------------------------------------------------

def gravity_torque(robot: Robot, theta) -> np.ndarray:
    """``g(θ)`` of [G] (81)/(83) with ``pin.computeGeneralizedGravity`` (= ``rnea(q, 0, 0)``)."""
    q = robot.configuration_from_theta(as_vector("theta", theta, robot.nv))
    return pin.computeGeneralizedGravity(robot.model, robot.data, q).copy()


@functools.lru_cache(maxsize=8)
def _gauss_legendre(nodes: int) -> tuple[np.ndarray, np.ndarray]:
    s, w = np.polynomial.legendre.leggauss(nodes)
    return 0.5 * (s + 1.0), 0.5 * w


def segment_torque(theta, k_theta: StiffnessField, theta0, *,
                   nodes: int = _GL_NODES) -> np.ndarray:
    """``∫_{θ0}^{θ} K_ctrl dθ`` [G] (85) along the straight segment from ``theta0`` to ``theta``:
    ``∫_0^1 K(θ0 + s d) d ds``, ``d = θ − θ0`` (Gauss–Legendre with ``nodes`` points), for the
    field ``k_theta``."""
    a0 = np.asarray(theta0, dtype=float)
    d = np.asarray(theta, dtype=float) - a0
    s, w = _gauss_legendre(nodes)
    return sum(wk * (np.asarray(k_theta(a0 + sk * d), dtype=float) @ d)
               for sk, wk in zip(s, w, strict=True))


def segment_potential(theta, k_theta: StiffnessField, theta0, *,
                      nodes: int = _GL_NODES) -> float:
    """``V(θ) = ∫_0^1 (1 − s) dᵀ K_ctrl(θ0 + s d) d ds``, ``d = θ − θ0``.

    The straight-segment integral of :func:`segment_torque`. It is the potential ``V_f`` of
    Lemma 2 (``∇V_f = φ``, ``∇²V_f = K_ctrl``) exactly when ``K_ctrl`` is symmetric and exact (84);
    otherwise it is only a function of θ that no path integral of φ matches.
    """
    a0 = np.asarray(theta0, dtype=float)
    d = np.asarray(theta, dtype=float) - a0
    s, w = _gauss_legendre(nodes)
    return float(sum(wk * (1.0 - sk) * (d @ np.asarray(k_theta(a0 + sk * d), dtype=float) @ d)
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

    def describe(self) -> str:
        """One sentence: the verdict of (84) and the largest residuals."""
        verdict = ("symmetric and exact: passive by Proposition 6" if self.conservative else
                   "not " + " and not ".join(
                       w for w, ok in (("symmetric", self.symmetric), ("exact", self.exact))
                       if not ok) + ": Proposition 6 does not apply")
        return (f"K_ctrl at {len(self.reports)} points: {verdict} (max |K − Kᵀ| = "
                f"{self.max_symmetry_residual:.3g}, max exactness residual (84) = "
                f"{self.max_exactness_residual:.3g})")

    def summary(self) -> dict:
        """The check as plain numbers and booleans (``--format json``)."""
        return {
            "points": self.points.tolist(), "symmetric": self.symmetric, "exact": self.exact,
            "conservative": self.conservative,
            "symmetry_residuals": [r.symmetry_residual for r in self.reports],
            "exactness_residuals": [r.exactness_residual for r in self.reports],
            "exactness_tolerances": [r.exactness_tolerance for r in self.reports],
        }


def default_check_points(theta0, *, count: int = 5, spread: float = 0.5,
                         rng: int | np.random.Generator = 0) -> np.ndarray:
    """``theta0`` and ``count − 1`` points drawn uniformly within ``±spread`` rad around it."""
    a0 = np.asarray(theta0, dtype=float)
    rng = np.random.default_rng(rng)
    return np.vstack([a0, a0 + rng.uniform(-spread, spread, (max(count, 1) - 1, a0.size))])


def check_control_stiffness(k_theta: StiffnessField, points, *, h: float = 1e-5,
                            rtol: float = 1e-6) -> FieldCheck:
    """Check [G] (84), symmetry and exactness of the field ``k_theta`` (``K_ctrl``), with
    :func:`check_field` at ``points`` (an (m, n) array of joint coordinates, or one point)."""
    pts = check_finite("points", as_float_array("points", points))
    if pts.ndim == 1:
        pts = pts[None, :]
    if pts.ndim != 2 or pts.shape[0] == 0:
        raise InvalidInputError(f"points must be an (m, n) array of joint coordinates; got shape "
                                f"{pts.shape}")
    reports = tuple(check_field(k_theta, p, h=h, rtol=rtol) for p in pts)
    return FieldCheck(pts, reports)


def check_positive_semidefinite(name: str, D: np.ndarray) -> None:
    """Raise ``InvalidInputError`` naming ``name`` unless the symmetric part of ``D`` is positive
    semidefinite (smallest eigenvalue ≥ −1e-12 × its largest entry)."""
    S = symmetric_part(D)
    lo = float(np.linalg.eigvalsh(S).min())
    if lo < -1e-12 * max(1.0, float(np.abs(S).max())):
        raise InvalidInputError(f"{name} must be positive semidefinite; smallest eigenvalue of its "
                                f"symmetric part is {lo:.6g}")


# -- the controller -------------------------------------------------------------------------

class VariableStiffnessController:
    """The joint control law (83), ``τ_c = g(θ) − D(θ) θ̇ − φ`` with ``φ = ∫_{θ0}^{θ} K_ctrl dθ``.

    Parameters
    ----------
    robot:
        The robot; every joint must have one velocity coordinate (revolute, prismatic or
        continuous). θ are joint coordinates (``Robot.theta_from_configuration``), length nv.
    k_theta:
        The field ``K_ctrl(theta) -> (nv, nv)``, the commanded joint stiffness (N·m/rad).
    damping:
        ``D``: a scalar, a length-nv vector (diagonal), an (nv, nv) matrix, or a callable
        ``D(theta)``; it must be positive semidefinite (N·m·s/rad).
    theta0:
        The rest configuration θ0 (joint coordinates); default the robot's ``q0``.
    potential:
        Optional closed form of ``V_f(theta)`` (with ``V_f(θ0) = 0``, ``∇V_f = φ``); otherwise
        :func:`segment_potential` is used when (84) holds.
    gravity_compensation:
        Include ``g(θ)`` (83). Without it the gravity potential
        (``pin.computePotentialEnergy``) is added to the storage so the bookkeeping stays exact.
    """

    def __init__(self, robot: Robot, k_theta: StiffnessField, *, damping=0.0, theta0=None,
                 potential: Callable[[np.ndarray], float] | None = None,
                 gravity_compensation: bool = True):
        bad = [j.name for j in robot.joints if j.nv != 1]
        if bad:
            raise InvalidInputError(
                f"robot: the controller needs one velocity coordinate per joint; "
                f"{', '.join(bad)} have more")
        if not callable(k_theta):
            raise InvalidInputError("k_theta must be a callable K_ctrl(theta) -> (nv, nv) matrix")
        self.robot = robot
        self.n = robot.nv
        self._k = k_theta
        self.theta0 = (robot.theta_from_configuration(robot.q0) if theta0 is None
                       else as_vector("theta0", theta0, self.n))
        if callable(damping):
            self._d = damping
        else:
            D = as_stiffness_matrix("damping", damping, self.n)
            check_positive_semidefinite("damping", D)
            self._d = lambda theta, D=D: D
        self.potential = potential
        self.gravity_compensation = check_bool("gravity_compensation", gravity_compensation)
        if not np.all(np.isfinite(np.asarray(k_theta(self.theta0), dtype=float))):
            raise InvalidInputError(f"k_theta is not finite at the rest point theta0 = "
                                    f"{np.round(self.theta0, 6).tolist()}")
        self.stiffness(self.theta0)  # fail early on a wrongly shaped field
        check_positive_semidefinite("damping", self.damping(self.theta0))

    def stiffness(self, theta: np.ndarray) -> np.ndarray:
        """``K_ctrl(theta)``, checked: (nv, nv) and finite."""
        K = np.asarray(self._k(theta), dtype=float)
        if K.shape != (self.n, self.n):
            raise InvalidInputError(f"k_theta must return an ({self.n}, {self.n}) matrix; got "
                                    f"shape {K.shape}")
        if not np.all(np.isfinite(K)):
            # the run cannot go on: the integration of the closed loop stops here
            raise ConvergenceError(
                f"k_theta (K_ctrl) is not finite at theta = {np.round(theta, 6).tolist()}: the "
                "closed loop cannot be integrated past this point")
        return K

    def damping(self, theta: np.ndarray) -> np.ndarray:
        """``D(theta)``, checked: (nv, nv) and finite."""
        D = np.asarray(self._d(theta), dtype=float)
        if D.shape != (self.n, self.n) or not np.all(np.isfinite(D)):
            raise InvalidInputError(f"damping must give a finite ({self.n}, {self.n}) matrix; "
                                    f"got shape {D.shape}")
        return D

    def configuration(self, theta: np.ndarray) -> np.ndarray:
        """The configuration ``q`` of joint coordinates ``theta`` (unchecked: the hot path of
        the simulation; :meth:`Robot.configuration_from_theta` is the checked form)."""
        if self.robot.nq == self.robot.nv:
            return theta
        return pin.integrate(self.robot.model, pin.neutral(self.robot.model), theta)

    def law(self, q: np.ndarray, theta: np.ndarray, v: np.ndarray,
            phi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(τ_c, D)``: (83) with the restoring sign (module docstring) at ``q`` (the
        configuration of ``theta``), joint velocities ``v`` and spring torque ``φ``."""
        D = self.damping(theta)
        tau = -(D @ v) - phi
        if self.gravity_compensation:
            tau = tau + pin.computeGeneralizedGravity(self.robot.model, self.robot.data, q)
        return tau, D

    def gravity(self, theta: np.ndarray) -> np.ndarray:
        """``g(θ)``, the gravity cancellation term of (83)."""
        return gravity_torque(self.robot, theta)

    def torque(self, theta, v, phi) -> np.ndarray:
        """``τ_c = g(θ) − D(θ) θ̇ − φ`` (83) with the restoring sign (module docstring)."""
        theta, v, phi = (np.asarray(a, dtype=float) for a in (theta, v, phi))
        return self.law(self.configuration(theta), theta, v, phi)[0].copy()

    def check(self, points=None) -> FieldCheck:
        """The pre-run check (84) at ``points`` (default :func:`default_check_points`)."""
        pts = default_check_points(self.theta0) if points is None else points
        return check_control_stiffness(self.stiffness, pts)

    def spring_potential(self, theta) -> float:
        """``V_f(theta)``: the closed form if given, else :func:`segment_potential`."""
        if self.potential is not None:
            return float(self.potential(np.asarray(theta, dtype=float)))
        return segment_potential(theta, self.stiffness, self.theta0)
