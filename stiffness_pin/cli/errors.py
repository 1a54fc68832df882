"""The command line's own exception (the library never raises it)."""

from __future__ import annotations

from ..errors import StiffnessPinError


class UsageError(StiffnessPinError):
    """A bad command-line flag or value (exit code 2), raised by the argument parsing of the CLI.

    Deliberately not an :class:`~stiffness_pin.errors.InvalidInputError`: the CLI maps that
    family by kind (a bad value reaching the API is a usage error, a bad robot file an analysis
    one).
    """
