"""The one style of the package's figures: lazy matplotlib (Agg), titles, colour bars, saving.

matplotlib is optional (the ``plot`` extra) and slow to import: it is imported here, inside the
functions, only when a figure is drawn.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import AnalysisError

#: the figure's resolution when written (dots per inch)
DPI = 100
#: the colour map of every numeric colouring (perceptually uniform, readable in grey)
COLORMAP = "viridis"
#: line colours of the frames' x, y, z axes
AXIS_COLORS = ("tab:red", "tab:green", "tab:blue")


def require_matplotlib():
    """The ``matplotlib.pyplot`` module on the headless Agg backend, or an
    :class:`~stiffness_pin.errors.AnalysisError` saying how to install it."""
    try:
        import matplotlib
    except ImportError:
        raise AnalysisError("plots need matplotlib, which is not installed: pip install "
                            "'stiffness-pin[plot]' (or pip install matplotlib)") from None
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def format_load(wrench, frame: str | None = None) -> str:
    """``"[0, 0, -50, 0, 0, 0] N, N·m (world_aligned)"``; ``"no load"`` for a zero wrench."""
    w = np.asarray(wrench, dtype=float).ravel()
    if w.size == 0 or not np.any(w):
        return "no load"
    unit = "N, N·m" if w.size == 6 else "N"
    text = "[" + ", ".join(f"{x:.4g}" for x in w) + f"] {unit}"
    return text + (f" ({frame})" if frame else "")


#: the longest title line (characters): a 9-point line of the 8-inch figures fits in the axes
TITLE_WIDTH = 72


def title(robot: str, load: str, mapping_label: str, what: str = "") -> str:
    """The title of every figure: what it shows, then the robot, the load and the mapping
    (``mapping_label``: a mapping name, or several joined, e.g. ``"ct/cct"``); each line
    wrapped at :data:`TITLE_WIDTH` characters (a long tip name is not clipped)."""
    import textwrap

    lines = [*what.split("\n"), f"{robot}, load {load}, mapping {mapping_label.upper()}"]
    return "\n".join(textwrap.fill(line, TITLE_WIDTH, break_long_words=True,
                                    break_on_hyphens=False)
                     for line in lines if line)


def colorbar(fig, mappable, ax, label: str):
    """A colour bar labelled with the quantity and its unit."""
    cb = fig.colorbar(mappable, ax=ax, shrink=0.8, pad=0.08)
    cb.set_label(label)
    return cb


def finish(fig, path: str | Path | None):
    """Lay out ``fig``; write it as PNG to ``path`` when given. Returns ``fig``."""
    fig.tight_layout()
    if path is not None:
        fig.savefig(path, format="png", dpi=DPI)
    return fig


def set_equal_3d(ax, points: np.ndarray) -> None:
    """Equal scales on the three axes of a 3-D plot, around ``points`` (n, 3)."""
    lo, hi = points.min(axis=0), points.max(axis=0)
    centre, half = 0.5 * (lo + hi), 0.5 * float(max(np.max(hi - lo), 1e-9))
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(centre[2] - half, centre[2] + half)
    ax.set_box_aspect((1, 1, 1))
    ax.set(xlabel="x (m)", ylabel="y (m)", zlabel="z (m)")
