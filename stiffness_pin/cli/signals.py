"""SIGINT and SIGTERM in the command line: the exit codes and the output contract.

A command process goes through three stages:

1. **Start-up** (the imports, before :func:`~stiffness_pin.cli.app.main` runs): handlers
   installed by :func:`install_early` at the top of :mod:`stiffness_pin.cli.app`, before
   NumPy, Pinocchio or anything heavy is imported, end the process at once with one line and
   the exit code (130 for SIGINT, 143 for SIGTERM): nothing exists yet to clean up. Only a
   signal in the interpreter's own start (before the first line of the package runs, a few
   milliseconds) still kills the process with Python's defaults (SIGTERM: death by the signal,
   silently; SIGINT: exit 130 by Python's own handler, possibly with a traceback of the import
   it interrupted).
2. **The command** (:func:`command_handlers`): SIGINT raises ``KeyboardInterrupt`` and SIGTERM
   :class:`Terminated` where they land, so every ``finally`` runs (temporary files removed,
   worker processes stopped), and ``main`` prints ``stiffness-pin: interrupted`` /
   ``stiffness-pin: terminated`` and returns 130 / 143.
3. **Committed** (:func:`commit`, called by :func:`~stiffness_pin.cli.output.atomic_write` just
   before it renames a finished temporary file over the output): from then on the signals are
   ignored, the command finishes (its remaining files, its summary) and exits 0. After ``main``
   has chosen its exit code the signals are ignored too (:func:`finish`).

The output contract follows: **a non-zero exit means that no output file was replaced** (the
previous content is intact, no temporary file is left), and **once an output file is replaced
the command exits 0**. Both orders of a signal and the rename keep it: a signal whose handler
runs before :func:`commit` raises before the rename (the temporary file is removed); one that
runs after it is ignored.
"""

from __future__ import annotations

import os
import signal
import sys

EXIT_INTERRUPTED = 130
EXIT_TERMINATED = 143

_SIGNALS = (signal.SIGINT, signal.SIGTERM)
_LINES = {signal.SIGINT: (b"stiffness-pin: interrupted\n", EXIT_INTERRUPTED),
          signal.SIGTERM: (b"stiffness-pin: terminated\n", EXIT_TERMINATED)}

#: "early": the start-up handlers are in place; "committed": an output file was replaced (or
#: the exit code is chosen) and signals are ignored
_STATE: dict = {"early": False, "committed": False, "received": None}


class Terminated(KeyboardInterrupt):
    """SIGTERM in the main process, raised where it lands so that every ``finally`` and
    cleanup runs (temporary files removed, worker processes stopped)."""


def is_command_process() -> bool:
    """Whether this interpreter runs the ``stiffness-pin`` command (the console script or
    ``python -m stiffness_pin``), not a program that imports the package."""
    names = ("stiffness-pin", "stiffness-pin.exe")
    orig = getattr(sys, "orig_argv", None)  # the interpreter's own command line (3.10+)
    if orig is None:  # pragma: no cover - Python 3.9 and older
        argv0 = (getattr(sys, "argv", None) or [""])[0]
        return os.path.basename(argv0) in names or argv0.endswith(
            os.path.join("stiffness_pin", "__main__.py"))
    # a multiprocessing "spawn" child (a Dask worker) copies sys.argv, not orig_argv
    args, i = list(orig[1:]), 0
    while i < len(args) and args[i].startswith("-") and args[i] not in ("-m", "-c", "-"):
        i += 2 if args[i] in ("-X", "-W") else 1
    rest = args[i:]
    return rest[:2] == ["-m", "stiffness_pin"] or (bool(rest) and rest[0] != "-c"
                                                   and os.path.basename(rest[0]) in names)


def _early(signum, frame) -> None:
    line, code = _LINES.get(signum, _LINES[signal.SIGTERM])
    try:
        os.write(2, line)
    except OSError:
        pass
    os._exit(code)


def install_early() -> None:
    """The start-up handlers (stage 1), in a command process only; a program that imports the
    package keeps its own handlers."""
    if not is_command_process():
        return
    try:
        for s in _SIGNALS:
            signal.signal(s, _early)
    except ValueError:  # not the main thread
        return
    _STATE["early"] = True


def command_handlers(saved: dict) -> None:
    """Stage 2: SIGINT → ``KeyboardInterrupt``, SIGTERM → :class:`Terminated` in this process.
    ``saved`` receives each previous handler before it is replaced (for :func:`restore`, even if
    a signal lands in between); off the main thread nothing changes."""
    pid = os.getpid()

    def handler(signum, frame):
        if os.getpid() != pid:  # a forked child before its own handlers: the default action
            signal.signal(signum, signal.SIG_DFL)
            os.kill(os.getpid(), signum)
            return
        if _STATE["committed"]:
            return
        _STATE["received"] = signum
        raise Terminated() if signum == signal.SIGTERM else KeyboardInterrupt()

    _STATE["committed"], _STATE["received"] = False, None
    for s in _SIGNALS:
        try:
            saved[s] = signal.getsignal(s)
            signal.signal(s, handler)
        except ValueError:  # not the main thread (an embedding application): leave them
            saved.pop(s, None)
            return
    global _AT_FORK
    if not _AT_FORK:  # a forked worker gets the default SIGTERM at once: a Python-level
        os.register_at_fork(after_in_child=_default_sigterm)  # handler waits for bytecode
        _AT_FORK = True


_AT_FORK = False


def _default_sigterm() -> None:
    try:
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
    except ValueError:
        pass


def received() -> KeyboardInterrupt | None:
    """The exception of the signal this command received (``KeyboardInterrupt`` or
    :class:`Terminated`), else ``None``: an error that a signal caused on its way (an import it
    broke, a library that turned it into its own exception) is that signal's exit."""
    signum = _STATE["received"]
    if signum is None:
        return None
    return Terminated() if signum == signal.SIGTERM else KeyboardInterrupt()


def swallowed() -> KeyboardInterrupt | None:
    """The signal's exception when the command returned normally although a signal arrived
    before any file was replaced: a library caught the exception on its way (an import's
    ``except``), so the command ran on; it still exits as the signal says. ``None`` once a file
    was replaced (the command then exits 0) or when no signal came."""
    return None if _STATE["committed"] else received()


def commit() -> None:
    """An output file is about to be replaced (stage 3): ignore SIGINT and SIGTERM from now on,
    so the command exits 0 with its files in place. Without :func:`command_handlers` (the API,
    an embedding program) this changes nothing."""
    _STATE["committed"] = True


def finish(saved: dict) -> None:
    """``main`` is returning: in a command process the signals are ignored from here (the exit
    code is chosen); in a program that called ``main`` the previous handlers come back."""
    _STATE["committed"] = True
    if _STATE["early"]:  # SIG_IGN, not a Python handler: the interpreter's finalization resets
        for s in _SIGNALS:  # those to SIG_DFL, and a signal then (Dask's threads joining)
            while True:  # killed the process with the file in place
                try:
                    signal.signal(s, signal.SIG_IGN)
                    break
                except KeyboardInterrupt:  # a pending signal's handler (the exit is chosen)
                    continue
                except (ValueError, OSError):
                    break
        return
    for s, previous in saved.items():
        try:
            signal.signal(s, previous if previous is not None else signal.SIG_DFL)
        except (ValueError, TypeError):
            pass
    _STATE["committed"] = False
