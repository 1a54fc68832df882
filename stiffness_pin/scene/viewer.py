"""The browser view of ``stiffness-pin view``: a viser server drawing a :class:`StiffnessScene`.

Pinocchio does the kinematics (:func:`stiffness_pin.scene.layers.stiffness_scene` gives every
link's placement); viser only draws. The robot's meshes (:func:`~.meshes.robot_meshes`) are
added once per link and moved on each update by setting their handles' ``position`` and
``wxyz``; the layers (tip frame, force-only compliance ellipsoid, eigenscrew axes, wrench arrow,
deformed ghost, map cloud) are handles updated in place. Every change of a joint slider, of the
wrench or of a layer toggle recomputes the scene and pushes it in one atomic batch; the time it
takes (the update latency) is shown in the panel.

The ellipsoid keeps the scale of the first scene (m per √(m/N)), so that a slider changes its
size as the compliance changes: semi-axes ``a_i = s √λ_i(C_tt)``, the deflection of the tool
point that stores the elastic energy ½ s² J, with λ_i the eigenvalues of the translational
block of the compliance at the tool point ([G] (32) CCT, or Table III with flexible links).

viser is imported by this module only, and this module only by the ``view`` command.
"""

from __future__ import annotations

import contextlib
import io
import threading
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..errors import StiffnessPinError
from ..options import SPACE_DIM, TASK_AXES
from ..textio import milli
from . import style
from .layers import MapCloud, StiffnessScene, reach, stiffness_scene
from .meshes import robot_meshes

#: the camera's vertical field of view (rad) and its direction from the robot: from the front
#: (+x of the base) and above, 25° to the side and 30° up
FOV = np.deg2rad(50.0)
AZIMUTH, ELEVATION = np.deg2rad(25.0), np.deg2rad(30.0)
#: the fraction of the canvas height the robot fills at first, and the canvas's width/height
FILL = 0.5
ASPECT = 1.4
#: the shift of the view's centre to the right, as a fraction of the canvas width
PANEL_SHIFT = 0.1
#: the decimals the wrench fields take (N, N·m): 1 mN, 1 mN·m
WRENCH_DIGITS = 3
#: one millisecond (s), for the latency shown
MS = 1e-3


@dataclass(frozen=True)
class ViewOptions:
    """The options of the view besides robot, q, k_theta and wrench: the load frame, the
    virtual-joint options of :func:`~.layers.stiffness_scene`, and a workspace map's
    :class:`~.layers.MapCloud` (or ``None``)."""

    wrench_frame: str = "world_aligned"
    links: dict | None = None
    passive: tuple[str, ...] = ()
    gravity: bool = False
    cloud: MapCloud | None = None


def pose(M: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(position, wxyz)`` of a (4, 4) placement, as viser's handles take them."""
    return np.asarray(M[:3, 3], dtype=float), rotation_wxyz(M[:3, :3])


def rotation_wxyz(R: np.ndarray) -> np.ndarray:
    """The unit quaternion ``(w, x, y, z)`` of a rotation matrix (Pinocchio's conversion)."""
    c = pin.Quaternion(np.asarray(R, dtype=float)).coeffs()  # (x, y, z, w)
    return np.array([c[3], c[0], c[1], c[2]])


def colours(values: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """RGB (N, 3) uint8 of ``values`` on the palette's colour map (:func:`.style.colormap`)
    between ``lo`` and ``hi``, on a logarithmic scale when both are positive (stiffnesses span
    decades)."""
    v = np.asarray(values, dtype=float)
    if lo > 0 and hi > lo:
        with np.errstate(invalid="ignore", divide="ignore"):
            return style.colormap(np.log(v), np.log(lo), np.log(hi))[:, :3]
    return style.colormap(v, lo, hi)[:, :3]


def rgb(colour) -> tuple[int, int, int]:
    """The RGB part of a palette colour (RGBA)."""
    return tuple(int(c) for c in colour[:3])


def camera(points: np.ndarray, fov: float = FOV) -> tuple[np.ndarray, np.ndarray]:
    """``(position, look_at)`` of a camera that sees ``points`` (N, 3) from the front and above,
    their extent on the image plane filling :data:`FILL` of the canvas height (or its width,
    :data:`ASPECT` times the height, for a wide robot): the visible height at distance d is
    2 d tan(fov/2), so d = size / (2 FILL tan(fov/2)), plus the depth in front of the centre;
    the view's centre is :data:`PANEL_SHIFT` of the canvas width right of the robot's."""
    lo, hi = points.min(axis=0), points.max(axis=0)
    centre = 0.5 * (lo + hi)
    back = np.array([np.cos(ELEVATION) * np.cos(AZIMUTH),
                     np.cos(ELEVATION) * np.sin(AZIMUTH), np.sin(ELEVATION)])
    right = np.cross([0.0, 0.0, 1.0], back)
    right /= np.linalg.norm(right)
    up = np.cross(back, right)
    P = points - centre
    size = max(float(np.ptp(P @ up)), float(np.ptp(P @ right)) / ASPECT, 1e-3)
    d = size / (2.0 * FILL * np.tan(fov / 2.0)) + max(float((P @ back).max()), 0.0)
    # viser's panel covers the right of the canvas: the robot's centre at 40 % of its width
    look_at = centre + PANEL_SHIFT * ASPECT * (size / FILL) * right
    return look_at + d * back, look_at


def _merged(meshes) -> tuple[np.ndarray, np.ndarray]:
    """One (vertices, faces) of a link's meshes (in the link frame)."""
    vertices, faces, offset = [], [], 0
    for m in meshes:
        v = np.asarray(m.vertices, dtype=np.float32)
        vertices.append(v)
        faces.append(np.asarray(m.faces, dtype=np.uint32) + offset)
        offset += len(v)
    return np.concatenate(vertices), np.concatenate(faces)


def _node(name: str) -> str:
    return name.replace("/", "_")


class StiffnessView:
    """The scene of one robot on a running ``viser.ViserServer``: meshes, layers, GUI.

    ``update()`` recomputes :func:`~.layers.stiffness_scene` at the current joint coordinates
    and wrench and moves the handles; the sliders, the wrench fields and the toggles call it.
    ``log`` receives the one-line notes (the meshes' source).
    """

    def __init__(self, server, robot, q, k_theta, wrench=None,
                 options: ViewOptions | None = None, log: Callable[[str], None] = print):
        options = ViewOptions() if options is None else options
        self.server, self.robot, self.k_theta, self.options = server, robot, k_theta, options
        self.log = log
        self.theta = np.array(robot.theta_from_configuration(q), dtype=float)
        self.space = robot.default_space
        self.wrench = None if wrench is None else np.asarray(wrench, dtype=float)
        self.latency: float | None = None  # seconds of the last update
        self.updates = 0
        self._state = threading.Lock()
        self._busy = self._dirty = False
        self.ellipsoid_scale = None
        first = self.compute()
        self.reach = reach(robot)
        self.ellipsoid_scale = None if first.ellipsoid is None else first.ellipsoid.scale
        self.port = server.get_port()
        meshes = robot_meshes(robot)
        log(meshes.note)
        with server.atomic():
            self._add_robot(meshes.meshes)
            self._add_layers()
            self._add_gui()
        self._set_camera(first)
        self.scene = first
        self.update()

    # -- building --------------------------------------------------------------------------

    def _add_robot(self, meshes: dict) -> None:
        scene = self.server.scene
        self.links, self.ghosts, self.corners = {}, {}, {}
        ghost = style.DEFORMED[3] / 255.0
        for link, parts in meshes.items():
            if not parts:
                continue
            v, f = _merged(parts)
            lo, hi = v.min(axis=0), v.max(axis=0)
            self.corners[link] = np.array([[x, y, z] for x in (lo[0], hi[0])
                                           for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
            self.links[link] = scene.add_mesh_simple(f"/robot/{_node(link)}", v, f,
                                                     color=rgb(style.ROBOT))
            self.ghosts[link] = scene.add_mesh_simple(
                f"/deformed/{_node(link)}", v, f, color=rgb(style.DEFORMED), opacity=ghost,
                cast_shadow=False, receive_shadow=False, visible=False)

    def _add_layers(self) -> None:
        scene, r = self.server.scene, self.reach
        self.tip = scene.add_frame("/tip_frame", axes_length=style.TIP_AXIS_LENGTH * r,
                                   axes_radius=style.THIN * r)
        self.ellipsoid = scene.add_icosphere("/stiffness_ellipsoid", 1.0, rgb(style.ELLIPSOID),
                                             subdivisions=3, cast_shadow=False,
                                             opacity=style.ELLIPSOID[3] / 255.0)
        self.screws = None
        self.screw_labels = [scene.add_label(f"/eigenscrew_{k}/label", "", visible=False,
                                             font_screen_scale=0.8) for k in range(6)]
        self.arrows = None
        self.cloud = None
        cloud = self.options.cloud
        if cloud is not None:
            values = cloud.values[np.isfinite(cloud.values)]
            lo, hi = (float(values.min()), float(values.max())) if values.size else (0.0, 1.0)
            self.cloud_range = (lo, hi)
            self.cloud = scene.add_point_cloud(
                "/map", np.asarray(cloud.points, dtype=np.float32),
                colours(cloud.values, lo, hi), point_size=0.01 * r, point_shape="circle")

    def _add_gui(self) -> None:
        gui = self.server.gui
        self.panel = gui.add_markdown("computing …")
        with gui.add_folder("Joints"):
            self.sliders = self._joint_sliders(gui)
        with gui.add_folder("Wrench (N, N·m; " + self.options.wrench_frame + ")"):
            w = np.zeros(SPACE_DIM[self.space]) if self.wrench is None else self.wrench
            force = np.zeros(3)
            if self.space == "se3":
                force = w[:3]
            else:
                for axis, value in zip(TASK_AXES[self.space], w, strict=True):
                    force["xyz".index(axis)] = value
            self.force = gui.add_vector3("force", tuple(force), step=1.0)
            self.moment = gui.add_vector3("moment", tuple(w[3:6]) if self.space == "se3"
                                          else (0.0, 0.0, 0.0), step=0.1,
                                          disabled=self.space != "se3")
            for h in (self.force, self.moment):
                # viser's precision follows the step (1 N: whole newtons, 12.5 typed became 12):
                # the arrows keep their step, the fields take WRENCH_DIGITS decimals
                h.precision = WRENCH_DIGITS
                h.on_update(lambda _: self._wrench_changed())
        with gui.add_folder("Layers"):
            self.toggles = {name: gui.add_checkbox(label, True) for name, label in (
                ("tip", "tip frame"), ("ellipsoid", "compliance ellipsoid"),
                ("screws", "eigenscrew axes"), ("wrench", "wrench arrow"),
                ("deformed", "deformed arm (ghost)"))}
            if self.cloud is not None:
                self.toggles["map"] = gui.add_checkbox(
                    f"map cloud ({self.options.cloud.quantity})", True)
            for h in self.toggles.values():
                h.on_update(lambda _: self.request())
        if self.cloud is not None:
            gui.add_html(self._colour_bar())

    def _joint_sliders(self, gui) -> list:
        lo, hi = self.robot.angle_limits()
        sliders = []
        for i, name in enumerate(self.robot.joint_names):
            a = lo[i] if np.isfinite(lo[i]) else -np.pi
            b = hi[i] if np.isfinite(hi[i]) else np.pi
            value = float(np.clip(self.theta[i], a, b))
            s = gui.add_slider(name, float(a), float(b), step=float((b - a) / 1000),
                               initial_value=value)
            s.on_update(lambda event, i=i: self.set_joint(i, event.target.value))
            sliders.append(s)
        for name, value in self.robot.locked.items():
            gui.add_slider(f"{name} (locked)", value - 1.0, value + 1.0, step=0.001,
                           initial_value=value, disabled=True)
        return sliders

    def _colour_bar(self) -> str:
        lo, hi = self.cloud_range
        stops = ", ".join(f"rgb({r},{g},{b})" for r, g, b in
                          colours(np.geomspace(lo, hi, 9) if lo > 0 else np.linspace(lo, hi, 9),
                                  lo, hi))
        c = self.options.cloud
        return (f'<div style="font-size:0.8em">{c.quantity} of the map ({c.unit}, log scale)'
                f'<div style="height:12px;background:linear-gradient(to right, {stops})"></div>'
                f'<div style="display:flex;justify-content:space-between"><span>{lo:.3g}'
                f'</span><span>{hi:.3g}</span></div></div>')

    def _set_camera(self, scene: StiffnessScene) -> None:
        points = [scene.tip_placement[:3, 3][None, :]]
        if self.options.cloud is not None:  # a map's tip points are framed with the robot
            points.append(np.asarray(self.options.cloud.points, dtype=float).reshape(-1, 3))
        for link, M in scene.link_placements.items():
            corners = self.corners.get(link)
            points.append(M[:3, 3][None, :] if corners is None
                          else corners @ M[:3, :3].T + M[:3, 3])
        points = np.concatenate(points)
        position, look_at = camera(points)
        cam = self.server.initial_camera
        cam.fov = float(FOV)
        cam.look_at = tuple(look_at)
        cam.position = tuple(position)
        cam.up = (0.0, 0.0, 1.0)

    # -- updating --------------------------------------------------------------------------

    def set_joint(self, index: int, value: float) -> None:
        """A slider moved: joint ``index`` (velocity coordinate) at ``value``, then update."""
        self.theta[index] = value
        self.request()

    def set_wrench(self, wrench) -> None:
        """The wrench changed (``[f; m]`` on se3, the task force otherwise, in the command's
        wrench frame; ``None`` or zero: no load), then update."""
        w = None if wrench is None else np.asarray(wrench, dtype=float)
        self.wrench = None if w is None or not np.any(w) else w
        self.request()

    def _wrench_changed(self) -> None:
        f, m = np.asarray(self.force.value, dtype=float), np.asarray(self.moment.value, dtype=float)
        if self.space == "se3":
            self.set_wrench(np.concatenate([f, m]))
        else:
            self.set_wrench(np.array([f["xyz".index(a)] for a in TASK_AXES[self.space]]))

    def request(self) -> None:
        """Update now, or once more after the update under way (changes arriving while one
        runs are folded into one more update: a dragged slider does not queue them all)."""
        with self._state:
            self._dirty = True
            if self._busy:
                return
            self._busy = True
        try:
            while True:
                with self._state:
                    if not self._dirty:
                        return
                    self._dirty = False
                self.update()
        finally:
            with self._state:
                self._busy = False

    def compute(self) -> StiffnessScene:
        """:func:`~.layers.stiffness_scene` at the current joint coordinates and wrench."""
        o = self.options
        return stiffness_scene(self.robot, self.robot.configuration_from_theta(self.theta),
                               self.k_theta, self.wrench, wrench_frame=o.wrench_frame,
                               links=o.links, passive=o.passive, gravity=o.gravity,
                               ellipsoid_scale=self.ellipsoid_scale)

    def update(self) -> float:
        """Recompute the scene and move every handle; returns the latency (s), also shown."""
        t0 = time.perf_counter()
        try:
            scene = self.compute()
        except StiffnessPinError as exc:
            self.panel.content = f"**cannot compute here:** {exc}"
            return time.perf_counter() - t0
        t1 = time.perf_counter()
        with self.server.atomic():
            self._draw(scene)
        self.server.flush()
        t2 = time.perf_counter()
        self.latency, self.updates = t2 - t0, self.updates + 1
        self.scene = scene
        self.panel.content = self._numbers(scene, t1 - t0, t2 - t1)
        return self.latency

    def _draw(self, scene: StiffnessScene) -> None:
        on = {name: bool(h.value) for name, h in self.toggles.items()}
        for link, h in self.links.items():
            M = scene.link_placements.get(link)
            if M is not None:
                h.position, h.wxyz = pose(M)
        deformed = scene.deformed_placements if on["deformed"] else None
        for link, h in self.ghosts.items():
            M = None if deformed is None else deformed.get(link)
            if M is not None:
                h.position, h.wxyz = pose(M)
            h.visible = M is not None
        self.tip.position, self.tip.wxyz = pose(scene.tip_placement)
        self.tip.visible = on["tip"]
        e = scene.ellipsoid
        if e is not None:
            self.ellipsoid.position = tuple(e.center)
            self.ellipsoid.wxyz = rotation_wxyz(e.rotation)
            self.ellipsoid.scale = tuple(float(a) for a in np.maximum(e.semi_axes, 1e-6))
        self.ellipsoid.visible = on["ellipsoid"] and e is not None
        self._draw_screws(scene, on["screws"])
        self._draw_wrench(scene, on["wrench"])
        if self.cloud is not None:
            self.cloud.visible = on["map"]

    def _draw_screws(self, scene: StiffnessScene, visible: bool) -> None:
        half = 0.5 * style.SCREW_LENGTH * self.reach
        segments, colors = [], []
        for k, label in enumerate(self.screw_labels):
            s = scene.eigenscrews[k] if k < len(scene.eigenscrews) else None
            label.visible = visible and s is not None
            if s is None:
                continue
            p, d = np.asarray(s.point, dtype=float), np.asarray(s.direction, dtype=float)
            colour = rgb(style.SCREW_NEGATIVE if s.pitch < 0 else style.SCREW_POSITIVE)
            segments.append([p - half * d, p + half * d])
            colors.append([colour, colour])
            pitch = "∞ (translation)" if not np.isfinite(s.pitch) else f"{s.pitch:.3g} m/rad"
            label.text = f"screw {k}: pitch {pitch}"
            label.position = tuple(p + half * d)
        if segments:
            self.screws = self.server.scene.add_line_segments(
                "/eigenscrews", np.array(segments, dtype=np.float32),
                np.array(colors, dtype=np.uint8), thickness=0.004 * self.reach, visible=visible)
        elif self.screws is not None:
            self.screws.visible = False

    def _draw_wrench(self, scene: StiffnessScene, visible: bool) -> None:
        w = scene.wrench
        if w is None:
            if self.arrows is not None:
                self.arrows.visible = False
            return
        force, moment = np.asarray(w.force, dtype=float), np.asarray(w.moment, dtype=float)
        p = np.asarray(w.point, dtype=float)
        points, colors = [], []
        for vector, colour in ((force, rgb(style.WRENCH)), (moment, rgb(style.MOMENT))):
            n = float(np.linalg.norm(vector))
            if n > 0:  # each arrow of a fixed length (style): the panel gives the values
                points.append([p, p + style.ARROW_LENGTH * self.reach * vector / n])
                colors.append(colour)
        if not points:
            return
        r = self.reach
        self.arrows = self.server.scene.add_arrows(
            "/wrench", np.array(points, dtype=np.float32), np.array(colors, dtype=np.uint8),
            shaft_radius=0.006 * r, head_radius=0.016 * r, head_length=0.04 * r,
            visible=visible)

    def _numbers(self, scene: StiffnessScene, compute: float, draw: float) -> str:
        n = scene.numbers
        lines = [f"**{self.robot.name}** ({n.get('space', self.space)}), "
                 f"{n.get('equation', '')}"]
        k = n.get("principal_stiffnesses")
        lines.append("principal stiffnesses (force only, N/m): " + (
            ", ".join(f"{float(v):.4g}" for v in k) if k else "none at this pose (singular)"))
        if "condition_number" in n:
            lines.append(f"cond({n.get('jacobian', 'J')}) = {float(n['condition_number']):.4g}")
        lines.append(self._load_line())
        d = n.get("deflection")
        if d is not None:
            d = np.asarray(d, dtype=float)
            t = milli(d[:3])
            what = ("wrench and link weights" if self.options.gravity and self.wrench is not None
                    else "link weights" if self.options.gravity else "wrench")
            text = (f"tip deflection (static equilibrium under the {what}): "
                    f"{float(np.linalg.norm(t)):.4g} mm")
            if d.size == 6:
                text += f", {float(np.linalg.norm(milli(d[3:]))):.4g} mrad"
            lines.append(text)
        e = scene.ellipsoid
        if e is not None:
            lines.append(f"ellipsoid: semi-axes = {e.scale:.3g} m/√(m/N) × √λ(C_tt) = "
                         + ", ".join(f"{a:.1f}" for a in milli(e.semi_axes)) + " mm")
        if scene.deformed_placements is not None:
            lines.append(f"deformed arm: deflection × {scene.magnification:.3g}")
        if self.cloud is not None:
            lo, hi = self.cloud_range
            c = self.options.cloud
            lines.append(f"map: {len(c.values)} tip points, {c.quantity} {lo:.3g} … {hi:.3g} "
                         f"{c.unit}")
        if n.get("note"):
            lines.append(f"note: {n['note']}")
        lines.append(f"update: {(compute + draw) / MS:.1f} ms (stiffness {compute / MS:.1f} ms, "
                     f"drawing {draw / MS:.1f} ms)")
        return "  \n".join(lines)

    def _load_line(self) -> str:
        """The load the scene was computed with, as applied (the fields' values as read)."""
        frame = self.options.wrench_frame
        if self.wrench is None:
            return f"wrench: none ({frame})"
        w = ", ".join(f"{float(v):.6g}" for v in self.wrench[:3])
        if self.space != "se3":
            return f"wrench: f = [{w}] N ({', '.join(TASK_AXES[self.space])}; {frame})"
        m = ", ".join(f"{float(v):.6g}" for v in self.wrench[3:])
        return f"wrench: f = [{w}] N, m = [{m}] N·m ({frame})"

    def close(self) -> None:
        """Stop the server (quietly: viser prints to standard output)."""
        with contextlib.redirect_stdout(io.StringIO()):
            self.server.stop()


def start_server(host: str, port: int):
    """A ``viser.ViserServer`` on ``host:port`` (its banner kept off standard output; the
    websockets library's log of a connection that is not a browser's, a port probe, kept off
    standard error: it is a traceback, not the user's error)."""
    import logging

    import viser

    quiet = logging.getLogger("websockets")
    quiet.addHandler(logging.NullHandler())
    quiet.propagate = False

    with contextlib.redirect_stdout(io.StringIO()):
        server = viser.ViserServer(host=host, port=port, verbose=False)
    return server


@contextlib.contextmanager
def serve(robot, q, k_theta, wrench, host: str, port: int, options: ViewOptions | None = None,
          log: Callable[[str], None] = print) -> Iterator[StiffnessView]:
    """A running view (server and scene) for the time of the ``with`` block; the server is
    stopped on the way out (a signal included). ``view.port`` is the port bound."""
    server = start_server(host, port)
    try:
        view = StiffnessView(server, robot, q, k_theta, wrench, options, log)
        yield view
    finally:
        with contextlib.redirect_stdout(io.StringIO()):
            server.stop()
