"""Shared fixtures. Shared helper functions live in ``support.py``."""

from __future__ import annotations

import signal

import numpy as np
import pytest

# A test run started in the background of a non-interactive shell (`pytest ... &`, as some CI
# runners do) inherits SIGINT ignored, and an ignored signal stays ignored across exec: the
# commands the process tests start would then never see their Ctrl-C before the package installs
# its handlers. Give this process Python's own handler, so every child starts with the default
# action, as from a terminal.
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)


@pytest.fixture
def rng() -> np.random.Generator:
    """A fresh generator per test with a fixed (arbitrary) seed: every draw is reproducible, so
    the measured errors quoted next to the tolerances are those of the draws the tests make."""
    return np.random.default_rng(20261213)
