"""Option names and defaults of the public API, importable without Pinocchio or scipy.

The command line registers its parsers from these (``stiffness-pin --help`` must not wait for
the numerical libraries); :mod:`stiffness_pin.kinematics` and :mod:`stiffness_pin.mappings`
re-export them, so this is their one home.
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

#: the one symmetry tolerance: ``max|K − Kᵀ| ≤ SYMMETRY_RTOL · max|K|``
SYMMETRY_RTOL = 1e-9

# -- defaults of the families' command-line options (the families re-export them) -------------

#: control: relative tolerance of solve_ivp (``control.simulation.DEFAULT_RTOL``)
CONTROL_RTOL = 1e-10
#: control: the language of K_ctrl expressions (``control.expressions.EXPRESSION_HELP``)
EXPRESSION_HELP = (
    "EXPR: a matrix expression in xi1..xin (joint coordinates, rad) and d1..dn (= xi_i − xi0_i); "
    "numbers, pi, + - * / ** @, sin cos tan exp log sqrt tanh sinh cosh abs atan, diag(a1, ..., "
    "an), eye(), nested lists [[..], [..]]. A scalar s means s·I, a list [a1, ..., an] means "
    "diag(a1, ..., an). Example: 'diag(30 + 10*sin(xi2), 20 + 20*cos(xi1))'.")
#: prompt: link lengths of the two-link arm (Sec. VI-A of the geometric paper, m) and the
#: default payload F_y (N) (``studies.prompt.L1``, ``L2``, ``DEFAULT_FY``)
PROMPT_L1 = 0.29
PROMPT_L2 = 0.23
PROMPT_FY = -50.0
#: map --dask: seconds to wait for a scheduler or a local cluster
#: (``workspace.dask_backend.CONNECT_TIMEOUT``)
DASK_CONNECT_TIMEOUT = 10.0
