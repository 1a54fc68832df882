"""Frame Jacobians and their derivatives with respect to the joint coordinates, from Pinocchio.

Conventions (SPEC §3): rows are ``[v; ω]`` (linear first); columns are velocity coordinates
(``nv`` of them, which differs from ``nq`` for continuous joints).

``frame`` selects the Pinocchio reference frame:

- ``"body"``: ``pin.LOCAL``, the twist of the tip frame expressed in the tip frame;
- ``"spatial"``: ``pin.WORLD``, the spatial twist, referred to the world origin;
- ``"world_aligned"``: ``pin.LOCAL_WORLD_ALIGNED``, the tip point's velocity in world axes.

``space`` selects the task rows: ``"se3"`` all six rows of ``frame``; ``"translation"`` the three
linear rows of the world_aligned Jacobian (the paper's T(3)); ``"planar"`` the rows x, y of the
world_aligned Jacobian (the two-link case of Sec. VI-A).
"""

from __future__ import annotations

from typing import Literal

import numpy as np
import pinocchio as pin

from .robot import Robot
from .validation import check_option

Frame = Literal["body", "spatial", "world_aligned"]
Space = Literal["se3", "translation", "planar"]

REFERENCE_FRAMES: dict[str, pin.ReferenceFrame] = {
    "body": pin.LOCAL,
    "spatial": pin.WORLD,
    "world_aligned": pin.LOCAL_WORLD_ALIGNED,
}
SPACES = ("se3", "translation", "planar")
#: task rows of each space
SPACE_ROWS = {"se3": slice(0, 6), "translation": slice(0, 3), "planar": slice(0, 2)}
SPACE_DIM = {"se3": 6, "translation": 3, "planar": 2}


def check_frame(frame: str) -> pin.ReferenceFrame:
    return REFERENCE_FRAMES[check_option("frame", frame, REFERENCE_FRAMES)]


def task_frame(frame: str, space: str) -> str:
    """The frame whose rows make the task space: ``frame`` for se3, world_aligned otherwise."""
    if space not in SPACE_DIM:
        check_option("space", space, SPACES)
    if frame not in REFERENCE_FRAMES:
        check_frame(frame)
    return frame if space == "se3" else "world_aligned"


def _hessian_tensor(H, nv: int) -> np.ndarray:
    # pin 4.1 returns the column-major (6, nv, nv) tensor's memory under a C-order header:
    # reinterpret it so that out[:, j, k] = ∂J[:, j]/∂q_k (validated by finite differences).
    return np.reshape(np.asarray(H).reshape(-1), (6, nv, nv), order="F")


def compute_kinematics(robot: Robot, q: np.ndarray, frame: str, hessian: bool):
    """Jacobian (6, nv) and, if asked, its derivative (6, nv, nv) at a checked ``q``.

    The functional core used by every mapping: one pass of Pinocchio calls, no validation.
    Afterwards ``robot.data.oMf`` holds the frame placements at ``q``.
    """
    model, data = robot.model, robot.data
    rf = REFERENCE_FRAMES[frame]
    if hessian:  # the q-overload also runs the forward kinematics and the joint Jacobians
        pin.computeJointKinematicHessians(model, data, q)
    else:
        pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)  # data.oMf is part of the contract (IK uses it)
    J = pin.getFrameJacobian(model, data, robot.tip_id, rf)
    if not hessian:
        return J, None
    H = pin.getFrameKinematicHessian(model, data, robot.tip_id, rf)
    return J, _hessian_tensor(H, model.nv)


def jacobian(robot: Robot, q, frame: Frame = "body") -> np.ndarray:
    """The tip frame Jacobian ``J`` (6, nv), rows ``[v; ω]``, in ``frame``.

    ``J`` maps joint velocities to the tip twist, ``V = J ξ̇``, and by virtual work a tip
    wrench to joint torques, ``τ = Jᵀ F`` (the kinematic Jacobian of Table I).
    """
    check_frame(frame)
    q = robot.check_configuration(q)
    return compute_kinematics(robot, q, frame, hessian=False)[0].copy()


def jacobian_derivative(robot: Robot, q, frame: Frame = "body") -> np.ndarray:
    """``dJ`` (6, nv, nv), ``dJ[:, j, k] = ∂J[:, j] / ∂ξ^k``, from Pinocchio's kinematic Hessian.

    This is the derivative that enters ``K_g`` of (32) and the Christoffel symbols (36).
    For continuous joints ``∂/∂ξ^k`` is the derivative along ``pin.integrate(q, t e_k)``.
    """
    check_frame(frame)
    q = robot.check_configuration(q)
    return compute_kinematics(robot, q, frame, hessian=True)[1].copy()


def task_jacobian(robot: Robot, q, frame: Frame = "body", space: Space = "se3") -> np.ndarray:
    """The rows of :func:`jacobian` that make the task ``space`` (see module docstring)."""
    tf = task_frame(frame, space)
    return jacobian(robot, q, tf)[SPACE_ROWS[space]]
