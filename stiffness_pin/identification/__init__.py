"""Stiffness identification from measurements ([G] Sec. VII-C).

- :mod:`.cartesian`: the Cartesian stiffness with the SE(3) structure, [G] (87)–(94);
- :mod:`.joint`: the joint stiffness from tip deflections (CT / CCT [G] (32)) and the
  synthetic deflections (the exact elastostatics of :func:`stiffness_pin.static_equilibrium`);
- :mod:`.csv_io`: the CSV formats;
- :mod:`.spd`: the SPD (Cholesky) parametrisation the fits share.

The paper's Table IV / V data and the noise study are in :mod:`stiffness_pin.studies.tables`.
"""

from ..errors import DataError
from .cartesian import (
    CartesianIdentification,
    fit_spd_with_skew,
    identify_rotational_stiffness,
    identify_se3_stiffness,
    orientation_error,
    pose_error,
    predict_orientation,
    predict_pose,
    project_rotation,
    rotational_skew,
    simulate_rotational_samples,
)
from .csv_io import (
    CARTESIAN_COLUMNS,
    MAX_DATA_BYTES,
    SE3_COLUMNS,
    deflection_columns,
    infer_space,
    read_cartesian_csv,
    read_deflection_csv,
    read_se3_csv,
    read_table,
    write_deflection_csv,
)
from .joint import (
    DEFLECTION_MAPPINGS,
    DeflectionMapping,
    DeflectionSamples,
    JointIdentification,
    Method,
    Structure,
    check_samples,
    deflection_jacobian,
    identify_joint_stiffness,
    model_matrices,
    predicted_deflections,
    sample_kinematics,
    simulate_deflections,
)
from .spd import (
    EIGENVALUE_FLOOR,
    chol_dK,
    chol_factor,
    chol_matrix,
    chol_params,
    diag_basis,
    nearest_positive_definite,
    sym_basis,
    sym_index,
    symmetric_from_entries,
)

__all__ = [
    "CARTESIAN_COLUMNS",
    "DEFLECTION_MAPPINGS",
    "CartesianIdentification",
    "DataError",
    "DeflectionMapping",
    "DeflectionSamples",
    "EIGENVALUE_FLOOR",
    "JointIdentification",
    "MAX_DATA_BYTES",
    "Method",
    "SE3_COLUMNS",
    "Structure",
    "check_samples",
    "chol_dK",
    "chol_factor",
    "chol_matrix",
    "chol_params",
    "deflection_columns",
    "deflection_jacobian",
    "diag_basis",
    "fit_spd_with_skew",
    "identify_joint_stiffness",
    "identify_rotational_stiffness",
    "identify_se3_stiffness",
    "infer_space",
    "model_matrices",
    "nearest_positive_definite",
    "orientation_error",
    "pose_error",
    "predict_orientation",
    "predict_pose",
    "predicted_deflections",
    "project_rotation",
    "read_cartesian_csv",
    "read_deflection_csv",
    "read_se3_csv",
    "read_table",
    "rotational_skew",
    "sample_kinematics",
    "simulate_deflections",
    "simulate_rotational_samples",
    "sym_basis",
    "sym_index",
    "symmetric_from_entries",
    "write_deflection_csv",
]
