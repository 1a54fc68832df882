"""The identification CSV formats: a header row, SI units, one sample per row, ``#`` comments.

Part A (the Cartesian stiffness, [G] (87)–(93)): :data:`CARTESIAN_COLUMNS` (SO(3)) and
:data:`SE3_COLUMNS` (SE(3)). Part B (the joint stiffness from tip deflections):
:func:`deflection_columns`, with the axes of every task space (``options.TASK_AXES``: se3 and
translation x, y, z; planar x, y; planar_xz x, z; planar_yz y, z). Every file is read through the
one bounded reader (:func:`stiffness_pin.files.read_bounded`: regular files of at most
:data:`MAX_DATA_BYTES`, UTF-8; a FIFO is refused at once), and every reader raises
:class:`~stiffness_pin.errors.DataError` naming the file, the row and the column of bad data.
Numbers are written in the one CSV format (:data:`stiffness_pin.textio.CSV_FORMAT`).
"""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path

import numpy as np

from ..errors import DataError, InvalidInputError
from ..files import read_bounded
from ..frames import check_wrench_frame, tip_placements, wrench_in_frame
from ..kinematics import SPACE_DIM, SPACES, TASK_AXES, task_frame
from ..options import WRENCH_FRAME, Frame, Space
from ..robot import Robot
from ..textio import format_csv_rows
from ..validation import check_frame, check_option
from .joint import DeflectionSamples

#: the largest data file read (bytes)
MAX_DATA_BYTES = 64 * 1024 * 1024

#: part A, SO(3): torque increments Δm (N·m) and rotation increments Δω (rad), body frame
CARTESIAN_COLUMNS = ("dm_x", "dm_y", "dm_z", "dw_x", "dw_y", "dw_z")
#: part A, SE(3): wrench increments [Δf; Δm] (N, N·m) and twist increments [Δp; Δω] (m, rad)
SE3_COLUMNS = ("df_x", "df_y", "df_z", "dm_x", "dm_y", "dm_z",
               "dp_x", "dp_y", "dp_z", "dw_x", "dw_y", "dw_z")


def deflection_columns(nv: int, space: str) -> list[str]:
    """Part B columns: ``q1..q<nv>`` (rad, one per velocity coordinate), the preload
    ``f0_*`` (and ``m0_*`` on se3), the increment ``df_*`` (``dm_*``), the deflection ``dp_*``
    (``dw_*``)."""
    check_option("space", space, SPACES)
    ax = TASK_AXES[space]
    cols = [f"q{i + 1}" for i in range(nv)]
    groups = (("f0", "m0"), ("df", "dm"), ("dp", "dw"))
    for lin, ang in groups:
        cols += [f"{lin}_{a}" for a in ax]
        if space == "se3":
            cols += [f"{ang}_{a}" for a in ax]
    return cols


def read_data_file(path) -> str:
    """The text of a data file through the bounded reader (a leading BOM dropped);
    :class:`DataError` ``cannot read PATH: …`` for a missing, special (FIFO, device, folder),
    too large or non-UTF-8 file."""
    text = read_bounded(path, max_bytes=MAX_DATA_BYTES, error=DataError,
                        label=f"cannot read {path}", expected="a CSV data file")
    return text.removeprefix("\ufeff")


def read_table(path, required) -> dict[str, np.ndarray]:
    """Read a CSV with a header row; return the ``required`` columns as float arrays.

    Raises :class:`DataError` naming the file, the row (1 = first data row) and line, and the
    column, for: missing columns, rows with the wrong number of cells, empty or non-numeric
    cells, NaN or infinite values, and files with no data rows. Extra columns are ignored.
    """
    p = Path(path)
    text = read_data_file(p)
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
    """The task space a part-B file describes, from its header: ``dm_x`` → se3; the ``df_*``
    axes x, y, z → translation, x, z → planar_xz, y, z → planar_yz, else planar."""
    text = read_data_file(Path(path))
    header = next((ln for ln in text.splitlines()
                   if ln.strip() and not ln.lstrip().startswith("#")), "")
    cols = {h.strip() for h in next(csv.reader([header]), [])}
    if "dm_x" in cols:
        return "se3"
    axes = "".join(a for a in "xyz" if f"df_{a}" in cols)
    return {"xyz": "translation", "xz": "planar_xz", "yz": "planar_yz"}.get(axes, "planar")


def _check_robot(robot) -> Robot:
    if not isinstance(robot, Robot):
        raise InvalidInputError("robot must be a Robot (the robot comes first, then the "
                                f"path); got {type(robot).__name__}")
    return robot


def read_deflection_csv(robot: Robot, path, *, wrench_frame: Frame = WRENCH_FRAME,
                        frame: Frame = "body", space: Space | None = None) -> DeflectionSamples:
    """Part B samples from a CSV with the columns of :func:`deflection_columns`.

    ``q*`` are joint angles per velocity coordinate (rad; converted with
    :meth:`Robot.configuration_from_theta`); forces in N, moments in N·m, displacements in m,
    rotations in rad. On se3 the wrenches (``f0/m0``, ``df/dm``) are given in ``wrench_frame``
    (default world_aligned, the one load rule) and carried into ``frame``, the frame of the
    deflections ``dp/dw`` and of the samples; on translation / planar everything is in world
    axes at the tip point. ``space=None`` infers it with :func:`infer_space`.
    """
    robot = _check_robot(robot)
    space = infer_space(path) if space is None else check_option("space", space, SPACES)
    check_frame("frame", frame)
    wrench_frame = check_wrench_frame(wrench_frame, space)
    tf = task_frame(frame, space)
    cols = deflection_columns(robot.nv, space)
    t = read_table(path, cols)
    m = SPACE_DIM[space]

    def block(k: int) -> np.ndarray:
        return np.column_stack([t[c] for c in cols[robot.nv + k * m:robot.nv + (k + 1) * m]])

    angles = np.column_stack([t[f"q{i + 1}"] for i in range(robot.nv)])
    Q = np.array([robot.configuration_from_theta(a) for a in angles])
    preload, load = block(0), block(1)
    if space == "se3" and wrench_frame != tf:
        R, p = tip_placements(robot, Q)
        preload = wrench_in_frame(preload, R, p, wrench_frame, tf, space)
        load = wrench_in_frame(load, R, p, wrench_frame, tf, space)
    return DeflectionSamples(Q, preload, load, block(2), space, tf)


def write_deflection_csv(robot: Robot, path, samples: DeflectionSamples) -> None:
    """Write samples in the format :func:`read_deflection_csv` reads (angles per velocity
    coordinate; wrenches and deflections in the samples' ``frame``: read them back with
    ``wrench_frame=samples.frame``; numbers in :data:`stiffness_pin.textio.CSV_FORMAT`: exact)."""
    robot = _check_robot(robot)
    cols = deflection_columns(robot.nv, samples.space)
    angles = np.array([robot.theta_from_configuration(q) for q in samples.q])
    data = np.hstack([angles, samples.preload, samples.load, samples.deflection])
    buf = io.StringIO()
    csv.writer(buf, lineterminator="\n").writerow(cols)
    Path(path).write_text(buf.getvalue() + format_csv_rows(data), encoding="utf-8")
