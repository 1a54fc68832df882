"""Jacobians and their derivatives against central finite differences of Pinocchio's placements
and Jacobians, and against closed forms (conventions: README, "Conventions")."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from support import L1, L2, pin_jacobian, robot

import stiffness_pin as sp
from stiffness_pin.kinematics import REFERENCE_FRAMES

FRAMES = ("body", "spatial", "world_aligned")
# ur5 (6R), panda (7R, redundant, fingers locked), kinova (continuous joints: nq = 9, nv = 6)
ROBOTS = ("ur5", "panda", "kinova", "z1")
# central differences: truncation O(h²)·|J'''| ≈ 1e-12 relative for h = 1e-6 on metre-sized arms,
# rounding O(ε/h) ≈ 1e-10 (measured ≤ 2.3e-10 on these draws): 1e-8 leaves a factor 40.
H = 1e-6
RTOL = 1e-8


def _step(r, q, k, h):
    e = np.zeros(r.nv)
    e[k] = h
    return pin.integrate(r.model, q, e)


def _twist_fd(r, q, k, frame):
    """Column k of J by differencing placements: body log(M⁻¹M±), spatial log(M± M⁻¹)."""
    Mp = r.tip_placement(_step(r, q, k, H))
    Mm = r.tip_placement(_step(r, q, k, -H))
    M = r.tip_placement(q)
    if frame == "body":
        return (pin.log6(M.inverse() * Mp).vector - pin.log6(M.inverse() * Mm).vector) / (2 * H)
    spatial = (pin.log6(Mp * M.inverse()).vector - pin.log6(Mm * M.inverse()).vector) / (2 * H)
    if frame == "spatial":
        return spatial
    # world_aligned: velocity of the tip point in world axes, world angular velocity
    return np.concatenate([(Mp.translation - Mm.translation) / (2 * H), spatial[3:]])


@pytest.mark.parametrize("name", ROBOTS)
@pytest.mark.parametrize("frame", FRAMES)
def test_jacobian_matches_finite_differences(name, frame, rng):
    r = robot(name)
    for _ in range(3):
        q = r.random_configuration(rng)
        J = sp.jacobian(r, q, frame=frame)
        assert J.shape == (6, r.nv)
        fd = np.column_stack([_twist_fd(r, q, k, frame) for k in range(r.nv)])
        assert np.abs(J - fd).max() <= RTOL * max(1.0, np.abs(J).max())


@pytest.mark.parametrize("name", ROBOTS)
@pytest.mark.parametrize("frame", FRAMES)
def test_jacobian_derivative_matches_finite_differences(name, frame, rng):
    r = robot(name)
    for _ in range(3):
        q = r.random_configuration(rng)
        dJ = sp.kinematics.jacobian_derivative(r, q, frame=frame)
        assert dJ.shape == (6, r.nv, r.nv)
        fd = np.empty_like(dJ)
        for k in range(r.nv):
            fd[:, :, k] = (pin_jacobian(r, _step(r, q, k, H), frame)
                           - pin_jacobian(r, _step(r, q, k, -H), frame)) / (2 * H)
        assert np.abs(dJ - fd).max() <= RTOL * max(1.0, np.abs(dJ).max())


@pytest.mark.parametrize("name", ROBOTS)
@pytest.mark.parametrize("frame", FRAMES)
def test_jacobian_derivative_matches_time_variation(name, frame, rng):
    """``dJ[:, :, k]`` is ``getFrameJacobianTimeVariation`` with ``v = e_k``."""
    r = robot(name)
    q = r.random_configuration(rng)
    dJ = sp.kinematics.jacobian_derivative(r, q, frame=frame)
    model, data = r.model, r.model.createData()
    for k in range(r.nv):
        v = np.zeros(r.nv)
        v[k] = 1.0
        pin.computeJointJacobiansTimeVariation(model, data, q, v)
        pin.updateFramePlacements(model, data)
        Jdot = pin.getFrameJacobianTimeVariation(model, data, r.tip_id, REFERENCE_FRAMES[frame])
        # both are exact algorithms: agreement to round-off (measured ≤ 7e-16)
        assert np.abs(dJ[:, :, k] - Jdot).max() <= 1e-13 * max(1.0, np.abs(Jdot).max())


def test_two_link_jacobian_is_the_closed_form_of_sec_vi_a(rng):
    """p = [l1 c1 + l2 c12, l1 s1 + l2 s12], J = ∂p/∂ξ, l1 = 0.29 m, l2 = 0.23 m (Sec. VI-A)."""
    r = robot("two-link")
    l1, l2 = L1, L2
    for _ in range(10):
        q = r.random_configuration(rng)
        s1, c1 = np.sin(q[0]), np.cos(q[0])
        s12, c12 = np.sin(q[0] + q[1]), np.cos(q[0] + q[1])
        closed = np.array([[-l1 * s1 - l2 * s12, -l2 * s12], [l1 * c1 + l2 * c12, l2 * c12]])
        J = sp.task_jacobian(r, q, space="planar")
        assert np.abs(J - closed).max() <= 1e-12  # O(1) entries: a few roundings, ~1e-16
        # tip position r(ξ) of the same arm
        p = r.tip_position(q)
        assert np.allclose(p[:2], [l1 * c1 + l2 * c12, l1 * s1 + l2 * s12], rtol=0, atol=1e-12)


def test_task_jacobian_rows(rng):
    r = robot("ur5")
    q = r.random_configuration(rng)
    Jw = sp.jacobian(r, q, frame="world_aligned")
    assert np.array_equal(sp.task_jacobian(r, q, frame="body", space="translation"), Jw[:3])
    assert np.array_equal(sp.task_jacobian(r, q, frame="body", space="planar"), Jw[:2])
    assert np.array_equal(sp.task_jacobian(r, q, frame="spatial", space="se3"),
                          sp.jacobian(r, q, frame="spatial"))
    # space=None: the robot's default space (se3 for the UR5, planar for the two-link arm)
    assert np.array_equal(sp.task_jacobian(r, q), sp.jacobian(r, q))
    two = robot("two-link")
    assert sp.task_jacobian(two, two.q0).shape == (2, 2)


def test_configuration_is_not_modified(rng):
    r = robot("kinova")
    q = r.random_configuration(rng)
    before = q.copy()
    sp.kinematics.jacobian_derivative(r, q)
    sp.cartesian_stiffness(r, q, 1e4, np.ones(6))  # any stiffness and load
    assert np.array_equal(q, before)
