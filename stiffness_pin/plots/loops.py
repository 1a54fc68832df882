"""The closed-path figure ([G] Figs. 5, 7 and 8): a force component and the work against α."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .style import finish, require_matplotlib, title

#: line styles of the joint-space work, one per distinct joint stiffness
JOINT_WORK_STYLES = ("--", ":", "-.", (0, (6, 2, 1, 2, 1, 2)))


def plot_loops(results: dict, component: int, component_name: str, path: str | Path | None = None,
               *, fig8: dict | None = None, load: str = ""):
    """Force component ``component`` (named ``component_name``: fx … mz) and the Cartesian work
    against α for each :class:`~stiffness_pin.studies.loops.LoopResult` of ``results`` (label →
    result), with the joint-space work [G] (68d)/(79b) as one broken black line per distinct joint
    stiffness. ``fig8`` (label → the wrench recovered from skew(K_C) [G] (44), (steps + 1, m))
    adds the [G] Fig. 8 comparison. Returns the figure (written to ``path`` when given)."""
    plt = require_matplotlib()
    first = next(iter(results.values()))
    unit = "N·m" if component_name.startswith("m") else "N"
    fig, (ax_f, ax_w) = plt.subplots(1, 2, figsize=(11, 4.6))
    for label, r in results.items():
        deg = np.rad2deg(r.alpha)
        ax_f.plot(deg, r.force[:, component], label=label, gid=f"force {label}")
        if fig8 and label in fig8:  # Fig. 8: the same component recovered from skew(K_C)
            ax_f.plot(deg, fig8[label][:, component], "k--", lw=1.2,
                      label="from skew(K_C), (44)", gid=f"skew {label}")
        ax_w.plot(deg, r.W_cartesian, label=label, gid=f"work {label}")
    seen: list[str] = []
    for r in results.values():  # joint-space work: one black broken line per distinct K
        if r.k_name in seen:
            continue
        seen.append(r.k_name)
        ax_w.plot(np.rad2deg(r.alpha), r.W_joint, color="k", lw=1.3,
                  ls=JOINT_WORK_STYLES[(len(seen) - 1) % len(JOINT_WORK_STYLES)],
                  label=f"joint work {r.k_name}", gid=f"joint work {r.k_name}")
    ax_f.set(xlabel="α (deg)", ylabel=f"{component_name} ({unit})", title="(a) force")
    ax_w.set(xlabel="α (deg)", ylabel="W (J)", title="(b) work (black: joint space)")
    for ax in (ax_f, ax_w):
        ax.grid(alpha=0.3)
        ax.set_xlim(0, 360)
        ax.legend(fontsize=7, ncol=2)
    mappings = sorted({r.mapping for r in results.values()})
    fig.suptitle(title(first.name, load or "τ0 at the start", "/".join(mappings),
                       f"closed path, {first.steps} steps, space {first.space}"), fontsize=10)
    return finish(fig, path)
