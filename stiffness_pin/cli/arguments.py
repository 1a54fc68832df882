"""The options the commands share, and their parsing into API values.

Every parser here raises :class:`~stiffness_pin.errors.UsageError` (exit code 2) with a message
naming the option and the text it got: ``ROBOT``/``--tip``/``--lock`` (:func:`robot_from_args`),
``--q`` (:func:`parse_configuration`), ``--joint-stiffness`` and other matrices
(:func:`parse_joint_stiffness`, :func:`parse_matrix_option`), comma lists
(:func:`parse_floats`), ``--grid`` (:func:`parse_grid_axes`) and ``--max-condition``
(:func:`parse_max_condition`).
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Iterable, Sequence
from pathlib import Path

import numpy as np

from ..errors import InvalidInputError, UsageError
from ..robot import load_robot
from ..validation import as_stiffness_matrix, check_max_condition
from ..workspace import GridAxis

#: the documented default of ``--wrench-frame`` (analyze, map): world axes at the tip point, as a
#: weight is given; the Python API takes the wrench in the frame of J, so the commands pass it
WRENCH_FRAME = "world_aligned"

#: file suffixes that ``--joint-stiffness`` and ``--S`` read as a matrix file
MATRIX_SUFFIXES = (".npy", ".csv", ".json", ".txt")


def parse_floats(text: str, name: str, size: int | None = None) -> np.ndarray:
    """A comma-separated list of finite numbers (``--wrench 0,0,-50,0,0,0``)."""
    try:
        values = np.array([float(x) for x in text.replace(" ", "").split(",") if x != ""])
    except ValueError:
        raise UsageError(f"{name}: expected comma-separated numbers, got {text!r}") from None
    if values.size == 0:
        raise UsageError(f"{name}: expected comma-separated numbers, got {text!r}")
    if not np.all(np.isfinite(values)):
        raise UsageError(f"{name}: values must be finite, got {text!r}")
    if size is not None and values.size != size:
        raise UsageError(f"{name}: expected {size} values, got {values.size} ({text!r})")
    return values


def parse_max_condition(value: float) -> float:
    """``--max-condition``, validated as the API validates ``max_condition``
    (:func:`stiffness_pin.validation.check_max_condition`: a number ``>= 1``, ``inf`` allowed)."""
    try:
        return check_max_condition(value)
    except InvalidInputError:
        raise UsageError(f"--max-condition must be a number >= 1, got {value:g}") from None


# -- robot, configuration and stiffness arguments (shared by analyze, info, map) ---------------

def add_robot_arguments(parser: argparse.ArgumentParser) -> None:
    """``ROBOT`` (catalog name or URDF path), ``--tip`` and ``--lock``."""
    parser.add_argument("robot", metavar="ROBOT",
                        help="a built-in robot name (see 'stiffness-pin robots') or a URDF path")
    parser.add_argument("--tip", help="tip frame (link) to study (default: the catalog's tip, "
                        "or the unique deepest leaf link of a URDF)")
    parser.add_argument("--lock", action="append", default=[], metavar="JOINT[=VALUE]",
                        help="lock a joint at its neutral value or at VALUE (rad or m); "
                        "comma-separated or repeated")


def add_format_argument(parser: argparse.ArgumentParser) -> None:
    """``--format table|json``."""
    parser.add_argument("--format", choices=("table", "json"), default="table",
                        help="output: a table for people (default) or one JSON object")


def parse_lock(specs: Sequence[str]) -> dict[str, float | None]:
    """``--lock a,b=0.3`` -> ``{"a": None, "b": 0.3}``."""
    out: dict[str, float | None] = {}
    for spec in specs:
        for item in spec.split(","):
            item = item.strip()
            if not item:
                continue
            name, eq, value = item.partition("=")
            if not name:
                raise UsageError(f"--lock: expected JOINT or JOINT=VALUE, got {item!r}")
            out[name] = _lock_value(name, value) if eq else None
    return out


def _lock_value(name: str, value: str) -> float:
    try:
        val = float(value)
    except ValueError:
        raise UsageError(f"--lock: value of {name!r} is not a number: {value!r}") from None
    if not np.isfinite(val):
        raise UsageError(f"--lock: value of {name!r} must be finite, got {value!r}")
    return val


def robot_from_args(args: argparse.Namespace):
    """Load ``args.robot`` with ``args.tip`` and ``args.lock`` (errors: RobotModelError, exit 1)."""
    return load_robot(args.robot, tip=args.tip, lock=parse_lock(getattr(args, "lock", [])))


def angular_coordinates(robot) -> np.ndarray:
    """A boolean per velocity coordinate: true for angles (revolute/continuous), false for
    displacements (prismatic), for ``--degrees`` and for units."""
    out = np.ones(robot.nv, dtype=bool)
    for j in robot.joints:
        kind = j.type.removeprefix("JointModel")
        if kind.startswith("P") and not kind.startswith("Planar"):
            out[j.idx_v:j.idx_v + j.nv] = False
    return out


def parse_configuration(robot, text: str, degrees: bool = False):
    """``--q``: ``q0``, ``random[:SEED]`` or joint coordinates in joint (velocity) order.

    Returns ``(q, angles, label)``: the Pinocchio configuration (nq), the joint coordinates (nv,
    rad/m) and how it was chosen. Continuous joints go through
    :meth:`Robot.configuration_from_angles`.
    """
    text = text.strip()
    if text == "q0":
        q = robot.q0.copy()
        return q, robot.angles_from_configuration(q), "q0"
    if text == "random" or text.startswith("random:"):
        seed = _seed(text)
        q = robot.random_configuration(np.random.default_rng(seed))
        label = f"random (seed {seed})" if seed is not None else "random (unseeded)"
        return q, robot.angles_from_configuration(q), label
    try:
        values = np.array([float(x) for x in text.replace(" ", "").split(",") if x != ""])
    except ValueError:
        raise UsageError(f"--q: expected q0, random[:SEED] or {robot.nv} comma-separated joint "
                         f"coordinates, got {text!r}") from None
    if values.size != robot.nv:
        raise UsageError(f"--q: expected {robot.nv} joint coordinates for {robot.name} "
                         f"({', '.join(robot.joint_names)}), got {values.size} ({text!r})")
    if not np.all(np.isfinite(values)):
        raise UsageError(f"--q: joint coordinates must be finite numbers, got {text!r}")
    if degrees:
        values = np.where(angular_coordinates(robot), np.deg2rad(values), values)
    return robot.configuration_from_angles(values), values, "given"


def _seed(text: str) -> int | None:
    """The seed of ``--q random[:SEED]`` (``None``: unseeded)."""
    seed_text = text.partition(":")[2]
    try:
        seed = int(seed_text) if seed_text else None
    except ValueError:
        raise UsageError(f"--q: expected random or random:SEED with an integer seed, "
                         f"got {text!r}") from None
    if seed is not None and seed < 0:
        raise UsageError(f"--q: the seed must be non-negative, got {seed}")
    return seed


def _load_matrix_file(path: Path) -> np.ndarray:
    suffix = path.suffix.lower()
    if not path.is_file():
        raise UsageError(f"--joint-stiffness: no such file {str(path)!r}")
    try:
        if suffix == ".npy":
            return np.asarray(np.load(path, allow_pickle=False), dtype=float)
        if suffix == ".json":
            with open(path, encoding="utf-8") as fh:
                return np.asarray(json.load(fh), dtype=float)
        text = path.read_text(encoding="utf-8")
        rows = [r for r in (line.split("#")[0].strip() for line in text.splitlines()) if r]
        if not rows:
            raise ValueError("the file is empty")
        data = [[float(x) for x in r.replace(";", ",").split(",") if x.strip() != ""]
                for r in rows]
        if len({len(r) for r in data}) != 1:
            raise ValueError("rows have different lengths")
        arr = np.asarray(data, dtype=float)
        return arr[0] if arr.shape[0] == 1 else arr
    except (ValueError, TypeError, OSError) as exc:
        msg = " ".join(str(exc).split())
        raise UsageError(f"--joint-stiffness: cannot read a numeric matrix from {str(path)!r} "
                         f"({msg})") from None


def parse_matrix_option(robot, text: str, option: str) -> np.ndarray:
    """A scalar, a comma list or a ``.npy``/``.csv``/``.json`` file, as an (nv, nv) matrix."""
    if Path(text).suffix.lower() in MATRIX_SUFFIXES:
        arr = _load_matrix_file(Path(text))
        arr = arr.item() if arr.size == 1 else arr
    else:
        arr = parse_floats(text, option)
        arr = float(arr[0]) if arr.size == 1 else arr
    try:
        return as_stiffness_matrix(option, arr, robot.nv)
    except InvalidInputError as exc:
        raise UsageError(f"{exc} (from {text!r})") from None


def parse_joint_stiffness(robot, text: str | None) -> tuple[np.ndarray, str]:
    """``--joint-stiffness``, or the robot's nominal stiffness when not given.

    Returns ``(K_θ (nv, nv), label)`` with label ``"nominal"`` or ``"given"``.
    """
    if text is None:
        if robot.nominal_stiffness is None:
            raise UsageError(
                f"--joint-stiffness is required for {robot.name}: it has no nominal joint "
                f"stiffness (give a scalar, {robot.nv} comma-separated values, or a "
                ".npy/.csv/.json matrix file)")
        return as_stiffness_matrix("nominal_stiffness", robot.nominal_stiffness, robot.nv), \
            "nominal"
    K = parse_matrix_option(robot, text, "--joint-stiffness")
    return K, "given"


def parse_grid_axes(specs: Iterable[str]) -> list[GridAxis]:
    """``--grid JOINT=LO:HI:COUNT`` strings to :class:`~stiffness_pin.workspace.GridAxis`
    (bounds as written: the caller converts degrees)."""
    axes = []
    for spec in specs:
        name, eq, rng = spec.partition("=")
        parts = rng.split(":")
        if not eq or not name or len(parts) != 3:
            raise UsageError(f"--grid: grid axis must be JOINT=LO:HI:COUNT; got {spec!r}")
        try:
            lo, hi = float(parts[0]), float(parts[1])
            count = int(parts[2])
        except ValueError:
            raise UsageError(
                f"--grid: grid axis must be JOINT=LO:HI:COUNT with numbers; got {spec!r}") from None
        axes.append(GridAxis(name, lo, hi, count))
    return axes
