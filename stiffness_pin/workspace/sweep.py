"""Workspace stiffness maps: the CCT stiffness (32) under a load, over many configurations.

A map evaluates, for each configuration ``q_i`` of a set (uniform samples inside the joint limits,
or a grid over chosen joints), with ``F_i`` the load expressed in the analysis frame:

- ``K_C = J⁻ᵀ (K_θ − K_g) J⁻¹`` (32), or for a redundant arm (``n > m``) the compliance form
  ``C = J (K_θ − K_g)⁻¹ Jᵀ``, ``K_C = C⁻¹`` (same as :func:`stiffness_pin.cartesian_stiffness`);
- the tip deflection ``δx = C F`` (translation in mm, rotation in mrad); in the spatial frame
  the linear part of ``δx`` is that of the point at the world origin, so the tip point's
  translation is reported, ``δp = δv + δθ × p`` (:func:`tip_translation`);
- the force-only principal translational stiffnesses, the eigenvalues of the symmetric part of
  ``(C_tt)⁻¹`` (``C_tt`` the translational block of the compliance: the tip free to rotate, as
  :attr:`StiffnessResult.principal_stiffnesses`): the smallest with its unit direction (in the
  axes of the analysis frame), and the largest;
- the condition number of ``J`` and the tip position in the world.

Configurations where ``J`` (or ``K_θ − K_g``, or ``K_C``) is too ill-conditioned to invert are
flagged ``singular`` with NaN results; they are counted, never raised.

The batched linear algebra runs on fixed-size chunks of configurations whatever the number of
worker processes, so ``workers=N`` returns bit-for-bit the arrays of ``workers=1``.

The load is given once. As everywhere in the Python API it is by default expressed in the frame of
``J`` (the analysis ``frame``), so the same ``F`` gives the same ``K_C`` as
:func:`~stiffness_pin.cartesian_stiffness`; with ``wrench_frame`` (e.g. ``"world_aligned"``: world
axes at the tip point, a payload's weight, the CLI's default) it is re-expressed at every
configuration in ``frame`` (:func:`stiffness_pin.frames.change_wrench_frame_arrays`).
"""

from __future__ import annotations

import multiprocessing
import os
import signal
from collections import deque
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field, fields
from itertools import islice
from typing import Literal

import numpy as np

from ..batch import cartesian_stiffness_batch
from ..errors import InvalidInputError
from ..frames import FRAMES, change_wrench_frame_arrays, tip_placements, tip_translation
from ..kinematics import SPACE_DIM, Frame, Space, task_frame
from ..mappings import MAX_CONDITION
from ..robot import Robot
from ..validation import (
    as_float_array,
    as_stiffness_matrix,
    as_vector,
    check_max_condition,
    check_option,
)
from .dask_backend import check_client, iter_chunks
from .sampling import configurations_from_angles
from .table import COLUMN_SOURCES, format_csv_rows, map_columns

WorkspaceMapping = Literal["cct", "ct"]
#: configurations per batched linear-algebra call (fixed, so results do not depend on workers)
CHUNK_SIZE = 2048


# -- the map ---------------------------------------------------------------------------------

@dataclass(frozen=True)
class MapSettings:
    """What a map was run with: the robot and tip, the frame, space and mapping, the load as given
    and the frame it was given in, ``K_θ`` and ``max_condition``."""

    robot: str
    tip: str
    joint_names: list[str]
    frame: str
    space: str
    mapping: str
    wrench_given: np.ndarray
    wrench_frame: str
    k_theta: np.ndarray
    max_condition: float


@dataclass(frozen=True)
class WorkspaceMap(MapSettings):
    """Per-configuration results of :func:`stiffness_map` (N configurations, task dimension m).

    Arrays are NaN on ``singular`` rows (except ``angles``, ``q``, ``tip_position`` and
    ``condition_number``). Units: SI (m, rad, N, N·m); ``deflection_mm``/``rotation_mrad`` as named.
    """

    angles: np.ndarray            # (N, nv) joint coordinates
    q: np.ndarray                 # (N, nq) Pinocchio configurations
    tip_position: np.ndarray      # (N, 3) world
    wrench: np.ndarray            # (N, m) the load in the analysis frame
    K: np.ndarray                 # (N, m, m) Cartesian stiffness
    deflection: np.ndarray        # (N, m) δx = C F
    condition_number: np.ndarray  # (N,) of J
    singular: np.ndarray          # (N,) bool
    singular_jacobian: np.ndarray  # (N,) bool: J itself too ill-conditioned
    k_min: np.ndarray             # (N,) smallest force-only translational stiffness, (C_tt)⁻¹
    k_min_direction: np.ndarray   # (N, t) its unit direction, t = 3 (2 on planar)
    k_max: np.ndarray             # (N,) largest force-only translational stiffness
    extras: dict = field(default_factory=dict, repr=False)

    @property
    def n(self) -> int:
        return self.angles.shape[0]

    @property
    def translation_deflection(self) -> np.ndarray:
        """The tip point's translation (m) under the load: 3 components (2 on planar), in the
        axes of ``frame`` (world axes for spatial; see :func:`tip_translation`)."""
        return tip_translation(self.deflection, self.tip_position, self.frame, self.space)

    @property
    def deflection_mm(self) -> np.ndarray:
        """``‖δp‖`` in mm."""
        return 1e3 * np.linalg.norm(self.translation_deflection, axis=1)

    @property
    def rotation_mrad(self) -> np.ndarray | None:
        """``‖δθ‖`` in mrad (se3 only)."""
        if self.space != "se3":
            return None
        return 1e3 * np.linalg.norm(self.deflection[:, 3:], axis=1)

    def summary(self) -> dict:
        """Min, median, max of the main quantities over the regular samples, and the worst ones."""
        scalars = {"singular": self.singular, "singular_jacobian": self.singular_jacobian,
                   "k_min": self.k_min, "k_max": self.k_max, "deflection_mm": self.deflection_mm,
                   "condition_number": self.condition_number}
        if self.rotation_mrad is not None:
            scalars["rotation_mrad"] = self.rotation_mrad
        return _summary(scalars, self._row)

    def _row(self, i: int) -> dict:
        return {"sample": i, "angles": self.angles[i], "tip_position": self.tip_position[i],
                "k_min": float(self.k_min[i]), "k_min_direction": self.k_min_direction[i],
                "deflection_mm": float(self.deflection_mm[i]),
                "condition_number": float(self.condition_number[i])}

    def columns(self) -> tuple[list[str], np.ndarray]:
        """CSV columns (names and an (N, c) float array), one row per configuration."""
        arrays = {k: getattr(self, k) for k in COLUMN_SOURCES}
        return map_columns(arrays, self.joint_names, self.space, self.frame, start=0)

    def csv_text(self) -> str:
        """The CSV file: a header row, then one row per configuration (``CSV_FORMAT``)."""
        return "".join(self._csv_parts())

    def write_csv(self, fh) -> None:
        """Write :meth:`csv_text` to the text file ``fh`` piece by piece (no giant string)."""
        for part in self._csv_parts():
            fh.write(part)

    def _csv_parts(self):
        names = map_columns({k: getattr(self, k)[:1] for k in COLUMN_SOURCES},
                            self.joint_names, self.space, self.frame, 0)[0]
        yield ",".join(names) + "\n"
        if "csv" in self.extras:  # formatted by the workers, chunk by chunk
            yield from self.extras["csv"]
        else:
            yield format_csv_rows(self.columns()[1])


@dataclass(frozen=True)
class MapStream(MapSettings):
    """A map being computed (:func:`iter_stiffness_map`): the run's settings and, on iteration,
    each chunk's arrays in chunk order (once)."""

    angles: np.ndarray  # (N, nv) all the joint coordinates (the chunks' rows, in order)
    csv: bool
    parts: Iterator[dict] = field(repr=False)

    def __iter__(self) -> Iterator[dict]:
        return self.parts

    def csv_header(self, part: dict) -> str:
        """The CSV's header row (as :meth:`WorkspaceMap.csv_text`), from any chunk ``part``."""
        one = {k: part[k][:1] for k in COLUMN_SOURCES if k != "angles"}
        one["angles"] = self.angles[:1]
        return ",".join(map_columns(one, self.joint_names, self.space, self.frame, 0)[0]) + "\n"

    def collect(self) -> WorkspaceMap:
        """Every chunk joined: the :class:`WorkspaceMap` of :func:`stiffness_map`."""
        parts = list(self.parts)
        csv_parts = [p.pop("csv") for p in parts] if self.csv else None
        cat = {k: np.concatenate([p[k] for p in parts]) for k in parts[0] if k != "angles"}
        settings = {f.name: getattr(self, f.name) for f in fields(MapSettings)}
        return WorkspaceMap(**settings, angles=self.angles.copy(),
                            extras={"csv": csv_parts} if self.csv else {}, **cat)


class MapSummary:
    """:meth:`WorkspaceMap.summary` built chunk by chunk (:meth:`add` each part of a
    :class:`MapStream` in order), keeping only the per-row scalars it needs (about 42 bytes a
    row) and the details of each chunk's softest and most deflected rows."""

    def __init__(self, stream: MapStream):
        self._stream = stream
        self._scalars: dict[str, np.ndarray] = {}  # (N,) each, filled chunk by chunk
        self._rows: dict[int, dict] = {}
        self._start = 0

    def add(self, part: dict) -> None:
        st = self._stream
        sing, k_min = part["singular"], part["k_min"]
        d_mm = 1e3 * np.linalg.norm(tip_translation(part["deflection"], part["tip_position"],
                                                    st.frame, st.space), axis=1)
        scalars = {"singular": sing, "singular_jacobian": part["singular_jacobian"],
                   "k_min": k_min, "k_max": part["k_max"], "deflection_mm": d_mm,
                   "condition_number": part["condition_number"]}
        if st.space == "se3":
            scalars["rotation_mrad"] = 1e3 * np.linalg.norm(part["deflection"][:, 3:], axis=1)
        n, end = st.angles.shape[0], self._start + sing.shape[0]
        for key, v in scalars.items():  # preallocated: no joining (and doubling) at the end
            if key not in self._scalars:
                self._scalars[key] = np.empty(n, dtype=np.asarray(v).dtype)
            self._scalars[key][self._start:end] = v
        ok = ~sing
        if ok.any():  # the summary's worst rows are the first of their chunk: keep those
            idx = np.flatnonzero(ok)
            for i in (int(idx[np.argmin(k_min[ok])]), int(idx[np.argmax(d_mm[ok])])):
                g = self._start + i
                self._rows[g] = {
                    "sample": g, "angles": st.angles[g],
                    "tip_position": np.array(part["tip_position"][i]),  # copies: views would
                    "k_min": float(k_min[i]),                           # keep the chunk alive
                    "k_min_direction": np.array(part["k_min_direction"][i]),
                    "deflection_mm": float(d_mm[i]),
                    "condition_number": float(part["condition_number"][i])}
        self._start += sing.shape[0]

    def summary(self) -> dict:
        """The summary of the rows added so far (of :meth:`WorkspaceMap.summary`)."""
        scalars = {k: v[:self._start] for k, v in self._scalars.items()}
        return _summary(scalars, self._rows.__getitem__)


def _summary(scalars: dict[str, np.ndarray], row: Callable[[int], dict]) -> dict:
    """:meth:`WorkspaceMap.summary` from the per-row scalars (``singular``, ``singular_jacobian``,
    ``k_min``, ``k_max``, ``deflection_mm``, ``condition_number``, optional ``rotation_mrad``);
    ``row(i)`` gives the details of row ``i`` (the softest and the most deflected)."""
    singular, k_min = scalars["singular"], scalars["k_min"]
    ok = ~singular
    out: dict = {"samples": int(singular.shape[0]), "singular": int(singular.sum()),
                 "singular_jacobian": int(scalars["singular_jacobian"].sum()),
                 "not_positive_definite": int(np.sum(ok & (k_min <= 0)))}
    for key in ("k_min", "k_max", "deflection_mm", "condition_number", "rotation_mrad"):
        if key not in scalars:
            continue
        vals = scalars[key][ok]  # a copy (boolean index): the median may partition it in place
        out[key] = ({"min": float(vals.min()),
                     "median": float(np.median(vals, overwrite_input=True)),
                     "max": float(vals.max())} if vals.size else None)
    if ok.any():
        idx = np.flatnonzero(ok)
        out["worst_k_min"] = row(int(idx[np.argmin(k_min[ok])]))
        out["worst_deflection"] = row(int(idx[np.argmax(scalars["deflection_mm"][ok])]))
    else:
        out["worst_k_min"] = out["worst_deflection"] = None
    return out


@dataclass(frozen=True)
class _Job:
    frame: str
    space: str
    mapping: str
    k_theta: np.ndarray
    wrench: np.ndarray
    wrench_frame: str
    max_condition: float
    csv: bool = False
    joint_names: tuple[str, ...] = ()
    gravity: bool = False
    #: the batched stiffness (default cartesian_stiffness_batch), same keywords and result
    evaluator: Callable | None = None


def _evaluate_chunk(robot: Robot, job: _Job, angles: np.ndarray,
                    start: int = 0) -> dict[str, np.ndarray]:
    """Everything of :class:`WorkspaceMap` for one chunk of joint-angle rows (the rows
    ``start, …`` of the whole set), and its CSV rows when the job asks for them.

    The stiffness itself is :func:`stiffness_pin.batch.cartesian_stiffness_batch` with
    ``singular="mask"``: row by row the numbers of :func:`cartesian_stiffness`.
    """
    N = angles.shape[0]
    m = SPACE_DIM[job.space]
    Q = configurations_from_angles(robot, angles)
    R, p = tip_placements(robot, Q)
    # the load in the analysis frame, at every configuration
    if job.space == "se3" and job.wrench_frame != job.frame:
        F = change_wrench_frame_arrays(np.broadcast_to(job.wrench, (N, 6)), R, p,
                                       job.wrench_frame, job.frame)
    else:
        F = np.broadcast_to(job.wrench, (N, m)).copy()
    evaluate = cartesian_stiffness_batch if job.evaluator is None else job.evaluator
    res = evaluate(robot, Q, job.k_theta, F, mapping=job.mapping, frame=job.frame,
                   space=job.space, max_condition=job.max_condition, singular="mask",
                   gravity=job.gravity)
    K = res.K
    C = res.compliance  # J (K_θ − K_g)⁻¹ Jᵀ, screened: NaN where it does not exist
    bad = res.singular | np.isnan(C).any(axis=(1, 2))
    cond = res.condition_number
    bad_j = ~(cond <= job.max_condition)
    bad |= bad_j
    defl = np.einsum("nij,nj->ni", C, F)
    # force-only principal stiffnesses, eigenvalues of the symmetric part of (C_tt)⁻¹ (the
    # results' one home, quantities.py); NaN where C_tt fails its screening: singular too
    w, V = res.principal_stiffnesses, res.principal_directions
    bad |= ~np.isfinite(w).all(axis=1)
    d = np.where(bad[:, None], 1.0, V[:, :, 0])
    # a direction is defined up to sign: make its largest component positive (deterministic)
    sign = np.sign(d[np.arange(N), np.argmax(np.abs(d), axis=1)])
    d = d * np.where(sign == 0, 1.0, sign)[:, None]
    K = K.copy()
    for arr in (K, defl, w, d):
        arr[bad] = np.nan
    out = {"angles": angles, "q": Q, "tip_position": p, "wrench": F, "K": K, "deflection": defl,
           "condition_number": cond, "singular": bad, "singular_jacobian": bad_j,
           "k_min": w[:, 0], "k_min_direction": d, "k_max": w[:, -1]}
    if job.csv:  # formatting costs as much as the mechanics: do it where the rows are made
        cols = map_columns(out, list(job.joint_names), job.space, job.frame, start)[1]
        out["csv"] = format_csv_rows(cols)
    return out


# worker-process state (set once per process by the pool initializer, inherited under fork)
_WORKER: dict = {}


def _init_worker(robot: Robot, job: _Job, angles: np.ndarray) -> None:
    # Ctrl-C reaches the whole process group: the parent stops the pool, the workers stay
    # quiet; SIGTERM (the pool's terminate, or a kill) ends a worker without a traceback
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    _WORKER["robot"], _WORKER["job"], _WORKER["angles"] = robot, job, angles


def _run_chunk(task: tuple[int, int]) -> dict[str, np.ndarray]:
    start, stop = task
    return _evaluate_chunk(_WORKER["robot"], _WORKER["job"], _WORKER["angles"][start:stop],
                           start)


def _pool_context():
    methods = multiprocessing.get_all_start_methods()
    # fork shares the loaded model without re-importing Pinocchio in each worker
    return multiprocessing.get_context("fork" if "fork" in methods else "spawn")


def _iter_locally(robot: Robot, job: _Job, angles: np.ndarray, chunks: list, workers: int,
                  progress: Callable[[int], None] | None) -> Iterator[dict[str, np.ndarray]]:
    """The chunks in this process (``workers=1``) or a process pool, yielded in chunk order as
    each is done (the pool is terminated if the consumer stops early)."""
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
    # The workers get the angles once (inherited under fork) and each task is two row indices,
    # at most 2 per worker in flight: the pool's task pipe never fills, so terminating the pool
    # (a consumer that stops early, Ctrl-C, SIGTERM) cannot block on a half-sent task, as it
    # could with imap's eager queue of whole chunks.
    bounds = iter([(start, start + ch.shape[0]) for start, ch in chunks])
    with _pool_context().Pool(workers, initializer=_init_worker,
                              initargs=(robot, job, angles)) as pool:
        pending = deque(pool.apply_async(_run_chunk, (b,)) for b in islice(bounds, 2 * workers))
        while pending:
            part = pending.popleft().get()
            for b in islice(bounds, 1):
                pending.append(pool.apply_async(_run_chunk, (b,)))
            done += part["q"].shape[0]
            if progress:
                progress(done)
            yield part


def stiffness_map(robot: Robot, angles, k_theta, wrench=None, *,
                  wrench_frame: Frame | None = None, frame: Frame = "body",
                  space: Space | None = None, mapping: WorkspaceMapping = "cct",
                  max_condition: float = MAX_CONDITION, workers: int = 1,
                  chunk_size: int = CHUNK_SIZE,
                  progress: Callable[[int], None] | None = None,
                  csv: bool = False, client=None, gravity: bool = False,
                  evaluator: Callable | None = None) -> WorkspaceMap:
    """The CCT stiffness (32) under ``wrench`` at each row of ``angles`` (N, nv).

    Parameters
    ----------
    angles:
        Joint coordinates, one row per configuration (see :func:`sample_angles`,
        :func:`grid_angles`); mapped to configurations with ``pin.integrate`` from neutral.
    k_theta:
        ``K_θ``: scalar, length-nv vector or (nv, nv) matrix (N·m/rad, N/m).
    wrench:
        The load ``[f; m]`` (se3, length 6) in ``wrench_frame``; on the translation (3) and
        planar (2) spaces, the task force in world axes. ``None``: no load.
    wrench_frame:
        The frame ``wrench`` is given in; default ``None``: the analysis frame (the frame of J).
    frame, space:
        The analysis frame and task space (default space: the robot's ``default_space``).
    mapping:
        ``"cct"`` (32) or ``"ct"`` (no ``K_g``), for comparison.
    workers:
        Worker processes; the results do not depend on it (chunks of ``chunk_size`` rows).
    progress:
        Called with the number of configurations done after each chunk.
    csv:
        Also format the CSV rows chunk by chunk (in the workers); see :meth:`WorkspaceMap.csv_text`.
    client:
        A ``distributed.Client``: run the same chunks as Dask futures on its cluster instead of
        local processes (``workers`` is then ignored); the results are identical
        (:mod:`stiffness_pin.workspace.dask_backend`). The workers build the robot from its URDF
        text (``robot.build_recipe``).
    gravity:
        Count the link weights: ``K_C = J⁻ᵀ (K_θ − K_g + ∂g/∂q) J⁻¹`` (``"cct"`` only; see
        :func:`stiffness_pin.cartesian_stiffness`).
    evaluator:
        Another batched stiffness with the keywords and result of
        :func:`~stiffness_pin.batch.cartesian_stiffness_batch` (picklable for ``workers > 1``
        and Dask), e.g. ``functools.partial(stiffness_pin.flexible.vjm_stiffness_batch,
        links=…, passive=…)`` for flexible links (Table III).
    """
    return iter_stiffness_map(robot, angles, k_theta, wrench, wrench_frame=wrench_frame,
                              frame=frame, space=space, mapping=mapping,
                              max_condition=max_condition, workers=workers,
                              chunk_size=chunk_size, progress=progress, csv=csv, client=client,
                              gravity=gravity, evaluator=evaluator).collect()


def iter_stiffness_map(robot: Robot, angles, k_theta, wrench=None, *,
                       wrench_frame: Frame | None = None, frame: Frame = "body",
                       space: Space | None = None, mapping: WorkspaceMapping = "cct",
                       max_condition: float = MAX_CONDITION, workers: int = 1,
                       chunk_size: int = CHUNK_SIZE,
                       progress: Callable[[int], None] | None = None,
                       csv: bool = False, client=None, gravity: bool = False,
                       evaluator: Callable | None = None) -> MapStream:
    """:func:`stiffness_map` as a stream: the same arguments (checked here, before any work),
    and a :class:`MapStream` whose iteration yields each chunk's arrays (a dict with the keys
    of :class:`WorkspaceMap`'s per-row arrays, the chunk's ``"csv"`` rows with ``csv=True``) in
    chunk order, as soon as the next chunk is done. Memory then does not grow with N beyond the
    angles; :meth:`MapStream.collect` gives the :class:`WorkspaceMap` of :func:`stiffness_map`.
    """
    space = robot.default_space if space is None else space
    tf = task_frame(frame, space)
    wrench_frame = tf if wrench_frame is None else check_option("wrench_frame", wrench_frame,
                                                                  FRAMES)
    check_option("mapping", mapping, ("cct", "ct"))
    n, m = robot.nv, SPACE_DIM[space]
    if n < m:
        raise InvalidInputError(
            f"{robot.name} has {n} joints for {m} task coordinates of space {space!r}: no finite "
            "Cartesian stiffness to map; choose a smaller space ('translation' or 'planar')")
    if space != "se3" and wrench_frame != "world_aligned":
        raise InvalidInputError(
            f"on space {space!r} the load is a force in world axes: wrench_frame must be "
            f"'world_aligned'; got {wrench_frame!r}")
    Q = as_float_array("angles", angles)
    if Q.ndim != 2 or Q.shape[1] != n or Q.shape[0] < 1:
        raise InvalidInputError(
            f"angles must be an (N, nv={n}) array of joint coordinates; got shape {Q.shape}")
    if not np.all(np.isfinite(Q)):
        raise InvalidInputError("angles must contain only finite numbers (found NaN or inf)")
    Kt = as_stiffness_matrix("k_theta", k_theta, n)
    F = np.zeros(m) if wrench is None else as_vector("wrench", wrench, m)
    if not (isinstance(workers, (int, np.integer)) and workers >= 1):
        raise InvalidInputError(f"workers must be a positive integer; got {workers!r}")
    if not (isinstance(chunk_size, (int, np.integer)) and chunk_size >= 1):
        raise InvalidInputError(f"chunk_size must be a positive integer; got {chunk_size!r}")
    max_condition = check_max_condition(max_condition)
    if gravity and mapping != "cct":
        raise InvalidInputError(f"gravity=True needs the mapping 'cct'; got {mapping!r}")
    job = _Job(tf, space, mapping, Kt, F, wrench_frame, float(max_condition), bool(csv),
               tuple(robot.joint_names), bool(gravity), evaluator)
    chunks = [(i, Q[i:i + chunk_size]) for i in range(0, Q.shape[0], chunk_size)]
    if client is not None:
        parts = iter_chunks(check_client(client), robot, _evaluate_chunk, job, chunks, progress)
    else:
        parts = _iter_locally(robot, job, Q, chunks, workers, progress)
    return MapStream(robot=robot.name, tip=robot.tip, joint_names=robot.joint_names,
                     frame=tf, space=space, mapping=mapping, wrench_given=F,
                     wrench_frame=wrench_frame, k_theta=Kt, max_condition=float(max_condition),
                     angles=Q, csv=bool(csv), parts=parts)
