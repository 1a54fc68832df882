"""CT, CCT, ECT and the symmetric mapping (Table II, (32), (51), (57), (58)) and their inverse."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from support import (
    ect_reference,
    equilibrium_compliance,
    fd_geometric_stiffness,
    pin_geometric_stiffness,
    pin_jacobian,
    rel,
    robot,
    two_link_closed_form,
    well_conditioned_configuration,
)

import stiffness_pin as sp

SQUARE = ("ur5", "kinova", "z1")
FRAMES = ("body", "spatial", "world_aligned")


def _random_spd(rng, n, scale):
    A = rng.normal(size=(n, n))
    return scale * (A @ A.T / n + np.eye(n))


@pytest.mark.parametrize("name", SQUARE + ("panda",))
@pytest.mark.parametrize("frame", FRAMES)
def test_geometric_stiffness_is_the_derivative_of_joint_torque(name, frame, rng):
    """K_g of (32) is ∂(Jᵀ F)/∂ξ at fixed F: central differences of pin.computeFrameJacobian
    through pin.integrate, h = 1e-6."""
    r = robot(name)
    q = r.random_configuration(rng)
    F = rng.normal(size=6) * 20
    Kg = sp.geometric_stiffness(r, q, F, wrench_frame=frame, frame=frame)
    fd = fd_geometric_stiffness(r, q, F, frame, h=1e-6)
    # truncation h²|∂³J||F| ~ 1e-11, rounding ε|J||F|/h ~ 1e-9 on |K_g| ~ 10–100:
    # ~1e-10 relative (measured ≤ 4e-10); 1e-8 leaves a factor 25
    assert np.abs(Kg - fd).max() <= 1e-8 * max(1.0, np.abs(Kg).max())


@pytest.mark.parametrize("name", SQUARE + ("panda", "xarm7"))
def test_cct_equals_ct_without_load(name, rng):
    r = robot(name)
    q = well_conditioned_configuration(r, rng)
    ct = sp.cartesian_stiffness(r, q, r.nominal_stiffness, mapping="ct")
    cct = sp.cartesian_stiffness(r, q, r.nominal_stiffness, np.zeros(6), mapping="cct")
    assert np.allclose(cct.K, ct.K, rtol=1e-12, atol=0)
    assert not cct.k_g.any()  # (32) is linear in F: exactly zero without a load


@pytest.mark.parametrize("name", SQUARE)
@pytest.mark.parametrize("frame", ("body", "spatial"))
def test_ct_and_cct_match_the_explicit_inverse(name, frame, rng):
    """Table II with explicit inverses, J and K_g from Pinocchio directly (computeFrameJacobian,
    the Jacobian time variation): the package solves with LU and uses the kinematic Hessian."""
    r = robot(name)
    q = well_conditioned_configuration(r, rng)
    Kt = _random_spd(rng, r.nv, 1e4)
    F = rng.normal(size=6) * 50
    J = pin_jacobian(r, q, frame)
    Ji = np.linalg.inv(J)
    Kg = pin_geometric_stiffness(r, q, F, frame)
    ct = sp.cartesian_stiffness(r, q, Kt, F, wrench_frame=frame, frame=frame, mapping="ct")
    cct = sp.cartesian_stiffness(r, q, Kt, F, wrench_frame=frame, frame=frame, mapping="cct")
    # cond(J) < 200 and cond(K_θ) ≲ 10: the explicit inverse loses at most ~1e-12 relative
    assert rel(ct.K, Ji.T @ Kt @ Ji) < 1e-10
    assert rel(cct.K, Ji.T @ (Kt - Kg) @ Ji) < 1e-10
    # two exact algorithms for ∂J (Hessian, time variation): rounding only
    assert rel(cct.k_g, Kg) < 1e-12


@pytest.mark.parametrize("name", SQUARE + ("panda",))
def test_ect_is_cct_minus_c_f_transpose(name, rng):
    """The package computes ECT as (58), K_CCT − c Fᵀ; the reference is the joint-space form
    (57) J⁻ᵀ (K_θ − K_g − Jᵀ c τᵀ) J⁻¹ with τ = Jᵀ F, from Pinocchio's J and ∂J (time
    variation) and explicit inverses. The redundant Panda has no J⁻¹: there (58) is the
    definition, checked on a CCT from the compliance form (Table II) written with inverses."""
    r = robot(name)
    q = well_conditioned_configuration(r, rng)
    F = rng.normal(size=6) * 30
    c = rng.normal(size=6)
    ect = sp.cartesian_stiffness(r, q, r.nominal_stiffness, F, wrench_frame="body", mapping="ect",
                                 c=c)
    # cond(J) < 200, κ(K_θ) ≤ 7: explicit inverses and LU agree to ~1e-14 (measured ≤ 2e-13)
    assert rel(ect.K, ect_reference(r, q, r.nominal_stiffness, F, c)) < 1e-12


def test_symmetric_mapping_51(rng):
    r = robot("ur5")
    q = well_conditioned_configuration(r, rng)
    S = rng.normal(size=(6, 6))
    S = 100 * (S + S.T)
    res = sp.cartesian_stiffness(r, q, r.nominal_stiffness, mapping="symmetric", S=S)
    J = pin_jacobian(r, q)
    Ji = np.linalg.inv(J)
    assert rel(res.K, Ji.T @ (np.diag(r.nominal_stiffness) + S) @ Ji) < 1e-10
    assert sp.properties.is_symmetric(res.K, rtol=1e-10)
    with pytest.raises(sp.InvalidInputError, match="S must be symmetric"):
        sp.cartesian_stiffness(r, q, 1e4, mapping="symmetric", S=S + np.triu(np.ones((6, 6)), 1))


@pytest.mark.parametrize("name", SQUARE)
@pytest.mark.parametrize("mapping", ("ct", "cct", "ect"))
@pytest.mark.parametrize("frame", FRAMES)
def test_inverse_mapping_round_trip(name, mapping, frame, rng):
    r = robot(name)
    q = well_conditioned_configuration(r, rng)
    Kt = _random_spd(rng, r.nv, 5e3)
    F = rng.normal(size=6) * 40
    c = rng.normal(size=6) if mapping == "ect" else None
    res = sp.cartesian_stiffness(r, q, Kt, F, wrench_frame=frame, frame=frame, mapping=mapping,
                                 c=c)
    back = sp.joint_stiffness(r, q, res.K, F, wrench_frame=frame, frame=frame, mapping=mapping,
                              c=c)
    assert rel(back, Kt) < 1e-9
    again = sp.cartesian_stiffness(r, q, back, F, wrench_frame=frame, frame=frame,
                                   mapping=mapping, c=c)
    assert rel(again.K, res.K) < 1e-9


def test_compliance_form_for_a_redundant_arm(rng):
    """n > m: the compliance form of Table II, C = J (K_θ − K_g)⁻¹ Jᵀ and K_C = C⁻¹, is the
    tangent compliance of the loaded elastostatic equilibrium (central differences of
    K_θ Δξ = J(ξ)ᵀ F, see support.equilibrium_compliance)."""
    r = robot("panda")
    q = well_conditioned_configuration(r, rng)
    F = np.array([5.0, -3.0, -40.0, 0.5, 1.0, -0.2])  # any load; ~40 N, a few N·m
    Kt = np.diag(r.nominal_stiffness)
    res = sp.cartesian_stiffness(r, q, Kt, F, wrench_frame="body")
    # finite differences: ~(ε|F|/k)^⅔ ≈ 1e-13 relative (support.equilibrium_compliance)
    C = equilibrium_compliance(r, q, Kt, F)
    assert rel(res.compliance, C) < 1e-10
    assert rel(res.K, np.linalg.inv(C)) < 1e-9
    twist = sp.deflection(res, F, wrench_frame="body")
    assert np.allclose(twist, C @ F, rtol=1e-10, atol=0)


def test_fewer_joints_than_task_rows_reports_only_the_compliance():
    """The two-link arm (K1 = diag(10, 20) of (61), no load) on se3 has n = 2 < m = 6."""
    r = robot("two-link")
    res = sp.cartesian_stiffness(r, r.q0, [10.0, 20.0], space="se3")
    assert res.K is None and not res.finite
    assert "no finite Cartesian stiffness" in res.note
    J = pin_jacobian(r, r.q0)
    # C = J K_θ⁻¹ Jᵀ, K_θ⁻¹ = diag(1/10, 1/20): a few roundings of O(1) numbers
    assert rel(res.compliance, J @ np.diag([0.1, 0.05]) @ J.T) < 1e-14
    with pytest.raises(sp.InvalidInputError, match="no finite Cartesian stiffness"):
        res.symmetric  # noqa: B018
    # on the plane n = m: the closed form of Sec. VI-A, K_C = adj(J)ᵀ K_θ adj(J) / det(J)²
    planar = sp.cartesian_stiffness(r, r.q0, [10.0, 20.0], space="planar")
    _, _, C, K = two_link_closed_form(r.q0, [10.0, 20.0])
    # cond(J(ξ0)) ≈ 4: rounding of two small LU solves, ~1e-15 (measured 6e-16)
    assert rel(planar.K, K) < 1e-13
    assert rel(planar.compliance, C) < 1e-13


def test_translation_space_uses_world_aligned_rows(rng):
    """T(3): a 50 N weight at the tip point, fixed in world axes. The reference is the tangent
    compliance of that loaded equilibrium by finite differences (no mapping involved)."""
    r = robot("panda")
    q = well_conditioned_configuration(r, rng)
    f = np.array([0.0, 0.0, -50.0])
    res = sp.cartesian_stiffness(r, q, r.nominal_stiffness, f, space="translation")
    assert res.frame == "world_aligned" and res.K.shape == (3, 3)
    C = equilibrium_compliance(r, q, r.nominal_stiffness, f, "world_aligned", rows=slice(0, 3))
    # C to ~(ε|f|/k)^⅔ ≈ 1e-13 relative, times κ(C) ≲ 1e3 for K_C = C⁻¹
    assert rel(res.compliance, C) < 1e-11
    assert rel(res.K, np.linalg.inv(C)) < 1e-9
    # rotations-held principal stiffnesses: eigenvalues of the symmetric part of K_C, ascending,
    # with unit directions (LAPACK eigh: residual and orthogonality ~ n ε relative)
    w, V = res.principal_stiffnesses_rotations_held, res.principal_directions_rotations_held
    assert np.all(np.diff(w) >= 0)
    assert np.allclose(res.symmetric @ V, V * w, rtol=0, atol=1e-12 * w.max())
    assert np.allclose(V.T @ V, np.eye(3), rtol=0, atol=1e-14)
    # force only: the symmetric part of C⁻¹ for the finite-difference compliance (on T(3) C_tt
    # is all of C, so the two measures agree): to the 1e-11 of C times κ(C) ≲ 1e3
    Kf = np.linalg.inv(C)
    wf, Vf = res.principal_stiffnesses, res.principal_directions
    assert np.allclose(wf, np.linalg.eigvalsh(0.5 * (Kf + Kf.T)), rtol=1e-8, atol=0)
    assert np.allclose(0.5 * (Kf + Kf.T) @ Vf, Vf * wf, rtol=0, atol=1e-8 * wf.max())
    assert np.allclose(wf, w, rtol=1e-9, atol=0)


def test_deflection_under_a_load(rng):
    r = robot("ur5")
    q = well_conditioned_configuration(r, rng)
    F = np.array([0.0, 0.0, -50.0, 0.0, 0.0, 0.0])
    res = sp.cartesian_stiffness(r, q, r.nominal_stiffness, F, wrench_frame="body")
    dx = sp.deflection(res, F, wrench_frame="body")
    # K C = I to ~κ(K) ε ≲ 1e-11 with cond(J) < 200: 1e-9 of |F| = 50 N
    assert np.allclose(res.K @ dx, F, rtol=0, atol=1e-9 * 50)


def test_singular_configuration_raises_with_the_condition_number():
    r = robot("ur5")
    # the catalog q0 of the UR5 with elbow_joint = 0: upper arm and forearm aligned, singular
    q = np.array([0.0, -1.2, 0.0, -1.9, -1.5708, 0.3])
    with pytest.raises(sp.SingularConfigurationError,
                       match=r"the Jacobian is singular .*max_condition=1e\+08") as info:
        sp.cartesian_stiffness(r, q, r.nominal_stiffness)
    assert info.value.condition_number > 1e8  # the default max_condition
    res = sp.cartesian_stiffness(r, q, r.nominal_stiffness, singular="pinv")
    assert res.singular and np.all(np.isfinite(res.K))
    # a loose limit accepts a merely ill-conditioned pose
    q_near = q.copy()
    q_near[2] = 1e-3
    cond = sp.cartesian_stiffness(r, q_near, 1e4, max_condition=1e12).condition_number
    assert 1e2 < cond < 1e12
    with pytest.raises(sp.SingularConfigurationError, match="the Jacobian .*max_condition="):
        sp.cartesian_stiffness(r, q_near, 1e4, max_condition=cond / 100)


def test_two_link_singular_when_stretched():
    """ξ² = 0: det J = l1 l2 sin ξ² = 0 (Sec. VI-A closed form), whatever ξ¹."""
    r = robot("two-link")
    with pytest.raises(sp.SingularConfigurationError, match="the Jacobian is singular"):
        sp.cartesian_stiffness(r, np.array([0.4, 0.0]), [10, 20], space="planar")


def test_k_theta_forms_are_equivalent(rng):
    """A scalar, a vector and a diagonal matrix of the same (arbitrary) 1e4 N·m/rad."""
    r = robot("ur5")
    q = well_conditioned_configuration(r, rng)
    a = sp.cartesian_stiffness(r, q, 1e4).K
    b = sp.cartesian_stiffness(r, q, np.full(6, 1e4)).K
    c = sp.cartesian_stiffness(r, q, 1e4 * np.eye(6)).K
    assert np.array_equal(a, b) and np.array_equal(b, c)


def test_square_compliance_is_j_a_inverse_jt_near_a_singularity():
    """C = J (K_θ − K_g)⁻¹ Jᵀ directly: inverting K = J⁻ᵀ A J⁻¹ would square cond(J).

    Two-link arm of Sec. VI-A nearly stretched (ξ² = 1e-4, cond(J) ≈ 5e4) against its closed
    form C = J adj(A) Jᵀ / det A: a handful of roundings of O(1) numbers, ~1e-16 relative,
    while C = K⁻¹ loses ~cond(J)² ε ≈ 1e-7.
    """
    r = robot("two-link")
    xi = np.array([0.4, 1e-4])
    f = np.array([3.0, -5.0])  # N, world axes: any load small against K_θ
    res = sp.cartesian_stiffness(r, xi, [10.0, 20.0], f, space="planar", max_condition=1e12)
    assert res.condition_number > 1e4
    _, _, C, _ = two_link_closed_form(xi, [10.0, 20.0], f)
    assert np.allclose(res.compliance, C, rtol=0, atol=1e-14 * np.abs(C).max())
    assert rel(np.linalg.inv(res.K), C) > 1e-10  # the route the test rules out fails it
    assert np.allclose(sp.deflection(res, f), C @ f, rtol=1e-12, atol=1e-15)


def test_square_compliance_near_a_singularity_is_the_loaded_equilibrium():
    """UR5 with the elbow nearly straight (cond(J) ≈ 6e4): C against the tangent compliance of
    the loaded equilibrium by finite differences (~(ε|F|/k)^⅔ ≈ 1e-13 relative, whatever
    cond(J): nothing is inverted but K_θ), which C = K⁻¹ (≈ 4e-9 off) would miss."""
    r = robot("ur5")
    q = np.array([0.0, -1.2, 2e-4, -1.9, -1.5708, 0.3])  # the catalog q0, elbow_joint = 2e-4
    F = np.array([0.0, 0.0, -50.0, 0.0, 0.0, 0.0])  # a 50 N force, body axes
    res = sp.cartesian_stiffness(r, q, r.nominal_stiffness, F, wrench_frame="body",
                                 max_condition=1e12)
    assert res.condition_number > 1e4
    C = equilibrium_compliance(r, q, r.nominal_stiffness, F)
    assert rel(res.compliance, C) < 1e-12
    assert rel(np.linalg.inv(res.K), C) > 1e-10
    d = C @ F
    assert np.allclose(sp.deflection(res, F, wrench_frame="body"), d, rtol=0,
                       atol=1e-12 * np.abs(d).max())


# -- the one load rule, space and singular vocabulary (issue 20) ------------------------------

def _body_wrench_of_world_aligned(r, q, F):
    """A world_aligned wrench re-expressed in the tip frame from Pinocchio directly: the same
    point, so ``[Rᵀ f; Rᵀ m]`` with ``R`` of ``framesForwardKinematics`` on fresh data."""
    data = r.model.createData()
    pin.framesForwardKinematics(r.model, data, q)
    R = data.oMf[r.tip_id].rotation
    return np.concatenate([R.T @ F[:3], R.T @ F[3:]])


def test_default_wrench_frame_is_world_aligned():
    """``cartesian_stiffness(robot, q, k, F)`` reads ``F`` at the tip point in world axes: the
    same K as the re-expressed body wrench given with ``wrench_frame="body"`` (docs:
    conventions, "Loads: one rule"); ``result.wrench`` is that body wrench."""
    r = robot("ur5")
    F = np.array([0.0, 0.0, -200.0, 0.0, 0.0, 0.0])
    Fb = _body_wrench_of_world_aligned(r, r.q0, F)
    default = sp.cartesian_stiffness(r, r.q0, r.nominal_stiffness, F)
    body = sp.cartesian_stiffness(r, r.q0, r.nominal_stiffness, Fb, wrench_frame="body")
    # the two re-expressions (Pinocchio's SE3 action and R.T @ f here) differ by rounding of
    # |F| = 200 N; K_g is linear in F, so K agrees to ~ε κ(K) relative (cond(J) ≈ 9 at q0)
    assert rel(default.wrench, Fb) < 1e-14
    assert rel(default.K, body.K) < 1e-12
    assert default.frame == "body"
    # and a body wrench read as world_aligned is another load: the default is not body
    other = sp.cartesian_stiffness(r, r.q0, r.nominal_stiffness, F, wrench_frame="body")
    assert rel(other.K, default.K) > 1e-6
    # deflection reads its wrench by the same rule
    assert np.allclose(sp.deflection(default, F),
                       sp.deflection(default, Fb, wrench_frame="body"), rtol=1e-13, atol=0)
    # geometric_stiffness and joint_stiffness too
    Kg = sp.geometric_stiffness(r, r.q0, F)
    assert rel(Kg, pin_geometric_stiffness(r, r.q0, Fb)) < 1e-12
    back = sp.joint_stiffness(r, r.q0, default.K, F)
    assert rel(back, np.diag(r.nominal_stiffness)) < 1e-9


def test_api_and_cli_analyze_give_the_same_k(capsys):
    """Issue 20 item 1: ``sp.cartesian_stiffness(robot, q, k, F)`` and ``stiffness-pin analyze
    ROBOT --wrench F --format json`` give the same K for the same F by default (UR5 at q0,
    F = 200 N down in world axes). JSON carries doubles exactly: equal to the last bit."""
    import json

    from stiffness_pin.cli.app import main

    r = robot("ur5")
    F = [0.0, 0.0, -200.0, 0.0, 0.0, 0.0]
    assert main(["analyze", "ur5", "--wrench", "0,0,-200,0,0,0", "--format", "json"]) == 0
    out = json.loads(capsys.readouterr().out)
    K_cli = np.array(out["results"]["cct"]["K"])
    res = sp.cartesian_stiffness(r, r.q0, r.nominal_stiffness, F)
    assert out["wrench_frame"] == "world_aligned" and out["frame"] == "body"
    np.testing.assert_array_equal(K_cli, res.K)


@pytest.mark.parametrize("frame", FRAMES)
def test_wrench_frames_agree(frame, rng):
    """A wrench given in any frame gives the K of its re-expression in the frame of J."""
    r = robot("panda")
    q = well_conditioned_configuration(r, rng)
    F = rng.normal(size=6) * 30
    data = r.model.createData()
    pin.framesForwardKinematics(r.model, data, q)
    M = data.oMf[r.tip_id]
    # the spatial wrench of a body wrench: M acting on the force (Pinocchio directly)
    Fs = M.act(pin.Force(F)).vector
    a = sp.cartesian_stiffness(r, q, r.nominal_stiffness, F, wrench_frame="body", frame=frame)
    b = sp.cartesian_stiffness(r, q, r.nominal_stiffness, Fs, wrench_frame="spatial",
                               frame=frame)
    # |Fs| ~ |F| (1 + |p|): rounding of the re-expression, amplified by κ(K) ≲ 1e4
    assert rel(a.K, b.K) < 1e-10


def test_space_defaults_to_the_robot_default_space():
    """``space=None``: the robot's ``default_space`` (the two-link arm of [G] Sec. VI-A is
    planar), so K exists without naming the space."""
    r = robot("two-link")
    assert r.default_space == "planar"
    res = sp.cartesian_stiffness(r, r.q0, [10.0, 20.0], [3.0, -5.0])
    assert res.space == "planar" and res.K.shape == (2, 2) and res.frame == "world_aligned"
    ref = sp.cartesian_stiffness(r, r.q0, [10.0, 20.0], [3.0, -5.0], space="planar")
    np.testing.assert_array_equal(res.K, ref.K)
    assert sp.geometric_stiffness(r, r.q0, [3.0, -5.0]).shape == (2, 2)
    with pytest.raises(sp.InvalidInputError, match=r"wrench_frame must be 'world_aligned' on "
                       r"space 'planar'"):
        sp.cartesian_stiffness(r, r.q0, [10.0, 20.0], [3.0, -5.0], wrench_frame="body")


def test_singular_mask_on_one_configuration():
    """``singular="mask"``: a NaN K and compliance with ``singular=True`` (the UR5 with the
    elbow straight); ``"raise"`` and ``"pinv"`` as documented; the same vocabulary in
    :func:`joint_stiffness`."""
    r = robot("ur5")
    q = np.array([0.0, -1.2, 0.0, -1.9, -1.5708, 0.3])
    res = sp.cartesian_stiffness(r, q, r.nominal_stiffness, singular="mask")
    assert res.singular and res.policy == "mask"
    assert np.isnan(res.K).all() and np.isnan(res.compliance).all()
    ok = sp.cartesian_stiffness(r, r.q0, r.nominal_stiffness)
    assert not ok.singular and ok.policy == "raise"
    with pytest.raises(sp.SingularConfigurationError, match="the Jacobian is singular") as info:
        sp.joint_stiffness(r, q, ok.K)
    assert info.value.limit == 1e8 and info.value.condition_number > 1e8
    assert np.isnan(sp.joint_stiffness(r, q, ok.K, singular="mask")).all()
    J = pin_jacobian(r, q)
    # pinv: the formula all the same, Jᵀ K_C J (CT), a few roundings of O(|K|) numbers
    assert rel(sp.joint_stiffness(r, q, ok.K, mapping="ct", singular="pinv"),
               J.T @ ok.K @ J) < 1e-13
    with pytest.raises(sp.InvalidInputError, match="singular must be one of"):
        sp.cartesian_stiffness(r, q, r.nominal_stiffness, singular="ignore")


def test_results_are_frozen(rng):
    r = robot("ur5")
    res = sp.cartesian_stiffness(r, r.q0, r.nominal_stiffness, [0, 0, -10, 0, 0, 0])
    with pytest.raises(AttributeError):
        res.K = None
    assert res.compliance is res.compliance  # cached on first access all the same
    summary = res.summary()
    assert isinstance(summary, dict) and summary["mapping"] == "cct"
    assert all(isinstance(v, (str, bool, float, int, list, type(None))) for v in summary.values())


def test_analysis_report_is_the_mapping():
    """The library's report (stiffness_pin.reports.analyze.analyze, what ``analyze`` prints)
    holds the K of cartesian_stiffness for the same inputs, the wrench as given and in the
    result frame, and the deflection C F."""
    from stiffness_pin.reports.analyze import analyze

    r = robot("ur5")
    F = np.array([5.0, 0.0, -200.0, 0.0, 1.0, 0.0])
    report = analyze(r, r.q0, r.nominal_stiffness, F, mappings=("ct", "cct"))
    for name in ("ct", "cct"):
        res = sp.cartesian_stiffness(r, r.q0, r.nominal_stiffness, F, mapping=name)
        np.testing.assert_array_equal(report["results"][name]["K"], res.K)
        np.testing.assert_array_equal(report["results"][name]["deflection"],
                                      res.compliance @ res.wrench)
        assert report["results"][name]["singular"] is False
    assert report["wrench_frame"] == "world_aligned" and report["frame"] == "body"
    np.testing.assert_array_equal(report["wrench_given"], F)
    assert rel(report["wrench"], _body_wrench_of_world_aligned(r, r.q0, F)) < 1e-14
    assert report["skipped"] == {}
    with pytest.raises(sp.InvalidInputError, match="mappings must be one of"):
        analyze(r, r.q0, r.nominal_stiffness, F, mappings=("vjm",))
