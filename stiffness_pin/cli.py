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

from . import __version__
from .errors import InvalidInputError, StiffnessPinError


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
        from .errors import RobotModelError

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
    target = Path(path)
    folder = target.parent if str(target.parent) else Path(".")
    if not folder.is_dir():
        raise UsageError(f"cannot write {target}: folder {folder} does not exist")
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=folder)
    except OSError as exc:
        raise UsageError(f"cannot write {target}: {exc.strerror}") from None
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        write(tmp_path)
        os.replace(tmp_path, target)
    except BaseException:
        tmp_path.unlink(missing_ok=True)
        raise
    return target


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
