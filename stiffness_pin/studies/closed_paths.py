"""The closed-path studies of [G] Sec. VI, with the paper's parameters.

Two-link arm ([G] Sec. VI-A, Fig. 5): ``robots/two_link.urdf`` (l1 = 0.29 m, l2 = 0.23 m), planar
space (rows x, y of the world_aligned Jacobian), ``τ0 = [10, 20] N·m`` at the start of the circle
[G] (60) ``r(α) = [0.25, 0.30] + 0.08 [cos α, sin α]``, reached by inverse kinematics from the
joint angles ``θ0 = [1.21, −1.09] rad``; 7200 steps. Joint stiffnesses [G] (61)–(64), ECT
parameters [G] (65)–(67).

Stewart–Gough platform ([G] Sec. VI-B, Figs. 7–8): see :mod:`stiffness_pin.studies.stewart`.

The study functions run on the paper's robot by default (``robot=`` / ``path=`` replace it);
the stiffness ``k_theta`` (a name "K1".."K4" or a value), the mapping and ``c`` come first (one
case of the figure), the options are keyword-only; the machinery is
:mod:`stiffness_pin.studies.loops` (:func:`~stiffness_pin.studies.loops.integrate_closed_path`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ..errors import InvalidInputError
from ..robot import Robot, load_robot
from . import stewart
from .loops import (
    ClosedPath,
    JointStiffnessField,
    LoopResult,
    circle_alpha,
    circle_points,
    diagonal_field,
    integrate_closed_path,
    robot_path,
)
from .options import PAPER_STEPS

#: [G] Sec. VI-A parameters
TWO_LINK_TAU0 = np.array([10.0, 20.0])          # N·m
TWO_LINK_THETA0 = np.array([1.21, -1.09])       # rad, the joint angles θ0 near the start
TWO_LINK_CENTER = np.array([0.25, 0.30])        # m, [G] (60)
TWO_LINK_RADIUS = 0.08                          # m, [G] (60)


#: [G] (61)–(64), N·m/rad
TWO_LINK_K: dict[str, np.ndarray | JointStiffnessField] = {
    "K1": np.diag([10.0, 20.0]),
    "K2": np.array([[10.0, 0.0], [10.0, 20.0]]),
    "K3": diagonal_field("K3", (10.0, 20.0), (0, 1), (np.sin, np.cos)),
    "K4": diagonal_field("K4", (10.0, 20.0), (1, 0), (np.sin, np.cos)),
}
#: [G] (65)–(67)
TWO_LINK_C: dict[str, np.ndarray] = {
    "c1": np.array([5.0, 10.0]),
    "c2": np.array([10.0, 20.0]),
    "c3": np.array([15.0, 30.0]),
}


@dataclass(frozen=True)
class Case:
    """One (mapping, K, c) combination of a study: ``k_name`` and ``c_name`` name the paper's
    joint stiffness and ECT vector ("K2", "c1")."""

    mapping: str
    k_name: str
    c_name: str | None = None

    @property
    def label(self) -> str:
        return f"{self.mapping.upper()} {self.k_name}" + (f" {self.c_name}" if self.c_name else "")


#: every combination drawn in [G] Fig. 5 (and studied on the Stewart platform)
FIG5_CASES: tuple[Case, ...] = (
    Case("ct", "K1"),
    Case("cct", "K1"), Case("cct", "K2"), Case("cct", "K3"), Case("cct", "K4"),
    Case("ect", "K1", "c1"), Case("ect", "K1", "c2"), Case("ect", "K1", "c3"),
    Case("ect", "K2", "c1"),
)


def _pick(table: dict, key, what: str):
    if isinstance(key, str):
        if key not in table:
            raise InvalidInputError(f"{what} must be one of {', '.join(table)}; got {key!r}")
        return table[key], key
    return key, None


@lru_cache(maxsize=1)
def two_link_robot() -> Robot:
    """``load_robot("two-link")``, loaded once per process (the URDF check costs ~0.1 s)."""
    return load_robot("two-link")


def two_link_path(steps: int = PAPER_STEPS, *,
                  progress: Callable[[int], None] | None = None) -> ClosedPath:
    """The circle [G] (60) solved by inverse kinematics on the two-link URDF (Pinocchio J, dJ)
    of :func:`two_link_robot`; ``progress`` is called with the step count. (Another arm:
    :func:`~stiffness_pin.studies.loops.robot_path`.)"""
    robot = two_link_robot()
    alpha = circle_alpha(steps)
    targets = circle_points(TWO_LINK_CENTER, TWO_LINK_RADIUS, alpha)
    q_start = robot.configuration_from_theta(TWO_LINK_THETA0)
    return robot_path(robot, alpha, targets, q_start, space="planar", name="two-link (60)",
                      progress=progress)


def two_link_loop(k_theta, *, mapping: str = "cct", c=None, steps: int = PAPER_STEPS,
                  path: ClosedPath | None = None, tau0=TWO_LINK_TAU0) -> LoopResult:
    """One (K, mapping[, c]) run of [G] Fig. 5. ``k_theta``/``c`` are names ("K3", "c2") or
    values."""
    kval, kname = _pick(TWO_LINK_K, k_theta, "k_theta")
    cval, _ = _pick(TWO_LINK_C, c, "c") if c is not None else (None, None)
    path = two_link_path(steps) if path is None else path
    return integrate_closed_path(path, kval, tau0, mapping=mapping, c=cval, k_name=kname)


def fig5_study(steps: int = PAPER_STEPS, *, cases=FIG5_CASES) -> dict[str, LoopResult]:
    """Every combination of [G] Fig. 5 on one shared inverse-kinematics path."""
    path = two_link_path(steps)
    return {cs.label: two_link_loop(cs.k_name, mapping=cs.mapping, c=cs.c_name, path=path)
            for cs in cases}


def stewart_loop(k_theta, *, mapping: str = "cct", c=None, steps: int = PAPER_STEPS,
                 motion: str = "se3", path: ClosedPath | None = None) -> LoopResult:
    """One run of [G] Fig. 7 on the Stewart–Gough platform (motion "t3" [G] (70) or "se3"
    [G] (71))."""
    kval, kname = _pick(stewart.STEWART_K, k_theta, "k_theta")
    cval, _ = _pick(stewart.STEWART_C, c, "c") if c is not None else (None, None)
    path = stewart.stewart_path(motion, steps) if path is None else path
    return integrate_closed_path(path, kval, stewart.TAU0, mapping=mapping, c=cval,
                                 k_name=kname)


def fig7_study(motion: str = "se3", steps: int = PAPER_STEPS, *,
               cases=FIG5_CASES) -> dict[str, LoopResult]:
    """The [G] Fig. 5 set of combinations on the Stewart platform ([G] Fig. 7), one shared path."""
    path = stewart.stewart_path(motion, steps)
    return {cs.label: stewart_loop(cs.k_name, mapping=cs.mapping, c=cs.c_name, path=path)
            for cs in cases}
