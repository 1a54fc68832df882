"""Shared fixtures. Shared helper functions live in ``support.py``."""

from __future__ import annotations

import numpy as np
import pytest


@pytest.fixture
def rng() -> np.random.Generator:
    """A fresh generator per test with a fixed (arbitrary) seed: every draw is reproducible, so
    the measured errors quoted next to the tolerances are those of the draws the tests make."""
    return np.random.default_rng(20261213)
