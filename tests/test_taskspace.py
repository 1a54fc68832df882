"""Task space (docs/guides/tasks.md): the index at a pose, the dynamic programme of a path, the
deflection of each point, the compensation, the three strategies, the worked example.

The path tests run on a short piece of the worked example's contour (4 points, 6 rotations) on
the UR5 with its spindle TCP; the whole example is recomputed once against the docs page's table.
"""

from __future__ import annotations

import itertools
import re
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import stiffness_pin as sp
from stiffness_pin.errors import ConvergenceError, InvalidInputError
from stiffness_pin.taskspace import (
    joint_steps,
    machining_setup,
    objective,
    path_stiffness,
    plan,
    pose_stiffness,
    read_forces,
    read_poses,
    rectangle_contour,
)
from stiffness_pin.taskspace.path import compensate, loaded_placement

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs" / "guides" / "tasks.md"


@pytest.fixture(scope="module")
def setup():
    s = machining_setup("ur5")
    return s, s.load()


@pytest.fixture(scope="module")
def short_path(setup):
    """Four points of the contour (every 5th), six rotations, compensated."""
    s, arm = setup
    poses, forces = s.path()
    res = path_stiffness(arm, poses[:20:5], arm.nominal_stiffness, forces[:20:5],
                         free_axis="z", samples=6, compensate=True)
    return arm, poses[:20:5], forces[:20:5], res


def _equilibrium(arm, q, force):
    return sp.static_equilibrium(arm, q, arm.nominal_stiffness, np.r_[force, 0, 0, 0],
                                 wrench_frame="world_aligned", frame="world_aligned",
                                 space="se3")


# -- the dynamic programme ------------------------------------------------------------------------

def _brute_force(cost, steps, lam):
    N, S = cost.shape
    best = min(itertools.product(range(S), repeat=N),
               key=lambda seq: objective(seq, cost, steps, lam))
    return np.array(best), objective(best, cost, steps, lam)


def test_the_programme_equals_brute_force_on_random_instances(setup, rng):
    _, arm = setup
    N, S = 4, 6
    for trial in range(5):
        Q = rng.uniform(-2, 2, (N, S, arm.nq))
        cost = rng.uniform(1e-6, 3e-6, (N, S))
        cost[rng.random((N, S)) < 0.2] = np.inf  # infeasible states
        cost[:, 0] = rng.uniform(1e-6, 3e-6, N)  # some sequence is feasible
        steps = joint_steps(arm, Q)
        lam = [0.0, 1e-8, 1e-7, 1e-6, 1e-5][trial]
        index, value = plan(cost, steps, lam)
        best, value_bf = _brute_force(cost, steps, lam)
        assert value == pytest.approx(value_bf, rel=1e-12)
        assert objective(index, cost, steps, lam) == pytest.approx(value, rel=1e-12)


def test_the_programme_equals_brute_force_on_the_path_states(short_path):
    arm, _, _, res = short_path
    mask = res.grid_branch == res.branch
    cost, Q = res.grid_c[:, mask], res.grid_q[:, mask]  # N = 4 points, M = 6 rotations
    assert cost.shape == (4, 6)
    steps = joint_steps(arm, Q)
    best, value_bf = _brute_force(cost, steps, res.smoothness)
    assert res.strategies["planned"].objective == pytest.approx(value_bf, rel=1e-12)
    index, value = plan(cost, steps, res.smoothness)
    assert value == pytest.approx(value_bf, rel=1e-12)
    np.testing.assert_array_equal(res.grid_phi[mask][index], res.strategies["planned"].phi)


def test_joint_steps_are_squared_joint_distances(setup, rng):
    _, arm = setup
    Q = rng.uniform(-1, 1, (3, 2, arm.nq))
    D = joint_steps(arm, Q)
    d = pin.difference(arm.model, Q[0, 1], Q[1, 0])
    assert D[0, 1, 0] == pytest.approx(d @ d)


def test_no_feasible_sequence_is_a_convergence_error():
    cost = np.array([[1.0, np.inf], [np.inf, np.inf]])
    with pytest.raises(ConvergenceError, match="point 1"):
        plan(cost, np.zeros((1, 2, 2)), 0.0)


# -- the path -------------------------------------------------------------------------------------

def test_each_points_deflection_is_the_equilibrium_at_its_q(short_path):
    arm, _, forces, res = short_path
    for s in res.strategies.values():
        assert s.feasible
        for i, q in enumerate(s.q):
            eq = _equilibrium(arm, q, forces[i])
            np.testing.assert_allclose(s.deflection[i], eq.tip_translation, rtol=0, atol=1e-12)
            np.testing.assert_allclose(s.rotation[i], eq.tip_rotation, rtol=0, atol=1e-12)


def test_the_states_reach_the_turned_targets(short_path):
    arm, poses, _, res = short_path
    s = res.strategies["planned"]
    for i, (q, phi) in enumerate(zip(s.q, s.phi, strict=True)):
        target = pin.SE3(poses[i]) * pin.SE3(pin.exp3(np.array([0, 0, phi])), np.zeros(3))
        err = pin.log6(arm.tip_placement(q).actInv(target)).vector
        assert np.abs(err).max() <= 1e-10


def test_compensated_commands_put_the_loaded_tool_on_the_targets(short_path):
    arm, poses, forces, res = short_path
    comp, s = res.compensation, res.strategies["planned"]
    for i in range(len(poses)):
        target = pin.SE3(poses[i]) * pin.SE3(pin.exp3(np.array([0, 0, s.phi[i]])), np.zeros(3))
        # the command re-solved: its configuration reaches the compensated pose unloaded ...
        e_cmd = pin.log6(arm.tip_placement(comp.q[i]).actInv(pin.SE3(comp.poses[i]))).vector
        assert np.abs(e_cmd).max() <= 1e-9
        # ... and its loaded equilibrium puts the tool on the target
        eq = _equilibrium(arm, comp.q[i], forces[i])
        r = pin.log6(loaded_placement(arm, comp.q[i], eq).actInv(target)).vector
        assert np.linalg.norm(r[:3]) <= 1e-6 and np.linalg.norm(r[3:]) <= 1e-6
        # the count is the real one: one iteration fewer does not converge, the same number does
        n = int(comp.iterations[i])
        assert n >= 1  # the uncompensated tool is off by more than the tolerance (below)
        kwargs = {"target": target, "wrench_frame": "world_aligned"}
        with pytest.raises(ConvergenceError):
            compensate(arm, s.q[i], arm.nominal_stiffness, forces[i], max_iter=n - 1, **kwargs)
        assert compensate(arm, s.q[i], arm.nominal_stiffness, forces[i], max_iter=n,
                          **kwargs)[2] == n
        # uncompensated, the tool is off by the deflection
        assert np.linalg.norm(s.deflection[i]) > 1e-4


def test_the_strategies_are_ordered_as_promised(short_path):
    _, _, _, res = short_path
    fixed, point, planned = (res.strategies[n] for n in ("fixed", "pointwise", "planned"))
    assert planned.objective <= fixed.objective * (1 + 1e-12)
    assert planned.objective <= point.objective * (1 + 1e-12)
    assert point.sum_compliance <= fixed.sum_compliance * (1 + 1e-12)
    assert point.sum_compliance <= planned.sum_compliance * (1 + 1e-12)
    assert np.all(fixed.phi == 0.0)
    assert np.all(point.compliance_along_force <= fixed.compliance_along_force * (1 + 1e-12))


def test_the_index_is_the_compliance_along_the_force(short_path):
    arm, _, forces, res = short_path
    s = res.strategies["planned"]
    for i, q in enumerate(s.q):
        C = sp.cartesian_stiffness(arm, q, arm.nominal_stiffness, np.r_[forces[i], 0, 0, 0],
                                   wrench_frame="world_aligned", frame="world_aligned",
                                   space="se3").compliance[:3, :3]
        f = forces[i]
        assert s.compliance_along_force[i] == pytest.approx(f @ C @ f / (f @ f), rel=1e-12)


def test_the_summary_and_points_are_plain(short_path):
    import json

    _, _, _, res = short_path
    text = json.dumps({"summary": res.summary(), "points": res.points()})
    data = json.loads(text)
    assert set(data["summary"]["strategies"]) == {"fixed", "pointwise", "planned"}
    for key in ("max_deflection", "mean_deflection", "max_joint_step"):
        assert key in data["summary"]["strategies"]["planned"]
    p = data["points"][0]
    for key in ("q", "phi", "compliance_along_force", "deflection", "compensated_pose",
                "compensated_q"):
        assert key in p


# -- one pose -------------------------------------------------------------------------------------

def test_pose_candidates_best_first_with_their_equilibria(setup):
    s, arm = setup
    poses, forces = s.path()
    res = pose_stiffness(arm, poses[0], arm.nominal_stiffness, forces[0], free_axis="z",
                         samples=4)
    c = [k.compliance_along_force for k in res.candidates]
    assert c[0] == min(c) and len(c) >= 8
    assert set(np.round(np.degrees([k.phi for k in res.candidates]))) <= {0, 90, 180, -90}
    for k in res.candidates[:3]:
        assert np.abs(k.pose_error).max() <= 1e-10
        eq = _equilibrium(arm, k.q, forces[0])
        np.testing.assert_allclose(k.deflection, eq.tip_translation, rtol=0, atol=1e-12)
    assert res.summary()["solutions"][0]["compliance_along_force"] == c[0]


def test_ties_go_to_the_larger_joint_limit_margin():
    from stiffness_pin.taskspace.pose import PoseCandidate, rank

    def cand(c, margin):
        z = np.zeros(3)
        return PoseCandidate(np.zeros(6), np.zeros(6), 0, 0.0, c, np.eye(3), 1.0, margin, z, z)

    ranked = rank([cand(1e-6, 0.1), cand(1e-6 * (1 + 1e-12), 0.5), cand(2e-6, 3.0)])
    assert ranked[0].joint_limit_margin == 0.5
    assert [r.compliance_along_force for r in ranked[1:]] == [1e-6, 2e-6]


def test_without_a_free_axis_one_rotation(setup):
    s, arm = setup
    poses, forces = s.path()
    res = pose_stiffness(arm, poses[0], arm.nominal_stiffness, forces[0])
    assert {k.phi for k in res.candidates} == {0.0} and res.samples == 1


# -- bad input ------------------------------------------------------------------------------------

def test_bad_loads_poses_and_free_axes(setup):
    s, arm = setup
    poses, forces = s.path()
    K = arm.nominal_stiffness
    with pytest.raises(InvalidInputError, match="force is zero"):
        pose_stiffness(arm, poses[0], K, [0, 0, 0])
    with pytest.raises(InvalidInputError, match="force is zero"):
        path_stiffness(arm, poses[:2], K, [forces[0], [0, 0, 0]], free_axis="z", samples=2)
    with pytest.raises(InvalidInputError, match="wrench_frame"):
        pose_stiffness(arm, poses[0], K, forces[0], wrench_frame="body")
    bad = poses[0].copy()
    bad[:3, :3] *= 1.01
    with pytest.raises(InvalidInputError, match="orthonormal"):
        pose_stiffness(arm, bad, K, forces[0])
    with pytest.raises(InvalidInputError, match="free_axis"):
        pose_stiffness(arm, poses[0], K, forces[0], free_axis="w")


def test_a_free_axis_with_no_redundancy_to_use():
    ur5 = sp.load_robot("ur5")  # tool0: its z axis is wrist 3's axis through the tool point
    M = ur5.tip_placement(ur5.q0)
    with pytest.raises(InvalidInputError, match="wrist_3_joint.*no redundancy to use"):
        pose_stiffness(ur5, M.homogeneous, ur5.nominal_stiffness, [0, 0, -100],
                       free_axis="z", samples=4)
    so101 = sp.load_robot("so101")  # five joints
    with pytest.raises(InvalidInputError, match="no redundancy to use"):
        pose_stiffness(so101, so101.tip_placement(so101.q0).homogeneous,
                       so101.nominal_stiffness, [0, 0, -10], free_axis="z", samples=2)


def test_unreachable_points(setup):
    s, arm = setup
    poses, forces = s.path()
    far = poses[:3].copy()
    far[2, :3, 3] = [3.0, 0.0, 0.3]  # beyond the UR5's reach
    with pytest.raises(ConvergenceError, match="path point 2"):
        path_stiffness(arm, far, arm.nominal_stiffness, forces[:3], free_axis="z", samples=2)
    with pytest.raises(ConvergenceError) as info:
        pose_stiffness(arm, far[2], arm.nominal_stiffness, forces[0])
    assert info.value.residual is not None and info.value.residual > 0.5


# -- files ----------------------------------------------------------------------------------------

def test_pose_files_both_layouts():
    R = pin.rpy.rpyToMatrix(0.1, 0.2, 0.3)
    x, y, z, w = (float(v) for v in pin.Quaternion(R).coeffs())
    a = read_poses(f"x,y,z,qx,qy,qz,qw\n0.5,0,0.3,{x!r},{y!r},{z!r},{w!r}\n")
    b = read_poses("x,y,z,roll,pitch,yaw\n\n# a comment\n0.5,0,0.3,0.1,0.2,0.3\n")
    np.testing.assert_allclose(a, b, atol=1e-15)
    np.testing.assert_allclose(a[0, :3, :3], R, atol=1e-15)


@pytest.mark.parametrize(("text", "match"), [
    ("x,y,z,qx,qy,qz,qw\n0,0,0,0,0,0,2\n", r"line 2 \(row 1\): the quaternion .* not a unit"),
    ("x,y,z,roll,pitch,yaw\n0,0,0,0,0,0\n0,0,0,0,0\n", r"line 3 \(row 2\): expected 6 values"),
    ("x,y,z,roll,pitch,yaw\n0,0,0,0,0,abc\n", r"line 2 \(row 1\): not a number: 'abc'"),
    ("x,y,z,roll,pitch,yaw\n0,0,0,0,0,nan\n", r"line 2 \(row 1\): not a number"),
    ("a,b,c\n1,2,3\n", r"line 1: the header must be"),
    ("x,y,z,roll,pitch,yaw\n", "no data rows"),
    ("", "empty"),
])
def test_bad_pose_files_name_the_row(text, match):
    with pytest.raises(InvalidInputError, match=match):
        read_poses(text, source="p.csv")


def test_force_files():
    F = read_forces("fx,fy,fz\n1,2,3\n4,5,6\n", 2)
    np.testing.assert_array_equal(F, [[1, 2, 3], [4, 5, 6]])
    with pytest.raises(InvalidInputError, match="3 rows for 2"):
        read_forces("fx,fy,fz\n1,2,3\n4,5,6\n1,1,1\n", 2)
    with pytest.raises(InvalidInputError, match=r"line 3 \(row 2\): the force is zero"):
        read_forces("fx,fy,fz\n1,2,3\n0,0,0\n", 2)


# -- the worked example ---------------------------------------------------------------------------

def test_the_contour():
    pts, tan = rectangle_contour((0.5, 0.1, 0.3))
    perimeter = 2 * (0.2 + 0.1) - 8 * 0.01 + 2 * np.pi * 0.01
    assert pts.shape == (round(perimeter / 0.005), 3) == (117, 3)
    gaps = np.linalg.norm(np.diff(np.vstack([pts, pts[:1]]), axis=0), axis=1)
    assert gaps.max() == pytest.approx(perimeter / 117, rel=1e-9)  # the straight pieces
    assert gaps.min() > 0.98 * perimeter / 117  # the chords of the arcs (r = 10 mm)
    np.testing.assert_allclose(pts[:, 0], 0.5)  # on the vertical plane x = 0.5
    np.testing.assert_allclose(np.linalg.norm(tan, axis=1), 1.0)
    assert np.ptp(pts[:, 1]) == pytest.approx(0.2, abs=1e-3)
    assert np.ptp(pts[:, 2]) == pytest.approx(0.1, abs=1e-3)


def _docs_table(robot: str) -> dict:
    """``{strategy: (max mm, mean mm, max joint step rad)}`` of the docs page's table."""
    text = DOCS.read_text(encoding="utf-8")
    rows = re.findall(rf"^\| {re.escape(robot)} \| (\w+) \| ([\d.]+) \| ([\d.]+) \| ([\d.]+) \|",
                      text, re.M)
    return {name: tuple(map(float, vals)) for name, *vals in rows}


@pytest.mark.parametrize("robot", ["ur5", "industrial-6r"])
def test_the_docs_table_is_the_worked_example(robot):
    """The numbers of docs/guides/tasks.md come from this run (the example's settings)."""
    from stiffness_pin.taskspace import machining_example

    table = _docs_table(robot)
    assert set(table) == {"fixed", "pointwise", "planned"}
    _, _, res = machining_example(robot)
    for name, (mx, mean, step) in table.items():
        s = res.strategies[name].summary()
        assert 1e3 * s["max_deflection"] == pytest.approx(mx, abs=0.0011)
        assert 1e3 * s["mean_deflection"] == pytest.approx(mean, abs=0.0011)
        assert s["max_joint_step"] == pytest.approx(step, abs=0.0011)
