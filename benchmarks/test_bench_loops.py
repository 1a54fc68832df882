"""Closed-path studies at the paper's size (7200 steps): targets 0.5 s (two-link, one case,
inverse kinematics included) and 3 s (Stewart SE(3) loop), on the project's 2-core machine."""

from __future__ import annotations

from stiffness_pin.studies import (
    PAPER_STEPS,
    fig5_study,
    stewart_loop,
    two_link_loop,
    two_link_path,
    two_link_robot,
)


def test_bench_two_link_one_case_7200(benchmark):
    two_link_robot()  # URDF loading is not part of the loop
    r = benchmark.pedantic(lambda: two_link_loop("K3", mapping="cct", steps=PAPER_STEPS),
                           rounds=5, iterations=1, warmup_rounds=1)
    assert r.steps == PAPER_STEPS and r.force_closure < 0.5  # README: CCT K3 closes to 0.144 N


def test_bench_two_link_integration_only_7200(benchmark):
    path = two_link_path(PAPER_STEPS)
    r = benchmark(lambda: two_link_loop("K4", mapping="cct", path=path))
    assert r.force_closure > 10  # README: CCT K4 keeps a 45.2 N closure


def test_bench_fig5_all_cases_7200(benchmark):
    two_link_robot()
    res = benchmark.pedantic(lambda: fig5_study(PAPER_STEPS), rounds=3, iterations=1)
    assert len(res) == 9  # the nine cases of Fig. 5 (FIG5_CASES)


def test_bench_stewart_se3_7200(benchmark):
    r = benchmark.pedantic(lambda: stewart_loop("K2", mapping="cct", steps=PAPER_STEPS,
                                                motion="se3"),
                           rounds=5, iterations=1, warmup_rounds=1)
    assert r.work_cartesian > 10  # README: CCT K2 on SE(3) does 35.1 J of net work
