"""Exceptions of the PROMPT procedure ([P], :mod:`stiffness_pin.studies.prompt`).

They derive from the core's :class:`~stiffness_pin.errors.InvalidInputError` (an input for which
[P]'s procedure or Hegde's primer value theorem is not defined), so callers can catch either.
Importable without Pinocchio or scipy.
"""

from __future__ import annotations

from ..errors import InvalidInputError


class DegenerateInputError(InvalidInputError):
    """An input for which Hegde's primer value theorem ([P] Appendix II) or the PROMPT procedure
    is not defined."""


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
    """``K11 = K22`` in [P] (7): the primer adapter ``h = F_y / (K11 − K22)`` is undefined."""


class UntunableError(DegenerateInputError):
    """A joint rotation ``Δθ_i`` is zero, so the tuner ``λ_i`` of [P] Sec. 4 is undefined.

    Attribute ``index`` (0-based).
    """

    def __init__(self, message: str, index: int):
        super().__init__(message)
        self.index = index


__all__ = ["DegenerateInputError", "EqualStiffnessError", "UntunableError",
           "ZeroAdapterDenominatorError", "ZeroCoefficientError"]
