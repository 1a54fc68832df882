"""Cartesian stiffness identification with the SE(3) structure ([G] Sec. VII-C).

Under CCT the skew part of the Cartesian stiffness is fixed by the load [G] (44)/(45), so only its
symmetric part is unknown::

    K_C = K_pd + K_skew,   K_skew = ½ [m0]  on SO(3)  [G] (87),  skew_identity(F0) on SE(3)

Given load increments ``Δm_i`` and the displacements ``Δω_i`` they produce (body frame),
``A = ΔM − K_skew ΔΩ`` [G] (90), ``B = ΔΩ`` (91), and ``K_pd`` solves (92)::

    min_{K_pd ≻ 0}  ‖A − K_pd B‖_F²

The problem is convex. Its symmetric stationary point solves the Lyapunov equation
``(B Bᵀ) K + K (B Bᵀ) = A Bᵀ + B Aᵀ`` (the closed-form start); a Cholesky-parametrised
least-squares refinement ``K_pd = L Lᵀ``, ``L_ii = exp(θ_i)`` (:mod:`.spd`) then keeps the result
symmetric positive definite by construction, also when noise makes the symmetric start
indefinite. The unconstrained estimate ``ΔM ΔΩ⁺`` is reported beside it: its skew part is not
``½ [m0]``.

Pose prediction [G] (94): ``R_est = R0 exp([K_C⁻¹ Δm])`` (body frame) and
``E_θ = ‖log(R_real⁻¹ R_est)‖``; on SE(3) ``M_est = M0 exp(K_C⁻¹ ΔF)``.

Order and units: ``[f; m]`` / ``[v; ω]`` (linear first, as in Pinocchio); SI (N, N·m, m, rad).
The paper's Table IV / V data and the noise study live in :mod:`stiffness_pin.studies.tables`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
import pinocchio as pin
from scipy.linalg import solve_continuous_lyapunov
from scipy.optimize import least_squares

from ..errors import DataError, InvalidInputError
from ..options import MAX_CONDITION
from ..properties import skew_identity
from ..quantities import is_positive_definite, skew_part, symmetric_part
from ..screening import solve_screened
from ..validation import (
    as_float_array,
    as_square_matrix,
    as_vector,
    check_finite,
    check_max_condition,
    check_option,
)
from .spd import (
    EIGENVALUE_FLOOR,
    chol_dK,
    chol_matrix,
    chol_params,
    nearest_positive_definite,
    sym_basis,
    symmetric_from_entries,
)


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
        return float(np.linalg.norm(skew_part(Ku) - self.K_skew))

    @property
    def unconstrained_symmetric_eigenvalues(self) -> np.ndarray:
        Ku = self.K_unconstrained
        return np.linalg.eigvalsh(symmetric_part(Ku))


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



def _lyapunov_start(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """The symmetric stationary point of (92): ``(B Bᵀ) K + K (B Bᵀ) = A Bᵀ + B Aᵀ``."""
    return symmetric_part(solve_continuous_lyapunov(B @ B.T, A @ B.T + B @ A.T))


def _refine_spd(A: np.ndarray, B: np.ndarray, K_start: np.ndarray) -> tuple[np.ndarray, bool]:
    """(92) in Cholesky form ``K_pd = L Lᵀ`` from ``K_start`` (projected to SPD if needed)."""
    d = A.shape[0]
    start_pd = is_positive_definite(K_start)
    theta0 = chol_params(K_start if start_pd else nearest_positive_definite(K_start))

    def residual(theta):
        return (A - chol_matrix(theta, d) @ B).ravel()

    def jac(theta):
        return -(chol_dK(theta, d) @ B).reshape(theta.size, -1).T

    with np.errstate(over="ignore", invalid="ignore"):   # rejected trial steps may overflow
        sol = least_squares(residual, theta0, jac=jac, method="trf", xtol=1e-15, ftol=1e-15,
                            gtol=1e-15, max_nfev=500)
    K_pd = chol_matrix(sol.x, d)
    K_pd = symmetric_part(K_pd)              # exactly symmetric, so skew(K) is K_skew alone
    if np.linalg.eigvalsh(K_pd)[0] < EIGENVALUE_FLOOR * np.linalg.eigvalsh(K_pd)[-1]:
        # the infimum of (92) over the open SPD cone lies on its boundary (a singular K_pd):
        # L_ii → 0 and L Lᵀ loses definiteness to round-off; keep it SPD at a relative floor
        K_pd = nearest_positive_definite(K_pd, floor=EIGENVALUE_FLOOR)
    return K_pd, bool(sol.success)


def _standard_errors(R: np.ndarray, B: np.ndarray) -> np.ndarray:
    """Standard errors of the entries of ``K_pd`` from the linear symmetric model
    ``vec(A) = X s`` with residuals ``R``."""
    d = B.shape[0]
    E = sym_basis(d)
    X = (E @ B).reshape(E.shape[0], -1).T
    dof = X.shape[0] - X.shape[1]
    s2 = float(np.sum(R ** 2)) / dof if dof > 0 else float("nan")
    cov = s2 * np.linalg.inv(X.T @ X)
    return symmetric_from_entries(np.sqrt(np.maximum(np.diag(cov), 0.0)), d)


def fit_spd_with_skew(loads, displacements, K_skew) -> CartesianIdentification:
    """Solve (92) for ``K_pd ≻ 0`` with a known skew part: the array core of the Cartesian fits.

    ``loads`` (N, d) are the ``Δm_i`` (or ``ΔF_i``), ``displacements`` (N, d) the ``Δω_i`` (or
    twists), ``K_skew`` (d, d) the skew part fixed by the initial load. When the infimum of
    (92) lies on the boundary of the SPD cone (a singular ``K_pd``, possible with few or noisy
    samples), the result is held at eigenvalues ≥ :data:`EIGENVALUE_FLOOR` · λ_max.
    """
    dW = np.asarray(loads, dtype=float)
    dX = np.asarray(displacements, dtype=float)
    Ks = np.asarray(K_skew, dtype=float)
    M, B = dW.T, dX.T                        # (d, N) columns as in (88)
    _check_excitation(B, dW.shape[1], "displacement samples")
    A = M - Ks @ B                           # (90)
    K_start = _lyapunov_start(A, B)
    K_pd, success = _refine_spd(A, B, K_start)
    R = A - K_pd @ B
    K_un = np.linalg.lstsq(B.T, M.T, rcond=None)[0].T   # unconstrained ΔM = K ΔΩ, K = ΔM ΔΩ⁺
    return CartesianIdentification(
        K=K_pd + Ks, K_pd=K_pd, K_skew=Ks, K_start=K_start, K_unconstrained=K_un,
        std_err=_standard_errors(R, B), residuals=R.T.copy(),
        residual_rms=float(np.sqrt(np.mean(R ** 2))),
        residual_rms_unconstrained=float(np.sqrt(np.mean((M - K_un @ B) ** 2))),
        n_samples=B.shape[1], success=success,
        start_positive_definite=is_positive_definite(K_start))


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


def identify_se3_stiffness(dF, dX, wrench0, *, frame: Literal["body", "spatial"] = "body"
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


def predict_orientation(R0, K, dm, *, max_condition: float = MAX_CONDITION) -> np.ndarray:
    """``R_est = R0 exp([K⁻¹ Δm])`` (body frame), the prediction of (94); ``dm`` (3,) or (N, 3).

    Returns (3, 3) or (N, 3, 3). ``R0`` is first projected to the nearest rotation, since
    printed matrices such as Table IV's are rounded (‖R0ᵀR0 − I‖ ≈ 1e-4 there). ``K`` is
    screened against ``max_condition`` (:class:`~stiffness_pin.SingularConfigurationError`).
    """
    R0m = project_rotation(_rotation("R0", R0))
    Km = as_square_matrix("K", K, 3)
    D = check_finite("dm", as_float_array("dm", dm))
    single = D.ndim == 1
    D = np.atleast_2d(D)
    if D.shape[1] != 3:
        raise InvalidInputError(f"dm must have 3 components per sample; got shape {D.shape}")
    dw = solve_screened(Km, D.T, "the Cartesian stiffness K",
                        check_max_condition(max_condition)).T
    out = np.array([R0m @ pin.exp3(w) for w in dw])
    return out[0] if single else out


def orientation_error(R_real, R_est) -> float:
    """``E_θ = ‖log(R_real⁻¹ R_est)‖`` (94), in rad."""
    Rr = _rotation("R_real", R_real)
    Re = _rotation("R_est", R_est)
    return float(np.linalg.norm(pin.log3(project_rotation(Rr.T @ Re))))


def predict_pose(M0, K, dF, *, max_condition: float = MAX_CONDITION) -> pin.SE3:
    """``M_est = M0 exp(K⁻¹ ΔF)`` with the body twist ``[v; ω]`` (SE(3) version of (94)); ``K``
    screened against ``max_condition``."""
    M0s = M0 if isinstance(M0, pin.SE3) else pin.SE3(as_square_matrix("M0", M0, 4))
    Km = as_square_matrix("K", K, 6)
    dx = solve_screened(Km, as_vector("dF", dF, 6), "the Cartesian stiffness K",
                        check_max_condition(max_condition))
    return M0s * pin.exp6(dx)


def pose_error(M_real: pin.SE3, M_est: pin.SE3) -> tuple[float, float]:
    """``(E_p, E_θ)``: norms of the linear and angular parts of ``log(M_real⁻¹ M_est)``."""
    v = pin.log6(M_real.inverse() * M_est).vector
    return float(np.linalg.norm(v[:3])), float(np.linalg.norm(v[3:]))


# -- synthetic data around a posture (the experiment the paper describes) ----------------------

def simulate_rotational_samples(K, R0, dm, *, sigma_torque: float = 0.0,
                                sigma_rotation: float = 0.0,
                                rng: np.random.Generator | int | None = None):
    """Measurements of the linear model (88) with noise: returns ``(dm_meas, dw_meas, R_meas)``.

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
