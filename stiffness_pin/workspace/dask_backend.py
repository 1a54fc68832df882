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

import atexit
import hashlib
import logging
import os
import re
import shutil
import signal
import tempfile
import threading
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager

import numpy as np

from ..errors import AnalysisError, InvalidInputError, RobotModelError
from ..robot import Robot, build_robot
from .errors import ClusterError
from .options import DASK_CONNECT_TIMEOUT, MAX_DASK_TIMEOUT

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

#: ``tcp://HOST:PORT`` or ``HOST:PORT``: a host name, an IPv4 address or a bracketed IPv6 one
_TCP_ADDRESS = re.compile(r"(?:tcp://)?(\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9](?:[A-Za-z0-9.-]*[A-Za-z0-9])?)"
                          r":([0-9]{1,5})")


def check_address(address) -> str:
    """The scheduler address of ``map --dask``: ``"local"``, or a TCP scheduler
    ``tcp://HOST:PORT`` (``HOST:PORT`` is the same); returned as ``"local"`` or
    ``tcp://HOST:PORT``. Other schemes (``tls://``, ``ucx://``, ``inproc://``) need security
    settings or transports the package does not configure: :class:`InvalidInputError`."""
    if address == "local":
        return address
    text = address if isinstance(address, str) else ""
    m = _TCP_ADDRESS.fullmatch(text)
    if m is None or not 1 <= int(m.group(2)) <= 65535:
        scheme = text.split("://", 1)[0] if "://" in text else None
        why = (f"the {scheme}:// scheme is not supported" if scheme and scheme != "tcp"
               else "not a scheduler address")
        raise InvalidInputError(f"address: {why}; expected 'local' or tcp://HOST:PORT (port "
                                f"1-65535), got {_quoted(address)}")
    return text if text.startswith("tcp://") else f"tcp://{text}"


def check_timeout(timeout) -> float:
    """``timeout`` in seconds, a number in ``(0, MAX_DASK_TIMEOUT]`` (3600 s), else
    :class:`InvalidInputError`."""
    try:
        t = float(timeout)
    except (TypeError, ValueError):
        t = float("nan")
    if isinstance(timeout, bool) or not 0 < t <= MAX_DASK_TIMEOUT:
        raise InvalidInputError(f"timeout must be a number of seconds in (0, "
                                f"{MAX_DASK_TIMEOUT:g}]; got {_quoted(timeout)}")
    return t


def _quoted(value, limit: int = 60) -> str:
    text = repr(value)
    return text if len(text) <= limit else text[:limit - 1] + "…"


@contextmanager
def dask_client(address: str, *, workers: int = 1,
                timeout: float = DASK_CONNECT_TIMEOUT) -> Iterator:
    """A ``distributed.Client`` for ``map``: ``address="local"`` starts a ``LocalCluster`` of
    ``workers`` processes with one thread each on 127.0.0.1 (closed on exit); any other address
    (``tcp://HOST:PORT``, :func:`check_address`) is a running scheduler, reached (and with at
    least one worker) within ``timeout`` seconds (at most 3600, :func:`check_timeout`), else
    :class:`ClusterError`.

    A local cluster keeps its scratch files (``dask-scratch-space``, its lock files, the
    workers' folders) in a private temporary directory, removed on exit; the cluster and the
    client are closed here, on every exit (an error, ``KeyboardInterrupt``, a signal), without
    being interrupted, and a worker process still alive after that is killed: nothing is left
    for distributed's exit-time ``close_clusters`` (which is unregistered: it printed
    tracebacks for a cluster interrupted while it started)."""
    address = check_address(address)
    timeout = check_timeout(timeout)
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise InvalidInputError(f"workers must be a positive integer; got {workers!r}")
    distributed = _distributed()
    local = address == "local"
    scratch = tempfile.mkdtemp(prefix="stiffness-pin-dask-") if local else None
    before = _child_pids()
    state: dict = {}
    previous = None
    try:
        if local:
            import dask
            import distributed.deploy.spec

            atexit.unregister(distributed.deploy.spec.close_clusters)
            state["config"] = dask.config.set({"temporary-directory": scratch})
            state["config"].__enter__()
        try:
            if local:
                # the worker processes get /dev/null as their stderr: a Ctrl-C of the process
                # group before their preload ignores it printed a KeyboardInterrupt traceback
                # of their imports (their failures reach this process as exceptions anyway);
                # this process has its stderr back as soon as they are started
                state["stderr"] = _stderr_to_devnull()
                state["cluster"] = distributed.LocalCluster(
                    n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                    # the cluster is private to the command: a failure reaches it as an
                    # exception of its futures, and the workers' own log lines (a heartbeat to
                    # the closing scheduler after Ctrl-C) would only break the one-line contract
                    dashboard_address="127.0.0.1:0", silence_logs=logging.CRITICAL,
                    local_directory=scratch,
                    preload=[__name__])  # dask_setup below, in every worker process
                _restore_stderr(state.pop("stderr"))
            state["client"] = distributed.Client(state.get("cluster", address), timeout=timeout,
                                                 set_as_default=False)
        except (OSError, TimeoutError, ValueError, RuntimeError, AssertionError) as exc:
            where = "start a local Dask cluster" if local \
                else f"reach the Dask scheduler {address} within {timeout:g} s"
            raise ClusterError(f"cannot {where}: {_one_line(exc)}") from exc
        previous = _quiet_on_signals()
        _wait_for_a_worker(state["client"], address, timeout)
        yield state["client"]
    except BaseException:  # a signal, an error: what the cluster logs on its way down (a
        _silence_logs()    # nanny interrupted while it started, its unretrieved task) is noise
        raise
    finally:
        _uninterrupted(lambda: _close(state, before, scratch))
        if previous:
            _uninterrupted(lambda: [signal.signal(s, h) for s, h in previous.items()])


def _uninterrupted(action) -> None:
    """``action()`` to its end even if a signal's exception lands meanwhile (run again; the
    first such exception is raised after)."""
    caught = None
    while True:
        try:
            action()
            break
        except KeyboardInterrupt as exc:
            caught = caught or exc
    if caught is not None:
        raise caught


def _stderr_to_devnull() -> int | None:
    """Point file descriptor 2 at /dev/null; returns a copy of the previous one."""
    try:
        saved = os.dup(2)
    except OSError:
        return None
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, 2)
        os.close(devnull)
    except OSError:
        pass
    return saved


def _restore_stderr(saved: int | None) -> None:
    if saved is not None:
        os.dup2(saved, 2)
        os.close(saved)


def _close(state: dict, before: set, scratch: str | None) -> None:
    """Close the client and the cluster (each once), kill the worker processes left, remove
    the scratch directory; safe to run again after an interruption. Standard error is
    /dev/null meanwhile: a nanny restarts a worker killed by a Ctrl-C of the process group, and
    that process, cut off from its parent by the close, printed the traceback of its start."""
    if "stderr" not in state:
        state["stderr"] = _stderr_to_devnull()
    try:
        _close_cluster(state, before)
    finally:
        saved = state.get("stderr")
        if saved is not None:  # popped once restored: a signal in between restores it again
            os.dup2(saved, 2)
            state.pop("stderr")
            os.close(saved)
    config = state.pop("config", None)
    if config is not None:
        config.__exit__(None, None, None)
    if scratch is not None:
        shutil.rmtree(scratch, ignore_errors=True)


def _close_cluster(state: dict, before: set) -> None:
    for key in ("client", "cluster"):
        obj = state.pop(key, None)
        if obj is not None:
            try:
                obj.close(timeout=10)
            except Exception:  # a scheduler or workers already gone: nothing left to close
                pass
    _kill_new_children(before)


def _child_pids() -> set:
    try:
        import psutil
        return {p.pid for p in psutil.Process().children(recursive=True)}
    except Exception:  # pragma: no cover - psutil comes with distributed
        return set()


def _kill_new_children(before: set) -> None:
    """SIGKILL the processes started since ``before`` (a local cluster's workers that its close
    did not end: a start interrupted by a signal, a close that timed out), and reap them.
    multiprocessing's resource tracker is not one of them."""
    try:
        from multiprocessing import resource_tracker

        import psutil
    except ImportError:  # pragma: no cover
        return
    tracker = getattr(resource_tracker._resource_tracker, "_pid", None)
    try:
        procs = [p for p in psutil.Process().children(recursive=True)
                 if p.pid not in before and p.pid != tracker]
    except psutil.Error:
        return
    for p in procs:
        try:
            p.kill()
        except psutil.Error:
            pass
    psutil.wait_procs(procs, timeout=10)
    for p in procs:  # a multiprocessing child: let it see its end (no zombie)
        try:
            os.waitpid(p.pid, os.WNOHANG)
        except (ChildProcessError, OSError):
            pass


def _silence_logs() -> None:
    for name in ("distributed", "asyncio", "tornado"):
        logging.getLogger(name).setLevel(logging.CRITICAL + 1)


def _quiet_on_signals() -> dict:
    """SIGINT or SIGTERM during a run: silence distributed's loggers before the exception
    unwinds, so the transfers it cancels log nothing and the command's one line is all the user
    sees; then the previous handler runs (the command's: it may ignore the signal once the
    output is in place), or ``KeyboardInterrupt`` is raised. Returns the previous handlers
    (empty outside the main thread)."""
    previous: dict = {}

    def quiet(signum, frame):
        _silence_logs()
        handler = previous.get(signum)
        if callable(handler):
            return handler(signum, frame)
        if handler == signal.SIG_IGN:
            return None
        if signum == signal.SIGINT:
            raise KeyboardInterrupt
        signal.signal(signum, signal.SIG_DFL)  # SIGTERM without a handler: its default death
        os.kill(os.getpid(), signum)
        return None

    try:
        for s in (signal.SIGINT, signal.SIGTERM):
            previous[s] = signal.signal(s, quiet)
    except ValueError:  # not the main thread: leave the signals alone
        pass
    return previous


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
