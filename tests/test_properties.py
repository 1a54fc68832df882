"""Symmetry, exactness and the SE(3) skew structure (27), (31b), (44)–(47), Fig. 8."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from support import ect_reference, robot, two_link_closed_form, well_conditioned_configuration

import stiffness_pin as sp

SKEW_ROBOTS = ("ur5", "panda", "kinova", "xarm7")  # panda and xarm7 are redundant (n = 7)


@pytest.mark.parametrize("name", SKEW_ROBOTS)
@pytest.mark.parametrize("frame", ("body", "spatial"))
def test_cct_skew_part_is_fixed_by_the_wrench(name, frame, rng):
    """skew(K_C) = ±½ [[0, [f]], [[f], [m]]] (44)–(47), body +, spatial −, to round-off."""
    r = robot(name)
    for _ in range(4):
        q = well_conditioned_configuration(r, rng)
        F = rng.normal(size=6) * rng.choice([1.0, 30.0, 300.0])  # light to heavy loads (N, N·m)
        K = sp.cartesian_stiffness(r, q, r.nominal_stiffness, F, wrench_frame=frame,
                                   frame=frame).K
        # round-off of two LU solves with cond(J) < 200: ~1e-13 relative to ‖K‖ (measured 1e-15)
        assert sp.skew_residual(K, F, frame=frame) <= 1e-9
        # the other frame's identity (opposite sign, other axes) misses by ≈ 2× its norm
        other = "spatial" if frame == "body" else "body"
        assert sp.skew_residual(K, F, frame=other, relative=False) > 0.5 * np.linalg.norm(
            sp.properties.skew_identity(F, other))
        F_back = sp.wrench_from_skew(K, frame=frame)
        assert np.abs(F_back - F).max() <= 1e-9 * np.linalg.norm(K)


def test_world_aligned_frame_has_no_skew_identity(rng):
    r = robot("ur5")
    q = well_conditioned_configuration(r, rng)
    F = np.array([20.0, -10.0, 40.0, 2.0, -1.0, 3.0])  # any wrench with force and moment
    K = sp.cartesian_stiffness(r, q, r.nominal_stiffness, F, frame="world_aligned").K
    for frame in ("body", "spatial"):
        # neither identity holds: the mismatch is of the order of the identity (measured ≥ 0.99×)
        mismatch = sp.skew_residual(K, F, frame=frame, relative=False)
        assert mismatch > 0.1 * np.linalg.norm(sp.properties.skew_identity(F, frame))
    with pytest.raises(sp.InvalidInputError, match="world_aligned"):
        sp.properties.skew_identity(F, "world_aligned")


def test_skew_identity_is_45_after_reordering():
    """In the paper's [m; f] order the body identity reads ½ [[[m], [f]], [[f], 0]] (45)."""
    f = np.array([1.0, 2.0, 3.0])  # any force and moment: dyadic values, so the
    m = np.array([-0.5, 0.25, 4.0])  # comparisons below are exact (array_equal)
    ours = sp.properties.skew_identity(np.concatenate([f, m]), "body")
    paper = 0.5 * np.block([[pin.skew(m), pin.skew(f)],
                            [pin.skew(f), np.zeros((3, 3))]])
    assert np.array_equal(sp.reorder(ours), paper)
    # (44): [K_skew]_ij = −½ C_ij^k F_k with the structure constants (6) in the paper's order:
    # the C_ij^k = 1 entries as printed in (6), the −1 ones by antisymmetry in i, j
    C = np.zeros((6, 6, 6))
    for (i, j, k) in [(1, 2, 3), (3, 1, 2), (2, 3, 1), (1, 5, 6), (2, 6, 4), (3, 4, 5),
                      (4, 2, 6), (5, 3, 4), (6, 1, 5)]:
        C[i - 1, j - 1, k - 1] = 1.0
        C[j - 1, i - 1, k - 1] = -1.0
    F_paper = np.concatenate([m, f])
    eq44 = -0.5 * np.einsum("ijk,k->ij", C, F_paper)
    assert np.array_equal(eq44, paper)


def test_reorder_is_an_involution(rng):
    K = rng.normal(size=(6, 6))
    P = np.block([[np.zeros((3, 3)), np.eye(3)], [np.eye(3), np.zeros((3, 3))]])
    assert np.array_equal(sp.reorder(K), P @ K @ P)
    assert np.array_equal(sp.reorder(sp.reorder(K)), K)
    v = np.arange(6.0)
    assert np.array_equal(sp.reorder(v), [3, 4, 5, 0, 1, 2])
    with pytest.raises(sp.InvalidInputError, match=r"6-vector or a \(6, 6\) matrix"):
        sp.reorder(np.ones(5))


# the two-link joint stiffness fields of Sec. VI-A, (61)–(64)
K1 = lambda x: np.diag([10.0, 20.0])
K2 = lambda x: np.array([[10.0, 0.0], [10.0, 20.0]])
K3 = lambda x: np.diag([10 * np.sin(x[0]), 20 * np.cos(x[1])])
K4 = lambda x: np.diag([10 * np.sin(x[1]), 20 * np.cos(x[0])])


@pytest.mark.parametrize(("field", "symmetric", "exact"), [
    (K1, True, True), (K2, False, True), (K3, True, True), (K4, True, False)])
def test_two_link_fields_symmetry_and_exactness(field, symmetric, exact, rng):
    for _ in range(5):
        x = rng.uniform(-np.pi, np.pi, size=2)
        rep = sp.check_field(field, x)
        assert rep.symmetric is symmetric
        if exact:
            assert rep.exact
            assert rep.exactness_residual <= 1e-8  # central differences of smooth fields
        else:
            # ∂K_11/∂ξ² = 10 cos ξ² and ∂K_22/∂ξ¹ = −20 sin ξ¹, while ∂K_12 = ∂K_21 = 0:
            # the residual is the larger of the two (central differences: O(h²) ≈ 1e-9)
            expected = max(10 * abs(np.cos(x[1])), 20 * abs(np.sin(x[0])))
            assert rep.exactness_residual == pytest.approx(expected, rel=1e-6)
            assert rep.exact is bool(expected <= rep.exactness_tolerance)
        assert rep.conservative is (rep.symmetric and rep.exact)
        assert sp.properties.is_exact(field, x) is rep.exact


def test_cartesian_field_exactness_on_t3(rng):
    """(27): a Hessian field is exact and symmetric; a rotated-gradient field is not exact."""
    def hessian_field(x):
        a, b, c = x
        # Hessian of Φ = a² b + sin(c) + a c³
        return np.array([[2 * b, 2 * a, 3 * c * c], [2 * a, 0.0, 0.0],
                         [3 * c * c, 0.0, -np.sin(c) + 6 * a * c]])

    def not_exact(x):
        return np.diag([x[1], x[2], x[0]]) + 1.0

    x = rng.normal(size=3)
    assert sp.check_field(hessian_field, x).conservative
    rep = sp.check_field(not_exact, x)
    assert rep.symmetric and not rep.exact
    # ∂K_00/∂x¹ = 1 against ∂K_01/∂x⁰ = 0 (and likewise for the other diagonal entries): the
    # residual is exactly 1; central differences of a linear field are exact up to rounding
    assert rep.exactness_residual == pytest.approx(1.0, rel=1e-6)


def test_field_checks_reject_bad_fields():
    with pytest.raises(sp.InvalidInputError, match="square matrix"):
        sp.check_field(lambda x: np.ones((2, 3)), np.zeros(2))
    with pytest.raises(sp.InvalidInputError, match="matrices at a point"):
        sp.check_field(lambda x: np.eye(3), np.zeros(2))
    with pytest.raises(sp.InvalidInputError, match="finite"):
        sp.check_field(K1, np.array([np.nan, 0.0]))


def test_is_symmetric():
    assert sp.properties.is_symmetric(np.eye(3))
    assert not sp.properties.is_symmetric(np.array([[1.0, 2.0], [0.0, 1.0]]))
    # ‖K − Kᵀ‖_F = √2·1e-12 against ‖K‖_F ≈ √2: 1e-12 relative, inside rtol = 1e-9, not 1e-13
    assert sp.properties.is_symmetric(np.array([[1.0, 1e-12], [0.0, 1.0]]), rtol=1e-9)
    assert not sp.properties.is_symmetric(np.array([[1.0, 1e-12], [0.0, 1.0]]), rtol=1e-13)
    with pytest.raises(sp.InvalidInputError, match="square"):
        sp.properties.is_symmetric(np.ones((2, 3)))


_wrenches = st.lists(st.floats(-200, 200, allow_nan=False), min_size=6, max_size=6)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), wrench=_wrenches,
       name=st.sampled_from(["ur5", "panda", "kinova"]), frame=st.sampled_from(["body", "spatial"]))
def test_property_skew_identity_and_ect(seed, wrench, name, frame):
    """Over random configurations and wrenches: (44)/(47) hold, and ECT equals the joint-space
    form (57) (square arms; (58) on an independent compliance-form CCT for the Panda)."""
    r = robot(name)
    q = well_conditioned_configuration(r, np.random.default_rng(seed))
    F = np.asarray(wrench)
    cct = sp.cartesian_stiffness(r, q, r.nominal_stiffness, F, wrench_frame=frame, frame=frame)
    assert sp.skew_residual(cct.K, F, frame=frame) <= 1e-9
    c = np.linspace(-1.0, 1.0, 6)  # any c of length 6 (57)
    ect = sp.cartesian_stiffness(r, q, r.nominal_stiffness, F, wrench_frame=frame, frame=frame,
                                 mapping="ect", c=c)
    ref = ect_reference(r, q, r.nominal_stiffness, F, c, frame)
    # rounding of K ≲ 1e-15 κ(K) with κ(K) ≲ cond(J)² κ(K_θ) < 4e4 · 7 (measured ≤ 1e-13)
    assert np.allclose(ect.K, ref, rtol=0, atol=1e-9 * np.abs(cct.K).max())


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), scale=st.floats(1.0, 1e5))
def test_property_round_trip_two_link(seed, scale):
    r = robot("two-link")
    rng = np.random.default_rng(seed)
    q = well_conditioned_configuration(r, rng, space="planar", limit=50)
    Kt = np.diag(rng.uniform(1, 10, size=2)) * scale
    f = rng.normal(size=2) * scale * 0.01  # |f| ~ 1 % of K_θ: K_θ − K_g stays far from singular
    res = sp.cartesian_stiffness(r, q, Kt, f, space="planar")
    # the forward map against the closed form of Sec. VI-A, ~κ(J)² ε ≲ 3e-13 for cond(J) < 50
    _, _, _, K = two_link_closed_form(r.theta_from_configuration(q), np.diag(Kt), f)
    assert np.allclose(res.K, K, rtol=0, atol=1e-11 * np.abs(K).max())
    back = sp.joint_stiffness(r, q, res.K, f, space="planar")
    assert np.allclose(back, Kt, rtol=1e-9, atol=1e-9 * scale)
