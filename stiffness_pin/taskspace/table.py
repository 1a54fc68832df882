"""Pose and force files of a path, and the CSV of a path study.

A poses file is CSV text: a header, then one row per point, in one of two layouts (world frame,
for the analysed tip frame)::

    x,y,z,qx,qy,qz,qw             # m, and a unit quaternion (|q| = 1 to 1e-6)
    x,y,z,roll,pitch,yaw          # m, rad (URDF rpy: R = Rz(yaw) Ry(pitch) Rx(roll))

A forces file has the header ``fx,fy,fz`` (N, world axes) or ``fx,fy,fz,mx,my,mz`` and one row
per point. Empty lines and lines starting with ``#`` are skipped. A bad row is an
:class:`~stiffness_pin.errors.InvalidInputError` naming the file and its line.
"""

from __future__ import annotations

import re

import numpy as np
import pinocchio as pin

from ..errors import InvalidInputError
from ..textio import format_csv_rows

#: the two layouts of a poses file
QUATERNION_COLUMNS = ("x", "y", "z", "qx", "qy", "qz", "qw")
RPY_COLUMNS = ("x", "y", "z", "roll", "pitch", "yaw")
FORCE_COLUMNS = (("fx", "fy", "fz"), ("fx", "fy", "fz", "mx", "my", "mz"))
#: a quaternion is unit when ``| |q| − 1 | <=`` this
UNIT_TOL = 1e-6
#: the largest magnitude of a coordinate (m, rad) or a force (N)
MAX_VALUE = 1e6
#: one number: ASCII digits, optional sign, decimal point and exponent (the CLI's grammar)
NUMBER = re.compile(r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?", re.ASCII)


def _rows(text: str, source: str, layouts) -> tuple[tuple[str, ...], list[tuple[int, list]]]:
    lines = [(n, ln.strip()) for n, ln in enumerate(text.splitlines(), 1)]
    lines = [(n, ln) for n, ln in lines if ln and not ln.startswith("#")]
    if not lines:
        raise InvalidInputError(f"{source}: the file is empty (expected a header "
                                f"{' or '.join(','.join(c) for c in layouts)})")
    n0, head = lines[0]
    header = tuple(c.strip().lower() for c in head.split(","))
    if header not in layouts:
        raise InvalidInputError(f"{source} line {n0}: the header must be "
                                f"{' or '.join(','.join(c) for c in layouts)}; got {head[:80]!r}")
    rows = []
    for k, (n, ln) in enumerate(lines[1:], 1):
        cells = [c.strip() for c in ln.split(",")]
        where = f"{source} line {n} (row {k})"
        if len(cells) != len(header):
            raise InvalidInputError(f"{where}: expected {len(header)} values "
                                    f"({','.join(header)}), got {len(cells)}")
        bad = [c for c in cells if not NUMBER.fullmatch(c)]
        if bad:
            raise InvalidInputError(f"{where}: not a number: {bad[0][:40]!r}")
        values = [float(c) for c in cells]
        if max(abs(v) for v in values) > MAX_VALUE:
            raise InvalidInputError(f"{where}: |values| must be at most {MAX_VALUE:g}")
        rows.append((n, where, values))
    if not rows:
        raise InvalidInputError(f"{source}: no data rows after the header")
    return header, rows


def read_poses(text: str, *, source: str = "poses") -> np.ndarray:
    """The placements of a poses file (module docstring) as (N, 4, 4) homogeneous matrices."""
    header, rows = _rows(text, source, (QUATERNION_COLUMNS, RPY_COLUMNS))
    out = np.tile(np.eye(4), (len(rows), 1, 1))
    for i, (_, where, v) in enumerate(rows):
        out[i, :3, 3] = v[:3]
        if header == QUATERNION_COLUMNS:
            quat = np.array(v[3:])
            norm = float(np.linalg.norm(quat))
            if abs(norm - 1.0) > UNIT_TOL:
                raise InvalidInputError(f"{where}: the quaternion qx,qy,qz,qw is not a unit "
                                        f"quaternion (|q| = {norm:.9g})")
            out[i, :3, :3] = pin.Quaternion(*(quat[[3, 0, 1, 2]] / norm)).matrix()
        else:
            out[i, :3, :3] = pin.rpy.rpyToMatrix(*v[3:])
    return out


def read_forces(text: str, points: int, *, source: str = "forces") -> np.ndarray:
    """The loads of a forces file (N, 3) or (N, 6), one row per path point; a zero force is
    refused (naming the row)."""
    _, rows = _rows(text, source, FORCE_COLUMNS)
    if len(rows) != points:
        raise InvalidInputError(f"{source}: {len(rows)} rows for {points} path points")
    F = np.array([v for _, _, v in rows])
    for (_, where, _), f in zip(rows, F, strict=True):
        if not np.linalg.norm(f[:3]) > 0:
            raise InvalidInputError(f"{where}: the force is zero (the index needs a direction)")
    return F


def path_columns(joint_names, compensated: bool) -> list[str]:
    """The columns of :func:`path_csv`."""
    cols = ["point", "x", "y", "z", "fx", "fy", "fz"]
    for s in ("fixed", "pointwise", "planned"):
        cols += [f"phi_{s}", f"c_{s}", f"dx_{s}", f"dy_{s}", f"dz_{s}", f"deflection_{s}"]
    cols += [f"q_{n}" for n in joint_names]
    if compensated:
        cols += ["cmd_x", "cmd_y", "cmd_z", "cmd_qx", "cmd_qy", "cmd_qz", "cmd_qw",
                 "compensation_iterations", *[f"cmd_q_{n}" for n in joint_names]]
    return cols


def path_csv(result, joint_names) -> str:
    """The CSV text of a path study: one row per point, the three strategies' φ, index (m/N)
    and deflection (m, world axes), the planned configuration and, when computed, the
    compensated command (17 significant digits)."""
    comp = result.compensation
    N = result.poses.shape[0]
    parts = [np.arange(N)[:, None], result.poses[:, :3, 3], result.wrench[:, :3]]
    for name in ("fixed", "pointwise", "planned"):
        s = result.strategies[name]
        parts += [s.phi[:, None], s.compliance_along_force[:, None], s.deflection,
                  np.linalg.norm(s.deflection, axis=1)[:, None]]
    parts.append(result.strategies["planned"].q)
    if comp is not None:
        quats = np.array([pin.Quaternion(M[:3, :3]).coeffs() for M in comp.poses])
        parts += [comp.poses[:, :3, 3], quats, comp.iterations[:, None], comp.q]
    header = ",".join(path_columns(joint_names, comp is not None)) + "\n"
    return header + format_csv_rows(np.hstack(parts))


__all__ = ["FORCE_COLUMNS", "QUATERNION_COLUMNS", "RPY_COLUMNS", "path_columns", "path_csv",
           "read_forces", "read_poses"]
