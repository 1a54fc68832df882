"""Closed-path integration (68a–d) and the two-link study of Sec. VI-A (Fig. 5).

The scheme is first order (matrices at the start of each step), so a point function shows a
closure error that halves when the steps double; tests compare runs at N and 2N steps. N = 900
keeps the whole file to a few seconds; the paper's 7200-step figures are in the README and the
benchmarks. Tolerance on the ratio: 0.5 ± 0.05 — the next term of the error is O(1/N²), a
relative correction of order 1/N·(curvature) ≪ 10 % at these step counts (measured ratios are
0.500 ± 0.002).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from support import L1, L2, two_link_closed_form

from stiffness_pin import (
    ConvergenceError,
    InvalidInputError,
    SingularConfigurationError,
    load_robot,
)
from stiffness_pin.ik import inverse_kinematics_path, solve_task_position
from stiffness_pin.studies import (
    FIG5_CASES,
    TWO_LINK_CENTER,
    TWO_LINK_K,
    TWO_LINK_RADIUS,
    TWO_LINK_TAU0,
    TWO_LINK_THETA0,
    two_link_loop,
    two_link_path,
    two_link_robot,
)
from stiffness_pin.studies.loops import (
    circle_path,
    convergence,
    integrate_closed_path,
    path_from_arrays,
    path_stiffness,
    wrench_from_skew_path,
    wrench_torque,
)

N = 900


def halves(a: float, b: float) -> bool:
    """Closure at 2N over closure at N is 0.5 ± 0.05 (first-order point function)."""
    return 0.45 <= abs(b) / abs(a) <= 0.55


def converged(a: float, b: float, rel: float = 0.02) -> bool:
    """A non-point closure: the 2N value is within ``rel`` of the N value (it does not shrink)."""
    return abs(b - a) <= rel * abs(a)


@pytest.fixture(scope="module")
def paths():
    return {N: two_link_path(N), 2 * N: two_link_path(2 * N)}


@pytest.fixture(scope="module")
def runs(paths):
    return {(s, cs.label): two_link_loop(cs.k_name, mapping=cs.mapping, c=cs.c_name,
                                         path=paths[s])
            for s in paths for cs in FIG5_CASES}


def pair(runs, label):
    return runs[(N, label)], runs[(2 * N, label)]


# -- the path -------------------------------------------------------------------------------

def test_ik_path_follows_circle_60_and_closes(paths):
    robot = two_link_robot()
    p = paths[N]
    pts = np.array([robot.tip_position(q)[:2] for q in p.q[:: N // 9]])
    alpha = p.alpha[:: N // 9]
    exact = TWO_LINK_CENTER + TWO_LINK_RADIUS * np.column_stack([np.cos(alpha), np.sin(alpha)])
    assert np.abs(pts - exact).max() < 1e-11          # IK tolerance 1e-12 m
    assert p.joint_closure < 1e-10  # rad: the last IK point is the first, to the IK tolerance
    # the paper's θ0 is the start of the circle to its 2-3 printed digits
    assert np.abs(p.theta[0] - TWO_LINK_THETA0).max() < 5e-3


def test_path_jacobian_and_derivative_match_closed_form(paths):
    p = paths[N]
    t1, t2 = p.theta[:, 0], p.theta[:, 0] + p.theta[:, 1]
    s1, s12, c1, c12 = np.sin(t1), np.sin(t2), np.cos(t1), np.cos(t2)
    J = np.stack([np.stack([-L1 * s1 - L2 * s12, -L2 * s12], -1),
                  np.stack([L1 * c1 + L2 * c12, L2 * c12], -1)], 1)
    assert np.abs(p.J - J).max() < 1e-13
    # ∂J/∂ξ1 = ∂J/∂ξ2 for column 2, etc.: dJ[:, r, j, k] = ∂J[r, j]/∂ξ_k
    d = np.zeros_like(p.dJ)
    d[:, 0, 0, 0], d[:, 1, 0, 0] = -L1 * c1 - L2 * c12, -L1 * s1 - L2 * s12
    for (j, k) in ((0, 1), (1, 0), (1, 1)):
        d[:, 0, j, k], d[:, 1, j, k] = -L2 * c12, -L2 * s12
    assert np.abs(p.dJ - d).max() < 1e-13


# the joint stiffness fields (61)–(63) and c1 (65) of Sec. VI-A, typed from the paper
PAPER_K = {"K1": lambda xi: np.diag([10.0, 20.0]),
           "K2": lambda xi: np.array([[10.0, 0.0], [10.0, 20.0]]),
           "K3": lambda xi: np.diag([10 * np.sin(xi[0]), 20 * np.cos(xi[1])])}
PAPER_C1 = np.array([5.0, 10.0])


def test_batched_mapping_matches_the_closed_form(runs):
    """The path's K_C at a few points (start, quarter, half, end) against the two-link closed
    form of Sec. VI-A: CT and CCT adj(J)ᵀ (K_θ − K_g) adj(J) / det(J)², ECT the joint-space
    form (57), at the path's own ξ and wrench F = J⁻ᵀ τ (virtual work)."""
    for label, c in (("CT K1", None), ("CCT K3", None), ("ECT K2 c1", PAPER_C1)):
        r = runs[(N, label)]
        for i in (0, 137, 450, 899):
            xi = r.theta[i]
            f = np.zeros(2) if r.mapping == "ct" else r.wrench[i]
            _, _, _, K = two_link_closed_form(xi, PAPER_K[r.k_name](xi), f, c)
            # cond(J) ≤ 5.2 on the circle: LU and the closed form agree to ~1e-15 of
            # |K_C| ~ 1e3 N/m; atol 1e-9 N/m only serves entries that cancel to ~0
            assert np.allclose(r.K_cartesian[i], K, rtol=1e-11, atol=1e-9), (label, i)


def test_per_point_callable_equals_the_batched_field(paths, runs):
    # K3 (63) written as a plain callable of one ξ gives the same run as the batched field
    k3 = lambda xi: np.diag([10 * np.sin(xi[0]), 20 * np.cos(xi[1])])
    r = integrate_closed_path(paths[N], k3, TWO_LINK_TAU0, mapping="cct")
    ref = runs[(N, "CCT K3")]
    assert np.allclose(r.force, ref.force, rtol=1e-13, atol=0) and r.k_name == "<lambda>"
    assert np.allclose(r.W_cartesian, ref.W_cartesian, rtol=1e-12, atol=1e-14)


def test_initial_force_is_virtual_work(runs):
    """f0 = J⁻ᵀ τ0 with τ0 = [10, 20] N·m (Sec. VI-A), J the closed form at the path start."""
    r = runs[(N, "CCT K1")]
    J0, _, _, _ = two_link_closed_form(r.theta[0], [10.0, 20.0])
    assert np.allclose(J0.T @ r.force[0], [10.0, 20.0], rtol=1e-12, atol=0)
    assert np.allclose(r.force[0], r.wrench[0], rtol=1e-15, atol=0)


def test_work_uses_force_before_the_step():
    # identity Jacobian, constant SPD K: f is exactly linear, so the trapezoid (68b) with the
    # force before the step integrates the closed loop to zero up to rounding; the printed
    # reading (f after the update) would add Σ dxᵀ K dx > 0.
    steps = 64
    alpha = np.linspace(0, 2 * np.pi, steps + 1)
    x = np.column_stack([np.cos(alpha), np.sin(alpha)])
    J = np.broadcast_to(np.eye(2), (steps + 1, 2, 2))
    path = path_from_arrays("synthetic", alpha, x, J, np.zeros((steps + 1, 2, 2, 2)),
                            space="planar", frame="world_aligned", dx=np.diff(x, axis=0))
    K = np.array([[3.0, 1.0], [1.0, 2.0]])  # any SPD matrix
    r = integrate_closed_path(path, K, [1.0, -2.0], mapping="cct")  # any initial torque
    # 64 steps of O(1) numbers: rounding ~64 ε ≈ 1e-14
    assert abs(r.work_cartesian) < 1e-13 and abs(r.work_joint) < 1e-13
    spurious = np.einsum("pi,ij,pj->", path.dx, K, path.dx)
    # what the after-update reading would have added: 64 |dx|² K ≈ 64 · 0.0096 · 2.5 ≈ 1.5
    assert spurious > 0.1


# -- the six observations of Sec. VI-A -------------------------------------------------------

def test_observation1_ct_nonzero_work_cct_vanishing(runs):
    ct, ct2 = pair(runs, "CT K1")
    cct, cct2 = pair(runs, "CCT K1")
    # CT: symmetric K_C but a non-zero, converged net work (measured 2.42 J at 7200 steps)
    assert np.abs(ct.K_cartesian - ct.K_cartesian.transpose(0, 2, 1)).max() < 1e-9
    assert ct.work_cartesian > 1.0 and converged(ct.work_cartesian, ct2.work_cartesian)
    # CCT: symmetric, exact: work and force closure vanish with the step size
    assert np.abs(cct.K_cartesian - cct.K_cartesian.transpose(0, 2, 1)).max() < 1e-9
    assert halves(cct.work_cartesian, cct2.work_cartesian)
    assert halves(cct.force_closure, cct2.force_closure)
    assert abs(cct2.work_cartesian) < 0.01 * ct2.work_cartesian


def test_observation2_cct_k2_and_ect_k1_close_the_force_with_asymmetric_kc(runs):
    for label in ("CCT K2", "ECT K1 c1"):
        a, b = pair(runs, label)
        skew = np.abs(a.K_cartesian - a.K_cartesian.transpose(0, 2, 1)).max()
        assert skew > 10.0, label           # N/m; ‖K_C‖ ~ 10³ N/m: clearly asymmetric
        assert halves(a.force_closure, b.force_closure), label
        assert b.force_closure < 1.0        # N, against f0 ≈ 120 N


def test_observation3_ect_work_grows_with_c(runs):
    w = [runs[(2 * N, f"ECT K1 {c}")].work_cartesian for c in ("c1", "c2", "c3")]
    skew = [np.abs(runs[(2 * N, f"ECT K1 {c}")].K_cartesian
                   - runs[(2 * N, f"ECT K1 {c}")].K_cartesian.transpose(0, 2, 1)).max()
            for c in ("c1", "c2", "c3")]
    assert 0 < w[0] < w[1] < w[2] and skew[0] < skew[1] < skew[2]
    # the net work is ∮ W_joint (c·dx) − 0 for K1: linear in c (|c3| = 3 |c1|), up to the O(1/N)
    # error of the CCT part (|CCT work| ≈ 0.01 J against 4.3 J)
    assert w[1] / w[0] == pytest.approx(2.0, rel=0.01)
    assert w[2] / w[0] == pytest.approx(3.0, rel=0.01)
    assert all(converged(runs[(N, f"ECT K1 {c}")].work_cartesian, wi)
               for c, wi in zip(("c1", "c2", "c3"), w, strict=True))


def test_observation4_ect_k2_force_is_not_a_point_function(runs):
    k1, k1b = pair(runs, "ECT K1 c1")
    k2, k2b = pair(runs, "ECT K2 c1")
    assert halves(k1.force_closure, k1b.force_closure)
    # N; measured 35 N at 1800 steps, against f0 ≈ 120 N
    assert k2b.force_closure > 10.0 and converged(k2.force_closure, k2b.force_closure)


def test_observation5_cct_k3_closes_k4_does_not(runs):
    k3, k3b = pair(runs, "CCT K3")
    k4, k4b = pair(runs, "CCT K4")
    assert halves(k3.force_closure, k3b.force_closure)
    # N; measured 45 N at 1800 steps, against f0 ≈ 120 N
    assert k4b.force_closure > 10.0 and converged(k4.force_closure, k4b.force_closure)
    # K4 is symmetric but not exact: the joint torque itself does not close (measured 6.2 N·m,
    # against τ0 = [10, 20] N·m)
    assert k4b.torque_closure > 1.0 and halves(k3.torque_closure, k3b.torque_closure)


def test_observation6_joint_work_equals_cartesian_only_under_cct(runs):
    k1 = [cs.label for cs in FIG5_CASES if cs.k_name == "K1"]
    base = runs[(2 * N, "CCT K1")].W_joint
    for label in k1:  # same K1: the same joint-space work curve, whatever the mapping
        assert np.array_equal(runs[(2 * N, label)].W_joint, base)
    for label in [cs.label for cs in FIG5_CASES]:
        a, b = pair(runs, label)
        gap_a = np.abs(a.W_cartesian - a.W_joint).max()
        gap_b = np.abs(b.W_cartesian - b.W_joint).max()
        if a.mapping == "cct":  # Prop. 3: equal for any K_θ, up to the O(1/N) step error
            assert halves(gap_a, gap_b), label
            assert gap_b < 0.1, label    # J; measured 0.057 J at 1800 steps
        else:  # J; measured 4.3–5.0 J at 1800 steps
            assert gap_b > 1.0 and converged(gap_a, gap_b, rel=0.05), label


# -- convergence helper ----------------------------------------------------------------------

def test_convergence_helper_point_and_non_point():
    point = convergence(lambda s: two_link_loop("K1", mapping="cct", steps=s), 450)
    assert point.steps == (450, 900)
    assert point.ratio("force_closure") == pytest.approx(0.5, abs=0.05)
    assert point.ratio("work_cartesian") == pytest.approx(0.5, abs=0.05)
    assert point.point_function()
    non = convergence(lambda s: two_link_loop("K4", mapping="cct", steps=s), 450)
    assert non.ratio("force_closure") == pytest.approx(1.0, abs=0.05)
    assert not non.point_function()


@settings(max_examples=12, deadline=None)
@given(st.lists(st.floats(-10, 10), min_size=2, max_size=2),
       st.floats(5, 40), st.floats(5, 40))
def test_any_constant_joint_stiffness_gives_a_point_force_under_cct(paths, off, d1, d2):
    # a constant K_θ is exact (Corollary 1): under CCT the force is a point function for any
    # (possibly asymmetric) K_θ, and the Cartesian work equals the joint work (Prop. 3)
    K = np.array([[d1, off[0]], [off[1], d2]])
    a = integrate_closed_path(paths[N], K, TWO_LINK_TAU0, mapping="cct")
    b = integrate_closed_path(paths[2 * N], K, TWO_LINK_TAU0, mapping="cct")
    assert 0.4 <= b.force_closure / a.force_closure <= 0.6
    gap = np.abs(b.W_cartesian - b.W_joint).max()
    assert gap <= 0.6 * np.abs(a.W_cartesian - a.W_joint).max()


# -- any catalog arm ---------------------------------------------------------------------------

@pytest.fixture(scope="module")
def ur5():
    return load_robot("ur5")


def test_circle_on_a_six_dof_arm(ur5):
    runs = []
    for steps in (240, 480):
        p = circle_path(ur5, 0.05, steps, plane="yz", space="se3")
        M0 = ur5.tip_placement(ur5.q0)
        Ms = [ur5.tip_placement(q) for q in p.q[:: steps // 8]]
        # orientation held, centre at the q0 tip position, radius 0.05 m in the y–z plane
        assert max(np.linalg.norm(pin.log3(M.rotation.T @ M0.rotation)) for M in Ms) < 1e-10
        d = np.array([M.translation - M0.translation for M in Ms])
        assert np.allclose(np.linalg.norm(d[:, 1:], axis=1), 0.05, rtol=0, atol=1e-10)
        assert np.abs(d[:, 0]).max() < 1e-10
        assert p.joint_closure < 1e-9
        tau0 = p.J[0].T @ np.array([0, 0, -50.0, 0, 0, 0])  # a 50 N tip load, body axes
        runs.append((integrate_closed_path(p, ur5.nominal_stiffness, tau0, mapping="cct"),
                     integrate_closed_path(p, ur5.nominal_stiffness, tau0, mapping="ct")))
    (cct_a, ct_a), (cct_b, ct_b) = runs
    assert halves(cct_a.force_closure, cct_b.force_closure)
    assert converged(ct_a.force_closure, ct_b.force_closure)
    # measured ratio 27 at 240 steps, 55 at 480 (CT converges, CCT halves)
    assert ct_b.force_closure > 20 * cct_b.force_closure
    # Fig. 8 on a serial arm: the body-frame skew part of K_C gives the wrench (44)
    d = [wrench_from_skew_path(r)[1] for r in (cct_a, cct_b)]
    assert d[1] < 0.01 and halves(d[0], d[1])  # measured 3.7e-3 and 1.8e-3


# -- bad input ---------------------------------------------------------------------------------

def test_bad_input_is_rejected_with_the_parameter_named(paths, ur5):
    p = paths[N]
    K1 = TWO_LINK_K["K1"]
    with pytest.raises(InvalidInputError, match="mapping must be one of 'ct', 'cct', 'ect', "
                       "'symmetric'"):
        integrate_closed_path(p, K1, TWO_LINK_TAU0, mapping="cst")
    with pytest.raises(InvalidInputError, match="S is required for mapping 'symmetric'"):
        integrate_closed_path(p, K1, TWO_LINK_TAU0, mapping="symmetric")
    with pytest.raises(InvalidInputError, match="c is required for mapping 'ect'"):
        integrate_closed_path(p, K1, TWO_LINK_TAU0, mapping="ect")
    with pytest.raises(InvalidInputError, match="c is only used by mapping 'ect'"):
        integrate_closed_path(p, K1, TWO_LINK_TAU0, mapping="cct", c=[1, 2])
    with pytest.raises(InvalidInputError, match="S is only used by mapping 'symmetric'"):
        integrate_closed_path(p, K1, TWO_LINK_TAU0, mapping="cct", S=np.eye(2))
    with pytest.raises(InvalidInputError, match="singular='mask' does not apply to a closed"):
        integrate_closed_path(p, K1, TWO_LINK_TAU0, singular="mask")
    with pytest.raises(InvalidInputError, match="max_condition must be a number >= 1"):
        integrate_closed_path(p, K1, TWO_LINK_TAU0, max_condition=0.5)
    with pytest.raises(InvalidInputError, match=r"tau0 must be a vector of length 2"):
        integrate_closed_path(p, K1, [1, 2, 3], mapping="cct")
    with pytest.raises(InvalidInputError, match=r"k_theta must be .* a \(2, 2\) matrix"):
        integrate_closed_path(p, np.eye(3), TWO_LINK_TAU0, mapping="cct")
    with pytest.raises(InvalidInputError,
                       match="k_theta must be one of K1, K2, K3, K4; got 'K9'"):
        two_link_loop("K9", steps=10)
    with pytest.raises(InvalidInputError, match="radius must be a positive length"):
        circle_path(ur5, -1.0, 10)
    with pytest.raises(InvalidInputError, match="steps must be an integer >= 2"):
        circle_path(ur5, 0.05, 1)
    with pytest.raises(ConvergenceError, match="inverse kinematics did not converge") as info:
        inverse_kinematics_path(two_link_robot(), np.array([[0.1, 0.1], [2.0, 0.0]]),
                                q_start=two_link_robot().q0, space="planar")
    assert info.value.iterations == 50 and info.value.residual > 1.0  # 2 m is out of reach


def test_path_stiffness_refuses_fewer_joints_than_task_rows():
    J = np.zeros((3, 6, 2))
    with pytest.raises(InvalidInputError, match="2 joints for 6 task coordinates"):
        path_stiffness(J, np.zeros((3, 6, 2, 2)), np.zeros((3, 2, 2)), np.zeros((3, 2)))


def test_path_stiffness_refuses_a_singular_step():
    """A path through a singular Jacobian is refused, naming the step (no silent garbage)."""
    rng = np.random.default_rng(3)
    J = rng.normal(size=(4, 2, 2)) + 3 * np.eye(2)
    J[2] = [[1.0, 2.0], [2.0, 4.0]]  # rank 1
    Kt = np.broadcast_to(np.diag([10.0, 20.0]), (4, 2, 2))  # K1 (61)
    with pytest.raises(SingularConfigurationError, match="step 2 of the path") as info:
        path_stiffness(J, np.zeros((4, 2, 2, 2)), Kt, np.ones((4, 2)), mapping="ct")
    assert info.value.condition_number > 1e8 and info.value.limit == 1e8  # the default


# -- the options of one vocabulary -----------------------------------------------------------

def test_symmetric_mapping_with_zero_s_is_ct_and_s_shifts_the_joint_matrix(paths):
    """[G] (51): A = K_θ + S; S = 0 gives CT exactly, and a constant S adds J⁻ᵀ S J⁻¹."""
    p = paths[N]
    ct = integrate_closed_path(p, TWO_LINK_K["K1"], TWO_LINK_TAU0, mapping="ct")
    sym0 = integrate_closed_path(p, TWO_LINK_K["K1"], TWO_LINK_TAU0, mapping="symmetric",
                                 S=np.zeros((2, 2)))
    assert np.array_equal(sym0.K_cartesian, ct.K_cartesian)
    S = np.array([[2.0, 1.0], [1.0, 3.0]])
    sym = integrate_closed_path(p, TWO_LINK_K["K1"], TWO_LINK_TAU0, mapping="symmetric", S=S)
    i = 300
    Jinv = np.linalg.inv(p.J[i])
    ref = Jinv.T @ (np.diag([10.0, 20.0]) + S) @ Jinv  # independent: numpy's inverse
    assert np.allclose(sym.K_cartesian[i], ref, rtol=1e-12, atol=0)


def test_max_condition_is_an_option_and_pinv_goes_through(paths):
    p = paths[N]
    cond = p.max_condition  # largest 2-norm condition number of J along the circle (≤ 5.2)
    # independent: numpy's SVD of every J of the path (the same matrices: round-off only)
    assert cond == pytest.approx(max(np.linalg.cond(J) for J in p.J), rel=1e-12)
    with pytest.raises(SingularConfigurationError, match="step 0 of the path") as info:
        integrate_closed_path(p, TWO_LINK_K["K1"], TWO_LINK_TAU0, max_condition=1.0)
    assert info.value.limit == 1.0  # the limit of the call, reported truthfully
    # pinv: the steps whose J fails the screening (κ₁ > 2) take the pseudo-inverse with singular
    # values below 1/2 of the largest dropped; the first force is F = (Jᵀ)⁺ τ0 then (numpy)
    b = integrate_closed_path(p, TWO_LINK_K["K1"], TWO_LINK_TAU0, max_condition=2.0,
                              singular="pinv")
    JT0 = p.J[0].T
    assert np.linalg.cond(JT0, 1) > 2.0
    ref = np.linalg.pinv(JT0, rcond=0.5) @ TWO_LINK_TAU0
    assert np.allclose(b.force[0], ref, rtol=1e-12, atol=1e-12)
    assert not np.allclose(ref, np.linalg.solve(JT0, TWO_LINK_TAU0))  # rank 1: not J⁻ᵀ τ0
    assert b.summary()["singular"] == "pinv" and b.summary()["max_condition"] == 2.0


def test_loop_result_is_frozen_and_its_summary_is_plain(runs):
    r = runs[(N, "CCT K3")]
    with pytest.raises(AttributeError):
        r.k_name = "K1"
    s = r.summary()
    assert s["k_name"] == "K3" and isinstance(s["force_start"], list)
    assert r.k_theta.shape == (N + 1, 2, 2)
    t = r.theta[137]
    assert np.allclose(r.k_theta[137], np.diag([10 * np.sin(t[0]), 20 * np.cos(t[1])]))


def test_wrench_torque_is_virtual_work_in_any_frame(ur5):
    """τ = J_Aᵀ F_A: the same torque for the same wrench given in world_aligned or in the body
    frame (converted with Pinocchio's SE3 action, independently of the package)."""
    q = ur5.q0
    F_wa = np.array([3.0, -2.0, -50.0, 0.4, 0.1, -0.2])
    M = ur5.tip_placement(q)
    wa = pin.SE3(np.eye(3), M.translation)
    F_body = M.actInv(wa.act(pin.Force(F_wa))).vector
    tau = wrench_torque(ur5, q, F_wa)  # default wrench_frame world_aligned
    pin.computeJointJacobians(ur5.model, ur5.data, q)
    pin.updateFramePlacements(ur5.model, ur5.data)
    J_body = pin.getFrameJacobian(ur5.model, ur5.data, ur5.tip_id, pin.LOCAL)
    assert np.allclose(tau, J_body.T @ F_body, rtol=1e-12, atol=1e-12)
    assert np.allclose(wrench_torque(ur5, q, F_body, wrench_frame="body"), tau, atol=1e-12)
    with pytest.raises(InvalidInputError, match="wrench_frame must be 'world_aligned'"):
        wrench_torque(two_link_robot(), two_link_robot().q0, [1.0, 0.0], wrench_frame="body")


def test_inverse_kinematics_of_one_pose(ur5):
    q_goal = ur5.q0 + np.array([0.1, -0.2, 0.15, 0.05, -0.1, 0.2])
    goal = ur5.tip_placement(q_goal)
    res = solve_task_position(ur5, goal, space="se3")
    reached = ur5.tip_placement(res.q)
    # independent check with Pinocchio's log6 of the remaining error
    assert np.linalg.norm(pin.log6(reached.actInv(goal)).vector) < 1e-11
    assert res.residual < 1e-12 and res.iterations >= 1
    assert res.summary()["space"] == "se3"
    point = solve_task_position(ur5, goal.translation, space="translation")
    assert np.allclose(ur5.tip_placement(point.q).translation, goal.translation, atol=1e-11)
    with pytest.raises(InvalidInputError, match="target must be a pin.SE3"):
        solve_task_position(ur5, [0.1, 0.2, 0.3], space="se3")


def test_circle_on_a_planar_xz_space(ur5):
    """The IK and the loop on every space of options.SPACES: a circle in world x–z."""
    p = circle_path(ur5, 0.03, 120, space="planar_xz")
    assert p.space == "planar_xz" and p.J.shape[1:] == (2, 6) and p.joint_closure < 1e-9
    M0 = ur5.tip_placement(ur5.q0)
    d = np.array([ur5.tip_placement(q).translation - M0.translation for q in p.q[::15]])
    assert np.allclose(np.linalg.norm(d[:, [0, 2]], axis=1), 0.03, atol=1e-10)
