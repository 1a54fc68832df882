"""Passivity-based variable-stiffness joint control (Sec. VII-B, Lemma 2, Proposition 6).

The closed loop is the rigid-body dynamics (81)

    M(ξ) ξ̈ + C(ξ, ξ̇) ξ̇ + g(ξ) = τ_c + τ_e

under the joint control law (82)/(83) with a configuration-dependent stiffness ``K_ctrl(ξ)``;
ξ are joint coordinates (``angles``, length nv), ``q`` the Pinocchio configuration (length nq).

**Sign convention.** (83) prints ``τ_c = g(ξ) − D(ξ) ξ̇ + ∫_{ξ0}^{ξ} K_ctrl dξ``. Read with (85) and
Lemma 2 (the elastic force is ``f = −∇V_f``), the integral is the torque an external agent has to
apply to hold the spring at ξ (the sign of τ in the joint-based strategy (68c)); the controller
applies its reaction. With a positive-definite stiffness the restoring torque is therefore

    φ(ξ) = ∫_{ξ0}^{ξ} K_ctrl(ξ) dξ          (85), carried as ODE state: φ̇ = K_ctrl(ξ) ξ̇
    τ_c  = g(ξ) − D(ξ) ξ̇ − φ               (83), implemented

so that ξ0 is a stable rest point and ``V_f`` (``∇V_f = φ``) is bounded below near ξ0; with ``+φ``
the spring would push away from ξ0. ``φ`` is integrated along the actual trajectory (see
:mod:`stiffness_pin.control.simulation`), so the law is well defined even when the integral is
path dependent (``K_ctrl`` not exact, (84) fails).

When ``K_ctrl`` is symmetric and exact (84), ``φ = ∇V_f`` with the potential
``V_f(ξ) = ∫_0^1 (1 − s) dᵀ K_ctrl(ξ0 + s d) d ds``, ``d = ξ − ξ0`` (the integral form of Taylor's
remainder: the straight-segment path integral of φ, which is path independent).
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..errors import InvalidInputError, StiffnessPinError
from ..properties import FieldReport, check_field
from ..robot import Robot
from ..validation import as_float_array, as_stiffness_matrix, as_vector, check_finite

#: a commanded joint stiffness ``K_ctrl(angles) -> (nv, nv)``
StiffnessField = Callable[[np.ndarray], np.ndarray]
_GL_NODES = 16


# -- gravity, the straight-segment integrals ------------------------------------------------

def gravity_torque(robot: Robot, angles) -> np.ndarray:
    """``g(ξ)`` of (81)/(83) with ``pin.computeGeneralizedGravity`` (= ``rnea(q, 0, 0)``)."""
    q = robot.configuration_from_angles(as_vector("angles", angles, robot.nv))
    return pin.computeGeneralizedGravity(robot.model, robot.data, q).copy()


@functools.lru_cache(maxsize=8)
def _gauss_legendre(nodes: int) -> tuple[np.ndarray, np.ndarray]:
    s, w = np.polynomial.legendre.leggauss(nodes)
    return 0.5 * (s + 1.0), 0.5 * w


def segment_torque(k_ctrl: StiffnessField, angles0, angles, *,
                   nodes: int = _GL_NODES) -> np.ndarray:
    """``∫_{ξ0}^{ξ} K_ctrl dξ`` (85) along the straight segment: ``∫_0^1 K(ξ0 + s d) d ds``,
    ``ξ0 = angles0``, ``ξ = angles``, ``d = ξ − ξ0`` (Gauss–Legendre with ``nodes`` points)."""
    a0 = np.asarray(angles0, dtype=float)
    d = np.asarray(angles, dtype=float) - a0
    s, w = _gauss_legendre(nodes)
    return sum(wk * (np.asarray(k_ctrl(a0 + sk * d), dtype=float) @ d)
               for sk, wk in zip(s, w, strict=True))


def segment_potential(k_ctrl: StiffnessField, angles0, angles, *,
                      nodes: int = _GL_NODES) -> float:
    """``V(ξ) = ∫_0^1 (1 − s) dᵀ K_ctrl(ξ0 + s d) d ds``, ``d = ξ − ξ0``.

    The straight-segment integral of :func:`segment_torque`. It is the potential ``V_f`` of
    Lemma 2 (``∇V_f = φ``, ``∇²V_f = K_ctrl``) exactly when ``K_ctrl`` is symmetric and exact (84);
    otherwise it is only a function of ξ that no path integral of φ matches.
    """
    a0 = np.asarray(angles0, dtype=float)
    d = np.asarray(angles, dtype=float) - a0
    s, w = _gauss_legendre(nodes)
    return float(sum(wk * (1.0 - sk) * (d @ np.asarray(k_ctrl(a0 + sk * d), dtype=float) @ d)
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


def default_check_points(angles0, *, count: int = 5, spread: float = 0.5,
                         rng: int | np.random.Generator = 0) -> np.ndarray:
    """``angles0`` and ``count − 1`` points drawn uniformly within ``±spread`` rad around it."""
    a0 = np.asarray(angles0, dtype=float)
    rng = np.random.default_rng(rng)
    return np.vstack([a0, a0 + rng.uniform(-spread, spread, (max(count, 1) - 1, a0.size))])


def check_control_stiffness(k_ctrl: StiffnessField, points, *, h: float = 1e-5,
                            rtol: float = 1e-6) -> FieldCheck:
    """Check (84), symmetry and exactness of ``K_ctrl``, with :func:`check_field` at ``points``
    (an (m, n) array of joint coordinates, or one point)."""
    pts = check_finite("points", as_float_array("points", points))
    if pts.ndim == 1:
        pts = pts[None, :]
    if pts.ndim != 2 or pts.shape[0] == 0:
        raise InvalidInputError(f"points must be an (m, n) array of joint coordinates; got shape "
                                f"{pts.shape}")
    reports = tuple(check_field(k_ctrl, p, h=h, rtol=rtol) for p in pts)
    return FieldCheck(pts, reports)


def check_positive_semidefinite(name: str, D: np.ndarray) -> None:
    """Raise ``InvalidInputError`` naming ``name`` unless the symmetric part of ``D`` is positive
    semidefinite (smallest eigenvalue ≥ −1e-12 × its largest entry)."""
    S = 0.5 * (D + D.T)
    lo = float(np.linalg.eigvalsh(S).min())
    if lo < -1e-12 * max(1.0, float(np.abs(S).max())):
        raise InvalidInputError(f"{name} must be positive semidefinite; smallest eigenvalue of its "
                                f"symmetric part is {lo:.6g}")


# -- the controller -------------------------------------------------------------------------

class VariableStiffnessController:
    """The joint control law (83), ``τ_c = g(ξ) − D(ξ) ξ̇ − φ`` with ``φ = ∫_{ξ0}^{ξ} K_ctrl dξ``.

    Parameters
    ----------
    robot:
        The robot; every joint must have one velocity coordinate (revolute, prismatic or
        continuous). ξ are joint coordinates (``Robot.angles_from_configuration``), length nv.
    k_ctrl:
        ``K_ctrl(angles) -> (nv, nv)``, the commanded joint stiffness (N·m/rad).
    damping:
        ``D``: a scalar, a length-nv vector (diagonal), an (nv, nv) matrix, or a callable
        ``D(angles)``; it must be positive semidefinite (N·m·s/rad).
    angles0:
        The rest configuration ξ0 (joint coordinates); default the robot's ``q0``.
    potential:
        Optional closed form of ``V_f(angles)`` (with ``V_f(ξ0) = 0``, ``∇V_f = φ``); otherwise
        :func:`segment_potential` is used when (84) holds.
    gravity_compensation:
        Include ``g(ξ)`` (83). Without it the gravity potential
        (``pin.computePotentialEnergy``) is added to the storage so the bookkeeping stays exact.
    """

    def __init__(self, robot: Robot, k_ctrl: StiffnessField, *, damping=0.0, angles0=None,
                 potential: Callable[[np.ndarray], float] | None = None,
                 gravity_compensation: bool = True):
        bad = [j.name for j in robot.joints if j.nv != 1]
        if bad:
            raise InvalidInputError(
                f"robot: the controller needs one velocity coordinate per joint; "
                f"{', '.join(bad)} have more")
        if not callable(k_ctrl):
            raise InvalidInputError("k_ctrl must be a callable K_ctrl(angles) -> (nv, nv) matrix")
        self.robot = robot
        self.n = robot.nv
        self._k = k_ctrl
        self.angles0 = (robot.angles_from_configuration(robot.q0) if angles0 is None
                        else as_vector("angles0", angles0, self.n))
        if callable(damping):
            self._d = damping
        else:
            D = as_stiffness_matrix("damping", damping, self.n)
            check_positive_semidefinite("damping", D)
            self._d = lambda angles, D=D: D
        self.potential = potential
        self.gravity_compensation = bool(gravity_compensation)
        self.stiffness(self.angles0)  # fail early on a wrongly shaped field
        check_positive_semidefinite("damping", self.damping(self.angles0))

    def stiffness(self, angles: np.ndarray) -> np.ndarray:
        """``K_ctrl(angles)``, checked: (nv, nv) and finite."""
        K = np.asarray(self._k(angles), dtype=float)
        if K.shape != (self.n, self.n):
            raise InvalidInputError(f"k_ctrl must return an ({self.n}, {self.n}) matrix; got "
                                    f"shape {K.shape}")
        if not np.all(np.isfinite(K)):
            raise StiffnessPinError(
                f"k_ctrl is not finite at angles = {np.round(angles, 6).tolist()}")
        return K

    def damping(self, angles: np.ndarray) -> np.ndarray:
        """``D(angles)``, checked: (nv, nv) and finite."""
        D = np.asarray(self._d(angles), dtype=float)
        if D.shape != (self.n, self.n) or not np.all(np.isfinite(D)):
            raise InvalidInputError(f"damping must give a finite ({self.n}, {self.n}) matrix; "
                                    f"got shape {D.shape}")
        return D

    def configuration(self, angles: np.ndarray) -> np.ndarray:
        """The configuration ``q`` of joint coordinates ``angles`` (unchecked: the hot path of
        the simulation; :meth:`Robot.configuration_from_angles` is the checked form)."""
        if self.robot.nq == self.robot.nv:
            return angles
        return pin.integrate(self.robot.model, pin.neutral(self.robot.model), angles)

    def law(self, q: np.ndarray, angles: np.ndarray, v: np.ndarray,
            phi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(τ_c, D)``: (83) with the restoring sign (module docstring) at ``q`` (the
        configuration of ``angles``), joint velocities ``v`` and spring torque ``φ``."""
        D = self.damping(angles)
        tau = -(D @ v) - phi
        if self.gravity_compensation:
            tau = tau + pin.computeGeneralizedGravity(self.robot.model, self.robot.data, q)
        return tau, D

    def gravity(self, angles: np.ndarray) -> np.ndarray:
        """``g(ξ)``, the gravity cancellation term of (83)."""
        return gravity_torque(self.robot, angles)

    def torque(self, angles, v, phi) -> np.ndarray:
        """``τ_c = g(ξ) − D(ξ) ξ̇ − φ`` (83) with the restoring sign (module docstring)."""
        angles, v, phi = (np.asarray(a, dtype=float) for a in (angles, v, phi))
        return self.law(self.configuration(angles), angles, v, phi)[0].copy()

    def check(self, points=None) -> FieldCheck:
        """The pre-run check (84) at ``points`` (default :func:`default_check_points`)."""
        pts = default_check_points(self.angles0) if points is None else points
        return check_control_stiffness(self.stiffness, pts)

    def spring_potential(self, angles) -> float:
        """``V_f(angles)``: the closed form if given, else :func:`segment_potential`."""
        if self.potential is not None:
            return float(self.potential(np.asarray(angles, dtype=float)))
        return segment_potential(self.stiffness, self.angles0, angles)
