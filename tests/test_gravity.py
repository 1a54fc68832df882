"""Link weights in the core: ∂g/∂q (kinematics.gravity_stiffness), the CCT with weights
``K_C = J⁻ᵀ (K_θ − K_g + ∂g/∂q) J⁻¹`` single and batched, against finite differences of
Pinocchio's generalized gravity and of re-solved equilibria."""

from __future__ import annotations

import functools

import numpy as np
import pinocchio as pin
import pytest
from support import rel, robot, well_conditioned_configuration

import stiffness_pin as sp
from stiffness_pin.batch import cartesian_stiffness_batch
from stiffness_pin.errors import InvalidInputError
from stiffness_pin.kinematics import gravity_stiffness, gravity_stiffness_into


@pytest.mark.parametrize("name", ["ur5", "panda", "kinova"])
def test_gravity_stiffness_is_the_derivative_of_the_generalized_gravity(name):
    # central differences of pin.computeGeneralizedGravity along pin.integrate (continuous
    # joints of the kinova included); truncation O(h²) ~ 1e-12 relative, rounding ε/h ~ 1e-10
    r = robot(name)
    q = r.random_configuration(11)
    G = gravity_stiffness(r, q)
    h = 1e-6
    data = r.model.createData()
    fd = np.empty((r.nv, r.nv))
    for k in range(r.nv):
        e = np.zeros(r.nv)
        e[k] = h
        fd[:, k] = (pin.computeGeneralizedGravity(r.model, data, pin.integrate(r.model, q, e))
                    - pin.computeGeneralizedGravity(r.model, data,
                                                    pin.integrate(r.model, q, -e))) / (2 * h)
    assert np.abs(G - fd).max() < 1e-8 * np.abs(fd).max()
    assert np.abs(G - G.T).max() < 1e-12 * np.abs(G).max()  # the Hessian of the potential
    out = np.empty((3, r.nv, r.nv))
    Q = np.array([q, r.q0, r.random_configuration(12)])
    gravity_stiffness_into(r, Q, out)
    assert np.array_equal(out[0], G)


def test_cct_with_weights_is_the_joint_matrix_with_the_gravity_term():
    r = robot("ur5")
    q = well_conditioned_configuration(r, np.random.default_rng(1))
    F = np.array([10.0, -5.0, -20.0, 0.5, 1.0, -0.3])
    res = sp.cartesian_stiffness(r, q, r.nominal_stiffness, F, gravity=True)
    J = sp.jacobian(r, q)
    A = (np.diag(r.nominal_stiffness) - sp.geometric_stiffness(r, q, F)
         + gravity_stiffness(r, q))
    expected = np.linalg.solve(J.T, np.linalg.solve(J.T, A.T).T)
    assert rel(res.K, expected) < 1e-12
    assert rel(res.k_gravity, gravity_stiffness(r, q)) == 0.0
    assert rel(res.compliance, J @ np.linalg.solve(A, J.T)) < 1e-12


@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_cct_with_weights_is_the_tangent_of_the_weighted_equilibrium(name):
    # the compliance of cartesian_stiffness(gravity=True) against central differences of the
    # equilibrium K_θ (θ − θ_cmd) + g(θ) = Jᵀ F re-solved under F ± ε (Newton,
    # sp.static_equilibrium with rigid links), the tip displacement from the equilibrium;
    # K_θ = nominal / 20 so that the weights count (without ∂g/∂q the compliance is off by
    # 3.8e-5 (ur5) and 4.9e-3 (panda)); O(ε²): measured 5.8e-10 (ur5), 3.2e-9 (panda)
    r = robot(name)
    q_cmd = well_conditioned_configuration(r, np.random.default_rng(4))
    k = r.nominal_stiffness / 20
    F = np.array([0.0, 0.0, -50.0, 0.0, 0.0, 0.0])
    eq = sp.static_equilibrium(r, q_cmd, k, F, gravity=True,
                               frame="world_aligned", space="se3")
    res = sp.cartesian_stiffness(r, eq.q, k, F, gravity=True,
                                 frame="world_aligned")
    fd = np.empty((6, 6))
    for j in range(6):
        d = np.zeros(6)
        d[j] = 0.5 if j < 3 else 0.05
        xs = [sp.equilibrium.tip_displacement(
            r, eq.q, sp.static_equilibrium(r, q_cmd, k, F + s * d,
                                           gravity=True, frame="world_aligned").q,
            frame="world_aligned") for s in (1, -1)]
        fd[:, j] = (xs[0] - xs[1]) / (2 * d[j])
    assert rel(res.compliance, fd) < 2e-8
    # the weights matter here: without them the compliance is off by much more than that
    plain = sp.cartesian_stiffness(r, eq.q, k, F, frame="world_aligned")
    assert rel(plain.compliance, fd) > 1e-5


def test_a_hanging_link_is_stiffened_and_an_inverted_one_softened():
    # UR5 shoulder_lift: ∂g/∂q of the joint is positive when the arm hangs below its axis
    # and negative when it stands above it (the sign of (147) on rigid links)
    r = robot("ur5")
    up = r.configuration_from_theta([0, -np.pi / 2, 0, -np.pi / 2, 0, 0])   # arm vertical, up
    down = r.configuration_from_theta([0, np.pi / 2, 0, -np.pi / 2, 0, 0])  # arm hanging down
    assert gravity_stiffness(r, up)[1, 1] < 0 < gravity_stiffness(r, down)[1, 1]


@pytest.mark.parametrize("name", ["ur5", "panda"])
@pytest.mark.parametrize("mapping", ["cct", "ect"])
def test_batched_gravity_equals_the_single_configuration_path(name, mapping):
    r = robot(name)
    rng = np.random.default_rng(2)
    Q = np.array([r.random_configuration(rng) for _ in range(40)])
    F = np.array([10.0, -5.0, -20.0, 0.5, 1.0, -0.3])
    c = np.full(6, 1e-3) if mapping == "ect" else None
    b = cartesian_stiffness_batch(r, Q, r.nominal_stiffness, F, gravity=True, mapping=mapping,
                                  c=c, singular="mask")
    checked = 0
    for i in np.flatnonzero(~b.singular):
        s = sp.cartesian_stiffness(r, Q[i], r.nominal_stiffness, F, gravity=True,
                                   mapping=mapping, c=c)
        tol_K, tol_C = _round_off_bounds(s, mapping)
        assert rel(b.K[i], s.K) <= tol_K
        assert rel(b.compliance[i], s.compliance) <= tol_C
        checked += 1
    assert checked >= 35
    unloaded = cartesian_stiffness_batch(r, Q[:5], r.nominal_stiffness, gravity=True)
    for i in range(5):
        s = sp.cartesian_stiffness(r, Q[i], r.nominal_stiffness, gravity=True)
        assert rel(unloaded.K[i], s.K) <= _round_off_bounds(s, "cct")[0]


def _round_off_bounds(s, mapping: str) -> tuple[float, float]:
    """Bounds on ``rel`` (max-abs, relative) between two round-off-level evaluations of one row's
    ``K`` and compliance, computed from the row's matrices.

    The batch and the single path compute the same row from the same ``J`` (bit-identical, see
    test_batch) and a joint matrix ``A = K_θ − K_g + ∂g/∂q`` that differs by the summation order
    of ``K_g`` and the solver (LAPACK on one matrix, the numba kernel or numpy's stacked solve on
    the batch). Each is backward stable: its result is exact for data perturbed by at most
    ``u = n ε`` relative (n joints; ``A``'s LU, ``K_g``'s sums, the final solves). Hence, in
    2-norms, with ``κ`` the 2-norm condition numbers of the row:

    - compliance ``C = J A⁻¹ Jᵀ`` (CCT): ``X = A⁻¹ Jᵀ`` is off by ``u κ(A) ‖X‖``, and
      ``C = J X`` by ``u (1 + κ(A)) ‖J‖ ‖X‖``, i.e. ``ρ_C = u (1 + κ(A)) β`` relative with
      ``β = ‖J‖ ‖A⁻¹ Jᵀ‖ / ‖C‖``;
    - ``K = C⁻¹`` (also for square ``J``, where ``J⁻ᵀ A J⁻¹`` is the same matrix): a relative
      perturbation ``ρ`` of ``C`` moves ``K`` by ``κ(K) ρ`` to first order, plus the inversion's
      own ``u κ(K)``: ``ρ_K = κ(K) (ρ_C + u)``;
    - ECT's compliance is ``K⁻¹`` of the ECT ``K`` (no joint-space form): ``ρ_C = κ(K) (ρ_K + u)``.

    Two independent evaluations double each bound, and the max-abs ``rel`` of an m×m matrix is at
    most ``m`` times the 2-norm ratio. (The panda's worst row, κ(K) ≈ 8e4 and κ(A) ≈ 3, measured
    5.9e-13 against a bound of ~1e-8; the old fixed 1e-12 failed at 1.0157e-12 on one machine.)
    """
    eps = np.finfo(float).eps
    m, n = s.J.shape
    u = n * eps
    norm = functools.partial(np.linalg.norm, ord=2)
    A = s.k_theta - s.k_g + s.k_gravity
    X = np.linalg.solve(A, s.J.T)
    C = s.J @ X
    beta = norm(s.J) * norm(X) / norm(C)
    kappa_A, kappa_K = np.linalg.cond(A), np.linalg.cond(s.K)
    rho_C = u * (1 + kappa_A) * beta
    rho_K = kappa_K * (rho_C + u)
    if mapping == "ect":
        rho_C = kappa_K * (rho_K + u)
    return 2 * m * rho_K, 2 * m * rho_C


def test_gravity_needs_a_load_mapping_and_a_boolean():
    r = robot("ur5")
    with pytest.raises(InvalidInputError, match="gravity=True needs a mapping with load terms"):
        sp.cartesian_stiffness(r, r.q0, r.nominal_stiffness, mapping="ct", gravity=True)
    with pytest.raises(InvalidInputError, match="gravity=True needs a mapping with load terms"):
        cartesian_stiffness_batch(r, r.q0[None], r.nominal_stiffness, mapping="symmetric",
                                  S=np.eye(6), gravity=True)
    with pytest.raises(InvalidInputError, match="gravity must be True or False"):
        sp.cartesian_stiffness(r, r.q0, r.nominal_stiffness, gravity="on")
