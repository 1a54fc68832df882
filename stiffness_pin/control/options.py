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
#: the longest simulated time of one run (s): ``duration``, and for a guided cycle
#: ``cycles × period`` plus its settling time (``simulate``, ``stiffness-pin control``)
MAX_DURATION = 1000.0
#: the most output samples of one run
MAX_SAMPLES = 100_000
#: the solver's work is bounded by ``max_evaluations`` (default 2,000,000 right-hand sides);
#: a run is stopped early, with the cause, once this many evaluations project past the bound
#: (steps collapsed on a very stiff or singular loop) or the state grows past these bounds
#: (an unstable loop)
EARLY_CHECK_EVALUATIONS = 20_000
MAX_JOINT_SPEED = 1e4  # rad/s (or m/s): far beyond any physical arm

__all__ = ["DEFAULT_ATOL", "DEFAULT_RTOL", "EARLY_CHECK_EVALUATIONS", "EXPRESSION_HELP",
           "MAX_DURATION", "MAX_EXPRESSION_FILE_BYTES", "MAX_JOINT_SPEED", "MAX_SAMPLES",
           "METHODS"]
