"""The ``stiffness-pin`` command line: :mod:`.app` is the entry point (parser, command discovery,
exit codes), :mod:`.commands` the subcommands, built on :mod:`.arguments` (option parsing),
:mod:`.output` (JSON, tables, atomic files, the wording of bad values) and :mod:`.progress`.
:class:`UsageError` (:mod:`.errors`) is the command line's own exception."""

from .errors import UsageError

__all__ = ["UsageError"]
