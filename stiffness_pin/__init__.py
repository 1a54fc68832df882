"""stiffness-pin: joint ↔ Cartesian stiffness mappings of URDF robots, on Pinocchio.

Conventions: twists ``[v; ω]`` and wrenches ``[f; m]`` (linear first, as in Pinocchio; the
geometric paper orders angular first, see :func:`reorder`); frames ``"body"`` (``pin.LOCAL``),
``"spatial"`` (``pin.WORLD``) and ``"world_aligned"`` (``pin.LOCAL_WORLD_ALIGNED``); SI units.
"""

from .batch import BatchStiffnessResult, cartesian_stiffness_batch
from .catalog import CatalogEntry, catalog
from .errors import (
    InvalidInputError,
    RobotModelError,
    SingularConfigurationError,
    StiffnessPinError,
)
from .kinematics import jacobian, jacobian_derivative, task_jacobian
from .mappings import (
    StiffnessResult,
    cartesian_stiffness,
    deflection,
    geometric_stiffness,
    joint_stiffness,
)
from .properties import (
    FieldReport,
    check_field,
    cross_matrix,
    from_paper_order,
    is_exact,
    is_symmetric,
    reorder,
    skew_identity,
    skew_residual,
    to_paper_order,
    wrench_from_skew,
)
from .robot import Robot, load_robot

__version__ = "0.1.0"

__all__ = [
    "BatchStiffnessResult",
    "CatalogEntry",
    "FieldReport",
    "InvalidInputError",
    "Robot",
    "RobotModelError",
    "SingularConfigurationError",
    "StiffnessPinError",
    "StiffnessResult",
    "cartesian_stiffness",
    "cartesian_stiffness_batch",
    "catalog",
    "check_field",
    "cross_matrix",
    "deflection",
    "from_paper_order",
    "geometric_stiffness",
    "is_exact",
    "is_symmetric",
    "jacobian",
    "jacobian_derivative",
    "joint_stiffness",
    "load_robot",
    "reorder",
    "skew_identity",
    "skew_residual",
    "task_jacobian",
    "to_paper_order",
    "wrench_from_skew",
]
