"""Stiffness identification (Sec. VII-C (87)–(94), and joint stiffness from tip deflections).

Tolerances: round-off checks use 1e-12–1e-14 relative to the matrix norm (a few dozen flops per
entry); statistical checks are stated in standard errors (se) of the estimate, at 4–5 se so that
a correct estimator fails with probability < 1e-4 per entry (normal tails), with fixed seeds.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from support import L1, equilibrium_compliance, robot, well_conditioned_configuration

import stiffness_pin as sp
import stiffness_pin.identification as idf
from stiffness_pin.errors import (
    ConvergenceError,
    DataError,
    InvalidInputError,
    SingularConfigurationError,
    UnstableEquilibriumError,
)
from stiffness_pin.identification import DeflectionSamples
from stiffness_pin.properties import skew_identity
from stiffness_pin.studies import tables

DATA = Path(__file__).parent / "data"
K_STAR = tables.TABLE_IV_K
M0 = tables.TABLE_IV_M0
K_STAR_PD = 0.5 * (K_STAR + K_STAR.T)


def _cost(res, dm, dw, m0):
    A = dm.T - idf.rotational_skew(m0) @ dw.T
    return float(np.sum((A - res.K_pd @ dw.T) ** 2))


# ---------------------------------------------------------------------------------------------
# A. Table IV, the skew structure, SPD by construction
# ---------------------------------------------------------------------------------------------

def test_table_iv_skew_part_is_half_cross_m0():
    # Every entry of K_C* and m0 is printed to 4 decimals (rounding error ≤ 5e-5 each), so
    # skew(K_C*)_ij = (K_ij − K_ji)/2 is known to ±5e-5 and ½[m0]_ij to ±2.5e-5: agreement to
    # 7.5e-5 is "equal to the printed digits".
    diff = tables.TABLE_IV_K - tables.TABLE_IV_K.T
    err = np.abs(0.5 * diff - idf.rotational_skew(M0)).max()
    assert err <= 7.5e-5
    # in fact the printed digits agree exactly: K_ij − K_ji = [m0]_ij to the last digit
    np.testing.assert_allclose(diff, pin.skew(M0), atol=1e-12)
    # and the symmetric part is positive definite (eigenvalues 11.889, 15.109, 32.688: eigvalsh
    # of the printed K_C*'s symmetric part, computed once; also quoted in the README)
    np.testing.assert_allclose(np.linalg.eigvalsh(K_STAR_PD), [11.8886, 15.1090, 32.6882],
                               atol=1e-4)


def test_rotational_skew_is_the_angular_block_of_the_body_identity():
    m0 = np.array([0.3, -1.2, 2.0])
    S = idf.rotational_skew(m0)
    np.testing.assert_array_equal(S, 0.5 * pin.skew(m0))
    np.testing.assert_array_equal(S, skew_identity(np.r_[0, 0, 0, m0], "body")[3:, 3:])


def test_noise_free_recovery_of_table_iv():
    rng = np.random.default_rng(1)
    dm = 2.0 * rng.standard_normal((40, 3))
    dm_meas, dw, _ = idf.simulate_rotational_samples(K_STAR, tables.TABLE_IV_R0, dm, rng=rng)
    res = idf.identify_rotational_stiffness(dm_meas, dw, M0)
    # exact data: everything is the true K to round-off (κ(B) ≈ 3, |K| ≈ 40)
    np.testing.assert_allclose(res.K, K_STAR, rtol=0, atol=1e-11)
    np.testing.assert_allclose(res.K_unconstrained, K_STAR, rtol=0, atol=1e-11)
    assert res.start_positive_definite and res.success
    assert res.residual_rms < 1e-12


@pytest.mark.parametrize("sigma", [0.005, 0.02, 0.1])
def test_recovery_within_standard_errors_torque_noise(sigma):
    # torque noise only: the linear model vec(A) = X s is exact, so the reported standard errors
    # are the true ones; every entry of K_pd must be within 4.5 se of K*_pd.
    rng = np.random.default_rng(int(sigma * 1e4))
    dm = 2.0 * rng.standard_normal((40, 3))
    dm_meas, dw, _ = idf.simulate_rotational_samples(K_STAR, tables.TABLE_IV_R0, dm,
                                                     sigma_torque=sigma, rng=rng)
    res = idf.identify_rotational_stiffness(dm_meas, dw, M0)
    z = np.abs(res.K_pd - K_STAR_PD) / res.std_err
    assert z.max() < 4.5
    # the residual rms estimates the noise: σ √(1 − p/(N d)) = σ √(1 − 6/120) ≈ 0.975 σ, ±15 %
    assert 0.8 * sigma < res.residual_rms < 1.15 * sigma


def test_standard_errors_are_calibrated():
    # Monte Carlo: 150 repetitions; the empirical std of each K_pd entry must match the mean
    # reported se within 25 % (the sampling error of a std from 150 draws is ~6 %).
    rng = np.random.default_rng(7)
    dm = 2.0 * rng.standard_normal((40, 3))
    _, dw, _ = idf.simulate_rotational_samples(K_STAR, tables.TABLE_IV_R0, dm, rng=rng)
    ests, ses = [], []
    for _ in range(150):
        dm_meas = dm + 0.05 * rng.standard_normal(dm.shape)
        res = idf.identify_rotational_stiffness(dm_meas, dw, M0)
        ests.append(res.K_pd)
        ses.append(res.std_err)
    ratio = np.std(ests, axis=0, ddof=1) / np.mean(ses, axis=0)
    assert np.all((ratio > 0.75) & (ratio < 1.25)), ratio


def test_error_grows_with_noise_and_unconstrained_breaks_the_structure():
    rows = tables.rotational_noise_study([(0.0, 0.0), (0.01, 0.001), (0.05, 0.005), (0.2, 0.02)],
                                      n_trials=8, rng=3)
    errs = [r.relative_error for r in rows]
    assert errs[0] < 1e-14
    assert errs[1] < errs[2] < errs[3]
    # first-order scaling: 5× the noise gives about 5× the error (within a factor 2, 8 trials)
    assert 2.5 < errs[2] / errs[1] < 10
    # plain least squares: the skew part drifts from ½[m0] in proportion to the noise, while
    # the structured estimate has it exactly (asserted elsewhere)
    skew = [r.skew_violation_unconstrained for r in rows]
    assert skew[0] < 1e-12 and skew[1] > 1e-3 and skew[1] < skew[2] < skew[3]
    assert all(r.min_eigenvalue > 0 for r in rows)


@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 2 ** 31 - 1), n=st.integers(3, 12),
       noise=st.sampled_from([0.0, 0.1, 1.0, 5.0]), weak=st.sampled_from([1e-3, 1.0, 10.0]))
def test_every_output_is_spd_with_skew_exactly_half_m0(seed, n, noise, weak):
    # includes nearly singular true K_pd (weak = 1e-3) with heavy noise, where the symmetric
    # start is often indefinite: the Cholesky form must still return K_pd ≻ 0
    rng = np.random.default_rng(seed)
    Q = np.linalg.qr(rng.standard_normal((3, 3)))[0]
    K_pd = Q @ np.diag([weak, 5.0, 20.0]) @ Q.T
    m0 = 3.0 * rng.standard_normal(3)
    dw = 0.1 * rng.standard_normal((n, 3))
    dm = dw @ (K_pd + idf.rotational_skew(m0)).T + noise * rng.standard_normal((n, 3))
    res = idf.identify_rotational_stiffness(dm, dw, m0)
    assert np.all(np.linalg.eigvalsh(res.K_pd) > 0)
    np.testing.assert_array_equal(res.K_pd, res.K_pd.T)
    skew = 0.5 * (res.K - res.K.T)
    assert np.abs(skew - 0.5 * pin.skew(m0)).max() <= 1e-14 * max(1, np.abs(res.K).max())
    # optimality: no worse than the projected symmetric start
    clipped = idf.nearest_positive_definite(res.K_start)
    A = dm.T - idf.rotational_skew(m0) @ dw.T
    # (round-off allowance: 1e-20 ‖A‖², i.e. residual agreement to ~1e-10 relative)
    assert _cost(res, dm, dw, m0) <= np.sum((A - clipped @ dw.T) ** 2) * (1 + 1e-9) + \
        1e-20 * np.sum(A ** 2)


def test_refinement_keeps_the_pd_lyapunov_optimum():
    # (92) is convex; when the symmetric stationary point is PD it is the global optimum and the
    # Cholesky refinement must stay on it (to the solver tolerance, 1e-9 relative)
    rng = np.random.default_rng(11)
    dm = 2.0 * rng.standard_normal((40, 3))
    dm_meas, dw, _ = idf.simulate_rotational_samples(K_STAR, tables.TABLE_IV_R0, dm,
                                                     sigma_torque=0.05, sigma_rotation=0.005,
                                                     rng=rng)
    res = idf.identify_rotational_stiffness(dm_meas, dw, M0)
    assert res.start_positive_definite
    np.testing.assert_allclose(res.K_pd, res.K_start, rtol=1e-9, atol=1e-9 * 30)
    # gradient of (92) at the optimum is zero: sym((K B − A) Bᵀ) = 0
    A = dm_meas.T - idf.rotational_skew(M0) @ dw.T
    G = (res.K_pd @ dw.T - A) @ dw
    assert np.abs(G + G.T).max() < 1e-9 * np.abs(A @ dw).max()


def test_indefinite_start_is_refined_to_a_better_spd_point():
    # true K_pd nearly singular, large noise: the symmetric start is indefinite
    rng = np.random.default_rng(5)
    K_pd = np.diag([1e-4, 5.0, 20.0])
    dw = 0.1 * rng.standard_normal((6, 3))
    dm = dw @ K_pd.T + 2.0 * rng.standard_normal((6, 3))
    res = idf.identify_rotational_stiffness(dm, dw, np.zeros(3))
    assert not res.start_positive_definite
    assert np.all(res.eigenvalues > 0)
    A = dm.T
    clipped = idf.nearest_positive_definite(res.K_start)
    c_ref = np.sum((A - clipped @ dw.T) ** 2)
    assert _cost(res, dm, dw, np.zeros(3)) < c_ref
    # and no random SPD perturbation of the answer does better (convexity: local = global)
    for _ in range(200):
        E = 1e-3 * rng.standard_normal((3, 3))
        Kp = res.K_pd + E + E.T
        if np.linalg.eigvalsh(Kp)[0] > 0:
            assert _cost(res, dm, dw, np.zeros(3)) <= np.sum((A - Kp @ dw.T) ** 2) + 1e-12


def test_cholesky_derivative_matches_central_differences():
    rng = np.random.default_rng(2)
    for d in (3, 6):
        theta = rng.standard_normal(d * (d + 1) // 2)
        dK = idf.chol_dK(theta, d)
        h = 1e-6
        for p in range(theta.size):
            e = np.zeros_like(theta)
            e[p] = h
            Kp = idf.chol_factor(theta + e, d) @ idf.chol_factor(theta + e, d).T
            Km = idf.chol_factor(theta - e, d) @ idf.chol_factor(theta - e, d).T
            # central differences: O(h²) truncation (~1e-12) + O(ε/h) rounding (~1e-10)
            np.testing.assert_allclose((Kp - Km) / (2 * h), dK[p], atol=1e-8)


# ---------------------------------------------------------------------------------------------
# A. Pose prediction (94) and Table V
# ---------------------------------------------------------------------------------------------

def test_prediction_inverts_the_model_and_error_is_the_rotation_angle():
    R0 = idf.project_rotation(tables.TABLE_IV_R0)
    dm = tables.TABLE_V_DM
    R_est = idf.predict_orientation(R0, K_STAR, dm)
    dw = np.linalg.solve(K_STAR, dm.T).T
    for R, w in zip(R_est, dw, strict=True):
        np.testing.assert_allclose(pin.log3(R0.T @ R), w, atol=1e-12)
        assert idf.orientation_error(R, R) < 1e-12
        e = np.array([0.01, -0.02, 0.015])
        assert idf.orientation_error(R @ pin.exp3(e), R) == pytest.approx(np.linalg.norm(e),
                                                                           rel=1e-10)


def test_table_v_predicted_rotations():
    # Table V, rows 1, 2, 4, 5: the rotation angle from R0 to the posture (94) predicts with
    # K_C*, E_θ(R0, R_est) = ‖K_C*⁻¹ Δm‖. Reference: ‖solve(K_C*, Δm)‖ of the printed digits,
    # computed once with numpy (5 digits, hence atol 5e-5).
    R0 = tables.TABLE_IV_R0
    R_est = idf.predict_orientation(R0, K_STAR, tables.TABLE_V_DM)
    rot = np.array([idf.orientation_error(idf.project_rotation(R0), R) for R in R_est])
    np.testing.assert_allclose(rot, [0.28550, 0.14269, 0.23578, 0.09740], atol=5e-5)
    # the printed errors E_θ are 17 %, 43 %, 29 % and 70 % of these (README, "Table V
    # procedure"): the measured postures (unpublished) deviate from the linear model by much more
    # than its round-off
    np.testing.assert_allclose(tables.TABLE_V_ERRORS / rot, [0.175, 0.427, 0.288, 0.701],
                               atol=2e-3)
    assert tables.TABLE_V_ROWS == (1, 2, 4, 5) and len(tables.TABLE_V_DM) == 4


def test_heldout_error_is_the_tracker_noise():
    # Table V procedure on 5 held-out samples (the 4 printed loads + 1 drawn), torque noise 0:
    # E_θ is dominated by the tracker noise on R_real, whose norm has mean σ √(8/π) ≈ 1.596 σ
    # (chi distribution, 3 dof); the prediction error from K adds a little (≤ 20 % here).
    sigma = 0.01
    row = tables.rotational_noise_study([(0.0, sigma)], n_trials=40, rng=8)[0]
    chi_mean = 1.596 * sigma
    assert row.heldout_error > 1.45 * sigma and row.heldout_error < 1.2 * chi_mean


def test_se3_identification_and_pose_prediction():
    rng = np.random.default_rng(4)
    Q = np.linalg.qr(rng.standard_normal((6, 6)))[0]
    K_pd = Q @ np.diag([300.0, 400.0, 500.0, 2e4, 3e4, 4e4]) @ Q.T
    w0 = np.array([20.0, -10.0, 40.0, 2.0, -1.5, 3.0])
    K = K_pd + skew_identity(w0, "body")
    dF = np.hstack([50 * rng.standard_normal((30, 3)), 2 * rng.standard_normal((30, 3))])
    dX = np.linalg.solve(K, dF.T).T
    res = idf.identify_se3_stiffness(dF, dX, w0)
    np.testing.assert_allclose(res.K, K, atol=1e-9 * np.abs(K).max())
    assert np.all(res.eigenvalues > 0)
    assert sp.skew_residual(res.K, w0, frame="body", relative=False) < 1e-12 * np.abs(K).max()
    # with noise: SPD, the exact skew part, and the entries within 5 se
    noisy = dX + 1e-6 * rng.standard_normal(dX.shape)
    dF_noisy = dF + 0.05 * rng.standard_normal(dF.shape)
    res = idf.identify_se3_stiffness(dF_noisy, noisy, w0)
    assert np.all(res.eigenvalues > 0)
    assert sp.skew_residual(res.K, w0, frame="body", relative=False) < 1e-12 * np.abs(K).max()
    assert res.skew_violation_unconstrained > 1e-3
    # spatial frame: skew part −½[...] (47)
    res_s = idf.identify_se3_stiffness(dF, dX @ np.eye(6), w0, frame="spatial")
    assert sp.skew_residual(res_s.K, w0, frame="spatial", relative=False) < 1e-12 * np.abs(K).max()
    # pose prediction: M_est = M0 exp(K⁻¹ ΔF) reproduces the body twist
    M0 = pin.SE3(idf.project_rotation(tables.TABLE_IV_R0), np.array([0.1, 0.2, 0.3]))
    M = idf.predict_pose(M0, K, dF[0])
    np.testing.assert_allclose(pin.log6(M0.inverse() * M).vector, dX[0], atol=1e-12)
    assert max(idf.pose_error(M, M)) < 1e-12


def test_part_a_bad_input():
    rng = np.random.default_rng(0)
    dw = rng.standard_normal((10, 3))
    with pytest.raises(DataError, match="fewer samples than unknowns"):
        idf.identify_rotational_stiffness(dw[:2], dw[:2], M0)
    planar = dw.copy()
    planar[:, 2] = 0.0          # rotations about z never excited
    with pytest.raises(DataError, match="rank-deficient excitation.*2 of 3"):
        idf.identify_rotational_stiffness(dw, planar, M0)
    with pytest.raises(InvalidInputError, match="dm must be an"):
        idf.identify_rotational_stiffness(dw[:, :2], dw, M0)
    with pytest.raises(InvalidInputError, match="m0 must be a vector of length 3"):
        idf.identify_rotational_stiffness(dw, dw, [1, 2])
    bad = dw.copy()
    bad[3, 1] = np.nan
    with pytest.raises(InvalidInputError, match="dw must contain only finite"):
        idf.identify_rotational_stiffness(dw, bad, M0)
    with pytest.raises(InvalidInputError, match="R0 must be a rotation"):
        idf.predict_orientation(2 * np.eye(3), K_STAR, dw[0])


# ---------------------------------------------------------------------------------------------
# B. Joint stiffness from deflections
# ---------------------------------------------------------------------------------------------

TWO_K = np.array([10.0, 20.0])


def _two_link_postures(rng, n):
    r = robot("two-link")
    return np.array([r.configuration_from_theta(rng.uniform([-1.0, 0.4], [1.0, 2.4]))
                     for _ in range(n)])


def _directions(rng, n, scale):
    a = rng.uniform(0, 2 * np.pi, n)
    return scale * np.column_stack([np.cos(a), np.sin(a)])


def _ur5_postures(rng, n, space="se3"):
    r = robot("ur5")
    return np.array([well_conditioned_configuration(r, rng, space) for _ in range(n)])


@pytest.mark.parametrize("noise", [1e-7, 1e-6, 1e-5])
@pytest.mark.parametrize("method", ["lm", "trf"])
def test_two_link_cct_recovery_within_noise(noise, method):
    # Exact elastostatics. Its departure from the CCT tangent is the curvature of the finite
    # increment, measured ≈ 3e-4 m × (|ΔF| / 1 N)² rms on these postures: increments of
    # 5 √noise N keep it below 1 % of the noise, so the model is exact to within the noise.
    rng = np.random.default_rng(int(noise * 1e8))
    r = robot("two-link")
    q = _two_link_postures(rng, 20)
    scale = 5 * np.sqrt(noise)
    s = idf.simulate_deflections(r, q, TWO_K,
                                 _directions(rng, 20, 4.0), scale * rng.standard_normal((20, 2)),
                                 space="planar",
                                 noise=noise, rng=rng)
    res = idf.identify_joint_stiffness(r, s, mapping="cct", method=method)
    assert res.success
    # the estimate is within 4.5 se, and se ∝ noise / |ΔF| (measured 13–114 × noise k / scale)
    assert np.all(np.abs(res.k_theta - TWO_K) < 4.5 * res.std_err), (res.k_theta, res.std_err)
    assert np.all(res.std_err < 5e2 * noise * TWO_K / scale)
    assert 0.7 * noise < res.residual_rms < 1.3 * noise


@pytest.mark.parametrize("noise", [1e-7, 1e-6])
def test_ur5_recovery_within_noise_se3(noise):
    # Exact elastostatics on se3 (body frame: a wrench that keeps its tip-frame components).
    # Preloads 3000 N / 300 N·m, increments 6 N / 0.6 N·m: the finite-increment curvature is
    # ≈ 3e-9 rms (measured), 3 % of the smaller noise, while CT misses K_g by ≈ 1e-6.
    rng = np.random.default_rng(3)
    r = robot("ur5")
    k = r.nominal_stiffness
    n = 12
    q = _ur5_postures(rng, n)
    pre = np.hstack([3000 * rng.standard_normal((n, 3)), 300 * rng.standard_normal((n, 3))])
    inc = np.hstack([6 * rng.standard_normal((n, 3)), 0.6 * rng.standard_normal((n, 3))])
    s = idf.simulate_deflections(r, q, k, pre, inc, space="se3", noise=noise, rng=rng)
    for method in ("lm", "trf"):
        res = idf.identify_joint_stiffness(r, s, mapping="cct", method=method)
        assert np.all(np.abs(res.k_theta - k) < 4.5 * res.std_err)
    # CT ignores the 3000 N preload: its residual is far above the noise at 1e-7
    ct = idf.identify_joint_stiffness(r, s, mapping="ct")
    cct = idf.identify_joint_stiffness(r, s, mapping="cct")
    assert cct.residual_rms < 1.3 * noise
    if noise == 1e-7:
        assert ct.residual_rms > 3 * cct.residual_rms


def test_ct_equals_cct_without_preload():
    rng = np.random.default_rng(9)
    r = robot("two-link")
    q = _two_link_postures(rng, 10)
    # no preload: K_g = 0, the CCT model is the CT model, whatever the data (exact here)
    s = idf.simulate_deflections(r, q, TWO_K, np.zeros((10, 2)),
                                 5e-3 * rng.standard_normal((10, 2)), space="planar", noise=1e-6,
                                 rng=rng)
    ct = idf.identify_joint_stiffness(r, s, mapping="ct")
    cct = idf.identify_joint_stiffness(r, s, mapping="cct")
    np.testing.assert_allclose(ct.k_theta, cct.k_theta, rtol=1e-9)
    np.testing.assert_allclose(ct.std_err, cct.std_err, rtol=1e-6)


def test_cct_beats_ct_under_large_loads_exact_response():
    # exact elastostatics (dead load, Newton equilibrium), small increments about a preload:
    # the CCT fit is the tangent, CT misses K_g. Measured (seed 12, 20 samples, noise 0.1 µm):
    # no preload: both 0.07 %; preload 4 N: CCT 0.14 %, CT 15.6 % (largest relative error of
    # k1, k2), residual rms 4.9e-7 m (CCT) vs 3.4e-5 m (CT). Asserted with margins of ~5×.
    rng = np.random.default_rng(12)
    r = robot("two-link")
    q = _two_link_postures(rng, 20)
    inc = 0.02 * rng.standard_normal((20, 2))
    out = {}
    for pre in (0.0, 4.0):
        s = idf.simulate_deflections(r, q, TWO_K, _directions(rng, 20, pre), inc, space="planar",
                                     noise=1e-7, rng=rng)
        out[pre] = {m: idf.identify_joint_stiffness(r, s, mapping=m) for m in ("ct", "cct")}
    err = {(p, m): np.abs(out[p][m].k_theta / TWO_K - 1).max() for p in out for m in out[p]}
    # without preload both models coincide and are close (curvature of the finite increment only)
    assert err[0.0, "ct"] == pytest.approx(err[0.0, "cct"], rel=1e-6) and err[0.0, "ct"] < 0.01
    assert err[4.0, "cct"] < 0.01
    assert err[4.0, "ct"] > 20 * err[4.0, "cct"]
    assert out[4.0]["ct"].residual_rms > 20 * out[4.0]["cct"].residual_rms


def test_cct_beats_ct_ur5_translation_exact_response():
    # UR5 with wrist_3 locked (the tool0 point lies on its axis: translation deflections cannot
    # see it), 3000 N preloads, 50 N increments, exact equilibrium, noise 1 µm. Measured: largest
    # relative error CCT 2.8 % (within 5 se), CT 13.6 %; residual rms 0.87 µm vs 5.2 µm.
    rng = np.random.default_rng(13)
    r = sp.load_robot("ur5", lock=("wrist_3_joint",))
    k = r.nominal_stiffness
    n = 12
    q = np.array([well_conditioned_configuration(r, rng, "translation") for _ in range(n)])
    pre = 3000 * rng.standard_normal((n, 3)) / np.sqrt(3)
    s = idf.simulate_deflections(r, q, k, pre, 50 * rng.standard_normal((n, 3)),
                                 space="translation", noise=1e-6, rng=rng)
    ct = idf.identify_joint_stiffness(r, s, mapping="ct")
    cct = idf.identify_joint_stiffness(r, s, mapping="cct", method="trf")
    assert np.all(np.abs(cct.k_theta - k) < 5 * cct.std_err)
    assert ct.residual_rms > 2 * cct.residual_rms
    assert np.abs(ct.k_theta / k - 1).max() > 2 * np.abs(cct.k_theta / k - 1).max()


def test_full_spd_joint_stiffness():
    rng = np.random.default_rng(21)
    r = robot("two-link")
    K = np.array([[10.0, 3.0], [3.0, 20.0]])
    q = _two_link_postures(rng, 25)
    # exact elastostatics; 1 mN increments keep the finite-increment curvature at ≈ 3e-10 m,
    # 3 % of the 10 nm noise, while the deflections (≈ 1e-5 m) dwarf the noise
    s = idf.simulate_deflections(r, q, K,
                                 _directions(rng, 25, 3.0), 1e-3 * rng.standard_normal((25, 2)),
                                 space="planar",
                                 noise=1e-8, rng=rng)
    for model in ("ct", "cct"):
        res = idf.identify_joint_stiffness(r, s, mapping=model, structure="full")
        assert np.all(np.linalg.eigvalsh(res.K) > 0)
        np.testing.assert_array_equal(res.K, res.K.T)
        if model == "cct":
            assert np.all(np.abs(res.K - K) < 4.5 * res.std_err)
    # a diagonal fit of the coupled stiffness leaves a residual far above the noise
    diag = idf.identify_joint_stiffness(r, s, mapping="cct")
    assert diag.residual_rms > 10 * res.residual_rms


def test_indefinite_full_ct_compliance_is_refined_to_spd():
    # 3 samples with 3 cm of noise on ~2 cm deflections (seed 24, exact elastostatics): the
    # linear full CT compliance is indefinite (measured eigenvalues −0.87, 0.24); the Cholesky
    # refinement returns an SPD K_θ and fits better than the projected linear compliance
    rng = np.random.default_rng(24)
    r = robot("two-link")
    q = _two_link_postures(rng, 3)
    s = idf.simulate_deflections(r, q, TWO_K, np.zeros((3, 2)), rng.standard_normal((3, 2)),
                                 space="planar", noise=3e-2, rng=rng)
    res = idf.identify_joint_stiffness(r, s, mapping="ct", structure="full")
    assert res.message == "the linear CT compliance was indefinite; refined in Cholesky form"
    assert res.success and np.all(np.linalg.eigvalsh(res.K) > 0)
    Js, Kgs = idf.sample_kinematics(r, s)
    tau = np.einsum("imn,im->in", Js, s.load)
    C_lin = np.linalg.lstsq(np.einsum("imn,pnk,ik->imp", Js, idf.sym_basis(2), tau).reshape(6, 3),
                            s.deflection.ravel(), rcond=None)[0]
    assert np.linalg.eigvalsh(idf.symmetric_from_entries(C_lin, 2))[0] < 0
    clipped = idf.nearest_positive_definite(idf.symmetric_from_entries(C_lin, 2))

    def cost(C):   # independent of the fit: Δx = J C Jᵀ ΔF
        return np.sum((s.deflection - np.einsum("imn,nk,ik->im", Js, C, tau)) ** 2)

    assert cost(np.linalg.inv(res.K)) < cost(clipped)


def test_deflection_jacobian_matches_central_differences():
    rng = np.random.default_rng(6)
    r = robot("ur5")
    q = _ur5_postures(rng, 3)
    pre = 200 * rng.standard_normal((3, 6))
    s = DeflectionSamples(q, pre, rng.standard_normal((3, 6)), np.zeros((3, 6)), "se3", "body")
    Js, Kgs = idf.sample_kinematics(r, s)
    K = np.diag(r.nominal_stiffness) + 500 * np.ones((6, 6))
    basis = idf.sym_basis(6)
    G = idf.deflection_jacobian(Js, Kgs, s.load, K, basis, mapping="cct")
    h = 1e-2   # K ~ 1e4–1e5: relative step 1e-7, truncation O(h²)
    for p in range(basis.shape[0]):
        fd = (idf.predicted_deflections(Js, Kgs, s.load, K + h * basis[p]) -
              idf.predicted_deflections(Js, Kgs, s.load, K - h * basis[p])) / (2 * h)
        np.testing.assert_allclose(G[:, p], fd.ravel(), rtol=1e-5, atol=1e-6 * np.abs(G).max())


def test_the_synthetic_equilibria_are_the_one_static_equilibrium_and_cct_is_its_tangent():
    # identification solves its synthetic elastostatics with sp.static_equilibrium (the one
    # equilibrium function: dead task force on the planar space)
    rng = np.random.default_rng(14)
    r = robot("two-link")
    q_ref = r.configuration_from_theta([0.3, 1.2])
    F = np.array([2.0, -3.0])
    q = sp.static_equilibrium(r, q_ref, TWO_K, F, space="planar").q
    J = sp.task_jacobian(r, q, frame="world_aligned", space="planar")
    # equilibrium K (q − q_ref) = J(q)ᵀ F to round-off
    np.testing.assert_allclose(TWO_K * (q - q_ref), J.T @ F, atol=1e-12)
    # the finite response to ΔF approaches the CCT prediction as O(|ΔF|²): halving ΔF divides
    # the discrepancy by ~4
    res = sp.cartesian_stiffness(r, q, TWO_K, F, mapping="cct", space="planar")
    d = rng.standard_normal(2)
    errs = []
    for t in (0.02, 0.01):
        q1 = sp.static_equilibrium(r, q_ref, TWO_K, F + t * d, space="planar", q_start=q).q
        dx = r.tip_position(q1)[:2] - r.tip_position(q)[:2]
        errs.append(np.linalg.norm(dx - res.compliance @ (t * d)))
    assert 3.5 < errs[0] / errs[1] < 4.5
    # the synthetic sample under F0 + ΔF is that same equilibrium's displacement
    s = idf.simulate_deflections(r, q, TWO_K, F, 0.02 * d, space="planar")
    q1 = sp.static_equilibrium(r, q_ref, TWO_K, F + 0.02 * d, space="planar", q_start=q).q
    np.testing.assert_allclose(s.deflection[0], r.tip_position(q1)[:2] - r.tip_position(q)[:2],
                               rtol=1e-9, atol=1e-15)
    # the arm straight up under a 200 N compressive load: τ = 0, so q_ref is an equilibrium,
    # but K_θ − K_g (K_g ~ 200 N · 0.5 m ≫ 10 N·m/rad) is indefinite: buckled, unstable
    up = r.configuration_from_theta([np.pi / 2, 0.0])
    with pytest.raises(UnstableEquilibriumError, match="unstable"):
        sp.static_equilibrium(r, up, TWO_K, np.array([0.0, -200.0]), space="planar")
    assert not hasattr(idf, "static_equilibrium")


@pytest.mark.parametrize("frame", ["body", "world_aligned", "spatial"])
def test_exact_se3_response_is_the_equilibrium_tangent(frame):
    # the exact se3 response (a UR5 under a 300 N / 30 N·m preload that keeps its components in
    # `frame`) against the tangent compliance of the loaded equilibrium computed independently
    # (support.equilibrium_compliance: fixed-point equilibria on Pinocchio's Jacobian, central
    # differences). The remainder is O(|ΔF|²), so relative to the response it is O(|ΔF|):
    # halving ΔF halves it (measured 2.000); at 1e-4 of the increment it is ≤ 5.5e-8 (measured).
    rng = np.random.default_rng(22)
    r = robot("ur5")
    k = r.nominal_stiffness
    q = _ur5_postures(rng, 1)
    pre = np.r_[300 * rng.standard_normal(3), 30 * rng.standard_normal(3)]
    d = np.r_[30 * rng.standard_normal(3), 3 * rng.standard_normal(3)]
    C = equilibrium_compliance(r, q[0], k, pre, frame)
    errs = []
    for t in (1e-2, 5e-3, 1e-4):
        s = idf.simulate_deflections(r, q, k, pre[None], (t * d)[None], space="se3", frame=frame)
        errs.append(np.linalg.norm(s.deflection[0] - C @ (t * d)) / np.linalg.norm(C @ (t * d)))
    # the remainder is second order in the load: its relative size halves with the load, so the
    # ratio at t = 1e-2 and 5e-3 is 2 (measured 2.000); ±0.25 leaves room for third-order terms
    assert abs(errs[0] / errs[1] - 2.0) < 0.25
    assert errs[2] < 1e-7


def test_part_b_bad_excitation():
    rng = np.random.default_rng(15)
    r = robot("two-link")
    q = _two_link_postures(rng, 4)
    one = DeflectionSamples(q[:1], np.zeros((1, 2)), np.ones((1, 2)), np.ones((1, 2)), "planar")
    # diagonal: 2 unknowns, 1 sample gives 2 equations (ok for the count) but full needs 3
    with pytest.raises(DataError, match="fewer samples than unknowns.*need at least 2"):
        idf.identify_joint_stiffness(r, one, structure="full")
    # every sample at one posture with one load direction: proportional equations, so a full
    # symmetric compliance (3 unknowns) is not determined (rank 2 < 3)
    same = DeflectionSamples(np.repeat(q[:1], 4, axis=0), np.zeros((4, 2)),
                             np.outer(np.arange(1, 5), [1.0, 0.5]), np.ones((4, 2)), "planar")
    with pytest.raises(DataError, match="rank-deficient excitation.*rank 2 < 3"):
        idf.identify_joint_stiffness(r, same, structure="full")
    # loads along the second link pass through joint 2's axis: τ_2 = 0, joint2 never loaded
    p1 = r.tip_placement(q[0]).translation[:2]
    elbow = np.array([L1 * np.cos(q[0][0]), L1 * np.sin(q[0][0])])   # link 1 of Sec. VI-A
    along = np.outer(np.arange(1, 5), (p1 - elbow) / np.linalg.norm(p1 - elbow))
    line = DeflectionSamples(np.repeat(q[:1], 4, axis=0), np.zeros((4, 2)), along,
                             np.ones((4, 2)), "planar")
    with pytest.raises(DataError, match="rank-deficient excitation.*never depend on joint2"):
        idf.identify_joint_stiffness(r, line)
    # UR5, translation: the tool0 point is on the wrist_3 axis, so that joint is never seen
    u = robot("ur5")
    n = 6
    qu = _ur5_postures(rng, n, "translation")
    s = idf.simulate_deflections(u, qu, u.nominal_stiffness, np.zeros((n, 3)),
                                 rng.standard_normal((n, 3)), space="translation")
    with pytest.raises(DataError, match="rank-deficient excitation.*wrist_3_joint"):
        idf.identify_joint_stiffness(u, s)
    with pytest.raises(InvalidInputError, match="load must be an"):
        idf.identify_joint_stiffness(r, DeflectionSamples(q, np.zeros((4, 2)), np.zeros((4, 3)),
                                                          np.zeros((4, 2)), "planar"))
    with pytest.raises(InvalidInputError, match="mapping must be one of"):
        idf.identify_joint_stiffness(r, one, mapping="ect")


# ---------------------------------------------------------------------------------------------
# CSV formats
# ---------------------------------------------------------------------------------------------

def test_sample_files_read_and_identify():
    dm, dw = idf.read_cartesian_csv(DATA / "identification_cartesian.csv")
    assert dm.shape == dw.shape == (40, 3)
    res = idf.identify_rotational_stiffness(dm, dw, M0)
    # generated from K_C* with σ_m = 0.02 N·m, σ_θ = 0.002 rad: within 5 se of K*_pd
    assert np.all(np.abs(res.K_pd - K_STAR_PD) < 5 * res.std_err)
    two = robot("two-link")
    s = idf.read_deflection_csv(two, DATA / "identification_two_link.csv")
    assert s.space == "planar" and s.n_samples == 16
    assert idf.infer_space(DATA / "identification_ur5.csv") == "se3"


def test_deflection_csv_round_trip(tmp_path):
    rng = np.random.default_rng(16)
    r = robot("ur5")
    q = _ur5_postures(rng, 3)
    s = idf.simulate_deflections(r, q, r.nominal_stiffness, rng.standard_normal((3, 6)),
                                 rng.standard_normal((3, 6)), space="se3")
    path = tmp_path / "d.csv"
    idf.write_deflection_csv(r, path, s)
    t = idf.read_deflection_csv(r, path, wrench_frame="body")
    assert t.space == "se3" and t.frame == "body"
    for a in ("q", "preload", "load", "deflection"):
        np.testing.assert_array_equal(getattr(t, a), getattr(s, a))


@pytest.mark.parametrize("content, message", [
    ("dm_x,dm_y,dm_z,dw_x,dw_y\n1,2,3,4,5\n", r"missing column\(s\) dw_z"),
    ("dm_x,dm_y,dm_z,dw_x,dw_y,dw_z\n1,2,3,4,5,6\n1,2,abc,4,5,6\n",
     r"row 2 \(line 3\), column dm_z: not a number \('abc'\)"),
    ("dm_x,dm_y,dm_z,dw_x,dw_y,dw_z\n1,2,3,4,,6\n", r"row 1 \(line 2\), column dw_y: empty cell"),
    ("# comment\ndm_x,dm_y,dm_z,dw_x,dw_y,dw_z\n1,2,3,4,5,6\n1,2,3,nan,5,6\n",
     r"row 2 \(line 4\), column dw_x: nan is not a finite number"),
    ("dm_x,dm_y,dm_z,dw_x,dw_y,dw_z\n1,2,3,4,5,6\n1,2,3\n", r"row 2 \(line 3\) has 3 cells"),
    ("dm_x,dm_y,dm_z,dw_x,dw_y,dw_z\n", "no data rows"),
    ("", "empty file"),
])
def test_csv_errors_name_row_and_column(tmp_path, content, message):
    path = tmp_path / "bad.csv"
    path.write_text(content)
    with pytest.raises(DataError, match=message):
        idf.read_cartesian_csv(path)


@pytest.mark.parametrize("space, axes", [("planar_xz", "xz"), ("planar_yz", "yz"),
                                         ("translation", "xyz"), ("planar", "xy")])
def test_part_b_columns_of_every_space_round_trip(tmp_path, space, axes):
    # every task space has its columns (no KeyError for planar_xz / planar_yz), the space is
    # read back from the header, and the numbers are exact (textio.CSV_FORMAT)
    r = robot("ur5")
    cols = idf.deflection_columns(r.nv, space)
    assert [c for c in cols if c.startswith("df_")] == [f"df_{a}" for a in axes]
    rng = np.random.default_rng(3)
    n, m = 4, len(axes)
    Q = np.array([r.random_configuration(rng) for _ in range(n)])
    s = DeflectionSamples(Q, rng.standard_normal((n, m)), rng.standard_normal((n, m)),
                          1e-3 * rng.standard_normal((n, m)), space)
    path = tmp_path / "b.csv"
    idf.write_deflection_csv(r, path, s)
    assert idf.infer_space(path) == space
    t = idf.read_deflection_csv(r, path)
    assert t.space == space and t.frame == "world_aligned"
    for a in ("preload", "load", "deflection"):
        np.testing.assert_array_equal(getattr(t, a), getattr(s, a))
    np.testing.assert_allclose(t.q, Q, atol=1e-15)


def test_part_b_wrenches_are_read_in_the_wrench_frame(tmp_path):
    # se3: a file whose wrenches are in world_aligned (the default) is carried into the body
    # frame of the deflections: f_body = Rᵀ f, m_body = Rᵀ m (the same point)
    r = robot("ur5")
    rng = np.random.default_rng(4)
    Q = np.array([r.random_configuration(rng) for _ in range(3)])
    W = rng.standard_normal((3, 6))
    s = DeflectionSamples(Q, W, 2 * W, 1e-3 * rng.standard_normal((3, 6)), "se3", "body")
    path = tmp_path / "w.csv"
    idf.write_deflection_csv(r, path, s)
    t = idf.read_deflection_csv(r, path)  # wrench_frame="world_aligned"
    for i, q in enumerate(t.q):
        R = r.tip_placement(q).rotation
        np.testing.assert_allclose(t.preload[i], np.r_[R.T @ W[i, :3], R.T @ W[i, 3:]],
                                   atol=1e-12)
    np.testing.assert_array_equal(t.deflection, s.deflection)


def test_a_fifo_is_refused_at_once(tmp_path):
    import os
    fifo = tmp_path / "data.csv"
    os.mkfifo(fifo)
    with pytest.raises(DataError, match="FIFO"):
        idf.read_cartesian_csv(fifo)
    with pytest.raises(DataError, match="FIFO"):
        idf.infer_space(fifo)


def test_csv_missing_file_and_part_b_columns(tmp_path):
    with pytest.raises(DataError, match="cannot read"):
        idf.read_cartesian_csv(tmp_path / "nope.csv")
    path = tmp_path / "b.csv"
    path.write_text("q1,q2,f0_x,f0_y,df_x,df_y,dp_x\n0,1,0,0,1,0,0\n")
    with pytest.raises(DataError, match=r"missing column\(s\) dp_y"):
        idf.read_deflection_csv(robot("two-link"), path)
    assert idf.deflection_columns(2, "planar") == [
        "q1", "q2", "f0_x", "f0_y", "df_x", "df_y", "dp_x", "dp_y"]


@pytest.mark.parametrize("name, space", [("ur5", "se3"), ("two-link", "planar")])
def test_deflection_model_agrees_with_the_core_mapping(name, space):
    # Δx = J (K_θ − K_g)⁻¹ Jᵀ ΔF must be the compliance of cartesian_stiffness (CCT, (32))
    # applied to ΔF; and CT the compliance of the CT mapping (round-off, κ(J) < 200)
    rng = np.random.default_rng(17)
    r = robot(name)
    m = 6 if space == "se3" else 2
    q = np.array([well_conditioned_configuration(r, rng, space) for _ in range(3)])
    pre = (100.0 if name == "ur5" else 2.0) * rng.standard_normal((3, m))
    inc = rng.standard_normal((3, m))
    k = r.nominal_stiffness
    s = DeflectionSamples(q, pre, inc, np.zeros((3, m)), space,
                          "body" if space == "se3" else "world_aligned")
    Js, Kgs = idf.sample_kinematics(r, s)
    for model in ("cct", "ct"):
        pred = idf.predicted_deflections(Js, Kgs, inc, np.diag(k), mapping=model)
        for i in range(3):
            res = sp.cartesian_stiffness(r, q[i], k, pre[i], wrench_frame=s.frame,
                                         mapping=model, frame="body", space=space)
            ref = res.compliance @ inc[i]
            np.testing.assert_allclose(pred[i], ref, rtol=1e-8, atol=1e-10 * np.abs(ref).max())


def test_cct_start_does_not_change_the_optimum():
    # a user start k0 far from the answer (×3, ×0.4) reaches the same least-squares optimum
    rng = np.random.default_rng(18)
    r = robot("two-link")
    q = _two_link_postures(rng, 15)
    # exact elastostatics, increments small enough (5 mN) to be linear to 1 % of the noise
    s = idf.simulate_deflections(r, q, TWO_K,
                                 _directions(rng, 15, 3.0), 5e-3 * rng.standard_normal((15, 2)),
                                 space="planar",
                                 noise=1e-6, rng=rng)
    ref = idf.identify_joint_stiffness(r, s)
    for method in ("lm", "trf"):
        res = idf.identify_joint_stiffness(r, s, method=method, k0=[30.0, 8.0])
        np.testing.assert_allclose(res.k_theta, ref.k_theta, rtol=1e-7)
    # k0 is a CCT start only: the linear CT fit ignores it
    ct = idf.identify_joint_stiffness(r, s, mapping="ct", k0=[30.0, 8.0])
    np.testing.assert_allclose(ct.k_theta, TWO_K, rtol=0.05)
    with pytest.raises(InvalidInputError, match="k0 must be symmetric positive definite"):
        idf.identify_joint_stiffness(r, s, k0=[-1.0, 8.0])


def test_max_condition_is_checked_and_screens_the_model():
    rng = np.random.default_rng(23)
    r = robot("two-link")
    q = _two_link_postures(rng, 4)
    s = DeflectionSamples(q, _directions(rng, 4, 3.0), rng.standard_normal((4, 2)),
                          np.zeros((4, 2)), "planar")
    for bad in (0.5, -1, float("nan"), "x", True):
        with pytest.raises(InvalidInputError, match="max_condition must be a number >= 1"):
            idf.identify_joint_stiffness(r, s, max_condition=bad)
    # K_θ = K_g of sample 2 makes its K_θ − K_g zero: the screened solve names that sample
    Js, Kgs = idf.sample_kinematics(r, s)
    with pytest.raises(SingularConfigurationError, match=r"row 2 of Q: K_θ − K_g .*deflection"):
        idf.predicted_deflections(Js, Kgs, s.load, Kgs[2], mapping="cct")


def test_non_positive_ct_compliance_is_reported():
    # deflections opposite to the load (a sign error in the data): negative compliances
    rng = np.random.default_rng(19)
    r = robot("two-link")
    q = _two_link_postures(rng, 6)
    s = idf.simulate_deflections(r, q, TWO_K, np.zeros((6, 2)), rng.standard_normal((6, 2)),
                                 space="planar")
    flipped = DeflectionSamples(s.q, s.preload, s.load, -s.deflection, "planar")
    with pytest.raises(ConvergenceError,
                       match="joint1, joint2 is not positive: the data do not determine it$"):
        idf.identify_joint_stiffness(r, flipped, mapping="ct")
    with pytest.raises(ConvergenceError, match="pass k0"):
        idf.identify_joint_stiffness(r, flipped, mapping="cct")
