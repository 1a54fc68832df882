"""The workspace family's own exception (importable without Pinocchio, scipy or Dask)."""

from __future__ import annotations

from ..errors import StiffnessPinError


class ClusterError(StiffnessPinError, ConnectionError):
    """A Dask scheduler that cannot be reached within the timeout, a cluster that cannot be
    started, a lost scheduler or workers that cannot run the map's tasks
    (``stiffness_map(..., client=...)``, ``map --dask``; exit code 1)."""
