"""Shared fixtures of the benchmark suite, and the table of measured ratios against the targets.

The table (the medians recorded with the ``record`` fixture, turned into the ratios of issues 8
and 14, all measured in the same run since this machine's absolute speed drifts, each with "met"
or "MISSED") is printed only when asked, so that a plain ``pytest`` (which runs the benchmarks
once each, timed) prints no target lines::

    pytest benchmarks --benchmark-only --targets      # or: STIFFNESS_PIN_BENCH_TARGETS=1

CI runs the files once with ``--benchmark-disable``: every benchmark executes once, no timing,
no table.

Other benchmark files can add their figures to the table: ``record("map panda", per=N)`` after
calling ``benchmark``; only the keys in ``TARGETS`` get a ratio. The helpers below reach test
modules through the ``tools`` fixture (``import conftest`` is ambiguous next to tests/conftest.py).
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pinocchio as pin
import pytest

from stiffness_pin import load_robot
from stiffness_pin.kinematics import REFERENCE_FRAMES

#: a representative tip load [f; m] (N, N·m), in the frame of the Jacobian
WRENCH = np.array([10.0, -5.0, -20.0, 0.5, 1.0, -0.3])

#: session store: key -> median seconds per unit of work (per call, or per configuration)
RESULTS: dict[str, float] = {}

#: (label, numerator key, denominator key or None for an absolute time, target, kind)
#: kind "max": the ratio must be <= target; "min": >= target; "abs": microseconds <= target;
#: "ratio": a ratio recorded directly (measured interleaved), must be <= target
TARGETS = [
    # issue 14 (replacing issue 8's 2x batch and 30 µs single-configuration targets)
    ("single-configuration cartesian_stiffness (CCT, body) / bare Pinocchio calls, panda",
     "cartesian_stiffness panda", "pinocchio calls panda", 4.0, "max"),
    ("single-configuration cartesian_stiffness (CCT, body) / bare Pinocchio calls, ur5",
     "cartesian_stiffness ur5", "pinocchio calls ur5", 4.0, "max"),
    ("batched CCT per configuration / bare Pinocchio calls, panda, N=1e4",
     "batch cct panda N=10000", "pinocchio calls panda", 1.5, "max"),
    ("batched CCT per configuration / bare Pinocchio calls, panda, N=1e5",
     "batch cct panda N=100000", "pinocchio calls panda", 1.5, "max"),
    ("batched CCT per configuration / bare Pinocchio calls, ur5, N=1e4",
     "batch cct ur5 N=10000", "pinocchio calls ur5", 1.5, "max"),
    ("batched CCT per configuration / bare Pinocchio calls, ur5, N=1e5",
     "batch cct ur5 N=100000", "pinocchio calls ur5", 1.5, "max"),
    ("batched CCT / bare Pinocchio calls, panda, same rows, interleaved rounds (N=1e4)",
     "ratio batch/bare panda N=10000", None, 1.5, "ratio"),
    ("batched CCT / bare Pinocchio calls, ur5, same rows, interleaved rounds (N=1e4)",
     "ratio batch/bare ur5 N=10000", None, 1.5, "ratio"),
    ("stiffness-pin --help / python -c 'import numpy', interleaved",
     "ratio help/import numpy", None, 1.5, "ratio"),
    ("stiffness-pin analyze ur5 / import pinocchio, numpy, scipy.linalg, interleaved",
     "ratio analyze ur5/import deps", None, 1.5, "ratio"),
    ("map ur5 peak memory, 10 N / N (STIFFNESS_PIN_BENCH_MAP_N=100000: the issue's sizes)",
     "ratio map memory 10x N", None, 1.3, "ratio"),
    ("map panda 10 N, 2 workers / (start-up + 1-worker time / 2)",
     "ratio map 2 workers/ideal", None, 1.1, "ratio"),
    ("K_g finite differences / K_g kinematic Hessian, panda",
     "kg fd panda", "kg hessian panda", 10.0, "min"),
    ("K_g finite differences / K_g kinematic Hessian, ur5",
     "kg fd ur5", "kg hessian ur5", 10.0, "min"),
    ("roboticstoolbox CCT / cartesian_stiffness, panda",
     "rtb cct panda", "cartesian_stiffness panda", 5.0, "min"),
    ("roboticstoolbox CCT / batched CCT per configuration, panda",
     "rtb cct panda", "batch cct panda N=10000", 5.0, "min"),
    ("vjm_stiffness, 6 flexible links, loaded / cartesian_stiffness, ur5, interleaved",
     "ratio vjm/cct ur5 6 links", None, 3.0, "ratio"),
    ("batched CCT with link weights / batched CCT, panda, N=1e4, interleaved",
     "ratio batch gravity/batch panda N=10000", None, 1.2, "ratio"),
    # issue 24: an interactive budget (slider to scene), absolute by nature, not a ratio
    ("view update, slider to scene, panda 5 flexible links, loaded, no client",
     "seconds view update panda 5 links", None, 50000.0, "abs"),
]


@pytest.fixture(scope="session")
def robots():
    """The two arms of the suite: UR5 (6-dof, square J) and Panda (7-dof, compliance form)."""
    return {name: load_robot(name) for name in ("ur5", "panda")}


def joint_stiffness_of(robot) -> np.ndarray:
    """The robot's nominal joint stiffness, or 1e4 N·m/rad per joint."""
    if robot.nominal_stiffness is not None:
        return np.asarray(robot.nominal_stiffness, dtype=float)
    return np.full(robot.nv, 1e4)


def configurations(robot, N: int, seed: int = 0) -> np.ndarray:
    """``N`` configurations drawn uniformly inside the joint limits (fixed seed)."""
    rng = np.random.default_rng(seed)
    lo, hi = robot.angle_limits()
    lo = np.where(np.isfinite(lo), lo, -np.pi)
    hi = np.where(np.isfinite(hi), hi, np.pi)
    angles = rng.uniform(lo, hi, size=(N, robot.nv))
    if robot.nq == robot.nv:  # revolute/prismatic only: q is the joint coordinates themselves
        return angles + pin.neutral(robot.model)
    return np.array([robot.configuration_from_theta(a) for a in angles])


def kg_hessian(robot, q: np.ndarray, F: np.ndarray, frame: str = "body") -> np.ndarray:
    """K_g of [G] (32) from Pinocchio's kinematic Hessian: one pass, no validation."""
    model, data, rf, nv = robot.model, robot.data, REFERENCE_FRAMES[frame], robot.nv
    pin.computeJointKinematicHessians(model, data, q)
    H = pin.getFrameKinematicHessian(model, data, robot.tip_id, rf)
    # the getter's memory holds dJ[r, j, k] at flat index (k nv + j) 6 + r: one matrix-vector
    # product gives K_g[j, k] = Σ_r dJ[r, j, k] F[r] at [k, j]
    return (H.reshape(nv * nv, 6) @ F).reshape(nv, nv).T


def kg_finite_differences(robot, q: np.ndarray, F: np.ndarray, frame: str = "body",
                          h: float = 1e-6) -> np.ndarray:
    """K_g of [G] (32) from central differences of the Jacobian: ``2 nv`` Jacobian evaluations.

    ``∂J/∂ξ^k ≈ (J(q ⊕ h e_k) − J(q ⊖ h e_k)) / 2h``, each J by one ``computeFrameJacobian``
    (the cheapest single-frame Jacobian); ``⊕`` is ``pin.integrate``, which is plain addition
    when ``nq = nv`` (revolute and prismatic joints), as for both arms of the suite.
    """
    model, data, rf, nv, tip = robot.model, robot.data, REFERENCE_FRAMES[frame], robot.nv, \
        robot.tip_id
    steps = h * np.eye(nv)
    if robot.nq == robot.nv:
        plus, minus = q + steps, q - steps
    else:
        plus = [pin.integrate(model, q, s) for s in steps]
        minus = [pin.integrate(model, q, -s) for s in steps]
    jac = pin.computeFrameJacobian
    Jp = np.array([jac(model, data, qk, tip, rf) for qk in plus])   # (k, 6, nv)
    Jm = np.array([jac(model, data, qk, tip, rf) for qk in minus])
    # K_g[j, k] = Σ_r ∂J[r, j]/∂ξ^k F[r]
    return (F @ (Jp - Jm)).T / (2.0 * h)


@pytest.fixture(scope="session")
def tools():
    """The suite's helpers: WRENCH, configurations, joint_stiffness_of, kg_hessian,
    kg_finite_differences, and results (the session store, for ratios timed by hand)."""
    return SimpleNamespace(WRENCH=WRENCH, results=RESULTS, configurations=configurations,
                           joint_stiffness_of=joint_stiffness_of, kg_hessian=kg_hessian,
                           kg_finite_differences=kg_finite_differences)


@pytest.fixture
def record(benchmark):
    """``record(key, per=1)``: after the test, store the benchmark's median / ``per``."""
    entries = []

    def _record(key: str, per: int = 1) -> None:
        entries.append((key, per))

    yield _record
    stats = getattr(benchmark, "stats", None)
    if benchmark.disabled or stats is None:
        return
    for key, per in entries:
        RESULTS[key] = stats.stats.median / per


def _machine() -> str:
    import platform

    import numpy

    cpu = "unknown CPU"
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    import os

    return (f"{os.cpu_count()} cores, {cpu}; Python {platform.python_version()}, numpy "
            f"{numpy.__version__}, pin {pin.__version__}")


#: the environment variable that asks for the table, like ``--targets``
TARGETS_ENV = "STIFFNESS_PIN_BENCH_TARGETS"


def pytest_addoption(parser):
    parser.addoption("--targets", action="store_true", default=False,
                     help="stiffness-pin benchmarks: print the medians and the ratios against "
                     f"the targets at the end (also {TARGETS_ENV}=1)")


def targets_asked(config) -> bool:
    """Whether the table was asked for: ``--targets`` or ``STIFFNESS_PIN_BENCH_TARGETS=1``."""
    import os

    return bool(config.getoption("--targets", default=False)) \
        or os.environ.get(TARGETS_ENV, "") == "1"


def pytest_terminal_summary(terminalreporter, exitstatus, config):
    if not RESULTS or not targets_asked(config):
        return
    tr = terminalreporter
    tr.section("stiffness-pin: medians and ratios against the targets of issues 8 and 14")
    tr.write_line(_machine())
    for key in sorted(RESULTS):
        if key.startswith("ratio "):
            tr.write_line(f"  {key:<42} {RESULTS[key]:12.2f} x")
        elif key.startswith(("startup ", "seconds ")):
            tr.write_line(f"  {key:<42} {RESULTS[key]:12.3f} s")
        elif key.startswith("MB "):
            tr.write_line(f"  {key:<42} {RESULTS[key]:12.1f} MB")
        else:
            tr.write_line(f"  {key:<42} {RESULTS[key] * 1e6:12.2f} µs")
    tr.write_line("")
    for label, num, den, target, kind in TARGETS:
        if num not in RESULTS or (den is not None and den not in RESULTS):
            tr.write_line(f"  {label}: not measured in this run")
            continue
        if kind == "ratio":
            value = RESULTS[num]
            ok = value <= target
            text = f"{value:.2f}x (target <= {target:g}x)"
        elif kind == "abs":
            value = RESULTS[num] * 1e6
            ok = value <= target
            text = f"{value:.1f} µs (target <= {target:g} µs)"
        else:
            value = RESULTS[num] / RESULTS[den]
            ok = value <= target if kind == "max" else value >= target
            text = f"{value:.2f}x (target {'<=' if kind == 'max' else '>='} {target:g}x)"
        tr.write_line(f"  {label}: {text} {'met' if ok else 'MISSED'}")
