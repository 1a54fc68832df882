"""Figures (matplotlib, the ``plot`` extra, imported only when a figure is drawn).

One style for every figure (:mod:`.style`): axis labels with units, a colour bar where colour
carries a number, a title naming the robot, the load and the mapping. Each function returns the
figure (and writes it when given a path), so the numbers behind the artists can be checked:

- :func:`plot_stiffness` (:mod:`.stiffness`): the arm's frames in 3-D from Pinocchio's placements,
  the force-only translational stiffness ellipsoid at the tip and the eigenscrew axes;
- :func:`plot_workspace_map` (:mod:`.workspace`): tip positions coloured by ``k_min`` or by the
  deflection, the softest samples marked; a heat map over a two-joint grid;
- :func:`plot_loops` (:mod:`.loops`): force and work around a closed path ([G] Figs. 5, 7, 8).
"""

from .loops import plot_loops
from .stiffness import plot_stiffness
from .style import require_matplotlib, title
from .workspace import plot_workspace_map

__all__ = ["plot_loops", "plot_stiffness", "plot_workspace_map", "require_matplotlib", "title"]
