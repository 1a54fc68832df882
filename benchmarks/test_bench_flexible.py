"""The two speed targets of issue 11 (the virtual-joint family), measured as ratios in one run.

- ``vjm_stiffness`` on the UR5 with 6 flexible links (aluminium tubes; 42 coordinates) under a
  tip wrench, against ``cartesian_stiffness`` (CCT, the same wrench) on the same configurations:
  target at most 3x.
- The batched CCT with the link weights (``gravity=True``, one extra
  ``computeGeneralizedGravityDerivatives`` per row) against the batched CCT, Panda, N = 1e4:
  target at most 1.2x.

Each round times the two sides back to back on the same rows, so both see the same machine
speed; the recorded figure is the median of the per-round ratios (printed in the table of
benchmarks/conftest.py).
"""

from __future__ import annotations

import time

import numpy as np

import stiffness_pin as sp
from stiffness_pin.batch import cartesian_stiffness_batch
from stiffness_pin.flexible import Beam, hollow_circular_section

UR5_LINKS = ("shoulder_link", "upper_arm_link", "forearm_link", "wrist_1_link", "wrist_2_link",
             "wrist_3_link")


def _interleaved(benchmark, tools, key, first, second, rounds):
    ratios, times = [], []

    def pair():
        t0 = time.perf_counter()
        first()
        t1 = time.perf_counter()
        second()
        t2 = time.perf_counter()
        ratios.append((t2 - t1) / (t1 - t0))
        times.append((t1 - t0, t2 - t1))

    benchmark.pedantic(pair, rounds=rounds, iterations=1, warmup_rounds=1)
    if not benchmark.disabled:
        tools.results[f"ratio {key}"] = float(np.median(ratios))
        benchmark.extra_info[f"median ratio {key}"] = float(np.median(ratios))
    assert ratios and all(r > 0 for r in ratios)
    return np.median(np.array(times), axis=0)


def test_vjm_over_cct_ur5(benchmark, robots, tools):
    robot = robots["ur5"]
    k = tools.joint_stiffness_of(robot)
    Q = tools.configurations(robot, 200, seed=3)
    beam = Beam(hollow_circular_section(0.06, 0.05), "aluminium")
    links = {lk: beam for lk in UR5_LINKS}
    F = tools.WRENCH

    def cct():
        for q in Q:
            sp.cartesian_stiffness(robot, q, k, F)

    def vjm():
        for q in Q:
            sp.vjm_stiffness(robot, q, k, F, links=links)

    t_cct, t_vjm = _interleaved(benchmark, tools, "vjm/cct ur5 6 links", cct, vjm, rounds=7)
    if not benchmark.disabled:
        tools.results["vjm_stiffness ur5 6 links (loaded)"] = t_vjm / len(Q)
        tools.results["cartesian_stiffness ur5 (same rounds)"] = t_cct / len(Q)


def test_batch_gravity_over_batch_panda(benchmark, robots, tools):
    robot = robots["panda"]
    k = tools.joint_stiffness_of(robot)
    Q = tools.configurations(robot, 10_000, seed=1)

    def plain():
        cartesian_stiffness_batch(robot, Q, k, tools.WRENCH, singular="mask")

    def weighted():
        cartesian_stiffness_batch(robot, Q, k, tools.WRENCH, singular="mask", gravity=True)

    t_plain, t_weighted = _interleaved(benchmark, tools, "batch gravity/batch panda N=10000",
                                       plain, weighted, rounds=7)
    if not benchmark.disabled:
        tools.results["batch cct+gravity panda N=10000"] = t_weighted / len(Q)
