"""The Stewart–Gough platform of [G] Sec. VI-B: model, derivatives, observations 1)–6), Fig. 8.

Closure tests compare N = 900 and 2N steps (first-order scheme: a point function's closure
halves, ratio 0.5 ± 0.05; a non-point one does not shrink, ratio ≥ 0.9, see test_paths.py). The
paper-size runs (7200 steps) are in the README and the benchmarks. The absolute bounds below
separate a vanishing closure from a finite one; each comment gives the value measured at 2N = 1800
steps with this code (the README table has the 7200-step ones).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy.linalg import expm

from stiffness_pin import ConvergenceError, InvalidInputError, SingularConfigurationError
from stiffness_pin.properties import skew_residual, wrench_from_skew
from stiffness_pin.studies import FIG5_CASES, stewart_loop
from stiffness_pin.studies.loops import wrench_from_skew_path
from stiffness_pin.studies.stewart import (
    BASE,
    LEG_PAIRING,
    MOTION_AXES,
    PLATFORM,
    STEWART_K,
    TAU0,
    StewartGough,
    platform_poses,
    stewart_path,
    stewart_platform,
)

N = 900


def halves(a: float, b: float) -> bool:
    return 0.45 <= abs(b) / abs(a) <= 0.55


def persists(a: float, b: float) -> bool:
    """A non-point closure: it does not shrink with the step (ratio ≥ 0.9; measured 0.95–1.12)."""
    return abs(b) / abs(a) >= 0.9


@pytest.fixture(scope="module")
def platform():
    return stewart_platform()


@pytest.fixture(scope="module")
def runs():
    out = {}
    for kind in ("t3", "se3"):
        for steps in (N, 2 * N):
            path = stewart_path(kind, steps)
            for cs in FIG5_CASES:
                out[(kind, steps, cs.label)] = stewart_loop(
                    cs.k_name, mapping=cs.mapping, c=cs.c_name, path=path)
    return out


def pair(runs, kind, label):
    return runs[(kind, N, label)], runs[(kind, 2 * N, label)]


def f3(r) -> float:
    """Closure of the force part only (the f_x curves of Fig. 7(a))."""
    return float(np.linalg.norm((r.force[-1] - r.force[0])[:3]))


def skew_max(K) -> float:
    return float(np.abs(K - np.swapaxes(K, -1, -2)).max())


# -- the model --------------------------------------------------------------------------

def test_geometry_69_and_pairing(platform):
    R, p = platform_poses("se3", np.array([0.0]))
    lengths = platform.leg_lengths(R, p)[0]
    expected = [np.linalg.norm(PLATFORM[a] - BASE[b]) for b, a in LEG_PAIRING]
    assert np.allclose(lengths, expected, rtol=1e-14)
    assert [f"{b}-{a}" for b, a in LEG_PAIRING] == ["O-r", "O-s", "P-s", "P-t", "Q-t", "Q-r"]


def test_motions_70_71(platform):
    alpha = np.linspace(0, 2 * np.pi, 13)
    for kind in ("t3", "se3"):
        R, p = platform_poses(kind, alpha)
        assert np.allclose(p[0], PLATFORM["s"]) and np.allclose(p[-1], PLATFORM["s"])
        assert np.allclose(R[-1], np.eye(3), atol=1e-14) and np.allclose(R[0], np.eye(3))
        # s on a circle of radius 3 m centred at s0 − 3 M e1, in the plane of M e1, M e2
        rel = p - (PLATFORM["s"] - 3 * MOTION_AXES[:, 0])
        assert np.allclose(np.linalg.norm(rel, axis=1), 3.0)
        assert np.abs(rel @ MOTION_AXES[:, 2]).max() < 1e-13
    R, _ = platform_poses("t3", alpha)
    assert np.allclose(R, np.eye(3))
    R, _ = platform_poses("se3", alpha)
    for a, Ra in zip(alpha, R, strict=True):  # (71): R = exp((π/6) sin(α/2) [ω])
        w = np.array([np.cos(np.pi / 4) * np.cos(a / 2), np.sin(np.pi / 4) * np.cos(a / 2),
                      np.sin(a / 2)])
        assert np.allclose(Ra, expm(np.pi / 6 * np.sin(a / 2) * pin.skew(w)), atol=1e-14)


def test_nonsingular_along_both_paths():
    for kind in ("t3", "se3"):
        # measured 249 (T(3)) and 200 (SE(3)); far from singular
        assert stewart_path(kind, 360).max_condition < 1e3


def test_singular_platform_is_reported():
    # every platform anchor at the origin of the platform frame: the rows [ũ_i, a_i × ũ_i] of J⁻¹
    # have a zero angular part, so J⁻¹ has rank 3 and the path refuses it, naming the pose
    flat = StewartGough(stewart_platform().base, np.zeros((6, 3)), PLATFORM["s"])
    with pytest.raises(SingularConfigurationError, match="inverse Jacobian J⁻¹ at pose 0"):
        stewart_path("t3", 8, platform=flat)
    with pytest.raises(InvalidInputError, match="max_condition must be a number >= 1"):
        stewart_path("t3", 8, max_condition=0.5)
    with pytest.raises(InvalidInputError, match="motion must be one of"):
        stewart_path("so3", 8)


@settings(max_examples=10, deadline=None)
@given(st.floats(0, 2 * np.pi), st.lists(st.floats(-1, 1), min_size=6, max_size=6))
def test_inverse_jacobian_and_its_derivative_by_finite_differences(platform, a, d):
    # ξ(g exp(hδ)) − ξ(g exp(−hδ)) / 2h = J⁻¹ δ ; the same for J⁻¹ itself (D J⁻¹[δ]).
    # Central differences, h = 1e-6: truncation ~h² ‖∂³‖ ~ 1e-12, rounding ~ε ξ/h ~ 1e-9.
    delta = np.asarray(d)
    assume(np.linalg.norm(delta) > 1e-3)
    R, p = platform_poses("se3", np.array([a]))
    g = pin.SE3(R[0], p[0])
    h = 1e-6

    def at(sign):
        gi = g * pin.exp6(pin.Motion(sign * h * delta))
        return gi.rotation[None], gi.translation[None]

    fd = (platform.leg_lengths(*at(1)) - platform.leg_lengths(*at(-1)))[0] / (2 * h)
    assert np.allclose(fd, platform.inverse_jacobian(R, p)[0] @ delta, atol=1e-7)
    fdJ = (platform.inverse_jacobian(*at(1)) - platform.inverse_jacobian(*at(-1)))[0] / (2 * h)
    an = platform.inverse_jacobian_derivative(R, p, delta[None])[0]
    assert np.allclose(fdJ, an, atol=1e-7)


def test_jacobian_derivative_through_forward_kinematics(platform):
    # ∂J/∂ξ^k by central differences of J at the poses with leg lengths ξ ± h e_k (forward
    # kinematics by Newton with exp6): relative error bound 1e-6 (measured 3e-9).
    alpha = np.array([0.7, 2.9, 5.1])
    R, p = platform_poses("se3", alpha)
    dJ = platform.jacobian_derivative(R, p)
    lengths = platform.leg_lengths(R, p)
    h = 1e-6
    for i in range(len(alpha)):
        g = pin.SE3(R[i], p[i])
        num = np.empty((6, 6, 6))
        for k in range(6):
            e = np.zeros(6)
            e[k] = h
            gp = platform.forward_kinematics(lengths[i] + e, g)
            gm = platform.forward_kinematics(lengths[i] - e, g)
            Jp = platform.jacobian(gp.rotation[None], gp.translation[None])[0]
            Jm = platform.jacobian(gm.rotation[None], gm.translation[None])[0]
            num[:, :, k] = (Jp - Jm) / (2 * h)
        assert np.abs(num - dJ[i]).max() <= 1e-6 * np.abs(dJ[i]).max()


def test_forward_kinematics_inverts_leg_lengths(platform):
    R, p = platform_poses("se3", np.array([1.3]))
    lengths = platform.leg_lengths(R, p)[0]
    g = platform.forward_kinematics(lengths, pin.SE3(np.eye(3), PLATFORM["s"]))
    assert np.allclose(g.rotation, R[0], atol=1e-10) and np.allclose(g.translation, p[0])
    # non-convergence is the one ConvergenceError, with the steps spent and the error reached
    with pytest.raises(ConvergenceError, match="did not converge in 2 steps") as info:
        platform.forward_kinematics(lengths, pin.SE3(np.eye(3), PLATFORM["s"]), max_iter=2)
    assert info.value.iterations == 2 and info.value.residual > 1e-12


def test_initial_wrench_from_virtual_work(runs):
    r = runs[("se3", N, "CCT K1")]
    J0 = stewart_path("se3", 2).J[0]
    assert np.allclose(J0.T @ r.force[0], TAU0, rtol=1e-12)


# -- observation 1): on T(3) the conclusions of Sec. VI-A ----------------------------------

def test_observation1_t3_same_as_two_link(runs):
    ct, ct2 = pair(runs, "t3", "CT K1")
    cct, cct2 = pair(runs, "t3", "CCT K1")
    # K_tt is symmetric for CT and CCT with K1; CT has a non-zero net work, CCT's vanishes
    assert skew_max(ct.K_cartesian[:, :3, :3]) < 1e-9
    assert skew_max(cct.K_cartesian[:, :3, :3]) < 1e-9
    # CT K1 net work: measured 69.2 J (README: 69.3 J at 7200 steps)
    assert ct2.work_cartesian > 10 and persists(ct.work_cartesian, ct2.work_cartesian)
    assert halves(cct.work_cartesian, cct2.work_cartesian) and halves(f3(cct), f3(cct2))
    # CCT K2 and ECT K1: asymmetric K_tt, force closes
    for label in ("CCT K2", "ECT K1 c1"):
        a, b = pair(runs, "t3", label)
        assert skew_max(a.K_cartesian[:, :3, :3]) > 0.1, label
        assert halves(f3(a), f3(b)), label
    # ECT K1: the net work grows linearly with |c|
    w = [runs[("t3", 2 * N, f"ECT K1 {c}")].work_cartesian for c in ("c1", "c2", "c3")]
    assert 0 < w[0] < w[1] < w[2]
    assert w[1] / w[0] == pytest.approx(2, rel=0.01) and w[2] / w[0] == pytest.approx(3, rel=0.01)
    # ECT K2 and CCT K4: the force is not a point function (force closure measured 10.7 N, 6.6 N)
    for label in ("ECT K2 c1", "CCT K4"):
        a, b = pair(runs, "t3", label)
        assert f3(b) > 5.0 and persists(f3(a), f3(b)), label
    # joint work = Cartesian work under CCT only
    for cs in FIG5_CASES:
        a, b = pair(runs, "t3", cs.label)
        gap_a = np.abs(a.W_cartesian - a.W_joint).max()
        gap_b = np.abs(b.W_cartesian - b.W_joint).max()
        if cs.mapping == "cct":
            assert halves(gap_a, gap_b) and gap_b < 1.0, cs.label  # J; measured 0.03–0.52
        else:
            assert gap_b > 10 and persists(gap_a, gap_b), cs.label  # J; measured 56–504


# -- observations 2)–5) on SE(3) ------------------------------------------------------------

def test_observation2_se3_exact_joint_stiffness_gives_point_force_under_cct(runs):
    for label in ("CCT K1", "CCT K2", "CCT K3"):
        a, b = pair(runs, "se3", label)
        assert halves(a.force_closure, b.force_closure), label
        assert b.force_closure < 1.5, label      # wrench norm; measured 0.48–1.12, |F0| = 215
    a, b = pair(runs, "se3", "CCT K4")
    assert b.force_closure > 10 and persists(a.force_closure, b.force_closure)  # measured 22.2


def test_observation3_se3_asymmetric_k2_does_work_under_cct(runs):
    k1, k1b = pair(runs, "se3", "CCT K1")
    k2, k2b = pair(runs, "se3", "CCT K2")
    # net work, J: measured 0.22 (K1) and 35.3 (K2; README 35.1 at 7200 steps)
    assert halves(k1.work_cartesian, k1b.work_cartesian) and abs(k1b.work_cartesian) < 0.5
    assert k2b.work_cartesian > 10 and persists(k2.work_cartesian, k2b.work_cartesian)


def test_observation4_se3_nonexact_k4_does_work_under_cct(runs):
    k3, k3b = pair(runs, "se3", "CCT K3")
    k4, k4b = pair(runs, "se3", "CCT K4")
    # net work, J: measured 0.45 (K3) and −32.1 (K4; README −32.6 at 7200 steps)
    assert halves(k3.work_cartesian, k3b.work_cartesian) and abs(k3b.work_cartesian) < 1.0
    assert abs(k4b.work_cartesian) > 10 and persists(k4.work_cartesian, k4b.work_cartesian)


def test_observation5_se3_cct_joint_and_cartesian_work_agree_for_any_k(runs):
    for k in STEWART_K:
        a, b = pair(runs, "se3", f"CCT {k}")
        gap_a = np.abs(a.W_cartesian - a.W_joint).max()
        gap_b = np.abs(b.W_cartesian - b.W_joint).max()
        # J; measured 0.29–0.48, against |W| up to 92–200 J along the path
        assert halves(gap_a, gap_b) and gap_b < 0.5, k


# -- observation 6), Fig. 8 --------------------------------------------------------------------

def test_observation6_fig8_wrench_from_skew_part_of_body_kc(runs):
    rels = []
    for steps in (N, 2 * N):
        r = runs[("se3", steps, "CCT K1")]
        rec = np.array([wrench_from_skew(K, frame="body") for K in r.K_cartesian])
        # (44): skew(K_C) is fixed by the wrench inside K_g, F = J⁻ᵀ τ, to rounding
        assert np.abs(rec - r.wrench).max() < 1e-9 * np.abs(r.wrench).max()
        assert max(skew_residual(K, F, frame="body") for K, F in
                   zip(r.K_cartesian[::50], r.wrench[::50], strict=True)) < 1e-12
        rel = np.linalg.norm(rec - r.force, axis=1) / np.linalg.norm(r.force, axis=1)
        rels.append(rel.max())
    # the curves overlap: the largest relative difference from the integrated wrench is the
    # integration error, 0.87 % at 900 steps, halving with the steps (0.11 % at 7200)
    assert rels[1] < 0.01
    assert halves(rels[0], rels[1])
    # the API figure (relative to the largest wrench on the path) behaves the same way
    d = [wrench_from_skew_path(runs[("se3", s, "CCT K1")])[1] for s in (N, 2 * N)]
    assert d[1] < 0.01 and halves(d[0], d[1])


def test_fig8_needs_cct_and_a_symmetric_joint_stiffness(runs):
    with pytest.raises(InvalidInputError, match="symmetric"):
        wrench_from_skew_path(runs[("se3", N, "CCT K2")])   # skew(K_θ) adds to skew(K_C)
    with pytest.raises(InvalidInputError, match="CCT"):
        wrench_from_skew_path(runs[("se3", N, "CT K1")])
    # and indeed for K2 the skew part no longer gives the wrench
    r = runs[("se3", N, "CCT K2")]
    rec = np.array([wrench_from_skew(K, frame="body") for K in r.K_cartesian])
    assert np.abs(rec - r.wrench).max() > 0.1 * np.abs(r.wrench).max()
