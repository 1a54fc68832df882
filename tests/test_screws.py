"""Eigenscrews, the centre of stiffness, the change of reference point, and the force-only
principal stiffnesses, each against an independent construction.

Tolerances: every quantity here comes from a handful of 6×6 LAPACK calls on matrices of
condition number ≲ 1e4, so agreement to ~1e-10 relative (a few hundred ε times κ) is what
rounding allows; where a construction is inverted twice, the bound says so.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

import stiffness_pin as sp
from stiffness_pin.batch import cartesian_stiffness_batch
from stiffness_pin.cli.app import main
from stiffness_pin.screws import KLEIN_FORM

GAMMA = KLEIN_FORM


def rotation(rng) -> np.ndarray:
    Q, R = np.linalg.qr(rng.normal(size=(3, 3)))
    Q = Q * np.sign(np.diag(R))
    return Q if np.linalg.det(Q) > 0 else -Q


def screw_twist(d, point, pitch) -> np.ndarray:
    """The unit twist about the axis through ``point`` along ``d`` with ``pitch``: the velocity
    of the origin is ``h d + point × d`` (our [v; ω] order)."""
    return np.concatenate([pitch * d + np.cross(point, d), d])


def stiffness_from_screws(R, c, pitches, lam_plus, lam_minus):
    """K with the six eigenscrews ``(±h_k)`` on three perpendicular axes through ``c``: such
    screws are mutually reciprocal (Γ-orthogonal), so ``K = T⁻ᵀ diag(λ_i t_iᵀΓt_i) T⁻¹`` has
    ``K t_i = λ_i Γ t_i``; ``λ_i`` takes the sign of the pitch, so K is positive definite."""
    cols, lam, h = [], [], []
    for k in range(3):
        for sign, lk in ((1.0, lam_plus[k]), (-1.0, lam_minus[k])):
            cols.append(screw_twist(R[:, k], c, sign * pitches[k]))
            lam.append(sign * lk)
            h.append(sign * pitches[k])
    T = np.column_stack(cols)
    mu = np.array(lam) * np.einsum("ij,ik,kj->j", T, GAMMA, T)
    Ti = np.linalg.inv(T)
    return Ti.T @ np.diag(mu) @ Ti, np.array(lam), np.array(h), T


def random_spd(rng, scale=(1e5, 1e3)):
    A = rng.normal(size=(6, 6))
    D = np.diag(np.sqrt([scale[0]] * 3 + [scale[1]] * 3))
    return D @ (A @ A.T + 6 * np.eye(6)) @ D


@pytest.fixture(scope="module")
def ur5_cct():
    r = sp.load_robot("ur5")
    F = np.array([0.431277, 1.39482, 49.9787, 0.0, 0.0, 0.0])  # 50 N weight, body frame at q0
    return r, sp.cartesian_stiffness(r, r.q0, r.nominal_stiffness, F, wrench_frame="body")


def test_eigenscrews_of_a_stiffness_built_from_known_screws():
    rng = np.random.default_rng(3)
    R, c = rotation(rng), rng.normal(size=3) * 0.2
    pitches = np.array([0.05, 0.12, 0.3])  # m/rad
    K, lam, h, _ = stiffness_from_screws(R, c, pitches, [3e4, 5e4, 8e4], [2e4, 7e4, 9e4])
    e = sp.eigenscrews(K)
    order = np.argsort(lam)
    assert e.note == "" and np.all(np.diff(e.stiffness) > 0)
    np.testing.assert_allclose(e.stiffness, lam[order], rtol=1e-10)
    np.testing.assert_allclose(e.pitch, h[order], rtol=1e-9)
    for i, j in enumerate(order):
        d = R[:, j // 2]
        assert abs(abs(e.direction[i] @ d) - 1) < 1e-10
        foot = c - d * (d @ c)  # the axis point nearest the origin
        np.testing.assert_allclose(e.point[i], foot, atol=1e-10)
    # every axis meets the others at c: that is the centre of stiffness
    np.testing.assert_allclose(sp.center_of_stiffness(K).point, c, atol=1e-10)


def test_eigenscrews_of_a_generic_stiffness():
    rng = np.random.default_rng(5)
    K = random_spd(rng)
    e = sp.eigenscrews(K)
    T = e.twists
    for i in range(6):  # the defining equation, residual ~ ε κ(K)
        t = T[:, i]
        assert np.linalg.norm(K @ t - e.stiffness[i] * GAMMA @ t) < 1e-11 * np.linalg.norm(K @ t)
    assert (e.stiffness < 0).sum() == 3 and (e.stiffness > 0).sum() == 3  # inertia of Γ
    assert np.all(np.sign(e.stiffness) == np.sign(e.pitch))
    G = T.T @ GAMMA @ T  # reciprocal screws: Γ-orthogonal
    off = G - np.diag(np.diag(G))
    assert np.abs(off).max() < 1e-12 * np.abs(np.diag(G)).max()
    np.testing.assert_allclose(np.linalg.norm(e.direction, axis=1), 1.0, rtol=1e-14)
    # pitch and axis point from the twist's definition h = ω·v/ω·ω, r = ω × v/|ω|²
    v, w = T[:3].T, T[3:].T
    np.testing.assert_allclose(e.pitch, np.einsum("ij,ij->i", w, v), rtol=1e-12)
    np.testing.assert_allclose(e.point, np.cross(w, v), atol=1e-15)
    # along each screw: λh = tᵀKt / (2 h |ω|²) h, λ/h both positive
    assert np.all(e.rotational_stiffness > 0) and np.all(e.translational_stiffness > 0)


def test_change_reference_point_is_the_rigid_transformation():
    rng = np.random.default_rng(7)
    K = random_spd(rng) + 10.0 * rng.normal(size=(6, 6))  # any 6×6, here not symmetric
    r = rng.normal(size=3)
    Kp = sp.screws.change_reference_point(K, r)
    for _ in range(3):
        t = rng.normal(size=6)
        v, w = t[:3], t[3:]
        f, m = (K @ t)[:3], (K @ t)[3:]
        t_new = np.concatenate([v - np.cross(r, w), w])  # the velocity of the new point
        wrench_new = np.concatenate([f, m - np.cross(r, f)])  # the moment about it
        np.testing.assert_allclose(Kp @ t_new, wrench_new, rtol=1e-12,
                                   atol=1e-12 * np.abs(K).max())
    np.testing.assert_allclose(sp.screws.change_reference_point(Kp, -r), K, rtol=0,
                               atol=1e-12 * np.abs(K).max())


@pytest.mark.parametrize("which", ["generic", "ur5"])
def test_screws_are_invariant_under_a_change_of_reference_point(which, ur5_cct):
    rng = np.random.default_rng(11)
    K = random_spd(rng) if which == "generic" else ur5_cct[1].K
    e = sp.eigenscrews(K)
    for r in (rng.normal(size=3), np.array([0.3, -0.2, 0.5])):
        e2 = sp.eigenscrews(sp.screws.change_reference_point(K, r))
        np.testing.assert_allclose(e2.stiffness, e.stiffness, rtol=1e-10)
        np.testing.assert_allclose(e2.pitch, e.pitch, rtol=1e-9)
        np.testing.assert_allclose(e2.direction, e.direction, atol=1e-10)
        # the same line: the new point, seen from the old origin, is on the old axis
        gap = e2.point + r - e.point
        along = np.einsum("ij,ij->i", gap, e.direction)[:, None] * e.direction
        assert np.abs(gap - along).max() < 1e-10 * (1 + np.abs(r).max())


def test_center_of_stiffness_makes_the_coupling_block_symmetric(ur5_cct):
    K = ur5_cct[1].K
    c = sp.center_of_stiffness(K)
    S = 0.5 * (K + K.T)
    Kc = sp.screws.change_reference_point(S, c.point)
    B = Kc[:3, 3:]
    assert np.abs(B - B.T).max() < 1e-12 * np.abs(K).max()
    np.testing.assert_allclose(c.K, Kc, rtol=0, atol=1e-12 * np.abs(K).max())
    # at any other point the coupling block is not symmetric
    B2 = sp.screws.change_reference_point(S, c.point + 0.01)[:3, 3:]
    assert np.abs(B2 - B2.T).max() > 1e-6 * np.abs(K).max()
    # principal axes there: eigen-decompositions of the blocks at the centre
    np.testing.assert_allclose(c.translational_stiffnesses, np.linalg.eigvalsh(S[:3, :3]),
                               rtol=1e-12)
    np.testing.assert_allclose(c.rotational_stiffnesses, np.linalg.eigvalsh(Kc[3:, 3:]),
                               rtol=1e-10)
    np.testing.assert_allclose(c.coupling_axes @ np.diag(c.coupling) @ c.coupling_axes.T,
                               0.5 * (B + B.T), atol=1e-10 * np.abs(B).max())


def test_asymmetric_stiffness_decomposes_its_symmetric_part(ur5_cct):
    K = ur5_cct[1].K  # CCT under a 50 N load: skew part ½[[0, [f]], [[f], [m]]] (44)
    e, e_sym = sp.eigenscrews(K), sp.eigenscrews(0.5 * (K + K.T))
    assert "not symmetric" in e.note and "symmetric part" in e.note
    np.testing.assert_allclose(e.skew, 0.5 * (K - K.T), rtol=0, atol=1e-15 * np.abs(K).max())
    np.testing.assert_allclose(e.stiffness, e_sym.stiffness, rtol=1e-12)
    assert e_sym.note == "" and np.abs(e_sym.skew).max() == 0
    assert "not symmetric" in sp.center_of_stiffness(K).note


def test_refusals():
    K = np.diag([1e5, 1e5, 1e5, 1e3, 1e3, -1.0])
    with pytest.raises(sp.InvalidInputError, match="symmetric part of K is not positive definite"):
        sp.eigenscrews(K)
    with pytest.raises(sp.InvalidInputError, match="not positive definite"):
        sp.center_of_stiffness(K)
    with pytest.raises(sp.InvalidInputError, match=r"K must be a \(6, 6\) spatial stiffness"):
        sp.eigenscrews(np.eye(3))
    with pytest.raises(sp.InvalidInputError, match="r must be a vector of length 3"):
        sp.screws.change_reference_point(np.eye(6), [1.0, 2.0])
    with pytest.raises(sp.InvalidInputError, match="K .*finite|finite"):
        sp.eigenscrews(np.full((6, 6), np.nan))


# -- force-only principal stiffnesses --------------------------------------------------------

def test_force_only_principal_stiffness_is_the_inverse_of_the_compliance_block(ur5_cct):
    r, res = ur5_cct
    # independent reference: (C_tt)⁻¹ is the Schur complement K_tt − K_tr K_rr⁻¹ K_rt
    K = res.K
    Kf = K[:3, :3] - K[:3, 3:] @ np.linalg.solve(K[3:, 3:], K[3:, :3])
    np.testing.assert_allclose(res.principal_stiffnesses,
                               np.linalg.eigvalsh(0.5 * (Kf + Kf.T)), rtol=1e-10)
    # the rotations-held measure: eigenvalues of the symmetric part of K_tt, kept by name
    np.testing.assert_allclose(res.principal_stiffnesses_rotations_held,
                               np.linalg.eigvalsh(0.5 * (K[:3, :3] + K[:3, :3].T)), rtol=1e-12)
    # CT: C symmetric, so k_i = 1 / eig(C_tt); and K_tt − (C_tt)⁻¹ = K_tr K_rr⁻¹ K_rt ⪰ 0
    ct = sp.cartesian_stiffness(r, r.q0, r.nominal_stiffness, mapping="ct")
    Ctt = ct.compliance[:3, :3]
    np.testing.assert_allclose(ct.principal_stiffnesses, np.sort(1 / np.linalg.eigvalsh(Ctt)),
                               rtol=1e-10)
    assert np.all(ct.principal_stiffnesses_rotations_held >= ct.principal_stiffnesses)
    # the numbers of the issue: 2.4× softer at the softest direction
    ratio = res.principal_stiffnesses_rotations_held[0] / res.principal_stiffnesses[0]
    assert 2.3 < ratio < 2.5


def test_force_only_stiffness_matches_the_printed_deflection(capsys):
    """A 50 N force along principal direction i (body frame, CT so that K does not depend on
    the load) moves the tip by exactly 50 N / k_i, as ``analyze`` prints it."""
    r = sp.load_robot("ur5")
    ct = sp.cartesian_stiffness(r, r.q0, r.nominal_stiffness, mapping="ct")
    for i in range(3):
        f = 50.0 * ct.principal_directions[:, i]
        wrench = ",".join(f"{x:.17g}" for x in np.concatenate([f, np.zeros(3)]))
        assert main(["analyze", "ur5", "--mapping", "ct", "--wrench", wrench,
                     "--wrench-frame", "body", "--format", "json"]) == 0
        out = json.loads(capsys.readouterr().out)["results"]["ct"]
        np.testing.assert_allclose(out["deflection_norm_mm"],
                                   1e3 * 50.0 / ct.principal_stiffnesses[i], rtol=1e-10)
        np.testing.assert_allclose(out["principal_stiffnesses"], ct.principal_stiffnesses,
                                   rtol=1e-12)


@pytest.mark.parametrize("name,space", [("ur5", "se3"), ("panda", "se3"), ("ur5", "translation")])
def test_batch_equals_single(name, space):
    r = sp.load_robot(name)
    rng = np.random.default_rng(2)
    Q = np.array([r.random_configuration(rng) for _ in range(6)])
    m = 6 if space == "se3" else 3
    F = np.array([5.0, -3.0, -40.0, 1.0, 0.5, -0.2])[:m]
    b = cartesian_stiffness_batch(r, Q, r.nominal_stiffness, F, space=space, singular="mask")
    for i, q in enumerate(Q):
        if b.singular[i]:
            continue
        s = sp.cartesian_stiffness(r, q, r.nominal_stiffness, F, space=space)
        tol = max(1e-11, 1e-15 * np.linalg.cond(s.K))
        np.testing.assert_allclose(b.principal_stiffnesses[i], s.principal_stiffnesses, rtol=tol)
        np.testing.assert_allclose(b.principal_stiffnesses_rotations_held[i],
                                   s.principal_stiffnesses_rotations_held, rtol=tol)
        dots = np.abs(np.einsum("ij,ij->j", b.principal_directions[i], s.principal_directions))
        np.testing.assert_allclose(dots, 1.0, atol=1e-8)


def test_analyze_reports_no_screws_for_an_indefinite_symmetric_part(capsys):
    """A soft arm under a load it cannot carry: K_θ − K_g, hence the symmetric part of K_C, is
    indefinite; the screws are refused with the reason, the rest of the report stands."""
    assert main(["analyze", "ur5", "--joint-stiffness", "10", "--wrench", "0,0,-50,0,0,0",
                 "--format", "json"]) == 0
    res = json.loads(capsys.readouterr().out)["results"]["cct"]
    assert res["eigenscrews"] is None and res["center_of_stiffness"] is None
    assert "not positive definite" in res["screw_note"]
    assert min(res["principal_stiffnesses"]) < 0 < max(res["principal_stiffnesses"])
    assert main(["analyze", "ur5", "--joint-stiffness", "10", "--wrench", "0,0,-50,0,0,0"]) == 0
    assert "eigenscrews: none (the symmetric part of K is not positive definite" in (
        capsys.readouterr().out)
