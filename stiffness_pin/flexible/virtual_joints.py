"""The augmented Pinocchio model of an arm with flexible links and passive joints (Appendix F).

**Model.** A flexible link is a 6-D virtual spring at the link's *distal end*: the origin of the
next joint along the chain (or the tip frame for the last link), placed *before* that joint's
motion, with the axes of that joint's origin frame. Its six coordinates are three prismatic
joints along x, y, z followed by three revolute joints about x, y, z (Pinocchio ``PX, PY, PZ,
RX, RY, RZ``, named ``<link>_PX`` …); at zero they are the identity, and their Jacobian columns
in the spring's frame are the unit twists, so the spring's generalized forces are the wrench
``[f; m]`` transmitted through it, in its axes. The virtual joints are inserted into the model
built from the URDF, so ``J``, ``∂J/∂q`` (kinematic Hessians) and gravity come from Pinocchio
for actuated, virtual and passive coordinates alike. The link's mass stays on its proximal,
rigid side (the URDF inertia of the body moved by the link's joint).

A link is a URDF link on the chain from the root to the tip; the links rigidly attached to the
same joint are one body (name one of them). Its segment (axis and length ``ℓ`` of a
:class:`~stiffness_pin.flexible.beams.Beam`) runs from the origin of the link's joint to the
distal joint origin, read from the URDF at zero configuration.

Coordinates of the augmented model: *actuated* (the robot's joints, stiffness ``K_θ``),
*virtual* (6 per flexible link, stiffness ``K_link``) and *passive* (joints named in ``passive``:
no stiffness).
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from ..errors import InvalidInputError
from ..robot import Robot
from ..validation import as_float_array, check_finite
from .beams import MIN_LENGTH, Beam

#: the virtual coordinates of a flexible link, in order
VIRTUAL_AXES = ("PX", "PY", "PZ", "RX", "RY", "RZ")
_VIRTUAL_MODELS = (pin.JointModelPX, pin.JointModelPY, pin.JointModelPZ, pin.JointModelRX,
                   pin.JointModelRY, pin.JointModelRZ)


@dataclass(frozen=True)
class FlexibleLink:
    """One flexible link: its URDF ``name``, the ``joint`` that moves it, the ``distal`` joint
    (or tip frame), the ``segment`` (m, in the joint's frame), the 6×6 ``stiffness`` in the
    spring's axes and the velocity indices ``coordinates`` of its springs in the augmented
    model."""

    name: str
    joint: str
    distal: str
    segment: np.ndarray
    stiffness: np.ndarray
    coordinates: np.ndarray

    @property
    def length(self) -> float:
        return float(np.linalg.norm(self.segment))


@dataclass(frozen=True)
class FlexibleArm:
    """The augmented model of ``robot``: ``augmented`` (a :class:`Robot`), the ``links``, the
    ``passive`` joint names and the index maps (augmented velocity indices of the robot's
    coordinates ``actuated_v``, in the robot's order; configuration indices ``original_q``)."""

    robot: Robot
    augmented: Robot
    links: tuple[FlexibleLink, ...]
    passive: tuple[str, ...]
    original_v: np.ndarray
    original_q: np.ndarray
    passive_v: np.ndarray
    elastic_v: np.ndarray

    #: per-arm caches (the coordinate names, the last joint stiffness's matrices)
    _cache: dict = field(default_factory=dict, compare=False, repr=False)

    @property
    def coordinate_names(self) -> list[str]:
        """The augmented velocity coordinates' names (joints and ``<link>_PX`` …)."""
        if "names" not in self._cache:
            self._cache["names"] = self.augmented.joint_names
        return list(self._cache["names"])

    def augmented_configuration(self, q, link_deflections=None) -> np.ndarray:
        """``q_aug`` with the robot's ``q`` and the springs at ``link_deflections`` (zero)."""
        qa = np.zeros(self.augmented.nq)
        qa[self.original_q] = q
        if link_deflections is not None:
            for link in self.links:
                qa[link.coordinates] = link_deflections[link.name]  # PX..RZ: nq = nv = 1
        return qa

    def robot_configuration(self, qa: np.ndarray) -> np.ndarray:
        return np.asarray(qa)[self.original_q].copy()

    def link_deflections(self, qa: np.ndarray) -> dict[str, np.ndarray]:
        """The six spring coordinates of each link (m, rad), ``[PX, PY, PZ, RX, RY, RZ]``."""
        return {lk.name: np.asarray(qa)[lk.coordinates].copy() for lk in self.links}

    def stiffness(self, k_theta: np.ndarray) -> np.ndarray:
        """The block-diagonal stiffness of the augmented coordinates: ``K_θ`` on the robot's
        joints (rows and columns of the passive ones zeroed), ``K_link`` on each link's springs."""
        return self.elastic(k_theta)[0].copy()

    def elastic(self, k_theta: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, float,
                                                    float]:
        """``(K, d, D K D, ‖D K D‖₁, ‖(D K D)⁻¹‖₁)`` with ``D = diag(d)``, ``d = 1/√|K_ii|`` on
        the elastic coordinates (1 elsewhere): the scaling under which nearly rigid links keep
        the joint matrix well conditioned, and the norms of the Neumann screening
        (:func:`~stiffness_pin.screening.certified_perturbation`). Cached for the last K_θ;
        the matrices are read-only."""
        key = np.asarray(k_theta, dtype=float).tobytes()
        hit = self._cache.get("elastic")
        if hit is not None and hit[0] == key:
            return hit[1]
        n = self.augmented.nv
        K = np.zeros((n, n))
        K[np.ix_(self.original_v, self.original_v)] = k_theta
        K[self.passive_v, :] = 0.0
        K[:, self.passive_v] = 0.0
        for link in self.links:
            K[np.ix_(link.coordinates, link.coordinates)] = link.stiffness
        a = np.sqrt(np.abs(np.diag(K)))
        d = np.where(a > 0, 1.0 / np.where(a > 0, a, 1.0), 1.0)
        e = self.elastic_v
        DKD_full = d[:, None] * K * d
        DKD = DKD_full[np.ix_(e, e)]
        norm = float(np.abs(DKD).sum(axis=0).max()) if e.size else 0.0
        try:
            inv_norm = float(np.abs(np.linalg.inv(DKD)).sum(axis=0).max())
        except np.linalg.LinAlgError:
            inv_norm = np.inf
        for arr in (K, d, DKD_full):
            arr.setflags(write=False)
        out = (K, d, DKD_full, norm, inv_norm)
        self._cache["elastic"] = (key, out)
        return out


def chain_links(robot: Robot) -> dict[str, int]:
    """The URDF links on the chain from the root to the tip: name → the joint id moving it."""
    model = robot.model
    out: dict[str, int] = {}
    seen = set()
    f = robot.tip_id
    while f not in seen:
        seen.add(f)
        frame = model.frames[f]
        if frame.type == pin.FrameType.BODY:
            out[frame.name] = frame.parentJoint
        if f == 0:
            break
        f = frame.parentFrame
    return out


def _distal(robot: Robot, joint: int) -> tuple[str, pin.SE3, int | None]:
    """The distal end of the body of ``joint``: (name, placement in the joint's frame, child)."""
    model = robot.model
    children = [k for k in range(1, model.njoints) if model.parents[k] == joint]
    if children:
        k = children[0]
        return model.names[k], model.jointPlacements[k], k
    tip = model.frames[robot.tip_id]
    return tip.name, tip.placement, None


def _link_stiffness(name: str, value, segment: np.ndarray, rotation: np.ndarray,
                    ends: str) -> np.ndarray:
    if isinstance(value, Beam):
        if np.linalg.norm(segment) < MIN_LENGTH:
            raise InvalidInputError(
                f"links[{name!r}]: zero-length segment ({ends} coincide at zero configuration): "
                "a Beam needs a length; give a 6×6 stiffness matrix or leave the link rigid")
        return value.stiffness(segment, rotation, name)
    K = check_finite(f"links[{name!r}]", as_float_array(f"links[{name!r}]", value))
    if K.shape != (6, 6):
        raise InvalidInputError(f"links[{name!r}] must be a Beam or a 6×6 stiffness matrix (in "
                                f"the virtual coordinates PX..RZ); got shape {K.shape}")
    scale = max(1.0, float(np.abs(K).max()))
    if not np.allclose(K, K.T, rtol=0, atol=1e-10 * scale):
        raise InvalidInputError(f"links[{name!r}]: the 6×6 link stiffness must be symmetric")
    if np.linalg.eigvalsh(K)[0] <= 0:
        raise InvalidInputError(f"links[{name!r}]: the 6×6 link stiffness must be positive "
                                "definite (every virtual spring elastic)")
    return K.copy()


def _resolve_links(robot: Robot, links) -> list[tuple[str, int, object]]:
    if links is None:
        return []
    if not isinstance(links, dict):
        raise InvalidInputError("links must be a mapping link name → Beam or 6×6 matrix; got "
                                f"{type(links).__name__}")
    chain = chain_links(robot)
    by_joint: dict[int, str] = {}
    out = []
    for name, value in links.items():
        if name not in chain:
            known = {f.name for f in robot.model.frames if f.type == pin.FrameType.BODY}
            where = ("is not on the chain from the root to the tip" if name in known
                     else "is not a link of the robot")
            raise InvalidInputError(
                f"links: {name!r} {where} {robot.tip}; links on the chain: "
                f"{', '.join(reversed(list(chain)))}")
        j = chain[name]
        if j in by_joint:
            raise InvalidInputError(
                f"links: {by_joint[j]!r} and {name!r} are one rigid body (moved by "
                f"{robot.model.names[j]}): name one of them")
        by_joint[j] = name
        out.append((name, j, value))
    return out


def _resolve_passive(robot: Robot, passive) -> tuple[str, ...]:
    if isinstance(passive, str):
        passive = (passive,)
    names = tuple(passive or ())
    for n in names:
        if n not in robot.joint_names:
            raise InvalidInputError(f"passive: {n!r} is not a movable joint of {robot.name} "
                                    f"(joints: {', '.join(robot.joint_names)})")
    if len(set(names)) != len(names):
        raise InvalidInputError(f"passive: a joint is named twice in {list(names)}")
    return names


def _add_virtual_chain(new: pin.Model, parent: int, placement: pin.SE3, link: str) -> int:
    """The six virtual joints of ``link`` under ``parent``; returns the last (RZ) joint id."""
    jid = parent
    for axis, make in zip(VIRTUAL_AXES, _VIRTUAL_MODELS, strict=True):
        jid = new.addJoint(jid, make(), placement, f"{link}_{axis}")
        new.appendBodyToJoint(jid, pin.Inertia.Zero(), pin.SE3.Identity())
        placement = pin.SE3.Identity()
    return jid


def _add_joint_like(new: pin.Model, model: pin.Model, i: int, parent: int,
                    placement: pin.SE3) -> int:
    jm = model.joints[i]
    qs, vs = slice(jm.idx_q, jm.idx_q + jm.nq), slice(jm.idx_v, jm.idx_v + jm.nv)
    jid = new.addJoint(parent, jm, placement, model.names[i], model.effortLimit[vs],
                       model.velocityLimit[vs], model.lowerPositionLimit[qs],
                       model.upperPositionLimit[qs])
    new.appendBodyToJoint(jid, model.inertias[i], pin.SE3.Identity())
    return jid


def augmented_model(robot: Robot, springs: dict[int, str]) -> tuple[pin.Model, dict[int, int],
                                                                      dict[str, int]]:
    """A copy of ``robot.model`` with a virtual spring chain at the distal end of the body of
    each joint id in ``springs`` (joint id → link name). Returns the model, the joint id map and
    the last virtual joint of each link."""
    model = robot.model
    new = pin.Model()
    new.name = model.name
    new.gravity = pin.Motion(model.gravity)
    new.inertias[0] = model.inertias[0]
    jmap, ends = {0: 0}, {}
    for i in range(1, model.njoints):
        parent, placement = jmap[model.parents[i]], model.jointPlacements[i]
        if model.parents[i] in springs:
            link = springs[model.parents[i]]
            parent = ends[link] = _add_virtual_chain(new, parent, placement, link)
            placement = pin.SE3.Identity()
        jmap[i] = _add_joint_like(new, model, i, parent, placement)
    tip_joint = model.frames[robot.tip_id].parentJoint
    if tip_joint in springs and springs[tip_joint] not in ends:  # the last link: at the tip
        link = springs[tip_joint]
        ends[link] = _add_virtual_chain(new, jmap[tip_joint],
                                        model.frames[robot.tip_id].placement, link)
    for fid in range(1, len(model.frames)):
        f = model.frames[fid]
        parent, placement = jmap[f.parentJoint], f.placement
        if fid == robot.tip_id and f.parentJoint in springs and \
                _distal(robot, f.parentJoint)[2] is None:
            parent, placement = ends[springs[f.parentJoint]], pin.SE3.Identity()
        new.addFrame(pin.Frame(f.name, parent, f.parentFrame, placement, f.type, f.inertia),
                     False)
    return new, jmap, ends


def _build(robot: Robot, links, passive) -> FlexibleArm:
    resolved = _resolve_links(robot, links)
    passive = _resolve_passive(robot, passive)
    model = robot.model
    specs = []
    for name, j, value in resolved:
        distal, placement, _ = _distal(robot, j)
        segment = np.array(placement.translation)
        specs.append((name, j, distal, segment,
                      _link_stiffness(name, value, segment, np.array(placement.rotation),
                                      f"the origins of {model.names[j]} and {distal}")))
    new, jmap, ends = augmented_model(robot, {j: name for name, j, *_ in specs})
    aug = Robot(robot.name, new, robot.tip, None, source=robot.source, locked=robot.locked,
                nominal_stiffness=robot.nominal_stiffness, default_space=robot.default_space)
    flex = tuple(FlexibleLink(name, model.names[j], distal, segment, K,
                              np.arange(new.joints[ends[name]].idx_v - 5,
                                        new.joints[ends[name]].idx_v + 1))
                 for name, j, distal, segment, K in specs)
    ov, oq = [], []
    for jt in robot.joints:
        jm = new.joints[jmap[model.getJointId(jt.name)]]
        ov.extend(range(jm.idx_v, jm.idx_v + jm.nv))
        oq.extend(range(jm.idx_q, jm.idx_q + jm.nq))
    pv = [v for jt, start in zip(robot.joints, _starts(robot), strict=True)
          if jt.name in passive for v in ov[start:start + jt.nv]]
    elastic = np.setdiff1d(np.arange(new.nv), pv)
    aug.q0 = np.zeros(new.nq)
    aug.q0[oq] = robot.q0
    return FlexibleArm(robot, aug, flex, passive, np.array(ov), np.array(oq),
                       np.array(pv, dtype=int), elastic)


def _starts(robot: Robot) -> list[int]:
    return [jt.idx_v for jt in robot.joints]


_CACHE: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _key(links, passive) -> tuple:
    def one(value):
        if isinstance(value, Beam):  # immutable: its identity names it (the cache keeps it)
            return ("beam", id(value))
        arr = np.asarray(value, dtype=float)
        return ("matrix", arr.shape, arr.tobytes())

    items = () if links is None else tuple((k, one(v)) for k, v in links.items())
    return items, (passive,) if isinstance(passive, str) else tuple(passive or ())


def flexible_arm(robot: Robot, links=None, passive=()) -> FlexibleArm:
    """The augmented model of ``robot`` with flexible ``links`` (link name → :class:`Beam` or a
    symmetric positive definite 6×6 stiffness in PX..RZ) and ``passive`` joints (names).

    Built once per robot and specification (cached), so repeated stiffness evaluations cost only
    the Pinocchio calls. Errors (:class:`InvalidInputError`) name the link or joint: unknown
    names, a link off the chain, two names for one rigid body, a non-symmetric or non-positive
    6×6, a zero-length beam segment.
    """
    if not isinstance(robot, Robot):
        raise InvalidInputError(f"robot must be a Robot; got {type(robot).__name__}")
    try:
        key = _key(links, passive)
        hash(key)
    except (TypeError, ValueError, AttributeError):
        return _build(robot, links, passive)  # let the checks name the bad entry
    cache = _CACHE.setdefault(robot, {})
    if key not in cache:
        if len(cache) > 16:
            cache.clear()
        beams = tuple(v for v in (links or {}).values() if isinstance(v, Beam))
        cache[key] = (_build(robot, links, passive), beams)  # the beams keep their ids alive
    arm = cache[key][0]
    arm.augmented.model.gravity = robot.model.gravity  # settable on the robot, at any time
    return arm
