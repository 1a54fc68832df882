"""Passivity-based variable-stiffness control (Sec. VII-B, Lemma 2, Proposition 6, (81)–(85)).

Simulated durations are short (≤ 10 s of robot time, ~30 s of CPU for the file) and the
tolerances are set from what DOP853 at rtol = atol = 1e-10 (1e-9 where stated) delivers: a global
energy error of ~1e-11 J measured, asserted at 1e-8 relative to the run's energy scale (a margin of
~100–1000 for the accumulation over 10^3–10^4 steps on a loaded machine).
"""

from __future__ import annotations

import functools
import math
import re

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import cumulative_trapezoid, trapezoid
from support import robot

from stiffness_pin.control import (
    GuidedCycle,
    VariableStiffnessController,
    check_control_stiffness,
    default_check_points,
    expression_from_json,
    gravity_torque,
    parse_stiffness_expression,
    read_stiffness_file,
    segment_potential,
    segment_torque,
    simulate,
    sinusoid,
    smooth_step,
)
from stiffness_pin.errors import ConvergenceError, InvalidInputError
from stiffness_pin.kinematics import task_jacobian
from stiffness_pin.studies.example_fields import coupled_hessian, hardening_diagonal, k4_shifted

#: integrator energy balance, relative to the energy scale of the run (see module docstring)
BALANCE_RTOL = 1e-8


def rest_theta(r):
    """θ0 = the robot's q0 in joint coordinates (the controller's default rest point)."""
    return r.theta_from_configuration(r.q0)


def k3_shifted(theta):
    """The two-link K3 of [G] (63), diag(10 sin θ1, 20 cos θ2), + diag(20, 10): symmetric, exact."""
    return np.diag([20.0 + 10.0 * math.sin(theta[0]), 10.0 + 20.0 * math.cos(theta[1])])


# -- gravity compensation g(ξ) -----------------------------------------------------------------

@pytest.mark.parametrize("name", ["two-link", "ur5", "panda", "kinova"])
def test_gravity_term_equals_rnea_at_zero_velocity_and_acceleration(name, rng):
    r = robot(name)
    for _ in range(5):
        q = r.random_configuration(rng)
        angles = r.theta_from_configuration(q)
        ref = pin.rnea(r.model, r.data, q, np.zeros(r.nv), np.zeros(r.nv))
        # same quantity by two Pinocchio algorithms: agreement to rounding (|g| ≤ ~50 N·m)
        np.testing.assert_allclose(gravity_torque(r, angles), ref, rtol=0, atol=1e-10)
        c = VariableStiffnessController(r, lambda x: 10.0 * np.eye(r.nv), damping=0.5,
                                        theta0=angles)
        np.testing.assert_allclose(c.torque(angles, np.zeros(r.nv), np.zeros(r.nv)), ref,
                                   rtol=0, atol=1e-10)
    if name == "two-link":  # joints about z, gravity along −z: no gravity torque
        assert np.abs(ref).max() < 1e-12
    if name == "ur5":  # the shoulder carries the arm: tens of N·m
        assert np.abs(gravity_torque(r, rest_theta(r))).max() > 10.0


def test_controller_torque_is_restoring():
    # (83) with the restoring sign: τ_c = g − D ξ̇ − φ
    r = robot("two-link")
    c = VariableStiffnessController(r, lambda x: np.diag([10.0, 20.0]),
                                    damping=np.diag([1.0, 2.0]))
    tau = c.torque(c.theta0 + [0.1, 0.0], [0.5, -1.0], [1.0, 0.0])
    # closed form, g = 0 on the two-link arm: −D v − φ = (−1·0.5 − 1, −2·(−1) − 0)
    np.testing.assert_allclose(tau, [-1.0 - 0.5, 2.0], atol=1e-14)


# -- the straight-segment integrals and the check (84) ----------------------------------------

@settings(max_examples=25, deadline=None)
@given(st.lists(st.floats(-0.8, 0.8), min_size=3, max_size=3),
       st.floats(5.0, 50.0), st.floats(-1.0, 1.0))
def test_segment_potential_is_the_potential_of_an_exact_field(d, k, beta):
    angles0 = np.array([0.3, -0.2, 0.5])
    K, V = coupled_hessian(np.full(3, k), angles0, beta)
    angles = angles0 + np.array(d)
    # 16-point Gauss–Legendre on an analytic integrand: rounding-level agreement
    Vx = V(angles)
    assert abs(segment_potential(angles, K, angles0) - Vx) <= 1e-12 * max(1.0, abs(Vx))
    # ∇V_f = φ (central differences, h = 1e-6: error ~1e-9 for these magnitudes)
    h = 1e-6
    grad = np.array([(V(angles + h * e) - V(angles - h * e)) / (2 * h) for e in np.eye(3)])
    np.testing.assert_allclose(segment_torque(angles, K, angles0), grad, rtol=0, atol=1e-7)


def test_closed_forms_match_the_segment_quadrature():
    angles0 = np.array([1.21, -1.09])
    for K, V in (hardening_diagonal([10.0, 20.0], angles0),
                 coupled_hessian([10.0, 20.0], angles0, 2.0)):
        for x in default_check_points(angles0, count=6, spread=1.0):
            assert abs(segment_potential(x, K, angles0) - V(x)) < 1e-12
            # Hessian of V equals K (second differences, h = 1e-4: error ~1e-6)
            h = 1e-4
            H = np.array([[(V(x + h * a + h * b) - V(x + h * a - h * b) - V(x - h * a + h * b)
                            + V(x - h * a - h * b)) / (4 * h * h) for b in np.eye(2)]
                          for a in np.eye(2)])
            np.testing.assert_allclose(H, K(x), atol=1e-5)


def test_check_84_classifies_the_fields():
    angles0 = np.array([1.21, -1.09])
    pts = default_check_points(angles0)
    assert len(pts) == 5
    for K in (hardening_diagonal([10, 20], angles0)[0], coupled_hessian([10, 20], angles0, 2.0)[0],
              k3_shifted):
        chk = check_control_stiffness(K, pts)
        assert chk.conservative and chk.max_exactness_residual < 1e-8
    chk = check_control_stiffness(k4_shifted(), pts)
    # symmetric but not exact: ∂K11/∂ξ2 − ∂K12/∂ξ1 = 10 cos ξ2, ∂K22/∂ξ1 = −20 sin ξ1
    assert chk.symmetric and not chk.exact and not chk.conservative
    expected = max(max(10 * abs(math.cos(p[1])), 20 * abs(math.sin(p[0]))) for p in pts)
    assert chk.max_exactness_residual == pytest.approx(expected, rel=1e-6)
    # K2 of (62) shape: exact (constant) but not symmetric
    chk = check_control_stiffness(lambda x: np.array([[10.0, 0.0], [10.0, 20.0]]), pts)
    assert chk.exact and not chk.symmetric
    assert chk.max_symmetry_residual == pytest.approx(10.0)  # |K21 − K12| = 10, closed form
    assert "not symmetric" in chk.describe()
    summary = chk.summary()  # a dict of plain values
    assert summary["symmetric"] is False and summary["exact"] is True
    assert summary["points"] == pts.tolist()


# -- the expression language ---------------------------------------------------------------------

def test_expression_matches_the_python_field():
    angles0 = np.array([1.21, -1.09])
    K = parse_stiffness_expression("diag(20 + 10*sin(theta2), 10 + 20*cos(theta1))", 2, angles0)
    Kref = k4_shifted()
    Kh, _ = hardening_diagonal([20.0, 20.0], angles0)
    Kd = parse_stiffness_expression("20*diag(1 + d1**2, 1 + d2**2)", 2, angles0)
    for angles in default_check_points(angles0, count=6, spread=1.0):
        np.testing.assert_allclose(K(angles), Kref(angles), rtol=1e-15)
        np.testing.assert_allclose(Kd(angles), Kh(angles), rtol=1e-15)
    # scalar -> s·I, list -> diag, matrices, eye(), @, pi
    np.testing.assert_allclose(parse_stiffness_expression("5", 2, angles0)(angles0), 5 * np.eye(2))
    np.testing.assert_allclose(parse_stiffness_expression("[1, 2]", 2, angles0)(angles0),
                               np.diag([1.0, 2.0]))
    M = parse_stiffness_expression("[[2, -1], [-1, 2]] @ eye() + pi*0", 2, angles0)(angles0)
    np.testing.assert_allclose(M, [[2, -1], [-1, 2]])


@pytest.mark.parametrize("text, needle", [
    ("__import__('os').system('true')", "not allowed"),
    ("theta1.real", "not allowed"),
    ("(lambda: 1)()", "not allowed"),
    ("foo(theta1)", "not allowed"),
    ("theta3", "unknown name 'theta3'"),
    ("diag(1)", "needs 2 arguments"),
    ("[[1, 2, 3]]", "must give a scalar, 2 values or an (2, 2) matrix"),
    ("'a'", "not allowed"),
    ("diag(1,", "syntax error"),
    ("", "non-empty"),
])
def test_expression_rejects_anything_else(text, needle):
    # every message names k_ctrl first, then says what is wrong
    with pytest.raises(InvalidInputError, match=r"^k_ctrl\b.*" + re.escape(needle)):
        parse_stiffness_expression(text, 2, [0.0, 0.0])


def test_expression_files(tmp_path):
    # JSON: a matrix of expressions and numbers, a diagonal list, a scalar; text with comments
    assert expression_from_json('{"k_ctrl": [["1 + theta1", 0], [0, 2]]}') == (
        "[[(1 + theta1), (0)], [(0), (2)]]")
    assert expression_from_json('{"k_ctrl": [3, "d2"]}') == "[(3), (d2)]"
    assert expression_from_json('{"k_ctrl": 5}') == "5"
    with pytest.raises(InvalidInputError, match="k_ctrl: k.json is not valid JSON"):
        expression_from_json("{not json", "k.json")
    with pytest.raises(InvalidInputError, match="must hold an object with a 'k_ctrl' key"):
        expression_from_json('{"K": 1}')
    with pytest.raises(InvalidInputError, match="entries must be expressions or numbers"):
        expression_from_json('{"k_ctrl": [true, 1]}')
    f = tmp_path / "k.txt"
    f.write_text("# K4 + shift\ndiag(20 + 10*sin(theta2),  # first\n 10 + 20*cos(theta1))\n")
    text = read_stiffness_file(f)
    assert text == "diag(20 + 10*sin(theta2),    10 + 20*cos(theta1))"
    K = parse_stiffness_expression(text, 2, [1.21, -1.09])
    np.testing.assert_allclose(K([0.3, 0.4]), k4_shifted()([0.3, 0.4]), rtol=1e-15)
    with pytest.raises(InvalidInputError, match="k_ctrl: cannot read"):
        read_stiffness_file(tmp_path / "missing.expr")


# -- closed-loop runs: passivity of exact fields -------------------------------------------------

def assert_balanced(run, rel=BALANCE_RTOL):
    scale = run.energy_scale
    assert np.abs(run.kinetic_balance_error).max() <= rel * scale
    if run.potential_exists:
        assert np.abs(run.balance_error).max() <= rel * scale


def test_exact_diagonal_field_is_passive_over_a_long_forced_run_two_link():
    r = robot("two-link")
    angles0 = rest_theta(r)
    K, V = hardening_diagonal([10.0, 20.0], angles0)  # diag(f_i(ξ_i)), the law after Prop. 6
    c = VariableStiffnessController(r, K, damping=0.05, theta0=angles0, potential=V)
    run = simulate(c, 10.0, sinusoid([5.0, 3.0], 0.7, phase=[0.0, 1.0]), space="planar")
    assert run.field_check.conservative and run.potential_exists
    assert_balanced(run)
    # passivity inequality W(t) − W(0) ≤ E_in(t) at every sample, with the dissipation as margin
    np.testing.assert_allclose(run.passivity_margin, run.dissipated, atol=BALANCE_RTOL
                               * run.energy_scale)
    assert run.passive and run.dissipated[-1] > 0.1  # measured 0.37 J of 0.45 J supplied
    assert run.supplied.max() > 0.3
    # φ carried along the trajectory equals the path-independent segment integral
    assert run.path_dependence < 1e-9


def test_exact_nondiagonal_field_is_passive_on_ur5_with_gravity():
    r = robot("ur5")
    angles0 = rest_theta(r)
    K, V = coupled_hessian(np.full(6, 30.0), angles0, 5.0)  # a Hessian: symmetric, exact, full
    assert np.abs(K(angles0 + 0.1)[0, 1]) > 1.0
    c = VariableStiffnessController(r, K, damping=0.3, theta0=angles0, potential=V)
    run = simulate(c, 4.0, sinusoid([5.0, 0, -5.0, 0, 0, 0.5], 0.8), wrench_frame="body",
                   space="se3", samples=201)
    assert run.field_check.conservative
    assert_balanced(run)
    assert run.passive
    assert run.passivity_margin[-1] == pytest.approx(run.dissipated[-1],
                                                     abs=BALANCE_RTOL * run.energy_scale)
    assert run.supplied[-1] > 0.5 and run.dissipated[-1] > 0.2
    assert run.path_dependence < 1e-9


def test_seven_dof_panda_exact_field_is_passive():
    r = robot("panda")
    angles0 = rest_theta(r)
    K, V = hardening_diagonal(np.full(7, 20.0), angles0)
    c = VariableStiffnessController(r, K, damping=0.3, theta0=angles0, potential=V)
    run = simulate(c, 2.0, sinusoid([5.0, 0, -5.0, 0, 0, 0.5], 0.8), wrench_frame="body",
                   space="se3", samples=101)
    assert_balanced(run)
    assert run.passive and run.dissipated[-1] > 0.01


def test_gravity_compensation_holds_the_rest_point_on_ur5():
    r = robot("ur5")
    angles0 = rest_theta(r)
    K, V = hardening_diagonal(np.full(6, 20.0), angles0)
    held = simulate(VariableStiffnessController(r, K, damping=0.3, theta0=angles0, potential=V),
                    1.0, samples=51)
    # at rest at ξ0 with g cancelled: the state stays put up to the integrator's error (measured
    # 2.5e-10 rad, 2.7e-8 rad/s: atol 1e-10 per step over a few large steps)
    assert np.abs(held.theta - angles0).max() < 1e-8 and np.abs(held.v).max() < 1e-6
    sag = simulate(VariableStiffnessController(r, K, damping=0.3, theta0=angles0, potential=V,
                                               gravity_compensation=False), 1.0, samples=51)
    # 20 N·m/rad cannot hold the shoulder load (|g_2(q0)| = 30.9 N·m, from gravity_torque)
    assert np.abs(sag.theta - angles0).max() > 0.5
    assert_balanced(sag)  # storage includes the gravity potential then


def test_restoring_sign_static_deflection_and_energy_split():
    # constant K and a constant joint torque: the loop settles at ξ0 + K⁻¹ τ; the source supplies
    # τᵀK⁻¹τ, half stored in the spring (V = ½ τᵀK⁻¹τ), half dissipated
    r = robot("two-link")
    Kc = np.diag([10.0, 20.0])
    c = VariableStiffnessController(r, lambda x: Kc, damping=np.diag([2.0, 0.5]))
    tau = np.array([1.0, 1.0])
    run = simulate(c, 6.0, joint_torque=lambda t, theta, v: tau, samples=61)
    defl = np.linalg.solve(Kc, tau)
    # settled: e^{-ζωt} ~ 1e-6
    np.testing.assert_allclose(run.theta[-1] - c.theta0, defl, atol=1e-5)
    assert run.supplied[-1] == pytest.approx(tau @ defl, rel=1e-4)
    assert run.potential[-1] == pytest.approx(0.5 * tau @ defl, rel=1e-4)
    assert run.dissipated[-1] == pytest.approx(0.5 * tau @ defl, rel=1e-3)
    assert_balanced(run)


def test_tip_wrench_is_mapped_with_the_jacobian_transpose():
    r = robot("ur5")
    angles0 = rest_theta(r)
    K, V = hardening_diagonal(np.full(6, 20.0), angles0)
    c = VariableStiffnessController(r, K, damping=0.3, theta0=angles0, potential=V)
    F = np.array([3.0, -2.0, 4.0, 0.1, 0.2, -0.3])
    a = simulate(c, 0.5, lambda t, theta, v: F, wrench_frame="body", space="se3", samples=11)
    b = simulate(c, 0.5, samples=11, joint_torque=lambda t, theta, v:
                 task_jacobian(r, r.configuration_from_theta(theta), frame="body",
                               space="se3").T @ F)
    np.testing.assert_allclose(a.theta, b.theta, atol=1e-12)
    np.testing.assert_allclose(a.supplied, b.supplied, atol=1e-12)
    # the default wrench frame is world_aligned: the same F given there is the same load once
    # carried to the body frame with Pinocchio's SE3 action at each configuration
    w = simulate(c, 0.5, F, space="se3", samples=11)  # a constant vector is a constant load

    def body_of_world(t, theta, v):
        M = r.tip_placement(r.configuration_from_theta(theta))
        wa = pin.SE3(np.eye(3), M.translation)
        return M.actInv(wa.act(pin.Force(F))).vector

    wb = simulate(c, 0.5, body_of_world, wrench_frame="body", space="se3", samples=11)
    np.testing.assert_allclose(w.theta, wb.theta, atol=1e-12)
    # the recorded wrench is in ``frame`` (body by default): there it is the converted force
    np.testing.assert_allclose(w.wrench[-1], body_of_world(0, w.theta[-1], None), atol=1e-12)
    assert w.frame == "body" and w.wrench_frame == "world_aligned"
    with pytest.raises(AttributeError):
        w.rtol = 1.0  # results are frozen


def test_continuous_joints_are_integrated_in_joint_coordinates():
    r = robot("kinova")  # nq = 9, nv = 6
    angles0 = rest_theta(r)
    K, V = hardening_diagonal(np.full(6, 10.0), angles0)
    c = VariableStiffnessController(r, K, damping=0.1, theta0=angles0, potential=V)
    run = simulate(c, 0.5, joint_torque=sinusoid(np.full(6, 0.5), 2.0), samples=21)
    assert_balanced(run)
    assert run.passive and np.abs(run.theta - angles0).max() > 1e-3


# -- the non-exact field around a closed cycle -----------------------------------------------------

def test_smooth_step_starts_and_stops_at_rest():
    assert smooth_step(0.0) == (0.0, 0.0, 0.0) and smooth_step(1.0) == (1.0, 0.0, 0.0)
    s, ds, _ = smooth_step(0.5)
    # closed form: s = ½ − sin(π)/(2π) = ½, s' = 1 − cos(π) = 2
    assert s == pytest.approx(0.5) and ds == pytest.approx(2.0)


_FIELDS = {"K4+shift": k4_shifted(), "K3+shift": k3_shifted}


def _reference_cycle_work(K, angles0, amplitude: float, nodes: int = 4001) -> float:
    """∮ φ·dξ once around the circle ξ(θ) = ξ0 + a (cos θ − 1, sin θ), φ(θ) = ∫_0^θ K dξ: an
    independent trapezoidal quadrature of the spring's cycle work (no simulation, no segment
    integral of the package)."""
    th = np.linspace(0.0, 2.0 * math.pi, nodes)
    path = angles0[:, None] + amplitude * np.array([np.cos(th) - 1.0, np.sin(th)])
    tangent = amplitude * np.array([-np.sin(th), np.cos(th)])
    dphi = np.array([K(path[:, k]) @ tangent[:, k] for k in range(nodes)]).T
    phi = cumulative_trapezoid(dphi, th, initial=0.0, axis=1)
    return float(trapezoid((phi * tangent).sum(axis=0), th))


@functools.cache
def _cycle_run(field: str, cycles: int = 1, direction: int = 1):
    """Two-link, guiding hand around a circle of 0.3 rad in (ξ1, ξ2) through ξ0 and back,
    then held 1.5 s; D = 0.05 N·m·s/rad. Cached: several tests read the same runs."""
    r = robot("two-link")
    angles0 = rest_theta(r)
    c = VariableStiffnessController(r, _FIELDS[field], damping=0.05, theta0=angles0)
    hand = GuidedCycle(center=angles0, amplitude=0.3, period=4.0, cycles=cycles,
                       hand_stiffness=200.0, hand_damping=1.0, direction=direction)
    # rtol 1e-9 here (cost); the balance it gives is still ~1e-12 J measured
    return simulate(c, hand.cycle_time + 1.5, joint_torque=hand, rtol=1e-9, atol=1e-9,
                    samples=301), angles0


def test_symmetric_nonexact_field_generates_energy_on_a_closed_cycle():
    run, angles0 = _cycle_run("K4+shift")
    fc = run.field_check
    assert fc.symmetric and not fc.exact and not run.potential_exists
    assert_balanced(run)  # the bookkeeping ΔT + W_s = E_in − E_d holds regardless
    # back at its start and at rest: the hand holds the wound-up spring (Δφ ≈ (−1.2, −4.0) N·m)
    # 2 cm/rad away with its 200 N·m/rad
    assert np.abs(run.theta[-1] - angles0).max() < 0.03 and np.abs(run.v[-1]).max() < 1e-5
    assert abs(run.storage_change[-1]) < 0.01
    # energy generated: the agent took out 0.29 J net while 0.057 J was dissipated (measured)
    assert run.dissipated[-1] > 0.04
    assert run.supplied[-1] < -0.25
    assert run.passivity_margin[-1] < -0.25 and not run.passive
    # the generated energy is the spring's cycle work: compare with ∮ φ·dξ on the reference
    # circle (−0.388 J); the hand's lag shrinks the loop ~10 %
    reference = _reference_cycle_work(_FIELDS["K4+shift"], angles0, 0.3)
    assert reference == pytest.approx(-0.38790, rel=1e-4)  # 2·10⁵ nodes: −0.3878972
    assert run.spring_work[-1] == pytest.approx(reference, rel=0.15)
    # φ no longer matches the segment integral: path dependence of order ‖Δφ‖
    assert run.path_dependence > 3.0


def test_symmetric_exact_field_on_the_same_cycle_is_passive():
    run, angles0 = _cycle_run("K3+shift")
    assert run.potential_exists
    assert_balanced(run)
    # φ(T) = 0 at ξ0: nothing to hold, the hand's residual transient (measured 4e-8 rad after
    # the 1.5 s hold) is 10^5 below the non-exact field's offset
    assert np.abs(run.theta[-1] - angles0).max() < 1e-6
    assert np.abs(run.phi[-1]).max() < 1e-4
    assert abs(run.spring_work[-1]) < 1e-9
    assert run.passive
    assert run.supplied[-1] == pytest.approx(run.dissipated[-1], abs=1e-9)


def test_energy_generation_repeats_every_cycle_and_reverses_with_the_direction():
    # no storage function bounded below can exist: the energy extracted grows with the cycles
    one, _ = _cycle_run("K4+shift", 1)
    two, _ = _cycle_run("K4+shift", 2)
    # measured: spring work −0.351 J (one cycle), −0.778 J (two); the second loop runs slightly
    # off the first (the hand holds the wound-up spring), so "at least linear" is asserted
    assert two.spring_work[-1] < 1.8 * one.spring_work[-1] < -0.5
    assert two.supplied[-1] < -0.5 and not two.passive
    # the other way round the same field absorbs energy (measured +0.276 J): the cycle work of a
    # non-conservative field changes sign with the direction
    rev, _ = _cycle_run("K4+shift", 1, -1)
    assert rev.spring_work[-1] > 0.2 and rev.supplied[-1] > rev.dissipated[-1]


# -- bad input -------------------------------------------------------------------------------------

def test_bad_input_is_rejected_with_named_parameters():
    r = robot("two-link")
    K = lambda x: 10 * np.eye(2)
    with pytest.raises(InvalidInputError, match="damping must be positive semidefinite"):
        VariableStiffnessController(r, K, damping=np.diag([1.0, -1.0]))
    with pytest.raises(InvalidInputError, match=r"k_theta must return an \(2, 2\)"):
        VariableStiffnessController(r, lambda x: np.eye(3))
    with pytest.raises(InvalidInputError, match="theta0 must be a vector of length 2"):
        VariableStiffnessController(r, K, theta0=[1.0])
    with pytest.raises(InvalidInputError, match="k_theta is not finite at the rest point"):
        VariableStiffnessController(r, lambda x: np.full((2, 2), np.nan))
    c = VariableStiffnessController(r, K, damping=0.1)
    with pytest.raises(InvalidInputError, match="duration must be a positive number of seconds"):
        simulate(c, -1.0)
    with pytest.raises(InvalidInputError, match="wrench must return a vector of length 2"):
        simulate(c, 0.1, lambda t, x, v: np.zeros(6), space="planar")
    with pytest.raises(InvalidInputError, match="space must be one of 'se3'"):
        simulate(c, 0.1, lambda t, x, v: np.zeros(2), space="plane")
    with pytest.raises(InvalidInputError, match="wrench_frame must be 'world_aligned'"):
        simulate(c, 0.1, np.zeros(2), wrench_frame="body", space="planar")
    with pytest.raises(InvalidInputError, match="require_conservative must be True or False"):
        simulate(c, 0.1, require_conservative="no")
    with pytest.raises(InvalidInputError, match=r"fails \(84\)"):
        simulate(VariableStiffnessController(r, k4_shifted()), 0.1, require_conservative=True)
    with pytest.raises(InvalidInputError, match="joints must be two different"):
        GuidedCycle(center=[0.0, 0.0], amplitude=0.3, period=4.0, joints=(1, 1))
    with pytest.raises(InvalidInputError, match="amplitude must be a positive"):
        GuidedCycle(center=[0.0, 0.0], amplitude=-0.3, period=4.0)
    with pytest.raises(ConvergenceError, match="more than 500 evaluations") as info:
        simulate(c, 10.0, joint_torque=sinusoid([1.0, 1.0], 1.0), max_evaluations=500)
    assert info.value.iterations == 500
    with pytest.raises(InvalidInputError,
                       match=r"not finite at the rest point d = 0 \(theta0 = \[0.5, 0.5\]\)"):
        parse_stiffness_expression("diag(1/d1, 1)", 2, [0.5, 0.5])
    singular = parse_stiffness_expression("diag(1/(theta1 - 0.6), 1)", 2, [0.5, 0.5])
    with pytest.raises(ConvergenceError, match="k_theta \\(K_ctrl\\) is not finite"):
        simulate(VariableStiffnessController(r, singular, damping=0.1, theta0=[0.5, 0.5]), 0.1,
                 theta_start=[0.6, 0.5])
