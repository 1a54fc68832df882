"""Defaults of the control family, importable without Pinocchio or scipy.

The command line (``stiffness-pin control``) registers its parser from these; the simulation
(:mod:`stiffness_pin.control.simulation`) and the expression language
(:mod:`stiffness_pin.control.expressions`) use the same values.
"""

from __future__ import annotations

#: relative tolerance of ``solve_ivp`` (DOP853): measured energy balance ~1e-11 J on runs of ~1 J
DEFAULT_RTOL = 1e-10
#: absolute tolerance of ``solve_ivp``
DEFAULT_ATOL = 1e-10
#: the integrators ``simulate`` accepts (``scipy.integrate.solve_ivp`` methods)
METHODS = ("DOP853", "RK45", "Radau", "LSODA")
#: the language of K_ctrl expressions ([G] (83)), for ``--help``
EXPRESSION_HELP = (
    "EXPR: a matrix expression in theta1..thetan (joint coordinates, rad) and d1..dn "
    "(= theta_i − theta0_i); numbers, pi, + - * / ** @, sin cos tan exp log sqrt tanh sinh cosh "
    "abs atan, diag(a1, ..., an), eye(), nested lists [[..], [..]]. A scalar s means s·I, a "
    "list [a1, ..., an] means diag(a1, ..., an). Example: "
    "'diag(30 + 10*sin(theta2), 20 + 20*cos(theta1))'.")
#: the largest expression file read (bytes)
MAX_EXPRESSION_FILE_BYTES = 1024 * 1024

__all__ = ["DEFAULT_ATOL", "DEFAULT_RTOL", "EXPRESSION_HELP", "MAX_EXPRESSION_FILE_BYTES",
           "METHODS"]
