"""The worked example: a rounded rectangle milled on a vertical plane in front of the robot.

A 200 × 100 mm contour with 10 mm corner radii, sampled every 5 mm of arc length (the nearest
whole number of equal steps), on a vertical plane facing the robot; the tool's z axis (the
spindle) is normal to the plane, pointing into the workpiece, and free (the cut does not depend on
the spindle's rotation about its axis). The force on the tool is the workpiece's reaction: 200 N
against the feed (tangent to the path) and 100 N along the tool axis, pushing the tool back.

The spindle is mounted at 90° to the flange (a TCP turned by π/2 about the flange's y axis, offset
along the flange axis), as on machining cells: turning about the spindle axis then moves the
whole wrist, which is the redundancy the posture optimisation uses.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInputError
from ..robot import Robot, load_robot

#: the example's contour and load (m, N)
WIDTH, HEIGHT, RADIUS, STEP = 0.200, 0.100, 0.010, 0.005
CUTTING_FORCE, AXIAL_FORCE = 200.0, 100.0


@dataclass(frozen=True)
class MachiningSetup:
    """Where the contour is milled by one robot: the catalog ``robot``, its spindle ``tcp``
    (x, y, z, roll, pitch, yaw; m, rad, from the tip frame), the contour's ``center`` (m, world),
    the plane's ``normal`` (the tool z, into the workpiece) and ``up`` (in the plane), the
    contour's ``width``, ``height``, corner ``radius``, the ``step`` of arc length, the
    ``cutting_force`` (tangent) and ``axial_force`` (along the tool axis), N, and the tool's x
    axis at φ = 0 (``tool_x``, in the plane; default ``−up``)."""

    robot: str
    tcp: tuple[float, ...]
    center: tuple[float, float, float]
    normal: tuple[float, float, float] = (1.0, 0.0, 0.0)
    up: tuple[float, float, float] = (0.0, 0.0, 1.0)
    width: float = WIDTH
    height: float = HEIGHT
    radius: float = RADIUS
    step: float = STEP
    cutting_force: float = CUTTING_FORCE
    axial_force: float = AXIAL_FORCE
    tool_x: tuple[float, float, float] | None = None

    def load(self) -> Robot:
        """The robot with its spindle TCP."""
        return load_robot(self.robot, tcp=list(self.tcp))

    def path(self) -> tuple[np.ndarray, np.ndarray]:
        """``(poses (N, 4, 4), forces (N, 3))`` of the contour (world frame, N)."""
        points, tangents = rectangle_contour(self.center, width=self.width, height=self.height,
                                             radius=self.radius, step=self.step,
                                             normal=self.normal, up=self.up)
        n = _unit(self.normal)
        x = -_unit(self.up) if self.tool_x is None else _unit(self.tool_x)
        R = np.column_stack([x, np.cross(n, x), n])
        poses = np.tile(np.eye(4), (points.shape[0], 1, 1))
        poses[:, :3, :3] = R
        poses[:, :3, 3] = points
        forces = -self.cutting_force * tangents - self.axial_force * n
        return poses, forces


#: the setups of the worked example, by catalog name
SETUPS = {
    "ur5": MachiningSetup("ur5", (0.0, 0.0, 0.10, 0.0, np.pi / 2, 0.0), (0.50, 0.10, 0.30)),
    "industrial-6r": MachiningSetup("industrial-6r", (0.0, 0.0, 0.20, 0.0, np.pi / 2, 0.0),
                                    (1.00, 0.10, 0.70), tool_x=(0.0, 0.0, 1.0)),
}


def machining_setup(name: str = "ur5") -> MachiningSetup:
    """The worked example's setup for the catalog robot ``name`` (:data:`SETUPS`)."""
    if name not in SETUPS:
        raise InvalidInputError(f"name: the worked example is set up for {', '.join(SETUPS)}; "
                                f"got {name!r}")
    return SETUPS[name]


def _unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def _segments(W: float, H: float, r: float) -> list[tuple]:
    """The rounded rectangle's pieces in plane coordinates (a, b), counter-clockwise from the
    bottom edge: ``("line", start, end)`` or ``("arc", center, angle0)`` (a quarter turn)."""
    a, b = W - r, H - r
    return [("line", (-a, -H), (a, -H)), ("arc", (a, -b), -np.pi / 2),
            ("line", (W, -b), (W, b)), ("arc", (a, b), 0.0),
            ("line", (a, H), (-a, H)), ("arc", (-a, b), np.pi / 2),
            ("line", (-W, b), (-W, -b)), ("arc", (-a, -b), np.pi)]


def _piece(seg, r: float, t: float) -> tuple[np.ndarray, np.ndarray]:
    """Point and unit tangent at the fraction ``t`` of a piece."""
    if seg[0] == "line":
        p0, p1 = np.asarray(seg[1]), np.asarray(seg[2])
        return p0 + t * (p1 - p0), (p1 - p0) / np.linalg.norm(p1 - p0)
    angle = seg[2] + t * np.pi / 2
    c = np.asarray(seg[1])
    return c + r * np.array([np.cos(angle), np.sin(angle)]), np.array([-np.sin(angle),
                                                                        np.cos(angle)])


def rectangle_contour(center, *, width: float = WIDTH, height: float = HEIGHT,
                      radius: float = RADIUS, step: float = STEP, normal=(1.0, 0.0, 0.0),
                      up=(0.0, 0.0, 1.0)) -> tuple[np.ndarray, np.ndarray]:
    """Points and unit tangents of a closed rounded rectangle, equally spaced in arc length.

    Parameters
    ----------
    center
        The rectangle's centre (m, world).
    width, height, radius, step
        Its size along ``up × normal`` and ``up``, the corner radius and the spacing (m); the
        spacing is the perimeter divided by the nearest whole number of steps.
    normal, up
        The plane's normal and its vertical direction (world axes).

    Returns
    -------
    tuple
        ``(points (N, 3), tangents (N, 3))``, counter-clockwise about ``normal`` seen from its
        tip, starting at the left end of the bottom edge.
    """
    if not 0 <= radius <= min(width, height) / 2 or not step > 0:
        raise InvalidInputError("rectangle_contour: needs 0 <= radius <= min(width, height)/2 "
                                "and step > 0")
    n, v = _unit(normal), _unit(up)
    u = np.cross(v, n)
    segs = _segments(width / 2, height / 2, radius)
    lengths = np.array([width - 2 * radius, np.pi * radius / 2, height - 2 * radius,
                        np.pi * radius / 2] * 2)
    total = lengths.sum()
    count = max(4, int(round(total / step)))
    edges = np.r_[0.0, np.cumsum(lengths)]
    points, tangents = [], []
    for s in np.arange(count) * total / count:
        k = min(int(np.searchsorted(edges, s, side="right")) - 1, len(segs) - 1)
        while lengths[k] == 0:
            k += 1
        p, t = _piece(segs[k], radius, (s - edges[k]) / lengths[k])
        points.append(np.asarray(center, dtype=float) + p[0] * u + p[1] * v)
        tangents.append(t[0] * u + t[1] * v)
    return np.array(points), np.array(tangents)


def machining_example(name: str = "ur5", *, samples: int = 12, smoothness: float | None = None,
                      compensate: bool = False, progress=None):
    """The worked example on the catalog robot ``name``: :func:`.path.path_stiffness` of its
    setup's contour with the free spindle axis, the nominal joint stiffness, the three
    strategies.

    Returns
    -------
    tuple
        ``(setup, robot with its TCP, PathStiffness)``.
    """
    from .path import path_stiffness

    setup = machining_setup(name)
    arm = setup.load()
    poses, forces = setup.path()
    result = path_stiffness(arm, poses, arm.nominal_stiffness, forces, free_axis="z",
                            samples=samples, smoothness=smoothness, compensate=compensate,
                            progress=progress)
    return setup, arm, result


__all__ = ["SETUPS", "MachiningSetup", "machining_example", "machining_setup",
           "rectangle_contour"]
