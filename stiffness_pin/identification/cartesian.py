"""Stiffness identification from measured data (Sec. VII-C of the geometric paper).

**A. Cartesian stiffness with the SE(3) structure**, (87)–(94). Under CCT the skew part of the
Cartesian stiffness is fixed by the load (44)/(45), so only its symmetric part is unknown::

    K_C = K_pd + K_skew,   K_skew = ½ [m0]  on SO(3)  (87),  skew_identity(F0) on SE(3)

Given load increments ``Δm_i`` and the displacements ``Δω_i`` they produce (body frame),
``A = ΔM − K_skew ΔΩ`` (90), ``B = ΔΩ`` (91), and ``K_pd`` solves (92)::

    min_{K_pd ≻ 0}  ‖A − K_pd B‖_F²

The problem is convex. Its symmetric stationary point solves the Lyapunov equation
``(B Bᵀ) K + K (B Bᵀ) = A Bᵀ + B Aᵀ`` (the closed-form start); a Cholesky-parametrised
least-squares refinement ``K_pd = L Lᵀ``, ``L_ii = exp(θ_i)`` then keeps the result symmetric
positive definite by construction, also when noise makes the symmetric start indefinite. The
unconstrained estimate ``ΔM ΔΩ⁺`` is reported beside it: its skew part is not ``½ [m0]``.

Pose prediction (94): ``R_est = R0 exp([K_C⁻¹ Δm])`` (body frame) and
``E_θ = ‖log(R_real⁻¹ R_est)‖``; on SE(3) ``M_est = M0 exp(K_C⁻¹ ΔF)``.

**B. Joint stiffness from tip deflections** (the least-squares approach the PROMPT paper cites
as [2]). Sample ``i`` is a posture ``q_i`` under a preload ``F0_i`` (the loaded equilibrium),
a load increment ``ΔF_i`` and the measured tip deflection ``Δx_i`` it produces, all in the frame
of the task Jacobian ``J_i``. The models are, with ``τ_i = J_iᵀ ΔF_i``::

    CT  : Δx_i = J_i K_θ⁻¹ τ_i                     (linear in the compliances K_θ⁻¹)
    CCT : Δx_i = J_i (K_θ − K_g(q_i, F0_i))⁻¹ τ_i   (32), nonlinear in K_θ

CT is solved as linear least squares in the joint compliances; CCT with
``scipy.optimize.least_squares`` (``"lm"`` or ``"trf"``), started from the CT estimate. Standard
errors come from the Jacobian ``G`` of the residual at the solution,
``cov = s² (GᵀG)⁻¹``, ``s² = ‖r‖² / (N m − p)``.

Order and units: ``[f; m]`` / ``[v; ω]`` (linear first, SPEC §3); SI (N, N·m, m, rad).
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np
import pinocchio as pin
from scipy.linalg import solve_continuous_lyapunov
from scipy.optimize import least_squares

from ..errors import InvalidInputError, StiffnessPinError
from ..kinematics import SPACE_DIM, SPACE_ROWS, compute_kinematics, task_frame
from ..mappings import geometric_stiffness_from
from ..properties import skew_identity
from ..robot import Robot
from ..validation import as_float_array, as_square_matrix, as_vector, check_finite, check_option

Model = Literal["ct", "cct"]
Structure = Literal["diagonal", "full"]
Method = Literal["lm", "trf"]

# -- Table IV / Table V of the geometric paper (SPEC §4) ---------------------------------------

#: test posture R0 of Table IV (moving platform w.r.t. the base)
TABLE_IV_R0 = np.array([[0.9843, -0.0807, 0.1567],
                        [0.0764, 0.9965, 0.0332],
                        [-0.1588, -0.0207, 0.9871]])
#: initial load m0 of Table IV (N·m, body frame)
TABLE_IV_M0 = np.array([0.0705, -2.4331, 1.0767])
#: identified stiffness K_C* of Table IV (N·m/rad)
TABLE_IV_K = np.array([[18.4938, 7.3535, -1.5249],
                       [8.4302, 27.5198, -3.7162],
                       [0.9082, -3.6457, 13.6723]])
#: the load variations of Table V (N·m); the text prints rows 1, 2, 4, 5 (row 3 is missing)
TABLE_V_DM = np.array([[0.5295, -0.4180, -3.5344],
                       [1.8026, 1.1485, -1.4490],
                       [0.7633, -0.0896, -2.9031],
                       [0.7895, 2.4847, 0.1006]])
#: the posture errors E_θ of Table V (rad), rows 1, 2, 4, 5
TABLE_V_ERRORS = np.array([0.0499, 0.0609, 0.0678, 0.0683])
#: the row numbers Table V prints
TABLE_V_ROWS = (1, 2, 4, 5)


class DataError(InvalidInputError):
    """Identification data that cannot be used: names the file, row and column when it can."""


# ==============================================================================================
# A. Cartesian stiffness with the SE(3) skew structure
# ==============================================================================================

@dataclass(frozen=True)
class CartesianIdentification:
    """The outcome of :func:`identify_rotational_stiffness` / :func:`identify_se3_stiffness`.

    ``K = K_pd + K_skew`` (87)/(93) with ``K_pd`` symmetric positive definite; ``K_start`` is
    the symmetric closed-form (Lyapunov) solution before any projection, ``K_unconstrained``
    the plain least-squares ``ΔM ΔΩ⁺``. ``std_err`` holds the standard errors of the entries
    of ``K_pd`` (from the linear symmetric model, valid while ``K_pd`` is interior).
    """

    K: np.ndarray
    K_pd: np.ndarray
    K_skew: np.ndarray
    K_start: np.ndarray
    K_unconstrained: np.ndarray
    std_err: np.ndarray
    residuals: np.ndarray
    residual_rms: float
    residual_rms_unconstrained: float
    n_samples: int
    #: the least-squares refinement reached its tolerance
    success: bool
    #: the symmetric start was already positive definite (then it is the global optimum)
    start_positive_definite: bool

    @property
    def eigenvalues(self) -> np.ndarray:
        """Eigenvalues of ``K_pd`` (ascending, all > 0)."""
        return np.linalg.eigvalsh(self.K_pd)

    @property
    def skew_violation_unconstrained(self) -> float:
        """``‖skew(K_unconstrained) − K_skew‖_F``: how far plain least squares is from (87)."""
        Ku = self.K_unconstrained
        return float(np.linalg.norm(0.5 * (Ku - Ku.T) - self.K_skew))

    @property
    def unconstrained_symmetric_eigenvalues(self) -> np.ndarray:
        Ku = self.K_unconstrained
        return np.linalg.eigvalsh(0.5 * (Ku + Ku.T))


def rotational_skew(m0) -> np.ndarray:
    """``K_skew = ½ [m0]`` (87): the angular block of :func:`skew_identity` in the body frame."""
    m = as_vector("m0", m0, 3)
    return skew_identity(np.concatenate([np.zeros(3), m]), "body")[3:, 3:]


def _samples(name: str, value, d: int) -> np.ndarray:
    arr = check_finite(name, as_float_array(name, value))
    if arr.ndim != 2 or arr.shape[1] != d:
        raise InvalidInputError(f"{name} must be an (N, {d}) array, one sample per row; "
                                f"got shape {arr.shape}")
    return arr


def _check_excitation(B: np.ndarray, d: int, what: str) -> None:
    """``B`` (d, N): the displacement samples must span all d directions."""
    n = B.shape[1]
    if n < d:
        raise DataError(f"fewer samples than unknowns: {n} samples cannot determine a {d}×{d} "
                        f"stiffness; need at least {d}")
    s = np.linalg.svd(B, compute_uv=False)
    if s[0] == 0 or s[-1] < 1e-10 * s[0]:
        rank = int(np.sum(s > 1e-10 * s[0])) if s[0] > 0 else 0
        raise DataError(f"rank-deficient excitation: the {what} span only {rank} of {d} "
                        "directions, so the stiffness is not determined in the others")


def _unique_index(d: int) -> tuple[np.ndarray, np.ndarray]:
    return np.triu_indices(d)


def _sym_basis(d: int) -> np.ndarray:
    """(p, d, d) basis of symmetric matrices, one per upper-triangle entry ``(i, j)``."""
    iu, ju = _unique_index(d)
    E = np.zeros((iu.size, d, d))
    E[np.arange(iu.size), iu, ju] = 1.0
    E[np.arange(iu.size), ju, iu] = 1.0
    return E


def _chol_params(K: np.ndarray) -> np.ndarray:
    """θ of ``K = L Lᵀ``: ``log L_ii`` then the strict lower entries (row-major)."""
    L = np.linalg.cholesky(K)
    il = np.tril_indices(K.shape[0], -1)
    return np.concatenate([np.log(np.diag(L)), L[il]])


def _chol_factor(theta: np.ndarray, d: int) -> np.ndarray:
    L = np.zeros((d, d))
    L[np.diag_indices(d)] = np.exp(theta[:d])
    L[np.tril_indices(d, -1)] = theta[d:]
    return L


def _chol_dL(theta: np.ndarray, d: int) -> np.ndarray:
    """(p, d, d): ``∂L/∂θ_p``."""
    p = theta.size
    dL = np.zeros((p, d, d))
    dL[np.arange(d), np.arange(d), np.arange(d)] = np.exp(theta[:d])
    il, jl = np.tril_indices(d, -1)
    dL[d + np.arange(il.size), il, jl] = 1.0
    return dL


def chol_dK(theta: np.ndarray, d: int) -> np.ndarray:
    """(p, d, d): ``∂K/∂θ_p`` for ``K = L Lᵀ``: ``dL Lᵀ + L dLᵀ``."""
    L = _chol_factor(theta, d)
    dL = _chol_dL(theta, d)
    G = dL @ L.T
    return G + G.transpose(0, 2, 1)


#: smallest eigenvalue of an identified K_pd relative to its largest (boundary optima, (92))
EIGENVALUE_FLOOR = 1e-10


def nearest_positive_definite(K: np.ndarray, floor: float = 1e-8) -> np.ndarray:
    """Symmetric ``K`` with eigenvalues clipped at ``floor · max(|λ|)`` (Frobenius projection)."""
    S = 0.5 * (K + K.T)
    w, V = np.linalg.eigh(S)
    lo = floor * max(float(np.abs(w).max()), np.finfo(float).tiny)
    P = (V * np.maximum(w, lo)) @ V.T
    return 0.5 * (P + P.T)


def fit_spd_with_skew(loads, displacements, K_skew) -> CartesianIdentification:
    """Solve (92) for ``K_pd ≻ 0`` with a known skew part: the array core of part A.

    ``loads`` (N, d) are the ``Δm_i`` (or ``ΔF_i``), ``displacements`` (N, d) the ``Δω_i`` (or
    twists), ``K_skew`` (d, d) the skew part fixed by the initial load. When the infimum of
    (92) lies on the boundary of the SPD cone (a singular ``K_pd``, possible with few or noisy
    samples), the result is held at eigenvalues ≥ :data:`EIGENVALUE_FLOOR` · λ_max.
    """
    dW = np.asarray(loads, dtype=float)
    dX = np.asarray(displacements, dtype=float)
    d = dW.shape[1]
    Ks = np.asarray(K_skew, dtype=float)
    M, B = dW.T, dX.T                        # (d, N) columns as in (88)
    _check_excitation(B, d, "displacement samples")
    A = M - Ks @ B                           # (90)
    BBt = B @ B.T
    # symmetric stationary point of (92): (B Bᵀ) K + K (B Bᵀ) = A Bᵀ + B Aᵀ
    K_start = solve_continuous_lyapunov(BBt, A @ B.T + B @ A.T)
    K_start = 0.5 * (K_start + K_start.T)
    start_pd = bool(np.linalg.eigvalsh(K_start)[0] > 0)
    theta0 = _chol_params(K_start if start_pd else nearest_positive_definite(K_start))

    def residual(theta):
        L = _chol_factor(theta, d)
        return (A - L @ L.T @ B).ravel()

    def jac(theta):
        dK = chol_dK(theta, d)               # (p, d, d)
        return -(dK @ B).reshape(theta.size, -1).T

    with np.errstate(over="ignore", invalid="ignore"):   # rejected trial steps may overflow
        sol = least_squares(residual, theta0, jac=jac, method="trf", xtol=1e-15, ftol=1e-15,
                            gtol=1e-15, max_nfev=500)
    L = _chol_factor(sol.x, d)
    K_pd = L @ L.T
    K_pd = 0.5 * (K_pd + K_pd.T)             # exactly symmetric, so skew(K) is K_skew alone
    if np.linalg.eigvalsh(K_pd)[0] < EIGENVALUE_FLOOR * np.linalg.eigvalsh(K_pd)[-1]:
        # the infimum of (92) over the open SPD cone lies on its boundary (a singular K_pd):
        # L_ii → 0 and L Lᵀ loses definiteness to round-off; keep it SPD at a relative floor
        K_pd = nearest_positive_definite(K_pd, EIGENVALUE_FLOOR)
    R = A - K_pd @ B
    # standard errors of the entries of K_pd from the linear symmetric model vec(A) = X s
    E = _sym_basis(d)
    X = (E @ B).reshape(E.shape[0], -1).T
    dof = X.shape[0] - X.shape[1]
    s2 = float(np.sum(R ** 2)) / dof if dof > 0 else float("nan")
    cov = s2 * np.linalg.inv(X.T @ X)
    se = np.zeros((d, d))
    iu, ju = _unique_index(d)
    se[iu, ju] = se[ju, iu] = np.sqrt(np.maximum(np.diag(cov), 0.0))
    # unconstrained least squares ΔM = K ΔΩ, K = ΔM ΔΩ⁺
    K_un = np.linalg.lstsq(B.T, M.T, rcond=None)[0].T
    n = B.shape[1]
    return CartesianIdentification(
        K=K_pd + Ks, K_pd=K_pd, K_skew=Ks, K_start=K_start, K_unconstrained=K_un,
        std_err=se, residuals=R.T.copy(), residual_rms=float(np.sqrt(np.mean(R ** 2))),
        residual_rms_unconstrained=float(np.sqrt(np.mean((M - K_un @ B) ** 2))),
        n_samples=n, success=bool(sol.success), start_positive_definite=start_pd)


def identify_rotational_stiffness(dm, dw, m0) -> CartesianIdentification:
    """Identify ``K_C = K_pd + ½ [m0]`` on SO(3) from ``Δm_i = K_C Δω_i`` (87)–(93).

    ``dm`` (N, 3): torque increments (N·m), ``dw`` (N, 3): the rotation increments in
    axis-angle form (rad), ``R_i = R0 exp([Δω_i])``, both in the body frame; ``m0`` the
    initial load (N·m, body frame).
    """
    dM = _samples("dm", dm, 3)
    dW = _samples("dw", dw, 3)
    if dM.shape != dW.shape:
        raise InvalidInputError(f"dm and dw must have the same number of rows; got {dM.shape[0]}"
                                f" and {dW.shape[0]}")
    return fit_spd_with_skew(dM, dW, rotational_skew(m0))


def identify_se3_stiffness(dF, dX, wrench0, frame: Literal["body", "spatial"] = "body"
                           ) -> CartesianIdentification:
    """The SE(3) generalisation: ``K_C = K_pd + skew_identity(F0, frame)`` (6×6, ``[f; m]``).

    ``dF`` (N, 6): wrench increments ``[Δf; Δm]``, ``dX`` (N, 6): twist increments
    ``[Δp; Δω]`` with ``M_i = M0 exp(Δx_i)`` in the body frame, ``wrench0`` the known
    initial wrench ``F0 = [f0; m0]``; the skew part is (44)/(45) (body) or (47) (spatial).
    """
    check_option("frame", frame, ("body", "spatial"))
    F = _samples("dF", dF, 6)
    X = _samples("dX", dX, 6)
    if F.shape != X.shape:
        raise InvalidInputError(f"dF and dX must have the same number of rows; got {F.shape[0]}"
                                f" and {X.shape[0]}")
    return fit_spd_with_skew(F, X, skew_identity(wrench0, frame))


def _rotation(name: str, R) -> np.ndarray:
    Rm = as_square_matrix(name, R, 3)
    if not np.allclose(Rm.T @ Rm, np.eye(3), atol=1e-3) or np.linalg.det(Rm) <= 0:
        raise InvalidInputError(f"{name} must be a rotation matrix (RᵀR = I, det R = +1)")
    return Rm


def project_rotation(R) -> np.ndarray:
    """The rotation nearest to ``R`` (SVD): printed matrices like Table IV's R0 are rounded."""
    U, _, Vt = np.linalg.svd(np.asarray(R, dtype=float))
    D = np.diag([1.0, 1.0, np.sign(np.linalg.det(U @ Vt))])
    return U @ D @ Vt


def predict_orientation(R0, K, dm) -> np.ndarray:
    """``R_est = R0 exp([K⁻¹ Δm])`` (body frame), the prediction of (94); ``dm`` (3,) or (N, 3).

    Returns (3, 3) or (N, 3, 3). ``R0`` is first projected to the nearest rotation, since
    printed matrices such as Table IV's are rounded (‖R0ᵀR0 − I‖ ≈ 1e-4 there).
    """
    R0m = project_rotation(_rotation("R0", R0))
    Km = as_square_matrix("K", K, 3)
    D = check_finite("dm", as_float_array("dm", dm))
    single = D.ndim == 1
    D = np.atleast_2d(D)
    if D.shape[1] != 3:
        raise InvalidInputError(f"dm must have 3 components per sample; got shape {D.shape}")
    dw = np.linalg.solve(Km, D.T).T
    out = np.array([R0m @ pin.exp3(w) for w in dw])
    return out[0] if single else out


def orientation_error(R_real, R_est) -> float:
    """``E_θ = ‖log(R_real⁻¹ R_est)‖`` (94), in rad."""
    Rr = _rotation("R_real", R_real)
    Re = _rotation("R_est", R_est)
    return float(np.linalg.norm(pin.log3(project_rotation(Rr.T @ Re))))


def predict_pose(M0, K, dF) -> pin.SE3:
    """``M_est = M0 exp(K⁻¹ ΔF)`` with the body twist ``[v; ω]`` (SE(3) version of (94))."""
    M0s = M0 if isinstance(M0, pin.SE3) else pin.SE3(as_square_matrix("M0", M0, 4))
    Km = as_square_matrix("K", K, 6)
    dx = np.linalg.solve(Km, as_vector("dF", dF, 6))
    return M0s * pin.exp6(dx)


def pose_error(M_real: pin.SE3, M_est: pin.SE3) -> tuple[float, float]:
    """``(E_p, E_θ)``: norms of the linear and angular parts of ``log(M_real⁻¹ M_est)``."""
    v = pin.log6(M_real.inverse() * M_est).vector
    return float(np.linalg.norm(v[:3])), float(np.linalg.norm(v[3:]))


# -- synthetic data around a posture (the experiment the paper describes) ----------------------

def simulate_rotational_samples(K, R0, dm, *, sigma_torque: float = 0.0,
                                sigma_rotation: float = 0.0,
                                rng: np.random.Generator | int | None = None):
    """Measurements of the linear model (88) with noise: returns ``(dm_meas, dw_meas, R_real)``.

    The true posture is ``R_real = R0 exp([K⁻¹ Δm])``. The sensor reads
    ``Δm + σ_torque n_m``; the tracker reads ``R_real exp([σ_rotation n_θ])``, from which
    ``Δω_meas = log(R0ᵀ R_meas)``; ``n_m, n_θ`` standard normal 3-vectors.
    """
    rng = np.random.default_rng(rng)
    R0m = project_rotation(R0)
    D = np.atleast_2d(np.asarray(dm, dtype=float))
    R_real = predict_orientation(R0m, K, D).reshape(-1, 3, 3)
    n = D.shape[0]
    dm_meas = D + sigma_torque * rng.standard_normal((n, 3))
    noise = sigma_rotation * rng.standard_normal((n, 3))
    R_meas = np.array([R @ pin.exp3(e) for R, e in zip(R_real, noise, strict=True)])
    dw_meas = np.array([pin.log3(R0m.T @ R) for R in R_meas])
    return dm_meas, dw_meas, R_meas


@dataclass(frozen=True)
class NoiseStudyRow:
    """One noise level of :func:`rotational_noise_study` (means over the trials)."""

    sigma_torque: float
    sigma_rotation: float
    relative_error: float               # ‖K − K*‖_F / ‖K*‖_F, structured (87)–(93)
    relative_error_unconstrained: float  # the same for plain least squares
    skew_violation_unconstrained: float  # ‖skew(K_ls) − ½[m0]‖_F (N·m/rad)
    min_eigenvalue: float                # smallest eigenvalue of K_pd over all trials
    heldout_error: float                 # mean E_θ (94) on the held-out samples (rad)
    heldout_error_max: float
    trials: int


def rotational_noise_study(noise_levels, *, K=TABLE_IV_K, R0=TABLE_IV_R0, m0=TABLE_IV_M0,
                           n_samples: int = 40, load_scale: float = 2.0, n_trials: int = 50,
                           heldout_dm=None, rng: np.random.Generator | int | None = 0
                           ) -> list[NoiseStudyRow]:
    """The synthetic Sec. VII-C experiment: identify ``K`` from ``n_samples`` noisy samples.

    For every ``(sigma_torque, sigma_rotation)`` in ``noise_levels`` and each trial: draw
    ``Δm_i ~ N(0, load_scale² I)`` (N·m), measure with :func:`simulate_rotational_samples`,
    identify with :func:`identify_rotational_stiffness`, then predict the held-out postures
    (default: the four Table V loads plus a fifth drawn like the others, for the missing row 3)
    and score them with (94) against noisy measured postures.
    """
    rng = np.random.default_rng(rng)
    K = as_square_matrix("K", K, 3)
    Kn = float(np.linalg.norm(K))
    rows = []
    for s_m, s_r in noise_levels:
        err, err_un, skew_un, min_eig, held = [], [], [], [], []
        for _ in range(n_trials):
            dm = load_scale * rng.standard_normal((n_samples, 3))
            dm_meas, dw_meas, _ = simulate_rotational_samples(
                K, R0, dm, sigma_torque=s_m, sigma_rotation=s_r, rng=rng)
            res = identify_rotational_stiffness(dm_meas, dw_meas, m0)
            err.append(np.linalg.norm(res.K - K) / Kn)
            err_un.append(np.linalg.norm(res.K_unconstrained - K) / Kn)
            skew_un.append(res.skew_violation_unconstrained)
            min_eig.append(res.eigenvalues[0])
            test_dm = (np.vstack([TABLE_V_DM, load_scale * rng.standard_normal((1, 3))])
                       if heldout_dm is None else np.atleast_2d(heldout_dm))
            tdm_meas, _, R_meas = simulate_rotational_samples(
                K, R0, test_dm, sigma_torque=s_m, sigma_rotation=s_r, rng=rng)
            R_est = predict_orientation(R0, res.K, tdm_meas)
            held.extend(orientation_error(Rr, Re) for Rr, Re in zip(R_meas, R_est, strict=True))
        rows.append(NoiseStudyRow(
            sigma_torque=float(s_m), sigma_rotation=float(s_r),
            relative_error=float(np.mean(err)), relative_error_unconstrained=float(np.mean(err_un)),
            skew_violation_unconstrained=float(np.mean(skew_un)),
            min_eigenvalue=float(np.min(min_eig)), heldout_error=float(np.mean(held)),
            heldout_error_max=float(np.max(held)), trials=n_trials))
    return rows


# ==============================================================================================
# B. Joint stiffness from tip deflections
# ==============================================================================================

@dataclass(frozen=True)
class DeflectionSamples:
    """Samples for :func:`identify_joint_stiffness`, one per row, in the frame of ``J``.

    ``q`` (N, nq) configurations (the loaded equilibria), ``preload`` (N, m) the wrench ``F0``
    already acting there, ``load`` (N, m) the increment ``ΔF``, ``deflection`` (N, m) the
    measured tip displacement ``Δx`` it produces. ``space``/``frame`` as in
    :func:`stiffness_pin.cartesian_stiffness` (translation and planar: world_aligned).
    """

    q: np.ndarray
    preload: np.ndarray
    load: np.ndarray
    deflection: np.ndarray
    space: str = "translation"
    frame: str = "world_aligned"

    @property
    def n_samples(self) -> int:
        return self.q.shape[0]


@dataclass(frozen=True)
class JointIdentification:
    """The outcome of :func:`identify_joint_stiffness`.

    ``K`` is the identified ``K_θ`` (nv, nv); ``k_theta`` its diagonal (``structure="diagonal"``)
    or ``K`` itself (``"full"``), with ``std_err`` of the same shape; ``residuals`` (N, m) are
    ``Δx_measured − Δx_model`` (m, or rad for rotation rows).
    """

    K: np.ndarray
    k_theta: np.ndarray
    std_err: np.ndarray
    covariance: np.ndarray
    residuals: np.ndarray
    residual_rms: float
    model: str
    structure: str
    method: str
    space: str
    frame: str
    n_samples: int
    success: bool
    nfev: int
    message: str = ""
    joint_names: list[str] = field(default_factory=list)


def _check_samples(robot: Robot, s: DeflectionSamples) -> DeflectionSamples:
    tf = task_frame(s.frame, s.space)
    m = SPACE_DIM[s.space]
    Q = check_finite("q", as_float_array("q", s.q))
    if Q.ndim != 2 or Q.shape[1] != robot.nq:
        raise InvalidInputError(f"q must be an (N, nq={robot.nq}) array; got shape {Q.shape}")
    n = Q.shape[0]
    arrs = {}
    for name in ("preload", "load", "deflection"):
        a = check_finite(name, as_float_array(name, getattr(s, name)))
        if a.shape != (n, m):
            raise InvalidInputError(f"{name} must be an (N={n}, {m}) array for space "
                                    f"{s.space!r}; got shape {a.shape}")
        arrs[name] = a
    return DeflectionSamples(Q, arrs["preload"], arrs["load"], arrs["deflection"], s.space, tf)


def sample_kinematics(robot: Robot, samples: DeflectionSamples):
    """Per-sample task Jacobians ``J_i`` (N, m, n) and ``K_g(q_i, F0_i)`` (N, n, n) of (32)."""
    rows = SPACE_ROWS[samples.space]
    Js, Kgs = [], []
    for q, F0 in zip(samples.q, samples.preload, strict=True):
        q = robot.check_configuration(q)
        J6, dJ6 = compute_kinematics(robot, q, samples.frame, hessian=True)
        Js.append(J6[rows].copy())
        Kgs.append(geometric_stiffness_from(dJ6[rows], F0))
    return np.array(Js), np.array(Kgs)


def predicted_deflections(Js: np.ndarray, Kgs: np.ndarray, loads: np.ndarray, K: np.ndarray,
                          model: Model = "cct") -> np.ndarray:
    """``Δx_i = J_i (K − K_g,i)⁻¹ J_iᵀ ΔF_i`` (CCT) or ``J_i K⁻¹ J_iᵀ ΔF_i`` (CT); (N, m)."""
    tau = np.einsum("imn,im->in", Js, loads)
    A = K[None] - Kgs if model == "cct" else np.broadcast_to(K, Kgs.shape)
    u = np.linalg.solve(A, tau[..., None])[..., 0]
    return np.einsum("imn,in->im", Js, u)


def _deflection_jacobian(Js, Kgs, loads, K, dK, model) -> np.ndarray:
    """``∂Δx/∂θ_p = −J_i A_i⁻¹ (∂K/∂θ_p) A_i⁻¹ τ_i``: (N m, p), with ``dK`` (p, n, n)."""
    tau = np.einsum("imn,im->in", Js, loads)
    A = K[None] - Kgs if model == "cct" else np.broadcast_to(K, Kgs.shape)
    u = np.linalg.solve(A, tau[..., None])[..., 0]                 # A⁻¹ τ     (N, n)
    Bt = np.linalg.solve(A.transpose(0, 2, 1), Js.transpose(0, 2, 1))  # A⁻ᵀ Jᵀ (N, n, m)
    G = -np.einsum("inm,pnk,ik->imp", Bt, dK, u)
    return G.reshape(-1, dK.shape[0])


def _diag_basis(n: int) -> np.ndarray:
    E = np.zeros((n, n, n))
    E[np.arange(n), np.arange(n), np.arange(n)] = 1.0
    return E


def _param_names(robot: Robot, structure: str) -> list[str]:
    names = robot.joint_names if len(robot.joint_names) == robot.nv else \
        [f"q{i + 1}" for i in range(robot.nv)]
    if structure == "diagonal":
        return list(names)
    iu, ju = _unique_index(robot.nv)
    return [names[i] if i == j else f"{names[i]}–{names[j]}" for i, j in zip(iu, ju, strict=True)]


def _ct_design(Js, loads, basis) -> np.ndarray:
    """Design of the CT model, linear in the compliance ``C = Σ c_p E_p``: (N m, p)."""
    tau = np.einsum("imn,im->in", Js, loads)
    return np.einsum("imn,pnk,ik->imp", Js, basis, tau).reshape(-1, basis.shape[0])


def _check_design(X: np.ndarray, names: list[str], n_samples: int, m: int) -> None:
    p = X.shape[1]
    if X.shape[0] < p:
        need = math.ceil(p / m)
        raise DataError(f"fewer samples than unknowns: {n_samples} sample(s) × {m} deflection "
                        f"components = {X.shape[0]} equations < {p} unknowns; need at least "
                        f"{need} samples")
    norms = np.linalg.norm(X, axis=0)
    # a column at round-off level relative to the others: that joint never moves the tip
    dead = [names[i] for i in range(p) if not norms[i] > 1e-10 * norms.max()]
    if dead:
        raise DataError("rank-deficient excitation: the measured deflections never depend on "
                        f"{', '.join(dead)} (its column of the design matrix is zero)")
    s, Vt = np.linalg.svd(X / norms, full_matrices=False)[1:]
    if s[-1] < 1e-8 * s[0]:
        rank = int(np.sum(s >= 1e-8 * s[0]))
        v = Vt[-1]
        worst = [names[i] for i in np.argsort(-np.abs(v))[:3] if abs(v[i]) > 0.2]
        raise DataError(f"rank-deficient excitation: design matrix rank {rank} < {p} unknowns; "
                        f"the samples do not separate {', '.join(worst)} (vary postures and "
                        "load directions)")


def _covariance(G: np.ndarray, r: np.ndarray) -> np.ndarray:
    dof = G.shape[0] - G.shape[1]
    s2 = float(r @ r) / dof if dof > 0 else float("nan")
    return s2 * np.linalg.pinv(G.T @ G)


def identify_joint_stiffness(robot: Robot, samples: DeflectionSamples, *, model: Model = "cct",
                             structure: Structure = "diagonal", method: Method = "lm",
                             k0=None) -> JointIdentification:
    """Estimate ``K_θ`` from tip deflections under load (diagonal by default, or full SPD).

    CT: linear least squares in the compliances ``c = diag(K_θ⁻¹)`` (or the symmetric
    ``C = K_θ⁻¹``), ``Δx_i = J_i C J_iᵀ ΔF_i``; a full ``C`` that comes out indefinite is
    refined in Cholesky form so the result is SPD. CCT (32): nonlinear least squares
    ``min Σ ‖Δx_i − J_i (K_θ − K_g,i)⁻¹ J_iᵀ ΔF_i‖²`` with ``scipy.optimize.least_squares``
    (``method`` ``"lm"`` or ``"trf"``; trf keeps diagonal entries positive), started from
    ``k0`` or the CT estimate; full ``K_θ`` is parametrised as ``L Lᵀ`` (SPD by construction).
    Standard errors: ``cov = s² (GᵀG)⁻¹`` with ``G`` the Jacobian of the residual with
    respect to the reported entries at the solution.
    """
    check_option("model", model, ("ct", "cct"))
    check_option("structure", structure, ("diagonal", "full"))
    check_option("method", method, ("lm", "trf"))
    s = _check_samples(robot, samples)
    n, m, N = robot.nv, SPACE_DIM[s.space], s.n_samples
    Js, Kgs = sample_kinematics(robot, s)
    dx = s.deflection
    names = _param_names(robot, structure)
    basis = _diag_basis(n) if structure == "diagonal" else _sym_basis(n)
    X = _ct_design(Js, s.load, basis)
    _check_design(X, names, N, m)
    # CT: linear least squares in the compliances
    c = np.linalg.lstsq(X, dx.ravel(), rcond=None)[0]
    C = np.einsum("p,pij->ij", c, basis)
    message = ""
    nfev = 0
    success = True
    if structure == "full" and np.linalg.eigvalsh(C)[0] <= 0:
        C, nfev, success = _refine_ct_compliance(Js, s.load, dx, C)
        message = "the linear CT compliance was indefinite; refined in Cholesky form"
    if structure == "diagonal":
        if np.any(c <= 0) and not (model == "cct" and k0 is not None):
            bad = [names[i] for i in np.flatnonzero(c <= 0)]
            hint = "; pass k0 to start the CCT fit elsewhere" if model == "cct" else ""
            raise StiffnessPinError(f"the CT estimate of the compliance of {', '.join(bad)} is "
                                    f"not positive: the data do not determine it{hint}")
        K = np.diag(1.0 / np.where(c > 0, c, 1.0))
    else:
        K = np.linalg.inv(C)
        K = 0.5 * (K + K.T)
    if model == "cct":
        if k0 is not None:                   # a user start replaces the CT estimate
            K = _as_k(k0, n, structure)
        K, nfev, success, message = _fit_cct(Js, Kgs, s.load, dx, K, structure, method)
    # residuals and standard errors at the solution, in the reported entries of K
    pred = predicted_deflections(Js, Kgs, s.load, K, model)
    r = (dx - pred).ravel()
    G = _deflection_jacobian(Js, Kgs, s.load, K, basis, model)
    cov = _covariance(G, r)
    se_vec = np.sqrt(np.maximum(np.diag(cov), 0.0))
    if structure == "diagonal":
        k_theta, se = np.diag(K).copy(), se_vec
    else:
        iu, ju = _unique_index(n)
        k_theta, se = K.copy(), np.zeros((n, n))
        se[iu, ju] = se[ju, iu] = se_vec
    return JointIdentification(
        K=K, k_theta=k_theta, std_err=se, covariance=cov, residuals=(dx - pred),
        residual_rms=float(np.sqrt(np.mean(r ** 2))), model=model, structure=structure,
        method=method if model == "cct" else "linear", space=s.space, frame=s.frame,
        n_samples=N, success=success, nfev=nfev, message=message,
        joint_names=list(robot.joint_names))


def _as_k(k0, n: int, structure: str) -> np.ndarray:
    from ..validation import as_stiffness_matrix

    K = as_stiffness_matrix("k0", k0, n)
    if np.linalg.eigvalsh(0.5 * (K + K.T))[0] <= 0:
        raise InvalidInputError("k0 must be symmetric positive definite")
    return np.diag(np.diag(K)) if structure == "diagonal" else 0.5 * (K + K.T)


def _refine_ct_compliance(Js, loads, dx, C):
    n = C.shape[0]
    Kg0 = np.zeros((Js.shape[0], n, n))

    def residual(theta):
        Cm = _chol_factor(theta, n) @ _chol_factor(theta, n).T
        return (dx - predicted_deflections(Js, Kg0, loads, np.linalg.inv(Cm), "ct")).ravel()

    tau = np.einsum("imn,im->in", Js, loads)

    def jac(theta):
        dC = chol_dK(theta, n)
        return -np.einsum("imn,pnk,ik->imp", Js, dC, tau).reshape(-1, theta.size)

    sol = least_squares(residual, _chol_params(nearest_positive_definite(C, 1e-6)), jac=jac,
                        method="trf", x_scale="jac")
    L = _chol_factor(sol.x, n)
    return L @ L.T, int(sol.nfev), bool(sol.success)


def _fit_cct(Js, Kgs, loads, dx, K0, structure, method):
    n = K0.shape[0]
    dxr = dx.ravel()
    if structure == "diagonal":
        scale = np.diag(K0).copy()           # work in θ = k / k0 for conditioning
        basis = _diag_basis(n)

        def to_K(theta):
            return np.diag(theta * scale)

        def residual(theta):
            return dxr - predicted_deflections(Js, Kgs, loads, to_K(theta), "cct").ravel()

        def jac(theta):
            return -_deflection_jacobian(Js, Kgs, loads, to_K(theta), basis, "cct") * scale

        theta0 = np.ones(n)
        bounds = (np.full(n, 1e-9), np.full(n, np.inf)) if method == "trf" else (-np.inf, np.inf)
    else:
        scale_k = float(np.abs(np.diag(K0)).max())

        def to_K(theta):
            L = _chol_factor(theta, n)
            return scale_k * (L @ L.T)

        def residual(theta):
            return dxr - predicted_deflections(Js, Kgs, loads, to_K(theta), "cct").ravel()

        def jac(theta):
            dK = scale_k * chol_dK(theta, n)
            return -_deflection_jacobian(Js, Kgs, loads, to_K(theta), dK, "cct")

        theta0 = _chol_params(K0 / scale_k)
        bounds = (-np.inf, np.inf)
    kw = dict(xtol=1e-14, ftol=1e-14, gtol=1e-14, max_nfev=200 * (theta0.size + 1))
    if method == "lm" and dxr.size < theta0.size:
        raise DataError(f"fewer equations ({dxr.size}) than unknowns ({theta0.size}) for 'lm'")
    try:
        sol = least_squares(residual, theta0, jac=jac, method=method, bounds=bounds, **kw)
    except np.linalg.LinAlgError as exc:
        raise StiffnessPinError(f"CCT fit failed: K_θ − K_g became singular ({exc})") from None
    return to_K(sol.x), int(sol.nfev), bool(sol.success), str(sol.message)


# -- synthetic deflection experiments ----------------------------------------------------------

def static_equilibrium(robot: Robot, q_ref, force, k_theta, *, space: str = "translation",
                       start=None, tol: float = 1e-13, max_iter: int = 50) -> np.ndarray:
    """The exact loaded equilibrium ``q`` of ``K_θ (q ⊖ q_ref) = J(q)ᵀ F`` for a dead load.

    ``force`` acts at the tip point, constant in world axes (``space`` translation or planar),
    so ``τ = J(q)ᵀ F`` is exact at every ``q`` (potential ``−Fᵀ p(q)``). Newton's method, whose
    tangent is the CCT joint stiffness ``K_θ − K_g`` (32), started from the configuration
    ``start`` (default ``q_ref``); the equilibrium found must be stable (``K_θ − K_g`` positive
    definite), otherwise :class:`StiffnessPinError`.
    """
    check_option("space", space, ("translation", "planar"))
    rows = SPACE_ROWS[space]
    q_ref = robot.check_configuration(q_ref)
    F = as_vector("force", force, SPACE_DIM[space])
    K = np.asarray(k_theta, dtype=float)
    K = np.diag(K) if K.ndim == 1 else K
    d = np.zeros(robot.nv) if start is None else \
        pin.difference(robot.model, q_ref, robot.check_configuration(start, "start"))
    for _ in range(max_iter):
        q = pin.integrate(robot.model, q_ref, d)
        J6, dJ6 = compute_kinematics(robot, q, "world_aligned", hessian=True)
        g = K @ d - J6[rows].T @ F
        T = K - geometric_stiffness_from(dJ6[rows], F)
        if np.linalg.norm(g) <= tol * max(1.0, np.linalg.norm(K @ d)):
            if np.linalg.eigvalsh(0.5 * (T + T.T))[0] <= 0:
                raise StiffnessPinError("the loaded equilibrium is unstable (K_θ − K_g is not "
                                        "positive definite): the load is too large for K_θ")
            return q
        d = d - np.linalg.solve(T, g)
    raise StiffnessPinError("static equilibrium did not converge (load too large for K_θ?)")


def simulate_deflections(robot: Robot, q, preload, load, k_theta, *,
                         space: str = "translation", frame: str = "body", exact: bool = True,
                         noise: float = 0.0, rng: np.random.Generator | int | None = None
                         ) -> DeflectionSamples:
    """Synthetic samples: at each loaded posture ``q_i`` (under ``preload_i``) add ``load_i``.

    ``exact=True``: the true finite response of the elastic arm, ``Δx = p(q') − p(q)`` with
    ``q'`` the equilibrium under ``F0 + ΔF`` (:func:`static_equilibrium`, the reference
    posture chosen so that ``q`` is the equilibrium under ``F0``). ``exact=False``: the CCT
    linear model (32) itself, in ``frame`` on se3 (exact responses need a dead load: translation
    or planar only). Gaussian noise of standard deviation ``noise`` (m) is added to
    every deflection component.
    """
    check_option("space", space, ("translation", "planar") if exact else
                 ("se3", "translation", "planar"))
    rng = np.random.default_rng(rng)
    rows = SPACE_ROWS[space]
    Q = np.atleast_2d(np.asarray(q, dtype=float))
    F0 = np.atleast_2d(np.asarray(preload, dtype=float))
    dF = np.atleast_2d(np.asarray(load, dtype=float))
    K = np.asarray(k_theta, dtype=float)
    K = np.diag(K) if K.ndim == 1 else K
    s = _check_samples(robot, DeflectionSamples(Q, F0, dF, np.zeros_like(dF), space, frame))
    if exact:
        out = []
        for qi, f0, df in zip(s.q, s.preload, s.load, strict=True):
            J6 = compute_kinematics(robot, qi, "world_aligned", hessian=False)[0]
            # reference posture with K (q − q_ref) = J(q)ᵀ F0, so q is the F0 equilibrium
            q_ref = pin.integrate(robot.model, qi, -np.linalg.solve(K, J6[rows].T @ f0))
            static_equilibrium(robot, q_ref, f0, K, space=space, start=qi)  # stable at F0?
            q1 = static_equilibrium(robot, q_ref, f0 + df, K, space=space, start=qi)
            p = lambda qq: robot.tip_position(qq)[rows]
            out.append(p(q1) - p(qi))
        dx = np.array(out)
    else:
        Js, Kgs = sample_kinematics(robot, s)
        dx = predicted_deflections(Js, Kgs, s.load, K, "cct")
    dx = dx + noise * rng.standard_normal(dx.shape)
    return DeflectionSamples(s.q, s.preload, s.load, dx, space, s.frame)


# ==============================================================================================
# CSV formats (header row, SI units, one sample per row; '#' lines are comments)
# ==============================================================================================

#: part A, SO(3): torque increments Δm (N·m) and rotation increments Δω (rad), body frame
CARTESIAN_COLUMNS = ("dm_x", "dm_y", "dm_z", "dw_x", "dw_y", "dw_z")
#: part A, SE(3): wrench increments [Δf; Δm] (N, N·m) and twist increments [Δp; Δω] (m, rad)
SE3_COLUMNS = ("df_x", "df_y", "df_z", "dm_x", "dm_y", "dm_z",
               "dp_x", "dp_y", "dp_z", "dw_x", "dw_y", "dw_z")
_AXES = {"planar": ("x", "y"), "translation": ("x", "y", "z"), "se3": ("x", "y", "z")}


def deflection_columns(nv: int, space: str) -> list[str]:
    """Part B columns: ``q1..q<nv>`` (rad, one per velocity coordinate), the preload
    ``f0_*`` (and ``m0_*`` on se3), the increment ``df_*`` (``dm_*``), the deflection ``dp_*``
    (``dw_*``)."""
    check_option("space", space, ("se3", "translation", "planar"))
    ax = _AXES[space]
    cols = [f"q{i + 1}" for i in range(nv)]
    groups = (("f0", "m0"), ("df", "dm"), ("dp", "dw"))
    for lin, ang in groups:
        cols += [f"{lin}_{a}" for a in ax]
        if space == "se3":
            cols += [f"{ang}_{a}" for a in ax]
    return cols


def read_table(path, required) -> dict[str, np.ndarray]:
    """Read a CSV with a header row; return the ``required`` columns as float arrays.

    Raises :class:`DataError` naming the file, the row (1 = first data row) and line, and the
    column, for: missing columns, rows with the wrong number of cells, empty or non-numeric
    cells, NaN or infinite values, and files with no data rows. Extra columns are ignored.
    """
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8-sig")
    except OSError as exc:
        raise DataError(f"cannot read {p}: {exc.strerror or exc}") from None
    except UnicodeDecodeError:
        raise DataError(f"{p}: not a UTF-8 text file") from None
    lines = [(i + 1, ln) for i, ln in enumerate(text.splitlines())
             if ln.strip() and not ln.lstrip().startswith("#")]
    if not lines:
        raise DataError(f"{p}: empty file (expected a header row with {', '.join(required)})")
    rows = list(csv.reader([ln for _, ln in lines]))
    header = [h.strip() for h in rows[0]]
    missing = [c for c in required if c not in header]
    if missing:
        raise DataError(f"{p}: missing column(s) {', '.join(missing)} (header line "
                        f"{lines[0][0]}; expected {', '.join(required)})")
    idx = {c: header.index(c) for c in required}
    data = rows[1:]
    if not data:
        raise DataError(f"{p}: no data rows after the header")
    out = np.empty((len(data), len(required)))
    for r, cells in enumerate(data):
        line = lines[r + 1][0]
        where = f"{p}: row {r + 1} (line {line})"
        if len(cells) != len(header):
            raise DataError(f"{where} has {len(cells)} cells, the header has {len(header)}")
        for k, c in enumerate(required):
            cell = cells[idx[c]].strip()
            try:
                v = float(cell)
            except ValueError:
                what = "empty cell" if cell == "" else f"not a number ({cell!r})"
                raise DataError(f"{where}, column {c}: {what}") from None
            if not math.isfinite(v):
                raise DataError(f"{where}, column {c}: {cell} is not a finite number")
            out[r, k] = v
    return {c: out[:, k] for k, c in enumerate(required)}


def read_cartesian_csv(path) -> tuple[np.ndarray, np.ndarray]:
    """Part A, SO(3): ``(dm, dw)`` (N, 3) each, from columns :data:`CARTESIAN_COLUMNS`."""
    t = read_table(path, CARTESIAN_COLUMNS)
    dm = np.column_stack([t[c] for c in CARTESIAN_COLUMNS[:3]])
    dw = np.column_stack([t[c] for c in CARTESIAN_COLUMNS[3:]])
    return dm, dw


def read_se3_csv(path) -> tuple[np.ndarray, np.ndarray]:
    """Part A, SE(3): ``(dF, dX)`` (N, 6) each, from columns :data:`SE3_COLUMNS`."""
    t = read_table(path, SE3_COLUMNS)
    return (np.column_stack([t[c] for c in SE3_COLUMNS[:6]]),
            np.column_stack([t[c] for c in SE3_COLUMNS[6:]]))


def infer_space(path) -> str:
    """The task space a part-B file describes: ``dm_x`` → se3, ``df_z`` → translation, else
    planar."""
    t = Path(path)
    try:
        with t.open(encoding="utf-8-sig") as fh:
            header = next((ln for ln in fh if ln.strip() and not ln.lstrip().startswith("#")), "")
    except OSError as exc:
        raise DataError(f"cannot read {t}: {exc.strerror or exc}") from None
    cols = {h.strip() for h in next(csv.reader([header]), [])}
    return "se3" if "dm_x" in cols else "translation" if "df_z" in cols else "planar"


def read_deflection_csv(path, robot: Robot, space: str | None = None,
                        frame: str = "body") -> DeflectionSamples:
    """Part B samples from a CSV with the columns of :func:`deflection_columns`.

    ``q*`` are joint angles per velocity coordinate (rad; converted with
    :meth:`Robot.configuration_from_angles`); forces in N, moments in N·m, displacements in m,
    rotations in rad, in ``frame`` on se3 and in world axes at the tip point (world_aligned)
    on translation / planar. ``space=None`` infers it with :func:`infer_space`.
    """
    space = infer_space(path) if space is None else check_option(
        "space", space, ("se3", "translation", "planar"))
    cols = deflection_columns(robot.nv, space)
    t = read_table(path, cols)
    m = SPACE_DIM[space]
    block = lambda k: np.column_stack([t[c] for c in cols[robot.nv + k * m:robot.nv + (k + 1) * m]])
    angles = np.column_stack([t[f"q{i + 1}"] for i in range(robot.nv)])
    Q = np.array([robot.configuration_from_angles(a) for a in angles])
    tf = task_frame(frame, space)
    return DeflectionSamples(Q, block(0), block(1), block(2), space, tf)


def write_deflection_csv(path, robot: Robot, samples: DeflectionSamples) -> None:
    """Write samples in the format :func:`read_deflection_csv` reads (angles per velocity
    coordinate)."""
    cols = deflection_columns(robot.nv, samples.space)
    angles = np.array([robot.angles_from_configuration(q) for q in samples.q])
    data = np.hstack([angles, samples.preload, samples.load, samples.deflection])
    with Path(path).open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(cols)
        w.writerows([[repr(float(v)) for v in row] for row in data])
