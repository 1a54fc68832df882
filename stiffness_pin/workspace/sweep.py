"""Workspace stiffness maps: the CCT stiffness of [G] (32) under a load, over many configurations.

[G]: "A Geometric Framework for Stiffness Mappings of Compliant Robotic Systems on the Special
Euclidean Group" (docs/conventions.md, "The source papers").

A map evaluates, for each row ``θ_i`` of a set of joint coordinates (uniform samples inside the
joint limits, or a grid over chosen joints), at the configuration ``q_i = integrate(neutral,
θ_i)``, with ``F_i`` the load carried into the analysis frame:

- the Cartesian stiffness of the chosen mapping of [G] Table II, by default CCT
  ``K_C = J⁻ᵀ (K_θ − K_g) J⁻¹`` ([G] (32)), or for a redundant arm (``n > m``) the compliance
  form ``C = J (K_θ − K_g)⁻¹ Jᵀ``, ``K_C = C⁻¹``: row by row the numbers of
  :func:`stiffness_pin.cartesian_stiffness` (it is
  :func:`stiffness_pin.batch.cartesian_stiffness_batch` on each chunk);
- the tip deflection ``δx = C F`` (translation in mm, rotation in mrad); in the spatial frame
  the linear part of ``δx`` is that of the point at the world origin, so the tip point's
  translation is reported, ``δp = δv + δθ × p`` (:func:`~stiffness_pin.frames.tip_translation`);
- the force-only principal translational stiffnesses, the eigenvalues of the symmetric part of
  ``(C_tt)⁻¹`` (``C_tt`` the translational block of the compliance: the tip free to rotate, as
  :attr:`StiffnessResult.principal_stiffnesses`): the smallest with its unit direction (in the
  axes of the analysis frame), and the largest;
- the 2-norm condition number of ``J`` (:func:`stiffness_pin.screening.condition_numbers`) and
  the tip position in the world.

The load follows the one rule of the package (docs/conventions.md, "Loads"): ``wrench`` is given
in ``wrench_frame``, by default ``"world_aligned"`` (a force at the tip point in world axes, a
payload's weight), and carried at every configuration into the analysis ``frame`` (default
``"body"``), so ``stiffness_map`` and ``stiffness-pin map`` give the numbers of
:func:`~stiffness_pin.cartesian_stiffness` for the same ``F``.

Singular configurations (``J``, ``K_θ − K_g``, ``C`` or ``C_tt`` too ill-conditioned to invert,
or ``cond₂(J) > max_condition``) follow ``singular``: ``"mask"`` (the default for a sweep) flags
them in ``singular`` with NaN results and counts them; ``"pinv"`` keeps the pseudo-inverse
results and flags them; ``"raise"`` stops at the first with
:class:`~stiffness_pin.errors.SingularConfigurationError` naming its row of ``theta``.

The batched linear algebra runs on fixed-size chunks of configurations whatever the number of
worker processes, so ``workers=N`` (or a Dask cluster) returns bit-for-bit the arrays of
``workers=1``.
"""

from __future__ import annotations

import multiprocessing
import os
import pickle
import signal
from collections import deque
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass

import numpy as np

from ..batch import cartesian_stiffness_batch
from ..errors import AnalysisError, InvalidInputError, SingularConfigurationError
from ..frames import check_wrench_frame, tip_placements
from ..kinematics import task_frame
from ..options import (
    FRAME,
    MAPPINGS,
    MAX_CONDITION,
    SPACE_DIM,
    SPACES,
    WRENCH_FRAME,
    Frame,
    Mapping,
    Singular,
    Space,
)
from ..quantities import orient_directions
from ..robot import Robot
from ..screening import condition_number
from ..textio import format_csv_rows
from ..validation import (
    as_float_array,
    as_stiffness_matrix,
    as_vector,
    check_bool,
    check_frame,
    check_max_condition,
    check_option,
    check_singular,
)
from .dask_backend import check_client, iter_chunks
from .errors import WorkerLost
from .options import CHUNK_SIZE
from .results import MapStream, WorkspaceMap
from .sampling import configurations_from_theta
from .table import map_columns

__all__ = ["iter_stiffness_map", "stiffness_map"]

# -- one chunk -------------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class _Job:
    frame: str
    space: str
    mapping: str
    k_theta: np.ndarray
    wrench: np.ndarray  # (m,) as given, in wrench_frame
    wrench_frame: str
    max_condition: float
    singular: str
    c: np.ndarray | None = None
    S: np.ndarray | None = None
    csv: bool = False
    joint_names: tuple[str, ...] = ()
    gravity: bool = False
    #: the batched stiffness (default cartesian_stiffness_batch), same keywords and result
    evaluator: Callable | None = None


def _evaluate_chunk(robot: Robot, job: _Job, theta: np.ndarray,
                    start: int = 0) -> dict[str, np.ndarray]:
    """Everything of :class:`WorkspaceMap` for one chunk of joint-coordinate rows (the rows
    ``start, …`` of the whole set), and its CSV rows when the job asks for them.

    The stiffness itself is :func:`stiffness_pin.batch.cartesian_stiffness_batch` (or the job's
    evaluator) with the job's ``singular``: row by row the numbers of
    :func:`~stiffness_pin.cartesian_stiffness`; the batch also carries the wrench from
    ``wrench_frame`` into ``frame`` at each row (``result.wrench``).
    """
    Q = configurations_from_theta(robot, theta)
    _, p = tip_placements(robot, Q)
    evaluate = cartesian_stiffness_batch if job.evaluator is None else job.evaluator
    mapping = {} if job.evaluator is not None else {"mapping": job.mapping, "c": job.c,
                                                     "S": job.S}
    try:
        res = evaluate(robot, Q, job.k_theta, job.wrench, wrench_frame=job.wrench_frame,
                       frame=job.frame, space=job.space, gravity=job.gravity,
                       max_condition=job.max_condition, singular=job.singular, **mapping)
        C = res.compliance  # J (K_θ − K_g)⁻¹ Jᵀ, screened: NaN where it does not exist
        # force-only principal stiffnesses, eigenvalues of the symmetric part of (C_tt)⁻¹ (the
        # results' one home, quantities.py); NaN where C_tt fails its screening
        w, V = res.principal_stiffnesses, res.principal_directions
    except SingularConfigurationError as exc:
        raise _at_row(exc, start) from None
    F = np.asarray(res.wrench, dtype=float)
    cond = res.condition_number  # 2-norm, of J (screening.condition_numbers)
    bad_j = ~(cond <= job.max_condition)
    no_c = ~np.isfinite(C).all(axis=(1, 2))
    no_w = ~np.isfinite(w).all(axis=1)
    bad = np.asarray(res.singular, dtype=bool) | bad_j | no_c | no_w
    if job.singular == "raise" and bad.any():
        i = int(np.flatnonzero(bad)[0])
        if bad_j[i]:
            what, c_i = "the task Jacobian J", float(cond[i])
        elif no_c[i]:
            what, c_i = "the Cartesian compliance C", _cond(C[i])
        else:
            t = w.shape[1]
            what, c_i = "the translational block C_tt of the Cartesian compliance", \
                _cond(C[i][:t, :t])
        raise _singular_row(start + i, what, c_i, job.max_condition)
    defl = np.einsum("nij,nj->ni", C, F)
    # a direction is defined up to sign: its largest component positive (the one convention)
    d = orient_directions(np.where(no_w[:, None], 1.0, V[:, :, 0]))
    K = np.array(res.K, dtype=float)
    masked = bad if job.singular == "mask" else no_w  # pinv keeps the pseudo-inverse results
    for arr in (K, defl, w, d):
        arr[masked] = np.nan
    out = {"Q": Q, "tip_position": p, "wrench": F, "K": K, "deflection": defl,
           "condition_number": cond, "singular": bad, "singular_jacobian": bad_j,
           "k_min": w[:, 0], "k_min_direction": d, "k_max": w[:, -1]}
    if job.csv:  # formatting costs as much as the mechanics: do it where the rows are made
        cols = map_columns({**out, "theta": theta}, list(job.joint_names), job.frame, job.space,
                           start)[1]
        out["csv"] = format_csv_rows(cols)
    return out


def _cond(M: np.ndarray) -> float:
    return condition_number(M) if np.isfinite(M).all() else float("inf")


def _singular_row(row: int, what: str, cond: float, limit: float) -> SingularConfigurationError:
    return SingularConfigurationError(
        f"row {row} of theta: {what} is singular or ill-conditioned (condition number "
        f"{cond:.3g}, limit max_condition={limit:.3g}); pass singular='mask' (the default of "
        "a map) or 'pinv'", cond, limit)


def _at_row(exc: SingularConfigurationError, start: int) -> SingularConfigurationError:
    """The batch's error for its row ``r`` of the chunk as the map's row ``start + r``."""
    row, detail = getattr(exc, "row", None), getattr(exc, "detail", None)
    if row is None or detail is None:
        return exc
    return SingularConfigurationError(f"row {start + row} of theta: {detail}",
                                      exc.condition_number, exc.limit)


def _portable_chunk(robot: Robot, job: _Job, theta: np.ndarray, start: int = 0) -> dict:
    """:func:`_evaluate_chunk` for another process (a pool worker, a Dask worker): a singular
    row comes back as data (``"error"``), since an exception with extra constructor arguments
    does not survive the pickling between processes."""
    try:
        return _evaluate_chunk(robot, job, theta, start)
    except SingularConfigurationError as exc:
        return {"error": (str(exc), exc.condition_number, exc.limit),
                "Q": np.empty((0, robot.nq))}


def _checked(parts: Iterator[dict]) -> Iterator[dict]:
    """The parts of an executor, raising a chunk's ``"error"`` (:func:`_portable_chunk`) here;
    closing this generator closes the executor's (which ends its pool or cancels its futures)."""
    try:
        for part in parts:
            if "error" in part:
                raise SingularConfigurationError(*part["error"])
            yield part
    finally:
        parts.close()


# -- executors -------------------------------------------------------------------------------

# The local executor: worker processes forked from this one, each with its own pipe. Nothing is
# shared between two processes but a pipe with one reader and one writer, so no process can die
# holding a lock another one waits for: multiprocessing.Pool's shared result queue could (a
# worker killed by a SIGTERM to the process group while writing a result left its write lock
# taken, and Pool.terminate then waited on it forever). Teardown is os.kill and waitpid, both
# bounded. The contract:
#
# - workers ignore SIGINT (a terminal's Ctrl-C reaches the whole process group: the parent
#   stops them) and die of SIGTERM without a traceback (a batch scheduler's kill of the group);
# - the parent stops them with SIGKILL on any exception (KeyboardInterrupt, Terminated, an error,
#   the consumer closing the stream) and reaps them before the exception propagates; a second
#   signal during the teardown does not interrupt it;
# - a worker whose parent is gone gets EOF or EPIPE on its pipe and exits (at most one chunk
#   later), so no process outlives the map.

_HELD = (signal.SIGINT, signal.SIGTERM)

#: chunks in flight per worker (each task is two row indices: a pipe never fills with tasks)
_PER_WORKER = 2


@contextmanager
def _signals_held():
    """SIGINT and SIGTERM blocked in this thread while the workers are forked: a worker gets them
    only once :func:`_worker_main` has set its own handlers, and the parent gets a signal of that
    moment once every started worker is on its list (to be stopped), not lost."""
    if not hasattr(signal, "pthread_sigmask"):  # pragma: no cover - not POSIX
        yield
        return
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, _HELD)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


def _worker_main(conn, inherited, robot: Robot, job: _Job, theta: np.ndarray) -> None:
    """A worker: evaluate the chunks ``(start, stop)`` read from ``conn`` until EOF or ``None``,
    sending each result (or the exception it raised) back."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    if hasattr(signal, "pthread_sigmask"):
        signal.pthread_sigmask(signal.SIG_UNBLOCK, _HELD)
    for other in inherited:  # the parent's ends (its own included): EOF when the parent dies
        other.close()
    while True:
        try:
            task = conn.recv()
        except (EOFError, OSError):
            return
        if task is None:
            return
        start, stop = task
        try:
            part = _portable_chunk(robot, job, theta[start:stop], start)
        except Exception as exc:  # sent back and raised by the parent
            part = {"exception": exc}
        try:
            try:
                conn.send(part)
            except (pickle.PicklingError, TypeError, AttributeError) as exc:  # before a byte
                conn.send({"exception": AnalysisError(f"map worker: {type(exc).__name__}: "
                                                      f"{exc}")})
        except (BrokenPipeError, OSError):  # the parent is gone
            return


def _pool_context():
    methods = multiprocessing.get_all_start_methods()
    # fork shares the loaded model without re-importing Pinocchio in each worker
    return multiprocessing.get_context("fork" if "fork" in methods else "spawn")


def _each_uninterrupted(items, action) -> None:
    """``action(item)`` for every item even if a signal's exception (KeyboardInterrupt,
    Terminated) lands meanwhile; the first such exception is raised at the end."""
    caught = None
    for item in items:
        while True:
            try:
                action(item)
                break
            except KeyboardInterrupt as exc:
                caught = caught or exc
    if caught is not None:
        raise caught


def _kill(proc) -> None:
    if proc.pid is not None and proc.exitcode is None:
        try:
            os.kill(proc.pid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            pass


def _stop_workers(procs: list, conns: list, *, graceful: bool) -> None:
    """End the workers: closing their pipes ends them when idle (``graceful``); else (or after
    5 s) SIGKILL. Every worker is reaped before this returns."""
    _each_uninterrupted(conns, lambda c: c.close())
    if graceful:
        _each_uninterrupted(procs, lambda p: p.join(5))
    _each_uninterrupted(procs, _kill)
    _each_uninterrupted(procs, lambda p: p.join())


def _died(proc) -> WorkerLost:
    code = proc.exitcode
    how = (f"killed by signal {-code} ({signal.Signals(-code).name})" if code is not None
           and code < 0 else f"exit code {code}")
    hint = " (out of memory? use fewer --workers)" if code == -signal.SIGKILL else ""
    return WorkerLost(f"a worker process of the map died: {how}{hint}")


# long: the local executor's loop: start, feed, collect and tear down the workers in one frame
def _iter_locally(robot: Robot, job: _Job, theta: np.ndarray, chunks: list, workers: int,
                  progress: Callable[[int], None] | None) -> Iterator[dict[str, np.ndarray]]:
    """The chunks in this process (``workers=1``) or in worker processes, yielded in chunk order
    as each is done (the workers are stopped if the consumer stops early, on a signal, on an
    error)."""
    done = 0
    workers = min(int(workers), len(chunks), os.cpu_count() or 1) if len(chunks) > 1 else 1
    if workers == 1:
        for start, ch in chunks:
            part = _evaluate_chunk(robot, job, ch, start)
            done += ch.shape[0]
            if progress:
                progress(done)
            yield part
        return
    from multiprocessing.connection import wait

    bounds = [(start, start + ch.shape[0]) for start, ch in chunks]
    ctx = _pool_context()
    procs: list = []
    conns: list = []
    graceful = False
    try:
        with _signals_held():  # every forked worker is on the lists before a signal lands
            for _ in range(workers):
                mine, theirs = ctx.Pipe(duplex=True)
                proc = ctx.Process(target=_worker_main, daemon=True,
                                   args=(theirs, (*conns, mine), robot, job, theta))
                try:
                    proc.start()
                finally:
                    theirs.close()
                procs.append(proc)
                conns.append(mine)
        assigned = [deque() for _ in procs]  # chunk indices sent to each worker, in order
        held: dict[int, dict] = {}           # parts back before an earlier one
        next_task = next_part = 0
        window = _PER_WORKER * workers       # chunks sent and not yet yielded, at most
        while next_part < len(bounds):
            for w, queue in enumerate(assigned):
                while (len(queue) < _PER_WORKER and next_task < len(bounds)
                       and next_task < next_part + window):
                    conns[w].send(bounds[next_task])
                    queue.append(next_task)
                    next_task += 1
            busy = [w for w, queue in enumerate(assigned) if queue]
            ready = set(wait([conns[w] for w in busy] + [procs[w].sentinel for w in busy]))
            for w in busy:
                if conns[w] in ready:
                    try:
                        part = conns[w].recv()
                    except (EOFError, OSError):
                        procs[w].join(5)
                        raise _died(procs[w]) from None
                    if "exception" in part:
                        raise part["exception"]
                    held[assigned[w].popleft()] = part
                elif procs[w].sentinel in ready:
                    procs[w].join(5)
                    raise _died(procs[w])
            while next_part in held:
                part = held.pop(next_part)
                next_part += 1
                done += part["Q"].shape[0]
                if progress:
                    progress(done)
                yield part
        graceful = True
    finally:
        _stop_workers(procs, conns, graceful=graceful)


# -- the API ---------------------------------------------------------------------------------

def stiffness_map(robot: Robot, theta, k_theta, wrench=None, *,
                  wrench_frame: Frame = WRENCH_FRAME, frame: Frame = FRAME,
                  space: Space | None = None, mapping: Mapping = "cct", c=None, S=None,
                  gravity: bool = False, max_condition: float = MAX_CONDITION,
                  singular: Singular = "mask", progress: Callable[[int], None] | None = None,
                  workers: int = 1, chunk_size: int = CHUNK_SIZE, csv: bool = False,
                  client=None, evaluator: Callable | None = None) -> WorkspaceMap:
    """The Cartesian stiffness (CCT, [G] (32), by default) under ``wrench`` at each row of
    ``theta``: :func:`iter_stiffness_map` collected.

    Parameters
    ----------
    robot:
        The :class:`~stiffness_pin.Robot`.
    theta:
        Joint coordinates (N, nv), one row per configuration (see :func:`sample_theta`,
        :func:`grid_theta`); mapped to configurations ``Q`` (N, nq) with ``pin.integrate``
        from neutral.
    k_theta:
        ``K_θ``: scalar, length-nv vector or (nv, nv) matrix (N·m/rad, N/m).
    wrench:
        One load for every row: ``[f; m]`` (length 6) on se3, in ``wrench_frame``; on the
        translation (3) and planar (2) spaces the task force in world axes. ``None``: no load.
    wrench_frame:
        The frame ``wrench`` is given in (default ``"world_aligned"``: the tip point, world
        axes, a payload's weight); carried into ``frame`` at every configuration. Outside se3
        it must be ``"world_aligned"``.
    frame, space:
        The analysis frame (default ``"body"``) and task space (default ``None``: the robot's
        ``default_space``).
    mapping, c, S:
        The mapping of [G] Table II, as in :func:`~stiffness_pin.cartesian_stiffness`: ``"cct"``
        ([G] (32), default), ``"ct"`` (no ``K_g``), ``"ect"`` ([G] (58), with ``c`` of length
        m shared by all rows) or ``"symmetric"`` ([G] (51), with ``S`` (nv, nv) shared).
    gravity:
        Count the link weights: ``K_C = J⁻ᵀ (K_θ − K_g + ∂g/∂q) J⁻¹`` (``"cct"`` and
        ``"ect"``, as :func:`~stiffness_pin.cartesian_stiffness`).
    max_condition:
        The largest accepted condition number (of ``J``, of each inverted matrix); ``inf``:
        no limit.
    singular:
        ``"mask"`` (default: counted, NaN results), ``"pinv"`` (pseudo-inverses, flagged) or
        ``"raise"`` (the first singular row stops the map).
    progress:
        Called with the number of configurations done after each chunk.
    workers:
        Worker processes; the results do not depend on it (chunks of ``chunk_size`` rows).
    chunk_size:
        Rows per chunk (default :data:`~stiffness_pin.workspace.options.CHUNK_SIZE`).
    csv:
        Also format the CSV rows chunk by chunk (in the workers); see
        :meth:`WorkspaceMap.csv_text`.
    client:
        A ``distributed.Client``: run the same chunks as Dask futures on its cluster instead of
        local processes (``workers`` is then ignored); the results are identical
        (:mod:`stiffness_pin.workspace.dask_backend`). The workers build the robot from its
        URDF text (``robot.build_recipe``).
    evaluator:
        Another batched stiffness with the positionals ``(robot, Q, k_theta, wrench)``, the
        options ``wrench_frame, frame, space, gravity, max_condition, singular`` and the result
        of :func:`~stiffness_pin.batch.cartesian_stiffness_batch` (picklable for ``workers > 1``
        and Dask), e.g. ``functools.partial(stiffness_pin.flexible.vjm_stiffness_batch,
        links=…, passive=…)`` for flexible links ([G] Table III); it replaces the mapping
        (``mapping`` must be ``"cct"``).

    Returns
    -------
    WorkspaceMap

    Raises
    ------
    InvalidInputError
        A wrong shape, a non-finite value, an unknown option, ``wrench_frame`` other than
        ``"world_aligned"`` outside se3, a space with more task coordinates than joints.
    SingularConfigurationError
        With ``singular="raise"``, at the first singular row (its row of ``theta``).
    ClusterError
        With ``client``: a cluster that cannot run the map.
    """
    return iter_stiffness_map(robot, theta, k_theta, wrench, wrench_frame=wrench_frame,
                              frame=frame, space=space, mapping=mapping, c=c, S=S,
                              gravity=gravity, max_condition=max_condition, singular=singular,
                              progress=progress, workers=workers, chunk_size=chunk_size,
                              csv=csv, client=client, evaluator=evaluator).collect()


def _positive_int(name: str, value) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise InvalidInputError(f"{name} must be a positive integer; got {value!r}")
    return int(value)


def iter_stiffness_map(robot: Robot, theta, k_theta, wrench=None, *,
                       wrench_frame: Frame = WRENCH_FRAME, frame: Frame = FRAME,
                       space: Space | None = None, mapping: Mapping = "cct", c=None, S=None,
                       gravity: bool = False, max_condition: float = MAX_CONDITION,
                       singular: Singular = "mask",
                       progress: Callable[[int], None] | None = None, workers: int = 1,
                       chunk_size: int = CHUNK_SIZE, csv: bool = False, client=None,
                       evaluator: Callable | None = None) -> MapStream:
    """:func:`stiffness_map` as a stream: the same arguments (checked here, before any work).

    Returns
    -------
    MapStream
        Its iteration yields each chunk's arrays (a dict with the per-row fields of
        :class:`WorkspaceMap`, and the chunk's ``"csv"`` rows with ``csv=True``) in chunk
        order, as soon as the next chunk is done. Memory then does not grow with N beyond the
        joint coordinates; :meth:`MapStream.collect` gives the :class:`WorkspaceMap` of
        :func:`stiffness_map`.

    Raises
    ------
    InvalidInputError, SingularConfigurationError, ClusterError
        As :func:`stiffness_map` (a singular row or a cluster failure while iterating).
    """
    from ..mappings import check_gravity_mapping, mapping_parameters

    space = robot.default_space if space is None else check_option("space", space, SPACES)
    frame = check_frame("frame", frame)
    wrench_frame = check_wrench_frame(wrench_frame, space)
    tf = task_frame(frame, space)
    mapping = check_option("mapping", mapping, MAPPINGS)
    if evaluator is not None and mapping != "cct":
        raise InvalidInputError(
            f"evaluator replaces the mapping (e.g. the virtual-joint stiffness of [G] Table III, "
            f"a load mapping): mapping must be 'cct'; got {mapping!r}")
    singular = check_singular(singular)
    gravity = check_gravity_mapping(gravity, mapping)
    n, m = robot.nv, SPACE_DIM[space]
    if n < m and evaluator is None:  # an evaluator (virtual joints) may add the coordinates
        raise InvalidInputError(
            f"{robot.name} has {n} joints for {m} task coordinates of space {space!r}: no finite "
            "Cartesian stiffness to map; choose a smaller space ('translation' or 'planar')")
    coords = as_float_array("theta", theta)
    if coords.ndim != 2 or coords.shape[1] != n or coords.shape[0] < 1:
        raise InvalidInputError(
            f"theta must be an (N, nv={n}) array of joint coordinates; got shape {coords.shape}")
    if not np.all(np.isfinite(coords)):
        raise InvalidInputError("theta must contain only finite numbers (found NaN or inf)")
    Kt = as_stiffness_matrix("k_theta", k_theta, n)
    load = np.zeros(m) if wrench is None else as_vector("wrench", wrench, m)
    cv, Sm = mapping_parameters(mapping, c, S, n, m)
    workers = _positive_int("workers", workers)
    chunk_size = _positive_int("chunk_size", chunk_size)
    max_condition = check_max_condition(max_condition)
    csv = check_bool("csv", csv)
    if progress is not None and not callable(progress):
        raise InvalidInputError(f"progress must be callable or None; got {progress!r}")
    job = _Job(tf, space, mapping, Kt, load, wrench_frame, float(max_condition), singular, cv,
               Sm, csv, tuple(robot.joint_names), gravity, evaluator)
    chunks = [(i, coords[i:i + chunk_size]) for i in range(0, coords.shape[0], chunk_size)]
    if client is not None:
        parts = _checked(iter_chunks(check_client(client), robot, _portable_chunk, job, chunks,
                                     progress))
    else:
        parts = _checked(_iter_locally(robot, job, coords, chunks, workers, progress))
    return MapStream(robot=robot.name, tip=robot.tip, joint_names=tuple(robot.joint_names),
                     frame=tf, space=space, mapping=mapping, wrench_given=load,
                     wrench_frame=wrench_frame, k_theta=Kt, max_condition=float(max_condition),
                     policy=singular, gravity=gravity, c=cv, S=Sm, theta=coords, csv=csv,
                     parts=parts)


