"""Workspace maps on a Dask distributed cluster: the chunks of :func:`stiffness_map` as futures.

:func:`iter_chunks` is the executor that ``stiffness_map(..., client=...)`` and
``iter_stiffness_map(..., client=...)`` use instead of the process pool. It submits the same fixed
chunks (the rows ``start, …, start + chunk_size - 1``, each evaluated on its own, up to 8
consecutive ones in a task) as futures, a bounded number at a time, reports progress as they
complete and yields the parts in chunk order as soon as the next one is back, so the map, its CSV
and its arrays are byte-identical to ``workers=N`` for every N (:func:`map_chunks` collects them
into a list). :func:`dask_client` gives the command its client: a ``LocalCluster`` on
127.0.0.1, or a running scheduler.

Nothing Pinocchio-specific crosses the wire: each task carries the robot's *recipe* (the URDF text
and the :func:`~stiffness_pin.robot.build_robot` arguments, ``robot.build_recipe``) with a
fingerprint of the model; a worker builds the robot once (per thread: a :class:`Robot` owns its
Pinocchio ``data``), checks the fingerprint and caches it. A worker that dies mid-run has its
chunks re-run elsewhere by Dask (``distributed.scheduler.allowed-failures``), with the same
result. Dask is an optional dependency (``pip install 'stiffness-pin[dask]'``), imported only
here and only when used.
"""

from __future__ import annotations

import hashlib
import logging
import signal
import threading
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager

import numpy as np

from ..errors import AnalysisError, InvalidInputError, RobotModelError
from ..robot import Robot, build_robot
from .errors import ClusterError
from .options import DASK_CONNECT_TIMEOUT

#: robots cached per worker thread (a long-lived worker serves many runs)
_CACHE_SIZE = 8
_LOCAL = threading.local()


def _distributed():
    try:
        import distributed
    except ImportError:  # pragma: no cover - the test extra installs it
        raise AnalysisError("Dask distributed is not installed: "
                            "pip install 'stiffness-pin[dask]'") from None
    return distributed


# -- the robot on the workers --------------------------------------------------------------------

def model_fingerprint(robot: Robot) -> str:
    """A SHA-256 digest of what the map computes from: names, tip, joint types, placements,
    inertias, limits, frames and gravity of ``robot.model`` (bit for bit)."""
    m = robot.model
    h = hashlib.sha256(repr((robot.name, robot.tip, m.nq, m.nv, list(m.names),
                             [j.shortname() for j in m.joints],
                             [f.name for f in m.frames])).encode())
    for values in ([M.homogeneous for M in m.jointPlacements],
                   [inertia.toDynamicParameters() for inertia in m.inertias],
                   [f.placement.homogeneous for f in m.frames],
                   m.lowerPositionLimit, m.upperPositionLimit, m.gravity.vector):
        h.update(np.ascontiguousarray(values, dtype=float).tobytes())
    return h.hexdigest()


def robot_recipe(robot: Robot) -> dict:
    """What a worker needs to rebuild ``robot``: ``robot.build_recipe`` and its fingerprint."""
    recipe = getattr(robot, "build_recipe", None)
    if recipe is None:
        raise InvalidInputError(
            "client: the robot must come from load_robot or build_robot (its URDF text is sent "
            "to the Dask workers, never a pickled Pinocchio model)")
    return {**recipe, "fingerprint": model_fingerprint(robot)}


def worker_robot(recipe: dict) -> Robot:
    """The robot of ``recipe``, built once per worker thread and cached."""
    cache = getattr(_LOCAL, "robots", None)
    if cache is None:
        cache = _LOCAL.robots = {}
    key = recipe["fingerprint"]
    robot = cache.get(key)
    if robot is None:
        args = {k: v for k, v in recipe.items() if k not in ("text", "fingerprint")}
        robot = build_robot(recipe["text"], **args)
        if model_fingerprint(robot) != key:
            raise RobotModelError(
                f"{recipe['source']}: the model built from its URDF text on the Dask worker "
                "differs from the client's (was robot.model modified after loading, or do the "
                "worker's Pinocchio and stiffness-pin versions differ?)")
        if len(cache) >= _CACHE_SIZE:
            cache.clear()
        cache[key] = robot
    return robot


def _run_chunks(evaluate: Callable, recipe: dict, job, group) -> list[dict]:
    robot = worker_robot(recipe)
    parts = []
    for start, theta in group:  # each chunk on its own: the bytes do not depend on the group
        part = evaluate(robot, job, theta, start)
        part.pop("theta", None)  # the client has them
        parts.append(part)
    return parts


# -- the executor --------------------------------------------------------------------------------

def check_client(client):
    """``client`` if it is a ``distributed.Client``, else :class:`InvalidInputError`."""
    distributed = _distributed()
    if not isinstance(client, distributed.Client):
        raise InvalidInputError(f"client must be a distributed.Client; got {type(client).__name__}")
    if client.status not in ("running", "newly-created"):
        raise ClusterError(f"client: the Dask client is {client.status}, not running")
    return client


def map_chunks(client, robot: Robot, evaluate: Callable, job,
               chunks: Sequence[tuple[int, np.ndarray]],
               progress: Callable[[int], None] | None = None, *,
               chunks_per_task: int | None = None) -> list[dict]:
    """``[evaluate(robot, job, theta, start) for start, theta in chunks]`` on the cluster of
    ``client``, in chunk order (without the ``"theta"`` entries): :func:`iter_chunks` collected.
    """
    return list(iter_chunks(client, robot, evaluate, job, chunks, progress,
                            chunks_per_task=chunks_per_task))


def iter_chunks(client, robot: Robot, evaluate: Callable, job,
                chunks: Sequence[tuple[int, np.ndarray]],
                progress: Callable[[int], None] | None = None, *,
                chunks_per_task: int | None = None) -> Iterator[dict]:
    """``evaluate(robot, job, theta, start)`` for each of ``chunks`` on the cluster of ``client``,
    yielded in chunk order (without the ``"theta"`` entries) as soon as the next one is back.

    A task evaluates ``chunks_per_task`` consecutive chunks one by one (default: enough tasks
    for 8 per thread of the cluster, at most 8 chunks a task), which divides Dask's per-task
    cost without changing a byte. At most ``max(8, 4 × threads)`` tasks are in flight or held
    back waiting for an earlier one (the threads looked up again every 16 tasks), so memory
    does not grow with the number of chunks; ``progress(done)`` is called with the number of
    configurations done as each future completes. On any exception (including
    ``KeyboardInterrupt``, or the consumer closing the generator) the outstanding futures are
    cancelled before it propagates.
    """
    distributed = _distributed()
    check_client(client)
    recipe = robot_recipe(robot)
    threads = sum(client.nthreads().values())
    k = chunks_per_task or min(8, max(1, len(chunks) // (8 * max(threads, 1))))
    groups = [list(chunks[i:i + k]) for i in range(0, len(chunks), k)]
    window = max(8, 4 * threads)
    todo = iter(enumerate(groups))
    inflight: dict = {}  # future key -> (group index, future)
    held: dict = {}      # group index -> its parts, back before an earlier group
    running = distributed.as_completed(loop=client.loop)

    def submit_next() -> bool:
        for i, group in todo:
            fut = client.submit(_run_chunks, evaluate, recipe, job, group, pure=False)
            inflight[fut.key] = (i, fut)
            running.add(fut)
            return True
        return False

    done = next_group = 0
    try:
        for _ in range(window):
            submit_next()
        for n_back, fut in enumerate(running, 1):
            i, _ = inflight.pop(fut.key)
            held[i] = parts = _result(client, fut)
            done += sum(part["Q"].shape[0] for part in parts)
            if progress:
                progress(done)
            while next_group in held:
                yield from held.pop(next_group)
                next_group += 1
            if n_back % 16 == 0:  # workers may have joined (or left) the cluster
                window = max(8, 4 * sum(client.nthreads().values()))
            while len(inflight) + len(held) < window and submit_next():
                pass
    except BaseException:
        _cancel(client, [f for _, f in inflight.values()])
        raise


def _result(client, fut):
    """The future's value, fetched from its worker directly (not relayed by the scheduler, which
    would carry every chunk's ~1.8 MB) unless the client says ``direct_to_workers=False``."""
    distributed = _distributed()
    direct = True if client.direct_to_workers is None else client.direct_to_workers
    try:
        return client.gather(fut, direct=direct)
    except (distributed.client.FutureCancelledError, distributed.KilledWorker, OSError) as exc:
        # a lost scheduler, a chunk that killed its workers too often: not the map's fault
        raise ClusterError(f"Dask: {_one_line(exc)}") from exc
    except ImportError as exc:  # a worker without the package (or without Pinocchio)
        raise ClusterError(f"a Dask worker cannot import {exc.name or 'a module'}: install "
                           "stiffness-pin (the client's version) on the scheduler and every "
                           "worker") from exc
    except RuntimeError as exc:
        if "deserializ" not in str(exc):
            raise
        raise ClusterError("the Dask scheduler cannot load the task (another software "
                           "environment): install stiffness-pin (the client's version) on the "
                           "scheduler and every worker") from exc


def _cancel(client, futures) -> None:
    try:
        client.cancel(futures, force=True)
    except Exception:  # the scheduler may be gone: nothing left to cancel
        pass


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split()) or type(exc).__name__


# -- clients --------------------------------------------------------------------------------------

@contextmanager
def dask_client(address: str, *, workers: int = 1,
                timeout: float = DASK_CONNECT_TIMEOUT) -> Iterator:
    """A ``distributed.Client`` for ``map``: ``address="local"`` starts a ``LocalCluster`` of
    ``workers`` processes with one thread each on 127.0.0.1 (closed on exit); any other address
    (``tcp://HOST:PORT``) is a running scheduler, reached (and with at least one worker) within
    ``timeout`` seconds, else :class:`ClusterError`."""
    distributed = _distributed()
    cluster = None
    try:
        if address == "local":
            cluster = distributed.LocalCluster(
                n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                # the cluster is private to the command: a failure reaches it as an exception
                # of its futures, and the workers' own log lines (a heartbeat to the closing
                # scheduler after Ctrl-C) would only break the one-line contract
                dashboard_address="127.0.0.1:0", silence_logs=logging.CRITICAL,
                preload=[__name__])  # dask_setup below, in every worker process
            address = cluster
        client = distributed.Client(address, timeout=timeout, set_as_default=False)
    except (OSError, TimeoutError, ValueError, RuntimeError) as exc:
        if cluster is not None:
            cluster.close()
        where = "start a local Dask cluster" if cluster is not None or address == "local" \
            else f"reach the Dask scheduler {address} within {timeout:g} s"
        raise ClusterError(f"cannot {where}: {_one_line(exc)}") from exc
    previous = _quiet_on_interrupt()
    try:
        _wait_for_a_worker(client, address if cluster is None else "local", timeout)
        yield client
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
        if previous is not None:
            signal.signal(signal.SIGINT, previous)


def _quiet_on_interrupt():
    """Ctrl-C during a run: silence distributed's loggers before the KeyboardInterrupt unwinds,
    so the transfers it cancels log nothing and the command's one line is all the user sees.
    Returns the previous SIGINT handler (``None`` outside the main thread)."""
    def interrupted(signum, frame):
        logging.getLogger("distributed").setLevel(logging.CRITICAL + 1)
        raise KeyboardInterrupt

    try:
        return signal.signal(signal.SIGINT, interrupted)
    except ValueError:  # not the main thread: leave the signals alone
        return None


def _wait_for_a_worker(client, address: str, timeout: float) -> None:
    distributed = _distributed()
    try:
        client.wait_for_workers(1, timeout=timeout)
    except (TimeoutError, distributed.TimeoutError, OSError):
        raise ClusterError(
            f"the Dask scheduler {address} has no worker after {timeout:g} s: start some with "
            f"'dask worker {address} --nworkers N --nthreads 1'") from None


def dask_setup(worker) -> None:
    """Dask's preload hook, run in each worker process of :func:`dask_client`'s
    ``LocalCluster``: ignore SIGINT, which a terminal's Ctrl-C sends to the whole process group
    (the command's process handles it: it cancels the futures and closes the cluster)."""
    try:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
    except ValueError:  # not the main thread: leave the signals alone
        pass
