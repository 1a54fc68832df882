# long: one concept, read together: the structure check, urdfdom's number grammar and the
# differential check of the model Pinocchio built
"""Reading and checking URDF files before Pinocchio sees them.

Pinocchio's parser accepts some files that describe no kinematic tree (and yourdfpy's
``validate()``, which the project no longer uses, rejects files the URDF specification allows, such
as a ``<limit>`` without ``lower``/``upper``). :func:`check_urdf` is the gate: it checks the
structure itself (names, references, tree shape, joint axes, numbers, masses and inertias) and
raises :class:`RobotModelError` saying what is wrong and where; Pinocchio then builds the model
from the same text.

Resource bounds, so that a tiny or hostile input cannot exhaust the machine: :func:`read_urdf`
reads regular files only (a FIFO, a device or a folder is refused before it is opened for
reading) and at most :data:`MAX_URDF_BYTES`; DOCTYPE and ENTITY declarations are refused (the
check and Pinocchio must read the same document); an element has at most
:data:`MAX_ATTRIBUTES` attributes, a file at most :data:`MAX_LINKS` links, and a robot at most
``max_joints`` movable joints (:func:`max_joints`, default :data:`MAX_JOINTS`, raised with the
environment variable ``STIFFNESS_PIN_MAX_JOINTS`` or ``load_robot(..., max_joints=...)``).

Numbers: the check reads exactly what urdfdom reads (measured on urdfdom 6 through Pinocchio 4,
``docs/reference/urdf.md``). urdfdom converts an attribute with ``strToDouble``: an
``std::istringstream`` in the classic locale, ``>> double``, and the whole text must be consumed.
So a number (:data:`URDF_NUMBER`) is: optional leading whitespace (space, tab, line feed, carriage
return, vertical tab, form feed), an optional sign, ASCII digits with an optional decimal point
(``5.``, ``.5``), an optional exponent (``1e3``, ``1E+3``), and nothing after it: no trailing
whitespace (``"2.275 "``), no underscore (``2_275``), no non-ASCII digit or space (full-width
digits, a no-break space), no ``inf``/``nan``/hexadecimal, and a value that rounds to a finite
double (``1e400`` is refused; ``1e-400`` reads as 0). A scalar attribute (``value``, ``ixx`` …
``izz``, ``lower``, ``upper``, ``effort``, ``velocity``, ``damping``, ``friction``, the
calibration, safety and mimic numbers) is one such number. A vector (``xyz``, ``rpy``, the axis)
is split at spaces only, empty pieces skipped, and must give exactly 3 numbers: a tab or a line
break between two numbers (``0&#9;0 1``) is not a separator, although it may lead a piece
(``0 &#9;0 1``). Literal tabs and line breaks inside an attribute are read as the tinyxml2
parser that urdfdom uses keeps them (XML's attribute normalisation, which Python's parser applies,
would make them spaces). Subnormal numbers (nonzero, below :data:`SMALLEST_NUMBER`) are refused.

urdfdom does not fail on every bad number: a link whose ``<inertial>`` it cannot read keeps a
partial or empty inertial (a massless link) and the model builds; a bad number in a joint fails
the whole model. The check therefore refuses what urdfdom would misread (an ``<inertial>`` without
``<mass value>``, an ``<inertia>`` without its six moments, a ``<limit>`` without ``effort`` and
``velocity``, an ``<axis>`` without ``xyz``: urdfdom reads (0, 0, 0)), and after Pinocchio has
built the model, :func:`check_built_model` compares what was built with what the check read
(each body's mass, centre of mass and inertia, each joint's placement, axis and limits) and raises
:class:`RobotModelError` naming the element on a mismatch. A model Pinocchio cannot build names
the first element urdfdom's log complains about (:func:`build_pinocchio_model`). Visual and
collision elements are not read by the check (urdfdom drops a bad one; the analysis uses neither).
Pinocchio names its root frame ``universe``: a link or joint of that name is refused.
"""

from __future__ import annotations

import math
import numbers
import os
import re
import sys
import tempfile
import xml.etree.ElementTree as ET
from contextlib import contextmanager
from dataclasses import dataclass, field

from .errors import InvalidInputError, RobotModelError
from .files import read_bounded

#: the largest URDF file read, in bytes (env ``STIFFNESS_PIN_MAX_URDF_BYTES`` raises it)
MAX_URDF_BYTES = 32 * 1024 * 1024
#: the default bound on the movable joints of a robot (env ``STIFFNESS_PIN_MAX_JOINTS``): the
#: memory of Pinocchio's ``Data`` grows as nv³ on a chain (about 340 MB at 128, 13.6 GB at 600);
#: the largest example-robot-data file, tiago_dual, has 101 movable joints (69 MB as a tree)
MAX_JOINTS = 128
#: a principal moment of inertia at least this negative (kg·m²) is refused; smaller negatives
#: are round-off of a zero moment (icub writes -5.42101e-20 = -2⁻⁶⁴)
INERTIA_ROUNDOFF = 1e-12
#: the most links in a file: beyond about 4000 nested links Pinocchio's URDF parser crashes
MAX_LINKS = 2000
#: the most attributes of one element (Pinocchio's XML parser is quadratic in them)
MAX_ATTRIBUTES = 256
#: the largest magnitude of a length, angle, axis component, mass or inertia entry
MAX_MAGNITUDE = 1e6
#: limits at or beyond this magnitude mean "unbounded" (files write ±1e16 for that)
UNBOUNDED_LIMIT = 1e6

_DECLARATION = re.compile(r"<!\s*(DOCTYPE|ENTITY)", re.IGNORECASE)

#: URDF joint types and whether they move.
JOINT_TYPES = {
    "revolute": True,
    "continuous": True,
    "prismatic": True,
    "fixed": False,
    "floating": True,
    "planar": True,
}


#: urdfdom's number (``strToDouble``: ``std::istringstream >> double`` in the classic locale, the
#: whole text consumed): leading C whitespace, a sign, ASCII digits, point, exponent; nothing after
URDF_NUMBER = re.compile(
    r"[ \t\n\v\f\r]*[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?", re.ASCII)
#: the whitespace that may lead a number (C ``isspace`` in the classic locale)
_C_SPACE = " \t\n\v\f\r"
#: a nonzero magnitude below this (the smallest normal double) is refused: subnormal numbers
#: reach LAPACK as denormals
SMALLEST_NUMBER = sys.float_info.min
_NON_FINITE = re.compile(r"[+-]?(?:inf(?:inity)?|nan)", re.IGNORECASE)


@dataclass(frozen=True)
class JointInfo:
    """One URDF joint as written in the file (numbers as urdfdom reads them)."""

    name: str
    type: str
    parent: str
    child: str
    axis: tuple[float, float, float]
    #: the position limits, ``None`` where unbounded (not given, or at or beyond
    #: ±:data:`UNBOUNDED_LIMIT`)
    lower: float | None
    upper: float | None
    #: the origin (parent link frame -> joint frame), m and rad (URDF rpy)
    xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)
    #: ``(lower, upper, effort, velocity)`` as urdfdom reads ``<limit>`` (a missing lower or
    #: upper is 0), ``None`` without a ``<limit>``
    limit: tuple[float, float, float, float] | None = None


@dataclass(frozen=True)
class InertialInfo:
    """One link's ``<inertial>`` as urdfdom reads it (SI units; the moments about the centre of
    mass in the axes of the inertial origin)."""

    mass: float
    xyz: tuple[float, float, float]
    rpy: tuple[float, float, float]
    #: ixx, ixy, ixz, iyy, iyz, izz
    inertia: tuple[float, float, float, float, float, float]


@dataclass
class UrdfTree:
    """The kinematic tree of a checked URDF."""

    name: str
    links: list[str]
    joints: dict[str, JointInfo]
    root: str
    #: child link -> joint that has it as child
    parent_joint: dict[str, str] = field(default_factory=dict)
    #: link -> child links
    children: dict[str, list[str]] = field(default_factory=dict)
    #: link -> its ``<inertial>`` (links without one are massless and absent)
    inertials: dict[str, InertialInfo] = field(default_factory=dict)

    def depth(self, link: str) -> int:
        d = 0
        while link in self.parent_joint:
            link = self.joints[self.parent_joint[link]].parent
            d += 1
        return d

    def chain_joints(self, link: str) -> list[str]:
        """Joint names from the root down to ``link``."""
        out = []
        while link in self.parent_joint:
            j = self.parent_joint[link]
            out.append(j)
            link = self.joints[j].parent
        return out[::-1]

    def leaves(self) -> list[str]:
        return [lk for lk in self.links if not self.children.get(lk)]


def _why_not_a_number(piece: str) -> str:
    """Why urdfdom does not read ``piece`` as a number, for messages."""
    body = piece.lstrip(_C_SPACE)
    if not body:
        return "an empty number"
    if body != body.rstrip(_C_SPACE):
        return "trailing whitespace after the number"
    if "_" in body:
        return "an underscore"
    odd = next((c for c in body if ord(c) > 127), None)
    if odd is not None:
        return f"the non-ASCII character U+{ord(odd):04X}"
    if any(c in body for c in _C_SPACE):
        return "whitespace inside a number (numbers are separated by spaces only)"
    if body.lower().startswith(("0x", "+0x", "-0x")):
        return "a hexadecimal number"
    return "expected ASCII digits with an optional sign, decimal point and exponent"


def _read_number(piece: str, where: str, text: str | None) -> float:
    """One urdfdom number (:data:`URDF_NUMBER`) as a finite, normal-or-zero float."""
    if _NON_FINITE.fullmatch(piece.strip()):
        raise RobotModelError(f"{where}: numbers must be finite, got {_cut(text)}")
    if not URDF_NUMBER.fullmatch(piece):
        raise RobotModelError(f"{where}: expected numbers, got {_cut(text)} "
                              f"({_why_not_a_number(piece)}: urdfdom does not read it)")
    value = float(piece.lstrip(_C_SPACE))
    if not math.isfinite(value):
        raise RobotModelError(f"{where}: numbers must be finite, got {_cut(text)} (beyond the "
                              "double range)")
    if value != 0 and abs(value) < SMALLEST_NUMBER:
        raise RobotModelError(f"{where}: {_cut(text)} is a subnormal number (nonzero, below "
                              f"{SMALLEST_NUMBER:.4g} in magnitude); write 0 or a normal number")
    return value


def _numbers(text: str | None, count: int, where: str, default: str,
             bound: float = MAX_MAGNITUDE) -> tuple[float, ...]:
    """``count`` numbers of magnitude at most ``bound`` from an attribute's text, read as urdfdom
    reads it: one number (``count == 1``), or pieces split at spaces (module docstring)."""
    raw = default if text is None else text
    pieces = [raw] if count == 1 else [x for x in raw.split(" ") if x != ""]
    if count == 1 and not raw.strip(_C_SPACE):
        pieces = []
    if len(pieces) != count:
        what = "a number" if count == 1 else f"{count} numbers"
        raise RobotModelError(f"{where}: expected {what}, got {_cut(text)}")
    values = tuple(_read_number(x, where, text) for x in pieces)
    if any(abs(v) > bound for v in values):
        raise RobotModelError(f"{where}: |value| must be at most {bound:g}, got {_cut(text)}")
    return values


def _scalar(text: str | None, where: str, bound: float = math.inf) -> float | None:
    if text is None:
        return None
    return _numbers(text, 1, where, "0", bound)[0]


def _cut(text: str | None, limit: int = 60) -> str:
    """``repr(text)`` cut to ``limit`` characters, for messages quoting file content."""
    shown = repr(text)
    return shown if len(shown) <= limit else shown[:limit - 1] + "…"


_TAG = re.compile(r"<!--.*?-->|<!\[CDATA\[.*?\]\]>|<\?.*?\?>"
                  r"|<[A-Za-z_:][^<>\"']*(?:(?:\"[^\"]*\"|'[^']*')[^<>\"']*)*/?>", re.S)
_QUOTED = re.compile(r"\"[^\"]*\"|'[^']*'")
_LITERAL_SPACE = {"\t": "&#9;", "\n": "&#10;", "\r": "&#13;"}


def _as_tinyxml_reads(text: str) -> str:
    """``text`` with the literal tabs and line breaks of attribute values written as character
    references, so that Python's XML parser keeps them as tinyxml2 (urdfdom's parser) does,
    instead of turning them into spaces (XML attribute-value normalisation)."""
    if "\t" not in text and "\n" not in text and "\r" not in text:
        return text

    def value(m: re.Match) -> str:
        v = m.group(0)
        return re.sub("[\t\n\r]", lambda c: _LITERAL_SPACE[c.group(0)], v) \
            if any(c in v for c in "\t\n\r") else v

    def tag(m: re.Match) -> str:
        t = m.group(0)
        if t.startswith(("<!", "<?")) or ("\t" not in t and "\n" not in t and "\r" not in t):
            return t
        return _QUOTED.sub(value, t)

    return _TAG.sub(tag, text)


def check_urdf(text: str, source: str = "<string>", *,
               max_joints: int | None = None) -> UrdfTree:
    """Check that ``text`` is a URDF describing one valid kinematic tree.

    Raises :class:`RobotModelError` naming ``source`` and the offending element for: text that is
    not XML, a DOCTYPE or ENTITY declaration, XML whose root is not ``<robot>``, an element with
    more than :data:`MAX_ATTRIBUTES` attributes, more than :data:`MAX_LINKS` links, missing or
    duplicate names, the name ``universe`` (Pinocchio's root frame), joints referring to unknown
    links, a link with two parents, cycles or several roots, unknown joint types, a floating
    joint, zero, huge or non-finite axes, a number urdfdom does not read (:data:`URDF_NUMBER`,
    module docstring) or a huge origin, inverted limits, a ``<limit>`` without effort or velocity,
    an incomplete ``<inertial>``, a negative, huge or non-finite mass or inertia, a file without
    any movable joint, and more than ``max_joints`` movable joints (default :func:`max_joints`).
    Limits at or beyond ±:data:`UNBOUNDED_LIMIT` are read as unbounded (files write ±1e16 for
    that). The tree returned carries the numbers as read, for :func:`check_built_model`.
    """
    root = _robot_element(text, source)
    links = _link_names(root, source)
    inertials = {}
    for el in root.findall("link"):
        inertial = _check_inertial(el, source)
        if inertial is not None:
            inertials[el.get("name")] = inertial
    link_set = set(links)
    joints: dict[str, JointInfo] = {}
    parent_joint: dict[str, str] = {}
    children: dict[str, list[str]] = {lk: [] for lk in links}
    for i, el in enumerate(root.findall("joint")):
        info = _check_joint(el, i, source, link_set, joints, parent_joint)
        joints[info.name] = info
        parent_joint[info.child] = info.name
        children[info.parent].append(info.child)
    base = _single_root(links, parent_joint, children, source)
    movable = sum(JOINT_TYPES[j.type] for j in joints.values())
    if not movable:
        raise RobotModelError(f"{source}: the robot has no movable joint")
    if max_joints is None:
        limit = _env_bound("STIFFNESS_PIN_MAX_JOINTS", MAX_JOINTS)
    elif (isinstance(max_joints, bool) or not isinstance(max_joints, numbers.Integral)
          or max_joints < 1):
        raise InvalidInputError(f"max_joints must be a positive integer; got {max_joints!r}")
    else:
        limit = int(max_joints)
    if movable > limit:
        raise RobotModelError(
            f"{source}: {movable} movable joints, more than the limit of {limit} (Pinocchio's "
            "data grows as the cube of the joint count); raise it with "
            f"STIFFNESS_PIN_MAX_JOINTS={movable} or load_robot(..., max_joints={movable})")
    return UrdfTree(root.get("name") or "robot", links, joints, base, parent_joint, children,
                    inertials)


def _robot_element(text: str, source: str) -> ET.Element:
    if not text.strip():
        raise RobotModelError(f"{source}: the file is empty")
    decl = _DECLARATION.search(text)
    if decl:
        raise RobotModelError(
            f"{source}: a <!{decl.group(1).upper()}> declaration is not accepted (entities would "
            "be expanded by one parser and not the other); remove it")
    try:
        root = ET.fromstring(_as_tinyxml_reads(text))
    except ET.ParseError as exc:
        raise RobotModelError(f"{source}: not valid XML ({exc})") from None
    except RecursionError:
        raise RobotModelError(f"{source}: the XML is nested too deeply") from None
    for el in root.iter():
        if len(el.attrib) > MAX_ATTRIBUTES:
            raise RobotModelError(
                f"{source}: element <{_cut(el.tag, 40)[1:-1]}> has {len(el.attrib)} attributes "
                f"(at most {MAX_ATTRIBUTES})")
    if root.tag != "robot":
        raise RobotModelError(
            f"{source}: not a URDF: the root element is <{root.tag}>, expected <robot>"
        )
    return root


#: the name of Pinocchio's root joint and frame: a link or joint of that name is ambiguous
ROOT_FRAME = "universe"


def _link_names(root: ET.Element, source: str) -> list[str]:
    links: list[str] = []
    seen: set[str] = set()
    for i, el in enumerate(root.findall("link")):
        name = el.get("name")
        if not name:
            raise RobotModelError(f"{source}: <link> number {i + 1} has no name")
        if name in seen:
            raise RobotModelError(f"{source}: link {_cut(name)} is defined twice")
        if name == ROOT_FRAME:
            raise RobotModelError(_root_name_message(source, "link"))
        links.append(name)
        seen.add(name)
    if not links:
        raise RobotModelError(f"{source}: not a URDF robot: it defines no <link>")
    if len(links) > MAX_LINKS:
        raise RobotModelError(
            f"{source}: {len(links)} links, more than the {MAX_LINKS} this loader accepts "
            "(Pinocchio's URDF parser fails on much deeper files)")
    return links


def _root_name_message(source: str, what: str) -> str:
    return (f"{source}: {what} '{ROOT_FRAME}': the name of Pinocchio's root frame (the model "
            f"would have two frames of that name); rename the {what}")


def _check_inertial(link: ET.Element, source: str) -> InertialInfo | None:
    """``<inertial>`` as urdfdom reads it: an origin, a ``<mass value>`` and an ``<inertia>``
    with its six moments (urdfdom drops or zeroes an incomplete one without failing: refused
    here); a finite mass in [0, MAX_MAGNITUDE], finite moments with a non-negative diagonal (the
    full tensor is not required to be positive definite: shipped robot files violate that
    slightly, and the kinematic analysis does not use it)."""
    inertial = link.find("inertial")
    if inertial is None:
        return None
    where = f"{source}: link {_cut(link.get('name'))} inertial"
    origin = inertial.find("origin")
    xyz = rpy = (0.0, 0.0, 0.0)
    if origin is not None:
        xyz = _numbers(origin.get("xyz"), 3, f"{where} origin xyz", "0 0 0")
        rpy = _numbers(origin.get("rpy"), 3, f"{where} origin rpy", "0 0 0")
    mass = inertial.find("mass")
    if mass is None or mass.get("value") is None:
        raise RobotModelError(
            f"{where}: needs <mass value=...> (urdfdom drops an inertial without it: a massless "
            "link)")
    value = _numbers(mass.get("value"), 1, f"{where} mass", "0")[0]
    if value < 0:
        raise RobotModelError(f"{where} mass: must be non-negative, got {value:g}")
    inertia = inertial.find("inertia")
    if inertia is None:
        raise RobotModelError(
            f"{where}: needs <inertia ixx=... ixy=... ixz=... iyy=... iyz=... izz=...> (urdfdom "
            "reads an inertial without it as zero moments)")
    moments = []
    for attr in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"):
        if inertia.get(attr) is None:
            raise RobotModelError(
                f"{where} inertia: {attr} is missing (urdfdom then reads all six moments as 0)")
        moment = _numbers(inertia.get(attr), 1, f"{where} inertia {attr}", "0")[0]
        if attr in ("ixx", "iyy", "izz") and moment < -INERTIA_ROUNDOFF:
            raise RobotModelError(
                f"{where} inertia {attr}: a moment of inertia must be non-negative, got "
                f"{moment:g}")
        moments.append(moment)
    return InertialInfo(value, xyz, rpy, tuple(moments))


def _check_joint(el: ET.Element, i: int, source: str, link_set: set[str],
                 joints: dict[str, JointInfo], parent_joint: dict[str, str]) -> JointInfo:
    """One ``<joint>``: name, type, parent and child links, origin, axis, limits and the other
    numbers urdfdom reads (dynamics, calibration, safety controller, mimic)."""
    name = el.get("name")
    if not name:
        raise RobotModelError(f"{source}: <joint> number {i + 1} has no name")
    where = f"{source}: joint {_cut(name)}"
    if name in joints:
        raise RobotModelError(f"{where} is defined twice")
    if name == ROOT_FRAME:
        raise RobotModelError(_root_name_message(source, "joint"))
    jtype = el.get("type")
    if jtype not in JOINT_TYPES:
        raise RobotModelError(
            f"{where}: unknown type {_cut(jtype)} (expected one of {', '.join(JOINT_TYPES)})"
        )
    if jtype == "floating":
        raise RobotModelError(
            f"{where} is floating: a floating base is not a serial arm; "
            "fix the base (make the joint fixed) or remove it"
        )
    parent, child = _joint_links(el, where, link_set, parent_joint)
    origin = el.find("origin")
    xyz = rpy = (0.0, 0.0, 0.0)
    if origin is not None:
        xyz = _numbers(origin.get("xyz"), 3, f"{where} origin xyz", "0 0 0")
        rpy = _numbers(origin.get("rpy"), 3, f"{where} origin rpy", "0 0 0")
    axis = (1.0, 0.0, 0.0)
    if JOINT_TYPES[jtype]:  # urdfdom reads no axis of a fixed joint
        axis_el = el.find("axis")
        if axis_el is not None and axis_el.get("xyz") is None:
            raise RobotModelError(f"{where} axis: <axis> without xyz (urdfdom reads the axis as "
                                  "(0, 0, 0)); write xyz=\"x y z\" or remove the element")
        axis = _numbers(None if axis_el is None else axis_el.get("xyz"), 3, f"{where} axis",
                        "1 0 0")
        if math.hypot(*axis) < 1e-12:
            raise RobotModelError(f"{where}: axis {axis} is zero")
    if jtype == "planar":
        raise RobotModelError(
            f"{where} is planar (3 degrees of freedom, x, y and a rotation): not a serial-arm "
            "joint this package analyses; model it as two prismatic joints and a revolute one")
    lower, upper, limit = _joint_limits(el, jtype, where)
    _joint_extras(el, where)
    return JointInfo(name, jtype, parent, child, axis, lower, upper, xyz, rpy, limit)


def _joint_links(el: ET.Element, where: str, link_set: set[str],
                 parent_joint: dict[str, str]) -> tuple[str, str]:
    p, c = el.find("parent"), el.find("child")
    parent = None if p is None else p.get("link")
    child = None if c is None else c.get("link")
    if not parent or not child:
        raise RobotModelError(f"{where}: needs <parent link=...> and <child link=...>")
    for role, lk in (("parent", parent), ("child", child)):
        if lk not in link_set:
            raise RobotModelError(f"{where}: {role} link {_cut(lk)} is not defined")
    if parent == child:
        raise RobotModelError(f"{where}: parent and child are the same link {_cut(parent)}")
    if child in parent_joint:
        raise RobotModelError(
            f"{where}: link {_cut(child)} already has parent joint {_cut(parent_joint[child])} "
            "(a kinematic tree gives each link one parent)"
        )
    return parent, child


def _joint_limits(el: ET.Element, jtype: str, where: str):
    """``(lower, upper, limit)``: the bounds (``None`` where unbounded) and the ``<limit>`` as
    urdfdom reads it (``(lower, upper, effort, velocity)``, a missing bound is 0), or ``None``."""
    lower = upper = None
    limit = None
    lim = el.find("limit")
    if lim is not None:
        lower = _scalar(lim.get("lower"), f"{where} limit lower")
        upper = _scalar(lim.get("upper"), f"{where} limit upper")
        values = []
        for attr in ("effort", "velocity"):
            if lim.get(attr) is None:
                raise RobotModelError(f"{where} limit: {attr} is missing (urdfdom requires "
                                      "effort and velocity in a <limit>)")
            values.append(_scalar(lim.get(attr), f"{where} limit {attr}"))
        limit = (0.0 if lower is None else lower, 0.0 if upper is None else upper, *values)
        lower = None if lower is not None and lower <= -UNBOUNDED_LIMIT else lower
        upper = None if upper is not None and upper >= UNBOUNDED_LIMIT else upper
    if jtype in ("revolute", "prismatic"):
        if lim is None:
            raise RobotModelError(f"{where}: a {jtype} joint needs a <limit> element")
        if lower is not None and upper is not None and lower > upper:
            raise RobotModelError(f"{where}: limit lower {lower} exceeds upper {upper}")
    return lower, upper, limit


#: the other numbers of a joint urdfdom reads: element -> (attributes, required attributes);
#: a bad one fails the whole model, so the check names it first
_JOINT_EXTRAS = {
    "dynamics": (("damping", "friction"), ()),
    "calibration": (("rising", "falling"), ()),
    "safety_controller": (("soft_lower_limit", "soft_upper_limit", "k_position", "k_velocity"),
                          ("k_velocity",)),
    "mimic": (("multiplier", "offset"), ()),
}


def _joint_extras(el: ET.Element, where: str) -> None:
    for tag, (attrs, required) in _JOINT_EXTRAS.items():
        sub = el.find(tag)
        if sub is None:
            continue
        for attr in required:
            if sub.get(attr) is None:
                raise RobotModelError(f"{where} {tag}: {attr} is missing (urdfdom requires it)")
        for attr in attrs:
            _scalar(sub.get(attr), f"{where} {tag} {attr}")
        if tag == "dynamics" and sub.get("damping") is None and sub.get("friction") is None:
            raise RobotModelError(f"{where} dynamics: needs damping or friction (urdfdom "
                                  "refuses an empty <dynamics>)")
        if tag == "mimic" and not sub.get("joint"):
            raise RobotModelError(f"{where} mimic: needs joint=... (urdfdom requires it)")


def _single_root(links: list[str], parent_joint: dict[str, str],
                 children: dict[str, list[str]], source: str) -> str:
    """The one root link; every link must be reachable from it (else a cycle elsewhere)."""
    roots = [lk for lk in links if lk not in parent_joint]
    if len(roots) != 1:
        if not roots:
            raise RobotModelError(f"{source}: the joints form a cycle: no root link")
        raise RobotModelError(
            f"{source}: several root links {roots}: the links do not form one tree"
        )
    seen, stack = set(), [roots[0]]
    while stack:
        lk = stack.pop()
        seen.add(lk)
        stack.extend(children[lk])
    if seen != set(links):
        raise RobotModelError(
            f"{source}: links {sorted(set(links) - seen)} form a cycle unreachable from the root"
        )
    return roots[0]


def max_urdf_bytes() -> int:
    """The bound of :func:`read_urdf`: ``STIFFNESS_PIN_MAX_URDF_BYTES``, else
    :data:`MAX_URDF_BYTES`."""
    return _env_bound("STIFFNESS_PIN_MAX_URDF_BYTES", MAX_URDF_BYTES)


def max_joints() -> int:
    """The default bound on movable joints: ``STIFFNESS_PIN_MAX_JOINTS`` or :data:`MAX_JOINTS`."""
    return _env_bound("STIFFNESS_PIN_MAX_JOINTS", MAX_JOINTS)


def _env_bound(variable: str, default: int) -> int:
    text = os.environ.get(variable)
    if text is None or not text.strip():
        return default
    value = int(text) if re.fullmatch(r"\s*[0-9]+\s*", text, re.ASCII) else 0
    if value < 1:
        raise RobotModelError(f"{variable} must be a positive integer, got {_cut(text)}")
    return value


def read_urdf(path: str | os.PathLike) -> str:
    """Read a URDF file's text: a regular file (symlinks followed) of at most
    :func:`max_urdf_bytes` bytes, UTF-8 (:func:`stiffness_pin.files.read_bounded`)."""
    return read_bounded(path, max_bytes=max_urdf_bytes(), error=RobotModelError,
                        label=_cut(str(path), 200)[1:-1], expected="a URDF file",
                        limit_hint=" (set STIFFNESS_PIN_MAX_URDF_BYTES to raise it)")

@contextmanager
def _quiet_stderr():
    """Send the C/C++ level stderr (Pinocchio's and urdfdom's dumps) to a temporary file; yields
    a function that returns what was written there (urdfdom's log)."""
    try:
        fd = os.dup(2)
    except OSError:  # no stderr to redirect
        yield lambda: ""
        return
    with tempfile.TemporaryFile() as sink:
        def log() -> str:
            sink.flush()
            sink.seek(0)
            return sink.read(64 * 1024).decode("utf-8", "replace")

        os.dup2(sink.fileno(), 2)
        try:
            yield log
        finally:
            os.dup2(fd, 2)
            os.close(fd)


#: urdfdom's log lines that name no element (the consequence of an earlier line)
_GENERIC_LOG = ("joint xml is not initialized correctly", "failed to build tree",
                "does not contain a valid urdf model")
_LOG_ELEMENT = re.compile(r"\b(joint|link|material)\s*\[([^\]]*)\]", re.IGNORECASE)


def first_log_error(log: str) -> str | None:
    """The first element urdfdom's log complains about, in one line: ``joint 'j': what (why)``."""
    errors = []
    for line in log.splitlines():
        line = line.strip()
        if line.startswith("Error:"):
            text = " ".join(line[len("Error:"):].split())
            if text and not any(g in text.lower() for g in _GENERIC_LOG):
                errors.append(text)
    if not errors:
        return None
    named = next((e for e in errors if _LOG_ELEMENT.search(e)), None)
    if named is None:
        return _cut(errors[0], 200)[1:-1]
    m = _LOG_ELEMENT.search(named)
    element = f"{m.group(1).lower()} {_cut(m.group(2))}"
    detail = errors[0] if errors[0] != named else named
    return f"{element}: {_cut(detail, 200)[1:-1]}"


def build_pinocchio_model(text: str, source: str, tree: UrdfTree | None = None):
    """Build a ``pin.Model`` from URDF text, keeping the parser's dumps quiet, and compare it
    with the check's reading (:func:`check_built_model`; ``tree`` is :func:`check_urdf`'s result,
    checked here when not given). A model Pinocchio cannot build raises
    :class:`RobotModelError` naming the first element urdfdom's log complains about."""
    import pinocchio as pin

    if tree is None:
        tree = check_urdf(text, source)
    with _quiet_stderr() as log:
        try:
            model = pin.buildModelFromXML(text)
        except Exception as exc:
            first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
            where = first_log_error(log())
            raise RobotModelError(
                f"{source}: Pinocchio cannot build the model"
                + (f": {where}" if where else f" ({_cut(first, 200)[1:-1]})")) from None
    check_built_model(model, tree, source)
    return model


#: the relative tolerance of the differential check (Pinocchio composes and converts the same
#: numbers: its round-off is about 1e-16 of the scale)
BUILT_RTOL = 1e-9


def _differs(a, b, scale: float | None = None) -> bool:
    import numpy as np

    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if scale is None:
        scale = max(float(np.max(np.abs(a), initial=0.0)), float(np.max(np.abs(b), initial=0.0)))
    return bool(np.max(np.abs(a - b), initial=0.0) > BUILT_RTOL * max(scale, 1.0e-300)) \
        or not bool(np.all(np.isfinite(b)))


def _shown_numbers(values) -> str:
    return "(" + ", ".join(f"{float(v):.9g}" for v in values) + ")"


def check_built_model(model, tree: UrdfTree, source: str) -> None:
    """Compare the Pinocchio ``model`` built from a URDF with the check's reading ``tree``.

    Each joint's placement (the origin, relative to its parent link's frame), axis and limits
    (lower and upper of revolute and prismatic joints, effort and velocity where a ``<limit>``
    is given), and each link's mass, centre of mass and rotational inertia (about the centre of
    mass, in the link frame) must agree to :data:`BUILT_RTOL` of their scale; a mismatch, or a
    link or joint without its frame, raises :class:`RobotModelError` naming the element and the
    attribute: a number urdfdom read differently (the check would otherwise analyse one model and
    report another).
    """
    import pinocchio as pin

    data = model.createData()
    q = pin.neutral(model)
    pin.framesForwardKinematics(model, data, q)
    frames, placements = list(model.frames), list(data.oMf)
    body: dict[str, int] = {}
    joint_frame: dict[str, int] = {}
    for i, f in enumerate(frames):
        if i == 0:
            continue
        if f.type == pin.FrameType.BODY:
            body.setdefault(f.name, i)
        elif f.type in (pin.FrameType.JOINT, pin.FrameType.FIXED_JOINT):
            joint_frame.setdefault(f.name, i)
    for name in tree.links:
        if name not in body:
            raise RobotModelError(f"{source}: link {_cut(name)}: Pinocchio built no frame for it")
    for name in tree.joints:
        if name not in joint_frame:
            raise RobotModelError(
                f"{source}: joint {_cut(name)}: Pinocchio built no frame for it")
    joint_ids = {model.names[i]: i for i in range(1, model.njoints)}
    for j in tree.joints.values():
        _compare_joint(model, placements, q, j, body, joint_frame, joint_ids, source)
    _compare_inertias(model, frames, tree, body, joint_frame, joint_ids, source)


def _compare_joint(model, oMf, q, j: JointInfo, body, joint_frame, joint_ids, source) -> None:
    import numpy as np
    import pinocchio as pin

    where = f"{source}: joint {_cut(j.name)}"
    parent, frame = oMf[body[j.parent]], oMf[joint_frame[j.name]]
    local = parent.actInv(frame)
    expected = pin.SE3(pin.rpy.rpyToMatrix(*j.rpy), np.array(j.xyz))
    # the placement is composed from world placements: round-off of their size, at least 1 m
    size = max(1.0, float(np.linalg.norm(parent.translation)),
               float(np.linalg.norm(frame.translation)))
    if _differs(expected.translation, local.translation, size):
        raise RobotModelError(
            f"{where} origin xyz: the check read {_shown_numbers(j.xyz)}, Pinocchio built "
            f"{_shown_numbers(local.translation)} (urdfdom read the file differently)")
    if _differs(expected.rotation, local.rotation, 1.0):
        raise RobotModelError(
            f"{where} origin rpy: the check read {_shown_numbers(j.rpy)}, Pinocchio built "
            f"{_shown_numbers(pin.rpy.matrixToRpy(local.rotation))} (urdfdom read the file "
            "differently)")
    if not JOINT_TYPES[j.type]:
        return
    jid = joint_ids.get(j.name)
    if jid is None:
        raise RobotModelError(f"{where}: Pinocchio built no movable joint for it")
    jm = model.joints[jid]
    jd = jm.createData()
    jm.calc(jd, q[jm.idx_q:jm.idx_q + jm.nq])
    S = np.asarray(jd.S).reshape(6, -1)[:, 0]
    axis = np.array(j.axis) / np.linalg.norm(j.axis)
    built = S[:3] if j.type == "prismatic" else S[3:]
    other = S[3:] if j.type == "prismatic" else S[:3]
    if _differs(axis, built, 1.0) or _differs(np.zeros(3), other, 1.0):
        raise RobotModelError(
            f"{where} axis: the check read {_shown_numbers(j.axis)}, Pinocchio built the "
            f"{'translation' if j.type == 'prismatic' else 'rotation'} axis "
            f"{_shown_numbers(built)} (urdfdom read the file differently)")
    if j.limit is None:
        return
    lower, upper, effort, velocity = j.limit
    checks = [("effort", effort, model.effortLimit[jm.idx_v]),
              ("velocity", velocity, model.velocityLimit[jm.idx_v])]
    if jm.nq == 1:
        checks[:0] = [("lower", lower, model.lowerPositionLimit[jm.idx_q]),
                      ("upper", upper, model.upperPositionLimit[jm.idx_q])]
    for attr, read, built_value in checks:
        if _differs(read, built_value):
            raise RobotModelError(
                f"{where} limit {attr}: the check read {read:.9g}, Pinocchio built "
                f"{float(built_value):.9g} (urdfdom read the file differently)")


def _spatial_inertia(info: InertialInfo | None):
    """The 6×6 spatial inertia of a link's ``<inertial>`` in the link frame."""
    import numpy as np
    import pinocchio as pin

    if info is None:
        return np.zeros((6, 6))
    ixx, ixy, ixz, iyy, iyz, izz = info.inertia
    I_local = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    R = pin.rpy.rpyToMatrix(*info.rpy)
    m, c = info.mass, np.array(info.xyz)
    C = pin.skew(c)
    M = np.zeros((6, 6))  # [[m I, -m ĉ], [m ĉ, I_c - m ĉ ĉ]], as Pinocchio's Inertia.matrix()
    M[:3, :3] = m * np.eye(3)
    M[:3, 3:] = -m * C
    M[3:, :3] = m * C
    M[3:, 3:] = R @ I_local @ R.T - m * C @ C
    return M


def _inertia_parts(M):
    """``(mass, mass × centre of mass, rotational inertia about the frame's origin)`` of a 6×6
    spatial inertia ``[[m I, -m ĉ], [m ĉ, I_o]]``."""
    import numpy as np

    S = M[3:, :3]
    return M[0, 0], np.array([S[2, 1], S[0, 2], S[1, 0]]), M[3:, 3:]


def _compare_inertias(model, frames, tree: UrdfTree, body, joint_frame, joint_ids,
                      source) -> None:
    """Each link's inertia: the root's on its body frame, a fixed joint's child on the joint's
    frame, a movable joint's child in ``model.inertias`` less the fixed children merged into it."""
    import numpy as np

    merged: dict[int, np.ndarray] = {}
    for i, f in enumerate(frames):
        if i and f.name in tree.joints and joint_frame.get(f.name) == i \
                and not JOINT_TYPES[tree.joints[f.name].type]:
            merged[f.parentJoint] = merged.get(f.parentJoint, 0) + \
                f.placement.act(f.inertia).matrix()
    for link in tree.links:
        joint = tree.parent_joint.get(link)
        if joint is None:
            built = frames[body[link]].inertia.matrix()
            scale_of = built
        elif not JOINT_TYPES[tree.joints[joint].type]:
            built = frames[joint_frame[joint]].inertia.matrix()
            scale_of = built
        else:
            jid = joint_ids[joint]
            total = model.inertias[jid].matrix()
            built = total - merged.get(jid, 0)
            scale_of = total
        expected = _spatial_inertia(tree.inertials.get(link))
        scale = max(float(np.max(np.abs(scale_of))), float(np.max(np.abs(expected))))
        (m0, h0, I0), (m1, h1, I1) = _inertia_parts(expected), _inertia_parts(built)
        info = tree.inertials.get(link)
        where = f"{source}: link {_cut(link)} inertial"
        if _differs(m0, m1, scale):
            raise RobotModelError(
                f"{where} mass: the check read {m0:.9g} kg, Pinocchio built {m1:.9g} kg "
                "(urdfdom read the <inertial> differently)")
        if _differs(h0, h1, scale):
            c = np.asarray(h1) / m1 if m1 else np.zeros(3)
            raise RobotModelError(
                f"{where} origin xyz: the check read the centre of mass "
                f"{_shown_numbers(info.xyz if info else (0, 0, 0))}, Pinocchio built "
                f"{_shown_numbers(c)} (urdfdom read the <inertial> differently)")
        if _differs(I0, I1, scale):
            raise RobotModelError(
                f"{where} inertia: the check read ixx..izz "
                f"{_shown_numbers(info.inertia if info else (0,) * 6)} (origin rpy "
                f"{_shown_numbers(info.rpy if info else (0, 0, 0))}), Pinocchio built other "
                "moments (urdfdom read the <inertial> differently)")
