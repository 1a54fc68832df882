"""Exceptions raised by stiffness-pin.

Every error a user can cause by bad input derives from :class:`InvalidInputError`, itself a
``ValueError``, so callers can catch either. Analysis failures that are not the user's fault in
the usual sense (a singular configuration) have their own classes carrying the figures.

The families' own exceptions live in their families: ``stiffness_pin.workspace.errors``
(``ClusterError``) and ``stiffness_pin.studies.errors`` (the PROMPT procedure's, [P]); the command
line's ``UsageError`` in ``stiffness_pin.cli.errors``. All derive from
:class:`StiffnessPinError`.

[P]: "Primer Regulated and Oriented Modeling and Parameter Tuning for Stiffness Modeling in
Robotics" (docs/conventions.md).
"""

from __future__ import annotations


class StiffnessPinError(Exception):
    """Base class of every exception raised on purpose by stiffness-pin.

    Every subclass pickles with its attributes (``condition_number``, ``limit``, ...), so an error
    raised in a worker process reaches the caller whole.
    """

    def __reduce__(self):
        return (_rebuild, (type(self), self.args, dict(self.__dict__)))


def _rebuild(cls: type, args: tuple, state: dict) -> StiffnessPinError:
    # the subclasses' __init__ take more than the message: restore the state without calling it
    error = cls.__new__(cls, *args)
    Exception.__init__(error, *args)
    error.__dict__.update(state)
    return error


class InvalidInputError(StiffnessPinError, ValueError):
    """A parameter has the wrong shape, type, value or is not finite.

    The message names the parameter and what was expected.
    """


class RobotModelError(InvalidInputError):
    """A robot description (URDF file, catalog name, tip or locked joint) cannot be used."""


class DataError(InvalidInputError):
    """Identification data that cannot be used: names the file, row and column when it can."""


class SingularConfigurationError(StiffnessPinError, ArithmeticError):
    """The Jacobian (or the stiffness to invert) is singular or too ill-conditioned to invert.

    Attributes
    ----------
    condition_number:
        The 2-norm condition number that triggered the error (``inf`` when exactly singular).
    limit:
        The largest condition number accepted (``max_condition`` of the call; ``inf`` when none).
    """

    def __init__(self, message: str, condition_number: float, limit: float):
        super().__init__(message)
        self.condition_number = float(condition_number)
        self.limit = float(limit)


class ConvergenceError(StiffnessPinError, ArithmeticError):
    """An iterative solve did not converge: the loaded equilibrium (Newton), inverse kinematics,
    the Stewart–Gough forward kinematics, the ODE integrator of the control simulation, the CT
    estimate of identification.

    Attributes
    ----------
    iterations:
        The iterations (or function evaluations) spent, ``None`` when not counted.
    residual:
        The last residual norm reached, ``None`` when the solver reports none.
    """

    def __init__(self, message: str, *, iterations: int | None = None,
                 residual: float | None = None):
        super().__init__(message)
        self.iterations = iterations
        self.residual = None if residual is None else float(residual)


class UnstableEquilibriumError(StiffnessPinError, ArithmeticError):
    """The loaded equilibrium was found but is not stable: its tangent stiffness is not positive
    definite (a buckled state). Attribute ``smallest_eigenvalue``."""

    def __init__(self, message: str, smallest_eigenvalue: float):
        super().__init__(message)
        self.smallest_eigenvalue = float(smallest_eigenvalue)


# -- a failure no other class describes (the command line exits 1 with it) --------------------
# (the command line's own UsageError, exit code 2, lives in stiffness_pin.cli.errors)

class AnalysisError(StiffnessPinError):
    """A failure that no other class describes: a missing optional dependency (matplotlib for
    the plots, Dask distributed for a cluster map), or in the command line a singular
    configuration reported with its command-line context (exit 1)."""
