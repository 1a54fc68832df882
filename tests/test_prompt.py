"""The PROMPT procedure of the second paper (stiffness_pin.studies.prompt): the HPV theorem, the
identities of steps (ii)–(v), the tuning of Sec. 4, Pinocchio's Jacobian against Appendix I, and
the comparison with the direct solve of the same physics.

Tolerances: the identities are exact in real arithmetic; each is checked to 1e-12 relative to the
sum of the absolute values of the terms that enter it (a few roundings of ε ≈ 2.2e-16 each, so
1e-12 leaves three orders of margin and still fails on any wrong coefficient).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy.optimize import brentq

import stiffness_pin as sp
from stiffness_pin.errors import InvalidInputError, SingularConfigurationError, StiffnessPinError
from stiffness_pin.kinematics import jacobian
from stiffness_pin.mappings import stiffness_from_arrays
from stiffness_pin.robot import load_robot
from stiffness_pin.robot_catalog import project_robots_dir
from stiffness_pin.studies import prompt as P
from stiffness_pin.studies.errors import (
    EqualStiffnessError,
    UntunableError,
    ZeroAdapterDenominatorError,
    ZeroCoefficientError,
)

RTOL = 1e-12
REPO = Path(__file__).resolve().parent.parent
ARM = P.wrist_arm()  # the paper's arm, l1 = 0.29 m, l2 = 0.23 m

coef = st.floats(0.1, 10.0).flatmap(lambda m: st.sampled_from([m, -m]))
angle = st.floats(-np.pi, np.pi)
lengths = st.floats(0.05, 1.0)


def steel_rod(diameter=0.03, length=P.L1):
    return P.link_stiffness(P.solid_circular_section(diameter), "steel", length)


def close(lhs, rhs, terms, rtol=RTOL):
    """|lhs − rhs| <= rtol · Σ|terms|, elementwise."""
    return np.all(np.abs(np.asarray(lhs) - np.asarray(rhs)) <= rtol * np.asarray(terms))


# -- the primer value theorem (Appendix II) ------------------------------------------------

@settings(max_examples=60, deadline=None)
@given(st.integers(2, 6).flatmap(lambda n: st.tuples(
    st.lists(coef, min_size=n, max_size=n),
    st.lists(st.floats(-10, 10, allow_subnormal=False), min_size=n, max_size=n),
    st.floats(-100, 100, allow_subnormal=False))))
def test_primer_value_satisfies_both_equations(data):
    a, c, d = (np.array(data[0]), np.array(data[1]), data[2])
    r = P.primer_ratios(a)
    den = c @ r
    # well-posed: the denominator of h is not a cancellation of its terms
    assume(abs(den) > 1e-3 * np.sum(np.abs(c * r)) and abs(den) > 1e-6)
    X, h = P.primer_value(a, c, d=d)
    # constraint Σ c_i X_i = d and pivotal Σ a_i X_i = a_n h (the theorem's b)
    assert close(c @ X, d, np.sum(np.abs(c * X)) + abs(d))
    assert close(a @ X, a[-1] * h, np.sum(np.abs(a * X)))
    # with that b known the theorem returns the same solution
    X2, h2 = P.primer_value(a, b=a[-1] * h)
    assert close(X2, X, np.abs(X)) and close(h2, h, abs(h))


@settings(max_examples=40, deadline=None)
@given(st.integers(2, 6).flatmap(lambda n: st.lists(coef, min_size=n, max_size=n)),
       st.floats(-100, 100, allow_subnormal=False))
def test_primer_value_with_b_known(a, b):
    a = np.array(a)
    X, h = P.primer_value(a, None, b=b)
    assert h == b / a[-1]
    assert close(a @ X, b, np.sum(np.abs(a * X)) + abs(b))


def test_primer_value_explicit_forms():
    # the printed formulas, n = 3: X = [−h, (a1/a2 − 1) h, (a2/a3 + 1) h],
    # h = d / (−c1 + c2 (a1/a2 − 1) + c3 (a2/a3 + 1))
    a, c, d = np.array([2.0, 5.0, 4.0]), np.array([1.0, 3.0, -2.0]), 7.0
    X, h = P.primer_value(a, c, d)
    h_ref = d / (-c[0] + c[1] * (a[0] / a[1] - 1) + c[2] * (a[1] / a[2] + 1))
    assert h == pytest.approx(h_ref, rel=1e-15)
    np.testing.assert_allclose(X, [-h, (0.4 - 1) * h, (1.25 + 1) * h], rtol=1e-15)
    # n = 2 and n = 5 (two middle unknowns)
    X, h = P.primer_value([3.0, 2.0], [1.0, 1.0], d=1.0)
    np.testing.assert_allclose(X, [-h, 2.5 * h], rtol=1e-15)
    np.testing.assert_allclose(P.primer_ratios([1.0, 2.0, 4.0, 8.0, 16.0]),
                               [-1, -0.5, -0.5, -0.5, 1.5], rtol=1e-15)


# -- P(1) link stiffness ------------------------------------------------------------------

def test_sections_and_link_stiffness():
    s = P.solid_circular_section(0.03)
    assert s.area == pytest.approx(np.pi * 0.03**2 / 4, rel=1e-15)
    assert s.i_y == s.i_z == pytest.approx(np.pi * 0.03**4 / 64, rel=1e-15)
    # a tube with no bore is the solid bar; a tube subtracts the bore's area and moment
    t0 = P.hollow_circular_section(0.03, 0.0)
    assert (t0.area, t0.i_y) == pytest.approx((s.area, s.i_y), rel=1e-15)
    t = P.hollow_circular_section(0.04, 0.03)
    b = P.solid_circular_section(0.04)
    assert t.area == pytest.approx(b.area - s.area, rel=1e-14)
    assert t.i_y == pytest.approx(b.i_y - s.i_y, rel=1e-14)
    # rectangle: I along the height goes with the cube of the height (P(1) pairs I_y with δy)
    r = P.rectangular_section(0.04, 0.02)
    assert (r.area, r.i_y, r.i_z) == pytest.approx((8e-4, 0.02 * 0.04**3 / 12,
                                                    0.04 * 0.02**3 / 12), rel=1e-15)
    K = P.link_stiffness(r, "aluminium", 0.5)
    E = 68.9e9  # the handbook modulus of aluminium 6061-T6 (MATERIALS)
    np.testing.assert_allclose(K, np.diag([8e-4 * E / 0.5, 3 * E * r.i_y / 0.125,
                                           3 * E * r.i_z / 0.125]), rtol=1e-15)
    assert P.link_stiffness(r, 68.9e9, 0.5) == pytest.approx(K)
    assert P.material("Aluminum") is P.MATERIALS["aluminium"]
    # steel: the handbook 200 GPa (MATERIALS); a numeric string is read as Pa
    assert P.youngs_modulus("steel") == 200e9 and P.youngs_modulus("2.1e11") == 2.1e11
    assert P.parse_section("hollow:0.04,0.03") == t
    assert P.parse_section("rect:0.04,0.02") == r


def test_bending_stiffness_is_the_cantilever_tip_stiffness():
    # 3EI/L³ of P(1) is the tip stiffness of a cantilever: check it against the Euler–Bernoulli
    # deflection integrated numerically, w(L) = ∫0^L (L − s) M(s)/(EI) ds with M(s) = F (L − s).
    s, E, L, F = P.solid_circular_section(0.02), 200e9, 0.4, 1.0
    x = np.linspace(0.0, L, 20001)
    curvature_moment = F * (L - x) ** 2 / (E * s.i_y)
    w = np.sum((curvature_moment[1:] + curvature_moment[:-1]) / 2 * np.diff(x))
    # trapezoid error on a quadratic: O(L³ h²) relative ~ 1e-9
    assert F / w == pytest.approx(P.link_stiffness(s, E, L)[1, 1], rel=1e-8)


# -- Appendix I: Pinocchio's Jacobian and its derivative -----------------------------------

@settings(max_examples=25, deadline=None)
@given(lengths, lengths, angle, angle, angle)
def test_pinocchio_jacobian_equals_appendix_one(l1, l2, t1, t2, t3):
    arm = P.wrist_arm(round(l1, 3), round(l2, 3))  # rounded: the arm cache stays small
    l1, l2 = round(l1, 3), round(l2, 3)
    J, dJ = P.task_kinematics(arm, (t1, t2, t3))
    np.testing.assert_allclose(J, P.appendix_jacobian(l1, l2, (t1, t2, t3)), rtol=0, atol=1e-12)
    np.testing.assert_allclose(dJ, P.appendix_jacobian_derivative(l1, l2, (t1, t2, t3)),
                               rtol=0, atol=1e-12)


def test_jacobian_derivative_against_central_differences():
    arm = P.wrist_arm()
    theta = np.array([0.4, -1.3, 0.7])
    _, dJ = P.task_kinematics(arm, theta)
    eps = 1e-6
    for k in range(3):
        e = np.zeros(3)
        e[k] = eps
        fd = (P.task_kinematics(arm, theta + e)[0] - P.task_kinematics(arm, theta - e)[0]) / (
            2 * eps)
        # O(ε²)·|J'''| ~ 1e-13 plus rounding ε_mach/ε ~ 1e-10
        np.testing.assert_allclose(dJ[:, :, k], fd, rtol=0, atol=1e-8)


def test_shipped_urdf_is_the_generated_arm():
    path = project_robots_dir() / "two_link_wrist.urdf"
    assert path.read_text() == P.wrist_arm_urdf()
    robot = load_robot(path)
    assert robot.joint_names == ["joint1", "joint2", "wrist"] and robot.tip == "tip"
    q = np.array([0.3, 0.9, -0.4])
    np.testing.assert_allclose(jacobian(robot, q, frame="world_aligned")[[0, 1, 5]],
                               P.appendix_jacobian(P.L1, P.L2, q), atol=1e-12)
    # user-chosen lengths reach the model
    np.testing.assert_allclose(P.task_kinematics(P.wrist_arm(0.5, 0.1), q)[0],
                               P.appendix_jacobian(0.5, 0.1, q), atol=1e-12)
    assert P.wrist_arm(0.5, 0.1).tip_position(q)[:2] == pytest.approx(
        [0.5 * np.cos(0.3) + 0.1 * np.cos(1.2), 0.5 * np.sin(0.3) + 0.1 * np.sin(1.2)], abs=1e-14)


# -- steps (ii)–(iv): P(7), P(iii), P(iv) ---------------------------------------------------

@settings(max_examples=40, deadline=None)
@given(st.floats(1e5, 1e9), st.floats(1e3, 1e7), st.floats(1e3, 1e7), st.floats(-500, 500),
       angle, st.floats(0.2, 3.0))
def test_prompt_steps_identities(k11, k22, k33, f_y, t1, t2):
    assume(abs(k11 - k22) > 1e-3 * k11 and abs(f_y) > 1e-3)
    r = P.prompt_procedure(ARM, (t1, t2), [k11, k22, k33], f_y)
    h = r.h
    # P(7): h = F_y / (K22 (K11/K22 − 1))
    assert close(h, f_y / (k22 * (k11 / k22 - 1)), abs(h))
    # P(iii), read K22/K33: ΔX = [−h, (K11/K22 − 1) h, (K22/K33 + 1) h]
    assert close(r.delta_x, [-h, (k11 / k22 - 1) * h, (k22 / k33 + 1) * h], np.abs(r.delta_x))
    # P(6): the constraint is met, K22 δy = F_y
    assert close(k22 * r.delta_x[1], f_y, abs(f_y))
    # P(iv), read δx: F = [K11 δx, F_y, K33 δz]; P(5): Σ K_ii δ_i = F_v = ΣF = K33 h
    assert close(r.force, [k11 * r.delta_x[0], f_y, k33 * r.delta_x[2]], np.abs(r.force))
    assert close(r.f_v, k33 * h, np.sum(np.abs(r.force)))
    assert close(r.pivotal @ r.delta_x, r.f_v, np.sum(np.abs(r.force)))


def test_complementary_and_joint_stiffness():
    # K_c of P(8) from Pinocchio's ∂J/∂θ equals the planar closed form: with p the tip position
    # and p2 = l2 (c12, s12), K_c = −[[p·F, p2·F, 0], [p2·F, p2·F, 0], [0, 0, 0]] (forces x, y)
    theta = (0.8, 1.4)
    K = steel_rod()
    r = P.prompt_procedure(ARM, theta, K, -50.0)
    F = r.force
    p = np.array([P.L1 * np.cos(0.8) + P.L2 * np.cos(2.2), P.L1 * np.sin(0.8) + P.L2 * np.sin(2.2)])
    p2 = P.L2 * np.array([np.cos(2.2), np.sin(2.2)])
    a, b = p @ F[:2], p2 @ F[:2]
    np.testing.assert_allclose(r.k_complementary, -np.array([[a, b, 0], [b, b, 0], [0, 0, 0]]),
                               atol=1e-12)
    # P(4): K_θ = K_c + Jᵀ K J with Appendix I's J; P(3): τ = Jᵀ F
    J = P.appendix_jacobian(P.L1, P.L2, theta)
    np.testing.assert_allclose(r.k_theta, r.k_complementary + J.T @ K @ J, rtol=1e-13)
    np.testing.assert_allclose(r.tau, J.T @ F, rtol=1e-13, atol=1e-13)


# -- step (v) and the tuning of Sec. 4 -----------------------------------------------------

@settings(max_examples=30, deadline=None)
@given(angle, st.floats(0.2, 3.0), st.sampled_from(["steel", "aluminium", "titanium"]),
       st.floats(0.01, 0.06), st.floats(-500, 500))
def test_joint_rotation_and_tuned_matrix(t1, t2, mat, diameter, f_y):
    assume(abs(f_y) > 1e-2)
    K = P.link_stiffness(P.solid_circular_section(diameter), mat, P.L1)
    try:
        r = P.prompt_procedure(ARM, (t1, t2), K, f_y)
    except (ZeroCoefficientError, UntunableError):
        assume(False)  # measure-zero degenerate configurations, tested separately
    Kt, dt, tau = r.k_theta, r.delta_theta, r.tau
    scale = np.abs(Kt) @ np.abs(dt) + np.abs(tau)
    # P(10): only the first row of (9) holds, with Δθ of the theorem and h_θ = τ1 / K_θ13
    assert close(r.h_theta, tau[0] / Kt[0, 2], abs(r.h_theta))
    assert close(dt, [-r.h_theta, (Kt[0, 0] / Kt[0, 1] - 1) * r.h_theta,
                      (Kt[0, 1] / Kt[0, 2] + 1) * r.h_theta], np.abs(dt))
    assert close(r.residual[0], 0.0, scale[0])
    # Sec. 4: K_θT = K_θ − diag(λ) and K_θT Δθ = Jᵀ F (P(11)); λ1 vanishes (row 1 held)
    T = r.k_theta_tuned
    np.testing.assert_array_equal(T - np.diag(np.diag(T)), Kt - np.diag(np.diag(Kt)))
    assert close(np.diag(Kt) - np.diag(T), r.tuners, np.abs(np.diag(Kt)))
    assert close(T @ dt, tau, scale)
    assert close(r.torque, tau, scale)
    assert abs(r.tuners[0] * dt[0]) <= RTOL * scale[0]
    # the printed sign of λ would double the residual instead of removing it (Sec. 4; README)
    printed = Kt + np.diag(r.tuners)
    assert close(printed @ dt - tau, 2 * r.residual, scale)


# -- the comparison against the direct solve -----------------------------------------------

def test_comparison_against_direct_solve():
    K = steel_rod()
    k11, k22, k33 = np.diag(K)
    f_y = -50.0
    cmp = P.compare_prompt(ARM, (1.21, -1.09), K, f_y)
    # direct solve of P(1) under the payload alone
    np.testing.assert_allclose(cmp.delta_x_direct, [0.0, f_y / k22, 0.0], rtol=1e-15)
    # PROMPT's δy is the direct one (the constraint P(6) is that row); δx, δφ are not zero
    assert cmp.prompt.delta_x[1] == pytest.approx(f_y / k22, rel=1e-14)
    np.testing.assert_allclose(cmp.deflection_error, [-cmp.prompt.h, 0.0, 2 * cmp.prompt.h],
                               rtol=1e-14, atol=1e-20)  # K22 = K33 for a round bar
    # PROMPT's force: F_x = −K11 h = −K11 F_y/(K11 − K22) ≈ −F_y. For a round bar K11/K22 =
    # A L²/(3I) = 16 L²/(3 D²) = ρ, so ‖ΔF‖/|F_y| = √(ρ² + 4)/(ρ − 1), whatever E.
    rho = 16 * P.L1**2 / (3 * 0.03**2)
    assert k11 / k22 == pytest.approx(rho, rel=1e-14)
    assert cmp.force_error[0] == pytest.approx(-f_y * rho / (rho - 1), rel=1e-14)
    assert cmp.relative_force_error == pytest.approx(np.sqrt(rho**2 + 4) / (rho - 1), rel=1e-14)
    # the closed form above to six digits (ρ = 498.4), the figure the README prints
    assert cmp.relative_force_error == pytest.approx(1.00202, abs=1e-5)
    # the CCT joint stiffness solves (9) with the physical load and maps back to K by (32)
    J, dJ = cmp.prompt.J, cmp.prompt.dJ
    np.testing.assert_allclose(cmp.k_theta_cct @ cmp.delta_theta_cct, J.T @ cmp.force_physical,
                               rtol=1e-10, atol=1e-12)
    k_g = np.einsum("rjk,r->jk", dJ, cmp.force_physical)
    back = stiffness_from_arrays(J, cmp.k_theta_cct, k_g, cmp.force_physical, mapping="cct")
    np.testing.assert_allclose(back.K, K, rtol=1e-9, atol=1e-6 * k22)
    # (9) solved exactly with PROMPT's own K_θ and F
    np.testing.assert_allclose(cmp.prompt.k_theta @ cmp.delta_theta_prompt_solve, cmp.prompt.tau,
                               rtol=1e-10, atol=1e-12)


def test_comparison_table_figures():
    rows = P.comparison_table(P.DEFAULT_THETA)
    assert len(rows) == 6 and {r["material"] for r in rows} == {"steel", "aluminium"}
    for row in rows:
        # measured (README): step (v)'s particular solution is off by 124 %–336 %; solving all of
        # (9) with PROMPT's K_θ and F instead is within 0.3 % (its δx, δφ are O(K22/K11) ≈ 2e-3
        # of δy); the tuned K_θT has a negative eigenvalue
        assert row["relative_rotation_error"] > 1.0
        assert row["relative_solve_error"] < 3e-3
        assert row["tuned_min_eigenvalue"] < 0
        assert row["dy_prompt"] == pytest.approx(row["dy_direct"], rel=1e-14)


# -- degenerate and invalid inputs ---------------------------------------------------------

def test_exceptions_live_in_the_family_and_derive_from_the_core():
    errors = sp.studies.errors
    for name in ("DegenerateInputError", "ZeroCoefficientError", "ZeroAdapterDenominatorError",
                 "EqualStiffnessError", "UntunableError"):
        assert getattr(P, name) is getattr(errors, name)
        assert issubclass(getattr(errors, name), StiffnessPinError)
    assert issubclass(errors.DegenerateInputError, InvalidInputError)
    assert issubclass(errors.EqualStiffnessError, errors.ZeroAdapterDenominatorError)
    for name in ("ZeroCoefficientError", "ZeroAdapterDenominatorError", "UntunableError"):
        assert issubclass(getattr(errors, name), errors.DegenerateInputError)


def test_degenerate_primer_inputs():
    with pytest.raises(ZeroCoefficientError, match=r"a\[1\]") as exc:
        P.primer_value([1.0, 0.0, 2.0], [0, 1, 0], d=1.0)
    assert exc.value.index == 1 and isinstance(exc.value, InvalidInputError)
    with pytest.raises(ZeroCoefficientError, match=r"a\[2\]"):
        P.primer_value([1.0, 3.0, 0.0], b=1.0)
    # a_1 is not a divisor: allowed
    X, h = P.primer_value([0.0, 3.0, 2.0], b=4.0)
    assert h == 2.0  # b / a_3 = 4 / 2
    # c orthogonal to the ratios r = [−1, −2/3... ]: no h
    a = np.array([1.0, 3.0, 2.0])
    r = P.primer_ratios(a)
    c = np.array([r[1], -r[0], 0.0])  # c·r = 0
    with pytest.raises(ZeroAdapterDenominatorError, match="does not determine h") as exc:
        P.primer_value(a, c, d=1.0)
    assert abs(exc.value.denominator) < 1e-15


@pytest.mark.parametrize("bad, match", [
    (dict(a=[1.0], c=[1.0], d=1.0), "a must be a vector of at least 2"),
    (dict(a=[1.0, 2.0], c=[1.0], d=1.0), "c must be a vector of length 2"),
    (dict(a=[1.0, 2.0], c=[1, 1], d=1.0, b=2.0), "exactly one of d"),
    (dict(a=[1.0, 2.0], c=[1, 1]), "exactly one of d"),
    (dict(a=[1.0, np.nan], b=1.0), "a must contain only finite"),
    (dict(a=[1.0, 2.0], d=1.0), "c .the constraint coefficients. is required"),
    (dict(a=[[1.0, 2.0]], b=1.0), "a must be a vector"),
])
def test_invalid_primer_inputs(bad, match):
    with pytest.raises(InvalidInputError, match=match):
        P.primer_value(**bad)


def test_equal_stiffness_k11_k22():
    with pytest.raises(EqualStiffnessError, match="K11 = K22"):
        P.prompt_procedure(ARM, (0.5, 1.0), [5e5, 5e5, 3e5], -10.0)
    # also caught as the general zero-denominator error
    with pytest.raises(ZeroAdapterDenominatorError, match="K11 = K22"):
        P.prompt_procedure(ARM, (0.5, 1.0), [5e5, 5e5 * (1 + 1e-14), 3e5], -10.0)


def test_zero_first_row_entry_of_k_theta():
    # find θ2 where K_θ12 = 0 (it changes sign between 2.0 and 2.5 at θ1 = 1.0) and run there
    K = steel_rod()

    force = P.prompt_procedure(ARM, (1.0, 2.0), K, -50.0).force  # ΔX, F do not depend on θ

    def k12(t2):  # K_θ12 of P(4), outside the procedure (which refuses the root)
        J, dJ = P.task_kinematics(ARM, (1.0, t2))
        return (np.einsum("rjk,r->jk", dJ, force) + J.T @ K @ J)[0, 1]

    assert k12(2.0) * k12(2.5) < 0
    t2 = brentq(k12, 2.0, 2.5, xtol=1e-15, rtol=4 * np.finfo(float).eps)
    with pytest.raises(ZeroCoefficientError, match="K_θ12"):
        P.prompt_procedure(ARM, (1.0, t2), K, -50.0)


def test_untunable_inputs():
    with pytest.raises(UntunableError, match="f_y = 0"):
        P.prompt_procedure(ARM, (0.5, 1.0), steel_rod(), 0.0)
    with pytest.raises(UntunableError, match="Δθ_2") as exc:
        P.tuning_multipliers(np.eye(3), [1.0, 0.0, 2.0], [1.0, 1.0, 1.0])
    assert exc.value.index == 1


K_ROD = steel_rod()


@pytest.mark.parametrize("case, match", [
    (lambda: P.prompt_procedure(ARM, (0.5,), K_ROD, -10.0), "theta must be the joint angles"),
    (lambda: P.prompt_procedure(ARM, (0.5, 1.0, 0.0, 1.0), K_ROD, -10.0), "theta must be"),
    (lambda: P.prompt_procedure(ARM, (0.5, np.inf), K_ROD, -10.0), "theta must contain only"),
    (lambda: P.prompt_procedure(ARM, (0.5, 1.0), [1e8, -1e5, 1e5], -10.0),
     "k_x must have positive diagonal"),
    (lambda: P.prompt_procedure(ARM, (0.5, 1.0), K_ROD + 1.0, -10.0), "k_x must be diagonal"),
    (lambda: P.prompt_procedure(ARM, (0.5, 1.0), K_ROD, np.nan), "f_y must contain only"),
    # the robot comes first and is required (no default arm)
    (lambda: P.prompt_procedure(None, (0.5, 1.0), K_ROD, -10.0), "robot must be a Robot"),
    (lambda: P.task_kinematics(load_robot("two-link"), (0.5, 1.0)), "robot must have 3 joints"),
    (lambda: P.compare_prompt(ARM, (0.5, 1.0), K_ROD, -10.0, max_condition=0.5),
     "max_condition must be a number >= 1"),
    (lambda: P.compare_prompt(ARM, (0.5, 1.0), K_ROD, -10.0, max_condition="x"),
     "max_condition must be a number >= 1"),
    (lambda: P.wrist_arm(0.0, 0.2), "l1 must be positive"),
    (lambda: P.solid_circular_section(-0.01), "diameter must be positive"),
    (lambda: P.hollow_circular_section(0.03, 0.03), "inner_diameter must satisfy"),
    (lambda: P.rectangular_section(0.02, 0.0), "width must be positive"),
    (lambda: P.parse_section("square:0.02"), "section must be 'solid:D'"),
    (lambda: P.parse_section("hollow:0.02"), "section must be 'solid:D'"),
    (lambda: P.material("wood"), "material must be one of"),
    (lambda: P.youngs_modulus(-1.0), "youngs_modulus must be positive"),
    (lambda: P.link_stiffness("solid", "steel", 0.3), "section must be a Section"),
    (lambda: P.link_stiffness(P.solid_circular_section(0.02), "steel", 0.0),
     "length must be positive"),
])
def test_invalid_inputs(case, match):
    with pytest.raises(InvalidInputError, match=match):
        case()


def test_singular_comparison_is_reported():
    # a CCT joint stiffness beyond the accepted condition number raises with the figure
    with pytest.raises(SingularConfigurationError, match="CCT joint stiffness") as exc:
        P.compare_prompt(ARM, (0.5, 0.0), steel_rod(), -50.0, max_condition=1e6)
    assert exc.value.condition_number > 1e6 and exc.value.limit == 1e6
