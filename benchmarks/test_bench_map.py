"""Workspace stiffness maps: ``map panda -n N`` under a 50 N load (issue 3's target: N = 100 000
in ≤ 3 s with ``--workers 2`` on the 2-core machine).

N defaults to 10 000 so that one untimed run (CI: ``--benchmark-disable``) takes about a second;
set ``STIFFNESS_PIN_BENCH_MAP_N=100000`` for the full-size target::

    STIFFNESS_PIN_BENCH_MAP_N=100000 pytest benchmarks/test_bench_map.py --benchmark-only

The command benchmark is the whole subcommand in this process (argument parsing, robot loading,
sampling, the map, CSV formatting and the atomic write), without the interpreter start and the
imports (about 2 s: Pinocchio, yourdfpy), which a one-off shell run adds.
"""

from __future__ import annotations

import contextlib
import io
import os

import pytest

from stiffness_pin import load_robot
from stiffness_pin.cli.app import main
from stiffness_pin.workspace import sample_theta, stiffness_map

N = int(os.environ.get("STIFFNESS_PIN_BENCH_MAP_N", "10000"))
LOAD = [0.0, 0.0, -50.0, 0.0, 0.0, 0.0]  # N, world axes: a 50 N weight at the tip


@pytest.mark.parametrize("workers", [1, pytest.param(2, marks=pytest.mark.process)])
def test_bench_map_command(benchmark, record, tmp_path, workers):
    argv = ["map", "panda", "-n", str(N), "--wrench", ",".join(map(str, LOAD)),
            "--workers", str(workers), "-o", str(tmp_path / "map.csv"), "--quiet"]

    def run() -> int:
        with contextlib.redirect_stdout(io.StringIO()):
            return main(argv)

    assert benchmark.pedantic(run, rounds=3, iterations=1) == 0
    assert (tmp_path / "map.csv").stat().st_size > 100 * N  # ~320 bytes a row
    record(f"map command panda N={N} workers={workers}")
    record(f"map command panda per configuration, workers={workers}", per=N)


def test_bench_map_api_one_process(benchmark, record):
    """The map alone (no CSV), one process: its per-configuration cost is what compares with
    the bare Pinocchio calls of ``test_bench_core`` (the 2× target of the benchmark issue)."""
    robot = load_robot("panda")
    theta = sample_theta(robot, N, seed=0)
    # the load in world axes (the default wrench_frame), as the command's
    wm = benchmark.pedantic(stiffness_map, args=(robot, theta, robot.nominal_stiffness, LOAD),
                            rounds=3, iterations=1)
    assert wm.n == N and wm.singular.sum() < N // 100
    record(f"map api panda per configuration N={N}", per=N)
