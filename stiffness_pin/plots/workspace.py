"""The workspace map as a figure: tip positions coloured by ``k_min`` or by the deflection, the
softest samples marked; over a grid of two joints, a heat map over the grid."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .style import COLORMAP, colorbar, finish, format_load, require_matplotlib, set_equal_3d, title

#: what ``color=`` may colour by: the map's attribute and the colour bar's label
COLORS = {"k_min": ("k_min", "k_min, force-only smallest stiffness (N/m)"),
          "deflection": ("deflection_mm", "tip deflection |δp| (mm)")}
#: how many of the softest samples are marked
SOFTEST = 5


def softest_samples(k_min: np.ndarray, count: int = SOFTEST) -> np.ndarray:
    """Indices of the ``count`` smallest finite ``k_min`` values, softest first."""
    idx = np.flatnonzero(np.isfinite(k_min))
    return idx[np.argsort(k_min[idx], kind="stable")[:count]]


def plot_workspace_map(wmap, color: str = "k_min", path: str | Path | None = None, *,
                       grid=None):
    """``wmap``: a :class:`~stiffness_pin.workspace.WorkspaceMap`. ``color``: ``"k_min"`` (N/m)
    or ``"deflection"`` (mm). Without ``grid``: the regular samples' tip positions in 3-D
    coloured by it, the :data:`SOFTEST` smallest ``k_min`` marked. ``grid``: two
    ``(joint name, values[, unit])`` tuples of the grid the map was evaluated on (first
    slowest): a heat map over the two joints, the softest cell marked. Returns the figure;
    ``path``: PNG."""
    plt = require_matplotlib()
    if color not in COLORS:
        from ..errors import InvalidInputError

        raise InvalidInputError(f"color must be one of {', '.join(COLORS)}; got {color!r}")
    attr, label = COLORS[color]
    values = np.asarray(getattr(wmap, attr), dtype=float)
    load = format_load(wmap.wrench_given, wmap.wrench_frame)
    soft = softest_samples(wmap.k_min)
    if grid is not None:
        fig = _heat_map(plt, wmap, values, label, grid, soft)
        what = f"grid over {grid[0][0]} × {grid[1][0]}, {label.split(',')[0]}"
    else:
        fig = _scatter(plt, wmap, values, label, soft)
        what = f"{wmap.n} samples ({int(np.sum(wmap.singular))} singular, not shown)"
    fig.axes[0].set_title(title(wmap.robot, load, wmap.mapping, what), fontsize=9)
    return finish(fig, path)


def _scatter(plt, wmap, values, label, soft):
    ok = ~np.asarray(wmap.singular) & np.isfinite(values)
    p = np.asarray(wmap.tip_position)
    fig = plt.figure(figsize=(8, 6.5))
    ax = fig.add_subplot(projection="3d")
    sc = ax.scatter(*p[ok].T, c=values[ok], cmap=COLORMAP, s=6, depthshade=False, gid="samples")
    ax.scatter(*p[soft].T, marker="x", color="red", s=60, linewidths=2, depthshade=False,
               gid="softest", label=f"the {len(soft)} smallest k_min")
    ax.legend(fontsize=8, loc="upper left")
    set_equal_3d(ax, p[ok] if ok.any() else p)
    colorbar(fig, sc, ax, label)
    return fig


def _heat_map(plt, wmap, values, label, grid, soft):
    (name0, v0, *unit0), (name1, v1, *unit1) = grid
    v0, v1 = np.asarray(v0, dtype=float), np.asarray(v1, dtype=float)
    if v0.size * v1.size != wmap.n:
        from ..errors import InvalidInputError

        raise InvalidInputError(f"grid of {v0.size} × {v1.size} values does not match the map's "
                                f"{wmap.n} samples")
    Z = np.where(np.asarray(wmap.singular), np.nan, values).reshape(v0.size, v1.size)
    fig, ax = plt.subplots(figsize=(7.5, 5.5))
    # x: the second (fastest) joint, y: the first; NaN cells (singular) are left blank
    mesh = ax.pcolormesh(v1, v0, Z, cmap=COLORMAP, shading="nearest", gid="heatmap")
    if len(soft):
        i, j = np.unravel_index(soft[0], Z.shape)
        ax.plot(v1[j], v0[i], "x", color="red", ms=12, mew=2, gid="softest",
                label=f"smallest k_min, {wmap.k_min[soft[0]]:.4g} N/m")
        ax.legend(fontsize=8)
    ax.set(xlabel=f"{name1} ({(unit1 or ['rad'])[0]})",
           ylabel=f"{name0} ({(unit0 or ['rad'])[0]})")
    colorbar(fig, mesh, ax, label)
    return fig
