"""Filters of the configurations of a workspace map, applied before the map is computed.

- :func:`below_floor`: a configuration whose link origins are not all above the plane
  ``z = floor`` (world frame). The link origins are the placements of the model's link frames
  (Pinocchio ``BODY`` frames: the joint placements and the links fixed to them, the flange and
  the tool links included).
- :func:`self_colliding`: a configuration in which two links of the robot touch, from the
  URDF's collision geometry (Pinocchio's ``GeometryModel``, the meshes and primitives checked by
  coal). Links that never move relative to each other (fixed or locked joints between them) are
  never checked; the other excluded pairs are those of the robot's SRDF when example-robot-data
  ships one beside the URDF (``<package>/srdf/<stem>.srdf``, also without a ``_robot`` suffix or
  for the longest ``_``-separated prefix of the stem, ``talos_left_arm`` → ``talos``,
  in the nearest parent folder of the URDF that has an ``srdf`` folder), else the parent/child
  pairs of links joined by one movable joint (adjacent links touch at their joint by
  construction).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin

from ..errors import InvalidInputError, RobotModelError
from ..robot import Robot
from .sampling import configurations_from_theta

__all__ = ["below_floor", "collision_pairs_source", "self_colliding"]


def below_floor(robot: Robot, theta, floor: float) -> np.ndarray:
    """``(N,)`` bool: whether some link origin of the configuration ``theta[i]`` lies below the
    plane ``z = floor`` (m, world frame; strictly below: an origin on the plane is kept)."""
    floor = float(floor)
    if not np.isfinite(floor):
        raise InvalidInputError(f"floor must be a finite height (m); got {floor!r}")
    Q = configurations_from_theta(robot, np.atleast_2d(np.asarray(theta, dtype=float)))
    model, data = robot.model, robot.data
    bodies = [i for i, f in enumerate(model.frames) if f.type == pin.FrameType.BODY]
    out = np.zeros(Q.shape[0], dtype=bool)
    for n, q in enumerate(Q):
        pin.framesForwardKinematics(model, data, q)
        out[n] = any(data.oMf[i].translation[2] < floor for i in bodies)
    return out


def _srdf_path(robot: Robot) -> Path | None:
    """The SRDF example-robot-data ships for the robot's URDF, if any."""
    source = Path(robot.source)
    for package in source.parents[:3]:  # <package>/urdf/x.urdf, <package>/robots/x.urdf, ...
        folder = package / "srdf"
        if folder.is_dir():
            # talos_left_arm.urdf is a part of talos.srdf's robot: the longest "_" prefix
            words = source.stem.removesuffix("_robot").split("_")
            for stem in (source.stem, *("_".join(words[:n]) for n in range(len(words), 0, -1))):
                if (folder / f"{stem}.srdf").is_file():
                    return folder / f"{stem}.srdf"
            return None
    return None


def collision_pairs_source(robot: Robot) -> str:
    """Which pairs :func:`self_colliding` leaves out: ``"srdf:<path>"`` or ``"adjacent links"``."""
    srdf = _srdf_path(robot)
    return f"srdf:{srdf}" if srdf is not None else "adjacent links"


def _geometry(robot: Robot) -> tuple[pin.GeometryModel, pin.GeometryData]:
    """The collision geometry of the robot's URDF on its (reduced) model, with its pairs."""
    from ..robot_catalog import example_robot_data_dir

    recipe = robot.build_recipe
    if recipe is None:
        raise RobotModelError(f"{robot.name}: no URDF text to read the collision geometry from")
    dirs = [str(Path(robot.source).resolve().parent.parent)]
    try:
        erd = example_robot_data_dir()  # package://example-robot-data/robots/... and <pkg>/
        dirs += [str(erd.parent.parent), str(erd)]
    except RobotModelError:
        pass
    try:
        geom = pin.buildGeomFromUrdfString(robot.model, recipe["text"], pin.COLLISION,
                                           package_dirs=dirs)
    except (RuntimeError, ValueError) as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise RobotModelError(f"{robot.name}: cannot read the collision geometry of "
                              f"{robot.source}: {first}") from None
    if geom.ngeoms == 0:
        raise RobotModelError(f"{robot.name}: {robot.source} has no collision geometry")
    geom.addAllCollisionPairs()
    srdf = _srdf_path(robot)
    if srdf is not None:
        pin.removeCollisionPairs(robot.model, geom, str(srdf), False)
    parents = robot.model.parents
    keep = []
    for pair in geom.collisionPairs:
        a = geom.geometryObjects[pair.first].parentJoint
        b = geom.geometryObjects[pair.second].parentJoint
        if a == b:  # rigidly joined: never moves relative to each other
            continue
        if srdf is None and (parents[a] == b or parents[b] == a):
            continue
        keep.append(pair)
    geom.removeAllCollisionPairs()
    for pair in keep:
        geom.addCollisionPair(pair)
    return geom, pin.GeometryData(geom)


def self_colliding(robot: Robot, theta) -> np.ndarray:
    """``(N,)`` bool: whether two links of the robot touch at the configuration ``theta[i]``
    (the collision geometry of the URDF; pairs as the module docstring says)."""
    Q = configurations_from_theta(robot, np.atleast_2d(np.asarray(theta, dtype=float)))
    geom, gdata = _geometry(robot)
    model, data = robot.model, robot.data
    out = np.zeros(Q.shape[0], dtype=bool)
    for n, q in enumerate(Q):
        out[n] = bool(pin.computeCollisions(model, data, geom, gdata, q, True))
    return out
