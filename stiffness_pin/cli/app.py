"""The ``stiffness-pin`` command line: a thin layer over the public API.

Each subcommand lives in its own module of :mod:`stiffness_pin.commands` and defines
``register(subparsers)``, which adds a parser and sets ``func=run(args) -> int``. Modules are
discovered, so adding a command is adding a file.

Exit codes: 0 success; 2 usage error (bad flag or value, raised as :class:`UsageError` or
``InvalidInputError`` from argument parsing); 1 analysis error (bad URDF, singular
configuration, …). Errors print one line on stderr; ``--debug`` shows the traceback.
"""

from __future__ import annotations

import argparse
import importlib
import json
import os
import pkgutil
import sys
import tempfile
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from .. import __version__
from ..errors import InvalidInputError, StiffnessPinError


class UsageError(Exception):
    """A bad command-line value: exit code 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, exit 2, as argparse does, without the usage dump
        raise UsageError(f"{self.prog}: {message}")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="stiffness-pin",
        description="Stiffness mappings (CT, CCT, ECT) of URDF robots with Pinocchio.",
    )
    parser.add_argument("--version", action="version", version=f"stiffness-pin {__version__}")
    parser.add_argument("--debug", action="store_true", help="show tracebacks on errors")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    from . import commands

    for info in sorted(pkgutil.iter_modules(commands.__path__), key=lambda m: m.name):
        module = importlib.import_module(f"{commands.__name__}.{info.name}")
        module.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    debug = "--debug" in argv
    try:
        parser = build_parser()
        args = parser.parse_args(argv)
        if not getattr(args, "func", None):
            parser.print_help(sys.stderr)
            return 2
        return int(args.func(args) or 0)
    except UsageError as exc:
        return _fail(exc, 2, debug)
    except InvalidInputError as exc:
        # a bad value reaching the API from a flag is a usage error; a bad file is an analysis one
        from ..errors import RobotModelError

        return _fail(exc, 1 if isinstance(exc, RobotModelError) else 2, debug)
    except StiffnessPinError as exc:
        return _fail(exc, 1, debug)
    except AnalysisError as exc:
        return _fail(exc, 1, debug)
    except KeyboardInterrupt:
        print("stiffness-pin: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 0
    except Exception as exc:  # unexpected: still one line unless --debug
        return _fail(exc, 1, debug, prefix="internal error: ")


class AnalysisError(Exception):
    """A failure of the analysis itself (exit code 1) that is not a StiffnessPinError."""


def _fail(exc: BaseException, code: int, debug: bool, prefix: str = "") -> int:
    if debug:
        import traceback

        traceback.print_exception(exc)
    msg = " ".join(str(exc).split()) or type(exc).__name__
    if not msg.startswith("stiffness-pin"):
        msg = f"stiffness-pin: error: {prefix}{msg}"
    print(msg, file=sys.stderr)
    return code


# -- helpers shared by the subcommands -------------------------------------------------------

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


def to_jsonable(obj):
    """Numbers as plain floats, arrays as nested lists, for ``--format json``."""
    if isinstance(obj, dict):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return to_jsonable(obj.tolist())
    if isinstance(obj, (np.floating, float)):
        f = float(obj)
        return f if np.isfinite(f) else None
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    return obj


def print_json(obj) -> None:
    json.dump(to_jsonable(obj), sys.stdout, indent=2, allow_nan=False)
    sys.stdout.write("\n")


def atomic_write(path: str | os.PathLike, write: Callable[[Path], None]) -> Path:
    """Write ``path`` through a temporary file in the same folder, then rename it into place.

    ``write(tmp_path)`` fills the temporary file; on any failure it is removed and ``path`` is
    left untouched, so a failed run leaves no partial file.
    """
    target = check_output_path(path)
    folder = target.parent
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=folder)
    except OSError as exc:
        raise UsageError(f"cannot write {target}: {exc.strerror}") from None
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        write(tmp_path)
        os.chmod(tmp_path, 0o666 & ~_umask())  # mkstemp creates 0600: give the usual mode
        os.replace(tmp_path, target)
    except OSError as exc:
        tmp_path.unlink(missing_ok=True)
        raise UsageError(f"cannot write {target}: {exc.strerror or exc}") from None
    except BaseException:
        tmp_path.unlink(missing_ok=True)
        raise
    return target


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def check_output_path(path: str | os.PathLike, option: str = "") -> Path:
    """Fail early (usage error) when ``path`` cannot be an output file: a folder, or in a
    folder that does not exist. Call it before a long computation."""
    target = Path(path)
    where = f"{option}: " if option else ""
    if target.is_dir():
        raise UsageError(f"{where}cannot write {target}: it is a directory, expected a file name")
    folder = target.parent if str(target.parent) else Path(".")
    if not folder.is_dir():
        raise UsageError(f"{where}cannot write {target}: folder {folder} does not exist")
    return target


# -- robot, configuration and stiffness arguments (shared by analyze, info, map) ---------------

JSON_ORDER = "linear-angular"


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
            if eq:
                try:
                    val = float(value)
                except ValueError:
                    raise UsageError(f"--lock: value of {name!r} is not a number: {value!r}") \
                        from None
                if not np.isfinite(val):
                    raise UsageError(f"--lock: value of {name!r} must be finite, got {value!r}")
                out[name] = val
            else:
                out[name] = None
    return out


def robot_from_args(args: argparse.Namespace):
    """Load ``args.robot`` with ``args.tip`` and ``args.lock`` (errors: RobotModelError, exit 1)."""
    from ..robot import load_robot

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
        seed_text = text.partition(":")[2]
        try:
            seed = int(seed_text) if seed_text else None
        except ValueError:
            raise UsageError(f"--q: expected random or random:SEED with an integer seed, "
                             f"got {text!r}") from None
        if seed is not None and seed < 0:
            raise UsageError(f"--q: the seed must be non-negative, got {seed}")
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
    except UsageError:
        raise
    except (ValueError, TypeError, OSError) as exc:
        msg = " ".join(str(exc).split())
        raise UsageError(f"--joint-stiffness: cannot read a numeric matrix from {str(path)!r} "
                         f"({msg})") from None


MATRIX_SUFFIXES = (".npy", ".csv", ".json", ".txt")


def parse_matrix_option(robot, text: str, option: str) -> np.ndarray:
    """A scalar, a comma list or a ``.npy``/``.csv``/``.json`` file, as an (nv, nv) matrix."""
    from ..validation import as_stiffness_matrix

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
        from ..validation import as_stiffness_matrix

        return as_stiffness_matrix("nominal_stiffness", robot.nominal_stiffness, robot.nv), \
            "nominal"
    K = parse_matrix_option(robot, text, "--joint-stiffness")
    return K, "given"


def format_matrix(M: np.ndarray, indent: str = "  ", width: int = 12,
                  zero_below: float = 0.0) -> str:
    """Rows of ``M`` with aligned ``%.5g`` numbers; entries with ``|x| < zero_below`` print as 0
    (rounding noise of a matrix whose scale is much larger; JSON keeps every digit)."""
    M = np.atleast_2d(np.asarray(M, dtype=float))
    M = np.where(np.abs(M) < zero_below, 0.0, M)
    return "\n".join(indent + " ".join(f"{x:>{width}.5g}" for x in row) for row in M)


def format_vector(v, fmt: str = ".5g") -> str:
    return "[" + ", ".join(f"{float(x):{fmt}}" for x in np.ravel(v)) + "]"


class Progress:
    """A progress line on stderr for long runs; silent with ``quiet`` or when not needed."""

    def __init__(self, total: int, label: str, quiet: bool = False, min_total: int = 1):
        self.total, self.label = total, label
        self.enabled = not quiet and total >= min_total
        self._last = -1

    def update(self, done: int) -> None:
        if not self.enabled:
            return
        pct = int(100 * done / max(self.total, 1))
        if pct != self._last:
            self._last = pct
            sys.stderr.write(f"\r{self.label}: {done}/{self.total} ({pct}%)")
            sys.stderr.flush()

    def close(self) -> None:
        if self.enabled:
            sys.stderr.write("\n")
            sys.stderr.flush()


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
