"""Variable-stiffness control with passivity (Sec. VII-B, (81)–(85)) and its simulation.

- :mod:`.controller`: the law (83), the pre-run check (84), the straight-segment torque and
  potential of (85);
- :mod:`.simulation`: the closed loop (81), its inputs and its energy bookkeeping;
- :mod:`.expressions`: the whitelisted expression language for ``K_ctrl``.

The papers' demonstration fields live in :mod:`stiffness_pin.studies.example_fields`.
"""

from .controller import (
    FieldCheck,
    StiffnessField,
    VariableStiffnessController,
    check_control_stiffness,
    default_check_points,
    gravity_torque,
    segment_potential,
    segment_torque,
)
from .expressions import (
    EXPRESSION_HELP,
    default_stiffness_expression,
    expression_from_json,
    parse_stiffness_expression,
    read_stiffness_file,
)
from .simulation import (
    DEFAULT_ATOL,
    DEFAULT_RTOL,
    ControlRun,
    GuidedCycle,
    Input,
    Method,
    simulate,
    sinusoid,
    smooth_step,
)

__all__ = [
    "ControlRun",
    "DEFAULT_ATOL",
    "DEFAULT_RTOL",
    "EXPRESSION_HELP",
    "FieldCheck",
    "GuidedCycle",
    "Input",
    "Method",
    "StiffnessField",
    "VariableStiffnessController",
    "check_control_stiffness",
    "default_check_points",
    "default_stiffness_expression",
    "expression_from_json",
    "gravity_torque",
    "parse_stiffness_expression",
    "read_stiffness_file",
    "segment_potential",
    "segment_torque",
    "simulate",
    "sinusoid",
    "smooth_step",
]
