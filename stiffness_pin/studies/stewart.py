"""The Stewart–Gough platform of [G] Sec. VI-B (Figs. 6–8): six leg springs, lengths ``ξ^i``.

Geometry [G] (69), m: base ``O = (0,0,0)``, ``P = (7,0,0)``, ``Q = (3.5,6,0)``; platform at α = 0
``r = (10,4,12)``, ``s = (14,8,16)``, ``t = (14.5,1.1,16.5)``. The paper does not give the leg
pairing; we use the octahedral one ``O–r, O–s, P–s, P–t, Q–t, Q–r`` (stated in
docs/guides/closed-paths.md), which is non-singular along both motions (the tests check the
condition number; :func:`stewart_path` screens ``J⁻¹`` at every step).

The platform frame has its origin at ``s`` and its axes aligned with the world at α = 0
(``R(0) = I``); twists and wrenches are in the body (platform) frame, ``[v; ω]`` and ``[f; m]``
(moments about ``s``). With ``u_i`` the unit leg vectors and ``a_i`` the platform anchor in
the platform frame, the leg rates are ``ξ̇ = J⁻¹ V`` with rows ``[ũ_iᵀ, (a_i × ũ_i)ᵀ]``,
``ũ_i = Rᵀ u_i``; ``J`` maps leg rates to the platform twist and ``τ = Jᵀ F`` are the leg
forces. Its ξ-derivative ``∂J/∂ξ^k = −J (D J⁻¹[J e_k]) J`` uses the derivative of ``J⁻¹`` along
the body twist ``J e_k`` (the pose moving as ``g exp(ε δ)``): ``dℓ̃ = δv + b × δω`` with
``b = Rᵀ(p − B)``, ``dũ = (I − ũũᵀ) dℓ̃ / ξ``. It is checked against finite differences through
the forward kinematics (:meth:`StewartGough.forward_kinematics`, Newton with ``pin.exp6``).

Motions: [G] (70) ``s(α) = s0 + 3 M [cos α − 1, sin α, 0]``, ``R = I`` (T(3)); [G] (71) the
same ``s`` with ``R(α) = exp((π/6) sin(α/2) [ω(α)])``, ``ω = [cos(π/4) cos(α/2), sin(π/4) cos(α/2),
sin(α/2)]`` (SE(3)), via ``pin.exp3`` (:func:`platform_poses`).

The joint coordinates of the platform are its leg lengths ``ξ`` (m), called ``lengths`` here.
[G] Table III row 4 ((128), elastic passive joints at the leg ends) is in
:mod:`stiffness_pin.flexible.parallel`, with the rest of Table III; this module is the study.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..errors import ConvergenceError
from ..mappings import MAX_CONDITION
from ..screening import screened_solve, singular_error
from ..validation import check_max_condition, check_option
from .loops import ClosedPath, JointStiffnessField, circle_alpha, diagonal_field, path_from_arrays

#: [G] (69), m
BASE = {"O": np.array([0.0, 0.0, 0.0]), "P": np.array([7.0, 0.0, 0.0]),
        "Q": np.array([3.5, 6.0, 0.0])}
PLATFORM = {"r": np.array([10.0, 4.0, 12.0]), "s": np.array([14.0, 8.0, 16.0]),
            "t": np.array([14.5, 1.1, 16.5])}
#: leg i joins BASE[pair[0]] to PLATFORM[pair[1]] (octahedral; the paper does not state it)
LEG_PAIRING = (("O", "r"), ("O", "s"), ("P", "s"), ("P", "t"), ("Q", "t"), ("Q", "r"))
#: initial spring force of every leg, N
TAU0 = np.full(6, 10.0)
#: the rotation of the circle's plane in [G] (70), (71)
MOTION_AXES = np.array([[1.0, 0.0, 0.0],
                        [0.0, np.sqrt(2) / 2, -np.sqrt(2) / 2],
                        [0.0, np.sqrt(2) / 2, np.sqrt(2) / 2]])
MOTION_RADIUS = 3.0  # m

#: joint stiffnesses of [G] Sec. VI-B, N/m
STEWART_K: dict[str, np.ndarray | JointStiffnessField] = {
    "K1": np.diag([1.0, 2.0, 3.0, 4.0, 5.0, 6.0]),
    "K2": np.array([[1, 1, 0, 1, 0, 2],
                    [0, 2, 1, 0, 10, 0],
                    [2, 0, 3, 0, 0, 0],
                    [0, 0, 0, 4, 2, 0],
                    [2, 0, 3, 0, 5, 0],
                    [0, 0, 0, 3, 2, 6]], dtype=float),
    "K3": diagonal_field("K3", (5, 10, 3, 2, 2.5, 3), (0, 1, 2, 3, 4, 5),
                         (np.sin, np.cos, np.cos, np.sin, np.sin, np.sin)),
    "K4": diagonal_field("K4", (5, 10, 3, 2, 2.5, 3), (2, 0, 1, 5, 3, 4),
                         (np.sin, np.cos, np.cos, np.sin, np.sin, np.sin)),
}
STEWART_C = {"c1": np.full(6, 0.5), "c2": np.full(6, 1.0), "c3": np.full(6, 1.5)}

MOTIONS = ("t3", "se3")


@dataclass(frozen=True)
class StewartGough:
    """Six legs: ``base[i]`` (world) to ``anchors[i]`` (platform frame), lengths ``ξ^i``.

    Pose arguments are batched: ``R`` (P, 3, 3) platform orientation, ``p`` (P, 3) origin.
    ``home`` is the platform origin at the home pose (``R = I``), where the passive joints'
    normal bases of [G] (128) are taken (:mod:`stiffness_pin.flexible.parallel`).
    """

    base: np.ndarray      # (6, 3)
    anchors: np.ndarray   # (6, 3)
    home: np.ndarray      # (3,)

    def leg_vectors(self, R: np.ndarray, p: np.ndarray) -> np.ndarray:
        """``ℓ_i = p + R a_i − B_i`` in the world frame, (P, 6, 3)."""
        return p[:, None, :] + np.einsum("pij,lj->pli", R, self.anchors) - self.base[None]

    def leg_lengths(self, R: np.ndarray, p: np.ndarray) -> np.ndarray:
        """The joint coordinates ``ξ^i = |ℓ_i|`` (closed-form inverse kinematics), (P, 6)."""
        return np.linalg.norm(self.leg_vectors(R, p), axis=-1)

    def _body_legs(self, R, p):
        b = np.einsum("pji,plj->pli", R, p[:, None, :] - self.base[None])   # Rᵀ(p − B)
        ell = b + self.anchors[None]
        xi = np.linalg.norm(ell, axis=-1)
        return b, ell / xi[..., None], xi

    def inverse_jacobian(self, R: np.ndarray, p: np.ndarray) -> np.ndarray:
        """``J⁻¹`` (P, 6, 6): ``ξ̇ = J⁻¹ V`` for the body twist ``V = [v; ω]``."""
        _, u, _ = self._body_legs(R, p)
        return np.concatenate([u, np.cross(self.anchors[None], u)], axis=-1)

    def jacobian(self, R: np.ndarray, p: np.ndarray, *,
                 max_condition: float = MAX_CONDITION) -> np.ndarray:
        """``J`` (P, 6, 6): leg rates to the body twist of the platform, ``J = (J⁻¹)⁻¹``.

        Every ``J⁻¹`` is screened: :class:`~stiffness_pin.errors.SingularConfigurationError`
        naming the pose when its condition number exceeds ``max_condition``.
        """
        max_condition = check_max_condition(max_condition)
        Jinv = self.inverse_jacobian(R, p)
        J, bad = screened_solve(Jinv, np.broadcast_to(np.eye(6), Jinv.shape), max_condition)
        if bad.any():
            i = int(np.argmax(bad))
            raise singular_error(f"the platform's inverse Jacobian J⁻¹ at pose {i}", Jinv[i],
                                 max_condition)
        return J

    def inverse_jacobian_derivative(self, R, p, twist) -> np.ndarray:
        """``D J⁻¹ [δ]`` (P, 6, 6) along body twists ``twist`` (P, 6), or (P, 6, K) for K twists
        at once (then (P, K, 6, 6))."""
        b, u, xi = self._body_legs(R, p)
        tw = twist if twist.ndim == 3 else twist[..., None]
        dv, dw = tw[:, None, :3, :], tw[:, None, 3:, :]          # (P, 1, 3, K)
        bb = b[..., None]                                         # (P, 6, 3, 1)
        dl = dv + np.cross(bb, dw, axis=2)                        # (P, 6, 3, K)
        uu = u[..., None]
        du = (dl - uu * np.sum(uu * dl, axis=2, keepdims=True)) / xi[:, :, None, None]
        a = self.anchors[None, :, :, None]
        rows = np.concatenate([du, np.cross(a, du, axis=2)], axis=2)   # (P, 6, 6, K)
        out = np.moveaxis(rows, -1, 1)                                  # (P, K, 6, 6)
        return out if twist.ndim == 3 else out[:, 0]

    def jacobian_derivative(self, R, p, *, J: np.ndarray | None = None) -> np.ndarray:
        """``dJ`` (P, 6, 6, 6), ``dJ[:, :, j, k] = ∂J[:, j]/∂ξ^k = −(J D J⁻¹[J e_k] J)[:, j]``.

        The layout of :func:`stiffness_pin.kinematics.jacobian_derivative`, so ``K_g`` of [G] (32)
        is the same contraction as for a serial arm.
        """
        J = self.jacobian(R, p) if J is None else J
        D = self.inverse_jacobian_derivative(R, p, J)                   # (P, k, 6, 6)
        return -np.einsum("pab,pkbc,pcj->pajk", J, D, J)

    def forward_kinematics(self, lengths, guess: pin.SE3, *, tol: float = 1e-12,
                           max_iter: int = 100) -> pin.SE3:
        """The pose with leg ``lengths`` ξ*: Newton ``g ← g exp6(s J (ξ* − ξ(g)))`` from ``guess``.

        The step ``s`` is halved until the leg-length error decreases (far from the solution a
        full Newton step can jump to another assembly mode); near it ``s = 1``.

        Raises
        ------
        ConvergenceError
            No pose within ``tol`` (m) after ``max_iter`` steps, or no step that decreases the
            error (``iterations``, ``residual`` the leg-length error reached).
        """
        lengths = np.asarray(lengths, dtype=float)
        g = pin.SE3(guess)

        def error(pose: pin.SE3) -> np.ndarray:
            return lengths - self.leg_lengths(pose.rotation[None], pose.translation[None])[0]

        err = error(g)
        it = 0
        while it < max_iter:
            if np.linalg.norm(err) <= tol:
                return g
            it += 1
            step = self.jacobian(g.rotation[None], g.translation[None])[0] @ err
            s = 1.0
            while s > 1e-6:
                trial = g * pin.exp6(pin.Motion(s * step))
                e_trial = error(trial)
                if np.linalg.norm(e_trial) < np.linalg.norm(err):
                    break
                s *= 0.5
            else:
                break
            g, err = trial, e_trial
        residual = float(np.linalg.norm(err))
        if residual <= tol:
            return g
        raise ConvergenceError(
            f"Stewart forward kinematics did not converge in {it} steps (leg-length error "
            f"{residual:.3g} m, tol {tol:.3g} m): give a guess closer to the pose",
            iterations=it, residual=residual)


def stewart_platform() -> StewartGough:
    """The platform of [G] (69) with the pairing :data:`LEG_PAIRING`, frame origin at ``s``."""
    origin = PLATFORM["s"]
    base = np.array([BASE[b] for b, _ in LEG_PAIRING])
    anchors = np.array([PLATFORM[a] - origin for _, a in LEG_PAIRING])
    return StewartGough(base, anchors, origin.copy())


def platform_poses(motion: str, alpha: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(R, p)`` of the platform along [G] (70) (``"t3"``) or (71) (``"se3"``), p = s(α)."""
    check_option("motion", motion, MOTIONS)
    alpha = np.asarray(alpha, dtype=float)
    local = np.stack([np.cos(alpha) - 1.0, np.sin(alpha), np.zeros_like(alpha)], axis=-1)
    p = PLATFORM["s"][None] + MOTION_RADIUS * local @ MOTION_AXES.T
    if motion == "t3":
        R = np.broadcast_to(np.eye(3), (alpha.shape[0], 3, 3)).copy()
    else:
        h = alpha / 2
        c45 = np.cos(np.pi / 4)
        omega = np.stack([c45 * np.cos(h), c45 * np.cos(h), np.sin(h)], axis=-1)
        angle = (np.pi / 6) * np.sin(h)
        R = np.array([pin.exp3(a * w) for a, w in zip(angle, omega, strict=True)])
    return R, p


def stewart_path(motion: str = "se3", steps: int = 7200, *,
                 platform: StewartGough | None = None,
                 max_condition: float = MAX_CONDITION) -> ClosedPath:
    """The closed path of [G] Fig. 7: leg lengths, ``J`` and ``dJ`` (body frame) at every point.

    T(3) uses the exact platform increments ``dx = [Rᵀ Δs; 0]`` [G] (68a); SE(3) uses
    ``dx = J dξ`` [G] (79a); 7200 steps as in the paper. ``platform`` defaults to
    :func:`stewart_platform`; a step whose ``J⁻¹`` has a condition number above
    ``max_condition`` raises :class:`~stiffness_pin.errors.SingularConfigurationError`.
    """
    check_option("motion", motion, MOTIONS)
    platform = stewart_platform() if platform is None else platform
    alpha = circle_alpha(steps)
    R, p = platform_poses(motion, alpha)
    lengths = platform.leg_lengths(R, p)
    J = platform.jacobian(R, p, max_condition=max_condition)
    dJ = platform.jacobian_derivative(R, p, J=J)
    dx = None
    if motion == "t3":
        dp = np.diff(p, axis=0)
        dx = np.concatenate([np.einsum("pji,pj->pi", R[:-1], dp), np.zeros_like(dp)], axis=1)
    name = "stewart " + ("T(3) (70)" if motion == "t3" else "SE(3) (71)")
    return path_from_arrays(name, alpha, lengths, J, dJ, space="se3", frame="body", dx=dx)
