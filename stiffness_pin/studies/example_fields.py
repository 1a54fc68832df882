"""Demonstration stiffness fields for the variable-stiffness control of [G] Sec. VII-B.

Each is a ``K_ctrl(theta) -> (n, n)`` for
:class:`~stiffness_pin.control.VariableStiffnessController` (``theta`` are joint coordinates θ,
``theta0`` the rest point θ0, ``d = θ − θ0``): two exact fields with the closed form of their
potential ``V_f`` ([G] Lemma 2, Proposition 6), and the paper's two-link K4 of [G] (64),
symmetric but not exact, which fails [G] (84).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from ..control import StiffnessField


def hardening_diagonal(gains, theta0, *, alpha: float = 1.0) -> tuple[StiffnessField, Callable]:
    """``K = diag(k_i (1 + α d_i²))`` (``k = gains``), ``d = θ − θ0``: diagonal
    ``diag(f_i(θ_i))``, symmetric and exact (the simplest law after [G] Proposition 6). Returns
    ``(K, V_f)`` with the closed form ``V_f = Σ k_i (d_i²/2 + α d_i⁴/12)``.
    """
    k = np.asarray(gains, dtype=float)
    a0 = np.asarray(theta0, dtype=float)

    def K(theta):
        d = np.asarray(theta) - a0
        return np.diag(k * (1.0 + alpha * d * d))

    def V(theta):
        d = np.asarray(theta) - a0
        return float(np.sum(k * (0.5 * d * d + alpha * d ** 4 / 12.0)))

    return K, V


def coupled_hessian(gains, theta0, beta: float) -> tuple[StiffnessField, Callable]:
    """A non-diagonal exact field: the Hessian of
    ``U(θ) = Σ ½ k_i d_i² + β Σ_{i<n} (1 − cos(d_i − d_{i+1}))``, ``d = θ − θ0``:

        K = diag(k) + β Σ_i cos(d_i − d_{i+1}) (e_i − e_{i+1})(e_i − e_{i+1})ᵀ.

    Symmetric and exact (a Hessian), positive definite when ``min k > 4|β|``. ``U`` has zero value
    and gradient at θ0, so ``V_f = U`` (returned as the closed form).
    """
    k = np.asarray(gains, dtype=float)
    a0 = np.asarray(theta0, dtype=float)
    n = k.size

    B = np.eye(n - 1, n) - np.eye(n - 1, n, 1)  # rows e_i − e_{i+1}
    Kd = np.diag(k)

    def K(theta):
        d = np.asarray(theta) - a0
        c = beta * np.cos(B @ d)
        return Kd + (B.T * c) @ B

    def V(theta):
        d = np.asarray(theta) - a0
        return float(0.5 * np.sum(k * d * d) + beta * np.sum(1.0 - np.cos(d[:-1] - d[1:])))

    return K, V


def k4_shifted(*, shift=(20.0, 10.0)) -> StiffnessField:
    """The two-link K4 of [G] (64), ``diag(10 sin θ2, 20 cos θ1)``, plus a constant ``diag(shift)``.

    Symmetric but not exact: ``∂K11/∂θ2 = 10 cos θ2 ≠ ∂K12/∂θ1 = 0``. The shift keeps it positive
    definite near the two-link ``θ0 = (1.21, −1.09)`` without changing its (non-)exactness.
    """
    s = np.asarray(shift, dtype=float)

    def K(theta):
        return np.diag([s[0] + 10.0 * math.sin(theta[1]), s[1] + 20.0 * math.cos(theta[0])])

    return K
