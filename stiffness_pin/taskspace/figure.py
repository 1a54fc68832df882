"""The figure of a path study: the deflection along the path for the three strategies, and the
chosen rotation φ about the free axis (matplotlib, the ``plot`` extra; no pyplot state)."""

from __future__ import annotations

import numpy as np

from ..textio import milli

#: the strategies' colours and labels
STYLE = {"fixed": ("tab:red", "fixed φ = 0"), "pointwise": ("tab:orange", "pointwise best φ"),
         "planned": ("tab:blue", "planned (dynamic programme)")}


def plot_path(result, path, *, title: str = "") -> None:
    """Write the figure of ``result`` (a :class:`~.path.PathStiffness`) to ``path`` (PNG).

    Top: the deflection norm (mm) at every point for each strategy; bottom: φ (degrees).
    """
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8.0, 5.5), dpi=110)
    top, bottom = fig.subplots(2, 1, sharex=True)
    for name, s in result.strategies.items():
        color, label = STYLE[name]
        d = milli(np.linalg.norm(s.deflection, axis=1))
        top.plot(d, color=color, label=f"{label}: max {np.nanmax(d):.3g} mm, mean "
                 f"{np.nanmean(d):.3g} mm", lw=1.6)
        bottom.plot(np.degrees(s.phi), ".", color=color, ms=3.5, label=label)
    top.set_ylabel("deflection (mm)")
    top.legend(fontsize=8, loc="upper right")
    top.grid(alpha=0.3)
    if title:
        top.set_title(title, fontsize=10)
    bottom.set_ylabel("φ about the tool axis (deg)")
    bottom.set_xlabel("path point")
    bottom.set_ylim(-185, 185)
    bottom.set_yticks([-180, -90, 0, 90, 180])
    bottom.grid(alpha=0.3)
    fig.tight_layout()
    with open(path, "wb") as fh:
        fig.savefig(fh, format="png")


__all__ = ["plot_path"]
