"""Helpers shared by the test modules (imported as ``support``; conftest names clash with
``benchmarks/conftest.py`` when both folders are collected in one run)."""

from __future__ import annotations

import functools

import numpy as np

import stiffness_pin as sp


@functools.cache
def robot(name: str) -> sp.Robot:
    """A catalog robot, loaded once per session (loading parses URDF text)."""
    return sp.load_robot(name)


def well_conditioned_configuration(r: sp.Robot, rng: np.random.Generator, space: str = "se3",
                                   limit: float = 200.0) -> np.ndarray:
    """A random configuration inside the limits whose task Jacobian is well conditioned."""
    frame = "body" if space == "se3" else "world_aligned"
    for _ in range(200):
        q = r.random_configuration(rng)
        if np.linalg.cond(sp.task_jacobian(r, q, frame, space)) < limit:
            return q
    raise RuntimeError(f"no well-conditioned configuration found for {r.name}")
