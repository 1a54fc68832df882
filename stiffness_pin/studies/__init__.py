"""The papers' studies: the closed paths of [G] Figs. 5 and 7, the Stewart–Gough platform, [P].

Modules: :mod:`.loops` (force and work along a closed path, [G] Sec. VI: ``ClosedPath``,
``circle_path``, ``integrate_closed_path``, ``LoopResult``, ``convergence``; re-exported here, as
are the entry points of :mod:`.prompt` and :mod:`.primer`),
:mod:`.closed_paths` (the paper's two studies, [G] Figs. 5 and 7; re-exported here),
:mod:`.stewart` (the platform of [G] Sec. VI-B), :mod:`.prompt` ([P]'s procedure and its
comparison, with :mod:`.primer`, Hegde's primer value theorem; the link stiffness [P] (1) is in
:mod:`stiffness_pin.flexible.sections`),
:mod:`.tables` ([G] Tables IV–V), :mod:`.example_fields` (the control fields of [G] Sec. VII-B),
:mod:`.options` (the defaults of the command line) and :mod:`.errors` ([P]'s exceptions).

Everything loads on first use (PEP 562): ``stiffness_pin.studies.options`` and ``.errors`` import
neither Pinocchio nor scipy, for the command line's start-up.
"""

from __future__ import annotations

from ..lazy import lazy_names

_MODULES = {"closed_paths", "errors", "example_fields", "loops", "options", "primer", "prompt",
            "stewart", "tables"}
_NAMES = {
    "closed_paths": ("FIG5_CASES", "TWO_LINK_C", "TWO_LINK_CENTER", "TWO_LINK_K",
                     "TWO_LINK_RADIUS", "TWO_LINK_TAU0", "TWO_LINK_THETA0", "Case", "fig5_study",
                     "fig7_study", "stewart_loop", "two_link_loop", "two_link_path",
                     "two_link_robot"),
    "loops": ("ClosedPath", "ConvergenceReport", "JointStiffnessField", "LoopResult",
              "circle_path", "convergence", "integrate_closed_path", "path_from_arrays",
              "robot_path", "wrench_from_skew_path", "wrench_torque"),
    "options": ("PAPER_STEPS",),
    "primer": ("primer_value",),
    "prompt": ("appendix_jacobian", "compare_prompt", "comparison_table", "prompt_procedure",
               "wrist_arm"),
}
__getattr__, __dir__ = lazy_names(__name__, globals(), _NAMES, _MODULES)

__all__ = sorted([*_MODULES, *(n for names in _NAMES.values() for n in names)])
