"""Type stub of the top level of stiffness_pin: the names of ``__all__``, each imported from
the module that defines it (``__init__.py`` loads them on first use, PEP 562;
``tests/test_robot.py`` checks that this file and ``__all__`` agree)."""

from . import control as control
from . import flexible as flexible
from . import identification as identification
from . import plots as plots
from . import reports as reports
from . import studies as studies
from . import taskspace as taskspace
from . import workspace as workspace
from .batch import BatchStiffnessResult as BatchStiffnessResult
from .batch import cartesian_stiffness_batch as cartesian_stiffness_batch
from .control import VariableStiffnessController as VariableStiffnessController
from .equilibrium import Equilibrium as Equilibrium
from .equilibrium import static_equilibrium as static_equilibrium
from .errors import AnalysisError as AnalysisError
from .errors import ConvergenceError as ConvergenceError
from .errors import DataError as DataError
from .errors import InvalidInputError as InvalidInputError
from .errors import RobotModelError as RobotModelError
from .errors import SingularConfigurationError as SingularConfigurationError
from .errors import StiffnessPinError as StiffnessPinError
from .errors import UnstableEquilibriumError as UnstableEquilibriumError
from .flexible import VJMResult as VJMResult
from .flexible import vjm_stiffness as vjm_stiffness
from .flexible import vjm_stiffness_batch as vjm_stiffness_batch
from .identification import CartesianIdentification as CartesianIdentification
from .identification import JointIdentification as JointIdentification
from .identification import identify_joint_stiffness as identify_joint_stiffness
from .identification import identify_rotational_stiffness as identify_rotational_stiffness
from .identification import identify_se3_stiffness as identify_se3_stiffness
from .ik import PoseSolution as PoseSolution
from .ik import inverse_kinematics as inverse_kinematics
from .kinematics import jacobian as jacobian
from .kinematics import task_jacobian as task_jacobian
from .mappings import StiffnessResult as StiffnessResult
from .mappings import cartesian_stiffness as cartesian_stiffness
from .mappings import deflection as deflection
from .mappings import geometric_stiffness as geometric_stiffness
from .mappings import joint_stiffness as joint_stiffness
from .properties import FieldReport as FieldReport
from .properties import check_field as check_field
from .properties import reorder as reorder
from .properties import skew_residual as skew_residual
from .properties import wrench_from_skew as wrench_from_skew
from .robot import Robot as Robot
from .robot import load_robot as load_robot
from .robot import load_tree as load_tree
from .robot_catalog import catalog as catalog
from .robot_catalog import erd_robots as erd_robots
from .screws import CenterOfStiffness as CenterOfStiffness
from .screws import Eigenscrews as Eigenscrews
from .screws import center_of_stiffness as center_of_stiffness
from .screws import eigenscrews as eigenscrews
from .studies.errors import DegenerateInputError as DegenerateInputError
from .studies.errors import EqualStiffnessError as EqualStiffnessError
from .studies.errors import UntunableError as UntunableError
from .studies.errors import ZeroAdapterDenominatorError as ZeroAdapterDenominatorError
from .studies.errors import ZeroCoefficientError as ZeroCoefficientError
from .studies.loops import LoopResult as LoopResult
from .studies.loops import integrate_closed_path as integrate_closed_path
from .studies.prompt import prompt_procedure as prompt_procedure
from .taskspace import PathStiffness as PathStiffness
from .taskspace import PoseStiffness as PoseStiffness
from .taskspace import path_stiffness as path_stiffness
from .taskspace import pose_stiffness as pose_stiffness
from .workspace import ClusterError as ClusterError
from .workspace import WorkspaceMap as WorkspaceMap
from .workspace import stiffness_map as stiffness_map

__version__: str

__all__ = [
    "Robot",
    "catalog",
    "erd_robots",
    "load_robot",
    "load_tree",
    "cartesian_stiffness",
    "cartesian_stiffness_batch",
    "deflection",
    "geometric_stiffness",
    "jacobian",
    "joint_stiffness",
    "inverse_kinematics",
    "static_equilibrium",
    "task_jacobian",
    "center_of_stiffness",
    "check_field",
    "eigenscrews",
    "reorder",
    "skew_residual",
    "wrench_from_skew",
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
    "control",
    "flexible",
    "identification",
    "plots",
    "reports",
    "studies",
    "taskspace",
    "workspace",
]
