"""The pose inverse kinematics ``sp.inverse_kinematics`` and the industrial arm of the catalog.

References are independent of the solver: the pose error is recomputed with Pinocchio's
``log6`` from ``robot.tip_placement``; the UR5 branches are compared with the closed-form UR
inverse kinematics written below from the Denavit–Hartenberg parameters read off the URDF's
joint origins (the standard analytic solution of the UR arms: K. P. Hawkins, "Analytic Inverse
Kinematics for the Universal Robots UR-5/UR-10 Arms", Georgia Tech, 2013), itself checked
against the forward kinematics first.
"""

from __future__ import annotations

import pickle

import numpy as np
import pinocchio as pin
import pytest

import stiffness_pin as sp
from stiffness_pin.cli.app import main
from stiffness_pin.errors import (
    ConvergenceError,
    InvalidInputError,
    SingularConfigurationError,
)
from stiffness_pin.robot_catalog import CATALOG
from stiffness_pin.urdf import check_urdf

TOL = 1e-10


def _load(name: str) -> sp.Robot:
    return sp.load_robot(name)


def _log6_error(robot: sp.Robot, q: np.ndarray, target: pin.SE3) -> np.ndarray:
    """``log6(M*⁻¹ M(q))`` by Pinocchio, from the robot's forward kinematics."""
    return pin.log6(target.actInv(robot.tip_placement(q))).vector


def _inside(robot: sp.Robot, q: np.ndarray) -> bool:
    lo, hi = robot.angle_limits()
    theta = robot.theta_from_configuration(q)
    return bool(np.all(theta >= lo - 1e-12) and np.all(theta <= hi + 1e-12))


# -- the closed-form UR inverse kinematics ----------------------------------------------------

def _dh(theta: float, d: float, a: float, alpha: float) -> np.ndarray:
    """Standard DH: ``Rot_z(θ) Trans_z(d) Trans_x(a) Rot_x(α)``."""
    ct, st, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
    return np.array([[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st],
                     [0.0, sa, ca, d], [0.0, 0.0, 0.0, 1.0]])


ALPHA = (np.pi / 2, 0.0, 0.0, np.pi / 2, -np.pi / 2, 0.0)


class URKinematics:
    """The UR DH chain of a UR URDF: ``d1, a2, a3, d4, d5, d6`` from its joint origins, and the
    fixed transforms ``A`` (world → DH base, a turn about z) and ``B`` (DH flange → tool0)
    computed from the model at q = 0, so that ``tool0(q) = A · T_DH(q) · B``."""

    def __init__(self, robot: sp.Robot):
        P = [robot.model.jointPlacements[i].translation for i in range(1, 7)]
        tool = robot.model.frames[robot.tip_id].placement.translation
        self.d1, self.a2, self.a3 = P[0][2], -P[2][2], -P[3][2]
        self.d4 = P[1][1] + P[2][1] + P[4][1]  # the lateral offsets of shoulder, elbow, wrist 2
        self.d5, self.d6 = P[5][2], tool[1]
        self.d = (self.d1, 0.0, 0.0, self.d4, self.d5, self.d6)
        self.a = (0.0, self.a2, self.a3, 0.0, 0.0, 0.0)
        T0 = self.dh_fk(np.zeros(6))
        U0 = robot.tip_placement(np.zeros(6)).homogeneous
        turn = np.arctan2(U0[1, 3], U0[0, 3]) - np.arctan2(T0[1, 3], T0[0, 3])
        self.A = np.eye(4)
        self.A[:2, :2] = [[np.cos(turn), -np.sin(turn)], [np.sin(turn), np.cos(turn)]]
        self.B = np.linalg.inv(self.A @ T0) @ U0

    def link(self, i: int, theta: float) -> np.ndarray:
        return _dh(theta, self.d[i], self.a[i], ALPHA[i])

    def dh_fk(self, theta) -> np.ndarray:
        T = np.eye(4)
        for i in range(6):
            T = T @ self.link(i, theta[i])
        return T

    def fk(self, theta) -> np.ndarray:
        return self.A @ self.dh_fk(theta) @ self.B

    def ik(self, tool0: np.ndarray) -> list[np.ndarray]:
        """The 8 solutions (shoulder left/right × wrist up/down × elbow up/down) of a generic
        pose of tool0, angles in (−π, π]."""
        inv = np.linalg.inv
        T = inv(self.A) @ tool0 @ inv(self.B)
        d4, d6 = self.d4, self.d6
        p05 = T @ [0.0, 0.0, -d6, 1.0]
        psi = np.arctan2(p05[1], p05[0])
        phi = np.arccos(d4 / np.hypot(p05[0], p05[1]))
        out = []
        for t1 in (psi + phi + np.pi / 2, psi - phi + np.pi / 2):
            s1, c1 = np.sin(t1), np.cos(t1)
            for sign5 in (1.0, -1.0):
                t5 = sign5 * np.arccos((T[0, 3] * s1 - T[1, 3] * c1 - d4) / d6)
                s5 = np.sin(t5)
                t6 = np.arctan2((-T[0, 1] * s1 + T[1, 1] * c1) / s5,
                                (T[0, 0] * s1 - T[1, 0] * c1) / s5)
                T14 = inv(self.link(0, t1)) @ T @ inv(self.link(5, t6)) @ inv(self.link(4, t5))
                x, y = T14[0, 3], T14[1, 3]  # the planar two-link arm a2, a3 in frame 1
                c3 = (x * x + y * y - self.a2**2 - self.a3**2) / (2 * self.a2 * self.a3)
                for sign3 in (1.0, -1.0):
                    t3 = sign3 * np.arccos(c3)
                    t2 = np.arctan2(y, x) - np.arctan2(self.a3 * np.sin(t3),
                                                       self.a2 + self.a3 * np.cos(t3))
                    T34 = inv(self.link(2, t3)) @ inv(self.link(1, t2)) @ T14
                    t4 = np.arctan2(T34[1, 0], T34[0, 0])
                    theta = np.array([t1, t2, t3, t4, t5, t6])
                    out.append((theta + np.pi) % (2 * np.pi) - np.pi)
        return out


def _wrapped_distance(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.abs((a - b + np.pi) % (2 * np.pi) - np.pi).max())


@pytest.fixture(scope="module")
def ur5():
    return _load("ur5")


def _generic_ur5_poses(robot, n: int):
    """Poses of configurations away from the UR singularities (shoulder, elbow, wrist)."""
    rng = np.random.default_rng(20)
    out = []
    while len(out) < n:
        theta = rng.uniform(-np.pi, np.pi, 6)
        if abs(np.sin(theta[2])) < 0.3 or abs(np.sin(theta[4])) < 0.3:
            continue
        out.append((theta, robot.tip_placement(theta)))
    return out


def test_the_closed_form_reproduces_the_forward_kinematics(ur5):
    ur = URKinematics(ur5)
    assert (ur.d1, ur.a2, ur.a3, ur.d4, ur.d5, ur.d6) == pytest.approx(
        (0.089159, -0.425, -0.39225, 0.10915, 0.09465, 0.0823), abs=1e-12)
    rng = np.random.default_rng(3)
    for _ in range(20):
        theta = rng.uniform(-2 * np.pi, 2 * np.pi, 6)
        # the URDF writes π/2 to 9 digits: the two chains agree to ~1e-11
        assert np.abs(ur.fk(theta) - ur5.tip_placement(theta).homogeneous).max() < 1e-9
    for theta, M in _generic_ur5_poses(ur5, 5):
        sols = ur.ik(M.homogeneous)
        assert len(sols) == 8
        for s in sols:
            assert np.abs(ur.fk(s) - M.homogeneous).max() < 1e-9
        assert min(_wrapped_distance(s, theta) for s in sols) < 1e-8
        # 8 distinct branches
        assert min(_wrapped_distance(a, b) for i, a in enumerate(sols) for b in sols[i + 1:]) \
            > 1e-3


def test_ur5_all_solutions_are_the_8_closed_form_branches(ur5):
    ur = URKinematics(ur5)
    for _, M in _generic_ur5_poses(ur5, 4):
        closed = ur.ik(M.homogeneous)
        sols = sp.inverse_kinematics(ur5, M, all_solutions=True)
        assert isinstance(sols, tuple) and len(sols) == 8
        matched = set()
        for s in sols:
            assert np.abs(_log6_error(ur5, s.q, M)).max() <= TOL
            assert _inside(ur5, s.q)
            # the ±2π joints are returned at their angle nearest 0
            assert np.all(np.abs(s.q[[0, 1, 3, 4, 5]]) <= np.pi + 1e-12)
            dist = [_wrapped_distance(s.q, c) for c in closed]
            k = int(np.argmin(dist))
            # the closed form sits on the DH chain (π/2 to 9 digits in the URDF): ~1e-11
            assert dist[k] < 1e-8, dist
            matched.add(k)
        assert matched == set(range(8))
        again = sp.inverse_kinematics(ur5, M, all_solutions=True)
        assert all(np.array_equal(a.q, b.q) for a, b in zip(sols, again, strict=True))
        keys = [tuple(np.round(s.q, 9)) for s in sols]
        assert keys == sorted(keys)


def test_a_warm_start_stays_on_its_branch(ur5):
    ur = URKinematics(ur5)
    (_, M), = _generic_ur5_poses(ur5, 1)
    for branch in ur.ik(M.homogeneous):
        seed = branch + 0.05  # near the branch
        sol = sp.inverse_kinematics(ur5, M, q_seed=seed, starts=0)
        assert _wrapped_distance(sol.q, branch) < 1e-8
        assert sol.iterations <= 10


@pytest.mark.parametrize("name", ["ur5", "panda", "kinova", "industrial-6r"])
def test_pose_error_at_convergence(name):
    robot = _load(name)
    rng = np.random.default_rng(7)
    for _ in range(3):
        q_goal = robot.random_configuration(rng)
        M = robot.tip_placement(q_goal)
        sol = sp.inverse_kinematics(robot, M)
        e = _log6_error(robot, sol.q, M)
        assert np.abs(e).max() <= TOL
        assert np.allclose(sol.pose_error, e, rtol=0, atol=1e-13)
        assert sol.q.shape == (robot.nq,) and _inside(robot, sol.q)
        assert sol.iterations >= 1
        assert np.isfinite(sol.condition_number) and sol.condition_number >= 1
        summary = sol.summary()
        assert set(summary) == {"q", "pose_error", "pose_error_max", "iterations",
                                "condition_number"}
        assert summary["pose_error_max"] <= TOL and len(summary["q"]) == robot.nq
        # a (4, 4) matrix is the same pose
        same = sp.inverse_kinematics(robot, M.homogeneous)
        assert np.array_equal(same.q, sol.q)
    with pytest.raises(AttributeError):
        sol.q = sol.q  # frozen


def test_continuous_joints_stay_on_their_circle_and_are_distinct_modulo_2pi():
    robot = _load("kinova")
    M = robot.tip_placement(robot.configuration_from_theta([0.4, 2.5, 1.6, -1.9, 1.2, 0.7]))
    sols = sp.inverse_kinematics(robot, M, all_solutions=True)
    assert len(sols) >= 2
    for s in sols:
        for j in robot.joints:
            if j.nq == 2:
                assert np.hypot(*s.q[j.idx_q:j.idx_q + 2]) == pytest.approx(1.0, abs=1e-12)
        assert np.abs(_log6_error(robot, s.q, M)).max() <= TOL
    for i, a in enumerate(sols):
        for b in sols[i + 1:]:
            d = pin.difference(robot.model, a.q, b.q)
            assert np.abs((d + np.pi) % (2 * np.pi) - np.pi).max() > 1e-6


def test_a_redundant_arm_returns_one_solution_near_its_seed():
    robot = _load("panda")
    q_goal = robot.q0 + np.array([0.1, 0.1, -0.1, 0.2, 0.1, -0.1, 0.2])
    M = robot.tip_placement(q_goal)
    sol = sp.inverse_kinematics(robot, M)
    assert np.abs(_log6_error(robot, sol.q, M)).max() <= TOL
    assert np.linalg.norm(sol.q - robot.q0) < 1.0


# -- joint limits ---------------------------------------------------------------------------

def _tight_ur5(ur5, half: float = 0.4) -> sp.Robot:
    model = ur5.model.copy()
    model.lowerPositionLimit = ur5.q0 - half
    model.upperPositionLimit = ur5.q0 + half
    return sp.Robot("ur5-tight", model, ur5.tip, q0=ur5.q0)


def test_tight_limits_are_respected(ur5):
    robot = _tight_ur5(ur5)
    lo, hi = robot.angle_limits()
    assert np.allclose(hi - lo, 0.8)
    rng = np.random.default_rng(11)
    for _ in range(5):
        q_goal = rng.uniform(lo, hi)
        M = robot.tip_placement(q_goal)
        for sol in (sp.inverse_kinematics(robot, M),
                    *sp.inverse_kinematics(robot, M, all_solutions=True)):
            assert _inside(robot, sol.q)
            assert np.abs(_log6_error(robot, sol.q, M)).max() <= TOL
        # a seed outside the limits is clamped into them
        sol = sp.inverse_kinematics(robot, M, q_seed=q_goal + 1.0)
        assert _inside(robot, sol.q)


def test_a_pose_reachable_only_outside_the_limits_is_an_error(ur5):
    robot = _tight_ur5(ur5)
    lo, hi = robot.angle_limits()
    q_out = ur5.q0 + np.array([0.9, 0.0, 0.0, 0.0, 0.0, 0.0])  # joint 1 beyond its limit
    M = robot.tip_placement(q_out)
    branches = URKinematics(ur5).ik(M.homogeneous)
    for b in branches:  # no branch, modulo 2π, lies inside the tight limits
        shifts = np.stack([b + 2 * np.pi * k for k in (-1, 0, 1)])
        inside = (shifts >= lo[None]) & (shifts <= hi[None])
        assert not inside.any(axis=0).all()
    with pytest.raises(ConvergenceError, match="outside") as info:
        sp.inverse_kinematics(robot, M)
    err = info.value
    assert _inside(robot, err.q)
    assert err.distance[0] > 1e-3
    assert err.residual == pytest.approx(np.abs(_log6_error(robot, err.q, M)).max(), rel=1e-9)


# -- unreachable poses ----------------------------------------------------------------------

def test_an_unreachable_pose_reports_its_distance(ur5):
    M = pin.SE3(np.eye(3), np.array([2.0, 0.0, 0.5]))  # the UR5 reaches ~0.95 m
    with pytest.raises(ConvergenceError) as info:
        sp.inverse_kinematics(ur5, M, starts=8)
    err = info.value
    tip = ur5.tip_placement(err.q)
    dist = np.linalg.norm(tip.translation - M.translation)
    angle = np.linalg.norm(pin.log3(M.rotation.T @ tip.rotation))
    assert err.distance == pytest.approx((dist, angle), rel=1e-12, abs=1e-15)
    assert dist > 2.0 - 1.0  # at least the distance beyond the reach
    assert f"{dist:.6g} m and {angle:.6g} rad" in str(err)
    assert err.residual == pytest.approx(np.abs(_log6_error(ur5, err.q, M)).max(), rel=1e-9)
    assert err.iterations >= 1
    back = pickle.loads(pickle.dumps(err))
    assert back.distance == err.distance and back.residual == err.residual


def test_a_singular_solution_beyond_max_condition_is_refused(ur5):
    M = ur5.tip_placement(ur5.q0)
    with pytest.raises(SingularConfigurationError) as info:
        sp.inverse_kinematics(ur5, M, starts=0, max_condition=1.5)
    assert info.value.limit == 1.5 and info.value.condition_number > 1.5


# -- bad input --------------------------------------------------------------------------------

@pytest.mark.parametrize("pose, match", [
    ([0.1, 0.2, 0.3], "pose must be a pin.SE3 or a \\(4, 4\\)"),
    (np.eye(4)[:3], "pose must be a pin.SE3 or a \\(4, 4\\)"),
    (np.full((4, 4), np.nan), "pose must be finite"),
    (np.diag([2.0, 1.0, 1.0, 1.0]), "pose must be a rigid transformation"),
    (np.diag([-1.0, 1.0, 1.0, 1.0]), "pose must be a rigid transformation"),
    ("tool0", "pose"),
])
def test_bad_poses_are_named(ur5, pose, match):
    with pytest.raises(InvalidInputError, match=match):
        sp.inverse_kinematics(ur5, pose)


@pytest.mark.parametrize("options, match", [
    ({"q_seed": np.zeros(5)}, "q_seed must be a configuration vector of length nq=6"),
    ({"q_seed": [np.nan] * 6}, "q_seed"),
    ({"all_solutions": "yes"}, "all_solutions must be True or False"),
    ({"tol": -1.0}, "tol must be a positive number"),
    ({"max_iter": 0}, "max_iter must be an integer"),
    ({"damping": 0.0}, "damping must be a positive number"),
    ({"starts": -1}, "starts must be an integer >= 0"),
    ({"max_condition": 0.5}, "max_condition must be a number >= 1"),
])
def test_bad_options_are_named(ur5, options, match):
    with pytest.raises(InvalidInputError, match=match):
        sp.inverse_kinematics(ur5, ur5.tip_placement(ur5.q0), **options)


def test_the_top_level_names_are_the_module_s():
    import stiffness_pin.ik as module

    assert sp.inverse_kinematics is module.inverse_kinematics
    assert sp.PoseSolution is module.PoseSolution


# -- the industrial arm -----------------------------------------------------------------------

def test_the_industrial_arm_is_a_checked_realistic_urdf():
    entry = CATALOG["industrial-6r"]
    text = entry.path().read_text(encoding="utf-8")
    check_urdf(text, entry.path().name)
    assert "NOMINAL" in entry.description
    robot = _load("industrial-6r")
    assert robot.nv == 6 and robot.tip == "tool0" and robot.default_space == "se3"
    mass = sum(robot.model.inertias[i].mass for i in range(1, robot.model.njoints))
    assert 150.0 < mass < 250.0  # the moving links of a ~200 kg-class arm (the base aside)
    # reach to the wrist centre: the shoulder offset plus the arm stretched out horizontally
    stretched = robot.configuration_from_theta([0.0, np.pi / 2, -np.pi / 2, 0.0, 0.0, 0.0])
    pin.forwardKinematics(robot.model, robot.data, stretched)
    wrist = robot.data.oMi[5].translation
    assert np.hypot(wrist[0], wrist[1]) == pytest.approx(0.26 + 0.68 + 0.67, abs=1e-12)
    assert robot.data.oMi[2].translation[2] == pytest.approx(0.675)
    # the spherical wrist: the axes of A4, A5 and A6 meet at one point
    q = robot.q0
    pin.forwardKinematics(robot.model, robot.data, q)
    centre = robot.data.oMi[5].translation
    for i in (4, 6):
        M = robot.data.oMi[i]
        axis = M.rotation[:, 0]
        r = centre - M.translation
        assert np.linalg.norm(r - (r @ axis) * axis) < 1e-12
    # a typical machining stiffness: the tip stiffness is of order 1 N/µm
    res = sp.cartesian_stiffness(robot, robot.q0, robot.nominal_stiffness, frame="world_aligned")
    k_trans = 1.0 / np.linalg.eigvalsh(np.linalg.inv(res.K)[:3, :3])
    assert 1e5 < k_trans.min() < 5e6


def test_the_industrial_arm_solves_poses_in_its_limits():
    robot = _load("industrial-6r")
    M = robot.tip_placement(robot.configuration_from_theta([0.3, 0.5, -0.6, 0.4, 1.1, -0.2]))
    sols = sp.inverse_kinematics(robot, M, all_solutions=True)
    assert len(sols) >= 2  # wrist flip at least
    for s in sols:
        assert _inside(robot, s.q) and np.abs(_log6_error(robot, s.q, M)).max() <= TOL


def test_the_industrial_arm_on_the_command_line(capsys):
    assert main(["analyze", "industrial-6r", "--format", "json"]) == 0
    out = capsys.readouterr().out
    assert '"industrial-6r"' in out
    assert main(["robots"]) == 0
    assert any(line.split()[:3] == ["industrial-6r", "6", "tool0"]
               for line in capsys.readouterr().out.splitlines())
