"""Group 5 of issue 8: roboticstoolbox-python's ``jacob0`` + ``hessian0`` building the same CCT.

Skipped unless roboticstoolbox-python is installed (the optional ``bench`` extra). Its Panda
model (``rtb.models.Panda()``) and ours have the same tip Jacobian in world-aligned axes (checked
below), so the peer pipeline computes the very same matrix: ``K_g[:, k] = (∂J/∂q_k)ᵀ F`` (32)
from ``hessian0`` (``H[k, :, j] = ∂J[:, j]/∂q_k``), then the compliance form of the 7-dof arm,
``C = J (K_θ − K_g)⁻¹ Jᵀ``, ``K = C⁻¹``, with numpy solves.
"""

from __future__ import annotations

import numpy as np
import pytest

from stiffness_pin import cartesian_stiffness, jacobian

rtb = pytest.importorskip("roboticstoolbox", reason="roboticstoolbox-python is not installed "
                          "(optional: pip install 'stiffness-pin[bench]')")


@pytest.fixture(scope="module")
def rtb_panda():
    return rtb.models.Panda()


def rtb_cct(arm, q: np.ndarray, k_theta: np.ndarray, F: np.ndarray) -> np.ndarray:
    """CCT of (32) in the compliance form, from roboticstoolbox's Jacobian and Hessian."""
    J = arm.jacob0(q)
    H = arm.hessian0(q, J0=J)  # (n, 6, n): H[k, r, j] = ∂J[r, j]/∂q_k
    Kg = np.einsum("krj,r->jk", H, F)
    C = J @ np.linalg.solve(np.diag(k_theta) - Kg, J.T)
    return np.linalg.solve(C, np.eye(6))


def test_rtb_cct_panda(benchmark, record, robots, tools, rtb_panda):
    robot = robots["panda"]
    q = tools.configurations(robot, 1, seed=3)[0]
    K = benchmark(rtb_cct, rtb_panda, q, tools.joint_stiffness_of(robot), tools.WRENCH)
    record("rtb cct panda")
    assert K.shape == (6, 6)


def test_rtb_cct_matches_ours(robots, tools, rtb_panda):
    """Same arm, same formula: the peer's K equals ours (world_aligned frame).

    The Jacobians agree to ~1e-15; K = C⁻¹ amplifies that by κ(C) (~1e3 here), hence 1e-9.
    """
    robot = robots["panda"]
    k = tools.joint_stiffness_of(robot)
    for q in tools.configurations(robot, 5, seed=7):
        np.testing.assert_allclose(rtb_panda.jacob0(q), jacobian(robot, q, frame="world_aligned"),
                                   atol=1e-12)
        ours = cartesian_stiffness(robot, q, k, tools.WRENCH, frame="world_aligned").K
        peer = rtb_cct(rtb_panda, q, k, tools.WRENCH)
        np.testing.assert_allclose(peer, ours, rtol=0, atol=1e-9 * np.abs(ours).max())

