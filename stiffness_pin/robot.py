# long: the Robot and its loading (URDF file, catalog, example-robot-data) are one piece
"""The :class:`Robot` wrapper: a Pinocchio model and data, a tip frame and a default configuration.

``load_robot`` accepts a built-in name (see :mod:`stiffness_pin.robot_catalog`), the short name
of any URDF example-robot-data ships (``erd:<package>/<stem>``) or a URDF path. A path
is checked by :func:`stiffness_pin.urdf.check_urdf` (the gate, with its resource bounds), then
built by Pinocchio from the same text. The analysis follows the chain from the root to the tip:
movable joints off that chain (grippers, other branches) are locked at their neutral value, as
are the joints named in ``lock``; ``tcp=`` adds a tool frame at an offset from the tip.

The default configuration of a URDF robot (:func:`default_configuration`) is the middle of the
joint limits when J is well conditioned there (cond(J) ≤ :data:`Q0_MAX_CONDITION`, in every task
space the arm can serve), else the nearest well-conditioned configuration to it, found by a
deterministic coordinate descent; ``robot.q0_source`` says which.
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from .errors import InvalidInputError, RobotModelError
from .options import SPACE_ROWS, SPACES
from .robot_catalog import ERD_PREFIX, CatalogEntry, catalog_entry, erd_robot
from .urdf import (
    JOINT_TYPES,
    UNBOUNDED_LIMIT,
    UrdfTree,
    build_pinocchio_model,
    check_urdf,
    read_urdf,
)
from .validation import as_float_array, as_vector, check_finite, check_option, quoted

#: cond(J) up to which the middle of the joint limits is the default configuration of a URDF
Q0_MAX_CONDITION = 100.0


@dataclass(frozen=True)
class Joint:
    """A movable joint of the (reduced) model, in velocity order."""

    name: str
    type: str
    idx_q: int
    nq: int
    idx_v: int
    nv: int
    #: limits on the joint coordinate (angle or displacement); ±inf where unbounded
    lower: float
    upper: float
    #: why the joint counts as unbounded although it is not continuous ("" otherwise)
    limit_note: str = ""


_FRAME_PREFERENCE = (pin.FrameType.BODY, pin.FrameType.OP_FRAME, pin.FrameType.FIXED_JOINT,
                     pin.FrameType.JOINT)


class Robot:
    """A serial robot: Pinocchio ``model``/``data``, the ``tip`` frame and ``q0``, immutable.

    Configurations are Pinocchio configurations (length ``nq``); velocities, Jacobian columns and
    joint stiffness matrices are in velocity coordinates (length ``nv``). The two differ for
    continuous joints (``nq = nv + 1`` per joint: cos/sin).

    A robot is complete when it is built: assigning an attribute raises ``AttributeError``, the
    arrays ``q0`` and ``nominal_stiffness`` are read-only, and :meth:`with_tcp` and
    :meth:`with_q0` return new robots. ``data`` is Pinocchio's workspace (written by every
    computation, as Pinocchio's algorithms do); ``model`` is the description, not to be edited.

    Parameters
    ----------
    name:
        The robot's name (messages, reports).
    model:
        The Pinocchio model of the analysed chain (already reduced: no locked joint left).
    tip:
        The frame whose stiffness is studied (a link, preferred over a joint frame of that name).
    q0:
        The default configuration (``nq``); ``None``: Pinocchio's neutral configuration.
    source:
        Where the description came from (a path), for messages.
    locked:
        The joints locked when the chain was reduced, ``name -> value``.
    nominal_stiffness:
        Demonstration joint stiffness, one value per velocity coordinate, or ``None``.
    default_space:
        The task space this robot serves (``space=None`` of every function), one of
        :data:`stiffness_pin.options.SPACES`.
    tcp:
        A tool offset from ``tip`` (see :func:`tcp_placement`): the robot's tip becomes a new
        frame ``<tip>_tcp`` of a copy of ``model`` at that offset. ``None``: no tool offset.
    q0_source:
        How ``q0`` was chosen (printed by the command line); default ``"neutral"`` or
        ``"given"``.
    build_recipe:
        The :func:`build_robot` arguments that rebuild this model (URDF text, name, source, tip,
        lock, ...), so that processes on other machines build it instead of receiving a pickled
        one; ``None`` for a model assembled in Python.

    Raises
    ------
    RobotModelError
        An unknown tip frame.
    InvalidInputError
        A ``q0``, ``tcp``, ``nominal_stiffness`` or ``default_space`` that does not fit.
    """

    def __init__(self, name: str, model: pin.Model, tip: str, q0: np.ndarray | None = None,
                 *, source: str = "", locked: Mapping[str, float] | None = None,
                 nominal_stiffness: np.ndarray | None = None, default_space: str = "se3",
                 tcp=None, q0_source: str | None = None, build_recipe: dict | None = None):
        set_ = self._set
        check_option("default_space", default_space, SPACES)
        if _frame_id(model, tip) is None:
            raise RobotModelError(f"{name}: unknown tip frame {quoted(tip)}")
        offset = None if tcp is None else tcp_placement(tcp)
        #: the model and frame the tool offset is measured from (``with_tcp`` starts again there)
        set_("_link_model", model)
        set_("_link_tip", tip)
        if offset is not None:
            model = model.copy()
            tip = _add_tool_frame(model, tip, offset)
        set_("name", str(name))
        set_("model", model)
        set_("data", model.createData())
        set_("source", str(source))
        set_("_locked", {str(k): float(v) for k, v in (locked or {}).items()})
        set_("default_space", default_space)
        set_("tip", tip)
        set_("tip_id", _frame_id(model, tip))
        set_("joints", tuple(_movable_joints(model)))
        set_("_tcp", offset)
        set_("_build_recipe", None if build_recipe is None else dict(build_recipe))
        set_("q0", _frozen(self.neutral() if q0 is None else self.check_configuration(q0, "q0")))
        set_("q0_source", ("neutral" if q0 is None else "given") if q0_source is None
             else str(q0_source))
        set_("nominal_stiffness", None if nominal_stiffness is None else _frozen(
            check_finite("nominal_stiffness", as_float_array("nominal_stiffness",
                                                             nominal_stiffness))))

    # -- immutability ----------------------------------------------------------------------
    def _set(self, name: str, value) -> None:
        object.__setattr__(self, name, value)

    def __setattr__(self, name: str, value) -> None:
        raise AttributeError(
            f"a Robot is immutable: cannot set {name!r} (robot.with_tcp(...) and "
            "robot.with_q0(...) return new robots)")

    def __delattr__(self, name: str) -> None:
        raise AttributeError(f"a Robot is immutable: cannot delete {name!r}")

    def __setstate__(self, state: dict) -> None:  # unpickling: the arrays stay read-only
        self.__dict__.update(state)
        for key in ("q0", "nominal_stiffness"):
            if state.get(key) is not None:
                self.__dict__[key] = _frozen(state[key])

    def _evolve(self, **changes) -> Robot:
        """A copy with some of the description's attributes changed and its own ``data``."""
        new = object.__new__(Robot)
        state = dict(self.__dict__)
        state.update(changes)
        state["data"] = state["model"].createData()
        for key in ("q0", "nominal_stiffness"):
            if state[key] is not None:
                state[key] = _frozen(state[key])
        new.__dict__.update(state)
        return new

    @property
    def tcp(self) -> pin.SE3 | None:
        """The tool offset from the URDF tip (``tcp=`` of :func:`load_robot`), ``None``: none."""
        return None if self._tcp is None else self._tcp.copy()

    @property
    def locked(self) -> dict[str, float]:
        """The joints locked when the chain was reduced, ``name -> value`` (a copy)."""
        return dict(self._locked)

    @property
    def build_recipe(self) -> dict | None:
        """The :func:`build_robot` arguments that rebuild this model, or ``None`` (a copy)."""
        return None if self._build_recipe is None else dict(self._build_recipe)

    def with_tcp(self, tcp) -> Robot:
        """The same robot with the tool offset ``tcp`` from the URDF tip (``None``: no tool).

        The offset replaces any offset this robot has (it is measured from the tip link, not
        from the present tool frame): ``tcp`` is ``(x, y, z)`` or ``(x, y, z, roll, pitch,
        yaw)`` in m and rad in the tip frame (URDF rpy), or a ``pin.SE3``. ``q0`` and the other
        attributes are kept.

        Returns
        -------
        Robot
            A new robot; this one is unchanged.

        Raises
        ------
        InvalidInputError
            A ``tcp`` that is not 3 or 6 finite numbers nor a ``pin.SE3``.
        """
        offset = None if tcp is None else tcp_placement(tcp)
        recipe = self.build_recipe
        if recipe is not None:
            recipe["tcp"] = offset
        return Robot(self.name, self._link_model, self._link_tip, self.q0, source=self.source,
                     locked=self._locked, nominal_stiffness=self.nominal_stiffness,
                     default_space=self.default_space, tcp=offset, q0_source=self.q0_source,
                     build_recipe=recipe)

    def with_q0(self, q0) -> Robot:
        """The same robot with the default configuration ``q0`` (``nq`` entries).

        Returns
        -------
        Robot
            A new robot whose ``q0_source`` is ``"given"``; this one is unchanged.

        Raises
        ------
        InvalidInputError
            A ``q0`` of the wrong length or not finite.
        """
        return self._evolve(q0=self.check_configuration(q0, "q0"), q0_source="given")

    # -- sizes and names -------------------------------------------------------------------
    @property
    def nq(self) -> int:
        return self.model.nq

    @property
    def nv(self) -> int:
        return self.model.nv

    @property
    def joint_names(self) -> list[str]:
        """Movable joint names in velocity order."""
        return [j.name for j in self.joints]

    def __repr__(self) -> str:
        return f"Robot({self.name!r}, nq={self.nq}, nv={self.nv}, tip={self.tip!r})"

    # -- configurations --------------------------------------------------------------------
    def neutral(self) -> np.ndarray:
        return pin.neutral(self.model).copy()

    def check_configuration(self, q, name: str = "q") -> np.ndarray:
        """Return ``q`` as a finite float vector of length ``nq``, or raise naming ``name``."""
        arr = as_float_array(name, q)
        # a finite sum implies finite entries (NaN and ±inf propagate): a cheap hot-path test
        if arr.shape == (self.nq,) and math.isfinite(arr.sum()):
            return arr.copy()
        if arr.ndim != 1 or arr.shape[0] != self.nq:
            extra = ""
            if arr.ndim == 1 and arr.shape[0] == self.nv != self.nq:
                extra = (" (that is nv: this robot has continuous joints; convert joint angles"
                         " with Robot.configuration_from_theta)")
            raise InvalidInputError(
                f"{name} must be a configuration vector of length nq={self.nq} for "
                f"{self.name}; got shape {arr.shape}{extra}"
            )
        return check_finite(name, arr.copy())

    def configuration_from_theta(self, theta) -> np.ndarray:
        """Map joint coordinates ``theta`` (one per velocity coordinate) to a configuration ``q``.

        ``q = integrate(neutral, theta)``: the identity for revolute and prismatic joints,
        ``[cos θ, sin θ]`` for continuous ones.

        Raises
        ------
        InvalidInputError
            ``theta`` not a finite vector of length ``nv``.
        """
        arr = as_float_array("theta", theta)
        if arr.ndim != 1 or arr.shape[0] != self.nv:
            raise InvalidInputError(
                f"theta must be a vector of length nv={self.nv}; got shape {arr.shape}"
            )
        check_finite("theta", arr)
        return pin.integrate(self.model, pin.neutral(self.model), arr)

    def theta_from_configuration(self, q) -> np.ndarray:
        """The inverse of :meth:`configuration_from_theta` (continuous angles in (-π, π])."""
        q = self.check_configuration(q)
        return pin.difference(self.model, pin.neutral(self.model), q)

    def angle_limits(self) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper limits per velocity coordinate (±π for continuous joints)."""
        lo = np.empty(self.nv)
        hi = np.empty(self.nv)
        for j in self.joints:
            lo[j.idx_v:j.idx_v + j.nv] = j.lower
            hi[j.idx_v:j.idx_v + j.nv] = j.upper
        return lo, hi

    def random_configuration(self, rng: np.random.Generator | int | None = None) -> np.ndarray:
        """A configuration drawn uniformly inside the joint limits (continuous: uniform angle)."""
        rng = np.random.default_rng(rng)
        lo, hi = self.angle_limits()
        lo = np.where(np.isfinite(lo), lo, -np.pi)
        hi = np.where(np.isfinite(hi), hi, np.pi)
        return self.configuration_from_theta(rng.uniform(lo, hi))

    # -- geometry --------------------------------------------------------------------------
    def tip_placement(self, q) -> pin.SE3:
        """The tip frame's placement in the world, ``oMf``."""
        q = self.check_configuration(q)
        pin.framesForwardKinematics(self.model, self.data, q)
        return self.data.oMf[self.tip_id].copy()

    def tip_position(self, q) -> np.ndarray:
        return self.tip_placement(q).translation.copy()


def _frozen(arr: np.ndarray) -> np.ndarray:
    """A read-only float copy of ``arr`` (a robot's arrays are part of its description)."""
    out = np.array(arr, dtype=float)
    out.flags.writeable = False
    return out


def _frame_id(model: pin.Model, name: str) -> int | None:
    """The frame called ``name``, preferring link (BODY) frames over joint frames."""
    matches = [i for i, f in enumerate(model.frames) if f.name == name]
    if not matches:
        return None
    order = {t: k for k, t in enumerate(_FRAME_PREFERENCE)}
    return min(matches, key=lambda i: order.get(model.frames[i].type, len(order)))


def _movable_joints(model: pin.Model) -> list[Joint]:
    joints = []
    for i in range(1, model.njoints):
        jm = model.joints[i]
        if jm.nv == 0:
            continue
        kind = jm.shortname()
        note = ""
        if jm.nq == jm.nv:
            lo = float(model.lowerPositionLimit[jm.idx_q])
            hi = float(model.upperPositionLimit[jm.idx_q])
            if lo >= hi:
                note = (f"limits lower = upper = {lo:g} in the URDF (or not given): "
                        "read as unbounded")
                lo, hi = -np.inf, np.inf
            lo = -np.inf if not lo > -UNBOUNDED_LIMIT else lo
            hi = np.inf if not hi < UNBOUNDED_LIMIT else hi
        else:  # continuous (cos/sin) joints: the angle is unbounded
            lo, hi = -np.inf, np.inf
        joints.append(Joint(model.names[i], kind, jm.idx_q, jm.nq, jm.idx_v, jm.nv, lo, hi,
                            note))
    return joints


def candidate_tips(tree: UrdfTree) -> dict[str, int]:
    """The leaf links that can be a tip, each with the number of movable joints on its chain.

    A candidate is a leaf link with at least one movable joint between the root and it; the
    mapping is in the file's link order.
    """
    out = {}
    for leaf in tree.leaves():
        count = sum(JOINT_TYPES[tree.joints[j].type] for j in tree.chain_joints(leaf))
        if count:
            out[leaf] = count
    return out


#: link names of an arm's flange or gripper frame, and of links that are not one (the suggestion)
_TOOL_WORDS = ("gripper", "tool", "tcp", "flange", "endpoint", "end_effector", "ee_link", "hand")
#: a joint (or its child link) of a gripper or hand, cut off the chain of an arm's tip
_FINGER_WORDS = ("finger", "thumb", "knuckle", "gripper", "index", "middle", "ring", "pinky",
                 "little", "hand_")
#: the movable joints an arm keeps once its fingers are cut (fewer: the chain is a finger)
_MIN_ARM_JOINTS = 3
_NOT_TOOL_WORDS = ("finger", "camera", "sensor", "visual", "range", "accelerometer", "imu",
                   "laser", "display", "knuckle", "thumb")


def _mimic_joints(text: str) -> set[str]:
    """The joints of the (checked) URDF ``text`` that have a ``<mimic>`` element."""
    import xml.etree.ElementTree as ET  # the text passed check_urdf: bounded, no entities

    root = ET.fromstring(text)
    return {j.get("name") for j in root.iter("joint") if j.find("mimic") is not None}


def suggested_tip(tree: UrdfTree, text: str) -> tuple[str, int]:
    """The tip to suggest for a branched tree: the arm's flange or gripper frame, and the
    movable joints on its chain.

    For each candidate tip (:func:`candidate_tips`) the trailing finger joints of its chain
    (prismatic or mimic joints, or joints named for a finger or a gripper, and the fixed joints
    of finger parts: mimic, or named for a finger) are cut off when at least
    :data:`_MIN_ARM_JOINTS` movable joints stay: the candidate becomes the link they hang from
    (the gripper's base; the fingers are then off the chain and locked, as every off-chain
    joint). A hand's fingers stay whole. The suggestion has the most movable joints left, then
    a name of a flange or gripper frame (``gripper``, ``tool``, ``tcp``, ``flange``, ...; not
    ``finger``, ``camera``, ``sensor``, ...), then no fingers cut, then the file's order.
    """
    mimic = _mimic_joints(text)

    def finger(j: str) -> bool:
        info = tree.joints[j]
        names = (j.lower(), info.child.lower())
        if not JOINT_TYPES[info.type]:  # a fixed finger part (a mimic joint written fixed)
            return j in mimic or any(w in n for w in ("finger", "thumb", "knuckle")
                                     for n in names)
        return (info.type == "prismatic" or j in mimic
                or any(w in n for w in _FINGER_WORDS for n in names))

    best, best_key = None, None
    for order, leaf in enumerate(candidate_tips(tree)):
        chain = tree.chain_joints(leaf)
        movable = [j for j in chain if JOINT_TYPES[tree.joints[j].type]]
        k = len(chain)
        while k > 0 and finger(chain[k - 1]):
            k -= 1
        kept = sum(JOINT_TYPES[tree.joints[j].type] for j in chain[:k])
        if k == len(chain) or kept < _MIN_ARM_JOINTS:  # nothing cut, or a hand's finger
            k, kept = len(chain), len(movable)
        cut = len(movable) - kept
        tip = tree.joints[chain[k]].parent if k < len(chain) else leaf
        name = tip.lower()
        words = ((any(w in name for w in _TOOL_WORDS)
                  and not any(w in name for w in _NOT_TOOL_WORDS))
                 - any(w in name for w in _NOT_TOOL_WORDS))
        key = (len(movable) - cut, words, cut == 0, -order)
        if best_key is None or key > best_key:
            best, best_key = (tip, len(movable) - cut), key
    if best is None:
        raise RobotModelError(f"{tree.name}: no link with a movable joint on its chain")
    return best


def default_tip(tree: UrdfTree) -> str | None:
    """The tip of a chain (a tree with a single candidate tip); ``None`` for a branched tree."""
    tips = candidate_tips(tree)
    return next(iter(tips)) if len(tips) == 1 else None


def candidates_message(tree: UrdfTree, source: str) -> str:
    """One line: the tree is branched, choose a tip with ``--tip``, the candidates and counts."""
    tips = candidate_tips(tree)
    listed = ", ".join(f"{name} ({n})" for name, n in tips.items())
    return (f"{source}: a branched tree with {len(tips)} candidate tips: choose one with "
            f"--tip NAME (leaf link, movable joints on its chain: {listed})")


def _default_tip(tree: UrdfTree, source: str) -> str:
    tip = default_tip(tree)
    if tip is None:
        raise RobotModelError(candidates_message(tree, source))
    return tip


def build_robot(text: str, *, name: str, source: str, tip: str | None = None,
                lock: Iterable[str] | Mapping[str, float] = (), theta0=None,
                nominal_stiffness=None, default_space: str = "se3", tcp=None,
                max_joints: int | None = None) -> Robot:
    """Build a :class:`Robot` from URDF ``text`` (checked by :func:`check_urdf`, then Pinocchio).

    ``theta0`` (joint coordinates, one per velocity coordinate; ``robot.q0`` is the configuration
    they give) defaults to :func:`default_configuration`; ``source`` names the text in error
    messages. The model is reduced to the chain ending at ``tip``; ``tcp`` (see
    :func:`load_robot`) adds a tool frame there; ``max_joints`` bounds the movable joints of the
    file (default :func:`stiffness_pin.urdf.max_joints`).
    """
    tree = check_urdf(text, source, max_joints=max_joints)
    full = build_pinocchio_model(text, source, tree)
    if tip is None:
        tip = _default_tip(tree, source)
    fid = _frame_id(full, tip)
    if fid is None:
        raise RobotModelError(
            f"{source}: unknown tip {quoted(tip)}; links are: {', '.join(tree.links)}"
        )
    lock_values = dict(lock) if isinstance(lock, Mapping) else {n: None for n in lock}
    movable = {full.names[i]: i for i in range(1, full.njoints) if full.joints[i].nv > 0}
    for jn in lock_values:
        if jn not in movable:
            known = ", ".join(movable) or "none"
            raise RobotModelError(
                f"{source}: cannot lock {quoted(jn)}: not a movable joint (movable joints: "
                f"{known})"
            )
    on_chain = set()
    j = full.frames[fid].parentJoint
    while j > 0:
        on_chain.add(j)
        j = full.parents[j]
    off_chain = [n for n, i in movable.items() if i not in on_chain]
    for n in off_chain:
        lock_values.setdefault(n, None)
    if len(lock_values) == len(movable):
        raise RobotModelError(
            f"{source}: no movable joint left between the root and tip {tip!r} once "
            f"{', '.join(lock_values)} are locked"
        )
    q_ref = pin.neutral(full)
    for jn, val in lock_values.items():
        if val is None:
            continue
        jm = full.joints[movable[jn]]
        if jm.nq != 1:
            raise RobotModelError(f"{source}: cannot lock {quoted(jn)} at a value: not a 1-dof "
                                  "joint")
        q_ref[jm.idx_q] = float(val)
    locked = {}
    for jn in lock_values:
        jm = full.joints[movable[jn]]
        locked[jn] = float(q_ref[jm.idx_q]) if jm.nq == 1 else 0.0
    model = _reduced_model(full, [movable[n] for n in lock_values], q_ref)
    offset = None if tcp is None else tcp_placement(tcp)
    recipe = {"text": text, "name": name, "source": source, "tip": tip,
              "lock": dict(lock_values), "default_space": default_space, "tcp": offset,
              "max_joints": max_joints}
    robot = Robot(name, model, tip, None, source=source, locked=locked,
                  nominal_stiffness=nominal_stiffness, default_space=default_space, tcp=offset,
                  build_recipe=recipe)
    if theta0 is not None:
        return robot.with_q0(robot.configuration_from_theta(theta0))
    q0, how = default_configuration(robot)
    return robot._evolve(q0=q0, q0_source=how)


def _reduced_model(full: pin.Model, joint_ids: list[int], q_ref: np.ndarray) -> pin.Model:
    """``pin.buildReducedModel`` with the locked joints; frames sharing a name (a joint and a
    link both called ``LF_HAA``) are renamed around the call, which looks frames up by name."""
    if not joint_ids:
        return full
    names = [f.name for f in full.frames]
    clash = {n for n in names if names.count(n) > 1}
    marker = "\x1f"
    for i, f in enumerate(full.frames):
        if f.name in clash and f.type != pin.FrameType.JOINT:
            f.name = f"{f.name}{marker}{int(f.type)}"
            full.frames[i] = f
    model = pin.buildReducedModel(full, joint_ids, q_ref)
    for i, f in enumerate(model.frames):
        if marker in f.name:
            f.name = f.name.split(marker)[0]
            model.frames[i] = f
    return model


def tcp_placement(tcp) -> pin.SE3:
    """The tool offset ``tcp``: a ``pin.SE3``, or ``(x, y, z)`` / ``(x, y, z, roll, pitch,
    yaw)`` in m and rad (rotation ``Rz(yaw) Ry(pitch) Rx(roll)``, the URDF's rpy), in the tip
    frame."""
    if isinstance(tcp, pin.SE3):
        return tcp.copy()
    arr = as_float_array("tcp", tcp)
    if arr.ndim != 1 or arr.shape[0] not in (3, 6):
        raise InvalidInputError(
            f"tcp must be x,y,z or x,y,z,roll,pitch,yaw (m, rad); got shape {arr.shape}")
    arr = as_vector("tcp", arr, arr.shape[0])
    if np.abs(arr).max() > 1e6:
        raise InvalidInputError("tcp: |value| must be at most 1e6 (m, rad)")
    rpy = arr[3:] if arr.shape[0] == 6 else np.zeros(3)
    return pin.SE3(pin.rpy.rpyToMatrix(*rpy), arr[:3].copy())


def _add_tool_frame(model: pin.Model, tip: str, offset: pin.SE3) -> str:
    """Add an OP_FRAME ``<tip>_tcp`` at ``offset`` from the tip frame; returns its name."""
    fid = _frame_id(model, tip)
    parent = model.frames[fid]
    name = f"{tip}_tcp"
    while any(f.name == name for f in model.frames):
        name += "_"
    model.addFrame(pin.Frame(name, parent.parentJoint, fid, parent.placement * offset,
                             pin.FrameType.OP_FRAME))
    return name


def default_configuration(robot: Robot) -> tuple[np.ndarray, str]:
    """The documented default ``q0`` of a URDF robot and how it was chosen.

    The condition number is that of the task Jacobian (body frame) in each space where the arm
    can have a finite stiffness (:func:`q0_spaces`): the robot's default space when it has
    enough joints, and the largest of se3 (6 rows, nv ≥ 6) and translation (3 rows, nv ≥ 3);
    the largest bounds every smaller space of world-axis rows (the rows of a wide J are a
    subset: their singular values interlace), so q0 is well conditioned on whatever
    ``--space`` is asked.

    q0 is the middle of the joint limits (0 for unbounded joints) when cond(J) there is at most
    :data:`Q0_MAX_CONDITION`. Otherwise it is the nearest well-conditioned configuration to the
    middle found by a deterministic local search (:func:`_nearest_well_conditioned`): a
    coordinate descent from the middle, each step moving one joint by a small step (0.05 rad,
    or 2.5 % of a prismatic joint's range) in the direction that gives the best-conditioned J,
    the step doubling when no move improves, until cond(J) ≤ :data:`Q0_MAX_CONDITION`. No
    random draw: the same robot always gets the same q0.
    """
    lo, hi = robot.angle_limits()
    bounded = np.isfinite(lo) & np.isfinite(hi)
    middle = np.zeros(robot.nv)
    middle[bounded] = 0.5 * (lo[bounded] + hi[bounded])
    q_mid = robot.configuration_from_theta(middle)
    spaces = q0_spaces(robot)
    cond_mid = _task_condition(robot, q_mid, spaces)
    where = "/".join(spaces)
    if cond_mid <= Q0_MAX_CONDITION:
        return q_mid, f"middle of the joint limits, cond(J) = {cond_mid:.4g} ({where})"
    theta, cond, steps = _nearest_well_conditioned(robot, middle, spaces)
    if not cond < cond_mid:
        return q_mid, f"middle of the joint limits, cond(J) = {cond_mid:.4g} ({where})"
    moved = np.linalg.norm(theta - middle)
    reached = ("the nearest well-conditioned configuration" if cond <= Q0_MAX_CONDITION
               else "the best-conditioned configuration reached")
    return robot.configuration_from_theta(theta), (
        f"{reached} to the middle of the joint limits (cond(J) = {cond_mid:.4g} there): a "
        f"deterministic coordinate descent from the middle, one joint per step towards the "
        f"best-conditioned J, {steps} steps, |Δθ| = {moved:.3g}; cond(J) = {cond:.4g} ({where})")


#: the joint step of the q0 search (rad; prismatic joints: this fraction of the range, at most)
Q0_STEP = 0.05
Q0_STEP_FRACTION = 0.025
#: the steps of the search (each of 2 nv condition numbers), and the step doublings it allows
Q0_MAX_STEPS = 400
Q0_MAX_DOUBLINGS = 6


def q0_spaces(robot: Robot) -> tuple[str, ...]:
    """The task spaces whose Jacobian the default q0 must keep well conditioned (see
    :func:`default_configuration`)."""
    rows = {s: np.arange(6)[SPACE_ROWS[s]].size for s in SPACES}
    out = [robot.default_space] if rows[robot.default_space] <= robot.nv else []
    largest = "se3" if robot.nv >= 6 else "translation" if robot.nv >= 3 else None
    if largest is not None and largest not in out:
        out.append(largest)
    return tuple(out) or (robot.default_space,)


def _nearest_well_conditioned(robot: Robot, theta: np.ndarray,
                              spaces: tuple[str, ...]) -> tuple[np.ndarray, float, int]:
    """The coordinate descent of :func:`default_configuration` from ``theta`` (joint
    coordinates): ``(theta, cond, steps)`` at the first configuration with cond(J) ≤
    :data:`Q0_MAX_CONDITION`, else the best reached."""
    lo, hi = robot.angle_limits()
    span = np.where(np.isfinite(hi - lo), hi - lo, np.inf)
    base = np.minimum(Q0_STEP, Q0_STEP_FRACTION * span)
    base = np.where(base > 0, base, Q0_STEP)
    theta = np.array(theta, dtype=float)
    cond = _task_condition(robot, robot.configuration_from_theta(theta), spaces)
    scale, steps = 1.0, 0
    while steps < Q0_MAX_STEPS and cond > Q0_MAX_CONDITION:
        best, best_cond = None, cond
        for j in range(robot.nv):
            for sign in (1.0, -1.0):
                trial = theta.copy()
                trial[j] = np.clip(trial[j] + sign * scale * base[j], lo[j], hi[j])
                if trial[j] == theta[j]:
                    continue
                c = _task_condition(robot, robot.configuration_from_theta(trial), spaces)
                if c < best_cond:
                    best, best_cond = trial, c
        if best is None:
            if scale >= 2.0 ** Q0_MAX_DOUBLINGS:
                break
            scale *= 2.0
            continue
        theta, cond, steps = best, best_cond, steps + 1
    return theta, cond, steps


def _task_condition(robot: Robot, q: np.ndarray, spaces: tuple[str, ...] | None = None) -> float:
    """The largest cond(J) (2-norm) over the task rows of ``spaces`` (default: the robot's
    default space) in the body frame (world-aligned off se3)."""
    from .screening import condition_number  # scipy: only where a q0 is chosen

    # the task frame of kinematics.task_frame("body", space): body on se3, world_aligned off it
    # (robot.py does not import kinematics, which imports robot)
    out = 0.0
    for space in spaces or (robot.default_space,):
        rf = pin.LOCAL if space == "se3" else pin.LOCAL_WORLD_ALIGNED
        J = pin.computeFrameJacobian(robot.model, robot.data, q, robot.tip_id,
                                     rf).reshape(6, robot.nv)
        out = max(out, condition_number(J[SPACE_ROWS[space]]))
    return out


def _from_entry(entry: CatalogEntry, tip: str | None, lock, *, tcp=None,
                max_joints: int | None = None) -> Robot:
    path = entry.path()
    text = read_urdf(path)
    lock_all = dict.fromkeys(entry.lock)
    lock_all.update(lock if isinstance(lock, Mapping) else dict.fromkeys(lock))
    as_listed = tip is None and not lock  # the catalog's chain: its theta0 fit
    robot = build_robot(text, name=entry.name, source=str(path),
                        tip=entry.tip if tip is None else tip, lock=lock_all,
                        theta0=entry.theta0 if as_listed else None,
                        default_space=entry.space, tcp=tcp, max_joints=max_joints)
    if robot.nv == entry.dof:
        return robot._evolve(q0=robot.configuration_from_theta(entry.theta0),
                             nominal_stiffness=entry.nominal_stiffness, q0_source="q0")
    # extra joints locked or another tip: keep the catalog values of the remaining joints
    keep = [i for i, n in enumerate(_catalog_joint_names(entry)) if n in robot.joint_names]
    if len(keep) == robot.nv:
        return robot._evolve(
            q0=robot.configuration_from_theta(np.asarray(entry.theta0)[keep]),
            nominal_stiffness=np.asarray(entry.nominal_stiffness)[keep], q0_source="q0")
    return robot


def _catalog_joint_names(entry: CatalogEntry) -> list[str]:
    """Velocity-ordered joint names of a catalog robot as the catalog defines it."""
    return load_robot(entry.name).joint_names


def load_robot(source: str | os.PathLike, tip: str | None = None,
               lock: Iterable[str] | Mapping[str, float] = (), *, tcp=None,
               max_joints: int | None = None) -> Robot:
    """Load a robot from a built-in name, an example-robot-data name or a URDF path.

    Parameters
    ----------
    source:
        A catalog name (``"ur5"``, ``"panda"``, ``"two-link"``, … see :func:`catalog`), the short
        name of any URDF example-robot-data ships (``"erd:talos/talos_left_arm"``, see
        :func:`erd_robots`) or the path of a URDF file.
    tip:
        The frame (link) whose stiffness is studied. Default: the catalog's tip, or for a file
        the tip of a chain (the only leaf link with a movable joint on its chain from the root;
        a branched tree raises an error listing the candidate tips).
    lock:
        Joint names to lock at their neutral value, or a mapping ``name -> value``.
    tcp:
        A tool offset from the tip, ``(x, y, z)`` or ``(x, y, z, roll, pitch, yaw)`` in m and rad
        in the tip frame (URDF rpy), or a ``pin.SE3``: the robot's tip becomes a new frame
        ``<tip>_tcp`` there, without editing the URDF.
    max_joints:
        The most movable joints accepted (default 100, or the environment variable
        ``STIFFNESS_PIN_MAX_JOINTS``): Pinocchio's data grows as the cube of the joint count.

    Raises
    ------
    RobotModelError
        Missing, unreadable, non-regular or oversized file, not XML, a DOCTYPE/ENTITY
        declaration, not a URDF, no movable joint, too many joints, a floating or planar joint,
        an invalid tree, bad numbers, masses or inertias, unknown tip or locked joint, a branched
        tree without a tip, an unknown catalog or ``erd:`` name.
    InvalidInputError
        A ``tcp`` that is not 3 or 6 finite numbers.
    """
    if isinstance(lock, str):
        lock = (lock,)
    name, path, entry = resolve_source(source)
    if entry is not None:
        return _from_entry(entry, tip, lock, tcp=tcp, max_joints=max_joints)
    text = read_urdf(path)
    return build_robot(text, name=name, source=str(path), tip=tip, lock=lock, tcp=tcp,
                       max_joints=max_joints)


def resolve_source(source: str | os.PathLike) -> tuple[str, Path, CatalogEntry | None]:
    """``(name, URDF path, catalog entry or None)`` of a catalog name, ``erd:`` name or path."""
    src = str(source)
    if src.startswith(ERD_PREFIX):
        erd = erd_robot(src)
        return Path(erd.relative).stem, erd.path(), None
    path = Path(src)
    looks_like_path = path.suffix.lower() in (".urdf", ".xml") or os.sep in src or path.exists()
    if not looks_like_path:
        entry = catalog_entry(src)
        return entry.name, entry.path(), entry
    return path.stem, path, None


@dataclass(frozen=True)
class RobotTree:
    """A robot's whole kinematic tree, before a tip is chosen (see :func:`load_tree`)."""

    name: str
    #: the URDF path
    source: str
    tree: UrdfTree
    text: str
    #: the catalog's tip, or the tip of a chain; ``None`` for a branched tree
    tip: str | None

    @property
    def root(self) -> str:
        return self.tree.root

    @property
    def movable_joints(self) -> list[str]:
        """The movable joints of the whole tree, in the file's order."""
        return [n for n, j in self.tree.joints.items() if JOINT_TYPES[j.type]]

    @property
    def candidate_tips(self) -> dict[str, int]:
        """Leaf link -> movable joints on its chain from the root (see :func:`candidate_tips`)."""
        return candidate_tips(self.tree)

    @property
    def suggested_tip(self) -> tuple[str, int]:
        """The arm's flange or gripper frame and its movable joints (:func:`suggested_tip`)."""
        return suggested_tip(self.tree, self.text)

    def whole_robot(self) -> Robot:
        """The whole model (no joint locked) as a :class:`Robot` whose tip is the root link."""
        model = build_pinocchio_model(self.text, self.source, self.tree)
        return Robot(self.name, model, self.root, source=self.source)


def load_tree(source: str | os.PathLike) -> RobotTree:
    """The checked kinematic tree of ``source`` (as :func:`load_robot` accepts), no tip chosen."""
    name, path, entry = resolve_source(source)
    text = read_urdf(path)
    tree = check_urdf(text, str(path))
    tip = entry.tip if entry is not None else default_tip(tree)
    return RobotTree(name, str(path), tree, text, tip)
