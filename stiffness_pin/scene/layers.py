"""The layers of a 3-D stiffness scene at one configuration, in world coordinates.

Pinocchio does all the kinematics; the layers are plain arrays that a GLB file
(:mod:`.glb`) or the browser view draw:

- the **link placements** (URDF links = the models' ``BODY`` frames, ``oMf``) and the **tip
  frame**;
- the **force-only compliance ellipsoid** at the tool point: the eigen-decomposition of the
  symmetric part of ``C_tt``, the translational block of the Cartesian compliance ``C = K⁻¹``
  turned to world axes (``C_tt,world = R C_tt,body Rᵀ`` with ``R`` the tip rotation: the body
  and world_aligned frames share the tip point). ``δp = C_tt f`` is the deflection under a pure
  force ``f``; the semi-axes are ``scale · √λ_i``: with ``scale = 1`` the deflection that stores
  the unit elastic energy ``½ δᵀ K δ = ½ J`` (the square root keeps disparate stiffnesses
  readable). The stiffnesses ``1/λ_i`` are the force-only principal stiffnesses
  (:attr:`~stiffness_pin.quantities.StiffnessQuantities.principal_stiffnesses` of an unloaded
  arm);
- the **eigenscrews** of the 6×6 ``K`` (:func:`stiffness_pin.screws.eigenscrews`) with their
  axes carried from the tip frame to the world: point ``p + R r``, direction ``R ω``;
- the **wrench** at the tool point in world axes
  (:func:`stiffness_pin.frames.change_wrench_frame_arrays` to ``world_aligned``);
- the **deformed arm**: the deflection ``d`` of :func:`stiffness_pin.static_equilibrium` (joint
  and spring coordinates of the augmented model, ``q_def = q ⊕ d``, [G] (136)) drawn as
  ``q ⊕ (s d)`` with the stated magnification ``s``, placed by forward kinematics of the
  augmented model (:func:`stiffness_pin.equilibrium.flexible_arm`, cached per robot).

``K`` is the analysis's own: :func:`stiffness_pin.cartesian_stiffness` (CCT [G] (32), rigid
links) or :func:`stiffness_pin.flexible.vjm_stiffness` (flexible ``links`` or ``passive``
joints, [G] (145)/(142)/(147)) in the body frame of the robot's default space, as
``stiffness-pin analyze`` prints it.
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..equilibrium import static_equilibrium
from ..errors import InvalidInputError
from ..frames import change_wrench_frame_arrays, check_wrench_frame
from ..mappings import cartesian_stiffness
from ..options import MAX_CONDITION, SPACE_DIM, SPACE_ROWS, WRENCH_FRAME, Frame
from ..quantities import principal_axes, translational_rows
from ..robot import Robot
from ..screws import eigenscrews
from ..validation import (
    as_stiffness_matrix,
    as_vector,
    check_bool,
    check_max_condition,
    real_scalar,
)

__all__ = ["Ellipsoid", "MapCloud", "ScrewAxis", "StiffnessScene", "WrenchArrow", "map_cloud",
           "reach", "stiffness_scene"]

#: the default largest semi-axis of the ellipsoid, as a fraction of the robot's reach
ELLIPSOID_FRACTION = 0.15
#: the default largest drawn tip displacement of the deformed arm, as a fraction of the reach
DEFLECTION_FRACTION = 0.10


@dataclass(frozen=True)
class Ellipsoid:
    """The force-only compliance ellipsoid at the tool point (world axes).

    ``axes`` columns are the unit principal directions of the symmetric part of ``C_tt``,
    ``compliances`` its eigenvalues ``λ_i`` (m/N) in ascending order of stiffness (descending
    compliance), ``semi_axes = scale · √compliances`` (m) as drawn. On a planar space the axis
    normal to the plane has compliance 0 (the planar model does not deflect out of its plane).
    """

    center: np.ndarray
    axes: np.ndarray
    compliances: np.ndarray
    scale: float
    semi_axes: np.ndarray

    @property
    def rotation(self) -> np.ndarray:
        """``axes`` as a proper rotation (det +1): the third column flipped when the axes are
        left-handed, which the ellipsoid, symmetric about its principal planes, does not see."""
        R = np.array(self.axes, dtype=float)
        if np.linalg.det(R) < 0:
            R[:, 2] = -R[:, 2]
        return R

    @property
    def stiffnesses(self) -> np.ndarray:
        """``1/λ_i`` (N/m), ascending (``inf`` on a rigid axis)."""
        with np.errstate(divide="ignore"):
            return 1.0 / self.compliances


@dataclass(frozen=True)
class ScrewAxis:
    """One eigenscrew of ``K`` (:func:`stiffness_pin.screws.eigenscrews`) in world coordinates:
    ``point`` (m) on the axis nearest the tip point, unit ``direction``, ``pitch`` (m/rad; ``inf``
    for a pure translation), ``stiffness`` its eigenvalue ``λ`` (N/rad) and ``kind``
    (``"translational"`` for an infinite pitch, else ``"rotational"``)."""

    point: np.ndarray
    direction: np.ndarray
    pitch: float
    stiffness: float
    kind: str


@dataclass(frozen=True)
class WrenchArrow:
    """The tip wrench at the tool point in world axes: ``force`` (N) and ``moment`` (N·m)."""

    point: np.ndarray
    force: np.ndarray
    moment: np.ndarray


@dataclass(frozen=True)
class StiffnessScene:
    """Everything a 3-D view draws at one configuration (see the module).

    ``link_placements`` and ``deformed_placements`` map URDF link names to (4, 4) world
    placements (the deformed ones of the loaded arm, its deflection magnified by
    ``magnification``; ``None`` without a load). ``numbers`` holds the panel's plain values:
    ``principal_stiffnesses`` (N/m; ``None`` where there are none, a singular pose),
    ``condition_number`` (of ``jacobian``: ``J``, or
    ``J_aug`` of the virtual-joint model, robot joints and springs), ``deflection`` (the tip
    displacement of the equilibrium in ``deflection_frame``, m and rad), ``tip_translation``
    (m, world), ``equation``, ``space``, ``frame``, ``ellipsoid_scale``, ``magnification``,
    ``reach`` and ``note``.
    """

    robot: Robot
    q: np.ndarray
    link_placements: dict[str, np.ndarray]
    tip_placement: np.ndarray
    ellipsoid: Ellipsoid | None
    eigenscrews: tuple[ScrewAxis, ...]
    wrench: WrenchArrow | None
    deformed_placements: dict[str, np.ndarray] | None
    magnification: float
    numbers: dict


@dataclass(frozen=True)
class MapCloud:
    """A workspace map's tip points (m, world, (N, 3)) and the value that colours them
    (``values``, (N,), NaN where a sample has none), named ``quantity`` with its ``unit``."""

    points: np.ndarray
    values: np.ndarray
    quantity: str = "k_min"
    unit: str = "N/m"


# -- the robot's geometry -----------------------------------------------------------------------

_LINKS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _body_frames(model: pin.Model) -> dict[str, int]:
    """URDF link name → frame id (the ``BODY`` frames; the first of a repeated name)."""
    out: dict[str, int] = {}
    for fid, f in enumerate(model.frames):
        if f.type == pin.FrameType.BODY and f.name not in out:
            out[f.name] = fid
    return out


def _robot_geometry(robot: Robot) -> tuple[dict[str, int], float]:
    """The robot's link frames and its reach (cached per robot)."""
    hit = _LINKS.get(robot)
    if hit is None:
        model = robot.model
        length, j = np.linalg.norm(model.frames[robot.tip_id].placement.translation), \
            model.frames[robot.tip_id].parentJoint
        while j > 0:
            length += np.linalg.norm(model.jointPlacements[j].translation)
            j = model.parents[j]
        hit = _LINKS[robot] = (_body_frames(model), float(length))
    return hit


def reach(robot: Robot) -> float:
    """The chain's length (m): the sum of the distances between successive joint origins from
    the root to the tip frame, an upper bound of the distance the tip can reach from the base;
    the size the scene's default scales refer to (1 m for a chain of zero length)."""
    if not isinstance(robot, Robot):
        raise InvalidInputError(f"robot must be a Robot; got {type(robot).__name__}")
    length = _robot_geometry(robot)[1]
    return length if length > 0 else 1.0


def _placements(model: pin.Model, data, q: np.ndarray, frames: dict[str, int]) -> dict:
    pin.framesForwardKinematics(model, data, q)
    return {name: data.oMf[fid].homogeneous.copy() for name, fid in frames.items()}


# -- validation ---------------------------------------------------------------------------------

def _positive_or_none(name: str, value) -> float | None:
    if value is None:
        return None
    out = real_scalar(name, value)
    if not out > 0:
        raise InvalidInputError(f"{name} must be a positive number or None; got {value!r}")
    return out


# -- the layers ---------------------------------------------------------------------------------

def _in_world(C: np.ndarray, R: np.ndarray, space: str) -> np.ndarray | None:
    """``C_tt`` (3, 3) in world axes from the compliance in the result's frame (body on se3,
    world axes otherwise; a planar block padded with the rigid out-of-plane rows)."""
    t = translational_rows(space)
    Ctt = np.asarray(C)[:t, :t]
    if not np.isfinite(Ctt).all():
        return None
    if space == "se3":
        return R @ Ctt @ R.T
    if t == 3:
        return Ctt
    rows = SPACE_ROWS[space]
    axes = list(range(2)) if isinstance(rows, slice) else rows
    out = np.zeros((3, 3))
    out[np.ix_(axes, axes)] = Ctt
    return out


def _ellipsoid(C_world: np.ndarray | None, p: np.ndarray, scale: float | None,
               length: float) -> Ellipsoid | None:
    if C_world is None:
        return None
    lam, V = principal_axes(C_world)  # ascending compliance
    if not np.isfinite(lam).all() or lam[-1] <= 0 or lam[0] < -1e-9 * lam[-1]:
        return None  # no compliance ellipsoid: not positive semi-definite
    lam, V = np.clip(lam[::-1], 0.0, None), V[:, ::-1]  # ascending stiffness
    if scale is None:
        scale = ELLIPSOID_FRACTION * length / np.sqrt(lam[0])
    return Ellipsoid(center=p.copy(), axes=V, compliances=lam, scale=float(scale),
                     semi_axes=scale * np.sqrt(lam))


def _screws(K, space: str, R: np.ndarray, p: np.ndarray) -> tuple[tuple[ScrewAxis, ...], str]:
    if space != "se3" or K is None or not np.isfinite(K).all():
        return (), ""
    try:
        es = eigenscrews(K)
    except InvalidInputError as exc:
        return (), f"no eigenscrews: {exc}"
    out = []
    for i in range(6):
        pitch = float(es.pitch[i])
        out.append(ScrewAxis(point=p + R @ es.point[i], direction=R @ es.direction[i],
                             pitch=pitch, stiffness=float(es.stiffness[i]),
                             kind="rotational" if np.isfinite(pitch) else "translational"))
    return tuple(out), es.note


def _wrench_arrow(F: np.ndarray, wrench_frame: str, space: str, R: np.ndarray,
                  p: np.ndarray) -> WrenchArrow:
    if space == "se3":
        w = change_wrench_frame_arrays(F, R, p, wrench_frame, "world_aligned")
        return WrenchArrow(point=p.copy(), force=w[:3], moment=w[3:])
    force = np.zeros(3)
    rows = SPACE_ROWS[space]
    force[list(range(len(F))) if isinstance(rows, slice) else rows] = F
    return WrenchArrow(point=p.copy(), force=force, moment=np.zeros(3))


def _equation(result, vjm: bool, gravity: bool) -> str:
    if vjm:
        return f"[G] {result.equation} VJM (virtual joints)"
    return "[G] (32) CCT with ∂g/∂q, [G] (147)" if gravity else "[G] (32) CCT"


def _stiffness(robot, q, Kt, F, wrench_frame, links, passive, gravity, max_condition):
    vjm = bool(links) or bool(passive)
    if vjm:
        from ..flexible.vjm import vjm_stiffness

        res = vjm_stiffness(robot, q, Kt, F, wrench_frame=wrench_frame, links=links,
                            passive=passive, gravity=gravity, max_condition=max_condition,
                            singular="mask")
    else:
        res = cartesian_stiffness(robot, q, Kt, F, wrench_frame=wrench_frame, gravity=gravity,
                                  max_condition=max_condition, singular="mask")
    try:
        C = res.compliance
    except InvalidInputError:  # passive joints leave the tip free: no compliance
        C = None
    return res, C, _equation(res, vjm, gravity)


def _deformed(robot, q, Kt, F, wrench_frame, links, passive, gravity, max_condition,
              magnification, length, frames):
    eq = static_equilibrium(robot, q, Kt, F, wrench_frame=wrench_frame, links=links,
                            passive=passive, gravity=gravity, max_condition=max_condition)
    arm = eq.arm
    model = arm.augmented.model
    qa0 = arm.augmented_configuration(q)
    d = pin.difference(model, qa0, eq.q_augmented)
    moved = float(np.linalg.norm(eq.tip_translation))
    if magnification is None:
        target = DEFLECTION_FRACTION * length
        magnification = target / moved if 0 < moved < target else 1.0
    qm = pin.integrate(model, qa0, magnification * d)
    aug_frames = _body_frames(model)
    names = {n: aug_frames[n] for n in frames if n in aug_frames}
    return eq, _placements(model, arm.augmented.data, qm, names), float(magnification)


def _check(robot, q, k_theta, wrench, wrench_frame, gravity, magnification, ellipsoid_scale,
           max_condition):
    if not isinstance(robot, Robot):
        raise InvalidInputError(f"robot must be a Robot; got {type(robot).__name__}")
    space = robot.default_space
    check_wrench_frame(wrench_frame, space)
    q = robot.check_configuration(q, "q")
    Kt = as_stiffness_matrix("k_theta", k_theta, robot.nv)
    F = None if wrench is None else as_vector("wrench", wrench, SPACE_DIM[space])
    return (space, q, Kt, F, check_bool("gravity", gravity),
            _positive_or_none("magnification", magnification),
            _positive_or_none("ellipsoid_scale", ellipsoid_scale),
            check_max_condition(max_condition))


def stiffness_scene(robot: Robot, q, k_theta, wrench=None, *,
                    wrench_frame: Frame = WRENCH_FRAME, links=None, passive=(),
                    gravity: bool = False, magnification: float | None = None,
                    ellipsoid_scale: float | None = None,
                    max_condition: float = MAX_CONDITION) -> StiffnessScene:
    """The layers of the stiffness scene of ``robot`` at ``q`` (see the module).

    Parameters
    ----------
    robot, q, k_theta, wrench
        The robot, its (unloaded) configuration (nq), the joint stiffness ``K_θ`` (scalar, nv
        or (nv, nv)) and the tip wrench (``[f; m]`` on se3, the task force otherwise; ``None``
        or zero: no load) in ``wrench_frame``, in the robot's default space.
    wrench_frame
        The frame of ``wrench`` (default ``"world_aligned"``); how the load moves with the arm in
        the equilibrium (docs/conventions.md).
    links, passive, gravity
        Flexible links, passive joints and the link weights, as for
        :func:`stiffness_pin.flexible.vjm_stiffness` and :func:`stiffness_pin.static_equilibrium`.
    magnification
        The factor ``s`` of the drawn deflection ``q ⊕ (s d)``; ``None``: such that the drawn
        tip displacement is 10 % of :func:`reach` (1 when the real one is larger).
    ellipsoid_scale
        ``scale`` of the semi-axes ``scale · √λ_i`` (m per √(m/N)); ``None``: the largest
        semi-axis is 15 % of :func:`reach`. Pass the scale of a first scene to compare scenes.
    max_condition
        The condition limit; a pose beyond it has no ellipsoid and no eigenscrews (``numbers``
        says so) instead of raising.

    Returns
    -------
    StiffnessScene

    Raises
    ------
    InvalidInputError
        A bad input, named.
    ConvergenceError, UnstableEquilibriumError
        The loaded equilibrium of the deformed arm could not be found or is not stable.
    """
    space, q, Kt, F, gravity, magnification, ellipsoid_scale, max_condition = _check(
        robot, q, k_theta, wrench, wrench_frame, gravity, magnification, ellipsoid_scale,
        max_condition)
    loaded = F is not None and bool(F.any())
    frames, _ = _robot_geometry(robot)
    length = reach(robot)
    placements = _placements(robot.model, robot.data, q, frames)
    M = robot.data.oMf[robot.tip_id]
    R, p = M.rotation.copy(), M.translation.copy()
    tip = M.homogeneous.copy()
    res, C, equation = _stiffness(robot, q, Kt, F if loaded else None, wrench_frame, links,
                                  passive, gravity, max_condition)
    ellipsoid = _ellipsoid(None if C is None else _in_world(C, R, space), p, ellipsoid_scale,
                           length)
    screws, screw_note = _screws(res.K, space, R, p)
    deformed, mag, deflection, moved = None, 1.0, None, None
    if loaded or gravity:
        eq, deformed, mag = _deformed(robot, q, Kt, F if loaded else None, wrench_frame, links,
                                      passive, gravity, max_condition, magnification, length,
                                      frames)
        deflection, moved = eq.tip_displacement.tolist(), eq.tip_translation.tolist()
    elif magnification is not None:
        mag = magnification
    notes = [n for n in (res.note, screw_note, "" if ellipsoid is not None else
                         "no compliance ellipsoid at this pose (singular or beyond "
                         f"max_condition {max_condition:g})") if n]
    try:
        principal = [float(x) for x in res.principal_stiffnesses]
    except Exception:  # no finite force-only stiffness here: the panel says so (note)
        principal = None
    if principal is not None and not np.isfinite(principal).all():
        principal = None  # masked at a singular pose (NaN): none here, the note says why
    numbers = {
        "principal_stiffnesses": principal, "condition_number": float(res.condition_number),
        # the virtual-joint model's J spans the robot's joints and the springs' coordinates
        "jacobian": "J" if equation.startswith("[G] (32)") else "J_aug",
        "deflection": deflection, "deflection_frame": res.frame, "tip_translation": moved,
        "equation": equation, "space": space, "frame": res.frame,
        "ellipsoid_scale": None if ellipsoid is None else ellipsoid.scale,
        "magnification": mag, "reach": length, "note": "; ".join(notes)}
    return StiffnessScene(
        robot=robot, q=q, link_placements=placements, tip_placement=tip, ellipsoid=ellipsoid,
        eigenscrews=screws,
        wrench=_wrench_arrow(F, wrench_frame, space, R, p) if loaded else None,
        deformed_placements=deformed, magnification=mag, numbers=numbers)


def map_cloud(points, values, *, quantity: str = "k_min", unit: str = "N/m") -> MapCloud:
    """A :class:`MapCloud` from tip points (N, 3) (m, world) and their values (N,) (NaN where a
    sample has none); :class:`InvalidInputError` for other shapes or non-finite points."""
    P = np.asarray(points, dtype=float)
    V = np.asarray(values, dtype=float)
    if P.ndim != 2 or P.shape[1] != 3:
        raise InvalidInputError(f"points must be an (N, 3) array; got shape {P.shape}")
    if not np.isfinite(P).all():
        raise InvalidInputError("points must contain only finite numbers (found NaN or inf)")
    if V.shape != (P.shape[0],):
        raise InvalidInputError(
            f"values must be a vector of length {P.shape[0]} (one per point); got shape "
            f"{V.shape}")
    return MapCloud(points=P.copy(), values=V.copy(), quantity=str(quantity), unit=str(unit))
