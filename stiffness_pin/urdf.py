"""Reading and checking URDF files before Pinocchio sees them.

Neither Pinocchio's parser nor yourdfpy's ``validate()`` rejects every broken file: both accept
some files that describe no kinematic tree. :func:`check_urdf` checks the structure itself
(names, references, tree shape, joint axes and numbers) and raises :class:`RobotModelError`
saying what is wrong and where; yourdfpy then parses the same text, and Pinocchio builds the model
from it.
"""

from __future__ import annotations

import io
import math
import os
import tempfile
import xml.etree.ElementTree as ET
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

from .errors import RobotModelError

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


def _numbers(text: str | None, count: int, where: str, default: str) -> tuple[float, ...]:
    raw = (default if text is None else text).split()
    if len(raw) != count:
        raise RobotModelError(f"{where}: expected {count} numbers, got {text!r}")
    try:
        values = tuple(float(x) for x in raw)
    except ValueError:
        raise RobotModelError(f"{where}: expected numbers, got {text!r}") from None
    if not all(math.isfinite(v) for v in values):
        raise RobotModelError(f"{where}: numbers must be finite, got {text!r}")
    return values


def _scalar(text: str | None, where: str) -> float | None:
    if text is None:
        return None
    return _numbers(text, 1, where, "0")[0]


def check_urdf(text: str, source: str = "<string>") -> UrdfTree:
    """Check that ``text`` is a URDF describing one valid kinematic tree.

    Raises :class:`RobotModelError` naming ``source`` and the offending element for: text that is
    not XML, XML whose root is not ``<robot>``, missing or duplicate names, joints referring to
    unknown links, a link with two parents, cycles or several roots, unknown joint types, a
    floating joint, zero or non-finite axes, non-numeric origins, inverted limits, and a file
    without any movable joint.
    """
    root = _robot_element(text, source)
    links = _link_names(root, source)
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
    if not any(JOINT_TYPES[j.type] for j in joints.values()):
        raise RobotModelError(f"{source}: the robot has no movable joint")
    return UrdfTree(root.get("name") or "robot", links, joints, base, parent_joint, children)


def _robot_element(text: str, source: str) -> ET.Element:
    if not text.strip():
        raise RobotModelError(f"{source}: the file is empty")
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        raise RobotModelError(f"{source}: not valid XML ({exc})") from None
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
    return links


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
        for attr in ("effort", "velocity"):
            _scalar(lim.get(attr), f"{where} limit {attr}")
    if jtype in ("revolute", "prismatic"):
        if lim is None:
            raise RobotModelError(f"{where}: a {jtype} joint needs a <limit> element")
        lower = 0.0 if lower is None else lower
        upper = 0.0 if upper is None else upper
        if lower > upper:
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


def read_urdf(path: str | os.PathLike) -> str:
    """Read a URDF file's text, with clear errors for a missing or unreadable file."""
    p = Path(path)
    if not p.exists():
        raise RobotModelError(f"{p}: no such file")
    if p.is_dir():
        raise RobotModelError(f"{p}: is a directory, expected a URDF file")
    try:
        return p.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise RobotModelError(f"{p}: not a text file (not UTF-8), expected a URDF") from None
    except OSError as exc:
        raise RobotModelError(f"{p}: cannot be read ({exc.strerror})") from None


def parse_with_yourdfpy(text: str, source: str) -> None:
    """Let yourdfpy parse and validate the text (meshes are not loaded)."""
    import yourdfpy

    try:
        with _quiet_stderr():
            urdf = yourdfpy.URDF.load(
                io.BytesIO(text.encode("utf-8")), build_scene_graph=False,
                build_collision_scene_graph=False, load_meshes=False, load_collision_meshes=False,
            )
            valid = urdf.validate()
    except Exception as exc:  # yourdfpy raises many kinds; report them as one
        raise RobotModelError(f"{source}: yourdfpy cannot parse the URDF ({exc})") from None
    if not valid:
        raise RobotModelError(f"{source}: yourdfpy rejects the URDF (validate() failed)")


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
