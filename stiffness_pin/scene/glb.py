"""The stiffness scene as a GLB file (binary glTF 2.0, trimesh), openable in any glTF viewer.

Nodes (names as written; metres, world axes, glTF's node hierarchy):

- ``robot``: one child ``robot/<link>`` per URDF link at its placement
  (``StiffnessScene.link_placements``), holding that link's meshes (:mod:`.meshes`) as
  ``robot/<link>/<i>``;
- ``tip_frame``: at the tip placement, three axes ``tip_frame/x``, ``/y``, ``/z`` (red, green,
  blue), 8 % of the reach long;
- ``stiffness_ellipsoid``: a unit sphere (its vertices include the six points ±e_i) whose node
  transform is ``[A diag(semi_axes) | center]``, ``A`` the principal directions (columns, made
  right-handed): in its own axes its extents are ``2 · semi_axes`` (a zero semi-axis, the normal
  of a planar ellipse, is drawn at 1e-3 of the largest so that the transform stays invertible);
- ``eigenscrew_<k>``, ``k = 0 …`` in the order of ``StiffnessScene.eigenscrews``: a segment of the
  screw axis (half the reach long) centred on its point nearest the tip, blue for a positive
  pitch, green for a negative one;
- ``wrench``: the force ``wrench/force`` (red) and moment ``wrench/moment`` arrows at the tool
  point, 15 % of the reach long (directions only; the values are in the scene's extras);
- ``deformed``: the loaded arm, one child ``deformed/<link>`` per link at
  ``StiffnessScene.deformed_placements``, its meshes translucent;
- ``map_cloud``: a workspace map's tip points coloured by ``k_min`` (viridis, :mod:`.style`).

Layers that do not exist (no load, a singular pose) have no node. The scene's ``extras`` hold the
numbers: the robot, tip, ellipsoid scale, semi-axes and compliances, the pitches, the
magnification, the wrench, the mesh source and the panel's numbers; a number that does not exist
(NaN or inf: an infinite pitch, a singular pose) is ``null``, as JSON has neither.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from . import style
from .layers import MapCloud, StiffnessScene
from .meshes import RobotMeshes

__all__ = ["glb_bytes", "scene_graph", "unit_sphere", "write_scene"]

#: the smallest drawn semi-axis, relative to the largest (a flat planar ellipse)
FLAT = 1e-3


def _material(rgba, trimesh):
    blend = rgba[3] < 255
    return trimesh.visual.material.PBRMaterial(
        baseColorFactor=[c / 255.0 for c in rgba], metallicFactor=0.0, roughnessFactor=0.8,
        alphaMode="BLEND" if blend else "OPAQUE", doubleSided=blend)


def _painted(mesh, rgba, trimesh):
    out = trimesh.Trimesh(vertices=np.asarray(mesh.vertices), faces=np.asarray(mesh.faces),
                          process=False)
    out.visual = trimesh.visual.TextureVisuals(material=_material(rgba, trimesh))
    return out


def unit_sphere(subdivisions: int = 4):
    """A unit sphere from a subdivided octahedron: its vertices include the six points ``±e_i``
    exactly, so a scaled copy has the semi-axes as its extents."""
    import trimesh

    v = np.vstack([np.eye(3), -np.eye(3)])
    f = np.array([[0, 1, 2], [1, 3, 2], [3, 4, 2], [4, 0, 2],
                  [1, 0, 5], [3, 1, 5], [4, 3, 5], [0, 4, 5]])
    for _ in range(subdivisions):
        v, f = trimesh.remesh.subdivide(v, f)
        v = v / np.linalg.norm(v, axis=1)[:, None]
    return trimesh.Trimesh(vertices=v, faces=f, process=False)


def _arrow(start, vector, radius, trimesh):
    """A cylinder shaft and a cone head from ``start`` along ``vector``."""
    length = float(np.linalg.norm(vector))
    d = vector / length
    head = min(0.25 * length, 6 * radius)
    shaft_end = start + d * (length - head)
    shaft = trimesh.creation.cylinder(radius=radius, segment=np.array([start, shaft_end]),
                                      sections=16)
    cone = trimesh.creation.cone(radius=2.5 * radius, height=head, sections=16)
    z = np.array([0.0, 0.0, 1.0])
    cone.apply_transform(trimesh.geometry.align_vectors(z, d))
    cone.apply_translation(shaft_end)
    return trimesh.util.concatenate([shaft, cone])


def _links(s, trimesh, root: str, placements: dict, meshes: RobotMeshes, rgba) -> None:
    s.graph.update(frame_from=s.graph.base_frame, frame_to=root, matrix=np.eye(4))
    for link, T in placements.items():
        node = f"{root}/{link}"
        s.graph.update(frame_from=root, frame_to=node, matrix=T)
        for i, mesh in enumerate(meshes.meshes.get(link, ())):
            s.add_geometry(_painted(mesh, rgba, trimesh), node_name=f"{node}/{i}",
                           geom_name=f"{node}/{i}", parent_node_name=node)


def _tip_frame(s, trimesh, T: np.ndarray, length: float) -> None:
    s.graph.update(frame_from=s.graph.base_frame, frame_to="tip_frame", matrix=T)
    for i, axis in enumerate("xyz"):
        arrow = _arrow(np.zeros(3), style.TIP_AXIS_LENGTH * length * np.eye(3)[i],
                       style.THIN * length, trimesh)
        s.add_geometry(_painted(arrow, style.TIP_AXES[i], trimesh), node_name=f"tip_frame/{axis}",
                       geom_name=f"tip_frame/{axis}", parent_node_name="tip_frame")


def _ellipsoid(s, trimesh, e) -> None:
    A = e.rotation
    semi = np.maximum(e.semi_axes, FLAT * e.semi_axes.max())
    T = np.eye(4)
    T[:3, :3] = A * semi
    T[:3, 3] = e.center
    s.add_geometry(_painted(unit_sphere(), style.ELLIPSOID, trimesh),
                   node_name="stiffness_ellipsoid", geom_name="stiffness_ellipsoid", transform=T)


def _screws(s, trimesh, screws, length: float) -> None:
    half = 0.5 * style.SCREW_LENGTH * length
    for k, sc in enumerate(screws):
        a, b = sc.point - half * sc.direction, sc.point + half * sc.direction
        rod = trimesh.creation.cylinder(radius=0.75 * style.THIN * length, segment=np.array([a, b]),
                                        sections=12)
        rgba = style.SCREW_POSITIVE if sc.pitch >= 0 else style.SCREW_NEGATIVE
        s.add_geometry(_painted(rod, rgba, trimesh), node_name=f"eigenscrew_{k}",
                       geom_name=f"eigenscrew_{k}")


def _wrench(s, trimesh, w, length: float) -> None:
    s.graph.update(frame_from=s.graph.base_frame, frame_to="wrench", matrix=np.eye(4))
    for part, vector, rgba in (("force", w.force, style.WRENCH),
                               ("moment", w.moment, style.MOMENT)):
        norm = float(np.linalg.norm(vector))
        if norm == 0:
            continue
        arrow = _arrow(w.point, style.ARROW_LENGTH * length * vector / norm,
                       1.5 * style.THIN * length, trimesh)
        s.add_geometry(_painted(arrow, rgba, trimesh), node_name=f"wrench/{part}",
                       geom_name=f"wrench/{part}", parent_node_name="wrench")


def _cloud(s, trimesh, cloud: MapCloud) -> None:
    colours = style.colormap(cloud.values)
    s.add_geometry(trimesh.PointCloud(cloud.points, colors=colours), node_name="map_cloud",
                   geom_name="map_cloud")


def _json_safe(value):
    """``value`` with every non-finite float (NaN, inf) replaced by ``None``: glTF's JSON chunk
    is RFC 8259 JSON, which has neither (a browser's loader, ``JSON.parse``, refuses the file)."""
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_safe(v) for v in value]
    if isinstance(value, (float, np.floating)):
        return float(value) if np.isfinite(value) else None
    return value


def _extras(scene: StiffnessScene, meshes: RobotMeshes, cloud: MapCloud | None) -> dict:
    e = scene.ellipsoid
    extras = {
        "robot": scene.robot.name, "tip": scene.robot.tip, "units": "m, N, rad",
        "mesh_source": meshes.source, "mesh_note": meshes.note,
        "ellipsoid": None if e is None else {
            "definition": "semi_axes = scale * sqrt(eigenvalues of C_tt), world axes",
            "scale": e.scale, "semi_axes": e.semi_axes.tolist(),
            "compliances": e.compliances.tolist(), "axes": e.axes.tolist()},
        "eigenscrews": [{"pitch": sc.pitch if np.isfinite(sc.pitch) else None,
                         "stiffness": sc.stiffness, "kind": sc.kind} for sc in scene.eigenscrews],
        "wrench": None if scene.wrench is None else {
            "force": scene.wrench.force.tolist(), "moment": scene.wrench.moment.tolist()},
        "magnification": scene.magnification,
        "numbers": {k: v for k, v in scene.numbers.items()},
    }
    if cloud is not None:
        ok = np.isfinite(cloud.values)
        extras["map"] = {"quantity": cloud.quantity, "unit": cloud.unit,
                         "points": int(cloud.points.shape[0]),
                         "range": [float(cloud.values[ok].min()), float(cloud.values[ok].max())]
                         if ok.any() else None}
    return extras


def scene_graph(scene: StiffnessScene, meshes: RobotMeshes, cloud: MapCloud | None = None):
    """The ``trimesh.Scene`` of the module's nodes for ``scene`` drawn with ``meshes``."""
    import trimesh

    from .layers import reach

    length = reach(scene.robot)
    s = trimesh.Scene()
    _links(s, trimesh, "robot", scene.link_placements, meshes, style.ROBOT)
    _tip_frame(s, trimesh, scene.tip_placement, length)
    if scene.ellipsoid is not None:
        _ellipsoid(s, trimesh, scene.ellipsoid)
    _screws(s, trimesh, scene.eigenscrews, length)
    if scene.wrench is not None:
        _wrench(s, trimesh, scene.wrench, length)
    if scene.deformed_placements is not None:
        _links(s, trimesh, "deformed", scene.deformed_placements, meshes, style.DEFORMED)
    if cloud is not None:
        _cloud(s, trimesh, cloud)
    s.metadata.update(_json_safe(_extras(scene, meshes, cloud)))
    return s


def glb_bytes(scene: StiffnessScene, meshes: RobotMeshes, cloud: MapCloud | None = None) -> bytes:
    """The GLB file of :func:`scene_graph` as bytes."""
    return scene_graph(scene, meshes, cloud).export(file_type="glb")


def write_scene(scene: StiffnessScene, meshes: RobotMeshes, path: str | os.PathLike,
                cloud: MapCloud | None = None) -> Path:
    """Write the GLB file of ``scene`` to ``path`` atomically: the bytes go to a temporary file
    in the target's folder, renamed over ``path`` once complete (a failure leaves ``path`` as it
    was). Returns the path."""
    data = glb_bytes(scene, meshes, cloud)
    target = Path(path)
    tmp = target.with_name(f".{target.name[:100]}.{os.getpid()}.tmp")
    try:
        with open(tmp, "xb") as fh:
            fh.write(data)
        os.replace(tmp, target)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return target
