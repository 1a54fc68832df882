"""The stiffness drawn on the robot in 3D: the layers (tip frame, compliance ellipsoid,
eigenscrews, wrench, deformed arm), the robot's meshes, the GLB scene and the browser view.

:mod:`.layers` computes the layers (Pinocchio only), :mod:`.meshes` loads the robot's meshes
(yourdfpy, trimesh), :mod:`.glb` writes the GLB file (trimesh), :mod:`.style` holds the one
palette. The names load on first use (PEP 562): importing the family imports none of them.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..lazy import lazy_names

if TYPE_CHECKING:  # pragma: no cover - for IDEs and type checkers only
    from .glb import glb_bytes, scene_graph, write_scene
    from .layers import (
        Ellipsoid,
        MapCloud,
        ScrewAxis,
        StiffnessScene,
        WrenchArrow,
        map_cloud,
        reach,
        stiffness_scene,
    )
    from .meshes import RobotMeshes, resolve_mesh_path, robot_meshes, stick_meshes

_LAZY = {
    "layers": ("Ellipsoid", "MapCloud", "ScrewAxis", "StiffnessScene", "WrenchArrow",
               "map_cloud", "reach", "stiffness_scene"),
    "meshes": ("RobotMeshes", "resolve_mesh_path", "robot_meshes", "stick_meshes"),
    "glb": ("glb_bytes", "scene_graph", "write_scene"),
}
__getattr__, __dir__ = lazy_names(__name__, globals(), _LAZY, modules=("style",))

__all__ = [
    "Ellipsoid",
    "MapCloud",
    "RobotMeshes",
    "ScrewAxis",
    "StiffnessScene",
    "WrenchArrow",
    "glb_bytes",
    "map_cloud",
    "reach",
    "resolve_mesh_path",
    "robot_meshes",
    "scene_graph",
    "stick_meshes",
    "stiffness_scene",
    "write_scene",
]
