"""Groups 1, 2 and 4 of issue 8: bare Pinocchio calls, single-configuration CCT, K_g two ways.

Group 1 is the floor any CCT pays: the Pinocchio calls one CCT needs at one configuration
(``computeJointJacobians``, ``updateFramePlacements``, ``getFrameJacobian``,
``computeJointKinematicHessians``, ``getFrameKinematicHessian``). Group 2 is the public
``cartesian_stiffness`` (CCT, body frame, loaded tip; the wrench given in the body frame, the
frame of J, so that the figure is the mapping itself, as before the one load rule). Group 4
compares K_g of [G] (32) from the kinematic Hessian with K_g from central differences of the
Jacobian (``2 nv`` evaluations).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from stiffness_pin import cartesian_stiffness, geometric_stiffness

ARMS = ("ur5", "panda")


def _q(tools, robot) -> np.ndarray:
    # a generic configuration (not the catalog's q0, which may sit on a symmetric pose)
    return tools.configurations(robot, 1, seed=3)[0]


@pytest.mark.parametrize("name", ARMS)
def test_pinocchio_calls(benchmark, record, robots, tools, name):
    """Group 1: the bare Pinocchio calls of one CCT."""
    robot = robots[name]
    model, data, tip, q = robot.model, robot.data, robot.tip_id, _q(tools, robot)

    def calls():
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        J = pin.getFrameJacobian(model, data, tip, pin.LOCAL)
        pin.computeJointKinematicHessians(model, data)
        H = pin.getFrameKinematicHessian(model, data, tip, pin.LOCAL)
        return J, H

    J, H = benchmark(calls)
    record(f"pinocchio calls {name}")
    assert J.shape == (6, robot.nv) and H.shape == (6, robot.nv, robot.nv)


@pytest.mark.parametrize("name", ARMS)
def test_cartesian_stiffness(benchmark, record, robots, tools, name):
    """Group 2: single-configuration CCT in the body frame under a tip wrench."""
    robot = robots[name]
    q, k = _q(tools, robot), tools.joint_stiffness_of(robot)
    res = benchmark(cartesian_stiffness, robot, q, k, tools.WRENCH, wrench_frame="body",
                    frame="body", mapping="cct")
    record(f"cartesian_stiffness {name}")
    assert res.K.shape == (6, 6) and np.isfinite(res.K).all()


@pytest.mark.parametrize("name", ARMS)
def test_kg_hessian(benchmark, record, robots, tools, name):
    """Group 4a: K_g from Pinocchio's kinematic Hessian."""
    robot = robots[name]
    q = _q(tools, robot)
    Kg = benchmark(tools.kg_hessian, robot, q, tools.WRENCH)
    record(f"kg hessian {name}")
    assert Kg.shape == (robot.nv, robot.nv)


@pytest.mark.parametrize("name", ARMS)
def test_kg_finite_differences(benchmark, record, robots, tools, name):
    """Group 4b: K_g from central differences of the Jacobian (2 nv Jacobian evaluations)."""
    robot = robots[name]
    q = _q(tools, robot)
    Kg = benchmark(tools.kg_finite_differences, robot, q, tools.WRENCH)
    record(f"kg fd {name}")
    assert Kg.shape == (robot.nv, robot.nv)


@pytest.mark.parametrize("name", ARMS)
@pytest.mark.parametrize("frame", ("body", "spatial", "world_aligned"))
def test_kg_finite_differences_match_hessian(robots, tools, name, frame):
    """The two K_g of group 4 agree to 1e-6 relative, and with the public geometric_stiffness.

    Central differences with h = 1e-6 rad: truncation ~h²|∂³J| ~ 1e-12 and rounding
    ~ε|J|/h ~ 1e-10 relative to |∂J| ~ 1, far below the 1e-6 asked by the issue.
    """
    robot = robots[name]
    for q in tools.configurations(robot, 4, seed=11):
        Kh = tools.kg_hessian(robot, q, tools.WRENCH, frame)
        Kfd = tools.kg_finite_differences(robot, q, tools.WRENCH, frame)
        scale = np.abs(Kh).max()
        assert scale > 1e-3  # a loaded arm: K_g is not trivially zero
        np.testing.assert_allclose(Kfd, Kh, rtol=0, atol=1e-6 * scale)
        np.testing.assert_allclose(geometric_stiffness(robot, q, tools.WRENCH, wrench_frame=frame,
                                                       frame=frame), Kh,
                                   rtol=0, atol=1e-12 * scale)
