"""Joint stiffness from tip deflections under load (the least-squares approach [P] cites as its
ref. [2]).

Sample ``i`` is a posture ``q_i`` under a preload ``F0_i`` (the loaded equilibrium), a load
increment ``ΔF_i`` and the measured tip deflection ``Δx_i`` it produces, all in the frame of the
task Jacobian ``J_i``. With ``τ_i = J_iᵀ ΔF_i`` the models are the compliance forms of the core
mappings (:func:`stiffness_pin.congruence.compliance_from`)::

    CT  : Δx_i = J_i K_θ⁻¹ τ_i                     (linear in the compliances K_θ⁻¹)
    CCT : Δx_i = J_i (K_θ − K_g(q_i, F0_i))⁻¹ τ_i   [G] (32), nonlinear in K_θ

CT is solved as linear least squares in the joint compliances; CCT with
``scipy.optimize.least_squares`` (``"lm"`` or ``"trf"``), started from the CT estimate. Standard
errors come from the Jacobian ``G`` of the residual at the solution,
``cov = s² (GᵀG)⁻¹``, ``s² = ‖r‖² / (N m − p)``.

The synthetic experiments (:func:`simulate_deflections`) solve the exact elastostatics with
:func:`stiffness_pin.static_equilibrium` (the one equilibrium solver), the load keeping its
components in the frame of ``J`` (``wrench_frame = frame``); CCT is its tangent. Order and units:
``[f; m]`` / ``[v; ω]`` (linear first, as in Pinocchio); SI.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal, NamedTuple

import numpy as np
import pinocchio as pin
from scipy.optimize import least_squares

from ..congruence import compliance_from, geometric_stiffness_from, joint_matrix
from ..equilibrium import static_equilibrium, tip_displacement
from ..errors import ConvergenceError, DataError, InvalidInputError, SingularConfigurationError
from ..kinematics import SPACE_DIM, SPACE_ROWS, SPACES, compute_kinematics, task_frame
from ..options import IDENTIFIED_MAPPINGS, MAX_CONDITION, Frame, Space
from ..quantities import is_positive_definite, symmetric_part
from ..robot import Robot
from ..screening import solve_screened
from ..validation import (
    as_float_array,
    as_stiffness_matrix,
    check_finite,
    check_max_condition,
    check_option,
)
from .spd import (
    chol_dK,
    chol_matrix,
    chol_params,
    diag_basis,
    nearest_positive_definite,
    sym_basis,
    sym_index,
    symmetric_from_entries,
)

#: the mappings a deflection model can use (a subset of options.MAPPINGS)
DeflectionMapping = Literal["ct", "cct"]
DEFLECTION_MAPPINGS = IDENTIFIED_MAPPINGS
Structure = Literal["diagonal", "full"]
Method = Literal["lm", "trf"]

#: what the screened solves name when ``K_θ − K_g`` (or ``K_θ``) cannot be inverted
WHAT_MODEL = "the joint matrix of the deflection model (K_θ − K_g, or K_θ for CT)"


@dataclass(frozen=True)
class DeflectionSamples:
    """Samples for :func:`identify_joint_stiffness`, one per row, in the frame of ``J``.

    ``q`` (N, nq) configurations (the loaded equilibria), ``preload`` (N, m) the wrench ``F0``
    already acting there, ``load`` (N, m) the increment ``ΔF``, ``deflection`` (N, m) the
    measured tip displacement ``Δx`` it produces. ``space``/``frame`` as in
    :func:`stiffness_pin.cartesian_stiffness`; translation and planar rows are world_aligned
    whatever ``frame`` says (``frame`` is normalised so).
    """

    q: np.ndarray
    preload: np.ndarray
    load: np.ndarray
    deflection: np.ndarray
    space: str
    frame: str = "body"

    def __post_init__(self):
        object.__setattr__(self, "frame", task_frame(self.frame, self.space))

    @property
    def n_samples(self) -> int:
        return self.q.shape[0]


@dataclass(frozen=True)
class JointIdentification:
    """The outcome of :func:`identify_joint_stiffness`.

    ``K`` is the identified ``K_θ`` (nv, nv); ``k_theta`` its diagonal (``structure="diagonal"``)
    or ``K`` itself (``"full"``), with ``std_err`` of the same shape; ``residuals`` (N, m) are
    ``Δx_measured − Δx_model`` (m, or rad for rotation rows); ``mapping`` ``"ct"`` or ``"cct"``.
    """

    K: np.ndarray
    k_theta: np.ndarray
    std_err: np.ndarray
    covariance: np.ndarray
    residuals: np.ndarray
    residual_rms: float
    mapping: str
    structure: str
    method: str
    space: str
    frame: str
    n_samples: int
    success: bool
    nfev: int
    message: str = ""
    joint_names: list[str] = field(default_factory=list)


def check_samples(robot: Robot, samples: DeflectionSamples) -> DeflectionSamples:
    """``samples`` with finite float arrays of the shapes ``robot`` and ``space`` require."""
    m = SPACE_DIM[samples.space]
    Q = check_finite("q", as_float_array("q", samples.q))
    if Q.ndim != 2 or Q.shape[1] != robot.nq:
        raise InvalidInputError(f"q must be an (N, nq={robot.nq}) array; got shape {Q.shape}")
    n = Q.shape[0]
    arrs = {}
    for name in ("preload", "load", "deflection"):
        a = check_finite(name, as_float_array(name, getattr(samples, name)))
        if a.shape != (n, m):
            raise InvalidInputError(f"{name} must be an (N={n}, {m}) array for space "
                                    f"{samples.space!r}; got shape {a.shape}")
        arrs[name] = a
    return DeflectionSamples(Q, arrs["preload"], arrs["load"], arrs["deflection"],
                             samples.space, samples.frame)


def sample_kinematics(robot: Robot, samples: DeflectionSamples) -> tuple[np.ndarray, np.ndarray]:
    """Per-sample task Jacobians ``J_i`` (N, m, n) and ``K_g(q_i, F0_i)`` (N, n, n) of [G] (32)."""
    rows = SPACE_ROWS[samples.space]
    Js, dJs = [], []
    for q in samples.q:
        J6, dJ6 = compute_kinematics(robot, robot.check_configuration(q), samples.frame,
                                     hessian=True)
        Js.append(J6[rows])
        dJs.append(dJ6[rows])
    return np.array(Js), geometric_stiffness_from(np.array(dJs), samples.preload)


def model_matrices(Kgs: np.ndarray, K: np.ndarray, *,
                   mapping: DeflectionMapping = "cct") -> np.ndarray:
    """The joint matrices ``A_i`` of the model (N, n, n): ``K − K_g,i`` (CCT) or ``K`` (CT)."""
    return np.broadcast_to(joint_matrix(mapping, K, Kgs), Kgs.shape)


def predicted_deflections(Js: np.ndarray, Kgs: np.ndarray, loads: np.ndarray, K: np.ndarray, *,
                          mapping: DeflectionMapping = "cct",
                          max_condition: float = MAX_CONDITION) -> np.ndarray:
    """``Δx_i = J_i (K − K_g,i)⁻¹ J_iᵀ ΔF_i`` (CCT) or ``J_i K⁻¹ J_iᵀ ΔF_i`` (CT); (N, m).

    The compliance ``C_i = J_i A_i⁻¹ J_iᵀ`` of the core (screened against ``max_condition``;
    the error names the sample's row) applied to ``ΔF_i``.
    """
    C, _ = compliance_from(Js, model_matrices(Kgs, K, mapping=mapping),
                           max_condition=check_max_condition(max_condition),
                           hint="in the deflection model of the identification (rows are samples)")
    return np.einsum("imk,ik->im", C, loads)


def deflection_jacobian(Js: np.ndarray, Kgs: np.ndarray, loads: np.ndarray, K: np.ndarray,
                        dK: np.ndarray, *, mapping: DeflectionMapping = "cct",
                        max_condition: float = MAX_CONDITION) -> np.ndarray:
    """``∂Δx/∂θ_p = −J_i A_i⁻¹ (∂K/∂θ_p) A_i⁻¹ τ_i``: (N m, p), with ``dK`` (p, n, n)."""
    max_condition = check_max_condition(max_condition)
    A = model_matrices(Kgs, K, mapping=mapping)
    tau = np.einsum("imn,im->in", Js, loads)
    u = solve_screened(A, tau, WHAT_MODEL, max_condition)                       # A⁻¹ τ (N, n)
    Bt = solve_screened(np.swapaxes(A, -1, -2), np.swapaxes(Js, -1, -2), WHAT_MODEL,
                        max_condition)                                          # A⁻ᵀ Jᵀ
    G = -np.einsum("inm,pnk,ik->imp", Bt, dK, u)
    return G.reshape(-1, dK.shape[0])


# -- the fits ----------------------------------------------------------------------------------

class _Fit(NamedTuple):
    K: np.ndarray
    nfev: int = 0
    success: bool = True
    message: str = ""


def _param_names(robot: Robot, structure: str) -> list[str]:
    names = robot.joint_names if len(robot.joint_names) == robot.nv else \
        [f"q{i + 1}" for i in range(robot.nv)]
    if structure == "diagonal":
        return list(names)
    iu, ju = sym_index(robot.nv)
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


def _as_k(k0, n: int, structure: str) -> np.ndarray:
    K = as_stiffness_matrix("k0", k0, n)
    if not is_positive_definite(K):
        raise InvalidInputError("k0 must be symmetric positive definite")
    return np.diag(np.diag(K)) if structure == "diagonal" else symmetric_part(K)


def _refine_ct_compliance(X, dx, C) -> _Fit:
    """A full CT compliance refined in Cholesky form ``C = L Lᵀ`` (SPD by construction), on the
    CT design ``X`` (:func:`_ct_design` in the symmetric basis: ``Δx = X c``, ``c`` the
    upper-triangle entries of ``C``)."""
    n = C.shape[0]
    iu, ju = sym_index(n)
    dxr = dx.ravel()

    def residual(theta):
        return dxr - X @ chol_matrix(theta, n)[iu, ju]

    def jac(theta):
        return -X @ chol_dK(theta, n)[:, iu, ju].T

    with np.errstate(over="ignore", invalid="ignore"):   # rejected trial steps may overflow
        sol = least_squares(residual, chol_params(nearest_positive_definite(C, floor=1e-6)),
                            jac=jac, method="trf", x_scale="jac")
    return _Fit(_inverse_symmetric(chol_matrix(sol.x, n)), int(sol.nfev), bool(sol.success),
                "the linear CT compliance was indefinite; refined in Cholesky form")


def _inverse_symmetric(C: np.ndarray) -> np.ndarray:
    return symmetric_part(np.linalg.inv(C))


def _ct_estimate(Js, loads, dx, basis, names, structure, mapping, k0) -> _Fit:
    """The CT estimate: linear least squares in the compliances (the CCT start); a diagonal
    compliance that is not positive is a :class:`ConvergenceError` (the estimate has no
    physical solution) unless the CCT fit starts from ``k0``."""
    X = _ct_design(Js, loads, basis)
    _check_design(X, names, Js.shape[0], Js.shape[1])
    c = np.linalg.lstsq(X, dx.ravel(), rcond=None)[0]
    if structure == "full":
        C = np.einsum("p,pij->ij", c, basis)
        if not is_positive_definite(C):
            return _refine_ct_compliance(X, dx, C)
        return _Fit(_inverse_symmetric(C))
    if np.any(c <= 0) and not (mapping == "cct" and k0 is not None):
        bad = [names[i] for i in np.flatnonzero(c <= 0)]
        hint = "; pass k0 to start the CCT fit elsewhere" if mapping == "cct" else ""
        raise ConvergenceError(f"the CT estimate of the compliance of {', '.join(bad)} is "
                               f"not positive: the data do not determine it{hint}")
    return _Fit(np.diag(1.0 / np.where(c > 0, c, 1.0)))


def _cct_parametrisation(K0: np.ndarray, structure: str):
    """``(to_K, dK_of, theta0, positive)`` of the CCT fit: diagonal ``k = θ k0`` (θ near 1
    for conditioning, ``positive``: trf may bound θ > 0), full ``K = s L Lᵀ`` (SPD by
    construction)."""
    n = K0.shape[0]
    if structure == "diagonal":
        scale = np.diag(K0).copy()
        basis = diag_basis(n)
        return (lambda theta: np.diag(theta * scale), lambda theta: basis * scale[:, None, None],
                np.ones(n), True)
    scale_k = float(np.abs(np.diag(K0)).max())
    return (lambda theta: scale_k * chol_matrix(theta, n),
            lambda theta: scale_k * chol_dK(theta, n), chol_params(K0 / scale_k), False)


def _fit_cct(Js, Kgs, loads, dx, K0, structure, method) -> _Fit:
    """CCT [G] (32) least squares from ``K0``. Inside the optimiser only an exactly singular
    ``K_θ − K_g`` stops the fit (``max_condition=inf``); the solution is screened afterwards."""
    dxr = dx.ravel()
    to_K, dK_of, theta0, positive = _cct_parametrisation(K0, structure)
    n = theta0.size

    def residual(theta):
        return dxr - predicted_deflections(Js, Kgs, loads, to_K(theta),
                                           max_condition=np.inf).ravel()

    def jac(theta):
        return -deflection_jacobian(Js, Kgs, loads, to_K(theta), dK_of(theta),
                                    max_condition=np.inf)

    bounds = (np.full(n, 1e-9), np.full(n, np.inf)) if positive and method == "trf" else \
        (-np.inf, np.inf)
    if method == "lm" and dxr.size < n:
        raise DataError(f"fewer equations ({dxr.size}) than unknowns ({n}) for 'lm'")
    try:
        sol = least_squares(residual, theta0, jac=jac, method=method, bounds=bounds, xtol=1e-14,
                            ftol=1e-14, gtol=1e-14, max_nfev=200 * (n + 1))
    except SingularConfigurationError as exc:
        raise SingularConfigurationError(f"CCT fit failed: {exc}", exc.condition_number,
                                         exc.limit) from None
    return _Fit(to_K(sol.x), int(sol.nfev), bool(sol.success), str(sol.message))


def _identification(robot, s, Js, Kgs, fit: _Fit, basis, *, mapping, structure, method,
                    max_condition) -> JointIdentification:
    """Residuals and standard errors at the solution, in the reported entries of ``K``."""
    K, n = fit.K, robot.nv
    pred = predicted_deflections(Js, Kgs, s.load, K, mapping=mapping,
                                 max_condition=max_condition)
    r = (s.deflection - pred).ravel()
    cov = _covariance(deflection_jacobian(Js, Kgs, s.load, K, basis, mapping=mapping,
                                          max_condition=max_condition), r)
    se_vec = np.sqrt(np.maximum(np.diag(cov), 0.0))
    if structure == "diagonal":
        k_theta, se = np.diag(K).copy(), se_vec
    else:
        k_theta, se = K.copy(), symmetric_from_entries(se_vec, n)
    return JointIdentification(
        K=K, k_theta=k_theta, std_err=se, covariance=cov, residuals=s.deflection - pred,
        residual_rms=float(np.sqrt(np.mean(r ** 2))), mapping=mapping, structure=structure,
        method=method if mapping == "cct" else "linear", space=s.space, frame=s.frame,
        n_samples=s.n_samples, success=fit.success, nfev=fit.nfev, message=fit.message,
        joint_names=list(robot.joint_names))


def identify_joint_stiffness(robot: Robot, samples: DeflectionSamples, *,
                             mapping: DeflectionMapping = "cct",
                             structure: Structure = "diagonal", method: Method = "lm",
                             k0=None, max_condition: float = MAX_CONDITION
                             ) -> JointIdentification:
    """Estimate ``K_θ`` from tip deflections under load (diagonal by default, or full SPD).

        ``mapping`` ``"cct"`` (default) or ``"ct"``. CT: linear least squares in the compliances ``c
    = diag(K_θ⁻¹)`` (or the symmetric
    ``C = K_θ⁻¹``), ``Δx_i = J_i C J_iᵀ ΔF_i``; a full ``C`` that comes out indefinite is
    refined in Cholesky form so the result is SPD. CCT [G] (32): nonlinear least squares
    ``min Σ ‖Δx_i − J_i (K_θ − K_g,i)⁻¹ J_iᵀ ΔF_i‖²`` with ``scipy.optimize.least_squares``
    (``method`` ``"lm"`` or ``"trf"``; trf keeps diagonal entries positive), started from
    ``k0`` or the CT estimate; full ``K_θ`` is parametrised as ``L Lᵀ`` (SPD by construction).
    Standard errors: ``cov = s² (GᵀG)⁻¹`` with ``G`` the Jacobian of the residual with
    respect to the reported entries at the solution. The model's joint matrices at the solution
    are screened against ``max_condition`` (:class:`SingularConfigurationError`).

    Raises
    ------
    DataError
        Too few samples, or an excitation that does not determine every unknown.
    ConvergenceError
        The CT estimate of a diagonal compliance is not positive (no ``k0`` to start CCT).
    SingularConfigurationError
        A joint matrix of the model at the solution fails ``max_condition``.
    """
    check_option("mapping", mapping, DEFLECTION_MAPPINGS)
    check_option("structure", structure, ("diagonal", "full"))
    check_option("method", method, ("lm", "trf"))
    max_condition = check_max_condition(max_condition)
    s = check_samples(robot, samples)
    Js, Kgs = sample_kinematics(robot, s)
    basis = diag_basis(robot.nv) if structure == "diagonal" else sym_basis(robot.nv)
    fit = _ct_estimate(Js, s.load, s.deflection, basis, _param_names(robot, structure),
                       structure, mapping, k0)
    if mapping == "cct":
        K0 = fit.K if k0 is None else _as_k(k0, robot.nv, structure)  # a user start wins
        fit = _fit_cct(Js, Kgs, s.load, s.deflection, K0, structure, method)
    return _identification(robot, s, Js, Kgs, fit, basis, mapping=mapping, structure=structure,
                           method=method, max_condition=max_condition)


# -- synthetic deflection experiments: the exact elastostatics ---------------------------------

def _stiffness(k_theta, n: int) -> np.ndarray:
    return as_stiffness_matrix("k_theta", k_theta, n)


def _exact_deflection(robot, q, f0, df, K, space, frame, max_condition) -> np.ndarray:
    J6 = compute_kinematics(robot, q, frame, hessian=False)[0]
    J = J6[SPACE_ROWS[space]]
    # the reference posture with K (q ⊖ q_ref) = J(q)ᵀ F0, so that q is the F0 equilibrium
    q_ref = pin.integrate(robot.model, q, -solve_screened(K, J.T @ f0, "K_θ", max_condition))
    opts = dict(wrench_frame=frame, frame=frame, space=space, q_start=q,
                max_condition=max_condition)
    static_equilibrium(robot, q_ref, K, f0, **opts)          # stable under F0?
    q1 = static_equilibrium(robot, q_ref, K, f0 + df, **opts).q
    return tip_displacement(robot, q, q1, space=space, frame=frame)


def simulate_deflections(robot: Robot, q, k_theta, preload, load, *, frame: Frame = "body",
                         space: Space | None = None, exact: bool = True, noise: float = 0.0,
                         rng: np.random.Generator | int | None = None,
                         max_condition: float = MAX_CONDITION) -> DeflectionSamples:
    """Synthetic samples: at each loaded posture ``q_i`` (under ``preload_i``) add ``load_i``.

    ``q`` (N, nq) the loaded postures, ``k_theta`` the true joint stiffness, ``preload`` and
    ``load`` (N, m) the wrenches ``F0_i`` and ``ΔF_i`` in ``frame`` (world axes off se3).

    ``exact=True``: the true finite response of the elastic arm, the tip displacement from
    ``q_i`` to the equilibrium under ``F0 + ΔF`` (:func:`stiffness_pin.static_equilibrium`
    with ``wrench_frame = frame``: the load keeps its components in the frame of ``J``; the
    reference posture chosen so that ``q_i`` is the equilibrium under ``F0``). Its first order
    in ``ΔF`` is the CCT model; the rest is ``O(|ΔF|²)``. ``exact=False``: the CCT linear model
        [G] (32) itself. Gaussian noise of standard deviation ``noise`` (m, rad) is added to every
    deflection component. ``space`` defaults to
    the robot's ``default_space``.
    """
    space = check_option("space", robot.default_space if space is None else space, SPACES)
    max_condition = check_max_condition(max_condition)
    rng = np.random.default_rng(rng)
    K = _stiffness(k_theta, robot.nv)
    s = check_samples(robot, DeflectionSamples(
        np.atleast_2d(np.asarray(q, dtype=float)), np.atleast_2d(np.asarray(preload, float)),
        np.atleast_2d(np.asarray(load, dtype=float)),
        np.zeros_like(np.atleast_2d(np.asarray(load, dtype=float))), space, frame))
    if exact:
        dx = np.array([_exact_deflection(robot, qi, f0, df, K, space, s.frame, max_condition)
                       for qi, f0, df in zip(s.q, s.preload, s.load, strict=True)])
    else:
        Js, Kgs = sample_kinematics(robot, s)
        dx = predicted_deflections(Js, Kgs, s.load, K, max_condition=max_condition)
    dx = dx + noise * rng.standard_normal(dx.shape)
    return DeflectionSamples(s.q, s.preload, s.load, dx, space, s.frame)
