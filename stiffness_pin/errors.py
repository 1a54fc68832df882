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


# -- the command line (stiffness_pin.cli): exit code 2 for UsageError, 1 for AnalysisError ------

class UsageError(StiffnessPinError):
    """A bad command-line flag or value (exit code 2), raised by the argument parsing of the CLI.

    Deliberately not an :class:`InvalidInputError`: the CLI maps that family by kind (a bad
    value reaching the API is a usage error, a bad robot file an analysis one).
    """


class AnalysisError(StiffnessPinError):
    """A failure of a CLI run that no other class describes, such as a missing optional
    dependency or a singular configuration reported with its command-line context (exit 1)."""


class ClusterError(StiffnessPinError, ConnectionError):
    """A Dask scheduler that cannot be reached within the timeout, or a cluster that cannot be
    started (``stiffness_map(..., client=...)``, ``map --dask``; exit 1)."""


# -- the PROMPT procedure (stiffness_pin.studies.prompt) ----------------------------------------

class DegenerateInputError(InvalidInputError):
    """An input for which Hegde's primer value theorem or the PROMPT procedure is not defined."""


class ZeroCoefficientError(DegenerateInputError):
    """A pivotal coefficient ``a_i`` (i ≥ 2) that the primer value theorem divides by is zero.

    Attributes: ``index`` (0-based) and ``value``.
    """

    def __init__(self, message: str, index: int, value: float):
        super().__init__(message)
        self.index = index
        self.value = float(value)


class ZeroAdapterDenominatorError(DegenerateInputError):
    """The denominator of the primer adapter ``h`` vanishes: the constraint cannot fix ``h``.

    Attribute ``denominator``.
    """

    def __init__(self, message: str, denominator: float):
        super().__init__(message)
        self.denominator = float(denominator)


class EqualStiffnessError(ZeroAdapterDenominatorError):
    """``K11 = K22`` in P(7): the primer adapter ``h = F_y / (K11 − K22)`` is undefined."""


class UntunableError(DegenerateInputError):
    """A joint rotation ``Δθ_i`` is zero, so the tuner ``λ_i`` of Sec. 4 of the PROMPT paper is
    undefined.

    Attribute ``index`` (0-based).
    """

    def __init__(self, message: str, index: int):
        super().__init__(message)
        self.index = index
