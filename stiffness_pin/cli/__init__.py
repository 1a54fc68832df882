"""The ``stiffness-pin`` command line: :mod:`.app` is the entry point (parser, command discovery,
exit codes), :mod:`.commands` the subcommands, built on :mod:`.arguments` (option parsing),
:mod:`.output` (JSON, tables, atomic files, the wording of bad values) and :mod:`.progress`.
:class:`UsageError` (:mod:`.errors`) is the command line's own exception."""

from . import signals
from .errors import UsageError

# the first thing a command process does (before argparse, NumPy, Pinocchio): a signal from here
# on is one line and its exit code (stiffness_pin.cli.signals, stage 1)
signals.install_early()

__all__ = ["UsageError"]
