"""Exceptions raised by stiffness-pin.

Every error a user can cause by bad input derives from :class:`InvalidInputError`, itself a
``ValueError``, so callers can catch either. Analysis failures that are not the user's fault in
the usual sense (a singular configuration) have their own classes carrying the figures.
"""

from __future__ import annotations


class StiffnessPinError(Exception):
    """Base class of every exception raised on purpose by stiffness-pin."""


class InvalidInputError(StiffnessPinError, ValueError):
    """A parameter has the wrong shape, type, value or is not finite.

    The message names the parameter and what was expected.
    """


class RobotModelError(InvalidInputError):
    """A robot description (URDF file, catalog name, tip or locked joint) cannot be used."""


class SingularConfigurationError(StiffnessPinError, ArithmeticError):
    """The Jacobian (or the stiffness to invert) is singular or too ill-conditioned to invert.

    Attributes
    ----------
    condition_number:
        The 2-norm condition number that triggered the error (``inf`` when exactly singular).
    limit:
        The largest condition number accepted (``max_condition`` of the call).
    """

    def __init__(self, message: str, condition_number: float, limit: float | None = None):
        super().__init__(message)
        self.condition_number = float(condition_number)
        self.limit = None if limit is None else float(limit)
