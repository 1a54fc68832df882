"""Defaults of the studies' command-line options, importable without Pinocchio or scipy.

``stiffness-pin --help`` registers the ``prompt`` and ``loop`` parsers from these without loading
the numerical modules; :mod:`stiffness_pin.studies.prompt` and
:mod:`stiffness_pin.studies.closed_paths` use the same values.
"""

from __future__ import annotations

#: [P]: link lengths of the two-link arm with a wrist (those of [G] Sec. VI-A), m
PROMPT_L1 = 0.29
PROMPT_L2 = 0.23
#: [P]: the default payload F_y, N
PROMPT_FY = -50.0
#: [P]: the default joint coordinates (θ1, θ2, θ3) of one run, rad ([G] Sec. VI-A's θ0)
PROMPT_THETA = (1.21, -1.09, 0.0)
#: [G] Sec. VI: the steps around a closed path (the paper's 7200)
PAPER_STEPS = 7200
#: the most steps around a loop (each keeps an IK solution and the force along the path)
MAX_STEPS = 1_000_000
#: robot loops: the default circle radius, m
LOOP_RADIUS = 0.05

__all__ = ["LOOP_RADIUS", "MAX_STEPS", "PAPER_STEPS", "PROMPT_FY", "PROMPT_L1", "PROMPT_L2",
           "PROMPT_THETA"]
