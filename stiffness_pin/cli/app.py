"""The ``stiffness-pin`` command line: the parser, the subcommands, ``main`` and the exit codes.

Each subcommand lives in its own module of :mod:`stiffness_pin.cli.commands` and defines
``register(subparsers)``, which adds a parser and sets ``func=run(args) -> int``. Modules are
discovered, so adding a command is adding a file. The commands build on the shared
:mod:`.arguments` (option parsing), :mod:`.output` (JSON, tables, atomic files) and
:mod:`.progress`; none of them imports this module.

Exit codes (:func:`exit_code`): 0 success; 2 usage error (bad flag or value, raised as
:class:`~stiffness_pin.errors.UsageError`, or an ``InvalidInputError`` from a value given on the
command line); 1 analysis error (bad URDF or robot description, singular configuration,
:class:`~stiffness_pin.errors.AnalysisError`, …); 130 interrupted. Errors print one line on
stderr; ``--debug`` shows the traceback.
"""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import sys
import traceback
from collections.abc import Sequence

from .. import __version__
from ..errors import InvalidInputError, RobotModelError, StiffnessPinError, UsageError
from . import commands

EXIT_OK = 0
EXIT_ANALYSIS = 1
EXIT_USAGE = 2
EXIT_INTERRUPTED = 130


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, exit 2, as argparse does, without the usage dump
        raise UsageError(f"{self.prog}: {message}")


def build_parser() -> argparse.ArgumentParser:
    """The ``stiffness-pin`` parser with every module of :mod:`.commands` registered."""
    parser = _Parser(
        prog="stiffness-pin",
        description="Stiffness mappings (CT, CCT, ECT) of URDF robots with Pinocchio.",
    )
    parser.add_argument("--version", action="version", version=f"stiffness-pin {__version__}")
    parser.add_argument("--debug", action="store_true", help="show tracebacks on errors")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for info in sorted(pkgutil.iter_modules(commands.__path__), key=lambda m: m.name):
        module = importlib.import_module(f"{commands.__name__}.{info.name}")
        module.register(sub)
    return parser


def exit_code(exc: StiffnessPinError) -> int:
    """2 for a usage error, 1 for an analysis error.

    A bad value reaching the API from a flag (``InvalidInputError``) is a usage error; a bad
    robot file or description (``RobotModelError``, an ``InvalidInputError`` too) is an analysis
    error, as is every other :class:`~stiffness_pin.errors.StiffnessPinError`.
    """
    if isinstance(exc, UsageError):
        return EXIT_USAGE
    if isinstance(exc, InvalidInputError) and not isinstance(exc, RobotModelError):
        return EXIT_USAGE
    return EXIT_ANALYSIS


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``stiffness-pin`` with ``argv`` (default ``sys.argv[1:]``); returns the exit code."""
    argv = list(sys.argv[1:] if argv is None else argv)
    debug = "--debug" in argv
    try:
        parser = build_parser()
        args = parser.parse_args(argv)
        if not getattr(args, "func", None):
            parser.print_help(sys.stderr)
            return EXIT_USAGE
        return int(args.func(args) or EXIT_OK)
    except StiffnessPinError as exc:
        return _fail(exc, exit_code(exc), debug)
    except KeyboardInterrupt:
        print("stiffness-pin: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        return EXIT_OK
    except Exception as exc:  # unexpected: still one line unless --debug
        return _fail(exc, EXIT_ANALYSIS, debug, prefix="internal error: ")


def _fail(exc: BaseException, code: int, debug: bool, prefix: str = "") -> int:
    if debug:
        traceback.print_exception(exc)
    msg = " ".join(str(exc).split()) or type(exc).__name__
    if not msg.startswith("stiffness-pin"):
        msg = f"stiffness-pin: error: {prefix}{msg}"
    print(msg, file=sys.stderr)
    return code


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
