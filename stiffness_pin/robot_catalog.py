"""The built-in robots: serial arms from example-robot-data and the project's own ``robots/``.

example-robot-data 6.x ships URDF files only, under its distribution's
``cmeel.prefix/share/example-robot-data/robots/``; the project's files ship inside the package
as ``stiffness_pin.robots`` (the top-level ``robots/`` folder of the repository, found by
:func:`project_robots_dir`).

Besides the curated :data:`CATALOG`, every URDF that example-robot-data ships has a short name
(:func:`erd_robots`): ``erd:<package>/<file stem>``, where ``<package>`` is the top folder with
its ``_description`` or ``_data`` suffix removed, e.g. ``erd:talos/talos_left_arm`` for
``talos_data/robots/talos_left_arm.urdf`` or ``erd:ur/ur5_robot``. The folder path itself
(``erd:talos_data/robots/talos_left_arm.urdf``) is accepted too.

Each entry names its tip frame, the joints it locks, default joint coordinates ``theta0``
(one per velocity coordinate; chosen away from singularities and checked by the tests)
and a *nominal* joint stiffness. The nominal stiffnesses are round, order-of-magnitude values for
harmonic-drive arms of each size class, for demonstrations only: they are not identified values
of any real robot. The two-link arm uses ``K1 = diag(10, 20)`` of [G] Sec. VI-A, (61).

[G]: "A Geometric Framework for Stiffness Mappings of Compliant Robotic Systems on the Special
Euclidean Group"; [P]: "Primer Regulated and Oriented Modeling and Parameter Tuning for Stiffness
Modeling in Robotics" (docs/conventions.md).
"""

from __future__ import annotations

import difflib
import functools
import importlib.metadata
import importlib.resources
from dataclasses import dataclass
from pathlib import Path

from .errors import RobotModelError


@dataclass(frozen=True)
class CatalogEntry:
    """One built-in robot."""

    name: str
    #: where the URDF lives: ``"erd:<path>"`` inside example-robot-data, ``"project:<file>"``
    source: str
    tip: str
    description: str
    theta0: tuple[float, ...]
    #: nominal joint stiffness (N·m/rad or N/m), one value per velocity coordinate
    nominal_stiffness: tuple[float, ...]
    lock: tuple[str, ...] = ()
    #: task space used by default in studies of this robot
    space: str = "se3"

    @property
    def dof(self) -> int:
        return len(self.theta0)

    def path(self) -> Path:
        kind, _, rel = self.source.partition(":")
        if kind == "erd":
            return example_robot_data_dir() / rel
        return project_robots_dir() / rel


def example_robot_data_dir() -> Path:
    """The ``robots/`` folder of the installed example-robot-data distribution."""
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        raise RobotModelError(
            "example-robot-data is not installed (pip install 'example-robot-data>=6')"
        ) from None
    return Path(str(dist.locate_file("cmeel.prefix/share/example-robot-data/robots")))


def project_robots_dir() -> Path:
    """The project's ``robots/`` folder, found the same way from a checkout and from a wheel.

    ``pyproject.toml`` maps the package ``stiffness_pin.robots`` to the repository's top-level
    ``robots/`` folder (the layout of the docs' development page): an installed wheel holds it as
    that package (``tests/test_robot.py`` builds and installs one), a development install maps it
    there. Code run from a source checkout whose ``stiffness_pin`` is not the installed one (a
    command started in the repository next to a regular install) finds the package missing and
    takes the checkout's ``robots/`` beside ``pyproject.toml`` (tested by
    ``tests/test_robot.py`` from a subprocess in the checkout).

    Raises
    ------
    RobotModelError
        Neither the package nor a checkout's ``robots/`` folder is there.
    """
    try:
        return Path(str(importlib.resources.files("stiffness_pin.robots")))
    except ModuleNotFoundError:
        checkout = Path(__file__).resolve().parent.parent
        if (checkout / "pyproject.toml").is_file() and (checkout / "robots").is_dir():
            return checkout / "robots"
    raise RobotModelError(
        "the project's robot files (package stiffness_pin.robots) are not installed: install "
        "stiffness-pin (pip install -e . in a source checkout)")


_UR_Q0 = (0.0, -1.2, 1.5, -1.9, -1.5708, 0.3)

CATALOG: dict[str, CatalogEntry] = {
    e.name: e
    for e in [
        CatalogEntry("ur3", "erd:ur_description/urdf/ur3_robot.urdf", "tool0",
                     "Universal Robots UR3, 6-dof", _UR_Q0,
                     (2.0e4, 2.0e4, 1.0e4, 4.0e3, 4.0e3, 4.0e3)),
        CatalogEntry("ur5", "erd:ur_description/urdf/ur5_robot.urdf", "tool0",
                     "Universal Robots UR5, 6-dof", _UR_Q0,
                     (1.0e5, 1.0e5, 5.0e4, 2.0e4, 2.0e4, 2.0e4)),
        CatalogEntry("ur10", "erd:ur_description/urdf/ur10_robot.urdf", "tool0",
                     "Universal Robots UR10, 6-dof", _UR_Q0,
                     (3.0e5, 3.0e5, 1.5e5, 5.0e4, 5.0e4, 5.0e4)),
        CatalogEntry("panda", "erd:panda_description/urdf/panda.urdf", "panda_hand_tcp",
                     "Franka Emika Panda, 7-dof (redundant), finger joints locked",
                     (0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785),
                     (5.0e4, 5.0e4, 5.0e4, 5.0e4, 1.5e4, 1.5e4, 1.5e4),
                     lock=("panda_finger_joint1", "panda_finger_joint2")),
        CatalogEntry("kinova", "erd:kinova_description/robots/kinova.urdf",
                     "j2s6s200_end_effector",
                     "Kinova Jaco2 j2s6s200, 6-dof; joints 1, 4, 6 continuous (nq = 9, nv = 6)",
                     (0.3, 2.9, 1.3, -2.07, 1.4, 0.0),
                     (1.0e4, 1.0e4, 1.0e4, 3.0e3, 3.0e3, 3.0e3)),
        CatalogEntry("xarm7", "erd:xarm_description/urdf/xarm7.urdf", "link_eef",
                     "UFactory xArm7, 7-dof (redundant)",
                     (0.0, -0.3, 0.0, 0.9, 0.0, 1.2, 0.0),
                     (4.0e4, 4.0e4, 3.0e4, 3.0e4, 1.0e4, 1.0e4, 1.0e4)),
        CatalogEntry("z1", "erd:z1_description/urdf/z1.urdf", "gripperStator",
                     "Unitree Z1, 6-dof, gripper joint locked",
                     (0.2, 1.2, -1.3, 0.4, 0.3, 0.2),
                     (1.0e4, 1.0e4, 1.0e4, 3.0e3, 3.0e3, 3.0e3),
                     lock=("jointGripper",)),
        CatalogEntry("so101", "erd:so_arm_description/urdf/so101.urdf", "gripper_frame_link",
                     "SO-101 hobby arm, 5-dof, gripper locked (translation space by default)",
                     (0.2, -0.8, 0.9, 0.5, 0.3),
                     (5.0e2, 5.0e2, 5.0e2, 2.0e2, 2.0e2),
                     lock=("gripper",), space="translation"),
        CatalogEntry("twodofs", "erd:asr_twodof_description/urdf/TwoDofs.urdf", "Tip",
                     "ASR TwoDofs planar arm, 2-dof (planar space by default)",
                     (0.6, 1.1), (10.0, 20.0), space="planar"),
        CatalogEntry("two-link", "project:two_link.urdf", "tip",
                     "planar two-link arm of [G] Sec. VI-A (l1 = 0.29 m, l2 = 0.23 m), "
                     "K1 = diag(10, 20)",
                     (1.21, -1.09), (10.0, 20.0), space="planar"),
        CatalogEntry("two-link-wrist", "project:two_link_wrist.urdf", "tip",
                     "the two-link arm with a wrist joint at the tip ([P] Appendix I)",
                     (1.21, -1.09, 0.3), (10.0, 20.0, 5.0), space="planar"),
        # nominal, not identified: round values for the class of a 1.6 m-reach arm whose
        # Cartesian stiffness is of order 1 N/µm (robots/industrial_6r.urdf states its basis)
        CatalogEntry("industrial-6r", "project:industrial_6r.urdf", "tool0",
                     "generic industrial 6R arm, 1.61 m reach to the wrist centre, 223 kg, "
                     "spherical wrist (not a product model); NOMINAL joint stiffness",
                     (0.0, 0.3, -0.3, 0.2, 0.9, 0.1),
                     (1.0e6, 1.5e6, 1.0e6, 2.0e5, 2.0e5, 1.0e5)),
    ]
}


def catalog() -> list[CatalogEntry]:
    """The built-in robots, in a fixed order (``name``, ``dof``, ``tip``, ``source``, …)."""
    return list(CATALOG.values())


def catalog_entry(name: str) -> CatalogEntry:
    key = name.lower()
    if key not in CATALOG:
        raise RobotModelError(
            f"unknown robot {name!r}: not a built-in name ({', '.join(CATALOG)}), not an "
            "erd: name (see 'stiffness-pin robots --all') and not an existing URDF path"
            + _erd_hint(key)
        )
    return CATALOG[key]


def _erd_hint(key: str) -> str:
    """``"; did you mean erd:…?"`` for a name that is the file stem of example-robot-data URDFs."""
    try:
        names = list(_erd_index(example_robot_data_dir()))
    except RobotModelError:  # example-robot-data missing: no hint
        return ""
    same = [n for n in names if n.rsplit("/", 1)[-1].lower() == key]
    return f"; did you mean {', '.join(same[:3])}?" if same else ""


# -- every URDF of example-robot-data, by short name -------------------------------------------
ERD_PREFIX = "erd:"
_PACKAGE_SUFFIXES = ("_description", "_data")


@dataclass(frozen=True)
class ErdRobot:
    """One URDF shipped by example-robot-data, named ``erd:<package>/<stem>``."""

    name: str
    #: the file's path inside example-robot-data's ``robots/`` folder
    relative: str
    #: the curated catalog name using this file, if any
    catalog_name: str | None = None

    def path(self) -> Path:
        return example_robot_data_dir() / self.relative


def erd_name(relative: str) -> str:
    """The short name of ``relative`` (a path inside example-robot-data's ``robots/``)."""
    parts = Path(relative).parts
    package = parts[0]
    for suffix in _PACKAGE_SUFFIXES:
        package = package.removesuffix(suffix)
    return f"{ERD_PREFIX}{package}/{Path(relative).stem}"


def erd_robots() -> list[ErdRobot]:
    """Every URDF example-robot-data ships, sorted by short name (see the module docstring)."""
    return list(_erd_index(example_robot_data_dir()).values())


@functools.lru_cache(maxsize=4)
def _erd_index(root: Path) -> dict[str, ErdRobot]:
    aliases = {e.source.removeprefix(ERD_PREFIX): e.name for e in CATALOG.values()
               if e.source.startswith(ERD_PREFIX)}
    found: dict[str, ErdRobot] = {}
    for path in sorted(root.rglob("*.urdf")):
        rel = path.relative_to(root).as_posix()
        name = erd_name(rel)
        if name in found:  # two folders of one package with the same stem: keep the path form
            name = ERD_PREFIX + rel
        found[name] = ErdRobot(name, rel, aliases.get(rel))
    return dict(sorted(found.items()))


def erd_robot(name: str) -> ErdRobot:
    """The example-robot-data URDF called ``name`` (``erd:<package>/<stem>`` or the folder path).

    Raises :class:`RobotModelError` naming the closest names when ``name`` is unknown.
    """
    index = _erd_index(example_robot_data_dir())
    if name in index:
        return index[name]
    key = name.strip().lower()
    for entry in index.values():
        if key in (entry.name.lower(), (ERD_PREFIX + entry.relative).lower()):
            return entry
    close = difflib.get_close_matches(name, list(index), n=3, cutoff=0.6)
    hint = f"; did you mean {', '.join(close)}?" if close else ""
    raise RobotModelError(
        f"unknown example-robot-data robot {name!r} (names are erd:<package>/<file>, listed by "
        f"'stiffness-pin robots --all'){hint}"
    )
