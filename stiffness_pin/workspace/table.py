"""The workspace map as a table: CSV columns and their text, chunk by chunk.

Kept apart from the numerics (:mod:`.sweep`) so that the same rows can be formatted where they are
made (in the worker processes) and streamed to a file. The numbers are written in the package's
one CSV format and the one metre → mm / rad → mrad scaling (:mod:`stiffness_pin.textio`).
"""

from __future__ import annotations

import numpy as np

from ..frames import tip_translation
from ..options import TASK_AXES
from ..textio import milli

#: the fields the CSV columns are built from
COLUMN_SOURCES = ("theta", "tip_position", "condition_number", "singular", "deflection",
                  "k_min", "k_min_direction", "k_max")


def map_columns(a: dict, joint_names: list[str], frame: str, space: str,
                start: int = 0) -> tuple[list[str], np.ndarray]:
    """Column names and values of the CSV for rows ``start, start + 1, …`` of the arrays ``a``
    (the per-row arrays of :class:`~stiffness_pin.workspace.WorkspaceMap`, by attribute name).

    Columns: ``sample``, the joint coordinates ``theta`` under the joint names (rad, m),
    ``tip_x/y/z`` (m), ``condition_number`` (2-norm, of J), ``singular`` (0/1), the tip point's
    translation per axis and its norm (mm), on se3 the rotation per axis and its norm (mrad),
    ``k_min`` (N/m; force only: the smallest eigenvalue of the symmetric part of ``(C_tt)⁻¹``,
    the tip free to rotate), its unit direction ``k_min_dir_*`` (axes of the analysis frame) and
    ``k_max`` (N/m, the largest).
    """
    n = a["theta"].shape[0]
    t = a["k_min_direction"].shape[1]
    axes = TASK_AXES[space] if t == 2 else "xyz"
    dp = milli(tip_translation(a["deflection"], a["tip_position"], frame, space))
    names = (["sample"] + list(joint_names) + ["tip_x", "tip_y", "tip_z", "condition_number",
                                               "singular"]
             + [f"deflection_{x}_mm" for x in axes] + ["deflection_mm"])
    parts = [np.arange(start, start + n)[:, None], a["theta"], a["tip_position"],
             a["condition_number"][:, None], a["singular"][:, None].astype(float),
             dp, np.linalg.norm(dp, axis=1)[:, None]]
    if space == "se3":
        dr = milli(a["deflection"][:, 3:])
        names += ["rotation_x_mrad", "rotation_y_mrad", "rotation_z_mrad", "rotation_mrad"]
        parts += [dr, np.linalg.norm(dr, axis=1)[:, None]]
    names += ["k_min"] + [f"k_min_dir_{x}" for x in axes] + ["k_max"]
    parts += [a["k_min"][:, None], a["k_min_direction"], a["k_max"][:, None]]
    return names, np.hstack(parts)
