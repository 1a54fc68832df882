"""Group 3 of issue 8: batched CCT (body frame, one tip wrench) per configuration, Panda and UR5.

The wrench is given in the body frame (``wrench_frame="body"``, the frame of J), so that the
figure is the mapping itself, comparable with the bare calls (as before the one load rule).

The median of one batch is divided by N, to be set against the bare Pinocchio calls of
test_bench_core.py (target of issue 14: at most 1.5x). ``singular="mask"``: a random sample of
a 7-dof arm holds a few ill-conditioned rows, which a workspace map counts rather than dies on.
"""

from __future__ import annotations

import time

import numpy as np
import pinocchio as pin
import pytest

from stiffness_pin.batch import cartesian_stiffness_batch

#: rounds per size: a batch of 1e5 takes about a second; 5 rounds give a median robust to one
#: disturbed round on the shared machine
ROUNDS = {10_000: 7, 100_000: 5}


@pytest.mark.parametrize("name", ("panda", "ur5"))
@pytest.mark.parametrize("N", sorted(ROUNDS))
def test_batch_cct(benchmark, record, robots, tools, N, name):
    robot = robots[name]
    Q = tools.configurations(robot, N, seed=1)
    k = tools.joint_stiffness_of(robot)
    res = benchmark.pedantic(cartesian_stiffness_batch, args=(robot, Q, k, tools.WRENCH),
                             kwargs=dict(wrench_frame="body", frame="body", mapping="cct",
                                         singular="mask"),
                             rounds=ROUNDS[N], iterations=1, warmup_rounds=0)
    record(f"batch cct {name} N={N}", per=N)
    assert res.K.shape == (N, 6, 6)
    # the masked rows are the rare ill-conditioned ones; every other row is finite
    assert res.singular.mean() < 0.05
    assert np.isfinite(res.K[~res.singular]).all()


def bare_calls_loop(robot, Q: np.ndarray) -> None:
    """Group 1's bare Pinocchio calls of one CCT, for each row of ``Q`` in a Python loop."""
    model, data, tip, rf = robot.model, robot.data, robot.tip_id, pin.LOCAL
    for q in Q:
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        pin.getFrameJacobian(model, data, tip, rf)
        pin.computeJointKinematicHessians(model, data)
        pin.getFrameKinematicHessian(model, data, tip, rf)


@pytest.mark.parametrize("name", ("panda", "ur5"))
def test_batch_over_bare_calls_interleaved(benchmark, record, robots, tools, name):
    """The target ratio measured robustly: each round times the bare calls over the same rows,
    then the batch, back to back, so that both see the same machine speed; the recorded figure
    is the median of the per-round ratios (batch / bare calls)."""
    robot, N = robots[name], 10_000
    Q = tools.configurations(robot, N, seed=1)
    k = tools.joint_stiffness_of(robot)
    ratios = []

    def pair():
        t0 = time.perf_counter()
        bare_calls_loop(robot, Q)
        t1 = time.perf_counter()
        cartesian_stiffness_batch(robot, Q, k, tools.WRENCH, wrench_frame="body", singular="mask")
        t2 = time.perf_counter()
        ratios.append((t2 - t1) / (t1 - t0))

    benchmark.pedantic(pair, rounds=5, iterations=1, warmup_rounds=0)
    if not benchmark.disabled:
        tools.results[f"ratio batch/bare {name} N=10000"] = float(np.median(ratios))
        benchmark.extra_info["median ratio batch/bare"] = float(np.median(ratios))
    assert ratios and all(r > 0 for r in ratios)
