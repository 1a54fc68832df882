"""Workspace stiffness maps: the CCT stiffness (32) over many configurations.

:mod:`.sampling` makes the configuration sets, :mod:`.sweep` evaluates them in chunks (in worker
processes, or on a Dask cluster with :mod:`.dask_backend`), :mod:`.table` turns the results into
CSV rows.
"""

from ..frames import change_wrench_frame
from .sampling import GridAxis, configurations_from_angles, grid_angles, sample_angles
from .sweep import (
    CHUNK_SIZE,
    MapStream,
    MapSummary,
    WorkspaceMap,
    iter_stiffness_map,
    stiffness_map,
)
from .table import CSV_FORMAT, format_csv_rows, map_columns

__all__ = [
    "CHUNK_SIZE",
    "CSV_FORMAT",
    "GridAxis",
    "MapStream",
    "MapSummary",
    "WorkspaceMap",
    "change_wrench_frame",
    "configurations_from_angles",
    "format_csv_rows",
    "grid_angles",
    "iter_stiffness_map",
    "map_columns",
    "sample_angles",
    "stiffness_map",
]
