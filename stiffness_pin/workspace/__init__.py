"""Workspace stiffness maps: the CCT stiffness ([G] (32)) over many configurations.

:mod:`.sampling` makes the sets of joint coordinates, :mod:`.filters` drops those below a
floor or self-colliding, :mod:`.sweep` evaluates them in chunks (in
worker processes, or on a Dask cluster with :mod:`.dask_backend`) into the results of
:mod:`.results`, :mod:`.table` turns them into CSV rows. :mod:`.options` (the family's
defaults) and :mod:`.errors` (:class:`ClusterError`) import neither Pinocchio nor Dask.

The names load on first use (PEP 562), so that ``stiffness-pin --help`` and the ``map`` parser
import none of the numerical modules; the ``TYPE_CHECKING`` block lists them for IDEs and type
checkers.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..lazy import lazy_names
from .errors import ClusterError, WorkerLost
from .options import CHUNK_SIZE, DASK_CONNECT_TIMEOUT

if TYPE_CHECKING:  # pragma: no cover - for IDEs and type checkers only
    from .filters import below_floor, collision_pairs_source, self_colliding
    from .results import MapStream, MapSummary, WorkspaceMap
    from .sampling import GridAxis, configurations_from_theta, grid_theta, sample_theta
    from .sweep import iter_stiffness_map, stiffness_map
    from .table import map_columns

_LAZY = {
    "sampling": ("GridAxis", "configurations_from_theta", "grid_theta", "sample_theta"),
    "filters": ("below_floor", "collision_pairs_source", "self_colliding"),
    "results": ("MapStream", "MapSummary", "WorkspaceMap"),
    "sweep": ("iter_stiffness_map", "stiffness_map"),
    "table": ("map_columns",),
}
__getattr__, __dir__ = lazy_names(__name__, globals(), _LAZY)

__all__ = [
    "CHUNK_SIZE",
    "DASK_CONNECT_TIMEOUT",
    "ClusterError",
    "WorkerLost",
    "GridAxis",
    "MapStream",
    "MapSummary",
    "WorkspaceMap",
    "below_floor",
    "collision_pairs_source",
    "configurations_from_theta",
    "grid_theta",
    "iter_stiffness_map",
    "map_columns",
    "sample_theta",
    "self_colliding",
    "stiffness_map",
]
