"""Defaults of the workspace family, importable without Pinocchio, scipy or Dask.

The command line registers ``map``'s options from these (``stiffness-pin --help`` must not wait
for the numerical libraries), and :mod:`.sweep` and :mod:`.dask_backend` use them: this module is
their one home.
"""

from __future__ import annotations

#: configurations per batched linear-algebra call (fixed, so that the results do not depend on
#: the number of workers, nor on whether a Dask cluster runs the chunks)
CHUNK_SIZE = 2048

#: ``map --dask``: seconds to wait for a scheduler (or a local cluster) and for its first worker
DASK_CONNECT_TIMEOUT = 10.0

#: ``map --dask`` / ``dask_client``: the longest accepted wait (seconds) for a scheduler and for
#: its first worker (a larger value, or inf, is refused up front: a run must end)
MAX_DASK_TIMEOUT = 3600.0

#: the addresses ``map --dask`` accepts: ``local`` (a LocalCluster on 127.0.0.1) and a TCP
#: scheduler, ``tcp://HOST:PORT`` or ``HOST:PORT`` (tls://, ucx://, inproc:// are not supported)
DASK_SCHEMES = ("local", "tcp")
