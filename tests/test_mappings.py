"""CT, CCT, ECT and the symmetric mapping (Table II, (32), (51), (57), (58)) and their inverse."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from support import robot, well_conditioned_configuration

import stiffness_pin as sp

SQUARE = ("ur5", "kinova", "z1")
FRAMES = ("body", "spatial", "world_aligned")


def _rel(a, b):
    return np.abs(a - b).max() / max(np.abs(b).max(), 1e-300)


def _random_spd(rng, n, scale):
    A = rng.normal(size=(n, n))
    return scale * (A @ A.T / n + np.eye(n))


@pytest.mark.parametrize("name", SQUARE + ("panda",))
@pytest.mark.parametrize("frame", FRAMES)
def test_geometric_stiffness_is_the_derivative_of_joint_torque(name, frame, rng):
    """K_g of (32) is ∂(Jᵀ F)/∂ξ at fixed F: central differences through pin.integrate."""
    r = robot(name)
    q = r.random_configuration(rng)
    F = rng.normal(size=6) * 20
    Kg = sp.geometric_stiffness(r, q, F, frame)
    h = 1e-6
    fd = np.empty((r.nv, r.nv))
    for k in range(r.nv):
        e = np.zeros(r.nv)
        e[k] = h
        tp = sp.jacobian(r, pin.integrate(r.model, q, e), frame).T @ F
        tm = sp.jacobian(r, pin.integrate(r.model, q, -e), frame).T @ F
        fd[:, k] = (tp - tm) / (2 * h)
    assert np.abs(Kg - fd).max() <= 1e-6 * max(1.0, np.abs(Kg).max())


@pytest.mark.parametrize("name", SQUARE + ("panda", "xarm7"))
def test_cct_equals_ct_without_load(name, rng):
    r = robot(name)
    q = well_conditioned_configuration(r, rng)
    ct = sp.cartesian_stiffness(r, q, r.nominal_stiffness, mapping="ct")
    cct = sp.cartesian_stiffness(r, q, r.nominal_stiffness, np.zeros(6), mapping="cct")
    assert np.allclose(cct.K, ct.K, rtol=1e-12, atol=0)
    assert np.allclose(cct.k_g, 0.0)


@pytest.mark.parametrize("name", SQUARE)
@pytest.mark.parametrize("frame", ("body", "spatial"))
def test_ct_and_cct_match_the_explicit_inverse(name, frame, rng):
    """Check the solve-based congruence against J⁻ᵀ(K_θ − K_g)J⁻¹ written with inverses."""
    r = robot(name)
    q = well_conditioned_configuration(r, rng)
    Kt = _random_spd(rng, r.nv, 1e4)
    F = rng.normal(size=6) * 50
    J = sp.jacobian(r, q, frame)
    Ji = np.linalg.inv(J)
    Kg = sp.geometric_stiffness(r, q, F, frame)
    ct = sp.cartesian_stiffness(r, q, Kt, F, mapping="ct", frame=frame)
    cct = sp.cartesian_stiffness(r, q, Kt, F, mapping="cct", frame=frame)
    # cond(J) < 200 and cond(K_θ) ≲ 10: the explicit inverse loses at most ~1e-12 relative
    assert _rel(ct.K, Ji.T @ Kt @ Ji) < 1e-10
    assert _rel(cct.K, Ji.T @ (Kt - Kg) @ Ji) < 1e-10
    assert np.allclose(cct.k_g, Kg)


@pytest.mark.parametrize("name", SQUARE + ("panda",))
def test_ect_is_cct_minus_c_f_transpose(name, rng):
    """(58): K_ECT = K_CCT − c Fᵀ, and the joint-space form (57) with τ = Jᵀ F agrees."""
    r = robot(name)
    q = well_conditioned_configuration(r, rng)
    F = rng.normal(size=6) * 30
    c = rng.normal(size=6)
    Kt = r.nominal_stiffness
    cct = sp.cartesian_stiffness(r, q, Kt, F)
    ect = sp.cartesian_stiffness(r, q, Kt, F, mapping="ect", c=c)
    assert _rel(ect.K, cct.K - np.outer(c, F)) < 1e-12
    if r.nv == 6:
        J = sp.jacobian(r, q)
        tau = J.T @ F
        Ji = np.linalg.inv(J)
        eq57 = Ji.T @ (np.diag(Kt) - cct.k_g - J.T @ np.outer(c, tau)) @ Ji
        assert _rel(ect.K, eq57) < 1e-9


def test_symmetric_mapping_51(rng):
    r = robot("ur5")
    q = well_conditioned_configuration(r, rng)
    S = rng.normal(size=(6, 6))
    S = 100 * (S + S.T)
    res = sp.cartesian_stiffness(r, q, r.nominal_stiffness, mapping="symmetric", S=S)
    J = sp.jacobian(r, q)
    Ji = np.linalg.inv(J)
    assert _rel(res.K, Ji.T @ (np.diag(r.nominal_stiffness) + S) @ Ji) < 1e-10
    assert sp.is_symmetric(res.K, rtol=1e-10)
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
    res = sp.cartesian_stiffness(r, q, Kt, F, mapping=mapping, frame=frame, c=c)
    back = sp.joint_stiffness(r, q, res.K, F, mapping=mapping, frame=frame, c=c)
    assert _rel(back, Kt) < 1e-9
    again = sp.cartesian_stiffness(r, q, back, F, mapping=mapping, frame=frame, c=c)
    assert _rel(again.K, res.K) < 1e-9


def test_compliance_form_for_a_redundant_arm(rng):
    """n > m: C = J (K_θ − K_g)⁻¹ Jᵀ and K_C = C⁻¹ (SPEC §3)."""
    r = robot("panda")
    q = well_conditioned_configuration(r, rng)
    F = np.array([5.0, -3.0, -40.0, 0.5, 1.0, -0.2])
    Kt = np.diag(r.nominal_stiffness)
    res = sp.cartesian_stiffness(r, q, Kt, F)
    J = sp.jacobian(r, q)
    C = J @ np.linalg.inv(Kt - res.k_g) @ J.T
    assert _rel(res.compliance, C) < 1e-10
    assert _rel(res.K, np.linalg.inv(C)) < 1e-9
    twist = sp.deflection(res, F)
    assert np.allclose(twist, C @ F, rtol=1e-10, atol=0)


def test_fewer_joints_than_task_rows_reports_only_the_compliance():
    r = robot("two-link")
    res = sp.cartesian_stiffness(r, r.q0, [10.0, 20.0], space="se3")
    assert res.K is None and not res.finite
    assert "no finite Cartesian stiffness" in res.note
    J = sp.jacobian(r, r.q0)
    assert np.allclose(res.compliance, J @ np.diag([0.1, 0.05]) @ J.T)
    with pytest.raises(sp.InvalidInputError, match="no finite Cartesian stiffness"):
        res.symmetric  # noqa: B018
    planar = sp.cartesian_stiffness(r, r.q0, [10.0, 20.0], space="planar")
    Jp = sp.jacobian(r, r.q0, "world_aligned")[:2]
    assert np.allclose(planar.K, np.linalg.inv(Jp @ np.diag([0.1, 0.05]) @ Jp.T))


def test_translation_space_uses_world_aligned_rows(rng):
    r = robot("panda")
    q = well_conditioned_configuration(r, rng)
    f = np.array([0.0, 0.0, -50.0])
    res = sp.cartesian_stiffness(r, q, r.nominal_stiffness, f, space="translation")
    assert res.frame == "world_aligned" and res.K.shape == (3, 3)
    J = sp.jacobian(r, q, "world_aligned")[:3]
    Kg = np.einsum("rjk,r->jk", sp.jacobian_derivative(r, q, "world_aligned")[:3], f)
    C = J @ np.linalg.inv(np.diag(r.nominal_stiffness) - Kg) @ J.T
    assert _rel(res.K, np.linalg.inv(C)) < 1e-9
    # principal stiffnesses: eigenvalues of the symmetric part, ascending, with unit directions
    w, V = res.principal_stiffnesses, res.principal_directions
    assert np.all(np.diff(w) >= 0)
    assert np.allclose(res.symmetric @ V, V * w, atol=1e-8 * w.max())


def test_deflection_under_a_load(rng):
    r = robot("ur5")
    q = well_conditioned_configuration(r, rng)
    F = np.array([0.0, 0.0, -50.0, 0.0, 0.0, 0.0])
    res = sp.cartesian_stiffness(r, q, r.nominal_stiffness, F)
    dx = sp.deflection(res, F)
    assert np.allclose(res.K @ dx, F, atol=1e-9 * 50)


def test_singular_configuration_raises_with_the_condition_number():
    r = robot("ur5")
    q = np.array([0.0, -1.2, 0.0, -1.9, -1.5708, 0.3])  # elbow straight: a singular arm
    with pytest.raises(sp.SingularConfigurationError) as info:
        sp.cartesian_stiffness(r, q, r.nominal_stiffness)
    assert info.value.condition_number > 1e8
    res = sp.cartesian_stiffness(r, q, r.nominal_stiffness, singular="pinv")
    assert res.pseudo_inverse and np.all(np.isfinite(res.K))
    # a loose limit accepts a merely ill-conditioned pose
    q_near = q.copy()
    q_near[2] = 1e-3
    cond = sp.cartesian_stiffness(r, q_near, 1e4, max_condition=1e12).condition_number
    assert 1e2 < cond < 1e12
    with pytest.raises(sp.SingularConfigurationError):
        sp.cartesian_stiffness(r, q_near, 1e4, max_condition=cond / 100)


def test_two_link_singular_when_stretched():
    r = robot("two-link")
    with pytest.raises(sp.SingularConfigurationError):
        sp.cartesian_stiffness(r, np.array([0.4, 0.0]), [10, 20], space="planar")


def test_k_theta_forms_are_equivalent(rng):
    r = robot("ur5")
    q = well_conditioned_configuration(r, rng)
    a = sp.cartesian_stiffness(r, q, 1e4).K
    b = sp.cartesian_stiffness(r, q, np.full(6, 1e4)).K
    c = sp.cartesian_stiffness(r, q, 1e4 * np.eye(6)).K
    assert np.array_equal(a, b) and np.array_equal(b, c)


def test_square_compliance_is_j_a_inverse_jt_near_a_singularity():
    """C = J (K_θ − K_g)⁻¹ Jᵀ directly: inverting K = J⁻ᵀ A J⁻¹ would square cond(J)."""
    r = robot("ur5")
    q = np.array([0.0, -1.2, 2e-3, -1.9, -1.5708, 0.3])  # elbow nearly straight
    F = np.array([0.0, 0.0, -50.0, 0.0, 0.0, 0.0])
    res = sp.cartesian_stiffness(r, q, r.nominal_stiffness, F, max_condition=1e12)
    assert res.condition_number > 1e3
    A = np.diag(r.nominal_stiffness) - res.k_g
    C = res.J @ np.linalg.solve(A, res.J.T)
    assert np.allclose(res.compliance, C, rtol=0, atol=1e-14 * np.abs(C).max())
    # the deflection under the load is the joint-space one mapped through J
    dq = np.linalg.solve(A, res.J.T @ F)
    assert np.allclose(sp.deflection(res, F), res.J @ dq, rtol=1e-12, atol=1e-15)
