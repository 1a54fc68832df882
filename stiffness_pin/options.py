"""Option names and defaults of the public API, importable without Pinocchio or scipy.

The command line registers its parsers from these (``stiffness-pin --help`` must not wait for
the numerical libraries); :mod:`stiffness_pin.kinematics` and :mod:`stiffness_pin.mappings`
re-export them, so this is their one home.
"""

from __future__ import annotations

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

#: default largest accepted condition number of J (and of K_θ − K_g when it is inverted)
MAX_CONDITION = 1e8
