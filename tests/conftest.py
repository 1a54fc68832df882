"""Shared fixtures: robots are loaded once per session (loading parses URDF text)."""

from __future__ import annotations

import functools

import numpy as np
import pytest

import stiffness_pin as sp


@functools.cache
def robot(name: str) -> sp.Robot:
    return sp.load_robot(name)


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20261213)


def well_conditioned_configuration(r: sp.Robot, rng: np.random.Generator, space: str = "se3",
                                   limit: float = 200.0) -> np.ndarray:
    """A random configuration inside the limits whose task Jacobian is well conditioned."""
    frame = "body" if space == "se3" else "world_aligned"
    for _ in range(200):
        q = r.random_configuration(rng)
        if np.linalg.cond(sp.task_jacobian(r, q, frame, space)) < limit:
            return q
    raise RuntimeError(f"no well-conditioned configuration found for {r.name}")
