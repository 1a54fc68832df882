"""The options the commands share, and their parsing into API values.

Every parser here raises :class:`~stiffness_pin.errors.UsageError` (exit code 2) with a message
naming the option and the text it got: ``ROBOT``/``--tip``/``--lock`` (:func:`robot_from_args`),
``--q`` (:func:`parse_configuration`), ``--joint-stiffness`` and other matrices
(:func:`parse_joint_stiffness`, :func:`parse_matrix_option`), comma lists
(:func:`parse_floats`), ``--grid`` (:func:`parse_grid_axes`), ``--max-condition``
(:func:`parse_max_condition`) and ``--tcp`` (:func:`parse_tcp`).

Bounds, so that no value reaches an overflow or an allocation it cannot survive: numbers are
finite with ``|x| <=`` :data:`MAX_VALUE`; matrix files are regular files of at most
:data:`MAX_FILE_BYTES`; K_θ must be symmetric positive definite unless ``--allow-indefinite``;
messages quote user values cut to :data:`QUOTE_LENGTH` characters (:func:`shown`).
"""

from __future__ import annotations

import argparse
import json
import math
import re
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..errors import InvalidInputError
from ..files import read_bounded
from ..options import FRAME, FRAMES, MAPPINGS, MAX_CONDITION, SINGULAR, SPACES, WRENCH_FRAME
from ..quantities import is_positive_definite, symmetric_part
from ..validation import as_stiffness_matrix, check_max_condition, quoted
from .errors import UsageError
from .output import not_finite, too_large

# The numerical modules are imported inside the functions that use them, for start-up
# time: registering the parser (stiffness-pin --help) imports no Pinocchio or scipy.
if TYPE_CHECKING:
    from ..workspace import GridAxis

#: the largest magnitude of a number on the command line (N, N·m, N·m/rad, m, rad): beyond it
#: products such as K_g = (∂J/∂ξ)ᵀ F and their inverses would leave the floating-point range
MAX_VALUE = 1e15
#: the largest matrix or data file read (bytes)
MAX_FILE_BYTES = 64 * 1024 * 1024
#: user values quoted in messages are cut to this many characters
QUOTE_LENGTH = 60
#: the most points on one grid axis (the product over the axes is checked by the command)
MAX_GRID_COUNT = 10_000_000
#: the smallest nonzero magnitude of a number on the command line: below it a value (a
#: subnormal such as 5e-324) would reach LAPACK as a denormal, whose results are meaningless
MIN_VALUE = 1e-300

#: the one grammar of a number on the command line: ASCII digits, an optional sign, decimal
#: point and exponent; no inner spaces, no underscores, no non-ASCII digits (``float()`` would
#: read ``"1_0"`` as 10 and full-width digits as digits)
NUMBER = re.compile(r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?", re.ASCII)

#: file suffixes that ``--joint-stiffness`` and ``--S`` read as a matrix file
MATRIX_SUFFIXES = (".npy", ".csv", ".json", ".txt")


def shown(text, limit: int = QUOTE_LENGTH) -> str:
    """``repr(text)``, cut to ``limit`` characters with an ellipsis, for messages
    (:func:`stiffness_pin.validation.quoted`)."""
    return quoted(text, limit)


def parse_number(text: str, name: str) -> float:
    """One number of the :data:`NUMBER` grammar (spaces around it allowed), else a usage error
    naming ``name``. ``inf``/``nan`` are refused here; options that accept ``inf`` say so
    (:func:`parse_max_condition`, :data:`INFINITY`)."""
    item = text.strip()
    if NON_FINITE.fullmatch(item):
        raise not_finite(name, text)
    if not NUMBER.fullmatch(item):
        raise UsageError(f"{name}: expected a number, got {shown(text)}")
    return check_tiny(float(item), name, text)


def check_tiny(value, name: str, text):
    """Refuse a nonzero magnitude below :data:`MIN_VALUE` (usage error naming ``name``);
    ``value`` is a number or an array, returned unchanged."""
    arr = np.abs(np.asarray(value, dtype=float))
    if np.any((arr > 0) & (arr < MIN_VALUE)):
        raise UsageError(f"{name}: a nonzero |value| must be at least {MIN_VALUE:g} (smaller "
                         f"numbers reach the linear algebra as denormals), got {shown(text)}")
    return value


#: the grammar of a whole number (a seed, a count): ASCII digits with an optional sign
INTEGER = re.compile(r"[+-]?[0-9]+", re.ASCII)
#: a non-finite number as users type it (refused with :func:`.output.not_finite`)
NON_FINITE = re.compile(r"[+-]?(?:inf(?:inity)?|nan)", re.ASCII | re.IGNORECASE)
#: ``inf`` where an option accepts it (``--max-condition inf``: no limit)
INFINITY = re.compile(r"\+?inf(?:inity)?", re.ASCII | re.IGNORECASE)


def parse_integer(text: str, name: str, lo: int | None = None, hi: int | None = None) -> int:
    """One whole number of the :data:`INTEGER` grammar in ``[lo, hi)``, else a usage error
    naming ``name``."""
    item = text.strip()
    if not INTEGER.fullmatch(item):
        raise UsageError(f"{name}: expected an integer, got {shown(text)}")
    value = int(item)
    if (lo is not None and value < lo) or (hi is not None and value >= hi):
        bounds = f">= {lo}" if hi is None else f"< {hi}" if lo is None else f"in [{lo}, {hi})"
        raise UsageError(f"{name}: expected an integer {bounds}, got {shown(text)}")
    return value


def number_type(name: str, lo: float | None = None, hi: float | None = None):
    """A ``type=`` for ``add_argument``: one finite number of the grammar in ``[lo, hi]``
    (``p.add_argument("--l1", type=number_type("--l1", lo=0))``), instead of ``type=float``,
    which reads ``"1_0"`` as 10 and ``"nan"`` as a number."""
    def parse(text: str) -> float:
        value = parse_number(text, name)
        if (lo is not None and value < lo) or (hi is not None and value > hi):
            raise UsageError(f"{name}: expected a number in [{lo}, {hi}], got {shown(text)}")
        return value

    return parse


def integer_type(name: str, lo: int | None = None, hi: int | None = None):
    """A ``type=`` for ``add_argument``: one integer of the grammar in ``[lo, hi)``."""
    return lambda text: parse_integer(text, name, lo, hi)


def number_list(text: str, name: str) -> list[float]:
    """Comma-separated numbers of the :data:`NUMBER` grammar (spaces around each allowed, empty
    items skipped): ``"0, 0,-50"``; ``"0,0,-5 0"`` is refused (an inner space)."""
    items = [x for x in text.split(",") if x.strip() != ""]
    if any(NON_FINITE.fullmatch(x.strip()) for x in items):
        raise not_finite(name, text)
    if not items or not all(NUMBER.fullmatch(x.strip()) for x in items):
        raise UsageError(f"{name}: expected comma-separated numbers, got {shown(text)}")
    return check_tiny([float(x) for x in items], name, text)


def parse_floats(text: str, name: str, size: int | None = None) -> np.ndarray:
    """A comma-separated list of finite numbers with ``|x| <=`` :data:`MAX_VALUE`
    (``--wrench 0,0,-50,0,0,0``)."""
    values = np.array(number_list(text, name))
    if values.size == 0:
        raise UsageError(f"{name}: expected comma-separated numbers, got {shown(text)}")
    if not np.all(np.isfinite(values)):
        raise not_finite(name, text)
    check_magnitude(values, name, text)
    if size is not None and values.size != size:
        raise UsageError(f"{name}: expected {size} values, got {values.size} ({shown(text)})")
    return values


def check_magnitude(values: np.ndarray, name: str, text) -> np.ndarray:
    """Refuse ``|x| >`` :data:`MAX_VALUE` and a nonzero ``|x| <`` :data:`MIN_VALUE` (usage
    error naming ``name``)."""
    if values.size and float(np.max(np.abs(values))) > MAX_VALUE:
        raise too_large(name, text, MAX_VALUE, "SI units")
    return check_tiny(values, name, text)


def parse_tcp(text: str | None) -> np.ndarray | None:
    """``--tcp x,y,z[,roll,pitch,yaw]``: the tool offset from the tip (m, rad, tip frame)."""
    if text is None:
        return None
    values = parse_floats(text, "--tcp")
    if values.size not in (3, 6):
        raise UsageError(f"--tcp: expected x,y,z or x,y,z,roll,pitch,yaw (m, rad), got "
                         f"{values.size} values ({shown(text)})")
    if np.abs(values).max() > 1e6:
        raise too_large("--tcp", text, 1e6, "m, rad")
    return values


def parse_max_condition(value: float | str) -> float:
    """``--max-condition``: a number of the grammar or ``inf`` (no limit), validated as the API
    validates ``max_condition`` (:func:`stiffness_pin.validation.check_max_condition`: ``>= 1``).
    Also the ``type=`` of the option, so a bad value fails while the arguments are parsed."""
    if isinstance(value, str):
        item = value.strip()
        shown_value = shown(value)
        number = float("inf") if INFINITY.fullmatch(item) else float(item) \
            if NUMBER.fullmatch(item) else float("nan")
    else:
        number, shown_value = value, f"{value:g}"
    try:
        return check_max_condition(number)
    except InvalidInputError:
        raise UsageError(f"--max-condition must be a number >= 1, got {shown_value}") from None


# -- robot, configuration and stiffness arguments (shared by analyze, info, map) ---------------

def add_robot_arguments(parser: argparse.ArgumentParser) -> None:
    """``ROBOT`` (catalog name, ``erd:`` name or URDF path), ``--tip`` and ``--lock``."""
    parser.add_argument("robot", metavar="ROBOT",
                        help="a built-in robot name (see 'stiffness-pin robots'), an erd: name "
                        "(see 'stiffness-pin robots --all') or a URDF path")
    parser.add_argument("--tip", help="tip frame (link) to study (default: the catalog's tip, "
                        "or the tip of a chain; a branched tree needs it)")
    parser.add_argument("--lock", action="append", default=[], metavar="JOINT[=VALUE]",
                        help="lock a joint at its neutral value or at VALUE (rad or m); "
                        "comma-separated or repeated")
    parser.add_argument("--tcp", metavar="X,Y,Z[,ROLL,PITCH,YAW]",
                        help="tool offset from the tip frame (m, rad; URDF rpy): the analysed "
                        "tip becomes a frame TIP_tcp there, without editing the URDF")


def add_configuration_arguments(parser: argparse.ArgumentParser, option: str = "--q") -> None:
    """``--q`` (or ``--q0``, the start of a loop or a controller's rest pose) and ``--degrees``."""
    parser.add_argument(option, default="q0", metavar="Q",
                        help="configuration: 'q0' (default, the robot's default configuration), "
                        "'random[:SEED]', or one joint coordinate per velocity coordinate in "
                        "joint order, comma-separated (rad/m; continuous joints take an angle)")
    parser.add_argument("--degrees", action="store_true",
                        help=f"{option} angles (and the printed angles) in degrees")


def add_joint_stiffness_argument(parser: argparse.ArgumentParser) -> None:
    """``--joint-stiffness K``."""
    parser.add_argument("--joint-stiffness", metavar="K",
                        help="K_θ: a scalar, nv comma-separated values (diagonal), or a .npy/.csv/"
                        ".json file with a scalar, a vector or an (nv, nv) matrix (N·m/rad, N/m); "
                        "default: the robot's nominal stiffness")


def add_wrench_arguments(parser: argparse.ArgumentParser) -> None:
    """``--wrench F`` and ``--wrench-frame`` (default world_aligned: the one load rule)."""
    parser.add_argument("--wrench", metavar="F",
                        help="tip wrench fx,fy,fz,mx,my,mz in N and N·m (se3), or the task force "
                        "fx,fy,fz (translation) / fx,fy (planar) in world axes; default: no load")
    parser.add_argument("--wrench-frame", choices=FRAMES, default=WRENCH_FRAME,
                        help=f"frame in which --wrench is given (default {WRENCH_FRAME}: world "
                        "axes at the tip point, a weight or a tool force, a dead load); body: a "
                        "follower load; spatial: world axes, moment about the world origin")


def add_frame_argument(parser: argparse.ArgumentParser) -> None:
    """``--frame``: the frame of the results (default body)."""
    parser.add_argument("--frame", choices=FRAMES, default=FRAME,
                        help=f"frame of J, K_C and the deflection (default {FRAME})")


def add_space_argument(parser: argparse.ArgumentParser, choices: Sequence[str] = SPACES) -> None:
    """``--space`` (default: the robot's default space)."""
    parser.add_argument("--space", choices=tuple(choices), default=None,
                        help="task space (default: the robot's default, se3 for most): se3, "
                        "translation, or a plane of world axes: planar (x, y), planar_xz, "
                        "planar_yz")


def add_mapping_argument(parser: argparse.ArgumentParser,
                         choices: Sequence[str] = MAPPINGS, extra: Sequence[str] = ()) -> None:
    """``--mapping`` (default cct)."""
    parser.add_argument("--mapping", choices=(*choices, *extra), default="cct",
                        help="stiffness mapping of Table II of [G] (default cct)")


def add_solve_arguments(parser: argparse.ArgumentParser, singular: str = "raise") -> None:
    """``--max-condition`` and ``--singular``: the one vocabulary of singular solves (default
    ``singular``: raise for one configuration, mask for a sweep, as the API)."""
    parser.add_argument("--max-condition", type=parse_max_condition, default=MAX_CONDITION,
                        metavar="X",
                        help=f"largest accepted condition number (default {MAX_CONDITION:g}; "
                        "inf: no limit)")
    parser.add_argument("--singular", choices=SINGULAR, default=singular,
                        help=f"at a singular configuration (default {singular}): raise (fail "
                        "with the condition number), pinv (pseudo-inverses), mask (NaN, counted)")


def add_stiffness_check_argument(parser: argparse.ArgumentParser) -> None:
    """``--allow-indefinite``: accept a K_θ that is not symmetric positive definite."""
    parser.add_argument("--allow-indefinite", action="store_true",
                        help="accept a joint stiffness that is not symmetric positive definite "
                        "(zero, negative or indefinite); the output says so")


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
                raise UsageError(f"--lock: expected JOINT or JOINT=VALUE, got {shown(item)}")
            out[name] = _lock_value(name, value) if eq else None
    return out


def _lock_value(name: str, value: str) -> float:
    val = parse_number(value, f"--lock: value of {shown(name)}")
    if abs(val) > 1e6:
        raise too_large(f"--lock: value of {shown(name)}", value, 1e6, "rad, m")
    return val


def robot_from_args(args: argparse.Namespace):
    """Load ``args.robot`` with ``args.tip``, ``args.lock`` and ``args.tcp`` (errors:
    RobotModelError, exit 1)."""
    from ..robot import load_robot
    return load_robot(args.robot, tip=args.tip, lock=parse_lock(getattr(args, "lock", [])),
                      tcp=parse_tcp(getattr(args, "tcp", None)))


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
    :meth:`Robot.configuration_from_theta`.
    """
    text = text.strip()
    if text == "q0":
        q = robot.q0.copy()
        source = getattr(robot, "q0_source", "q0")
        label = "q0" if source in ("q0", "given", "neutral") else f"q0: {source}"
        return q, robot.theta_from_configuration(q), label
    if text == "random" or text.startswith("random:"):
        seed = _seed(text)
        q = robot.random_configuration(np.random.default_rng(seed))
        label = f"random (seed {seed})" if seed is not None else "random (unseeded)"
        return q, robot.theta_from_configuration(q), label
    if any(NON_FINITE.fullmatch(x.strip()) for x in text.split(",")):
        raise not_finite("--q", text)
    try:
        values = np.array(number_list(text, "--q"))
    except UsageError:
        raise UsageError(f"--q: expected q0, random[:SEED] or {robot.nv} comma-separated joint "
                         f"coordinates, got {shown(text)}") from None
    if values.size != robot.nv:
        raise UsageError(f"--q: expected {robot.nv} joint coordinates for {robot.name} "
                         f"({', '.join(robot.joint_names)}), got {values.size} ({shown(text)})")
    if np.abs(values).max() > 1e6:
        raise too_large("--q", text, 1e6, "rad, m")
    if degrees:
        values = np.where(angular_coordinates(robot), np.deg2rad(values), values)
    return robot.configuration_from_theta(values), values, "given"


def _seed(text: str) -> int | None:
    """The seed of ``--q random[:SEED]`` (``None``: unseeded)."""
    seed_text = text.partition(":")[2]
    if not seed_text:
        return None
    if not INTEGER.fullmatch(seed_text.strip()):
        raise UsageError(f"--q: expected random or random:SEED with an integer seed, "
                         f"got {shown(text)}")
    return parse_integer(seed_text, "--q: the seed", 0, 2**63)


def read_input_file(path: Path, option: str, binary: bool = False):
    """The content of a regular file of at most :data:`MAX_FILE_BYTES` (text: UTF-8).

    A FIFO, device or folder is refused before it is opened for reading
    (:func:`stiffness_pin.files.read_bounded`); errors are usage errors naming ``option`` and the
    path (cut), never the file's content.
    """
    return read_bounded(path, max_bytes=MAX_FILE_BYTES, error=UsageError,
                        label=f"{option}: {shown(path, 120)}", binary=binary)


def _load_matrix_file(path: Path, option: str = "--joint-stiffness") -> np.ndarray:
    """A real, finite numeric array from a ``.npy``, ``.json`` or text (``.csv``/``.txt``) file;
    complex, boolean, non-numeric, too deep or out-of-range content is a usage error."""
    suffix = path.suffix.lower()
    if not path.exists():
        raise UsageError(f"{option}: no such file {shown(path, 120)}")
    try:
        if suffix == ".npy":
            import io

            raw = np.load(io.BytesIO(read_input_file(path, option, binary=True)),
                          allow_pickle=False)
            if raw.dtype.kind not in "iuf":
                raise ValueError(f"expected real numbers, the array holds {raw.dtype}")
            arr = np.asarray(raw, dtype=float)
        elif suffix == ".json":
            arr = _json_matrix(read_input_file(path, option))
        else:
            arr = _text_matrix(read_input_file(path, option), option)
    except (ValueError, TypeError, OverflowError, RecursionError, EOFError) as exc:
        msg = " ".join(str(exc).split())[:120] or type(exc).__name__
        if isinstance(exc, RecursionError):
            msg = "nested too deeply"
        raise UsageError(f"{option}: cannot read a numeric matrix from {shown(path, 120)} "
                         f"({msg})") from None
    if not np.all(np.isfinite(arr)):
        raise not_finite(option, path)
    return check_magnitude(arr, option, path)


def _json_matrix(text: str) -> np.ndarray:
    def refuse(name):
        raise ValueError(f"{name} is not a finite number")

    data = json.loads(text, parse_constant=refuse)

    def check(x, depth=0):
        if depth > 2:
            raise ValueError("expected a scalar, a list or a list of lists")
        if isinstance(x, bool) or not isinstance(x, (int, float, list)):
            raise ValueError(f"expected numbers, found {type(x).__name__}")
        if isinstance(x, list):
            for v in x:
                check(v, depth + 1)
        elif not math.isfinite(float(x)):  # an int beyond the float range raises OverflowError
            raise ValueError("numbers must be finite")

    check(data)
    return np.asarray(data, dtype=float)


def _text_matrix(text: str, option: str) -> np.ndarray:
    rows = [r for r in (line.split("#")[0].strip() for line in text.splitlines()) if r]
    if not rows:
        raise ValueError("the file is empty")
    data = [number_list(r.replace(";", ","), option) for r in rows]
    if len({len(r) for r in data}) != 1:
        raise ValueError("rows have different lengths")
    arr = np.asarray(data, dtype=float)
    return arr[0] if arr.shape[0] == 1 else arr


def parse_matrix_option(robot, text: str, option: str) -> np.ndarray:
    """A scalar, a comma list or a ``.npy``/``.csv``/``.json`` file, as an (nv, nv) matrix."""
    if Path(text).suffix.lower() in MATRIX_SUFFIXES:
        arr = _load_matrix_file(Path(text), option)
        arr = arr.item() if arr.size == 1 else arr
    else:
        arr = parse_floats(text, option)
        arr = float(arr[0]) if arr.size == 1 else arr
    try:
        return as_stiffness_matrix(option, arr, robot.nv)
    except InvalidInputError as exc:
        raise UsageError(f"{exc} (from {shown(text)})") from None


def parse_joint_stiffness(robot, text: str | None, *,
                          allow_indefinite: bool = False) -> tuple[np.ndarray, str]:
    """``--joint-stiffness``, or the robot's nominal stiffness when not given.

    Returns ``(K_θ (nv, nv), label)`` with label ``"nominal"`` or ``"given"``. K_θ must be
    symmetric positive definite (a zero, negative or indefinite stiffness has no Cartesian
    stiffness to map) unless ``allow_indefinite`` (``--allow-indefinite``).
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
    if not allow_indefinite and not is_positive_definite(K):
        raise UsageError(
            f"--joint-stiffness must be symmetric positive definite, got {shown(text)} "
            f"(smallest eigenvalue of the symmetric part {_smallest_eigenvalue(K):.4g}); "
            "pass --allow-indefinite to analyse it anyway")
    return K, "given"


def _smallest_eigenvalue(K: np.ndarray) -> float:
    return float(np.linalg.eigvalsh(symmetric_part(K))[0])


def joint_stiffness_units(robot, K: np.ndarray, label: str) -> str:
    """The units of K_θ's diagonal by joint type, and a note when a prismatic joint is
    involved (a scalar ``--joint-stiffness`` is then N/m on that joint)."""
    angular = angular_coordinates(robot)
    if angular.all():
        return "N·m/rad"
    prismatic = [n for j, n in zip(robot.joints, robot.joint_names, strict=True)
                 if not angular[j.idx_v]]
    what = "N/m on prismatic " + ", ".join(prismatic)
    return f"N·m/rad, {what}" + ("" if label == "nominal" else
                                  " (the given value applies there in N/m)")


def coordinate_units(robot, degrees: bool = False) -> str:
    """The units of joint coordinates in joint order: ``rad`` (or ``deg``), or a list when a
    prismatic joint (m) is present."""
    angular = angular_coordinates(robot)
    unit = "deg" if degrees else "rad"
    if angular.all():
        return unit
    return "(" + ", ".join(unit if a else "m" for a in angular) + ")"


def parse_grid_axes(specs: Iterable[str]) -> list[GridAxis]:
    """``--grid JOINT=LO:HI:COUNT`` strings to :class:`~stiffness_pin.workspace.GridAxis`
    (bounds as written: the caller converts degrees)."""
    from ..workspace import GridAxis
    axes = []
    for spec in specs:
        name, eq, rng = spec.partition("=")
        parts = rng.split(":")
        if not eq or not name or len(parts) != 3:
            raise UsageError(f"--grid: grid axis must be JOINT=LO:HI:COUNT; got {shown(spec)}")
        if any(NON_FINITE.fullmatch(x.strip()) for x in parts[:2]):
            raise not_finite("--grid", spec)
        if not (NUMBER.fullmatch(parts[0].strip()) and NUMBER.fullmatch(parts[1].strip())
                and INTEGER.fullmatch(parts[2].strip())):
            raise UsageError(f"--grid: grid axis must be JOINT=LO:HI:COUNT with numbers; got "
                             f"{shown(spec)}")
        lo, hi = parse_number(parts[0], "--grid"), parse_number(parts[1], "--grid")
        count = parse_integer(parts[2], "--grid")
        if max(abs(lo), abs(hi)) > 1e6:
            raise too_large("--grid", spec, 1e6, "rad, m")
        if not 1 <= count <= MAX_GRID_COUNT:
            raise UsageError(f"--grid: COUNT must be between 1 and {MAX_GRID_COUNT}; got "
                             f"{shown(spec)}")
        axes.append(GridAxis(name, lo, hi, count))
    return axes
