"""Task space: stiffness at tool poses and along paths, the posture chosen over the path, the
compensated commands (robotic machining).

:mod:`.pose` evaluates every inverse-kinematics solution of one tool pose (and every rotation
about a free tool axis) by the compliance along the force ``c = fᵀ C_tt f / |f|²`` and the
deflection of the loaded equilibrium; :mod:`.programme` is the dynamic programme over a path;
:mod:`.path` runs the three strategies (fixed orientation, pointwise best, planned) and the
compensation; :mod:`.contour` makes the worked example (a rounded rectangle milled on a
vertical plane); :mod:`.table` reads pose and force files. The model and the equations:
docs/guides/tasks.md.

The names load on first use (PEP 562), so that ``stiffness-pin --help`` imports no numerical
module.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..lazy import lazy_names
from .options import FREE_AXES, SAMPLES

if TYPE_CHECKING:  # pragma: no cover - for IDEs and type checkers only
    from .contour import MachiningSetup, machining_example, machining_setup, rectangle_contour
    from .figure import plot_path
    from .path import Compensation, PathStiffness, Strategy, compensate, path_stiffness
    from .pose import PoseCandidate, PoseStiffness, phi_grid, pose_stiffness
    from .programme import joint_steps, objective, plan
    from .table import read_forces, read_poses

_LAZY = {
    "contour": ("MachiningSetup", "machining_example", "machining_setup", "rectangle_contour"),
    "figure": ("plot_path",),
    "path": ("Compensation", "PathStiffness", "Strategy", "compensate", "path_stiffness"),
    "programme": ("joint_steps", "objective", "plan"),
    "pose": ("PoseCandidate", "PoseStiffness", "phi_grid", "pose_stiffness"),
    "table": ("read_forces", "read_poses"),
}
__getattr__, __dir__ = lazy_names(__name__, globals(), _LAZY)

__all__ = [
    "FREE_AXES",
    "SAMPLES",
    "Compensation",
    "MachiningSetup",
    "PathStiffness",
    "PoseCandidate",
    "PoseStiffness",
    "Strategy",
    "compensate",
    "joint_steps",
    "machining_example",
    "machining_setup",
    "objective",
    "path_stiffness",
    "phi_grid",
    "plan",
    "plot_path",
    "pose_stiffness",
    "read_forces",
    "read_poses",
    "rectangle_contour",
]
