"""Workspace maps on Dask distributed against the process pool (issue 15's scaling table).

``stiffness_map(panda, N configurations, 50 N load, csv=True)`` — the work of ``map -o FILE``
without the file — by the process pool (``workers`` 1 and 2) and by a ``LocalCluster`` of 1 and
2 worker processes (one thread each, on 127.0.0.1, started once per module and excluded from
the times, as is each worker's one-off robot build). Dask's overhead per chunk is also measured
with one-configuration chunks (``chunk_size=1``, up to 8 a task) against the same rows in this
process::

    STIFFNESS_PIN_BENCH_DASK_N=100000 pytest benchmarks/test_bench_dask.py --benchmark-only

N defaults to 10 000 (5 chunks of 2048) so that one untimed CI run takes a few seconds.
"""

from __future__ import annotations

import os

import distributed
import psutil
import pytest

from stiffness_pin import load_robot
from stiffness_pin.workspace import CHUNK_SIZE, sample_theta, stiffness_map

N = int(os.environ.get("STIFFNESS_PIN_BENCH_DASK_N", "10000"))
TINY = 256  # one-configuration chunks: the per-task overhead
LOAD = [0.0, 0.0, -50.0, 0.0, 0.0, 0.0]
KW = {"csv": True}  # the load in world axes: the default wrench_frame

#: a LocalCluster of worker processes
pytestmark = pytest.mark.process


@pytest.fixture(scope="module")
def panda():
    robot = load_robot("panda")
    return robot, sample_theta(robot, N, seed=0)


@pytest.fixture(scope="module", params=[1, 2], ids=lambda w: f"dask{w}")
def client(request, panda):
    with distributed.LocalCluster(n_workers=request.param, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address="127.0.0.1:0",
                                  silence_logs=50) as cluster, \
            distributed.Client(cluster, set_as_default=False) as c:
        c.wait_for_workers(request.param, timeout=60)
        robot, theta = panda
        # every worker builds (and caches) the robot before the timed rounds
        stiffness_map(robot, theta[:4096], robot.nominal_stiffness, LOAD, client=c, **KW)
        yield request.param, c


@pytest.mark.parametrize("workers", [1, 2])
def test_bench_map_pool(benchmark, record, panda, workers):
    robot, theta = panda
    wm = benchmark.pedantic(stiffness_map, args=(robot, theta, robot.nominal_stiffness, LOAD),
                            kwargs={**KW, "workers": workers}, rounds=3, iterations=1)
    assert wm.n == N
    record(f"map pool panda per configuration, workers={workers}", per=N)


def _cpu_seconds(processes) -> float:
    return sum(sum(p.cpu_times()[:2]) for p in processes)


def test_bench_map_dask(benchmark, record, panda, client):
    """Also the CPU per chunk of this process (the client and the LocalCluster's scheduler) and
    of the workers, in ``extra_info`` (``--benchmark-json``)."""
    workers, c = client
    robot, theta = panda
    me, pool = psutil.Process(), [psutil.Process(p) for p in c.run(os.getpid).values()]
    before = _cpu_seconds([me]), _cpu_seconds(pool)
    wm = benchmark.pedantic(stiffness_map, args=(robot, theta, robot.nominal_stiffness, LOAD),
                            kwargs={**KW, "client": c}, rounds=3, iterations=1)
    if not benchmark.disabled:  # three rounds ran
        per_chunk = 1e3 / (3 * -(-N // CHUNK_SIZE))
        info = benchmark.extra_info
        info["client_cpu_ms_per_chunk"] = (_cpu_seconds([me]) - before[0]) * per_chunk
        info["worker_cpu_ms_per_chunk"] = (_cpu_seconds(pool) - before[1]) * per_chunk
    assert wm.n == N
    record(f"map dask panda per configuration, workers={workers}", per=N)


@pytest.mark.parametrize("where", ["process", "dask"])
def test_bench_map_one_row_chunks(benchmark, record, panda, client, where):
    """``TINY`` chunks of one configuration: the difference per chunk is Dask's overhead (with
    the grouping of :func:`~stiffness_pin.workspace.dask_backend.map_chunks`)."""
    workers, c = client
    if workers != 1:
        pytest.skip("the overhead per chunk is measured on one worker")
    robot, theta = panda
    extra = {"client": c} if where == "dask" else {}
    benchmark.pedantic(stiffness_map, args=(robot, theta[:TINY], robot.nominal_stiffness, LOAD),
                       kwargs={**KW, "chunk_size": 1, **extra}, rounds=3, iterations=1)
    record(f"map one-row chunks panda per chunk, {where}", per=TINY)
