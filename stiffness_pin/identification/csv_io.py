"""The identification CSV formats: a header row, SI units, one sample per row, ``#`` comments.

Part A (the Cartesian stiffness, (87)–(93) of the geometric paper): :data:`CARTESIAN_COLUMNS`
(SO(3)) and :data:`SE3_COLUMNS` (SE(3)). Part B (the joint stiffness from tip deflections):
:func:`deflection_columns`. Every reader raises :class:`~stiffness_pin.errors.DataError` naming
the file, the row and the column of bad data.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from ..errors import DataError, InvalidInputError
from ..kinematics import SPACE_DIM, SPACES, task_frame
from ..robot import Robot
from ..validation import check_option
from .joint import DeflectionSamples

#: part A, SO(3): torque increments Δm (N·m) and rotation increments Δω (rad), body frame
CARTESIAN_COLUMNS = ("dm_x", "dm_y", "dm_z", "dw_x", "dw_y", "dw_z")
#: part A, SE(3): wrench increments [Δf; Δm] (N, N·m) and twist increments [Δp; Δω] (m, rad)
SE3_COLUMNS = ("df_x", "df_y", "df_z", "dm_x", "dm_y", "dm_z",
               "dp_x", "dp_y", "dp_z", "dw_x", "dw_y", "dw_z")
_AXES = {"planar": ("x", "y"), "translation": ("x", "y", "z"), "se3": ("x", "y", "z")}


def deflection_columns(nv: int, space: str) -> list[str]:
    """Part B columns: ``q1..q<nv>`` (rad, one per velocity coordinate), the preload
    ``f0_*`` (and ``m0_*`` on se3), the increment ``df_*`` (``dm_*``), the deflection ``dp_*``
    (``dw_*``)."""
    check_option("space", space, SPACES)
    ax = _AXES[space]
    cols = [f"q{i + 1}" for i in range(nv)]
    groups = (("f0", "m0"), ("df", "dm"), ("dp", "dw"))
    for lin, ang in groups:
        cols += [f"{lin}_{a}" for a in ax]
        if space == "se3":
            cols += [f"{ang}_{a}" for a in ax]
    return cols


def read_table(path, required) -> dict[str, np.ndarray]:
    """Read a CSV with a header row; return the ``required`` columns as float arrays.

    Raises :class:`DataError` naming the file, the row (1 = first data row) and line, and the
    column, for: missing columns, rows with the wrong number of cells, empty or non-numeric
    cells, NaN or infinite values, and files with no data rows. Extra columns are ignored.
    """
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8-sig")
    except OSError as exc:
        raise DataError(f"cannot read {p}: {exc.strerror or exc}") from None
    except UnicodeDecodeError:
        raise DataError(f"{p}: not a UTF-8 text file") from None
    lines = [(i + 1, ln) for i, ln in enumerate(text.splitlines())
             if ln.strip() and not ln.lstrip().startswith("#")]
    if not lines:
        raise DataError(f"{p}: empty file (expected a header row with {', '.join(required)})")
    rows = list(csv.reader([ln for _, ln in lines]))
    header = [h.strip() for h in rows[0]]
    missing = [c for c in required if c not in header]
    if missing:
        raise DataError(f"{p}: missing column(s) {', '.join(missing)} (header line "
                        f"{lines[0][0]}; expected {', '.join(required)})")
    idx = {c: header.index(c) for c in required}
    data = rows[1:]
    if not data:
        raise DataError(f"{p}: no data rows after the header")
    out = np.empty((len(data), len(required)))
    for r, cells in enumerate(data):
        line = lines[r + 1][0]
        where = f"{p}: row {r + 1} (line {line})"
        if len(cells) != len(header):
            raise DataError(f"{where} has {len(cells)} cells, the header has {len(header)}")
        for k, c in enumerate(required):
            cell = cells[idx[c]].strip()
            try:
                v = float(cell)
            except ValueError:
                what = "empty cell" if cell == "" else f"not a number ({cell!r})"
                raise DataError(f"{where}, column {c}: {what}") from None
            if not math.isfinite(v):
                raise DataError(f"{where}, column {c}: {cell} is not a finite number")
            out[r, k] = v
    return {c: out[:, k] for k, c in enumerate(required)}


def read_cartesian_csv(path) -> tuple[np.ndarray, np.ndarray]:
    """Part A, SO(3): ``(dm, dw)`` (N, 3) each, from columns :data:`CARTESIAN_COLUMNS`."""
    t = read_table(path, CARTESIAN_COLUMNS)
    dm = np.column_stack([t[c] for c in CARTESIAN_COLUMNS[:3]])
    dw = np.column_stack([t[c] for c in CARTESIAN_COLUMNS[3:]])
    return dm, dw


def read_se3_csv(path) -> tuple[np.ndarray, np.ndarray]:
    """Part A, SE(3): ``(dF, dX)`` (N, 6) each, from columns :data:`SE3_COLUMNS`."""
    t = read_table(path, SE3_COLUMNS)
    return (np.column_stack([t[c] for c in SE3_COLUMNS[:6]]),
            np.column_stack([t[c] for c in SE3_COLUMNS[6:]]))


def infer_space(path) -> str:
    """The task space a part-B file describes: ``dm_x`` → se3, ``df_z`` → translation, else
    planar."""
    t = Path(path)
    try:
        with t.open(encoding="utf-8-sig") as fh:
            header = next((ln for ln in fh if ln.strip() and not ln.lstrip().startswith("#")), "")
    except OSError as exc:
        raise DataError(f"cannot read {t}: {exc.strerror or exc}") from None
    cols = {h.strip() for h in next(csv.reader([header]), [])}
    return "se3" if "dm_x" in cols else "translation" if "df_z" in cols else "planar"


def _check_robot(robot) -> Robot:
    if not isinstance(robot, Robot):
        raise InvalidInputError("robot must be a Robot (the robot comes first, then the "
                                f"path); got {type(robot).__name__}")
    return robot


def read_deflection_csv(robot: Robot, path, *, space: str | None = None,
                        frame: str = "body") -> DeflectionSamples:
    """Part B samples from a CSV with the columns of :func:`deflection_columns`.

    ``q*`` are joint angles per velocity coordinate (rad; converted with
    :meth:`Robot.configuration_from_angles`); forces in N, moments in N·m, displacements in m,
    rotations in rad, in ``frame`` on se3 and in world axes at the tip point (world_aligned)
    on translation / planar. ``space=None`` infers it with :func:`infer_space`.
    """
    robot = _check_robot(robot)
    space = infer_space(path) if space is None else check_option("space", space, SPACES)
    cols = deflection_columns(robot.nv, space)
    t = read_table(path, cols)
    m = SPACE_DIM[space]

    def block(k: int) -> np.ndarray:
        return np.column_stack([t[c] for c in cols[robot.nv + k * m:robot.nv + (k + 1) * m]])

    angles = np.column_stack([t[f"q{i + 1}"] for i in range(robot.nv)])
    Q = np.array([robot.configuration_from_angles(a) for a in angles])
    return DeflectionSamples(Q, block(0), block(1), block(2), space, task_frame(frame, space))


def write_deflection_csv(robot: Robot, path, samples: DeflectionSamples) -> None:
    """Write samples in the format :func:`read_deflection_csv` reads (angles per velocity
    coordinate, every float with all its digits)."""
    robot = _check_robot(robot)
    cols = deflection_columns(robot.nv, samples.space)
    angles = np.array([robot.angles_from_configuration(q) for q in samples.q])
    data = np.hstack([angles, samples.preload, samples.load, samples.deflection])
    with Path(path).open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(cols)
        w.writerows([[repr(float(v)) for v in row] for row in data])
