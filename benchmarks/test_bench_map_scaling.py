"""``map`` as a whole command: peak memory against N, and time against the worker count (issue 14).

- memory: the peak resident set of ``map ur5 -n 10N`` over that of ``-n N`` (target ≤ 1.3×;
  the CSV and the summary are streamed chunk by chunk). Measured at N = 10⁵ / 10⁶: 257 / 355 MB
  = 1.38× with 1 worker, 199 / 240 MB = 1.21× with 2 (before streaming: 452 / 1786 MB = 3.95×
  and 267 / 1589 MB = 5.96×); the N-proportional rest is the angles drawn up front and the
  summary's per-row scalars (README, "Performance");
- workers: ``map panda -n N --workers 2`` over the ideal ``s + (t₁ − s) / 2``, with ``t₁`` the
  one-worker time and ``s`` the start-up (the same command with ``-n 1``) (target ≤ 1.1×).

Each command runs in its own process (a small Python wrapper reads its peak RSS with
``getrusage``). N defaults to 10 000 so that one untimed CI run stays short; the issue's sizes
(N = 10⁵ and 10⁶) need ``STIFFNESS_PIN_BENCH_MAP_N=100000`` and take about a minute.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time

import pytest

#: every test here runs the command as processes
pytestmark = pytest.mark.process

N = int(os.environ.get("STIFFNESS_PIN_BENCH_MAP_N", "10000"))
LOAD = "0,0,-50,0,0,0"

_WRAPPER = ("import json, resource, subprocess, sys, time\n"
            "t0 = time.perf_counter()\n"
            "subprocess.run(sys.argv[1:], check=True, stdout=subprocess.DEVNULL)\n"
            "t = time.perf_counter() - t0\n"
            "kb = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss\n"
            "print(json.dumps({'seconds': t, 'peak_mb': kb / 1024}))\n")


def _run_map(robot: str, n: int, workers: int, out) -> dict:
    argv = [sys.executable, "-m", "stiffness_pin", "map", robot, "-n", str(n), "--wrench", LOAD,
            "--workers", str(workers), "-o", str(out), "--quiet"]
    done = subprocess.run([sys.executable, "-c", _WRAPPER, *argv], capture_output=True,
                          text=True, check=True)
    return json.loads(done.stdout)


def test_map_memory_against_n(benchmark, tools, tmp_path):
    rounds: list[tuple[dict, dict]] = []

    def one_round():
        small = _run_map("ur5", N, 1, tmp_path / "small.csv")
        big = _run_map("ur5", 10 * N, 1, tmp_path / "big.csv")
        rounds.append((small, big))

    benchmark.pedantic(one_round, rounds=1, iterations=1)
    small, big = rounds[-1]
    if not benchmark.disabled:
        tools.results["ratio map memory 10x N"] = big["peak_mb"] / small["peak_mb"]
        tools.results[f"MB map ur5 peak N={N}"] = small["peak_mb"]
        tools.results[f"MB map ur5 peak N={10 * N}"] = big["peak_mb"]
    assert big["peak_mb"] > 0 and small["peak_mb"] > 0


@pytest.mark.skipif((os.cpu_count() or 1) < 2, reason="needs two cores")
def test_map_worker_scaling(benchmark, tools, tmp_path):
    rounds: list[tuple[float, float, float]] = []

    def one_round():
        s = _run_map("panda", 1, 1, tmp_path / "one.csv")["seconds"]
        t0 = time.perf_counter()
        t1 = _run_map("panda", 10 * N, 1, tmp_path / "w1.csv")["seconds"]
        t2 = _run_map("panda", 10 * N, 2, tmp_path / "w2.csv")["seconds"]
        assert time.perf_counter() > t0
        rounds.append((s, t1, t2))

    benchmark.pedantic(one_round, rounds=1, iterations=1)
    s, t1, t2 = rounds[-1]
    ideal = s + (t1 - s) / 2
    if not benchmark.disabled:
        tools.results["ratio map 2 workers/ideal"] = t2 / ideal
        tools.results[f"seconds map panda N={10 * N} workers=1"] = t1
        tools.results[f"seconds map panda N={10 * N} workers=2"] = t2
        tools.results["seconds map panda N=1 (start-up)"] = s
    assert (tmp_path / "w1.csv").read_bytes() == (tmp_path / "w2.csv").read_bytes()
