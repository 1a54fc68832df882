"""Sets of joint coordinates ``theta`` (N, nv) for workspace maps: uniform samples inside the
joint limits and grids, and their Pinocchio configurations ``Q`` (N, nq)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..errors import InvalidInputError
from ..robot import Robot
from ..validation import as_vector

__all__ = ["GridAxis", "configurations_from_theta", "grid_theta", "sample_theta"]


def _finite_limits(robot: Robot) -> tuple[np.ndarray, np.ndarray]:
    lo, hi = robot.angle_limits()
    return np.where(np.isfinite(lo), lo, -np.pi), np.where(np.isfinite(hi), hi, np.pi)


def sample_theta(robot: Robot, n: int, seed: int | None = 0) -> np.ndarray:
    """``n`` rows of joint coordinates ``theta`` (n, nv) drawn uniformly inside the joint limits.

    Unbounded (continuous) joints are drawn in [−π, π]. The draw is
    ``default_rng(seed).uniform(lo, hi, (n, nv))``: the same numbers, in the same order, as ``n``
    successive calls of :meth:`Robot.random_configuration` with that generator.
    """
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise InvalidInputError(f"n must be a positive integer number of samples; got {n!r}")
    lo, hi = _finite_limits(robot)
    return np.random.default_rng(seed).uniform(lo, hi, size=(int(n), robot.nv))


@dataclass(frozen=True)
class GridAxis:
    """``count`` evenly spaced values of joint ``joint`` from ``lower`` to ``upper`` (inclusive)."""

    joint: str
    lower: float
    upper: float
    count: int


def grid_theta(robot: Robot, axes: Sequence[GridAxis], base=None) -> np.ndarray:
    """The Cartesian product of the ``axes`` (first axis slowest), other joints at ``base``.

    ``base`` is a vector of joint coordinates (nv); default: those of ``robot.q0``.
    Returns the joint coordinates ``theta`` (Π count_i, nv).
    """
    names = robot.joint_names
    base = (robot.theta_from_configuration(robot.q0) if base is None
            else as_vector("base", base, robot.nv))
    if not axes:
        raise InvalidInputError("grid needs at least one axis (joint, lower, upper, count)")
    cols, values = [], []
    for ax in axes:
        if ax.joint not in names:
            raise InvalidInputError(
                f"grid joint {ax.joint!r} is not a movable joint of {robot.name} "
                f"(joints: {', '.join(names)})")
        j = robot.joints[names.index(ax.joint)]
        if j.nv != 1:
            raise InvalidInputError(f"grid joint {ax.joint!r} has {j.nv} velocity coordinates")
        if ax.joint in [names[c] for c in cols]:
            raise InvalidInputError(f"grid joint {ax.joint!r} is given twice")
        if not (np.isfinite(ax.lower) and np.isfinite(ax.upper)):
            raise InvalidInputError(f"grid bounds of {ax.joint!r} must be finite")
        if int(ax.count) < 1:
            raise InvalidInputError(f"grid count of {ax.joint!r} must be ≥ 1; got {ax.count}")
        cols.append(j.idx_v)
        values.append(np.linspace(ax.lower, ax.upper, int(ax.count)))
    mesh = np.meshgrid(*values, indexing="ij")
    out = np.tile(base, (mesh[0].size, 1))
    for c, m in zip(cols, mesh, strict=True):
        out[:, c] = m.ravel()
    return out


def configurations_from_theta(robot: Robot, theta: np.ndarray) -> np.ndarray:
    """The configurations ``Q`` (N, nq) of the joint coordinates ``theta`` (N, nv):
    ``q = integrate(neutral, θ)`` row by row (the identity without continuous joints)."""
    if robot.nq == robot.nv:
        return np.array(theta, dtype=float)
    neutral = pin.neutral(robot.model)
    return np.array([pin.integrate(robot.model, neutral, a) for a in theta])
