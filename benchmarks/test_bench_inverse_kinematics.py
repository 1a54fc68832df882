"""One warm-started pose inverse kinematics solve against one ``cartesian_stiffness``, UR5.

The case of a path at 5 mm steps (issue 23): the target is the tip pose of a generic
configuration moved 5 mm (in a direction that turns from case to case) and turned by 5 mrad,
the seed is that configuration, no restarts (``starts=0``). The figures:

Seeds: generic configurations with cond(J) ≤ 100 (body frame) and the elbow bent (|sin q3| ≥ 0.3).

- ``inverse_kinematics warm ur5``: the median of one solve (pytest-benchmark);
- ``ratio ik warm/cct ur5``: the median over rounds of (200 warm solves) / (200 CCT
  ``cartesian_stiffness`` under the suite's wrench) on the same configurations, timed back to
  back in each round (printed in the table of benchmarks/conftest.py with ``--targets``); the
  mean Levenberg–Marquardt iterations go to the benchmark's ``extra_info``.

No timing is asserted; the solves are checked to converge (pose error ≤ 1e-10).
"""

from __future__ import annotations

import time

import numpy as np
import pinocchio as pin

import stiffness_pin as sp
from stiffness_pin.screening import condition_numbers

STEP = 0.005  # m, the path step
TURN = 0.005  # rad


#: the seed configurations are kept away from singularities (a 5 mm step from a near-singular
#: pose may leave the workspace or need another branch: no warm solve then)
MAX_SEED_CONDITION = 100.0


def _cases(robot, tools, n: int):
    """``n`` (seed configuration, target pose) pairs, the target one path step away."""
    Q = tools.configurations(robot, 4 * n, seed=3)
    cond = condition_numbers(np.array([sp.jacobian(robot, q) for q in Q]))
    lifted = np.abs(np.sin(Q[:, 2])) >= 0.3  # the elbow bent: a step does not stretch it out
    Q = Q[(cond <= MAX_SEED_CONDITION) & lifted][:n]
    assert len(Q) == n
    out = []
    for i, q in enumerate(Q):
        M = robot.tip_placement(q)
        a = 2 * np.pi * i / n
        move = STEP * np.array([np.cos(a), np.sin(a), 0.5 * np.cos(3 * a)])
        turn = pin.exp3(TURN * np.array([np.sin(a), 0.3, np.cos(a)]))
        out.append((q, pin.SE3(M.rotation @ turn, M.translation + move)))
    return out


def test_warm_inverse_kinematics_ur5(benchmark, record, robots, tools):
    robot = robots["ur5"]
    (q, target), = _cases(robot, tools, 1)
    sol = benchmark(sp.inverse_kinematics, robot, target, q_seed=q, starts=0)
    record("inverse_kinematics warm ur5")
    benchmark.extra_info["iterations"] = sol.iterations
    assert np.abs(sol.pose_error).max() <= 1e-10


def test_warm_inverse_kinematics_over_cct_ur5(benchmark, robots, tools):
    robot = robots["ur5"]
    k = tools.joint_stiffness_of(robot)
    cases = _cases(robot, tools, 200)
    iterations = [sp.inverse_kinematics(robot, M, q_seed=q, starts=0).iterations
                  for q, M in cases]
    ratios, times = [], []

    def pair():
        t0 = time.perf_counter()
        for q, _ in cases:
            sp.cartesian_stiffness(robot, q, k, tools.WRENCH)
        t1 = time.perf_counter()
        for q, M in cases:
            sp.inverse_kinematics(robot, M, q_seed=q, starts=0)
        t2 = time.perf_counter()
        ratios.append((t2 - t1) / (t1 - t0))
        times.append((t1 - t0, t2 - t1))

    benchmark.pedantic(pair, rounds=7, iterations=1, warmup_rounds=1)
    benchmark.extra_info["mean iterations"] = float(np.mean(iterations))
    benchmark.extra_info["max iterations"] = int(np.max(iterations))
    if not benchmark.disabled:
        t_cct, t_ik = np.median(np.array(times), axis=0) / len(cases)
        tools.results["ratio ik warm/cct ur5"] = float(np.median(ratios))
        tools.results["inverse_kinematics warm ur5 (same rounds)"] = float(t_ik)
        tools.results["cartesian_stiffness ur5 (ik rounds)"] = float(t_cct)
        benchmark.extra_info["median ratio ik warm/cct ur5"] = float(np.median(ratios))
    assert ratios and all(r > 0 for r in ratios)
    assert max(iterations) <= 20
