"""Demonstration stiffness fields for the variable-stiffness control of Sec. VII-B.

Each is a ``K_ctrl(angles) -> (n, n)`` for
:class:`~stiffness_pin.control.VariableStiffnessController` (``angles`` are joint coordinates ξ,
``angles0`` the rest point ξ0, ``d = ξ − ξ0``): two exact fields with the closed form of their
potential ``V_f`` (Lemma 2, Proposition 6), and the paper's two-link K4 of (64), symmetric but not
exact, which fails (84).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from ..control import StiffnessField


def hardening_diagonal(k, angles0, *, alpha: float = 1.0) -> tuple[StiffnessField, Callable]:
    """``K = diag(k_i (1 + α d_i²))``, ``d = ξ − ξ0``: diagonal ``diag(f_i(ξ_i))``, symmetric and
    exact (the simplest law after Proposition 6). Returns ``(K, V_f)`` with the closed form
    ``V_f = Σ k_i (d_i²/2 + α d_i⁴/12)``.
    """
    k = np.asarray(k, dtype=float)
    a0 = np.asarray(angles0, dtype=float)

    def K(angles):
        d = np.asarray(angles) - a0
        return np.diag(k * (1.0 + alpha * d * d))

    def V(angles):
        d = np.asarray(angles) - a0
        return float(np.sum(k * (0.5 * d * d + alpha * d ** 4 / 12.0)))

    return K, V


def coupled_hessian(k, angles0, beta: float) -> tuple[StiffnessField, Callable]:
    """A non-diagonal exact field: the Hessian of
    ``U(ξ) = Σ ½ k_i d_i² + β Σ_{i<n} (1 − cos(d_i − d_{i+1}))``, ``d = ξ − ξ0``:

        K = diag(k) + β Σ_i cos(d_i − d_{i+1}) (e_i − e_{i+1})(e_i − e_{i+1})ᵀ.

    Symmetric and exact (a Hessian), positive definite when ``min k > 4|β|``. ``U`` has zero value
    and gradient at ξ0, so ``V_f = U`` (returned as the closed form).
    """
    k = np.asarray(k, dtype=float)
    a0 = np.asarray(angles0, dtype=float)
    n = k.size

    B = np.eye(n - 1, n) - np.eye(n - 1, n, 1)  # rows e_i − e_{i+1}
    Kd = np.diag(k)

    def K(angles):
        d = np.asarray(angles) - a0
        c = beta * np.cos(B @ d)
        return Kd + (B.T * c) @ B

    def V(angles):
        d = np.asarray(angles) - a0
        return float(0.5 * np.sum(k * d * d) + beta * np.sum(1.0 - np.cos(d[:-1] - d[1:])))

    return K, V


def k4_shifted(*, shift=(20.0, 10.0)) -> StiffnessField:
    """The two-link K4 of (64), ``diag(10 sin ξ2, 20 cos ξ1)``, plus a constant ``diag(shift)``.

    Symmetric but not exact: ``∂K11/∂ξ2 = 10 cos ξ2 ≠ ∂K12/∂ξ1 = 0``. The shift keeps it positive
    definite near the two-link ``ξ0 = (1.21, −1.09)`` without changing its (non-)exactness.
    """
    s = np.asarray(shift, dtype=float)

    def K(angles):
        return np.diag([s[0] + 10.0 * math.sin(angles[1]), s[1] + 20.0 * math.cos(angles[0])])

    return K
