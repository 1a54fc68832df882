"""The compiled kernels (numba) equal the numpy path of congruence_stiffness (issue 14).

Both paths factor the same matrices with LU and partial pivoting and apply the same screening
(exact κ₁ against max_condition); they differ only in the order of the floating-point
operations, i.e. by a few ulps amplified by the conditioning of the solves. Tolerance: 1e-12
relative to the largest entry of each matrix where κ ≤ 1e3, 1e-15·κ above (as tests/test_batch).
The whole batched API runs once per path (the ``path`` fixture forces numpy with
``congruence.USE_KERNEL = False``, as ``STIFFNESS_PIN_NUMBA=0`` does), so CI runs both.
"""

from __future__ import annotations

import numpy as np
import pytest

from stiffness_pin import SingularConfigurationError, cartesian_stiffness, load_robot
from stiffness_pin import congruence as cg
from stiffness_pin.batch import cartesian_stiffness_batch
from stiffness_pin.screening import condition_numbers

numba = pytest.importorskip("numba", reason="numba is not installed (it is in the test extra)")
kernels = pytest.importorskip("stiffness_pin.kernels")

WRENCH = np.array([10.0, -5.0, -20.0, 0.5, 1.0, -0.3])


@pytest.fixture(scope="module")
def arms():
    return {n: load_robot(n) for n in ("ur5", "panda")}


@pytest.fixture(params=["kernel", "numpy"])
def path(request, monkeypatch):
    monkeypatch.setattr(cg, "USE_KERNEL", request.param == "kernel")
    return request.param


def _assert_rows_close(A, B, kappa=None):
    for i in range(A.shape[0]):
        scale = np.abs(B[i]).max()
        tol = 1e-12 if kappa is None or kappa[i] <= 1e3 else 1e-15 * kappa[i]
        np.testing.assert_allclose(A[i], B[i], rtol=0, atol=tol * scale)


def _stack(rng, B, m, n, singular_rows=()):
    J = rng.standard_normal((B, m, n))
    A = np.diag(rng.uniform(1.0, 10.0, n)) + 0.1 * rng.standard_normal((B, n, n))
    for i in singular_rows:  # an exactly singular J (m = n) or A (m < n): two equal rows
        if m == n:
            J[i, 1] = J[i, 0]
        else:
            A[i, 1] = A[i, 0]
    return J, A


@pytest.mark.parametrize("m, n", [(6, 6), (6, 7), (3, 6), (3, 7), (2, 2)])
@pytest.mark.parametrize("singular", ["mask", "pinv"])
def test_kernel_equals_numpy(m, n, singular):
    rng = np.random.default_rng(10 * m + n)
    J, A = _stack(rng, 64, m, n, singular_rows=(3, 40))
    J[7] *= 1e-6  # ill-conditioned but regular: screened out at max_condition = 1e4
    ref = cg.congruence_numpy(J, A, max_condition=1e4, singular=singular)
    K, C, bad = kernels.congruence_rows(J, A, None, 1e4)
    np.testing.assert_array_equal(bad, ref.bad)
    assert bad[3] and bad[40]
    ok = ~bad
    _assert_rows_close(K[ok], ref.K[ok])
    if m < n:
        _assert_rows_close(C[ok], ref.C[ok])
    else:
        assert C is None and ref.C is None
    # the dispatcher redoes the failing rows with the numpy path: the whole result agrees
    out = cg.congruence_stiffness(J, A, max_condition=1e4, singular=singular)
    np.testing.assert_array_equal(out.bad, ref.bad)
    np.testing.assert_allclose(out.K[bad], ref.K[bad], rtol=1e-12, atol=0)  # same path


def test_certified_rows_skip_the_screening_of_A():
    rng = np.random.default_rng(1)
    J, A = _stack(rng, 32, 6, 7)
    A[5] = np.diag([1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1e-9])  # κ₁(A) = 1e9 > 1e8, C still fine?
    certified = np.ones(32, dtype=bool)
    certified[5] = False
    K, C, bad = kernels.congruence_rows(J, A, certified, 1e8)
    assert bad[5] and bad.sum() == 1
    certified[5] = True  # the caller vouches for A: only C is screened
    ref = cg.congruence_numpy(J, A, max_condition=1e8, singular="mask", certified=certified)
    K2, C2, bad2 = kernels.congruence_rows(J, A, certified, 1e8)
    np.testing.assert_array_equal(bad2, ref.bad)
    _assert_rows_close(K2[~bad2], ref.K[~bad2])


def test_raise_names_the_same_row_on_both_paths(monkeypatch):
    rng = np.random.default_rng(2)
    J, A = _stack(rng, 40, 6, 6, singular_rows=(17, 30))
    messages = []
    for use in (True, False):
        monkeypatch.setattr(cg, "USE_KERNEL", use)
        with pytest.raises(SingularConfigurationError) as info:
            cg.congruence_stiffness(J, A, max_condition=1e8, singular="raise", row_offset=100)
        messages.append((str(info.value), info.value.row))
    assert messages[0] == messages[1] and messages[0][1] == 117


@pytest.mark.parametrize("name", ["ur5", "panda"])
@pytest.mark.parametrize("mapping", ["ct", "cct", "ect"])
def test_batch_equals_single_on_both_paths(arms, path, name, mapping):
    robot = arms[name]
    rng = np.random.default_rng(3)
    Q = np.array([robot.random_configuration(rng) for _ in range(48)])
    c = np.linspace(0.1, 0.6, 6) if mapping == "ect" else None
    res = cartesian_stiffness_batch(robot, Q, robot.nominal_stiffness, WRENCH, mapping=mapping,
                                    c=c, singular="mask")
    kappa = condition_numbers(np.where(res.singular[:, None, None], np.eye(6), res.K))
    for i in np.flatnonzero(~res.singular):
        single = cartesian_stiffness(robot, Q[i], robot.nominal_stiffness, WRENCH,
                                     mapping=mapping, c=c).K
        _assert_rows_close(res.K[i:i + 1], single[None], kappa[i:i + 1])


def test_the_kernel_runs_for_large_stacks(arms, monkeypatch):
    """The dispatch: a batch of KERNEL_MIN_ROWS rows or more calls the kernel."""
    calls = []
    real = kernels.congruence_rows

    def spy(*args):
        calls.append(args[0].shape[0])
        return real(*args)

    monkeypatch.setattr(cg, "USE_KERNEL", True)
    monkeypatch.setattr(kernels, "congruence_rows", spy)
    robot = arms["panda"]
    Q = np.array([robot.random_configuration(np.random.default_rng(4)) for _ in range(20)])
    cartesian_stiffness_batch(robot, Q, robot.nominal_stiffness, WRENCH, singular="mask")
    cartesian_stiffness(robot, Q[0], robot.nominal_stiffness, WRENCH)  # one row: numpy
    assert calls == [20]
