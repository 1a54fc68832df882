"""The robot's meshes, link by link, for the 3-D scenes (yourdfpy parses, trimesh loads).

The URDF text the robot was built from (``robot.build_recipe["text"]``, else the file
``robot.source``) is parsed by yourdfpy; each link's visual geometry (meshes, boxes, cylinders,
spheres) is loaded by trimesh into that link's frame (the URDF visual origin and mesh scale
applied), so the caller places it at the link's placement (``StiffnessScene.link_placements``).

Mesh file names are resolved as ROS tools do: ``package://PKG/REST`` in the share directory that
holds example-robot-data (``…/share/PKG/REST``), in example-robot-data's ``robots`` directory,
or in a directory ``PKG`` beside the URDF or above it; ``file://PATH`` and absolute paths as
they are; relative paths from the URDF's directory.

Fallbacks, for the robot as a whole: when a visual mesh is missing (not found or unreadable) or
the file has no visual geometry, the collision geometry is drawn; when that is missing too, a
stick figure made here from the Pinocchio model (cylinders from joint origin to joint origin
along the chain to the tip, a sphere at each joint). :attr:`RobotMeshes.note` says which, in one
line.
"""

from __future__ import annotations

import io
import os
import weakref
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np

from ..errors import InvalidInputError
from ..robot import Robot
from ..robot_catalog import example_robot_data_dir

__all__ = ["RobotMeshes", "resolve_mesh_path", "robot_meshes", "stick_meshes"]

#: the stick figure's cylinder radius and joint sphere radius, as fractions of the reach
STICK_RADIUS = 0.015
JOINT_RADIUS = 0.03


@dataclass(frozen=True)
class RobotMeshes:
    """The meshes of each URDF link in that link's frame (``meshes``: link → trimesh meshes;
    shared by the cache: copy one before changing it), which geometry they are (``source``:
    ``"visual"``, ``"collision"`` or ``"stick"``) and a one-line ``note`` saying so."""

    meshes: dict[str, list] = field(repr=False)
    source: Literal["visual", "collision", "stick"]
    note: str


def resolve_mesh_path(filename: str, urdf_dir: Path | None) -> Path:
    """The file a URDF mesh ``filename`` names (see the module); the first candidate that
    exists, or the most likely one when none does (its absence is reported by the caller)."""
    if filename.startswith("file://"):
        return Path(filename[len("file://"):])
    if filename.startswith("package://"):
        package, _, rest = filename[len("package://"):].partition("/")
        erd = example_robot_data_dir()
        candidates = [erd.parent.parent / package / rest, erd / package / rest]
        if urdf_dir is not None:
            for up in (urdf_dir, *urdf_dir.parents):
                candidates += [up / package / rest] + ([up / rest] if up.name == package else [])
        return next((c for c in candidates if c.is_file()), candidates[0])
    path = Path(filename)
    if path.is_absolute() or urdf_dir is None:
        return path
    return urdf_dir / path


def _primitive(geometry, resolve):
    """One trimesh mesh of a URDF geometry (scale applied), or the reason it is missing."""
    import trimesh

    if geometry.box is not None:
        return trimesh.creation.box(extents=geometry.box.size), None
    if geometry.cylinder is not None:
        return trimesh.creation.cylinder(radius=geometry.cylinder.radius,
                                         height=geometry.cylinder.length), None
    if geometry.sphere is not None:
        return trimesh.creation.icosphere(subdivisions=2, radius=geometry.sphere.radius), None
    if geometry.mesh is None:
        return None, "an empty geometry"
    path = resolve(geometry.mesh.filename)
    if not path.is_file():
        return None, f"{geometry.mesh.filename} not found"
    try:
        mesh = trimesh.load(str(path), force="mesh")
    except Exception as exc:  # any reader failure: the geometry is missing, the note says why
        return None, f"{path.name} unreadable ({type(exc).__name__})"
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        return None, f"{path.name} holds no triangles"
    scale = geometry.mesh.scale
    if scale is not None:
        S = np.eye(4)
        S[:3, :3] = np.diag(np.broadcast_to(np.asarray(scale, dtype=float), (3,)))
        mesh.apply_transform(S)
    return mesh, None


def _link_geometry(urdf, kind: str, resolve) -> tuple[dict[str, list], int, list[str]]:
    """``(link → meshes in the link frame, geometries loaded, reasons of the missing ones)``."""
    out, count, missing = {}, 0, []
    for link in urdf.robot.links:
        for element in (link.visuals if kind == "visual" else link.collisions):
            if element.geometry is None:
                continue
            mesh, why = _primitive(element.geometry, resolve)
            if mesh is None:
                missing.append(why)
                continue
            if element.origin is not None:
                mesh.apply_transform(np.asarray(element.origin, dtype=float))
            out.setdefault(link.name, []).append(mesh)
            count += 1
    return out, count, missing


def _urdf_text(robot: Robot) -> tuple[str | None, Path | None]:
    recipe = robot.build_recipe
    source = Path(robot.source) if robot.source else None
    urdf_dir = source.parent if source is not None and source.is_file() else None
    if recipe is not None:
        return recipe["text"], urdf_dir
    if source is not None and source.is_file():
        return source.read_text(encoding="utf-8"), urdf_dir
    return None, None


def _segment_mesh(a: np.ndarray, b: np.ndarray, radius: float):
    import trimesh

    return trimesh.creation.cylinder(radius=radius, segment=np.array([a, b]), sections=16)


# long: one walk of the chain from the tip to the root, a cylinder and a sphere per joint
def stick_meshes(robot: Robot) -> dict[str, list]:
    """The stick figure of ``robot`` (link → meshes in that link's frame): a cylinder from each
    joint origin to the next one along the chain (the last to the tip frame's origin) and a
    sphere at each joint, sized by the reach (:func:`stiffness_pin.scene.layers.reach`); every
    piece in the frame of the link its parent joint moves."""
    import pinocchio as pin
    import trimesh

    from .layers import reach

    if not isinstance(robot, Robot):
        raise InvalidInputError(f"robot must be a Robot; got {type(robot).__name__}")
    model = robot.model
    length = reach(robot)
    links: dict[int, tuple[str, pin.SE3]] = {}
    for f in model.frames:  # the first BODY frame of each joint: the link it moves
        if f.type == pin.FrameType.BODY and f.parentJoint not in links:
            links[f.parentJoint] = (f.name, f.placement)
    out: dict[str, list] = {}

    def add(joint: int, point_a: np.ndarray, point_b: np.ndarray | None) -> None:
        if joint not in links:
            return
        name, placement = links[joint]
        inv = placement.inverse()
        a = inv.act(point_a)
        if point_b is not None and np.linalg.norm(point_b - point_a) > 1e-9:
            out.setdefault(name, []).append(
                _segment_mesh(a, inv.act(point_b), STICK_RADIUS * length))
        ball = trimesh.creation.icosphere(subdivisions=2, radius=JOINT_RADIUS * length)
        ball.apply_translation(a)
        out.setdefault(name, []).append(ball)

    tip = model.frames[robot.tip_id]
    child, end = tip.parentJoint, np.array(tip.placement.translation)
    add(child, np.zeros(3), end)
    while child > 0:
        parent = model.parents[child]
        add(parent, np.zeros(3), np.array(model.jointPlacements[child].translation))
        child = parent
    return out


_BY_ROBOT: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
_BY_TEXT: dict = {}


def _load(text: str, urdf_dir: Path | None) -> tuple[dict, str, str] | tuple[None, str, str]:
    import yourdfpy

    key = (hash(text), None if urdf_dir is None else os.fspath(urdf_dir))
    if key in _BY_TEXT:
        return _BY_TEXT[key]
    urdf = yourdfpy.URDF.load(io.BytesIO(text.encode("utf-8")), build_scene_graph=False,
                              load_meshes=False, build_collision_scene_graph=False,
                              load_collision_meshes=False)

    def resolve(name: str) -> Path:
        return resolve_mesh_path(name, urdf_dir)

    visual, n_visual, missing_visual = _link_geometry(urdf, "visual", resolve)
    why_visual = _why(missing_visual, n_visual, "visual")
    if n_visual and not missing_visual:
        out = (visual, "visual", f"meshes: visual geometry ({n_visual} pieces)")
    else:
        collision, n_coll, missing_coll = _link_geometry(urdf, "collision", resolve)
        if n_coll and not missing_coll:
            out = (collision, "collision", f"{why_visual}: collision geometry drawn "
                   f"({n_coll} pieces)")
        else:
            out = (None, "stick", f"{why_visual}, {_why(missing_coll, n_coll, 'collision')}: "
                   "stick figure drawn")
    if len(_BY_TEXT) > 16:
        _BY_TEXT.clear()
    _BY_TEXT[key] = out
    return out


def _why(missing: list[str], count: int, kind: str) -> str:
    if not missing:
        return f"no {kind} geometry in the URDF" if not count else f"{kind} geometry complete"
    more = f" and {len(missing) - 1} more" if len(missing) > 1 else ""
    return f"{kind} meshes missing ({missing[0]}{more})"


def robot_meshes(robot: Robot) -> RobotMeshes:
    """The meshes of ``robot``'s URDF links in their link frames, with the fallbacks of the
    module (visual → collision → stick figure) and a note saying which; cached per robot and
    per URDF text.

    Raises
    ------
    InvalidInputError
        ``robot`` is not a :class:`~stiffness_pin.robot.Robot`.
    """
    if not isinstance(robot, Robot):
        raise InvalidInputError(f"robot must be a Robot; got {type(robot).__name__}")
    hit = _BY_ROBOT.get(robot)
    if hit is not None:
        return hit
    text, urdf_dir = _urdf_text(robot)
    if text is None:
        meshes, source, note = None, "stick", "no URDF text recorded: stick figure drawn"
    else:
        meshes, source, note = _load(text, urdf_dir)
    if meshes is None:
        meshes = stick_meshes(robot)
    result = _BY_ROBOT[robot] = RobotMeshes(meshes=meshes, source=source, note=note)
    return result
