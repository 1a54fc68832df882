"""stiffness-pin: joint ↔ Cartesian stiffness mappings of URDF robots, on Pinocchio.

The top level holds the robot, the mappings, their results, the errors and the main entry point
of each family; the families are subpackages (``sp.flexible``, ``sp.workspace``,
``sp.identification``, ``sp.control``, ``sp.studies``, ``sp.plots``) and every module of the
core is reachable by its name (``sp.kinematics``, ``sp.screws``, ...).

Conventions (docs/conventions.md): twists ``[v; ω]`` and wrenches ``[f; m]`` (linear first, as in
Pinocchio; [G] orders angular first, see :func:`reorder`); frames ``"body"`` (``pin.LOCAL``),
``"spatial"`` (``pin.WORLD``) and ``"world_aligned"`` (``pin.LOCAL_WORLD_ALIGNED``); SI units.
The source papers: [G] "A Geometric Framework for Stiffness Mappings of Compliant Robotic Systems
on the Special Euclidean Group"; [P] "Primer Regulated and Oriented Modeling and Parameter Tuning
for Stiffness Modeling in Robotics".

Everything but the core's exceptions loads on first use (PEP 562), for start-up time: the command
line registers its parsers without Pinocchio or scipy (``stiffness-pin --help`` costs about an
``import numpy``), and ``import stiffness_pin`` does not wait for them either. The stub
``__init__.pyi`` declares the same names for IDEs and type checkers (``tests/test_robot.py``
checks that it lists exactly ``__all__``, each name where it is defined).
"""

from .errors import (
    AnalysisError,
    ConvergenceError,
    DataError,
    InvalidInputError,
    RobotModelError,
    SingularConfigurationError,
    StiffnessPinError,
    UnstableEquilibriumError,
)

__version__ = "0.1.0"

#: module (relative to this package) -> the names of the top level it defines, loaded on first use
_LAZY = {
    # the robot
    "robot": ("Robot", "load_robot", "load_tree"),
    "robot_catalog": ("catalog", "erd_robots"),
    # the mappings of [G] Table II and their results
    "mappings": ("StiffnessResult", "cartesian_stiffness", "deflection", "geometric_stiffness",
                 "joint_stiffness"),
    "batch": ("BatchStiffnessResult", "cartesian_stiffness_batch"),
    "kinematics": ("jacobian", "task_jacobian"),
    "properties": ("FieldReport", "check_field", "reorder", "skew_residual", "wrench_from_skew"),
    "screws": ("CenterOfStiffness", "Eigenscrews", "center_of_stiffness", "eigenscrews"),
    "equilibrium": ("Equilibrium", "static_equilibrium"),
    "ik": ("PoseSolution", "inverse_kinematics"),
    # the families' entry points, results and errors
    "flexible": ("VJMResult", "vjm_stiffness", "vjm_stiffness_batch"),
    "workspace": ("ClusterError", "WorkspaceMap", "stiffness_map"),
    "identification": ("CartesianIdentification", "JointIdentification",
                       "identify_joint_stiffness", "identify_rotational_stiffness",
                       "identify_se3_stiffness"),
    "studies.loops": ("LoopResult", "integrate_closed_path"),
    "studies.prompt": ("prompt_procedure",),
    "studies.errors": ("DegenerateInputError", "EqualStiffnessError", "UntunableError",
                       "ZeroAdapterDenominatorError", "ZeroCoefficientError"),
    "control": ("VariableStiffnessController",),
    "taskspace": ("PathStiffness", "PoseStiffness", "path_stiffness", "pose_stiffness"),
}
#: the families, reached as subpackages
_FAMILIES = ("control", "flexible", "identification", "plots", "reports", "studies", "taskspace",
             "workspace")
_LAZY_NAMES = {name: module for module, names in _LAZY.items() for name in names}


def __getattr__(name: str):
    import importlib

    module = _LAZY_NAMES.get(name)
    if module is not None:
        value = getattr(importlib.import_module(f".{module}", __name__), name)
        globals()[name] = value
        return value
    if not name.startswith("_"):  # a module of the package: sp.flexible, sp.kinematics, ...
        import importlib.util

        if importlib.util.find_spec(f"{__name__}.{name}") is not None:
            return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(__all__))


__all__ = [
    # the robot
    "Robot",
    "catalog",
    "erd_robots",
    "load_robot",
    "load_tree",
    # the mappings and the core analyses
    "cartesian_stiffness",
    "cartesian_stiffness_batch",
    "deflection",
    "geometric_stiffness",
    "jacobian",
    "joint_stiffness",
    "inverse_kinematics",
    "static_equilibrium",
    "task_jacobian",
    # the properties of a stiffness ([G] Secs. IV-V): paper order, skew part, exactness, screws
    "center_of_stiffness",
    "check_field",
    "eigenscrews",
    "reorder",
    "skew_residual",
    "wrench_from_skew",
    # the families' entry points
    "identify_joint_stiffness",
    "identify_rotational_stiffness",
    "identify_se3_stiffness",
    "integrate_closed_path",
    "path_stiffness",
    "pose_stiffness",
    "prompt_procedure",
    "stiffness_map",
    "vjm_stiffness",
    "vjm_stiffness_batch",
    "VariableStiffnessController",
    # the results
    "BatchStiffnessResult",
    "CartesianIdentification",
    "CenterOfStiffness",
    "Eigenscrews",
    "Equilibrium",
    "FieldReport",
    "JointIdentification",
    "LoopResult",
    "PathStiffness",
    "PoseSolution",
    "PoseStiffness",
    "StiffnessResult",
    "VJMResult",
    "WorkspaceMap",
    # the errors
    "AnalysisError",
    "ClusterError",
    "ConvergenceError",
    "DataError",
    "DegenerateInputError",
    "EqualStiffnessError",
    "InvalidInputError",
    "RobotModelError",
    "SingularConfigurationError",
    "StiffnessPinError",
    "UnstableEquilibriumError",
    "UntunableError",
    "ZeroAdapterDenominatorError",
    "ZeroCoefficientError",
    # the families
    *_FAMILIES,
]
