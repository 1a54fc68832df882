"""stiffness-pin: joint ↔ Cartesian stiffness mappings of URDF robots, on Pinocchio.

Conventions: twists ``[v; ω]`` and wrenches ``[f; m]`` (linear first, as in Pinocchio; the
geometric paper orders angular first, see :func:`reorder`); frames ``"body"`` (``pin.LOCAL``),
``"spatial"`` (``pin.WORLD``) and ``"world_aligned"`` (``pin.LOCAL_WORLD_ALIGNED``); SI units.
"""

from .errors import (
    AnalysisError,
    ClusterError,
    ConvergenceError,
    DataError,
    DegenerateInputError,
    EqualStiffnessError,
    InvalidInputError,
    RobotModelError,
    SingularConfigurationError,
    StiffnessPinError,
    UnstableEquilibriumError,
    UntunableError,
    UsageError,
    ZeroAdapterDenominatorError,
    ZeroCoefficientError,
)

# Everything but the exceptions loads on first use (PEP 562), for start-up time: the command
# line registers its parsers without Pinocchio or scipy (``stiffness-pin --help`` costs about an
# ``import numpy``), and ``import stiffness_pin`` does not wait for them either.
_CORE = {
    "batch": ("BatchStiffnessResult", "cartesian_stiffness_batch"),
    "frames": ("change_wrench_frame",),
    "kernels": (),  # the optional numba kernel (needs numba)
    "kinematics": ("gravity_stiffness", "jacobian", "jacobian_derivative", "task_jacobian"),
    "mappings": ("StiffnessResult", "cartesian_stiffness", "deflection", "geometric_stiffness",
                 "joint_stiffness"),
    "options": (),
    "properties": ("FieldReport", "check_field", "cross_matrix", "from_paper_order", "is_exact",
                   "is_symmetric", "reorder", "skew_identity", "skew_residual", "to_paper_order",
                   "wrench_from_skew"),
    "robot": ("Robot", "RobotTree", "load_robot", "load_tree"),
    "robot_catalog": ("CatalogEntry", "ErdRobot", "catalog", "erd_robots"),
    "screws": ("CenterOfStiffness", "Eigenscrews", "center_of_stiffness",
               "change_reference_point", "eigenscrews"),
}

# The studies and applications load on first use (PEP 562): they pull in scipy.integrate and
# scipy.optimize, which a user of the core mappings should not wait for at import.
_LAZY = {
    "control": ("VariableStiffnessController", "check_control_stiffness"),
    "flexible": ("Beam", "Equilibrium", "Section", "VJMResult", "flexible_arm",
                 "hollow_circular_section", "rectangular_section", "solid_circular_section",
                 "static_equilibrium", "vjm_stiffness"),
    "identification": ("identify_joint_stiffness", "identify_rotational_stiffness",
                       "identify_se3_stiffness", "orientation_error", "predict_orientation"),
    "paths": ("LoopResult", "circle_path", "convergence", "integrate_closed_path"),
    "studies.prompt": ("compare_prompt", "link_stiffness", "primer_value", "prompt_procedure"),
    "studies.stewart": ("StewartGough", "stewart_platform"),
    "studies": ("fig5_study", "fig7_study", "stewart_loop", "two_link_loop"),
    "workspace": ("WorkspaceMap", "grid_angles", "sample_angles",
                  "stiffness_map"),
    "plots": (),
}
_LAZY_NAMES = {name: module for module, names in (*_CORE.items(), *_LAZY.items())
               for name in names}


#: the studies' modules, also reachable by their old top-level names (``sp.prompt``)
_MODULE_ALIASES = {"prompt": "studies.prompt", "stewart": "studies.stewart"}


def __getattr__(name: str):
    import importlib

    if name in _CORE or name in _LAZY or name in _MODULE_ALIASES:
        return importlib.import_module(f".{_MODULE_ALIASES.get(name, name)}", __name__)
    if name in _LAZY_NAMES:
        value = getattr(importlib.import_module(f".{_LAZY_NAMES[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_CORE) | {k for k in _LAZY if "." not in k}
                  | set(_MODULE_ALIASES)
                  | set(_LAZY_NAMES))


__version__ = "0.1.0"

__all__ = [
    "AnalysisError",
    "BatchStiffnessResult",
    "Beam",
    "CatalogEntry",
    "CenterOfStiffness",
    "ClusterError",
    "DataError",
    "DegenerateInputError",
    "Eigenscrews",
    "EqualStiffnessError",
    "Equilibrium",
    "ConvergenceError",
    "UnstableEquilibriumError",
    "ErdRobot",
    "FieldReport",
    "InvalidInputError",
    "LoopResult",
    "Robot",
    "RobotModelError",
    "Section",
    "RobotTree",
    "SingularConfigurationError",
    "StewartGough",
    "StiffnessPinError",
    "StiffnessResult",
    "UntunableError",
    "UsageError",
    "VJMResult",
    "VariableStiffnessController",
    "WorkspaceMap",
    "ZeroAdapterDenominatorError",
    "ZeroCoefficientError",
    "batch",
    "cartesian_stiffness",
    "cartesian_stiffness_batch",
    "catalog",
    "center_of_stiffness",
    "change_reference_point",
    "change_wrench_frame",
    "check_control_stiffness",
    "check_field",
    "circle_path",
    "compare_prompt",
    "control",
    "convergence",
    "cross_matrix",
    "deflection",
    "eigenscrews",
    "erd_robots",
    "fig5_study",
    "fig7_study",
    "flexible",
    "flexible_arm",
    "from_paper_order",
    "geometric_stiffness",
    "gravity_stiffness",
    "grid_angles",
    "hollow_circular_section",
    "identification",
    "identify_joint_stiffness",
    "identify_rotational_stiffness",
    "identify_se3_stiffness",
    "integrate_closed_path",
    "is_exact",
    "is_symmetric",
    "jacobian",
    "jacobian_derivative",
    "joint_stiffness",
    "link_stiffness",
    "load_robot",
    "load_tree",
    "orientation_error",
    "paths",
    "predict_orientation",
    "primer_value",
    "prompt",
    "prompt_procedure",
    "rectangular_section",
    "reorder",
    "sample_angles",
    "skew_identity",
    "skew_residual",
    "solid_circular_section",
    "static_equilibrium",
    "stewart",
    "stewart_loop",
    "stewart_platform",
    "stiffness_map",
    "studies",
    "task_jacobian",
    "to_paper_order",
    "two_link_loop",
    "vjm_stiffness",
    "workspace",
    "wrench_from_skew",
]
