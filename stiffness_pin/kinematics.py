"""Frame Jacobians and their derivatives with respect to the joint coordinates, from Pinocchio.

Conventions (docs/conventions.md): rows are ``[v; ω]`` (linear first); columns are velocity
coordinates (``nv`` of them, which differs from ``nq`` for continuous joints).

``frame`` selects the Pinocchio reference frame:

- ``"body"``: ``pin.LOCAL``, the twist of the tip frame expressed in the tip frame;
- ``"spatial"``: ``pin.WORLD``, the spatial twist, referred to the world origin;
- ``"world_aligned"``: ``pin.LOCAL_WORLD_ALIGNED``, the tip point's velocity in world axes.

``space`` selects the task rows: ``"se3"`` all six rows of ``frame``; ``"translation"`` the three
linear rows of the world_aligned Jacobian ([G]'s T(3)); ``"planar"`` the rows x, y of the
world_aligned Jacobian (the two-link case of [G] Sec. VI-A); ``"planar_xz"`` and ``"planar_yz"`` the
rows x, z and y, z (an arm moving in another world plane). :data:`SPACE_ROWS` is the one home
of these rows, :data:`TASK_AXES` of their axis names.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from .errors import InvalidInputError
from .options import (  # noqa: F401 (re-exported)
    FRAMES,
    SPACE_DIM,
    SPACE_ROWS,
    SPACES,
    TASK_AXES,
    Frame,
    Space,
)
from .validation import as_float_array, check_bool, check_finite, check_frame, check_option

if TYPE_CHECKING:  # robot.py calls into this module: no import of robot at run time
    from .robot import Robot

REFERENCE_FRAMES: dict[str, pin.ReferenceFrame] = dict(
    zip(FRAMES, (pin.LOCAL, pin.WORLD, pin.LOCAL_WORLD_ALIGNED), strict=True))
# the spaces' names, rows and axes live in .options (importable without Pinocchio)


def reference_frame(frame: str) -> pin.ReferenceFrame:
    """The Pinocchio reference frame of a frame name (:class:`InvalidInputError` naming
    ``frame`` for an unknown one)."""
    return REFERENCE_FRAMES[check_frame("frame", frame)]


def task_frame(frame: str, space: str) -> str:
    """The frame whose rows make the task space: ``frame`` for se3, world_aligned otherwise."""
    if space not in SPACE_DIM:
        check_option("space", space, SPACES)
    if frame not in REFERENCE_FRAMES:
        check_frame("frame", frame)
    return frame if space == "se3" else "world_aligned"


def hessian_tensor(H, nv: int) -> np.ndarray:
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
    if model.nv == 1:  # eigenpy hands a (6, 1) matrix out as a vector
        J = J.reshape(6, 1)
    if not hessian:
        return J, None
    H = pin.getFrameKinematicHessian(model, data, robot.tip_id, rf)
    return J, hessian_tensor(H, model.nv)


def jacobian(robot: Robot, q, *, frame: Frame = "body") -> np.ndarray:
    """The tip frame Jacobian ``J`` (6, nv), rows ``[v; ω]``, in ``frame``.

    ``J`` maps joint velocities to the tip twist, ``V = J ξ̇``, and by virtual work a tip
    wrench to joint torques, ``τ = Jᵀ F`` (the kinematic Jacobian of [G] Table I).
    """
    reference_frame(frame)
    q = robot.check_configuration(q)
    return compute_kinematics(robot, q, frame, hessian=False)[0].copy()


def jacobian_derivative(robot: Robot, q, *, frame: Frame = "body") -> np.ndarray:
    """``dJ`` (6, nv, nv), ``dJ[:, j, k] = ∂J[:, j] / ∂ξ^k``, from Pinocchio's kinematic Hessian.

    This is the derivative that enters ``K_g`` of [G] (32) and the Christoffel symbols [G] (36).
    For continuous joints ``∂/∂ξ^k`` is the derivative along ``pin.integrate(q, t e_k)``.
    """
    reference_frame(frame)
    q = robot.check_configuration(q)
    return compute_kinematics(robot, q, frame, hessian=True)[1].copy()


def task_jacobian(robot: Robot, q, *, frame: Frame = "body",
                  space: Space | None = None) -> np.ndarray:
    """The rows of :func:`jacobian` that make the task ``space`` (see module docstring;
    ``None``: the robot's ``default_space``): the kinematic Jacobian of [G] Table I on the
    task coordinates."""
    space = robot.default_space if space is None else space
    tf = task_frame(frame, space)
    return jacobian(robot, q, frame=tf)[SPACE_ROWS[space]]


# -- batched -----------------------------------------------------------------------------------

def as_configurations(robot: Robot, Q) -> np.ndarray:
    """``Q`` as a finite, C-contiguous (N, nq) array of configurations, N ≥ 1."""
    arr = as_float_array("Q", Q)
    if arr.ndim != 2 or arr.shape[1] != robot.nq or arr.shape[0] == 0:
        raise InvalidInputError(
            f"Q must be an (N, nq={robot.nq}) array of configurations for {robot.name} with "
            f"N >= 1; got shape {arr.shape}")
    return np.ascontiguousarray(check_finite("Q", arr))


def kinematics_into(robot: Robot, Q: np.ndarray, frame: str, J6: np.ndarray,
                    H: np.ndarray | None, T: np.ndarray | None = None) -> None:
    """Fill ``J6`` (B, 6, nv), if given ``H`` (B, 6, nv, nv) raw Hessian buffers, and if given
    ``T`` (B, 4, 4) the tip placements in the world (homogeneous)."""
    model, data, tip = robot.model, robot.data, robot.tip_id
    rf = REFERENCE_FRAMES[frame]
    get_J = pin.getFrameJacobian
    b = Q.shape[0]
    nv = J6.shape[-1]
    # list comprehensions, then one concatenate into the buffer: cheaper than b item
    # assignments or np.stack. computeJointKinematicHessians(q) runs computeJointJacobians
    # itself; the frame getters compose the frame placement from the joint's, so no
    # updateFramePlacements is needed (bit-identical to compute_kinematics, tested);
    # updateFramePlacement(tip) composes the one tip placement when T is asked for.
    jacobians = pin.computeJointJacobians if H is None else pin.computeJointKinematicHessians
    if H is None and T is None:
        np.concatenate([(jacobians(model, data, q), get_J(model, data, tip, rf))[1] for q in Q],
                       out=J6[:b].reshape(b * 6, nv))
        return
    get_H = pin.getFrameKinematicHessian
    place = pin.updateFramePlacement
    out = [(jacobians(model, data, q), get_J(model, data, tip, rf),
            None if H is None else get_H(model, data, tip, rf),
            None if T is None else place(model, data, tip).homogeneous) for q in Q]
    np.concatenate([o[1] for o in out], out=J6[:b].reshape(b * 6, nv))
    if H is not None:
        np.concatenate([o[2] for o in out], out=H[:b].reshape(b * 6, nv, nv))
    if T is not None:
        np.concatenate([o[3] for o in out], out=T[:b].reshape(b * 4, 4))


def hessian_tensors(H: np.ndarray) -> np.ndarray:
    """Raw (B, 6, nv, nv) getters' output -> ``dJ`` (B, 6, nv, nv), ``dJ[:, r, j, k] = ∂J_rj/∂ξ^k``.

    pin 4.1 hands out the column-major tensor's memory under a C-order header (see
    :func:`hessian_tensor`): element (r, j, k) sits at flat index
    ``r + 6 j + 6 nv k``, i.e. at ``[k, j, r]`` of a C-order (nv, nv, 6) view.
    """
    B, _, nv, _ = H.shape
    return H.reshape(B, nv, nv, 6).transpose(0, 3, 2, 1)


def kinematics_batch(robot: Robot, Q, *, frame: Frame = "body",
                     hessian: bool = False) -> tuple[np.ndarray, np.ndarray | None]:
    """Jacobians (N, 6, nv) and, if asked, their derivatives (N, 6, nv, nv) at each row of ``Q``.

    Row by row the same arrays as :func:`stiffness_pin.kinematics.jacobian` and
    :func:`~stiffness_pin.kinematics.jacobian_derivative` (``dJ[i, :, j, k] = ∂J[:, j]/∂ξ^k``).
    """
    check_frame("frame", frame)
    hessian = check_bool("hessian", hessian)
    Q = as_configurations(robot, Q)
    N, nv = Q.shape[0], robot.nv
    J6 = np.empty((N, 6, nv))
    H = np.empty((N, 6, nv, nv)) if hessian else None
    kinematics_into(robot, Q, frame, J6, H)
    return J6, None if H is None else np.ascontiguousarray(hessian_tensors(H))


# -- link weights ------------------------------------------------------------------------------

def gravity_stiffness_from(robot: Robot, q: np.ndarray) -> np.ndarray:
    """``∂g/∂q`` (nv, nv) at a checked ``q``: the functional core of :func:`gravity_stiffness`."""
    return pin.computeGeneralizedGravityDerivatives(robot.model, robot.data, q)


def gravity_stiffness(robot: Robot, q) -> np.ndarray:
    """``∂g/∂q`` (nv, nv), the stiffness of the link weights, from
    ``pin.computeGeneralizedGravityDerivatives``.

    ``g(q)`` is the generalized gravity of ``M q̈ + C q̇ + g = τ`` (``pin.computeGeneralizedGravity``,
    the torques that hold the links' weights, from the URDF inertias and ``robot.model.gravity``).
    In the equilibrium ``K_θ (θ − θ0) + g(θ) = Jᵀ F`` it adds to the joint stiffness:
    ``Jᵀ dF = (K_θ − K_g + ∂g/∂q) dθ``. A hanging pendulum is stiffened (``∂g/∂q > 0``), an
    inverted one softened. Symmetric: ``g`` is the gradient of the gravity potential. It is the
    weight term of [G] Table III row 6, (147), on rigid links.
    """
    q = robot.check_configuration(q)
    return gravity_stiffness_from(robot, q).copy()


def gravity_stiffness_into(robot: Robot, Q: np.ndarray, out: np.ndarray) -> None:
    """Fill ``out`` (B, nv, nv) with ``∂g/∂q`` at each row of the checked ``Q`` (B, nq)."""
    model, data = robot.model, robot.data
    derivatives = pin.computeGeneralizedGravityDerivatives
    b, nv = Q.shape[0], out.shape[-1]
    np.concatenate([derivatives(model, data, q) for q in Q], out=out[:b].reshape(b * nv, nv))
