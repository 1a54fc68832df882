"""The stiffness at one configuration in 3-D: the arm's frames, the force-only translational
stiffness ellipsoid at the tip and the eigenscrew axes, all in world coordinates."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin

from ..robot import Robot
from .style import AXIS_COLORS, COLORMAP, colorbar, finish, require_matplotlib, set_equal_3d, title


def chain_placements(robot: Robot, q) -> list[pin.SE3]:
    """World placements (Pinocchio's ``oMi`` / ``oMf``) of the universe, of every joint from the
    root to the tip, and of the tip frame, in that order."""
    model, data = robot.model, robot.data
    pin.forwardKinematics(model, data, np.asarray(q, dtype=float))
    tip = pin.updateFramePlacement(model, data, robot.tip_id)
    chain, j = [], model.frames[robot.tip_id].parentJoint
    while j > 0:
        chain.append(j)
        j = model.parents[j]
    return [pin.SE3.Identity()] + [data.oMi[j].copy() for j in reversed(chain)] + [tip.copy()]


def to_world(frame: str, rotation: np.ndarray, tip: np.ndarray, points=None, directions=None):
    """Points and directions given in the axes of ``frame`` as world ones: body axes turn with
    the tip rotation and body / world_aligned points are relative to the tip; spatial ones are
    already in the world (relative to its origin)."""
    R = rotation if frame == "body" else np.eye(3)
    origin = np.zeros(3) if frame == "spatial" else tip
    P = None if points is None else origin + np.asarray(points) @ R.T
    D = None if directions is None else np.asarray(directions) @ R.T
    return P, D


def _frames(ax, placements: list[pin.SE3], length: float) -> np.ndarray:
    pts = np.array([M.translation for M in placements])
    ax.plot(*pts.T, "-o", color="0.35", lw=2, ms=3, gid="links", label="joints → tip")
    for k, M in enumerate(placements):
        for a in range(3):
            end = M.translation + length * M.rotation[:, a]
            ax.plot(*np.column_stack([M.translation, end]), color=AXIS_COLORS[a], lw=1,
                    gid=f"frame {k} axis {'xyz'[a]}")
    return pts


#: the ratio of the principal stiffnesses above which the semi-axes are drawn on a log scale
LOG_RATIO = 10.0


def semi_axes(stiffnesses, length: float) -> tuple[np.ndarray, str]:
    """The drawn semi-axes (m) of the ellipsoid, the largest ``length``, and the scale in words.

    Proportional to the stiffnesses (``length / k_max`` m per N/m) while ``k_max / k_min`` is at
    most :data:`LOG_RATIO`; beyond, a needle would hide the soft directions, so the semi-axes
    are ``length · (1 + log10(k_i / k_min)) / (1 + log10(k_max / k_min))``: a log scale where
    each decade adds the same length (stated in the title).
    """
    k = np.abs(np.asarray(stiffnesses, dtype=float))
    k_max, k_min = float(k.max()), float(k.min())
    if k_min > 0 and k_max / k_min > LOG_RATIO:
        decades = np.log10(k / k_min)
        a = length * (1 + decades) / (1 + np.log10(k_max / k_min))
        return a, (f"log scale: semi-axis {a.min():.3g} m at k_min = {k_min:.3g} N/m, "
                   f"+{length / (1 + np.log10(k_max / k_min)):.3g} m per decade")
    return length * k / k_max, f"semi-axis {length / k_max:.3g} m per N/m"


def _ellipsoid(fig, ax, tip, stiffnesses, directions, axes_m) -> None:
    """Semi-axes ``axes_m`` (m) along ``u_i`` (:func:`semi_axes`); the surface coloured by the
    stiffness ``|K u|`` (N/m) of its direction, ``K = U diag(k) Uᵀ`` the symmetric force-only
    stiffness."""
    import matplotlib as mpl

    u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 40), np.linspace(0, np.pi, 20))
    sphere = np.stack([np.cos(u) * np.sin(v), np.sin(u) * np.sin(v), np.cos(v)], axis=-1)
    K = directions @ np.diag(stiffnesses) @ directions.T
    mag = np.linalg.norm(sphere @ K.T, axis=-1)  # |K u| for every unit u (K symmetric)
    norm = mpl.colors.Normalize(vmin=float(stiffnesses.min()), vmax=float(stiffnesses.max()))
    cmap = mpl.colormaps[COLORMAP]
    shape = directions @ np.diag(axes_m) @ directions.T
    surf = tip + sphere @ shape.T
    ax.plot_surface(*np.moveaxis(surf, -1, 0), facecolors=cmap(norm(mag)), alpha=0.35,
                    linewidth=0, shade=False, gid="ellipsoid")
    for i in range(3):
        half = axes_m[i] * directions[:, i]
        ax.plot(*np.column_stack([tip - half, tip + half]), color="k", lw=1.5,
                gid=f"principal axis {i}")
    sm = mpl.cm.ScalarMappable(norm=norm, cmap=cmap)
    colorbar(fig, sm, ax, "force-only stiffness |(C_tt)⁻¹ u| (N/m)")


def plot_stiffness(robot: Robot, q, principal_stiffnesses, principal_directions, *,
                   frame: str = "body", screw_points=None, screw_directions=None,
                   screw_pitches=None, mapping: str = "cct", load: str = "no load",
                   path: str | Path | None = None, scale: float | None = None):
    """The arm at ``q`` (links and joint frames from Pinocchio's placements, x/y/z in red, green,
    blue), the force-only stiffness ellipsoid at the tip (semi-axes ``scale · k_i`` along the
    principal directions, given in the axes of ``frame``; default ``scale``: the largest
    semi-axis is a third of the arm's extent, on a log scale when the stiffnesses differ by more
    than :data:`LOG_RATIO`, :func:`semi_axes`) and, when given, the eigenscrew axes (points and
    directions in the frame of K, as :func:`stiffness_pin.eigenscrews` returns them), each drawn
    over the arm's extent around its point nearest the tip. Returns the figure; ``path``: PNG."""
    plt = require_matplotlib()
    placements = chain_placements(robot, q)
    tip_M = placements[-1]
    k = np.asarray(principal_stiffnesses, dtype=float)
    _, U = to_world(frame, tip_M.rotation, tip_M.translation,
                    directions=np.asarray(principal_directions, dtype=float).T)
    fig = plt.figure(figsize=(8, 7))
    ax = fig.add_subplot(projection="3d")
    pts = np.array([M.translation for M in placements])
    extent = max(float(np.ptp(pts, axis=0).max()), 0.1)
    _frames(ax, placements, 0.08 * extent)
    if scale is None:
        axes_m, scale_words = semi_axes(k, extent / 3)
    else:
        axes_m, scale_words = float(scale) * k, f"semi-axis {float(scale):.3g} m per N/m"
    _ellipsoid(fig, ax, tip_M.translation, k, U.T, axes_m)
    drawn = [pts, tip_M.translation + axes_m.max() * np.eye(3),
             tip_M.translation - axes_m.max() * np.eye(3)]
    if screw_points is not None:
        P, D = to_world(frame, tip_M.rotation, tip_M.translation, screw_points, screw_directions)
        colors = plt.get_cmap("tab10").colors
        for i in range(P.shape[0]):
            c = P[i] + ((tip_M.translation - P[i]) @ D[i]) * D[i]
            seg = np.column_stack([c - 0.4 * extent * D[i], c + 0.4 * extent * D[i]])
            ax.plot(*seg, color=colors[i % 10], lw=1.2, ls="--", gid=f"eigenscrew {i}",
                    label=f"eigenscrew {i + 1}, pitch {screw_pitches[i]:.3g} m/rad")
            drawn.append(seg.T)
    set_equal_3d(ax, np.vstack(drawn))
    ax.legend(fontsize=7, loc="upper left")
    what = (f"tip {robot.tip}: frames, force-only stiffness ellipsoid ({scale_words})"
            + (", eigenscrews" if screw_points is not None else ""))
    if frame == "spatial":  # its translational block is the world origin's, drawn at the tip
        what += "\nspatial frame: the ellipsoid is the world origin's stiffness"
    ax.set_title(title(robot.name, load, mapping, what), fontsize=9)
    return finish(fig, path)
