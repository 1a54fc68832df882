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

import importlib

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
_WHERE = {name: module for module, names in _NAMES.items() for name in names}


def __getattr__(name: str):
    if name in _MODULES:
        value = importlib.import_module(f".{name}", __name__)
    elif name in _WHERE:
        value = getattr(importlib.import_module(f".{_WHERE[name]}", __name__), name)
    else:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | _MODULES | set(_WHERE))


__all__ = sorted(_WHERE)
