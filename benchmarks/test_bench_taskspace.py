"""Task space (issue 23): the worked example end to end, and the cost of one path state.

- ``machining example ur5`` / ``industrial-6r``: :func:`stiffness_pin.taskspace.machining_example`
  (117 points, 12 rotations, every IK branch, the three strategies, the compensation), one run;
- ``ratio path state/(cct + warm ik) ur5``: the time of ``path_stiffness`` per (point, rotation,
  branch) state on a 20-point piece of the contour, over the time of one ``cartesian_stiffness``
  (CCT under the task wrench, world_aligned) plus one warm-started ``inverse_kinematics``
  (``starts=0``) on the same states, measured back to back in each round; the target is 3. The
  mean IK iterations go to ``extra_info``.

No timing is asserted.
"""

from __future__ import annotations

import time

import numpy as np
import pinocchio as pin

import stiffness_pin as sp
from stiffness_pin.taskspace import machining_example, machining_setup, path_stiffness


def test_bench_machining_example_ur5(benchmark, record):
    _, _, res = benchmark.pedantic(lambda: machining_example("ur5", compensate=True), rounds=1,
                                   iterations=1)
    record("machining example ur5")
    benchmark.extra_info.update({n: s.summary() for n, s in res.strategies.items()})
    assert res.compensation.residual.max() <= 1e-6


def test_bench_machining_example_industrial(benchmark, record):
    _, _, res = benchmark.pedantic(lambda: machining_example("industrial-6r", compensate=True),
                                   rounds=1, iterations=1)
    record("machining example industrial-6r")
    benchmark.extra_info.update({n: s.summary() for n, s in res.strategies.items()})
    assert res.compensation.residual.max() <= 1e-6


def _reference(arm, poses, forces, res) -> tuple[float, float]:
    """Seconds of one CCT plus one warm IK per feasible state, and the mean IK iterations."""
    N, S = res.grid_c.shape
    jobs = []
    for i in range(1, N):
        for s in range(S):
            if np.isfinite(res.grid_c[i, s]) and np.isfinite(res.grid_c[i - 1, s]):
                phi = res.grid_phi[s]
                target = pin.SE3(poses[i]) * pin.SE3(pin.exp3(np.array([0, 0, phi])),
                                                     np.zeros(3))
                jobs.append((res.grid_q[i - 1, s], target, res.grid_q[i, s], forces[i]))
    K = arm.nominal_stiffness
    t0 = time.perf_counter()
    its = []
    for seed, target, q, f in jobs:
        its.append(sp.inverse_kinematics(arm, target, q_seed=seed, starts=0).iterations)
        sp.cartesian_stiffness(arm, q, K, np.r_[f, 0, 0, 0], wrench_frame="world_aligned",
                               frame="world_aligned", space="se3")
    return (time.perf_counter() - t0) / len(jobs), float(np.mean(its))


def test_bench_path_state_over_cct_and_warm_ik_ur5(benchmark, tools):
    setup = machining_setup("ur5")
    arm = setup.load()
    poses, forces = setup.path()
    poses, forces = poses[:20], forces[:20]

    def run():
        return path_stiffness(arm, poses, arm.nominal_stiffness, forces, free_axis="z",
                              samples=12)

    res = benchmark.pedantic(run, rounds=1, iterations=1)
    ratios = []
    for _ in range(3):
        t0 = time.perf_counter()
        res = run()
        per_state = (time.perf_counter() - t0) / res.grid_c.size
        ref, its = _reference(arm, poses, forces, res)
        ratios.append(per_state / ref)
    ratio = float(np.median(ratios))
    tools.results["ratio path state/(cct + warm ik) ur5"] = ratio
    benchmark.extra_info.update(ratio=ratio, ik_iterations=its,
                                states=int(res.grid_c.size),
                                feasible=int(np.isfinite(res.grid_c).sum()))
    print(f"\npath state / (cct + warm ik), ur5: {ratio:.2f} (mean IK iterations {its:.2f}, "
          f"{int(np.isfinite(res.grid_c).sum())} of {res.grid_c.size} states feasible)")
