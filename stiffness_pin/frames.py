"""Frames at the tip: placements, wrench re-expression and the tip point's translation.

Frames as in :mod:`stiffness_pin.kinematics`: ``body`` (the tip frame), ``spatial`` (the world
frame, moments referred to the world origin) and ``world_aligned`` (world axes at the tip point).
A wrench ``[f; m]`` transforms with the dual of the twist adjoint (Pinocchio's
``SE3.toDualActionMatrix``, ``SE3.act`` on a ``pin.Force``; [G] Table I); a small twist
``[δv; δθ]`` moves the tip point by ``δv`` (body, world_aligned) or ``δv + δθ × p`` (spatial).

This module is the one home of the wrench change (docs/conventions.md, "Loads: one rule"): every
function that takes a wrench takes its frame as ``wrench_frame`` (default ``"world_aligned"``)
and carries it into the frame of its Jacobian with :func:`wrench_in_frame`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from .errors import InvalidInputError
from .options import FRAMES, Frame  # noqa: F401 (FRAMES re-exported)
from .validation import as_vector, check_frame

if TYPE_CHECKING:
    from .robot import Robot


def frame_placement(R: np.ndarray, p: np.ndarray, frame: str) -> tuple[np.ndarray, np.ndarray]:
    """Rotation and origin (in world) of ``frame`` given the tip placement ``(R, p)``."""
    if frame == "body":
        return R, p
    eye = np.broadcast_to(np.eye(3), R.shape)
    if frame == "world_aligned":
        return eye, p
    return eye, np.zeros_like(p)  # spatial: the world frame, wrench referred to the origin


def change_wrench_frame_arrays(F: np.ndarray, R: np.ndarray, p: np.ndarray, from_frame: str,
                               to_frame: str) -> np.ndarray:
    """Re-express wrenches ``F = [f; m]`` (..., 6) between tip-related frames, vectorised.

    With ``(R_a, p_a)`` the placement of frame ``a`` in the world (body: the tip placement
    ``(R, p)``; world_aligned: ``(I, p)``; spatial: ``(I, 0)``), a wrench goes to the world as
    ``f_w = R_a f``, ``m_w = R_a m + p_a × f_w`` and back to frame ``b`` as
    ``f_b = R_bᵀ f_w``, ``m_b = R_bᵀ (m_w − p_b × f_w)`` (the dual of the twist adjoint).
    ``R`` (..., 3, 3) and ``p`` (..., 3) are the tip rotations and positions.
    """
    F = np.asarray(F, dtype=float)
    Ra, pa = frame_placement(R, p, from_frame)
    Rb, pb = frame_placement(R, p, to_frame)
    if F.ndim == 1 and np.ndim(R) == 2:  # one wrench: Pinocchio's own dual action, bMa.act(F)
        bMa = pin.SE3(np.asarray(Rb, dtype=float), np.asarray(pb, dtype=float)).actInv(
            pin.SE3(np.asarray(Ra, dtype=float), np.asarray(pa, dtype=float)))
        return bMa.act(pin.Force(F)).vector
    fw = np.einsum("...ij,...j->...i", Ra, F[..., :3])
    mw = np.einsum("...ij,...j->...i", Ra, F[..., 3:]) + np.cross(pa, fw)
    fb = np.einsum("...ji,...j->...i", Rb, fw)
    mb = np.einsum("...ji,...j->...i", Rb, mw - np.cross(pb, fw))
    return np.concatenate([fb, mb], axis=-1)


def change_wrench_frame(robot: Robot, q, wrench, from_frame: Frame, to_frame: Frame) -> np.ndarray:
    """The tip wrench ``[f; m]`` given in ``from_frame``, expressed in ``to_frame`` at ``q``.

    Frames as in :mod:`stiffness_pin.kinematics`: ``body`` (tip frame), ``spatial`` (world frame,
    the moment referred to the world origin) and ``world_aligned`` (world axes at the tip point).
    """
    check_frame("from_frame", from_frame)
    check_frame("to_frame", to_frame)
    F = as_vector("wrench", wrench, 6)
    M = robot.tip_placement(q)
    return change_wrench_frame_arrays(F, M.rotation, M.translation, from_frame, to_frame)


def check_wrench_frame(wrench_frame, space: str) -> str:
    """``wrench_frame``: a frame name, and ``"world_aligned"`` outside se3 (there a wrench is the
    task force in world axes); :class:`InvalidInputError` naming ``wrench_frame`` otherwise."""
    check_frame("wrench_frame", wrench_frame)
    if space != "se3" and wrench_frame != "world_aligned":
        raise InvalidInputError(
            f"wrench_frame must be 'world_aligned' on space {space!r} (the wrench is the task "
            f"force in world axes); got {wrench_frame!r}")
    return wrench_frame


def wrench_in_frame(F: np.ndarray, R: np.ndarray, p: np.ndarray, wrench_frame: str, frame: str,
                    space: str) -> np.ndarray:
    """The wrench(es) ``F`` (..., m) given in ``wrench_frame``, expressed in ``frame`` (the frame
    of the Jacobian) at the tip placement ``(R, p)``; outside se3 (a task force in world axes)
    and when the two frames agree ``F`` itself."""
    if space != "se3" or wrench_frame == frame:
        return F
    return change_wrench_frame_arrays(F, R, p, wrench_frame, frame)


def tip_translation(deflection: np.ndarray, tip_position: np.ndarray, frame: str,
                    space: str) -> np.ndarray:
    """The tip point's translation from small twists ``δx = [δv; δθ]`` (..., m) in ``frame``.

    body and world_aligned twists are taken at the tip point: ``δp = δv``. A spatial twist's
    linear part is the motion of the body point at the world origin, so the tip point at ``p``
    moves by ``δp = δv + δθ × p`` (world axes). Translation/planar tasks are tip displacements.
    """
    t = 2 if space.startswith("planar") else 3
    dp = deflection[..., :t]
    if space == "se3" and frame == "spatial":
        dp = dp + np.cross(deflection[..., 3:], tip_position)
    return dp


def tip_placements(robot: Robot, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Tip rotations (N, 3, 3) and positions (N, 3) in the world, one Pinocchio pass per row."""
    model, data, fid = robot.model, robot.data, robot.tip_id
    fk, frame = pin.forwardKinematics, pin.updateFramePlacement
    T = np.array([(fk(model, data, q), frame(model, data, fid).homogeneous)[1] for q in Q])
    return T[:, :3, :3], T[:, :3, 3]
