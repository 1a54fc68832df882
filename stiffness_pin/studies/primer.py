"""Hegde's primer value (HPV) theorem, [P] Appendix II.

Source: [P], "Primer Regulated and Oriented Modeling and Parameter Tuning for Stiffness Modeling
in Robotics" (equations cited ``[P] (N)``). Two linear equations in ``n`` unknowns, the *virtual
pivotal* ``Σ a_i X_i = b`` and the *constraint* ``Σ c_i X_i = d``, have the particular solution
``X = r h`` with the ratios of :func:`primer_ratios` and the primer adapter ``h`` of
:func:`primer_value`. The PROMPT procedure (:mod:`stiffness_pin.studies.prompt`) applies it
twice: to [P] (5)–(6) with ``d = F_y`` known, and to the first row [P] (10) of [P] (9) with
``b = (Jᵀ F)_1`` known.
"""

from __future__ import annotations

import numpy as np

from ..errors import InvalidInputError
from ..validation import as_float_array, as_vector, check_finite, real_scalar
from .errors import ZeroAdapterDenominatorError, ZeroCoefficientError

#: relative tolerance under which a divisor of the HPV theorem counts as zero
DEGENERATE_RTOL = 1e-12


def coefficient_vector(name: str, value) -> np.ndarray:
    """``value`` as a finite vector of at least two coefficients (a copy)."""
    arr = as_float_array(name, value)
    if arr.ndim != 1 or arr.shape[0] < 2:
        raise InvalidInputError(
            f"{name} must be a vector of at least 2 coefficients; got shape {arr.shape}")
    return check_finite(name, arr.astype(float, copy=True))


def primer_ratios(a) -> np.ndarray:
    """The ratios ``r`` with ``X = r h`` of the HPV theorem (Appendix II) for coefficients ``a``.

    ``r_1 = −1``, ``r_{i+1} = a_i/a_{i+1} − 1`` for ``i = 1 … n−2``, ``r_n = a_{n−1}/a_n + 1``,
    so that ``Σ a_i r_i = a_n`` (the sum telescopes). ``a_2 … a_n`` are divisors and must be
    non-zero (:class:`ZeroCoefficientError`; ``|a_i| <= 1e-12 max|a|`` counts as zero, since the
    ratios then carry no reliable digits of the other coefficients); ``a_1`` may be anything.
    """
    a = coefficient_vector("a", a)
    n = a.size
    scale = float(np.max(np.abs(a)))
    for i in range(1, n):
        if abs(a[i]) <= DEGENERATE_RTOL * scale:
            raise ZeroCoefficientError(
                f"a[{i}] = {a[i]!r}: the primer value theorem divides by a_{i + 1} (a_2 … a_n "
                f"must be non-zero, relative to max|a| = {scale:.6g})", i, a[i])
    r = np.empty(n)
    r[0] = -1.0
    r[1:n - 1] = a[:n - 2] / a[1:n - 1] - 1.0
    r[n - 1] = a[n - 2] / a[n - 1] + 1.0
    return r


def primer_value(a, c=None, d=None, b=None) -> tuple[np.ndarray, float]:
    """Hegde's primer value theorem (Appendix II): one solution ``X`` of two linear equations.

    The *virtual pivotal* equation ``Σ a_i X_i = b`` and the *constraint* ``Σ c_i X_i = d`` are
    solved by ``X = r h`` with the ratios of :func:`primer_ratios`
    (``X_1 = −h``, ``X_{i+1} = (a_i/a_{i+1} − 1) h``, ``X_n = (a_{n−1}/a_n + 1) h``), which gives
    ``Σ a_i X_i = a_n h`` for every ``h``. The primer adapter ``h`` is

    - ``h = d / (−c_1 + Σ_{i=1}^{n−2} c_{i+1} (a_i/a_{i+1} − 1) + c_n (a_{n−1}/a_n + 1))`` when
      ``d`` is known (``b`` unknown; it is then ``a_n h``);
    - ``h = b / a_n`` when ``b`` is known (``c`` is not used and may be ``None``).

    Give exactly one of ``d`` (with ``c``) and ``b``. With ``n`` unknowns the two equations leave
    ``n − 2`` degrees of freedom: the theorem picks one particular solution.

    Returns
    -------
    (X, h)

    Raises
    ------
    ZeroCoefficientError
        ``a_i = 0`` for some ``i ≥ 2`` (a divisor).
    ZeroAdapterDenominatorError
        The denominator of ``h`` is zero (relative to the size of its terms, 1e-12).
    InvalidInputError
        Fewer than two unknowns, mismatched lengths, non-finite values, or not exactly one of
        ``d`` and ``b``.
    """
    if (d is None) == (b is None):
        raise InvalidInputError(
            "primer_value needs exactly one of d (the constraint's right-hand side, with c) "
            "and b (the pivotal right-hand side)")
    r = primer_ratios(a)
    a = coefficient_vector("a", a)
    if b is not None:
        h = real_scalar("b", b) / a[-1]
        return r * h, float(h)
    if c is None:
        raise InvalidInputError("c (the constraint coefficients) is required when d is given")
    c = as_vector("c", c, a.size)
    d = real_scalar("d", d)
    denominator = float((c * r).sum())
    # the size of the terms before cancellation: r_i = a_i/a_{i+1} ∓ 1 with both parts counted
    ratio = np.abs(np.concatenate(([0.0], a[:-1] / a[1:])))
    scale = float(np.sum(np.abs(c) * (ratio + 1.0)))
    if scale == 0.0 or abs(denominator) <= DEGENERATE_RTOL * scale:
        raise ZeroAdapterDenominatorError(
            f"the denominator of the primer adapter h, Σ c_i r_i = {denominator!r}, is zero "
            f"(relative to {scale:.6g}): the constraint does not determine h", denominator)
    h = d / denominator
    return r * h, float(h)


__all__ = ["DEGENERATE_RTOL", "primer_ratios", "primer_value"]
