"""The results of a workspace map: :class:`WorkspaceMap` (frozen, read-only arrays), the stream
:class:`MapStream` that :func:`~stiffness_pin.workspace.iter_stiffness_map` returns, and
:class:`MapSummary`, the summary built chunk by chunk.

The attributes follow docs/conventions.md ("Results"): ``theta`` (N, nv) and ``Q`` (N, nq),
``K``, ``wrench`` (in ``frame``), ``k_theta`` (the matrix), ``singular`` (N,), ``frame``,
``space``, ``mapping``, ``max_condition``; ``summary()`` is a dict. Lengths in mm and angles in
mrad come from :func:`stiffness_pin.textio.milli`.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass, field, fields

import numpy as np

from ..frames import tip_translation
from ..quantities import is_positive_definite, symmetric_part
from ..textio import format_csv_rows, milli
from .table import COLUMN_SOURCES, map_columns

__all__ = ["MapStream", "MapSummary", "WorkspaceMap"]

#: the per-row arrays of a map (the keys of each chunk part), in the order of the dataclass
ROW_ARRAYS = ("Q", "tip_position", "wrench", "K", "deflection", "condition_number", "singular",
              "singular_jacobian", "k_min", "k_min_direction", "k_max")


# -- the map ---------------------------------------------------------------------------------

@dataclass(frozen=True, eq=False, kw_only=True)
class MapSettings:
    """What a map was run with: the robot and tip, the frame, space and mapping (with ECT's ``c``
    and the symmetric term ``S`` of [G] Table II), the load as given and the frame it was given
    in, ``K_θ`` (the matrix), link weights, ``max_condition`` and the ``singular=`` option
    (``policy``)."""

    robot: str
    tip: str
    joint_names: tuple[str, ...]
    frame: str
    space: str
    mapping: str
    wrench_given: np.ndarray  # (m,) the load as given, in wrench_frame
    wrench_frame: str
    k_theta: np.ndarray       # (nv, nv)
    max_condition: float
    policy: str = "mask"
    gravity: bool = False
    c: np.ndarray | None = None
    S: np.ndarray | None = None


def _settings(source) -> dict:
    return {f.name: getattr(source, f.name) for f in fields(MapSettings)}


@dataclass(frozen=True, eq=False, kw_only=True)
class WorkspaceMap(MapSettings):
    """Per-configuration results of :func:`stiffness_map` (N configurations, task dimension m);
    frozen, its arrays read-only.

    Arrays are NaN on ``singular`` rows with ``policy="mask"`` (except ``theta``, ``Q``,
    ``tip_position``, ``wrench`` and ``condition_number``). Units: SI (m, rad, N, N·m);
    ``deflection_mm``/``rotation_mrad`` as named.
    """

    theta: np.ndarray             # (N, nv) joint coordinates
    Q: np.ndarray                 # (N, nq) Pinocchio configurations
    tip_position: np.ndarray      # (N, 3) world
    wrench: np.ndarray            # (N, m) the load in the analysis frame
    K: np.ndarray                 # (N, m, m) Cartesian stiffness
    deflection: np.ndarray        # (N, m) δx = C F
    condition_number: np.ndarray  # (N,) 2-norm, of J
    singular: np.ndarray          # (N,) bool
    singular_jacobian: np.ndarray  # (N,) bool: cond₂(J) > max_condition
    k_min: np.ndarray             # (N,) smallest force-only translational stiffness, (C_tt)⁻¹
    k_min_direction: np.ndarray   # (N, t) its unit direction, t = 3 (2 on planar)
    k_max: np.ndarray             # (N,) largest force-only translational stiffness
    #: the CSV rows as the workers formatted them, chunk by chunk (``csv=True``)
    csv_rows: tuple[str, ...] | None = field(default=None, repr=False)

    def __post_init__(self):
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, np.ndarray):
                value.setflags(write=False)

    @property
    def n(self) -> int:
        """The number of configurations N."""
        return self.theta.shape[0]

    @property
    def translation_deflection(self) -> np.ndarray:
        """The tip point's translation (m) under the load: 3 components (2 on planar), in the
        axes of ``frame`` (world axes for spatial; see
        :func:`~stiffness_pin.frames.tip_translation`)."""
        return tip_translation(self.deflection, self.tip_position, self.frame, self.space)

    @property
    def deflection_mm(self) -> np.ndarray:
        """``‖δp‖`` in mm."""
        return milli(np.linalg.norm(self.translation_deflection, axis=1))

    @property
    def rotation_mrad(self) -> np.ndarray | None:
        """``‖δθ‖`` in mrad (se3 only, else ``None``)."""
        if self.space != "se3":
            return None
        return milli(np.linalg.norm(self.deflection[:, 3:], axis=1))

    def summary(self) -> dict:
        """Min, median, max of the main quantities over the regular, stable samples (not singular,
        ``K`` positive definite), and the worst ones
        (plain numbers and lists: what ``map --format json`` prints under ``summary``)."""
        scalars = _row_scalars(self.singular, self.singular_jacobian, self.k_min, self.k_max,
                               self.deflection, self.tip_position, self.condition_number,
                               self.frame, self.space, self.K)
        return _summary(scalars, self._row)

    def _row(self, i: int) -> dict:
        return _row_details(i, self.theta[i], self.tip_position[i], self.k_min[i],
                            self.k_min_direction[i], self.deflection_mm[i],
                            self.condition_number[i])

    def columns(self) -> tuple[list[str], np.ndarray]:
        """CSV columns (names and an (N, c) float array), one row per configuration."""
        arrays = {k: getattr(self, k) for k in COLUMN_SOURCES}
        return map_columns(arrays, list(self.joint_names), self.frame, self.space, start=0)

    def csv_text(self) -> str:
        """The CSV file: a header row, then one row per configuration
        (:data:`stiffness_pin.textio.CSV_FORMAT`)."""
        return "".join(self._csv_parts())

    def write_csv(self, fh) -> None:
        """Write :meth:`csv_text` to the text file ``fh`` piece by piece (no giant string)."""
        for part in self._csv_parts():
            fh.write(part)

    def _csv_parts(self):
        names = map_columns({k: getattr(self, k)[:1] for k in COLUMN_SOURCES},
                            list(self.joint_names), self.frame, self.space, 0)[0]
        yield ",".join(names) + "\n"
        if self.csv_rows is not None:  # formatted by the workers, chunk by chunk
            yield from self.csv_rows
        else:
            yield format_csv_rows(self.columns()[1])


@dataclass(frozen=True, eq=False, kw_only=True)
class MapStream(MapSettings):
    """A map being computed (:func:`iter_stiffness_map`): the run's settings and, on iteration,
    each chunk's arrays in chunk order (once): a dict with the per-row fields of
    :class:`WorkspaceMap` (``Q``, ``tip_position``, ``wrench``, ``K``, …; not ``theta``, which
    the stream holds) and ``"csv"`` (the chunk's CSV rows) with ``csv=True``."""

    theta: np.ndarray = field(repr=False)  # (N, nv) all the joint coordinates
    csv: bool = False
    parts: Iterator[dict] = field(repr=False)

    def __iter__(self) -> Iterator[dict]:
        return self.parts

    def csv_header(self, part: dict) -> str:
        """The CSV's header row (as :meth:`WorkspaceMap.csv_text`), from any chunk ``part``."""
        one = {k: part[k][:1] for k in COLUMN_SOURCES if k != "theta"}
        one["theta"] = self.theta[:1]
        return ",".join(map_columns(one, list(self.joint_names), self.frame, self.space,
                                    0)[0]) + "\n"

    def collect(self) -> WorkspaceMap:
        """Every chunk joined: the :class:`WorkspaceMap` of :func:`stiffness_map`."""
        parts = list(self.parts)
        csv_rows = tuple(p.pop("csv") for p in parts) if self.csv else None
        joined = {k: np.concatenate([p[k] for p in parts]) for k in ROW_ARRAYS}
        return WorkspaceMap(**_settings(self), theta=self.theta.copy(), csv_rows=csv_rows,
                            **joined)


def _row_scalars(singular, singular_jacobian, k_min, k_max, deflection, tip_position,
                 condition_number, frame: str, space: str, K) -> dict[str, np.ndarray]:
    """The per-row scalars the summary is built from (of a whole map or of one chunk)."""
    d_mm = milli(np.linalg.norm(tip_translation(deflection, tip_position, frame, space), axis=1))
    scalars = {"singular": singular, "singular_jacobian": singular_jacobian, "k_min": k_min,
               "k_max": k_max, "deflection_mm": d_mm, "condition_number": condition_number,
               "not_positive_definite": _not_positive_definite(K)}
    if space == "se3":
        scalars["rotation_mrad"] = milli(np.linalg.norm(deflection[:, 3:], axis=1))
    return scalars


def _not_positive_definite(K) -> np.ndarray:
    """``(N,)`` bool: rows whose ``K`` has a symmetric part that is not positive definite
    (:func:`~stiffness_pin.quantities.is_positive_definite`): an unstable (buckled) tangent
    stiffness. NaN rows (masked singular ones) are not counted."""
    K = np.asarray(K, dtype=float)
    finite = np.isfinite(K).all(axis=(1, 2))
    S = symmetric_part(K)
    return np.array([bool(f) and not is_positive_definite(S[i]) for i, f in enumerate(finite)],
                    dtype=bool)


def _row_details(i: int, theta, tip_position, k_min, k_min_direction, deflection_mm,
                 condition_number) -> dict:
    """The summary's description of row ``i`` (copies: a view would keep its chunk alive)."""
    return {"sample": int(i), "theta": np.array(theta), "tip_position": np.array(tip_position),
            "k_min": float(k_min), "k_min_direction": np.array(k_min_direction),
            "deflection_mm": float(deflection_mm), "condition_number": float(condition_number)}


class MapSummary:
    """:meth:`WorkspaceMap.summary` built chunk by chunk (:meth:`add` each part of a
    :class:`MapStream` in order), keeping only the per-row scalars it needs (about 43 bytes a
    row) and the details of each chunk's softest and most deflected rows. An accumulator, not a
    result: :meth:`summary` returns the (plain) dict."""

    def __init__(self, stream: MapStream):
        self._stream = stream
        self._scalars: dict[str, np.ndarray] = {}  # (N,) each, filled chunk by chunk
        self._rows: dict[int, dict] = {}
        self._start = 0

    def add(self, part: dict) -> None:
        """Count the chunk ``part`` (the next one of the stream)."""
        st = self._stream
        scalars = _row_scalars(part["singular"], part["singular_jacobian"], part["k_min"],
                               part["k_max"], part["deflection"], part["tip_position"],
                               part["condition_number"], st.frame, st.space, part["K"])
        sing, k_min, d_mm = scalars["singular"], scalars["k_min"], scalars["deflection_mm"]
        n, end = st.theta.shape[0], self._start + sing.shape[0]
        for key, v in scalars.items():  # preallocated: no joining (and doubling) at the end
            if key not in self._scalars:
                self._scalars[key] = np.empty(n, dtype=np.asarray(v).dtype)
            self._scalars[key][self._start:end] = v
        ok = ~sing & ~scalars["not_positive_definite"]
        if ok.any():  # the summary's worst rows are the first of their chunk: keep those
            idx = np.flatnonzero(ok)
            for i in (int(idx[np.argmin(k_min[ok])]), int(idx[np.argmax(d_mm[ok])])):
                g = self._start + i
                self._rows[g] = _row_details(g, st.theta[g], part["tip_position"][i], k_min[i],
                                             part["k_min_direction"][i], d_mm[i],
                                             part["condition_number"][i])
        self._start = end

    def summary(self) -> dict:
        """The summary of the rows added so far (of :meth:`WorkspaceMap.summary`)."""
        scalars = {k: v[:self._start] for k, v in self._scalars.items()}
        return _summary(scalars, self._rows.__getitem__)


def _summary(scalars: dict[str, np.ndarray], row: Callable[[int], dict]) -> dict:
    """:meth:`WorkspaceMap.summary` from the per-row scalars of :func:`_row_scalars`;
    ``row(i)`` gives the details of row ``i`` (the softest and the most deflected).

    ``not_positive_definite`` counts the regular rows whose Cartesian stiffness ``K`` (its
    symmetric part) is not positive definite: an unstable, buckled equilibrium, where the load
    softens the arm until a displacement meets no restoring stiffness (a ``k_min ≤ 0`` among
    them). These rows are left out of the statistics and of the worst samples, as the singular
    ones are: the statistics describe the stable samples.
    """
    singular, k_min = scalars["singular"], scalars["k_min"]
    unstable = ~singular & scalars["not_positive_definite"]
    ok = ~singular & ~unstable
    out: dict = {"samples": int(singular.shape[0]), "singular": int(singular.sum()),
                 "singular_jacobian": int(scalars["singular_jacobian"].sum()),
                 "not_positive_definite": int(unstable.sum())}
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
