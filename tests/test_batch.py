"""The batched engine equals the single-configuration API row by row (issue 8).

Tolerance: 1e-12 relative to the largest entry of each matrix. Both paths run the same
Pinocchio calls and the same LAPACK routines per row; what may differ is the summation order of
small numpy reductions (K_g of (32)), i.e. a few ulps, which the final inversion ``K = C⁻¹``
amplifies by at most ``κ(C)``. Rows where ``κ`` exceeds 1e3 therefore get ``1e-15·κ`` instead
(still a forward-error bound a correct implementation meets); the sample rows are mostly below.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from support import fd_geometric_stiffness, pin_geometric_stiffness, pin_jacobian

from stiffness_pin import (
    InvalidInputError,
    SingularConfigurationError,
    cartesian_stiffness,
    jacobian,
    load_robot,
)
from stiffness_pin.batch import (
    BatchStiffnessResult,
    cartesian_stiffness_batch,
    kinematics_batch,
)
from stiffness_pin.kinematics import jacobian_derivative
from stiffness_pin.properties import skew_identity

SPACE_DIM = {"se3": 6, "translation": 3, "planar": 2}


@pytest.fixture(scope="module")
def arms():
    return {n: load_robot(n) for n in ("ur5", "panda", "two-link")}


def _configs(robot, n, seed):
    rng = np.random.default_rng(seed)
    return np.array([robot.random_configuration(rng) for _ in range(n)])


def _close(batch_row, single, kappa=1.0):
    scale = np.abs(single).max()
    tol = max(1e-12, 1e-15 * kappa)
    err = np.abs(batch_row - single).max() / scale
    assert err <= tol, f"relative error {err:.2e} > {tol:.1e}"


def _compare(robot, Q, k, W, **kw):
    b = cartesian_stiffness_batch(robot, Q, k, W, **kw)
    assert isinstance(b, BatchStiffnessResult) and len(b) == Q.shape[0]
    for i, q in enumerate(Q):
        w = None if W is None else (W if np.ndim(W) == 1 else W[i])
        s = cartesian_stiffness(robot, q, k, w, **kw)
        kappa = np.linalg.cond(s.K)
        _close(b.K[i], s.K, kappa)
        _close(b.compliance[i], s.compliance, kappa)
        np.testing.assert_array_equal(b.J[i], s.J)  # same Pinocchio calls: bit-identical
        _close(b.k_g[i] + np.eye(robot.nv), s.k_g + np.eye(robot.nv))  # k_g may be all zero
        assert b.condition_number[i] == pytest.approx(s.condition_number, rel=1e-12)
        assert bool(b.singular[i]) == bool(s.singular)
        # the wrench in the result frame: the batch's vectorised change of frame and the single
        # path's pin.SE3.act on a pin.Force agree to rounding of |F|
        np.testing.assert_allclose(b.wrench[i], s.wrench, rtol=0,
                                   atol=1e-14 * max(1.0, np.abs(s.wrench).max()))
        # force only, (C_tt)⁻¹: from the compliance, which agrees to 1e-15 κ(K) (above)
        np.testing.assert_allclose(b.principal_stiffnesses[i], s.principal_stiffnesses,
                                   rtol=max(1e-12, 1e-15 * kappa),
                                   atol=1e-12 * np.abs(s.K).max())
        np.testing.assert_allclose(b.principal_stiffnesses_rotations_held[i],
                                   s.principal_stiffnesses_rotations_held,
                                   rtol=max(1e-12, 1e-15 * kappa),
                                   atol=1e-12 * np.abs(s.K).max())
        assert b.frame == s.frame and b.space == s.space and b.mapping == s.mapping
    return b


@pytest.mark.parametrize("name", ["ur5", "panda"])
@pytest.mark.parametrize("mapping", ["ct", "cct", "ect", "symmetric"])
@pytest.mark.parametrize("frame", ["body", "spatial", "world_aligned"])
def test_batch_equals_single_se3(arms, name, mapping, frame):
    """Square J (UR5) and the compliance form (7-dof Panda), every mapping and frame."""
    robot = arms[name]
    rng = np.random.default_rng(1)
    Q = _configs(robot, 6, seed=2)
    W = rng.normal(scale=[20, 20, 20, 2, 2, 2], size=(6, 6))  # one wrench per row (N, N·m)
    k = robot.nominal_stiffness
    # arbitrary S = Sᵀ of (51) and c of (57), small against K_θ ~ 1e4–1e5
    S = np.diag(np.linspace(100.0, 700.0, robot.nv))
    _compare(robot, Q, k, W, mapping=mapping, frame=frame, c=np.linspace(1e-3, 6e-3, 6), S=S)


@pytest.mark.parametrize("name, space", [("ur5", "translation"), ("panda", "translation"),
                                         ("panda", "planar"), ("two-link", "planar")])
@pytest.mark.parametrize("mapping", ["ct", "cct", "ect"])
def test_batch_equals_single_smaller_spaces(arms, name, space, mapping):
    """n > m on T(3) and the plane (compliance form), n = m for the planar two-link arm."""
    robot = arms[name]
    m = SPACE_DIM[space]
    Q = _configs(robot, 5, seed=3)
    W = np.linspace(-15.0, 25.0, m)  # one (arbitrary) wrench for all rows
    # K_θ = 2e3 N·m/rad: stiff against the load for the Panda, soft enough to load the two-link
    _compare(robot, Q, 2e3, W, mapping=mapping, space=space, c=np.full(m, 2e-3))


@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_no_wrench_is_ct(arms, name):
    """Without a load K_g = 0 (32) and CCT reduces to CT."""
    robot = arms[name]
    Q = _configs(robot, 4, seed=4)
    cct = _compare(robot, Q, robot.nominal_stiffness, None, mapping="cct")
    ct = cartesian_stiffness_batch(robot, Q, robot.nominal_stiffness, mapping="ct")
    assert not cct.k_g.any()
    np.testing.assert_array_equal(cct.K, ct.K)


_ARMS = {n: load_robot(n) for n in ("ur5", "panda")}  # module level: hypothesis calls many times


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), rows=st.integers(1, 5),
       name=st.sampled_from(["ur5", "panda"]))
def test_batch_equals_single_random(seed, rows, name):
    robot = _ARMS[name]
    rng = np.random.default_rng(seed)
    Q = _configs(robot, rows, seed)
    W = rng.normal(scale=30.0, size=(rows, 6))
    # "pinv" so that a rare ill-conditioned draw is compared too instead of raising
    _compare(robot, Q, robot.nominal_stiffness, W, mapping="cct", singular="pinv")


def test_continuous_joints(arms):
    """Kinova: continuous joints, nq = 9 > nv = 6 (Q rows are Pinocchio configurations)."""
    robot = load_robot("kinova")
    assert robot.nq > robot.nv
    Q = _configs(robot, 4, seed=12)
    W = np.random.default_rng(12).normal(scale=10.0, size=(4, 6))
    _compare(robot, Q, robot.nominal_stiffness, W, mapping="cct", singular="pinv")
    with pytest.raises(InvalidInputError, match=r"nq=9"):
        cartesian_stiffness_batch(robot, Q[:, :6], robot.nominal_stiffness)


@pytest.mark.parametrize("name", ["ur5", "panda"])
@pytest.mark.parametrize("frame", ["body", "spatial"])
def test_skew_part_fixed_by_the_wrench(arms, name, frame):
    """CCT on SE(3), (44)–(47): skew(K) = ±½ [[0, [f]], [[f], [m]]] on every row, whatever the
    configuration (a property of the batch by itself, not a comparison with the single API).

    Tolerance 1e-9 of max|K| (~1e5–1e6 N/m): the skew part is a difference of entries of K, so
    its rounding error is that of K, ≲1e-15·κ(K)·max|K| with κ(K) < 2e5 on these rows (observed
    ≤ 5e-16); |skew| ~ 10 here, so a wrong sign or factor fails by orders of magnitude.
    """
    robot = arms[name]
    Q = _configs(robot, 8, seed=13)
    W = np.random.default_rng(13).normal(scale=[30, 30, 30, 3, 3, 3], size=(8, 6))
    b = cartesian_stiffness_batch(robot, Q, robot.nominal_stiffness, W, wrench_frame=frame,
                                  frame=frame)
    for i in range(len(Q)):
        expected = skew_identity(W[i], frame)
        assert np.abs(expected).max() > 1.0
        np.testing.assert_allclose(b.skew[i], expected, rtol=0, atol=1e-9 * np.abs(b.K[i]).max())


def test_chunks_do_not_change_rows(arms, monkeypatch):
    """Rows do not depend on the chunking of the linear algebra."""
    import stiffness_pin.batch as batch

    robot = arms["panda"]
    Q = _configs(robot, 11, seed=5)
    W = np.tile([5.0, -3.0, 8.0, 0.2, -0.1, 0.4], (11, 1))
    whole = cartesian_stiffness_batch(robot, Q, 1e4, W)
    monkeypatch.setattr(batch, "CHUNK", 4)
    chunked = cartesian_stiffness_batch(robot, Q, 1e4, W)
    np.testing.assert_array_equal(whole.K, chunked.K)
    np.testing.assert_array_equal(whole.k_g, chunked.k_g)


def test_kinematics_batch_equals_single(arms):
    robot = arms["panda"]
    Q = _configs(robot, 3, seed=6)
    for frame in ("body", "spatial", "world_aligned"):
        J, dJ = kinematics_batch(robot, Q, frame=frame, hessian=True)
        for i, q in enumerate(Q):
            np.testing.assert_array_equal(J[i], jacobian(robot, q, frame=frame))
            np.testing.assert_array_equal(dJ[i], jacobian_derivative(robot, q, frame=frame))
        assert kinematics_batch(robot, Q, frame=frame)[1] is None


def test_batch_k_g_matches_finite_differences(arms):
    """K_g of (32) in the batch vs central differences of pin.computeFrameJacobian, to 1e-8.

    h = 1e-6 rad: truncation ~h²|∂³J||F| and rounding ~ε|J||F|/h leave ~1e-10 relative
    (measured ≤ 5e-10), a factor 20 below 1e-8.
    """
    robot = arms["ur5"]
    Q = _configs(robot, 3, seed=7)
    F = np.array([12.0, -7.0, 30.0, 1.0, -2.0, 0.5])  # any wrench, tens of N
    b = cartesian_stiffness_batch(robot, Q, 1e4, F, wrench_frame="spatial", frame="spatial")
    for i, q in enumerate(Q):
        Kg = fd_geometric_stiffness(robot, q, F, "spatial", h=1e-6)
        np.testing.assert_allclose(b.k_g[i], Kg, rtol=0, atol=1e-8 * np.abs(Kg).max())


# -- singular rows ------------------------------------------------------------------------------

def _with_singular_row(robot):
    """Rows: a regular configuration, the zero configuration (singular for both arms), and
    another regular one."""
    Q = _configs(robot, 2, seed=8)
    return np.array([Q[0], pin.neutral(robot.model), Q[1]])


@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_singular_raise_names_the_row(arms, name):
    robot = arms[name]
    Q = _with_singular_row(robot)
    F = np.array([1.0, 2.0, 3.0, 0.1, 0.2, 0.3])
    with pytest.raises(SingularConfigurationError, match=r"row 1 of Q") as info:
        cartesian_stiffness_batch(robot, Q, 1e4, F, singular="raise")
    assert info.value.row == 1
    # 1e8: the default max_condition
    assert info.value.condition_number > 1e8 and info.value.limit == 1e8
    # the single API agrees on that row (UR5: the Jacobian; Panda: the compliance J A⁻¹ Jᵀ)
    with pytest.raises(SingularConfigurationError,
                       match=r"is singular or ill-conditioned .*max_condition=1e\+08"):
        cartesian_stiffness(robot, Q[1], 1e4, F)


@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_singular_mask(arms, name):
    robot = arms[name]
    Q = _with_singular_row(robot)
    F = np.array([1.0, 2.0, 3.0, 0.1, 0.2, 0.3])
    b = cartesian_stiffness_batch(robot, Q, 1e4, F, singular="mask")
    assert b.singular.tolist() == [False, True, False]
    assert np.isnan(b.K[1]).all() and np.isnan(b.compliance[1]).all()
    assert np.isnan(b.principal_stiffnesses[1]).all()
    assert np.isnan(b.principal_stiffnesses_rotations_held[1]).all()
    assert b.condition_number[1] > 1e8  # the Jacobian itself is still reported
    for i in (0, 2):  # the other rows are untouched
        s = cartesian_stiffness(robot, Q[i], 1e4, F)
        _close(b.K[i], s.K, np.linalg.cond(s.K))
        _close(b.principal_stiffnesses[i], s.principal_stiffnesses, np.linalg.cond(s.K))
        _close(b.principal_stiffnesses_rotations_held[i], s.principal_stiffnesses_rotations_held,
               np.linalg.cond(s.K))


@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_singular_pinv_equals_single(arms, name):
    robot = arms[name]
    Q = _with_singular_row(robot)
    F = np.array([1.0, 2.0, 3.0, 0.1, 0.2, 0.3])
    b = cartesian_stiffness_batch(robot, Q, 1e4, F, singular="pinv")
    assert b.singular.tolist() == [False, True, False]
    s = cartesian_stiffness(robot, Q[1], 1e4, F, singular="pinv")
    assert s.singular
    # pseudo-inverses of the same matrices by the same LAPACK SVD: equal to rounding
    np.testing.assert_allclose(b.K[1], s.K, rtol=0, atol=1e-9 * np.abs(s.K).max())
    np.testing.assert_allclose(b.compliance[1], s.compliance, rtol=0,
                               atol=1e-9 * np.abs(s.compliance).max())


def test_singular_joint_stiffness_in_compliance_form(arms):
    """A singular K_θ makes A = K_θ − K_g singular in the compliance form (Panda)."""
    robot = arms["panda"]
    Q = _configs(robot, 3, seed=9)
    k = np.array([1e4, 1e4, 0.0, 1e4, 1e4, 1e4, 1e4])
    b = cartesian_stiffness_batch(robot, Q, k, None, mapping="ct", singular="mask")
    assert b.singular.all() and np.isnan(b.K).all()
    with pytest.raises(SingularConfigurationError, match=r"row 0 of Q: K_θ − K_g"):
        cartesian_stiffness_batch(robot, Q, k, None, mapping="ct", singular="raise")


# -- input validation ---------------------------------------------------------------------------

@pytest.mark.parametrize("Q, msg", [
    (np.zeros(6), r"Q must be an \(N, nq=6\)"),
    (np.zeros((3, 7)), r"Q must be an \(N, nq=6\)"),
    (np.zeros((0, 6)), r"N >= 1"),
    (np.full((2, 6), np.nan), r"Q must contain only finite"),
    ([["a"] * 6], r"Q must be numeric"),
])
def test_bad_configurations(arms, Q, msg):
    with pytest.raises(InvalidInputError, match=msg):
        cartesian_stiffness_batch(arms["ur5"], Q, 1e4)


def test_bad_wrenches_and_options(arms):
    robot = arms["ur5"]
    Q = _configs(robot, 3, seed=10)
    with pytest.raises(InvalidInputError, match=r"wrench must be a vector of length 6 or an "
                       r"\(N=3, 6\) array"):
        cartesian_stiffness_batch(robot, Q, 1e4, np.zeros((2, 6)))
    with pytest.raises(InvalidInputError, match=r"wrench must be a vector of length 3"):
        cartesian_stiffness_batch(robot, Q, 1e4, np.zeros(6), space="translation")
    with pytest.raises(InvalidInputError, match=r"wrench must contain only finite"):
        cartesian_stiffness_batch(robot, Q, 1e4, [np.inf, 0, 0, 0, 0, 0])
    with pytest.raises(InvalidInputError, match=r"wrench_frame must be 'world_aligned' on space"):
        cartesian_stiffness_batch(robot, Q, 1e4, np.ones(3), wrench_frame="body",
                                  space="translation")
    with pytest.raises(InvalidInputError, match=r"wrench_frame must be one of"):
        cartesian_stiffness_batch(robot, Q, 1e4, np.ones(6), wrench_frame="tool")
    with pytest.raises(InvalidInputError, match=r"gravity must be True or False"):
        cartesian_stiffness_batch(robot, Q, 1e4, gravity="no")
    with pytest.raises(InvalidInputError, match=r"singular must be one of"):
        cartesian_stiffness_batch(robot, Q, 1e4, singular="ignore")
    with pytest.raises(InvalidInputError, match=r"mapping must be one of"):
        cartesian_stiffness_batch(robot, Q, 1e4, mapping="xyz")
    with pytest.raises(InvalidInputError, match=r"c is required"):
        cartesian_stiffness_batch(robot, Q, 1e4, mapping="ect")
    with pytest.raises(InvalidInputError, match=r"S must be symmetric"):
        cartesian_stiffness_batch(robot, Q, 1e4, mapping="symmetric", S=np.triu(np.ones((6, 6))))
    with pytest.raises(InvalidInputError, match=r"k_theta must be"):
        cartesian_stiffness_batch(robot, Q, np.ones(5))
    with pytest.raises(InvalidInputError, match=r"max_condition"):
        cartesian_stiffness_batch(robot, Q, 1e4, max_condition=0.5)


def test_fewer_joints_than_task_rows_gives_the_compliance_alone(arms):
    """n < m: single and batch both return K None and the compliance J (K_θ − K_g)⁻¹ Jᵀ."""
    robot = arms["two-link"]
    Q = _configs(robot, 2, seed=11)
    F = np.array([1.0, -2.0, 0.0, 0.0, 0.0, 0.5])
    b = cartesian_stiffness_batch(robot, Q, 1e3, F, wrench_frame="body", space="se3")
    assert b.K is None and not b.finite and "2 joints for 6 task coordinates" in b.note
    for i in range(2):
        s = cartesian_stiffness(robot, Q[i], 1e3, F, wrench_frame="body", space="se3")
        assert s.K is None
        # independent reference: the joint-space compliance mapped by J, with J and K_g from
        # Pinocchio directly (computeFrameJacobian, the Jacobian time variation)
        J = pin_jacobian(robot, Q[i])
        Kg = pin_geometric_stiffness(robot, Q[i], F)
        C = J @ np.linalg.solve(1e3 * np.eye(2) - Kg, J.T)
        np.testing.assert_allclose(b.compliance[i], C, rtol=0, atol=1e-13 * np.abs(C).max())
        np.testing.assert_allclose(s.compliance, C, rtol=0, atol=1e-13 * np.abs(C).max())
    with pytest.raises(InvalidInputError, match=r"2 joints for 6 task coordinates"):
        _ = b.symmetric
