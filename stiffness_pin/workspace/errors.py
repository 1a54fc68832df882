"""The workspace family's own exceptions (importable without Pinocchio, scipy or Dask)."""

from __future__ import annotations

from ..errors import AnalysisError, StiffnessPinError


class ClusterError(StiffnessPinError, ConnectionError):
    """A Dask scheduler that cannot be reached within the timeout, a cluster that cannot be
    started, a lost scheduler or workers that cannot run the map's tasks
    (``stiffness_map(..., client=...)``, ``map --dask``; exit code 1)."""


class WorkerLost(AnalysisError):
    """A local worker process of the map died (killed from outside: the OOM killer, a signal;
    exit code 1)."""
