"""Workspace stiffness maps: the CCT stiffness (32) under a load, over many configurations.

A map evaluates, for each configuration ``q_i`` of a set (uniform samples inside the joint limits,
or a grid over chosen joints), with ``F_i`` the load expressed in the analysis frame:

- ``K_C = J⁻ᵀ (K_θ − K_g) J⁻¹`` (32), or for a redundant arm (``n > m``) the compliance form
  ``C = J (K_θ − K_g)⁻¹ Jᵀ``, ``K_C = C⁻¹`` (same as :func:`stiffness_pin.cartesian_stiffness`);
- the tip deflection ``δx = C F`` (translation in mm, rotation in mrad); in the spatial frame
  the linear part of ``δx`` is that of the point at the world origin, so the tip point's
  translation is reported, ``δp = δv + δθ × p`` (:func:`tip_translation`);
- the smallest eigenvalue of the symmetric part of the translational block ``K_C[:3, :3]`` and its
  unit direction (in the axes of the analysis frame), and the largest;
- the condition number of ``J`` and the tip position in the world.

Configurations where ``J`` (or ``K_θ − K_g``, or ``K_C``) is too ill-conditioned to invert are
flagged ``singular`` with NaN results; they are counted, never raised.

The batched linear algebra runs on fixed-size chunks of configurations whatever the number of
worker processes, so ``workers=N`` returns bit-for-bit the arrays of ``workers=1``.

The load is given once, in ``wrench_frame`` (by default ``"world_aligned"``: world axes at the tip
point, e.g. a payload's weight), and re-expressed at every configuration in the analysis ``frame``
with :func:`change_wrench_frame`.
"""

from __future__ import annotations

import multiprocessing
import os
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
import pinocchio as pin

from ..batch import _screened_solve, cartesian_stiffness_batch
from ..errors import InvalidInputError
from ..kinematics import SPACE_DIM, Frame, Space, task_frame
from ..mappings import MAX_CONDITION
from ..robot import Robot
from ..validation import as_float_array, as_stiffness_matrix, as_vector, check_option

WorkspaceMapping = Literal["cct", "ct"]
FRAMES = ("body", "spatial", "world_aligned")
#: configurations per batched linear-algebra call (fixed, so results do not depend on workers)
CHUNK_SIZE = 2048


# -- wrench frames ----------------------------------------------------------------------------

def _frame_placement(R: np.ndarray, p: np.ndarray, frame: str) -> tuple[np.ndarray, np.ndarray]:
    """Rotation and origin (in world) of ``frame`` given the tip placement ``(R, p)``."""
    if frame == "body":
        return R, p
    eye = np.broadcast_to(np.eye(3), R.shape)
    if frame == "world_aligned":
        return eye, p
    return eye, np.zeros_like(p)  # spatial: the world frame, wrench referred to the origin


def change_wrench_frame_arrays(F: np.ndarray, R: np.ndarray, p: np.ndarray, from_frame: str,
                               to_frame: str) -> np.ndarray:
    """Re-express wrenches ``F = [f; m]`` (..., 6) between tip-related frames, vectorised.

    With ``(R_a, p_a)`` the placement of frame ``a`` in the world (body: the tip placement
    ``(R, p)``; world_aligned: ``(I, p)``; spatial: ``(I, 0)``), a wrench goes to the world as
    ``f_w = R_a f``, ``m_w = R_a m + p_a × f_w`` and back to frame ``b`` as
    ``f_b = R_bᵀ f_w``, ``m_b = R_bᵀ (m_w − p_b × f_w)`` (the dual of the twist adjoint).
    ``R`` (..., 3, 3) and ``p`` (..., 3) are the tip rotations and positions.
    """
    F = np.asarray(F, dtype=float)
    Ra, pa = _frame_placement(R, p, from_frame)
    Rb, pb = _frame_placement(R, p, to_frame)
    fw = np.einsum("...ij,...j->...i", Ra, F[..., :3])
    mw = np.einsum("...ij,...j->...i", Ra, F[..., 3:]) + np.cross(pa, fw)
    fb = np.einsum("...ji,...j->...i", Rb, fw)
    mb = np.einsum("...ji,...j->...i", Rb, mw - np.cross(pb, fw))
    return np.concatenate([fb, mb], axis=-1)


def change_wrench_frame(robot: Robot, q, wrench, from_frame: Frame, to_frame: Frame) -> np.ndarray:
    """The tip wrench ``[f; m]`` given in ``from_frame``, expressed in ``to_frame`` at ``q``.

    Frames as in :mod:`stiffness_pin.kinematics`: ``body`` (tip frame), ``spatial`` (world frame,
    the moment referred to the world origin) and ``world_aligned`` (world axes at the tip point).
    """
    check_option("from_frame", from_frame, FRAMES)
    check_option("to_frame", to_frame, FRAMES)
    F = as_vector("wrench", wrench, 6)
    M = robot.tip_placement(q)
    return change_wrench_frame_arrays(F, M.rotation, M.translation, from_frame, to_frame)


# -- configuration sets ----------------------------------------------------------------------

def _finite_limits(robot: Robot) -> tuple[np.ndarray, np.ndarray]:
    lo, hi = robot.angle_limits()
    return np.where(np.isfinite(lo), lo, -np.pi), np.where(np.isfinite(hi), hi, np.pi)


def sample_angles(robot: Robot, n: int, seed: int | None = 0) -> np.ndarray:
    """``n`` joint-angle vectors (n, nv) drawn uniformly inside the joint limits.

    Unbounded (continuous) joints are drawn in [−π, π]. The draw is
    ``default_rng(seed).uniform(lo, hi, (n, nv))``: the same numbers, in the same order, as ``n``
    successive calls of :meth:`Robot.random_configuration` with that generator.
    """
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise InvalidInputError(f"n must be a positive integer number of samples; got {n!r}")
    lo, hi = _finite_limits(robot)
    return np.random.default_rng(seed).uniform(lo, hi, size=(int(n), robot.nv))


@dataclass(frozen=True)
class GridAxis:
    """``count`` evenly spaced values of joint ``joint`` from ``lower`` to ``upper`` (inclusive)."""

    joint: str
    lower: float
    upper: float
    count: int


def grid_angles(robot: Robot, axes: Sequence[GridAxis], base=None) -> np.ndarray:
    """The Cartesian product of the ``axes`` (first axis slowest), other joints at ``base``.

    ``base`` is a joint-angle vector (nv); default: the angles of ``robot.q0``.
    Returns (Π count_i, nv) joint-angle vectors.
    """
    names = robot.joint_names
    base = (robot.angles_from_configuration(robot.q0) if base is None
            else as_vector("base", base, robot.nv))
    if not axes:
        raise InvalidInputError("grid needs at least one axis (joint, lower, upper, count)")
    cols, values = [], []
    for ax in axes:
        if ax.joint not in names:
            raise InvalidInputError(
                f"grid joint {ax.joint!r} is not a movable joint of {robot.name} "
                f"(joints: {', '.join(names)})")
        j = robot.joints[names.index(ax.joint)]
        if j.nv != 1:
            raise InvalidInputError(f"grid joint {ax.joint!r} has {j.nv} velocity coordinates")
        if ax.joint in [names[c] for c in cols]:
            raise InvalidInputError(f"grid joint {ax.joint!r} is given twice")
        if not (np.isfinite(ax.lower) and np.isfinite(ax.upper)):
            raise InvalidInputError(f"grid bounds of {ax.joint!r} must be finite")
        if int(ax.count) < 1:
            raise InvalidInputError(f"grid count of {ax.joint!r} must be ≥ 1; got {ax.count}")
        cols.append(j.idx_v)
        values.append(np.linspace(ax.lower, ax.upper, int(ax.count)))
    mesh = np.meshgrid(*values, indexing="ij")
    out = np.tile(base, (mesh[0].size, 1))
    for c, m in zip(cols, mesh, strict=True):
        out[:, c] = m.ravel()
    return out


# -- the map ---------------------------------------------------------------------------------

@dataclass(frozen=True)
class WorkspaceMap:
    """Per-configuration results of :func:`stiffness_map` (N configurations, task dimension m).

    Arrays are NaN on ``singular`` rows (except ``angles``, ``q``, ``tip_position`` and
    ``condition_number``). Units: SI (m, rad, N, N·m); ``deflection_mm``/``rotation_mrad`` as named.
    """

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
    angles: np.ndarray            # (N, nv) joint coordinates
    q: np.ndarray                 # (N, nq) Pinocchio configurations
    tip_position: np.ndarray      # (N, 3) world
    wrench: np.ndarray            # (N, m) the load in the analysis frame
    K: np.ndarray                 # (N, m, m) Cartesian stiffness
    deflection: np.ndarray        # (N, m) δx = C F
    condition_number: np.ndarray  # (N,) of J
    singular: np.ndarray          # (N,) bool
    singular_jacobian: np.ndarray  # (N,) bool: J itself too ill-conditioned
    k_min: np.ndarray             # (N,) smallest translational stiffness
    k_min_direction: np.ndarray   # (N, t) its unit direction, t = 3 (2 on planar)
    k_max: np.ndarray             # (N,) largest translational stiffness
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
        ok = ~self.singular
        out: dict = {"samples": self.n, "singular": int(self.singular.sum()),
                     "singular_jacobian": int(self.singular_jacobian.sum()),
                     "not_positive_definite": int(np.sum(ok & (self.k_min <= 0)))}
        stats = {"k_min": self.k_min, "k_max": self.k_max, "deflection_mm": self.deflection_mm,
                 "condition_number": self.condition_number}
        if self.rotation_mrad is not None:
            stats["rotation_mrad"] = self.rotation_mrad
        for key, v in stats.items():
            vals = v[ok]
            out[key] = ({"min": float(vals.min()), "median": float(np.median(vals)),
                         "max": float(vals.max())} if vals.size else None)
        if ok.any():
            idx = np.flatnonzero(ok)
            soft = int(idx[np.argmin(self.k_min[ok])])
            big = int(idx[np.argmax(self.deflection_mm[ok])])
            out["worst_k_min"] = self._row(soft)
            out["worst_deflection"] = self._row(big)
        else:
            out["worst_k_min"] = out["worst_deflection"] = None
        return out

    def _row(self, i: int) -> dict:
        return {"sample": i, "angles": self.angles[i], "tip_position": self.tip_position[i],
                "k_min": float(self.k_min[i]), "k_min_direction": self.k_min_direction[i],
                "deflection_mm": float(self.deflection_mm[i]),
                "condition_number": float(self.condition_number[i])}

    def columns(self) -> tuple[list[str], np.ndarray]:
        """CSV columns (names and an (N, c) float array), one row per configuration."""
        arrays = {k: getattr(self, k) for k in _COLUMN_SOURCES}
        return map_columns(arrays, self.joint_names, self.space, self.frame, start=0)

    def csv_text(self) -> str:
        """The CSV file: a header row, then one row per configuration (``CSV_FORMAT``)."""
        return "".join(self._csv_parts())

    def write_csv(self, fh) -> None:
        """Write :meth:`csv_text` to the text file ``fh`` piece by piece (no giant string)."""
        for part in self._csv_parts():
            fh.write(part)

    def _csv_parts(self):
        names = map_columns({k: getattr(self, k)[:1] for k in _COLUMN_SOURCES},
                            self.joint_names, self.space, self.frame, 0)[0]
        yield ",".join(names) + "\n"
        if "csv" in self.extras:  # formatted by the workers, chunk by chunk
            yield from self.extras["csv"]
        else:
            yield format_csv_rows(self.columns()[1])


#: the fields the CSV columns are built from
_COLUMN_SOURCES = ("angles", "tip_position", "condition_number", "singular", "deflection",
                   "k_min", "k_min_direction", "k_max")


def tip_translation(deflection: np.ndarray, tip_position: np.ndarray, frame: str,
                    space: str) -> np.ndarray:
    """The tip point's translation from small twists ``δx = [δv; δθ]`` (..., m) in ``frame``.

    body and world_aligned twists are taken at the tip point: ``δp = δv``. A spatial twist's
    linear part is the motion of the body point at the world origin, so the tip point at ``p``
    moves by ``δp = δv + δθ × p`` (world axes). Translation/planar tasks are tip displacements.
    """
    t = 2 if space == "planar" else 3
    dp = deflection[..., :t]
    if space == "se3" and frame == "spatial":
        dp = dp + np.cross(deflection[..., 3:], tip_position)
    return dp
#: ten significant digits: far below any modelling error, and a fixed text for a fixed number
CSV_FORMAT = "%.10g"


def map_columns(a: dict, joint_names: list[str], space: str, frame: str,
                start: int = 0) -> tuple[list[str], np.ndarray]:
    """Column names and values of the CSV for rows ``start, start + 1, …`` of the arrays ``a``.

    Columns: ``sample``, the joint coordinates (rad, m), ``tip_x/y/z`` (m), ``condition_number``,
    ``singular`` (0/1), the tip point's translation per axis and its norm (mm), on se3 the
    rotation per axis and its norm (mrad), ``k_min`` (N/m), its unit direction ``k_min_dir_*``
    (axes of the analysis frame) and ``k_max`` (N/m).
    """
    n = a["angles"].shape[0]
    t = a["k_min_direction"].shape[1]
    axes = "xyz"[:t]
    dp = 1e3 * tip_translation(a["deflection"], a["tip_position"], frame, space)
    names = (["sample"] + list(joint_names) + ["tip_x", "tip_y", "tip_z", "condition_number",
                                               "singular"]
             + [f"deflection_{x}_mm" for x in axes] + ["deflection_mm"])
    parts = [np.arange(start, start + n)[:, None], a["angles"], a["tip_position"],
             a["condition_number"][:, None], a["singular"][:, None].astype(float),
             dp, np.linalg.norm(dp, axis=1)[:, None]]
    if space == "se3":
        dr = 1e3 * a["deflection"][:, 3:]
        names += ["rotation_x_mrad", "rotation_y_mrad", "rotation_z_mrad", "rotation_mrad"]
        parts += [dr, np.linalg.norm(dr, axis=1)[:, None]]
    names += ["k_min"] + [f"k_min_dir_{x}" for x in axes] + ["k_max"]
    parts += [a["k_min"][:, None], a["k_min_direction"], a["k_max"][:, None]]
    return names, np.hstack(parts)


def format_csv_rows(table: np.ndarray) -> str:
    """Rows of ``table`` as CSV text (``CSV_FORMAT``, ``nan`` for NaN), each ending in a newline.

    One ``%`` over the whole table: the same text as ``np.savetxt``, a quarter faster.
    """
    n, k = table.shape
    if n == 0:
        return ""
    return ((",".join([CSV_FORMAT] * k) + "\n") * n) % tuple(table.ravel().tolist())


def _tip_placements(robot: Robot, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Tip rotations (N, 3, 3) and positions (N, 3) in the world, one Pinocchio pass per row."""
    model, data, fid = robot.model, robot.data, robot.tip_id
    fk, frame = pin.forwardKinematics, pin.updateFramePlacement
    T = np.array([(fk(model, data, q), frame(model, data, fid).homogeneous)[1] for q in Q])
    return T[:, :3, :3], T[:, :3, 3]


def _configurations(robot: Robot, angles: np.ndarray) -> np.ndarray:
    """``q = integrate(neutral, angles)`` row by row (the identity without continuous joints)."""
    if robot.nq == robot.nv:
        return np.array(angles, dtype=float)
    neutral = pin.neutral(robot.model)
    return np.array([pin.integrate(robot.model, neutral, a) for a in angles])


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


def _evaluate_chunk(robot: Robot, job: _Job, angles: np.ndarray,
                    start: int = 0) -> dict[str, np.ndarray]:
    """Everything of :class:`WorkspaceMap` for one chunk of joint-angle rows (the rows
    ``start, …`` of the whole set), and its CSV rows when the job asks for them.

    The stiffness itself is :func:`stiffness_pin.batch.cartesian_stiffness_batch` with
    ``singular="mask"``: row by row the numbers of :func:`cartesian_stiffness`.
    """
    N = angles.shape[0]
    m = SPACE_DIM[job.space]
    Q = _configurations(robot, angles)
    R, p = _tip_placements(robot, Q)
    # the load in the analysis frame, at every configuration
    if job.space == "se3":
        F = change_wrench_frame_arrays(np.broadcast_to(job.wrench, (N, 6)), R, p,
                                       job.wrench_frame, job.frame)
    else:
        F = np.broadcast_to(job.wrench, (N, m)).copy()
    res = cartesian_stiffness_batch(robot, Q, job.k_theta, F, mapping=job.mapping,
                                    frame=job.frame, space=job.space,
                                    max_condition=job.max_condition, singular="mask")
    bad = res.singular.copy()
    K = res.K
    if m == robot.nv:
        # square J: the compliance C = K⁻¹ = J (K_θ − K_g)⁻¹ Jᵀ (32) straight from the joint
        # matrix, whose condition is that of K_θ − K_g, not the ~κ(J)² of K_C itself
        J = np.where(bad[:, None, None], np.eye(m), res.J)
        A = np.where(bad[:, None, None], np.eye(m), job.k_theta - res.k_g)
        X, bad_a = _screened_solve(A, np.swapaxes(J, 1, 2), job.max_condition)
        bad |= bad_a
        C = J @ X
    else:  # compliance form: the batch hands out C = J A⁻¹ Jᵀ itself
        C = res.compliance
    cond = _condition_numbers(res.J)
    bad_j = ~(cond <= job.max_condition)
    bad |= bad_j
    defl = np.einsum("nij,nj->ni", C, F)
    t = 2 if job.space == "planar" else 3
    B = np.where(bad[:, None, None], np.eye(t), K[:, :t, :t])
    w, V = np.linalg.eigh(0.5 * (B + np.swapaxes(B, 1, 2)))
    d = V[:, :, 0]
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


def _condition_numbers(J: np.ndarray) -> np.ndarray:
    """2-norm condition numbers ``σ_max / σ_min`` of a stack of (m, n) matrices, ``m ≤ n``.

    From the eigenvalues ``σ²`` of ``J Jᵀ`` (half the cost of an SVD), whose relative error is
    about ``ε κ²``; rows with ``κ > 1e3`` are recomputed by SVD, so the result agrees with
    ``σ_max / σ_min`` of the SVD to ~1e-10 everywhere (inf where singular).
    """
    lam = np.linalg.eigvalsh(J @ np.swapaxes(J, 1, 2))
    with np.errstate(divide="ignore", invalid="ignore"):
        c = np.sqrt(lam[:, -1] / lam[:, 0])
    redo = ~(c <= 1e3)
    if redo.any():
        sv = np.linalg.svd(J[redo], compute_uv=False)
        with np.errstate(divide="ignore", invalid="ignore"):
            c[redo] = np.where(sv[:, -1] > 0, sv[:, 0] / sv[:, -1], np.inf)
    return c


# worker-process state (set once per process by the pool initializer, inherited under fork)
_WORKER: dict = {}


def _init_worker(robot: Robot, job: _Job) -> None:
    _WORKER["robot"], _WORKER["job"] = robot, job


def _run_chunk(task: tuple[int, np.ndarray]) -> dict[str, np.ndarray]:
    start, angles = task
    return _evaluate_chunk(_WORKER["robot"], _WORKER["job"], angles, start)


def _pool_context():
    methods = multiprocessing.get_all_start_methods()
    # fork shares the loaded model without re-importing Pinocchio in each worker
    return multiprocessing.get_context("fork" if "fork" in methods else "spawn")


def stiffness_map(robot: Robot, angles, k_theta, wrench=None, *,
                  wrench_frame: Frame = "world_aligned", frame: Frame = "body",
                  space: Space | None = None, mapping: WorkspaceMapping = "cct",
                  max_condition: float = MAX_CONDITION, workers: int = 1,
                  chunk_size: int = CHUNK_SIZE,
                  progress: Callable[[int], None] | None = None,
                  csv: bool = False) -> WorkspaceMap:
    """The CCT stiffness (32) under ``wrench`` at each row of ``angles`` (N, nv).

    Parameters
    ----------
    angles:
        Joint coordinates, one row per configuration (see :func:`sample_angles`,
        :func:`grid_angles`); mapped to configurations with ``pin.integrate`` from neutral.
    k_theta:
        ``K_θ``: scalar, length-nv vector or (nv, nv) matrix (N·m/rad, N/m).
    wrench:
        The load ``[f; m]`` (se3, length 6) given in ``wrench_frame``; on the translation (3) and
        planar (2) spaces, the task force in world axes. ``None``: no load.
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
    """
    space = robot.default_space if space is None else space
    tf = task_frame(frame, space)
    check_option("wrench_frame", wrench_frame, FRAMES)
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
    if not max_condition > 1:
        raise InvalidInputError(f"max_condition must be > 1; got {max_condition!r}")
    job = _Job(tf, space, mapping, Kt, F, wrench_frame, float(max_condition), bool(csv),
               tuple(robot.joint_names))
    chunks = [(i, Q[i:i + chunk_size]) for i in range(0, Q.shape[0], chunk_size)]
    parts: list[dict[str, np.ndarray]] = []
    done = 0
    workers = min(int(workers), len(chunks), os.cpu_count() or 1) if len(chunks) > 1 else 1
    if workers == 1:
        for start, ch in chunks:
            parts.append(_evaluate_chunk(robot, job, ch, start))
            done += ch.shape[0]
            if progress:
                progress(done)
    else:
        with _pool_context().Pool(workers, initializer=_init_worker,
                                  initargs=(robot, job)) as pool:
            for part in pool.imap(_run_chunk, chunks):  # imap keeps the order of the chunks
                parts.append(part)
                done += part["q"].shape[0]
                if progress:
                    progress(done)
    csv_parts = [p.pop("csv") for p in parts] if csv else None
    cat = {k: np.concatenate([p[k] for p in parts]) for k in parts[0] if k != "angles"}
    return WorkspaceMap(robot=robot.name, tip=robot.tip, joint_names=robot.joint_names,
                        frame=tf, space=space, mapping=mapping, wrench_given=F,
                        wrench_frame=wrench_frame, k_theta=Kt, max_condition=float(max_condition),
                        angles=Q.copy(), extras={"csv": csv_parts} if csv else {}, **cat)


def parse_grid_axes(specs: Iterable[str]) -> list[GridAxis]:
    """``JOINT=LO:HI:COUNT`` strings to :class:`GridAxis` (bounds as written)."""
    axes = []
    for spec in specs:
        name, eq, rng = spec.partition("=")
        parts = rng.split(":")
        if not eq or not name or len(parts) != 3:
            raise InvalidInputError(f"grid axis must be JOINT=LO:HI:COUNT; got {spec!r}")
        try:
            lo, hi = float(parts[0]), float(parts[1])
            count = int(parts[2])
        except ValueError:
            raise InvalidInputError(
                f"grid axis must be JOINT=LO:HI:COUNT with numbers; got {spec!r}") from None
        axes.append(GridAxis(name, float(lo), float(hi), count))
    return axes

