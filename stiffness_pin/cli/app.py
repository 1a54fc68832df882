"""The ``stiffness-pin`` command line: the parser, the subcommands, ``main`` and the exit codes.

Each subcommand lives in its own module of :mod:`stiffness_pin.cli.commands` and defines
``register(subparsers)``, which adds a parser and sets ``func=run(args) -> int``. Modules are
discovered, so adding a command is adding a file. The commands build on the shared
:mod:`.arguments` (option parsing), :mod:`.output` (JSON, tables, atomic files) and
:mod:`.progress`; none of them imports this module.

Exit codes (:func:`exit_code`): 0 success; 2 usage error (bad flag or value, raised as
:class:`~stiffness_pin.errors.UsageError`, or an ``InvalidInputError`` from a value given on the
command line, or a file that cannot be read or written); 1 analysis error (bad URDF or robot
description, singular configuration, :class:`~stiffness_pin.errors.AnalysisError`, …); 130
interrupted (SIGINT), 143 terminated (SIGTERM). Errors print one line on stderr; ``--debug``
(before or after the subcommand) shows the traceback. Every exit path removes temporary files and
stops worker processes quietly; no Python warning reaches the user.

Signals (:mod:`.signals`): the start-up handlers are installed before anything heavy is imported
(by ``stiffness_pin.cli`` itself; this module imports NumPy only inside :func:`main`); a signal
during the command is its exit code whatever error it caused on its way (an import it broke, a
library that turned it into its own exception); and the output contract holds: a non-zero
exit means that no output file was replaced; once one is replaced the command exits 0.

Values that start with a minus sign are values, not flags (``--q -0.5,0,1``, ``--wrench
-50,0,0,0,0,0``), as users type them.
"""

from __future__ import annotations

import argparse
import importlib
import os
import pkgutil
import re
import sys
import traceback
import warnings
from collections.abc import Sequence

from .. import __version__
from ..errors import InvalidInputError, RobotModelError, StiffnessPinError
from . import commands, signals
from .errors import UsageError
from .signals import EXIT_INTERRUPTED, EXIT_TERMINATED, Terminated

EXIT_OK = 0
EXIT_ANALYSIS = 1
EXIT_USAGE = 2

#: the longest error line printed (a message quoting a huge value is cut)
MAX_MESSAGE = 1000

#: a value that starts like a negative number (or -inf, -nan): argparse's own test only knows
#: plain numbers, so ``--q -0.5,0,1`` would be read as an unknown flag
_NEGATIVE_VALUE = re.compile(r"^-(\d|\.\d|inf|nan)", re.IGNORECASE)


class _Parser(argparse.ArgumentParser):
    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = _NEGATIVE_VALUE  # argparse's hook for "-1" values

    def parse_args(self, args=None, namespace=None):  # each unrecognized value quoted, cut
        parsed, extras = self.parse_known_args(args, namespace)
        if extras:
            from ..validation import quoted

            self.error("unrecognized arguments: " + " ".join(quoted(a) for a in extras))
        return parsed

    def error(self, message: str):  # one line, exit 2, as argparse does, without the usage dump
        from .output import cut_values  # argparse echoes whole values: cut them to 60

        raise UsageError(f"{self.prog}: {cut_values(message)}")


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The ``stiffness-pin`` parser with every module of :mod:`.commands` registered, or only the
    module of ``command`` (``<command>.py`` or ``*_<command>.py``) when there is exactly one:
    for start-up time, a command does not import what the other commands use."""
    parser = _Parser(
        prog="stiffness-pin",
        description="Stiffness mappings (CT, CCT, ECT) of URDF robots with Pinocchio.",
    )
    parser.add_argument("--version", action="version", version=f"stiffness-pin {__version__}")
    parser.add_argument("--debug", action="store_true", help="show tracebacks on errors")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    names = sorted(info.name for info in pkgutil.iter_modules(commands.__path__))
    chosen = [n for n in names if command is not None and (n == command
                                                           or n.endswith(f"_{command}"))]
    for name in chosen if len(chosen) == 1 else names:
        importlib.import_module(f"{commands.__name__}.{name}").register(sub)
    _add_debug(sub)  # --debug after the subcommand too, at every level (identify joints …)
    return parser


def _add_debug(subparsers) -> None:
    for command in subparsers.choices.values():
        if "--debug" not in command._option_string_actions:
            command.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                                 help="show tracebacks on errors")
        for action in command._actions:
            if isinstance(action, argparse._SubParsersAction):
                _add_debug(action)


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
    import numpy as np  # under the start-up handlers: a signal here is _exit with its line

    saved: dict = {}
    try:
        try:  # a signal anywhere in here is one line and its exit code
            signals.command_handlers(saved)
            argv = list(sys.argv[1:] if argv is None else argv)
            debug = "--debug" in argv
            if sys.stdout is None or sys.stdout.closed:
                return _fail(UsageError("standard output is closed"), EXIT_USAGE, debug)
            with warnings.catch_warnings(), np.errstate(all="ignore"):
                warnings.simplefilter("ignore")  # non-finite results are checked, never warned
                return _run(argv, debug)
        except KeyboardInterrupt as exc:  # Terminated too, outside _run (its imports, its end)
            return _stopped(exc)
    finally:
        signals.finish(saved)


def _stopped(exc: KeyboardInterrupt) -> int:
    terminated = isinstance(exc, Terminated)
    try:
        print(f"stiffness-pin: {'terminated' if terminated else 'interrupted'}", file=sys.stderr)
    except (OSError, ValueError, AttributeError):
        pass
    return EXIT_TERMINATED if terminated else EXIT_INTERRUPTED


def _run(argv: list[str], debug: bool) -> int:
    from .output import take_notes

    take_notes()  # none left from an earlier run in this process
    try:
        parser = build_parser(next((a for a in argv if not a.startswith("-")), None))
        args = parser.parse_args(argv)
        if not getattr(args, "func", None):  # no command: the short usage, one line
            return _fail(UsageError(_short_usage(parser)), EXIT_USAGE, debug)
        code = int(args.func(args) or EXIT_OK)
        signalled = signals.swallowed()
        if signalled is not None:
            return _stopped(signalled)
        sys.stdout.flush()
        from .output import print_notes

        print_notes()
        return code
    except StiffnessPinError as exc:
        return _fail(exc, exit_code(exc), debug)
    except KeyboardInterrupt as exc:  # SIGINT, or SIGTERM (Terminated)
        return _stopped(exc)
    except BrokenPipeError:
        _silence_stdout()
        return EXIT_OK
    except (OSError, UnicodeError, RecursionError, OverflowError, MemoryError) as exc:
        return _fail(UsageError(_input_problem(exc)), EXIT_USAGE, debug, cause=exc)
    except Exception as exc:  # unexpected: still one line unless --debug
        return _fail(exc, EXIT_ANALYSIS, debug, prefix="internal error: ")


def _short_usage(parser: argparse.ArgumentParser) -> str:
    """``usage: stiffness-pin COMMAND …`` with the commands, in one line."""
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return (f"stiffness-pin: usage: stiffness-pin [--version] [--debug] COMMAND ...; a command "
            f"is required: {', '.join(sub.choices)} (stiffness-pin --help describes them)")


def _input_problem(exc: BaseException) -> str:
    """The one line for an error that only the input can cause (a file, a size, a depth)."""
    if isinstance(exc, OSError):
        name = exc.filename if exc.filename is not None else ""
        shown = f"{str(name)[:120]!r}: " if name != "" else ""
        return f"{shown}{exc.strerror or exc}"
    if isinstance(exc, RecursionError):
        return "the input is nested too deeply"
    if isinstance(exc, MemoryError):
        return "not enough memory for this input (reduce its size)"
    if isinstance(exc, UnicodeError):
        return f"the input is not valid UTF-8 text ({exc.reason})" \
            if isinstance(exc, UnicodeDecodeError) else f"text encoding error ({exc})"
    return f"a number is out of range ({exc})"


def _silence_stdout() -> None:
    """After a closed pipe, point stdout at /dev/null so the exit-time flush stays quiet."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError):
        pass


def _fail(exc: BaseException, code: int, debug: bool, prefix: str = "",
          cause: BaseException | None = None) -> int:
    signalled = signals.received()
    if signalled is not None:  # the error is the signal's doing: its exit, its one line
        return _stopped(signalled)
    if debug:
        traceback.print_exception(cause or exc)
    msg = " ".join(str(exc).split()) or type(exc).__name__
    from .output import take_notes  # a note before an error is folded into its one line

    notes = take_notes()
    if notes:
        msg = f"{msg} ({'; '.join(notes)})"
    if not msg.startswith("stiffness-pin"):
        msg = f"stiffness-pin: error: {prefix}{msg}"
    if len(msg) > MAX_MESSAGE:
        msg = msg[:MAX_MESSAGE - 1] + "…"
    try:
        print(msg, file=sys.stderr)
    except (OSError, ValueError, AttributeError):  # no stderr either: the exit code says it
        pass
    return code


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
