# long: the augmented (virtual-joint) model and the one Newton solve on it are one piece: the
# equilibrium of a rigid arm is the equilibrium of the augmented model without springs
"""The loaded elastostatic equilibrium (the one :func:`static_equilibrium`) and the augmented
Pinocchio model it is solved on.

**Loads** (docs/conventions.md, "Loads: one rule"). The wrench ``F`` is given in ``wrench_frame``
and keeps its components there while the arm deflects:

- ``"world_aligned"`` (default): a **dead load**, the force keeps its world direction and acts
  at the moving tip point (a weight, a cutting force); a moment keeps its world axes;
- ``"body"``: a **follower load**, the wrench turns with the tip frame;
- ``"spatial"``: a wrench **fixed in space**, world axes with the moment about the world origin
  (a fixed line of action: the moment about the tip changes as the tip moves).

On translation / planar spaces ``F`` is the task force in world axes (a dead load).

**Equilibrium.** With ``q`` the commanded (unloaded) configuration and ``d`` the deflection of
every coordinate of the augmented model (``q_def = q ⊕ d``)::

    K d + g(q_def) = J(q_def)ᵀ F                         [G] (136), with the weights of [G] (146)

``K`` block-diagonal (``K_θ`` on the elastic joints, ``K_link`` on the virtual springs, zero on
the passive joints), ``g`` the generalized gravity of the links (``gravity=True``; URDF inertias,
``robot.model.gravity``) and ``J`` in ``wrench_frame``. Newton's method with the exact tangent
``T = K − K_g(F) + ∂g/∂q`` (the CCT [G] (32) of the augmented model with the weight term), from
``d = 0``, solved after a symmetric diagonal scaling (nearly rigid links of 1e16 are not
ill-conditioned). The equilibrium is **stable** when the symmetric part of ``T`` is positive
definite (:func:`~stiffness_pin.quantities.is_positive_definite` of ``½ (T + Tᵀ)``; sufficient
also for the non-conservative se3 loads), otherwise :class:`UnstableEquilibriumError` (buckled).

**Tangent stiffness.** At a stable equilibrium ``T`` is invertible, and the top-left block of
the bordered inverse of [G] (142)/(147) (passive coordinates ``q``, elastic ``θ``) is the Schur
complement ``K_C = (J T⁻¹ Jᵀ)⁻¹``: the compliance form of the CCT (32) on the augmented model at
the deformed state (:func:`stiffness_pin.congruence.congruence_stiffness`). It is expressed in
``frame`` with the wrench carried there, as :func:`stiffness_pin.cartesian_stiffness` at the
deformed configuration (equal to it for rigid links); with ``frame == wrench_frame`` it is the
derivative ``dF/dx`` of the load as it is applied.

**Augmented model** ([G] Appendix F). A flexible link is a 6-D virtual spring at the link's
*distal end*: the origin of the next joint along the chain (or, for the last link, the URDF tip
frame: where the tool offset ``robot.tcp`` is measured from, :func:`tool_base`), placed *before*
that joint's motion, with the axes of that joint's origin frame. Its six coordinates are
Pinocchio ``PX, PY, PZ, RX, RY, RZ`` joints (named ``<link>_PX`` …); at zero they are the
identity and their generalized forces are the wrench ``[f; m]`` transmitted through the spring,
in its axes. A link value is a symmetric positive definite 6×6 stiffness in those coordinates,
or any object with a method ``stiffness(segment, spring_rotation, link) -> (6, 6)`` (the
Euler–Bernoulli :class:`stiffness_pin.flexible.Beam`): the segment (m, in the frame of the
link's joint) runs from the link's joint origin to the distal end at zero configuration.

**The links mapping.** Link name → value; the entry ``"*"`` (:data:`WILDCARD`) gives its value
to every link on the chain moved by a joint whose segment is at least :data:`MIN_LENGTH` long
(named entries override it; the shorter ones stay rigid and are listed in
``FlexibleArm.zero_length``); a beam named on a zero-length segment is an error that lists
every such entry at once. **The tool offset is rigid** unless the entry ``"tool"``
(:data:`TOOL`) gives it a spring: from the URDF tip frame to the tool point (segment = the
offset's translation, spring axes = the tool frame's), role ``"tool"``; ``"tool"`` without a
tool offset is an error, and so is ``"tool"`` on a robot with a tool offset whose chain has a
URDF link named ``tool`` (ambiguous); without a tool offset such a link is named as any other.

**Mass placement.** Each flexible link's inertia is split across its spring
(:func:`split_link_inertia`): two halves of mass ``m/2`` at ``c ∓ (ℓ/3) u`` (``c`` the centre
of mass, ``u`` the unit segment direction, ``ℓ`` its length), the distal half beyond the spring.
The total mass and first moment are unchanged (the same gravity torque on every joint upstream
at zero deflection), and a uniform bar's own weight bends its own beam exactly as the
distributed load does (``wℓ⁴/8EI``, ``wℓ³/6EI`` at its end; docs/theory/vjm.md). This module is
pure model surgery; the beam physics is in :mod:`stiffness_pin.flexible`.
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import pinocchio as pin

from .congruence import compliance_from, congruence_stiffness, geometric_stiffness_from
from .errors import (
    ConvergenceError,
    InvalidInputError,
    SingularConfigurationError,
    UnstableEquilibriumError,
)
from .frames import check_wrench_frame, wrench_in_frame
from .kinematics import (
    SPACE_DIM,
    SPACE_ROWS,
    SPACES,
    compute_kinematics,
    gravity_stiffness_from,
    task_frame,
)
from .options import MAX_CONDITION, WRENCH_FRAME, Frame, Space
from .quantities import (
    StiffnessQuantities,
    is_positive_definite,
    is_symmetric_matrix,
    symmetric_part,
)
from .robot import Robot, build_robot
from .screening import condition_number, solve_screened
from .textio import milli
from .validation import (
    as_float_array,
    as_stiffness_matrix,
    as_vector,
    check_bool,
    check_finite,
    check_frame,
    check_max_condition,
    check_option,
)

#: the virtual coordinates of a flexible link, in order
VIRTUAL_AXES = ("PX", "PY", "PZ", "RX", "RY", "RZ")
_VIRTUAL_MODELS = (pin.JointModelPX, pin.JointModelPY, pin.JointModelPZ, pin.JointModelRX,
                   pin.JointModelRY, pin.JointModelRZ)
#: how each ``wrench_frame`` moves with the arm, in words (docs/conventions.md)
LOADS = {"world_aligned": "dead", "body": "follower", "spatial": "fixed in space"}
#: the ``links`` entry that every link on the chain with a nonzero segment takes
WILDCARD = "*"
#: the ``links`` entry of the tool: a spring from the URDF tip frame to the tool point
TOOL = "tool"
#: a segment shorter than this (m) has no length: no beam, and the wildcard leaves it rigid
MIN_LENGTH = 1e-9


# -- the augmented model --------------------------------------------------------------------------

@dataclass(frozen=True)
class FlexibleLink:
    """One flexible link: its URDF ``name``, the ``joint`` that moves it, the ``distal`` joint
    (or the URDF tip frame for the last link), the ``segment`` (m, in the joint's frame), the
    6×6 ``stiffness`` in the spring's axes and the velocity indices ``coordinates`` of its
    springs in the augmented model; ``model`` is the value the user gave (a beam or the 6×6
    matrix) and ``role`` says whether the spring is a link's (``"link"``) or the tool's
    (``"tool"``, the entry ``"tool"``: from the URDF tip frame the tool offset is measured
    from to the tool point; ``name`` ``"tool"``, ``joint`` the last joint, ``distal`` the tool
    frame, ``segment`` the offset's translation in the URDF tip frame)."""

    name: str
    joint: str
    distal: str
    segment: np.ndarray
    stiffness: np.ndarray
    coordinates: np.ndarray
    model: object = None
    role: str = "link"

    @property
    def length(self) -> float:
        return float(np.linalg.norm(self.segment))


@dataclass(frozen=True)
class FlexibleArm:
    """The augmented model of ``robot``: ``augmented`` (a :class:`Robot`), the ``links``, the
    ``passive`` joint names and the index maps (augmented velocity indices of the robot's
    coordinates ``original_v``, in the robot's order; configuration indices ``original_q``;
    ``passive_v`` and ``elastic_v``); ``tool`` says how the tool offset is modelled
    (``"rigid"``, ``"flexible"``: a ``"tool"`` entry, or ``None``: the robot has no tool
    offset) and ``zero_length`` names the links the wildcard ``"*"`` left rigid (segments
    shorter than :data:`MIN_LENGTH`)."""

    robot: Robot
    augmented: Robot
    links: tuple[FlexibleLink, ...]
    passive: tuple[str, ...]
    original_v: np.ndarray
    original_q: np.ndarray
    passive_v: np.ndarray
    elastic_v: np.ndarray
    tool: str | None = None
    zero_length: tuple[str, ...] = ()
    #: per-arm caches (the coordinate names, the last joint stiffness's matrices)
    cache: dict = field(default_factory=dict, compare=False, repr=False)

    @property
    def coordinate_names(self) -> list[str]:
        """The augmented velocity coordinates' names (joints and ``<link>_PX`` …)."""
        if "names" not in self.cache:
            self.cache["names"] = self.augmented.joint_names
        return list(self.cache["names"])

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
        hit = self.cache.get("elastic")
        if hit is not None and hit[0] == key:
            return hit[1]
        n = self.augmented.nv
        K = np.zeros((n, n))
        K[np.ix_(self.original_v, self.original_v)] = k_theta
        K[self.passive_v, :] = 0.0
        K[:, self.passive_v] = 0.0
        for link in self.links:
            K[np.ix_(link.coordinates, link.coordinates)] = link.stiffness
        d = diagonal_scaling(K)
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
        self.cache["elastic"] = (key, out)
        return out


def diagonal_scaling(A: np.ndarray) -> np.ndarray:
    """``d`` with ``d_i = 1/√|A_ii|`` (1 where zero): ``diag(d) A diag(d)`` has a unit diagonal."""
    a = np.sqrt(np.abs(np.diag(A)))
    return np.where(a > 0, 1.0 / np.where(a > 0, a, 1.0), 1.0)


def chain_links(robot: Robot) -> dict[str, int]:
    """The URDF links on the chain from the root to the tip: name → the joint id moving it."""
    return _chain(robot.model, robot.tip_id)


def _chain(model: pin.Model, tip_id: int) -> dict[str, int]:
    out: dict[str, int] = {}
    seen = set()
    f = tip_id
    while f not in seen:
        seen.add(f)
        frame = model.frames[f]
        if frame.type == pin.FrameType.BODY:
            out[frame.name] = frame.parentJoint
        if f == 0:
            break
        f = frame.parentFrame
    return out


def tool_base(robot: Robot) -> tuple[int, pin.SE3 | None]:
    """``(frame id, offset)``: the frame the tool offset ``robot.tcp`` is measured from (the
    URDF tip frame, where the last link's segment ends) and that offset; ``(robot.tip_id,
    None)`` without a tool offset."""
    offset = robot.tcp
    if offset is None:
        return robot.tip_id, None
    return robot.model.frames[robot.tip_id].parentFrame, offset


def _distal(model: pin.Model, end_id: int, joint: int) -> tuple[str, pin.SE3, int | None]:
    """The distal end of the body of ``joint``: (name, placement in the joint's frame, child),
    the child joint on the chain to the frame ``end_id`` (or that frame, the URDF tip: the end
    of the last link's segment, :func:`tool_base`)."""
    support = set(model.supports[model.frames[end_id].parentJoint])
    children = [k for k in range(1, model.njoints) if model.parents[k] == joint and k in support]
    if children:
        k = children[0]
        return model.names[k], model.jointPlacements[k], k
    end = model.frames[end_id]
    return end.name, end.placement, None


def _stiffness_method(value):
    """The ``stiffness(segment, spring_rotation, link)`` method of a link value (a beam), or
    ``None`` for a matrix."""
    method = getattr(value, "stiffness", None)
    return method if callable(method) else None


def _link_stiffness(name: str, value, segment: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    method = _stiffness_method(value)
    label = f"links[{name!r}]"
    K = method(segment, rotation, name) if method is not None else value
    K = check_finite(label, as_float_array(label, K))
    if K.shape != (6, 6):
        raise InvalidInputError(f"{label} must be a beam or a 6×6 stiffness matrix (in the "
                                f"virtual coordinates PX..RZ); got shape {K.shape}")
    if not is_symmetric_matrix(K):
        raise InvalidInputError(f"{label}: the 6×6 link stiffness must be symmetric")
    if not is_positive_definite(K):
        raise InvalidInputError(f"{label}: the 6×6 link stiffness must be positive definite "
                                "(every virtual spring elastic)")
    return K.copy()


@dataclass(frozen=True)
class _Spring:
    """One resolved entry of ``links``: the spring's name, the joint id moving its body, the
    user's value, the distal end's name and placement (in the joint's frame; for the tool, the
    tool offset in the URDF tip frame) and the role."""

    name: str
    joint: int
    value: object
    distal: str
    placement: pin.SE3
    role: str = "link"


def _named_links(robot: Robot, links: dict, chain: dict[str, int]) -> tuple[dict, object]:
    """The explicitly named entries: ``({joint id: (name, value)}, the tool's value or None)``;
    the errors name the entry."""
    offset = tool_base(robot)[1]
    by_joint: dict[int, tuple[str, object]] = {}
    tool = None
    for name, value in links.items():
        if name == WILDCARD:
            continue
        if name == TOOL and (offset is not None or name not in chain):
            if name in chain:
                raise InvalidInputError(
                    f"links: {TOOL!r} is ambiguous: {robot.name} has a tool offset (tcp) and a "
                    f"URDF link {TOOL!r} on the chain; the entry {TOOL!r} names the tool's "
                    "spring only without that link (name the link by another link of its "
                    "body, or rename it in the URDF)")
            if offset is None:
                raise InvalidInputError(
                    f"links: {TOOL!r} is the tool offset's spring, and {robot.name} has no "
                    f"tool offset (tip {robot.tip}): give one (load_robot(..., tcp=...), "
                    f"robot.with_tcp, --tcp) or remove the {TOOL!r} entry")
            tool = value
            continue
        if name not in chain:
            known = {f.name for f in robot.model.frames if f.type == pin.FrameType.BODY}
            where = (f"is not on the chain from the root to the tip {robot.tip}" if name in known
                     else f"is not a link of {robot.name} (tip {robot.tip})")
            raise InvalidInputError(
                f"links: {name!r} {where}; links on the chain: "
                f"{', '.join(reversed(list(chain)))}")
        j = chain[name]
        if j in by_joint:
            raise InvalidInputError(
                f"links: {by_joint[j][0]!r} and {name!r} are one rigid body (moved by "
                f"{robot.model.names[j]}): name one of them")
        by_joint[j] = (name, value)
    return by_joint, tool


def _resolve_links(robot: Robot, links) -> tuple[list[_Spring], tuple[str, ...]]:
    """``(springs, zero_length)``: the springs in chain order (root to tip, the tool last) and
    the links the wildcard ``"*"`` leaves rigid because their segment is shorter than
    :data:`MIN_LENGTH`. Explicitly named entries override the wildcard; the wildcard covers
    the links moved by a joint (not the base, not the tool). Every explicitly named beam on a
    zero-length segment is listed in one :class:`InvalidInputError`."""
    if links is None:
        return [], ()
    if not isinstance(links, dict):
        raise InvalidInputError("links must be a mapping link name → beam or 6×6 matrix; got "
                                f"{type(links).__name__}")
    chain = chain_links(robot)
    named, tool = _named_links(robot, links, chain)
    model = robot.model
    end_id, offset = tool_base(robot)
    body: dict[int, str] = {}  # joint id → the link it moves first (its child link)
    for name, j in reversed(chain.items()):
        body.setdefault(j, name)
    springs, zero, short = [], [], []
    for j, child in body.items():
        distal, placement, _ = _distal(model, end_id, j)
        empty = float(np.linalg.norm(placement.translation)) < MIN_LENGTH
        if j in named:
            name, value = named[j]
            if empty and _stiffness_method(value) is not None:
                short.append(name)
        elif WILDCARD in links and j != 0:
            if empty:
                zero.append(child)
                continue
            name, value = child, links[WILDCARD]
        else:
            continue
        springs.append(_Spring(name, j, value, distal, placement))
    if tool is not None:
        if float(np.linalg.norm(offset.translation)) < MIN_LENGTH and \
                _stiffness_method(tool) is not None:
            short.append(TOOL)
        springs.append(_Spring(TOOL, model.frames[end_id].parentJoint, tool, robot.tip,
                               offset, "tool"))
    if short:
        raise InvalidInputError(
            f"links: {', '.join(map(repr, short))}: zero-length segment"
            f"{'s' if len(short) > 1 else ''} (the joint origin and the distal end coincide at "
            "zero configuration): a beam needs a length; leave "
            f"{'them' if len(short) > 1 else 'it'} rigid (the wildcard \"*\" does) or give a 6×6 "
            "stiffness matrix")
    return springs, tuple(zero)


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
                    placement: pin.SE3, inertia: pin.Inertia) -> int:
    jm = model.joints[i]
    qs, vs = slice(jm.idx_q, jm.idx_q + jm.nq), slice(jm.idx_v, jm.idx_v + jm.nv)
    jid = new.addJoint(parent, jm, placement, model.names[i], model.effortLimit[vs],
                       model.velocityLimit[vs], model.lowerPositionLimit[qs],
                       model.upperPositionLimit[qs])
    new.appendBodyToJoint(jid, inertia, pin.SE3.Identity())
    return jid


def split_link_inertia(inertia: pin.Inertia, segment) -> tuple[pin.Inertia, pin.Inertia]:
    """The proximal and distal halves of a flexible link's inertia (mass ``m``, centre of mass
    ``c``, rotational inertia ``I_c``, in the frame of the link's joint) on its ``segment``
    ``s`` (``ℓ = |s|``, ``u = s/ℓ``): each of mass ``m/2`` and rotational inertia ``I_c/2``,
    centred at ``c ∓ (ℓ/3) u = c ∓ s/3``.

    The total mass and the first moment ``m c`` are unchanged, so every joint upstream sees the
    same gravity torque. The distal half sits beyond the link's spring: for a uniform bar
    (``c`` at mid-segment, weight ``W``) the spring carries ``W/2`` at ``5ℓ/6``, i.e. the
    consistent load ``W/2`` and moment ``Wℓ/12`` at its distal end, and the cantilever's end
    deflects by exactly ``wℓ⁴/8EI`` and turns by ``wℓ³/6EI`` (docs/theory/vjm.md). The halves'
    rotational inertias add ``m ℓ²/9 (1 − u uᵀ)`` about ``c``: a valid (positive) inertia
    that only dynamics would see, statics does not.
    """
    m = float(inertia.mass)
    if m <= 0.0:
        return inertia, pin.Inertia.Zero()
    shift = np.asarray(segment, dtype=float) / 3.0
    c, rot = np.array(inertia.lever), np.array(inertia.inertia) / 2.0
    return (pin.Inertia(m / 2.0, c - shift, rot.copy()), pin.Inertia(m / 2.0, c + shift, rot))


# long: one pass over the joints (springs inserted, masses split, locked joints merged) and one
# over the frames
def augmented_model(robot: Robot, springs: dict[int, str],
                    locked: dict[int, pin.SE3] | None = None, tool: str | None = None,
                    ) -> tuple[pin.Model, dict[int, int], dict[str, int]]:
    """A copy of ``robot.model`` with a virtual spring chain at the distal end of the body of
    each joint id in ``springs`` (joint id → link name), each link's mass split across its
    spring (:func:`split_link_inertia`), the tool's spring ``tool`` (its name, or ``None``: a
    rigid tool offset) at the tool point, and the joints in ``locked`` (joint id → its motion
    at the locked value) merged into their parent body (what ``pin.buildReducedModel`` does,
    after the springs are in place). The last link's segment ends at the URDF tip frame
    (:func:`tool_base`), the tool offset beyond it. Returns the model, the joint id map (a
    locked joint maps to the body it is merged into) and the last virtual joint of each
    spring."""
    model, tip_id = robot.model, robot.tip_id
    end_id, offset = tool_base(robot)
    locked = locked or {}
    new = pin.Model()
    new.name = model.name
    new.gravity = pin.Motion(model.gravity)
    jmap, ends = {0: 0}, {}
    pre = {0: pin.SE3.Identity()}  # joint id → its frame in the frame of jmap[id]
    far: dict[str, tuple[pin.Inertia, pin.SE3]] = {}  # link → distal half, spring placement

    def near(i: int) -> pin.Inertia:  # the part of body i's inertia before its spring
        if i not in springs:
            return model.inertias[i]
        placement = _distal(model, end_id, i)[1]
        proximal, distal = split_link_inertia(model.inertias[i], placement.translation)
        far[springs[i]] = (distal, placement)
        return proximal

    def spring(parent: int, placement: pin.SE3, link: str) -> int:
        jid = ends[link] = _add_virtual_chain(new, parent, placement, link)
        if link in far:  # the distal half, in the spring's frame
            new.appendBodyToJoint(jid, far[link][0], far[link][1].inverse())
        return jid

    new.inertias[0] = near(0)
    for i in range(1, model.njoints):
        pj = model.parents[i]
        parent, placement = jmap[pj], pre[pj] * model.jointPlacements[i]
        if pj in springs and _distal(model, end_id, pj)[2] == i:
            parent = spring(parent, placement, springs[pj])
            placement = pin.SE3.Identity()
        if i in locked:
            jmap[i], pre[i] = parent, placement * locked[i]
            new.appendBodyToJoint(parent, near(i), pre[i])
        else:
            jmap[i] = _add_joint_like(new, model, i, parent, placement, near(i))
            pre[i] = pin.SE3.Identity()
    tip_joint = model.frames[end_id].parentJoint
    last = springs.get(tip_joint)  # the last link: its segment ends at the URDF tip frame
    at_end = pre[tip_joint] * model.frames[end_id].placement
    if last is not None:
        spring(jmap[tip_joint], at_end, last)
    if tool is not None:
        spring(*((ends[last], offset) if last is not None else
                 (jmap[tip_joint], at_end * offset)), tool)
    for fid in range(1, len(model.frames)):
        f = model.frames[fid]
        parent, placement = jmap[f.parentJoint], pre[f.parentJoint] * f.placement
        kind = f.type
        if kind == pin.FrameType.JOINT and model.getJointId(f.name) in locked:
            kind = pin.FrameType.FIXED_JOINT
        if fid == tip_id and tool is not None:
            parent, placement = ends[tool], pin.SE3.Identity()
        elif fid in (end_id, tip_id) and last is not None:
            parent = ends[last]
            placement = pin.SE3.Identity() if fid == end_id else offset
        new.addFrame(pin.Frame(f.name, parent, f.parentFrame, placement, kind, f.inertia),
                     False)
    return new, jmap, ends


def _unlocked(robot: Robot) -> tuple[Robot, dict[int, pin.SE3]]:
    """The robot the springs are placed on, and the joints to lock after placing them: the
    robot itself, or, when joints on its chain were locked (their links merged into one body
    of the reduced model), the chain rebuilt with them movable (``robot.build_recipe``) and
    those joints (id → motion at the locked value), so that every link keeps its segment."""
    recipe = robot.build_recipe
    if not robot.locked or recipe is None:
        return robot, {}
    args = {"name": recipe["name"], "source": recipe["source"], "tip": recipe["tip"],
            "default_space": recipe["default_space"], "tcp": recipe["tcp"],
            "max_joints": recipe["max_joints"]}
    free = build_robot(recipe["text"], lock=(), **args)
    on_chain = [n for n in robot.locked if n in free.joint_names]
    if not on_chain:
        return robot, {}
    off = {n: v for n, v in recipe["lock"].items() if n not in on_chain}
    free = build_robot(recipe["text"], lock=off, theta0=np.zeros(free.nv), **args)
    model = free.model
    q = pin.neutral(model)
    for n in on_chain:
        jm = model.joints[model.getJointId(n)]
        if jm.nq == 1:
            q[jm.idx_q] = robot.locked[n]
    data = model.createData()
    pin.forwardKinematics(model, data, q)
    ids = [model.getJointId(n) for n in on_chain]
    return free, {i: model.jointPlacements[i].inverse() * data.liMi[i] for i in ids}


def _build(robot: Robot, links, passive) -> FlexibleArm:
    source, locked = _unlocked(robot) if links else (robot, {})
    springs, zero = _resolve_links(source, links)
    passive = _resolve_passive(robot, passive)
    model = source.model
    stiffness = [_link_stiffness(s.name, s.value, np.array(s.placement.translation),
                                 np.array(s.placement.rotation)) for s in springs]
    tool = next((s.name for s in springs if s.role == "tool"), None)
    new, _, _ = augmented_model(source, {s.joint: s.name for s in springs if s.role == "link"},
                                locked, tool=tool)
    ov, oq = [], []
    for jt in robot.joints:
        jm = new.joints[new.getJointId(jt.name)]
        ov.extend(range(jm.idx_v, jm.idx_v + jm.nv))
        oq.extend(range(jm.idx_q, jm.idx_q + jm.nq))
    q0 = np.zeros(new.nq)
    q0[oq] = robot.q0
    aug = Robot(robot.name, new, robot.tip, q0, source=robot.source, locked=robot.locked,
                nominal_stiffness=robot.nominal_stiffness, default_space=robot.default_space)

    def coordinates(name: str) -> np.ndarray:
        last = new.joints[new.getJointId(f"{name}_RZ")].idx_v
        return np.arange(last - 5, last + 1)

    flex = tuple(FlexibleLink(s.name, model.names[s.joint], s.distal,
                              np.array(s.placement.translation), K, coordinates(s.name),
                              s.value, s.role) for s, K in zip(springs, stiffness, strict=True))
    pv = [v for jt in robot.joints if jt.name in passive
          for v in ov[jt.idx_v:jt.idx_v + jt.nv]]
    elastic = np.setdiff1d(np.arange(new.nv), pv)
    return FlexibleArm(robot, aug, flex, passive, np.array(ov), np.array(oq),
                       np.array(pv, dtype=int), elastic,
                       tool=None if robot.tcp is None else "flexible" if tool else "rigid",
                       zero_length=zero)


_CACHE: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _key(links, passive) -> tuple:
    def one(value):
        if _stiffness_method(value) is not None:  # a beam: its identity names it (kept alive)
            return ("beam", id(value))
        arr = np.asarray(value, dtype=float)
        return ("matrix", arr.shape, arr.tobytes())

    items = () if links is None else tuple((k, one(v)) for k, v in links.items())
    return items, (passive,) if isinstance(passive, str) else tuple(passive or ())


def flexible_arm(robot: Robot, links=None, passive=()) -> FlexibleArm:
    """The augmented model of ``robot`` with flexible ``links`` (link name → a beam or a
    symmetric positive definite 6×6 stiffness in PX..RZ) and ``passive`` joints (names).

    ``links`` may hold the entries ``"*"`` (every link on the chain with a nonzero segment;
    named entries override it) and ``"tool"`` (the tool offset as a spring; without it the
    offset is rigid), module docstring. Built once per robot and specification (cached), so
    repeated evaluations cost only the Pinocchio calls. Errors (:class:`InvalidInputError`)
    name the link or joint: unknown names, a link off the chain, two names for one rigid body,
    a non-symmetric or non-positive 6×6, beams on zero-length segments (all in one error), a
    ``"tool"`` entry without a tool offset or with a URDF link ``tool`` on the chain.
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
        beams = tuple(v for v in (links or {}).values() if _stiffness_method(v) is not None)
        cache[key] = (_build(robot, links, passive), beams)  # the beams keep their ids alive
    arm = cache[key][0]
    arm.augmented.model.gravity = robot.model.gravity  # the robot's model.gravity, at any time
    return arm


# -- finite tip motion ----------------------------------------------------------------------------

def tip_displacement(robot: Robot, q0, q1, *, frame: Frame = "body",
                     space: Space | None = None) -> np.ndarray:
    """The finite tip displacement from ``q0`` to ``q1`` whose first order is ``J(q0) Δq``.

    ``M0``, ``M1`` the tip placements (world ← tip) at ``q0`` and ``q1``. translation /
    planar: ``p(q1) − p(q0)`` (rows of world axes); se3, linear part first:

    - ``body``: ``Δx = log6(M0⁻¹ M1)``, i.e. ``M1 = M0 exp(Δx)``: the motion in the tip frame
      at ``q0``;
    - ``spatial``: ``Δx = log6(M1 M0⁻¹)``, i.e. ``M1 = exp(Δx) M0``: the motion in world axes
      about the world origin (its linear part is not the tip point's displacement);
    - ``world_aligned``: ``[p1 − p0; log3(R1 R0ᵀ)]``, the tip point's displacement and the
      rotation vector, world axes.

    ``space=None``: the robot's default space.
    """
    space = robot.default_space if space is None else space
    tf, rows = task_frame(frame, space), SPACE_ROWS[space]
    M0, M1 = robot.tip_placement(q0), robot.tip_placement(q1)
    return _displacement(M0, M1, tf, space, rows)


def _displacement(M0: pin.SE3, M1: pin.SE3, tf: str, space: str, rows) -> np.ndarray:
    dp = M1.translation - M0.translation
    if space != "se3":
        return dp[rows]
    if tf == "world_aligned":
        return np.concatenate([dp, pin.log3(M1.rotation @ M0.rotation.T)])
    return pin.log6(M0.inverse() * M1 if tf == "body" else M1 * M0.inverse()).vector


# -- the equilibrium ------------------------------------------------------------------------------

#: units of the keys of :meth:`Equilibrium.summary`
SUMMARY_UNITS = {
    "tip_translation": "m (world axes)", "tip_translation_mm": "mm",
    "tip_rotation": "rad (rotation vector, world axes)", "tip_rotation_mrad": "mrad",
    "joint_deflections": "rad or m", "joint_torques": "N·m or N",
    "link_deflections": "[m, m, m, rad, rad, rad] (PX..RZ)",
    "K": "blocks [[N/m, N/rad], [N·m/m, N·m/rad]] (se3) or N/m",
    "wrench": "[N, N, N, N·m, N·m, N·m] (se3) or N"}


def _plain(value):
    """Arrays as (nested) lists, numpy scalars as Python numbers, dicts walked."""
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (np.ndarray, np.generic)):
        return value.tolist()
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


@dataclass(frozen=True, eq=False)
class Equilibrium(StiffnessQuantities):
    """The outcome of :func:`static_equilibrium`: the deformed state and its tangent stiffness.

    Attributes as every stiffness result (docs/conventions.md): ``K`` the tangent Cartesian
    stiffness at the equilibrium in ``frame`` (module docstring; ``None`` when the model has
    fewer coordinates than task rows, or at a singular pose where the tangent compliance is
    rank-deficient or more ill-conditioned than ``max_condition``, ``note`` says why),
    ``compliance`` (exists at every stable equilibrium in the load's own frame
    ``wrench_frame``; in another ``frame`` the CCT carries the wrench into that frame ([G]
    (32)) and its tangent may be singular although the equilibrium is stable: then ``K`` is
    ``None``, ``compliance`` raises :class:`SingularConfigurationError` with ``note``),
    ``rigid_directions`` (m × r, an
    orthonormal basis of the twists in ``frame`` along which the tip cannot move to first
    order: no finite stiffness there; empty when ``K`` exists), ``J`` (m × n, the
    task Jacobian of the augmented model at the deformed state in ``frame``), ``k_theta`` the
    robot's joint stiffness (nv, nv), ``k_g`` the geometric stiffness (32) of the wrench in
    ``frame`` on the augmented coordinates, ``k_gravity`` ``∂g/∂ξ`` (``None`` without weights),
    ``wrench`` the load in ``frame`` at the deformed state, ``q`` the deformed configuration of
    the robot, ``singular`` (always false: the equilibrium raises), ``frame``, ``space``,
    ``mapping`` (``"cct"``), ``max_condition``.

    The load: ``wrench_given`` in ``wrench_frame``, ``load`` in words (``"dead"``,
    ``"follower"``, ``"fixed in space"``). The deformation: ``q_command`` (the unloaded
    configuration), ``q_augmented``, ``joint_deflections`` ``q ⊖ q_command`` (nv; passive joints'
    free motion included), ``link_deflections`` link → ``[PX … RZ]`` (m, rad),
    ``joint_torques`` ``K_θ (q ⊖ q_command)`` (what the actuators hold; zero on passive ones),
    ``tip_translation`` (m) and ``tip_rotation`` (rotation vector ``log(R Rᵀ_cmd)``, rad), world
    axes, from the unloaded pose; ``tip_displacement`` the same motion in ``frame``
    (:func:`tip_displacement`). ``k_augmented`` the block-diagonal stiffness of ``J``'s
    coordinates (``coordinates``), ``equation`` ``"(32)"`` for rigid links, else [G] ``"(142)"``
    / ``"(147)"`` (``"(145)"`` unloaded), ``iterations`` and ``residual`` of Newton; ``tool``
    ``"rigid"``, ``"flexible"`` or ``None`` (no tool offset) and ``zero_length`` the links the
    wildcard ``"*"`` left rigid (:class:`FlexibleArm`).
    """

    K: np.ndarray | None
    J: np.ndarray
    k_theta: np.ndarray
    k_g: np.ndarray
    k_gravity: np.ndarray | None
    wrench: np.ndarray
    q: np.ndarray
    frame: str
    space: str
    wrench_given: np.ndarray
    wrench_frame: str
    load: str
    q_command: np.ndarray
    q_augmented: np.ndarray
    joint_deflections: np.ndarray
    link_deflections: dict
    joint_torques: np.ndarray
    tip_translation: np.ndarray
    tip_rotation: np.ndarray
    tip_displacement: np.ndarray
    k_augmented: np.ndarray = field(repr=False)
    coordinates: tuple[str, ...] = field(repr=False)
    links: tuple[str, ...] = ()
    passive: tuple[str, ...] = ()
    gravity: bool = False
    equation: str = "(32)"
    iterations: int = 0
    residual: float = 0.0
    arm: FlexibleArm | None = field(default=None, repr=False)
    note: str = ""
    singular: bool = False
    mapping: str = "cct"
    max_condition: float = MAX_CONDITION
    rigid_directions: np.ndarray | None = field(default=None, repr=False)
    tool: str | None = None
    zero_length: tuple[str, ...] = ()

    @cached_property
    def compliance(self) -> np.ndarray:
        """``C = J T⁻¹ Jᵀ`` (m×m) with ``T = k_augmented − k_g + k_gravity`` (screened); it
        exists at a stable equilibrium also where the pose is singular (``K`` is ``None``
        there, ``C`` rank-deficient along ``rigid_directions``)."""
        T = _tangent(self.k_augmented, self.k_g, self.k_gravity)
        s = diagonal_scaling(T)
        try:
            return compliance_from((self.J * s)[None], (s[:, None] * T * s)[None],
                                   max_condition=self.max_condition, row_offset=None)[0][0]
        except SingularConfigurationError as exc:
            if self.note and self.K is None:  # the note says why (_singular_tangent_note)
                raise SingularConfigurationError(self.note, exc.condition_number,
                                                 self.max_condition) from None
            raise

    def _compliance_or_none(self) -> np.ndarray | None:
        """:attr:`compliance`, or ``None`` where it does not exist (``note`` says why)."""
        try:
            return self.compliance
        except SingularConfigurationError:
            if self.K is None and self.note:
                return None
            raise

    @property
    def tip_position(self) -> np.ndarray:
        """The deformed tip position (m, world)."""
        return self.arm.augmented.tip_position(self.q_augmented)

    # long: one flat dict of every quantity (the sag JSON)
    def summary(self) -> dict:
        """Plain numbers, strings and lists: what ``stiffness-pin sag --format json`` prints
        (the command adds the robot's description)."""
        robot = self.arm.robot
        finite = self.K is not None
        out = {
            "q_command": self.q_command, "theta_command":
                robot.theta_from_configuration(self.q_command),
            "q": self.q, "theta": robot.theta_from_configuration(self.q),
            "joint_stiffness": self.k_theta, "wrench": self.wrench_given,
            "wrench_frame": self.wrench_frame, "load": self.load, "frame": self.frame,
            "space": self.space, "gravity": self.gravity, "links": sorted(self.links),
            "tool": self.tool, "zero_length": list(self.zero_length),
            "passive": list(self.passive), "iterations": self.iterations,
            "residual": self.residual,
            "tip_position_unloaded": robot.tip_position(self.q_command),
            "tip_position": self.tip_position,
            "tip_translation": self.tip_translation,
            "tip_translation_mm": milli(self.tip_translation),
            "tip_translation_norm_mm": milli(np.linalg.norm(self.tip_translation)),
            "tip_rotation": self.tip_rotation, "tip_rotation_mrad": milli(self.tip_rotation),
            "tip_rotation_norm_mrad": milli(np.linalg.norm(self.tip_rotation)),
            "tip_displacement": self.tip_displacement,
            "joint_deflections": self.joint_deflections, "joint_torques": self.joint_torques,
            "link_deflections": self.link_deflections,
            "tangent": {"equation": self.equation, "frame": self.frame, "wrench": self.wrench,
                        "K": self.K, "compliance": self._compliance_or_none(),
                        "note": self.note,
                        "rigid_directions": None if self.rigid_directions is None
                        else self.rigid_directions.T,
                        "principal_stiffnesses": self.principal_stiffnesses if finite else None,
                        "principal_directions": self.principal_directions if finite else None},
            "max_condition": self.max_condition, "units": SUMMARY_UNITS,
        }
        return _plain(out)


def _tangent(K, k_g, k_gravity) -> np.ndarray:
    T = K - k_g
    return T if k_gravity is None else T + k_gravity


def _load_terms(aug: Robot, qa, F, tf: str, rows, gravity: bool):
    """``(J, K_g, ∂g/∂ξ or None, g or None)`` of the augmented model at ``qa``, ``J`` in ``tf``."""
    J6, dJ6 = compute_kinematics(aug, qa, tf, hessian=True)
    Kg = geometric_stiffness_from(dJ6[rows], F)
    if not gravity:
        return J6[rows], Kg, None, None
    return (J6[rows], Kg, gravity_stiffness_from(aug, qa),
            pin.computeGeneralizedGravity(aug.model, aug.data, qa))


def _passive_clause(arm: FlexibleArm) -> str:
    return (f" (the passive joints {', '.join(arm.passive)} carry no stiffness: the load and "
            "the weights must hold them)" if arm.passive else "")


#: the stability rule's round-off band: the scaled tangent's smallest eigenvalue below
#: ``−STABILITY_RTOL`` is a negative stiffness (unstable), within ``±STABILITY_RTOL`` a zero one
STABILITY_RTOL = 1e-12


def scaled_lowest_eigenvalue(T: np.ndarray) -> float:
    """The smallest eigenvalue of ``½ (D T D + (D T D)ᵀ)``, ``D`` the :func:`diagonal_scaling`
    of ``T`` (a unit diagonal on the elastic coordinates: a unitless figure, not moved by
    nearly rigid links). The one stability rule of :func:`static_equilibrium` and
    :func:`stiffness_pin.flexible.vjm_stiffness`: below ``−STABILITY_RTOL`` the tangent
    ``K − K_g + ∂g/∂q`` has a negative stiffness, the state is unstable
    (:class:`UnstableEquilibriumError`), however small that eigenvalue is before scaling."""
    d = diagonal_scaling(T)
    return float(np.linalg.eigvalsh(symmetric_part(d[:, None] * T * d))[0])


def unstable_error(T: np.ndarray, passive: tuple[str, ...] = (),
                   where: str = "the loaded equilibrium") -> UnstableEquilibriumError:
    """The :class:`UnstableEquilibriumError` of an indefinite tangent ``T`` (its smallest
    eigenvalue, unscaled and scaled, in the message)."""
    lowest = float(np.linalg.eigvalsh(symmetric_part(T))[0])  # for the message: the figure
    clause = (f" (the passive joints {', '.join(passive)} carry no stiffness: the load and "
              "the weights must hold them)" if passive else "")
    return UnstableEquilibriumError(
        f"{where} is unstable (the symmetric part of K − K_g + ∂g/∂q is not positive definite, "
        f"smallest eigenvalue {lowest:.3g}, {scaled_lowest_eigenvalue(T):.3g} scaled to a unit "
        "diagonal): the arm buckles, the load is too large for its stiffness" + clause, lowest)


def _unstable(T: np.ndarray, arm: FlexibleArm, where: str = "the loaded equilibrium"):
    return unstable_error(T, arm.passive, where)


def _newton(arm: FlexibleArm, K, q_ref, d, F, lf, rows, gravity, tol, max_iter, max_condition):
    """Newton on ``K d + g = J_lfᵀ F``; returns ``(qa, d, iterations, residual)``."""
    aug = arm.augmented
    what = "the equilibrium's tangent K − K_g + ∂g/∂q (scaled)" + _passive_clause(arm)
    residual = np.inf
    for it in range(1, max_iter + 1):
        qa = pin.integrate(aug.model, q_ref, d)
        J, Kg, dg, g = _load_terms(aug, qa, F, lf, rows, gravity)
        Kd, JtF = K @ d, J.T @ F
        r = Kd - JtF if g is None else Kd + g - JtF
        T = _tangent(K, Kg, dg)
        residual = float(np.linalg.norm(r))
        scale = max(1.0, float(np.linalg.norm(Kd)), float(np.linalg.norm(r - Kd)))
        if residual <= tol * scale:
            if scaled_lowest_eigenvalue(T) < -STABILITY_RTOL or \
                    not is_positive_definite(symmetric_part(T)):
                raise _unstable(T, arm)
            return qa, d, it, residual
        s = diagonal_scaling(T)
        try:
            step = s * solve_screened(s[:, None] * T * s, s * r, what, max_condition)
        except SingularConfigurationError as exc:
            if scaled_lowest_eigenvalue(T) < -STABILITY_RTOL:  # negative, not zero: buckled
                raise _unstable(T, arm, f"the state at Newton step {it}") from None
            raise ConvergenceError(f"static equilibrium did not converge: {exc}",
                                   iterations=it, residual=residual) from None
        d = d - step
        if not np.all(np.isfinite(d)):
            break
    raise ConvergenceError(
        f"static equilibrium did not converge in {max_iter} Newton steps (residual "
        f"{residual:.3g}; the load is too large for the stiffness, or the arm buckles)",
        iterations=max_iter, residual=residual)


def _check_newton(tol, max_iter) -> tuple[float, int]:
    t = as_float_array("tol", tol)
    if t.ndim or not 0 < float(t) < 1:
        raise InvalidInputError(f"tol must be a number in (0, 1); got {tol!r}")
    if isinstance(max_iter, bool) or not isinstance(max_iter, (int, np.integer)) or max_iter < 1:
        raise InvalidInputError(f"max_iter must be an integer >= 1; got {max_iter!r}")
    return float(t), int(max_iter)


def _equation(arm: FlexibleArm, F: np.ndarray, gravity: bool) -> str:
    if not arm.links and not arm.passive:
        return "(32)"
    return "(147)" if gravity else "(142)" if F.any() else "(145)"


#: relative size under which a singular value of the tangent compliance counts as zero
RIGID_RTOL = 1e-10


def _tangent_in_frame(arm, K, qa, F, lf, tf, space, gravity, max_condition):
    """``(F_tf, J, K_g, ∂g/∂ξ, K_C, note, rigid)`` at the deformed ``qa``, in the result frame
    ``tf``; at a singular pose ``K_C`` is ``None``, ``note`` says why and ``rigid`` holds the
    directions without a finite stiffness (the null space of the tangent compliance)."""
    aug = arm.augmented
    M = aug.tip_placement(qa)
    F_tf = wrench_in_frame(F, M.rotation, M.translation, lf, tf, space)
    J, Kg, dg, _ = _load_terms(aug, qa, F_tf, tf, SPACE_ROWS[space], gravity)
    T = _tangent(K, Kg, dg)
    s = diagonal_scaling(T)
    none = np.zeros((J.shape[0], 0))
    if J.shape[1] < J.shape[0]:
        return F_tf, J, Kg, dg, None, (
            f"the model has {J.shape[1]} coordinates for {J.shape[0]} task coordinates of "
            f"space {space!r}: no finite Cartesian stiffness in every direction (choose a "
            "smaller space)"), none
    try:
        out = congruence_stiffness((J * s)[None], (s[:, None] * T * s)[None],
                                   max_condition=max_condition, row_offset=None,
                                   hint="the tangent of the equilibrium (augmented model)")
        return F_tf, J, Kg, dg, out.K[0], "", none
    except SingularConfigurationError:  # a singular pose: the compliance exists, K does not
        try:
            C = compliance_from((J * s)[None], (s[:, None] * T * s)[None],
                                max_condition=np.inf, row_offset=None)[0][0]
        except SingularConfigurationError:  # T itself: the CCT of tf, not the load's tangent
            return F_tf, J, Kg, dg, None, _singular_tangent_note(T, tf, lf), none
        C = symmetric_part(C)
        w, V = np.linalg.eigh(C)
        rigid = V[:, w <= RIGID_RTOL * max(float(w[-1]), 0.0)].copy()
        cond = float(w[-1] / w[0]) if w[0] > 0 else np.inf
        if rigid.shape[1] == 0 and cond <= max_condition:
            return F_tf, J, Kg, dg, symmetric_part(np.linalg.inv(C)), "", none
        note = (f"no finite tangent stiffness within the limit (condition number of the "
                f"tangent compliance {cond:.3g}, limit max_condition={max_condition:.3g}: "
                + (f"a singular pose, the tip cannot move to first order along "
                   f"{rigid.shape[1]} direction(s), rigid_directions" if rigid.shape[1] else
                   "a direction held only weakly") +
                "); the equilibrium and the tangent compliance are reported")
        return F_tf, J, Kg, dg, None, note, rigid


def _singular_tangent_note(T: np.ndarray, tf: str, lf: str) -> str:
    """The ``note`` when the tangent ``T`` of the result frame ``tf`` is singular although the
    equilibrium is stable: the CCT of ``tf`` carries the wrench into ``tf`` ([G] (32)), which
    for ``tf`` ≠ ``lf`` is not the load's own tangent (Newton's, positive definite)."""
    d = diagonal_scaling(T)
    cond = condition_number(d[:, None] * T * d)
    return (f"no tangent stiffness or compliance in {tf} axes: K − K_g + ∂g/∂q with the wrench "
            f"carried into {tf} axes (the CCT of that frame, [G] (32)) is singular (condition "
            f"number {cond:.3g}, scaled); the equilibrium is stable (its tangent with the load "
            f"in {lf} axes is positive definite): frame={lf!r} (--frame {lf}) gives the tangent "
            "stiffness of the load as given")


# long: validation of every input, the solve, and the result's fields
def static_equilibrium(robot: Robot, q, k_theta, wrench=None, *,
                       wrench_frame: Frame = WRENCH_FRAME, frame: Frame = "body",
                       space: Space | None = None, links=None, passive=(),
                       gravity: bool = False, q_start=None, tol: float = 1e-13,
                       max_iter: int = 50, max_condition: float = MAX_CONDITION) -> Equilibrium:
    """The nonlinear elastostatic equilibrium under ``wrench`` and the link weights.

    Parameters
    ----------
    robot, q, k_theta
        The robot, its commanded (unloaded) configuration ``q`` (nq, springs relaxed) and the
        joint stiffness ``K_θ`` (scalar, nv diagonal or (nv, nv); passive entries ignored).
    wrench
        ``F = [f; m]`` (se3) or the task force (translation / planar), in ``wrench_frame``.
    wrench_frame
        How the load moves with the arm: ``"world_aligned"`` (default) a **dead load**,
        ``"body"`` a **follower load**, ``"spatial"`` a wrench **fixed in space** (module
        docstring). Must be world_aligned outside se3.
    frame, space
        The frame of the results (``K``, ``J``, ``wrench``, ``tip_displacement``; default
        body) and the task space (default: the robot's ``default_space``).
    links, passive
        Flexible links (link → beam or 6×6, [G] Table III rows 2, 5, 6) and passive joints
        (names), as for :func:`stiffness_pin.flexible.vjm_stiffness`.
    gravity
        Count the link weights (``True``/``False``).
    q_start, tol, max_iter, max_condition
        Newton's start (a configuration of the robot; default ``q``), its relative tolerance on
        the residual, its step limit, and the condition limit of its tangent and of ``K``.

    Returns
    -------
    Equilibrium

    Raises
    ------
    ConvergenceError
        Newton did not converge (``iterations``, ``residual``).
    UnstableEquilibriumError
        The equilibrium found is not stable (buckled; ``smallest_eigenvalue``).
    InvalidInputError
        A bad input, named.
    """
    space = check_option("space", robot.default_space if space is None else space, SPACES)
    check_frame("frame", frame)
    wrench_frame = check_wrench_frame(wrench_frame, space)
    gravity = check_bool("gravity", gravity)
    max_condition = check_max_condition(max_condition)
    tol, max_iter = _check_newton(tol, max_iter)
    q = robot.check_configuration(q, "q")
    m = SPACE_DIM[space]
    F = np.zeros(m) if wrench is None else as_vector("wrench", wrench, m)
    Kt = as_stiffness_matrix("k_theta", k_theta, robot.nv)
    lf, tf, rows = task_frame(wrench_frame, space), task_frame(frame, space), SPACE_ROWS[space]
    arm = flexible_arm(robot, links, passive)
    K = arm.stiffness(Kt)
    q_ref = arm.augmented_configuration(q)
    d = np.zeros(arm.augmented.nv)
    if q_start is not None:
        d[arm.original_v] = pin.difference(robot.model, q,
                                           robot.check_configuration(q_start, "q_start"))
    qa, d, iterations, residual = _newton(arm, K, q_ref, d, F, lf, rows, gravity, tol,
                                          max_iter, max_condition)
    F_tf, J, Kg, dg, KC, note, rigid = _tangent_in_frame(arm, K, qa, F, lf, tf, space,
                                                         gravity, max_condition)
    M0, M1 = robot.tip_placement(q), arm.augmented.tip_placement(qa)
    return Equilibrium(
        K=KC, J=J, k_theta=Kt, k_g=Kg, k_gravity=dg, wrench=F_tf, q=arm.robot_configuration(qa),
        frame=tf, space=space, wrench_given=F, wrench_frame=wrench_frame,
        load=LOADS[wrench_frame] if space == "se3" else "dead", q_command=q, q_augmented=qa,
        joint_deflections=d[arm.original_v].copy(), link_deflections=arm.link_deflections(qa),
        joint_torques=(K @ d)[arm.original_v],
        tip_translation=M1.translation - M0.translation,
        tip_rotation=pin.log3(M1.rotation @ M0.rotation.T),
        tip_displacement=_displacement(M0, M1, tf, space, rows), k_augmented=K,
        coordinates=tuple(arm.coordinate_names), links=tuple(lk.name for lk in arm.links),
        passive=arm.passive, gravity=gravity, equation=_equation(arm, F, gravity),
        iterations=iterations, residual=residual, arm=arm, note=note,
        max_condition=max_condition, rigid_directions=rigid, tool=arm.tool,
        zero_length=arm.zero_length)
