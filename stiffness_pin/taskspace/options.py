"""The task-space family's defaults, importable without Pinocchio (the command line registers its
parsers from them)."""

from __future__ import annotations

#: the free axes a target may turn about (axes of the tool frame)
FREE_AXES = ("x", "y", "z")
#: default number of rotations about a free axis
SAMPLES = 24

__all__ = ["FREE_AXES", "SAMPLES"]
