"""Seeded fuzz of the process classes (issue 25): SIGINT/SIGTERM to the process group at random
moments of map (process pool, --dask local), analyze, sag and control.

Every case asserts the contract of ``stiffness_pin.cli.signals``: exit 0, 130 or 143 (or
Python's own default for a signal in the interpreter's start, before the package's first line);
at most one stderr line and no traceback; no process left; no temporary file; the output file
either its previous content (a non-zero exit) or complete (exit 0). The default run is small
(about 20-30 s); ``-m fuzz_long`` runs hundreds of cases (with tests/test_signals.py's 32
process-group SIGTERM runs of the long map).
"""

from __future__ import annotations

import random
import signal

import pytest
from test_signals import _long_only_when_selected, _signal_group_and_check  # noqa: F401

pytestmark = pytest.mark.process

#: (argv writing out.csv, the longest delay worth sampling, weight)
COMMANDS = {
    "map-pool": (["map", "ur5", "-n", "30000", "--workers", "2", "-o", "out.csv"], 4.0),
    "map-dask": (["map", "ur5", "-n", "12000", "--workers", "2", "--dask", "local", "-o",
                  "out.csv"], 8.0),
    "analyze": (["analyze", "ur5", "--wrench", "0,0,-50,0,0,0", "--format", "json", "-o",
                 "out.csv"], 2.0),
    "sag": (["sag", "ur5", "--joint-stiffness", "1e4", "--gravity", "-o", "out.csv"], 2.5),
    "control": (["control", "two-link", "--duration", "4", "--plot", "out.png"], 4.0),
}


def _cases(n: int, seed: int, kinds: tuple[str, ...]) -> list[tuple[str, int, float, bool]]:
    rng = random.Random(seed)
    out = []
    for _ in range(n):
        kind = rng.choice(kinds)
        sig = rng.choice((signal.SIGINT, signal.SIGTERM))
        out.append((kind, sig, round(rng.uniform(0.0, COMMANDS[kind][1]), 3),
                    kind.startswith("map") and rng.random() < 0.3))
    return out


def _run(tmp_path, kind, sig, delay, after_first_chunk):
    argv = COMMANDS[kind][0]
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    _signal_group_and_check(tmp_path, argv, sig, delay, after_first_chunk=after_first_chunk,
                            env={"TMPDIR": str(tmp)})
    assert list(tmp.rglob("*")) == [], "scratch files left in $TMPDIR"


_FAST = ("map-pool", "analyze", "sag", "control")


@pytest.mark.parametrize("kind,sig,delay,after_first_chunk",
                         _cases(6, 11, _FAST) + _cases(1, 12, ("map-dask",)))
def test_signals_keep_the_contract(tmp_path, kind, sig, delay, after_first_chunk):
    _run(tmp_path, kind, sig, delay, after_first_chunk)


@pytest.mark.fuzz_long
@pytest.mark.parametrize("kind,sig,delay,after_first_chunk",
                         _cases(240, 2025, _FAST) + _cases(30, 2026, ("map-dask",)))
def test_signals_keep_the_contract_long(tmp_path, kind, sig, delay, after_first_chunk):
    _run(tmp_path, kind, sig, delay, after_first_chunk)
