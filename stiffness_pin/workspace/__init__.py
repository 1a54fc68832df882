"""Workspace stiffness maps: the CCT stiffness (32) over many configurations."""

from .sweep import (
    CHUNK_SIZE,
    CSV_FORMAT,
    FRAMES,
    GridAxis,
    WorkspaceMap,
    WorkspaceMapping,
    change_wrench_frame,
    change_wrench_frame_arrays,
    format_csv_rows,
    grid_angles,
    map_columns,
    parse_grid_axes,
    sample_angles,
    stiffness_map,
    tip_translation,
)

__all__ = [
    "CHUNK_SIZE",
    "CSV_FORMAT",
    "FRAMES",
    "GridAxis",
    "WorkspaceMap",
    "WorkspaceMapping",
    "change_wrench_frame",
    "change_wrench_frame_arrays",
    "format_csv_rows",
    "grid_angles",
    "map_columns",
    "parse_grid_axes",
    "sample_angles",
    "stiffness_map",
    "tip_translation",
]
