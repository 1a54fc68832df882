"""Option names and defaults of the public API, importable without Pinocchio or scipy.

The command line registers its parsers from these (``stiffness-pin --help`` must not wait for
the numerical libraries); :mod:`stiffness_pin.kinematics` and :mod:`stiffness_pin.mappings`
re-export them, so this is their one home. The families' own defaults live in their families
(``stiffness_pin.control.options``, ``stiffness_pin.studies.options``,
``stiffness_pin.workspace.options``), importable as cheaply.
"""

from __future__ import annotations

from typing import Literal

#: the frames of a Jacobian: ``pin.LOCAL``, ``pin.WORLD``, ``pin.LOCAL_WORLD_ALIGNED``
#: (:data:`stiffness_pin.kinematics.REFERENCE_FRAMES`, in this order)
FRAMES = ("body", "spatial", "world_aligned")
SPACES = ("se3", "translation", "planar", "planar_xz", "planar_yz")
#: task rows of each space (of the 6-row Jacobian; world_aligned off se3)
SPACE_ROWS = {"se3": slice(0, 6), "translation": slice(0, 3), "planar": slice(0, 2),
              "planar_xz": [0, 2], "planar_yz": [1, 2]}
SPACE_DIM = {"se3": 6, "translation": 3, "planar": 2, "planar_xz": 2, "planar_yz": 2}
#: the world axes of the tip point's translation rows of each space
TASK_AXES = {"se3": "xyz", "translation": "xyz", "planar": "xy", "planar_xz": "xz",
             "planar_yz": "yz"}

Frame = Literal["body", "spatial", "world_aligned"]
Space = Literal["se3", "translation", "planar", "planar_xz", "planar_yz"]
Mapping = Literal["ct", "cct", "ect", "symmetric"]
Singular = Literal["raise", "pinv", "mask"]

#: the mappings of Table II of [G]
MAPPINGS = ("ct", "cct", "ect", "symmetric")
#: the mappings whose joint stiffness identification fits ([G] Sec. VII-C): CT and CCT (ECT's c
#: and the symmetric S are further unknowns the deflection data do not separate)
IDENTIFIED_MAPPINGS = ("ct", "cct")
#: what a solve does with a singular or too ill-conditioned matrix (docs: conventions)
SINGULAR = ("raise", "pinv", "mask")

#: the frame of a wrench given to any function or command: the tip point, world axes (a weight,
#: a tool force; a dead load in the nonlinear equilibrium)
WRENCH_FRAME = "world_aligned"
#: the frame results are expressed in
FRAME = "body"
#: default of ``singular=``
SINGULAR_DEFAULT = "raise"
#: default mapping
MAPPING = "cct"

#: default largest accepted condition number of J (and of K_θ − K_g when it is inverted)
MAX_CONDITION = 1e8

#: the one symmetry tolerance: ``‖K − Kᵀ‖_F ≤ SYMMETRY_RTOL ‖K‖_F``
#: (:func:`stiffness_pin.quantities.is_symmetric_matrix`)
SYMMETRY_RTOL = 1e-9
