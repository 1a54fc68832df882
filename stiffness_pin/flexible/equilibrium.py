"""The loaded elastostatic equilibrium of an arm with elastic joints, flexible links, passive
joints and link weights, and its tangent stiffness.

On the augmented model (:mod:`.virtual_joints`), with the commanded configuration ``q_cmd``
(springs relaxed) and the deflection ``d`` of every coordinate (``q = q_cmd ⊕ d``)::

    K d + g(q) = J(q)ᵀ F                                     (136) with the weights of (146)

``K`` block-diagonal (``K_θ`` on the elastic joints, ``K_link`` on the springs, zero on the
passive joints), ``g`` the generalized gravity of the links (``gravity=True``; URDF inertias,
``robot.model.gravity``) and ``F`` a wrench that keeps its components in the frame of ``J``
(body: a follower wrench; world_aligned: a dead force at the tip point and a couple fixed in
world axes; translation / planar: a dead force). Newton's method with the exact tangent
``T = K − K_g(F) + ∂g/∂q`` (the CCT (32) of the augmented model with the weight term), from
``d = 0``. The equilibrium must be stable: the symmetric part of ``T`` positive definite.
The tangent Cartesian stiffness there is (142)/(147) evaluated at the deformed state
(:func:`~stiffness_pin.flexible.vjm.vjm_at`): the rigorous stiffness under the load, where
:func:`~stiffness_pin.flexible.vjm.vjm_stiffness` linearises at the unloaded shape.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import pinocchio as pin

from ..congruence import geometric_stiffness_from
from ..errors import ConvergenceError, SingularConfigurationError, UnstableEquilibriumError
from ..kinematics import (
    SPACE_DIM,
    SPACE_ROWS,
    SPACES,
    compute_kinematics,
    gravity_stiffness_from,
    task_frame,
)
from ..mappings import MAX_CONDITION
from ..robot import Robot
from ..screening import solve_screened
from ..validation import as_stiffness_matrix, as_vector, check_max_condition, check_option
from .virtual_joints import FlexibleArm, flexible_arm
from .vjm import VJMResult, vjm_at


@dataclass(eq=False)
class Equilibrium:
    """The outcome of :func:`static_equilibrium`.

    ``q`` the deformed configuration of the robot's joints (nq); ``joint_deflections``
    ``q ⊖ q_cmd`` (nv, rad or m; the passive joints' free motion included); ``link_deflections``
    link → the six spring coordinates ``[PX, PY, PZ, RX, RY, RZ]`` (m, rad);
    ``joint_torques`` ``K_θ (q ⊖ q_cmd)`` of the elastic joints (N·m or N; zero on passive
    ones), what the actuators hold; ``tip_translation`` (m, world axes) and ``tip_rotation``
    (rotation vector ``log(R Rᵀ_cmd)``, rad, world axes) of the tip relative to the unloaded
    pose at ``q_cmd``; ``tip_displacement`` the same motion in the frame of ``J``
    (:func:`tip_displacement`); :attr:`stiffness` the tangent (142)/(147) at the equilibrium.
    """

    q: np.ndarray
    q_command: np.ndarray
    q_augmented: np.ndarray
    joint_deflections: np.ndarray
    link_deflections: dict
    joint_torques: np.ndarray
    tip_translation: np.ndarray
    tip_rotation: np.ndarray
    tip_displacement: np.ndarray
    wrench: np.ndarray
    frame: str
    space: str
    gravity: bool
    iterations: int
    residual: float
    arm: FlexibleArm = field(repr=False)
    k_theta: np.ndarray = field(repr=False)
    max_condition: float = MAX_CONDITION

    @cached_property
    def stiffness(self) -> VJMResult:
        """The tangent Cartesian stiffness at the equilibrium: (142)/(147) at the deformed
        state, the derivative ``dF/dx`` of the load that the arm holds there."""
        return vjm_at(self.arm, self.q_augmented, self.k_theta, self.wrench,
                      gravity=self.gravity, frame=self.frame, space=self.space,
                      max_condition=self.max_condition, q=self.q)


def tip_displacement(robot: Robot, q0, q1, *, space: str = "se3",
                     frame: str = "body") -> np.ndarray:
    """The finite tip displacement from ``q0`` to ``q1`` whose first order is ``J(q0) Δq``.

    translation / planar: ``p(q1) − p(q0)`` (rows of world axes); se3: the twist ``Δx`` with
    ``M1 = M0 exp(Δx)`` (body), ``M1 = exp(Δx) M0`` (spatial), or ``[p1 − p0; log(R1 R0ᵀ)]``
    (world_aligned), linear part first.
    """
    tf, rows = task_frame(frame, space), SPACE_ROWS[space]
    M0, M1 = robot.tip_placement(q0), robot.tip_placement(q1)
    if space != "se3" or tf == "world_aligned":
        dp = M1.translation - M0.translation
        if space != "se3":
            return dp[rows]
        return np.concatenate([dp, pin.log3(M1.rotation @ M0.rotation.T)])
    return pin.log6(M0.inverse() * M1 if tf == "body" else M1 * M0.inverse()).vector


def _residual_and_tangent(arm: FlexibleArm, K, qa, d, F, tf, rows, gravity):
    aug = arm.augmented
    J6, dJ6 = compute_kinematics(aug, qa, tf, hessian=True)
    r = K @ d - J6[rows].T @ F
    T = K - geometric_stiffness_from(dJ6[rows], F)
    if gravity:
        r = r + pin.computeGeneralizedGravity(aug.model, aug.data, qa)
        T = T + gravity_stiffness_from(aug, qa)
    return r, T


def _passive_clause(arm: FlexibleArm) -> str:
    return (f" (the passive joints {', '.join(arm.passive)} carry no stiffness: the load and "
            "the weights must hold them)" if arm.passive else "")


def _what(arm: FlexibleArm) -> str:
    return "the equilibrium's tangent K − K_g + ∂g/∂q" + _passive_clause(arm)


def _newton(arm: FlexibleArm, K, q_ref, d, F, tf, rows, gravity, tol, max_iter, max_condition):
    model = arm.augmented.model
    for it in range(1, max_iter + 1):
        qa = pin.integrate(model, q_ref, d)
        r, T = _residual_and_tangent(arm, K, qa, d, F, tf, rows, gravity)
        scale = max(1.0, float(np.linalg.norm(K @ d)), float(np.linalg.norm(r - K @ d)))
        if np.linalg.norm(r) <= tol * scale:
            lowest = np.linalg.eigvalsh(0.5 * (T + T.T))[0]
            if lowest <= 0:
                raise UnstableEquilibriumError(
                    "the loaded equilibrium is unstable (K − K_g + ∂g/∂q is not positive "
                    "definite): the arm buckles, the load is too large for its stiffness"
                    + _passive_clause(arm), lowest)
            return qa, d, it, float(np.linalg.norm(r))
        try:
            d = d - solve_screened(T, r, _what(arm), max_condition)
        except SingularConfigurationError as exc:
            raise ConvergenceError(f"static equilibrium: {exc}", iterations=it) from None
        if not np.all(np.isfinite(d)):
            break
    raise ConvergenceError(f"static equilibrium did not converge in {max_iter} Newton steps "
                           "(the load is too large for the stiffness, or the arm buckles)",
                           iterations=max_iter)


def static_equilibrium(robot: Robot, q_cmd, k_theta, wrench=None, *, links=None, passive=(),
                       gravity: bool = False, frame: str = "body", space: str | None = None,
                       q_start=None, tol: float = 1e-13, max_iter: int = 50,
                       max_condition: float = MAX_CONDITION) -> Equilibrium:
    """The nonlinear elastostatic equilibrium under ``wrench`` (and the link weights).

    ``q_cmd`` is the commanded configuration (relaxed springs), ``k_theta`` the joint stiffness,
    ``wrench`` ``F`` in ``frame`` (it keeps its components there; see the module docstring),
    ``links`` / ``passive`` as for :func:`~stiffness_pin.flexible.vjm.vjm_stiffness`,
    ``gravity`` the link weights. ``space`` defaults to the robot's ``default_space``;
    ``q_start`` (a configuration of the robot) starts Newton elsewhere than ``q_cmd``.
    Raises :class:`~stiffness_pin.errors.ConvergenceError` when Newton does not converge or the
    equilibrium it finds is unstable (buckled).
    """
    space = check_option("space", robot.default_space if space is None else space, SPACES)
    tf, rows = task_frame(frame, space), SPACE_ROWS[space]
    max_condition = check_max_condition(max_condition)
    q_cmd = robot.check_configuration(q_cmd, "q_cmd")
    m = SPACE_DIM[space]
    F = np.zeros(m) if wrench is None else as_vector("wrench", wrench, m)
    Kt = as_stiffness_matrix("k_theta", k_theta, robot.nv)
    arm = flexible_arm(robot, links, passive)
    K = arm.stiffness(Kt)
    q_ref = arm.augmented_configuration(q_cmd)
    d = np.zeros(arm.augmented.nv)
    if q_start is not None:
        d[arm.original_v] = pin.difference(robot.model, q_cmd,
                                           robot.check_configuration(q_start, "q_start"))
    qa, d, iterations, residual = _newton(arm, K, q_ref, d, F, tf, rows, bool(gravity), tol,
                                          max_iter, max_condition)
    q = arm.robot_configuration(qa)
    M0, M1 = robot.tip_placement(q_cmd), arm.augmented.tip_placement(qa)
    moved = np.concatenate([M1.translation - M0.translation,
                            pin.log3(M1.rotation @ M0.rotation.T)])
    if space == "se3" and tf != "world_aligned":
        local = M0.inverse() * M1 if tf == "body" else M1 * M0.inverse()
        shown = pin.log6(local).vector
    else:
        shown = moved[:m] if space == "se3" else moved[rows]
    return Equilibrium(
        q=q, q_command=q_cmd, q_augmented=qa, joint_deflections=d[arm.original_v].copy(),
        link_deflections=arm.link_deflections(qa), joint_torques=(K @ d)[arm.original_v],
        tip_translation=moved[:3], tip_rotation=moved[3:], tip_displacement=shown,
        wrench=F, frame=tf, space=space, gravity=bool(gravity), iterations=iterations,
        residual=residual, arm=arm, k_theta=Kt, max_condition=max_condition)
