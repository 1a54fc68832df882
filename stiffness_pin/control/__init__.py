"""Variable-stiffness control with passivity ([G] Sec. VII-B, (81)–(85)) and its simulation.

- :mod:`.controller`: the law [G] (83), the pre-run check (84), the straight-segment torque and
  potential of (85);
- :mod:`.simulation`: the closed loop [G] (81), its inputs and its energy bookkeeping;
- :mod:`.expressions`: the whitelisted expression language for ``K_ctrl``;
- :mod:`.options`: the defaults (importable without Pinocchio or scipy).

The papers' demonstration fields live in :mod:`stiffness_pin.studies.example_fields`. Names load
on first use (PEP 562), so ``stiffness_pin.control.options`` costs no numerical import.
"""

from __future__ import annotations

from ..lazy import lazy_names

_MODULES = {"controller", "expressions", "options", "simulation"}
_NAMES = {
    "controller": ("FieldCheck", "StiffnessField", "VariableStiffnessController",
                   "check_control_stiffness", "default_check_points", "gravity_torque",
                   "segment_potential", "segment_torque"),
    "expressions": ("default_stiffness_expression", "expression_from_json",
                    "parse_stiffness_expression", "read_stiffness_file"),
    "options": ("DEFAULT_ATOL", "DEFAULT_RTOL", "EXPRESSION_HELP"),
    "simulation": ("ControlRun", "GuidedCycle", "Input", "Method", "simulate", "sinusoid",
                   "smooth_step"),
}
__getattr__, __dir__ = lazy_names(__name__, globals(), _NAMES, _MODULES)

__all__ = sorted(n for names in _NAMES.values() for n in names)
