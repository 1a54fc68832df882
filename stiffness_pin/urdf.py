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
"""

from __future__ import annotations

import math
import numbers
import os
import re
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


@dataclass(frozen=True)
class JointInfo:
    """One URDF joint as written in the file."""

    name: str
    type: str
    parent: str
    child: str
    axis: tuple[float, float, float]
    lower: float | None
    upper: float | None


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


def _numbers(text: str | None, count: int, where: str, default: str,
             bound: float = MAX_MAGNITUDE) -> tuple[float, ...]:
    """``count`` finite numbers of magnitude at most ``bound`` from an attribute's text."""
    raw = (default if text is None else text).split()
    if len(raw) != count:
        raise RobotModelError(f"{where}: expected {count} numbers, got {_cut(text)}")
    try:
        values = tuple(float(x) for x in raw)
    except ValueError:
        raise RobotModelError(f"{where}: expected numbers, got {_cut(text)}") from None
    if not all(math.isfinite(v) for v in values):
        raise RobotModelError(f"{where}: numbers must be finite, got {_cut(text)}")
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


def check_urdf(text: str, source: str = "<string>", *,
               max_joints: int | None = None) -> UrdfTree:
    """Check that ``text`` is a URDF describing one valid kinematic tree.

    Raises :class:`RobotModelError` naming ``source`` and the offending element for: text that is
    not XML, a DOCTYPE or ENTITY declaration, XML whose root is not ``<robot>``, an element with
    more than :data:`MAX_ATTRIBUTES` attributes, more than :data:`MAX_LINKS` links, missing or
    duplicate names, joints referring to unknown links, a link with two parents, cycles or
    several roots, unknown joint types, a floating joint, zero, huge or non-finite axes,
    non-numeric or huge origins, inverted limits, a negative, huge or non-finite mass or
    inertia, a file without any movable joint, and more than ``max_joints`` movable joints
    (default :func:`max_joints`). Limits at or beyond ±:data:`UNBOUNDED_LIMIT` are read as
    unbounded (files write ±1e16 for that).
    """
    root = _robot_element(text, source)
    links = _link_names(root, source)
    for el in root.findall("link"):
        _check_inertial(el, source)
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
    return UrdfTree(root.get("name") or "robot", links, joints, base, parent_joint, children)


def _robot_element(text: str, source: str) -> ET.Element:
    if not text.strip():
        raise RobotModelError(f"{source}: the file is empty")
    decl = _DECLARATION.search(text)
    if decl:
        raise RobotModelError(
            f"{source}: a <!{decl.group(1).upper()}> declaration is not accepted (entities would "
            "be expanded by one parser and not the other); remove it")
    try:
        root = ET.fromstring(text)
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


def _link_names(root: ET.Element, source: str) -> list[str]:
    links: list[str] = []
    for i, el in enumerate(root.findall("link")):
        name = el.get("name")
        if not name:
            raise RobotModelError(f"{source}: <link> number {i + 1} has no name")
        if name in links:
            raise RobotModelError(f"{source}: link {name!r} is defined twice")
        links.append(name)
    if not links:
        raise RobotModelError(f"{source}: not a URDF robot: it defines no <link>")
    if len(links) > MAX_LINKS:
        raise RobotModelError(
            f"{source}: {len(links)} links, more than the {MAX_LINKS} this loader accepts "
            "(Pinocchio's URDF parser fails on much deeper files)")
    return links


def _check_inertial(link: ET.Element, source: str) -> None:
    """``<inertial>``: a finite mass in [0, MAX_MAGNITUDE], finite moments with a
    non-negative diagonal (the full tensor is not required to be positive definite: shipped
    robot files violate that slightly, and the kinematic analysis does not use it)."""
    inertial = link.find("inertial")
    if inertial is None:
        return
    where = f"{source}: link {link.get('name')!r} inertial"
    mass = inertial.find("mass")
    if mass is not None:
        value = _numbers(mass.get("value"), 1, f"{where} mass", "0")[0]
        if value < 0:
            raise RobotModelError(f"{where} mass: must be non-negative, got {value:g}")
    origin = inertial.find("origin")
    if origin is not None:
        _numbers(origin.get("xyz"), 3, f"{where} origin xyz", "0 0 0")
        _numbers(origin.get("rpy"), 3, f"{where} origin rpy", "0 0 0")
    inertia = inertial.find("inertia")
    if inertia is None:
        return
    for attr in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"):
        value = _numbers(inertia.get(attr), 1, f"{where} inertia {attr}", "0")[0]
        if attr in ("ixx", "iyy", "izz") and value < -INERTIA_ROUNDOFF:
            raise RobotModelError(
                f"{where} inertia {attr}: a moment of inertia must be non-negative, got "
                f"{value:g}")


def _check_joint(el: ET.Element, i: int, source: str, link_set: set[str],
                 joints: dict[str, JointInfo], parent_joint: dict[str, str]) -> JointInfo:
    """One ``<joint>``: name, type, parent and child links, origin, axis and limits."""
    name = el.get("name")
    if not name:
        raise RobotModelError(f"{source}: <joint> number {i + 1} has no name")
    where = f"{source}: joint {name!r}"
    if name in joints:
        raise RobotModelError(f"{where} is defined twice")
    jtype = el.get("type")
    if jtype not in JOINT_TYPES:
        raise RobotModelError(
            f"{where}: unknown type {jtype!r} (expected one of {', '.join(JOINT_TYPES)})"
        )
    if jtype == "floating":
        raise RobotModelError(
            f"{where} is floating: a floating base is not a serial arm; "
            "fix the base (make the joint fixed) or remove it"
        )
    parent, child = _joint_links(el, where, link_set, parent_joint)
    origin = el.find("origin")
    if origin is not None:
        _numbers(origin.get("xyz"), 3, f"{where} origin xyz", "0 0 0")
        _numbers(origin.get("rpy"), 3, f"{where} origin rpy", "0 0 0")
    axis_el = el.find("axis")
    axis = _numbers(None if axis_el is None else axis_el.get("xyz"), 3, f"{where} axis", "1 0 0")
    if JOINT_TYPES[jtype] and math.hypot(*axis) < 1e-12:
        raise RobotModelError(f"{where}: axis {axis} is zero")
    if jtype == "planar":
        raise RobotModelError(
            f"{where} is planar (3 degrees of freedom, x, y and a rotation): not a serial-arm "
            "joint this package analyses; model it as two prismatic joints and a revolute one")
    lower, upper = _joint_limits(el, jtype, where)
    return JointInfo(name, jtype, parent, child, axis, lower, upper)


def _joint_links(el: ET.Element, where: str, link_set: set[str],
                 parent_joint: dict[str, str]) -> tuple[str, str]:
    p, c = el.find("parent"), el.find("child")
    parent = None if p is None else p.get("link")
    child = None if c is None else c.get("link")
    if not parent or not child:
        raise RobotModelError(f"{where}: needs <parent link=...> and <child link=...>")
    for role, lk in (("parent", parent), ("child", child)):
        if lk not in link_set:
            raise RobotModelError(f"{where}: {role} link {lk!r} is not defined")
    if parent == child:
        raise RobotModelError(f"{where}: parent and child are the same link {parent!r}")
    if child in parent_joint:
        raise RobotModelError(
            f"{where}: link {child!r} already has parent joint {parent_joint[child]!r} "
            "(a kinematic tree gives each link one parent)"
        )
    return parent, child


def _joint_limits(el: ET.Element, jtype: str, where: str) -> tuple[float | None, float | None]:
    lower = upper = None
    lim = el.find("limit")
    if lim is not None:
        lower = _scalar(lim.get("lower"), f"{where} limit lower")
        upper = _scalar(lim.get("upper"), f"{where} limit upper")
        lower = None if lower is not None and lower <= -UNBOUNDED_LIMIT else lower
        upper = None if upper is not None and upper >= UNBOUNDED_LIMIT else upper
        for attr in ("effort", "velocity"):
            _scalar(lim.get(attr), f"{where} limit {attr}")
    if jtype in ("revolute", "prismatic"):
        if lim is None:
            raise RobotModelError(f"{where}: a {jtype} joint needs a <limit> element")
        if lower is not None and upper is not None and lower > upper:
            raise RobotModelError(f"{where}: limit lower {lower} exceeds upper {upper}")
    return lower, upper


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
    try:
        value = int(text)
    except ValueError:
        value = 0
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
    """Send the C/C++ level stderr (Pinocchio's and urdfdom's dumps) to a temporary file."""
    try:
        fd = os.dup(2)
    except OSError:  # no stderr to redirect
        yield
        return
    with tempfile.TemporaryFile() as sink:
        os.dup2(sink.fileno(), 2)
        try:
            yield
        finally:
            os.dup2(fd, 2)
            os.close(fd)


def build_pinocchio_model(text: str, source: str):
    """Build a ``pin.Model`` from checked URDF text, keeping the parser's dumps quiet."""
    import pinocchio as pin

    try:
        with _quiet_stderr():
            return pin.buildModelFromXML(text)
    except Exception as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise RobotModelError(f"{source}: Pinocchio cannot build the model ({first})") from None
