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
def _default_dispositions() -> None:
    if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
        signal.signal(signal.SIGINT, signal.default_int_handler)
    if signal.getsignal(signal.SIGTERM) is signal.SIG_IGN:
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
    # a blocked signal stays blocked across fork and exec too: the children would never see it
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT, signal.SIGTERM})


_default_dispositions()


@pytest.fixture(autouse=True)
def _children_start_with_the_default_signals():
    """Before each test: SIGINT and SIGTERM at their default action and unblocked in this
    process, so that the commands a process test starts see a signal sent before the package's
    handlers are in place (in a full run they once did not: the command ran on and exited 0, as
    if an earlier in-process test had left the signals ignored or blocked)."""
    _default_dispositions()
    yield


@pytest.fixture
def rng() -> np.random.Generator:
    """A fresh generator per test with a fixed (arbitrary) seed: every draw is reproducible, so
    the measured errors quoted next to the tolerances are those of the draws the tests make."""
    return np.random.default_rng(20261213)
