"""Loading robots: the catalog, URDF paths, locking, tips, configurations, and bad files."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from support import robot

import stiffness_pin as sp
from stiffness_pin.robot_catalog import CATALOG, project_robots_dir

# built-in robots the README lists (its "What it computes" section), the two-link arm of Sec. VI-A
REQUIRED = {"ur3", "ur5", "ur10", "panda", "kinova", "xarm7", "z1", "twodofs", "two-link"}


def test_catalog_lists_the_required_arms():
    names = [e.name for e in sp.catalog()]
    assert REQUIRED <= set(names)
    assert len([n for n in names if n != "two-link"]) >= 8
    for e in sp.catalog():
        assert e.path().is_file(), e.name
        assert e.dof == len(e.angles0) == len(e.nominal_stiffness)


@pytest.mark.parametrize("name", list(CATALOG))
def test_every_catalog_robot_loads_with_a_non_singular_q0(name):
    r = robot(name)
    entry = CATALOG[name]
    assert r.name == name and r.tip == entry.tip
    assert r.model.frames[r.tip_id].name == entry.tip
    assert r.nv == entry.dof and len(r.joint_names) == r.nv
    assert r.q0.shape == (r.nq,)
    frame = "body" if entry.space == "se3" else "world_aligned"
    J = sp.task_jacobian(r, r.q0, frame, entry.space)
    s = np.linalg.svd(J, compute_uv=False)
    # full rank min(m, n) with a comfortable margin: q0 is far from singularities
    assert s[-1] / s[0] > 1e-2, f"{name}: cond(J(q0)) = {s[0] / s[-1]:.3g}"
    lo, hi = r.angle_limits()
    theta = r.angles_from_configuration(r.q0)
    assert np.all(theta >= lo - 1e-12) and np.all(theta <= hi + 1e-12)


def test_panda_fingers_are_locked():
    r = robot("panda")
    assert r.nv == 7 and set(r.locked) == {"panda_finger_joint1", "panda_finger_joint2"}
    assert all("finger" not in n for n in r.joint_names)


def test_kinova_has_continuous_joints():
    r = robot("kinova")
    assert (r.nq, r.nv) == (9, 6)
    theta = np.array([0.3, 2.9, 1.3, -2.07, 1.4, 0.0])  # any angles inside the limits
    q = r.configuration_from_angles(theta)
    assert q.shape == (9,)
    # (cos, sin) and back by atan2: a few roundings of O(1) numbers
    assert np.allclose(r.angles_from_configuration(q), theta, rtol=0, atol=1e-15)
    # a continuous joint stores (cos θ, sin θ)
    j1 = r.joints[0]
    assert j1.nq == 2 and np.allclose(q[j1.idx_q:j1.idx_q + 2], [np.cos(0.3), np.sin(0.3)],
                                      rtol=0, atol=1e-15)
    with pytest.raises(sp.InvalidInputError, match="nq=9.*continuous joints"):
        r.check_configuration(theta)


def test_random_configurations_respect_limits(rng):
    for name in ("ur5", "panda", "kinova", "z1"):
        r = robot(name)
        lo, hi = r.angle_limits()
        for _ in range(20):
            theta = r.angles_from_configuration(r.random_configuration(rng))
            finite = np.isfinite(lo)
            assert np.all(theta[finite] >= lo[finite] - 1e-12)
            assert np.all(theta[finite] <= hi[finite] + 1e-12)


def test_load_from_path_and_default_tip():
    path = project_robots_dir() / "two_link.urdf"
    r = sp.load_robot(path)
    assert r.tip == "tip" and r.nv == 2 and r.name == "two_link"
    # stretched along x: l1 + l2 = 0.29 + 0.23 m (Sec. VI-A)
    assert np.allclose(r.tip_position(np.zeros(2)), [0.52, 0.0, 0.0], rtol=0, atol=1e-15)


def test_custom_tip_and_lock_on_a_catalog_robot():
    r = sp.load_robot("ur5", tip="wrist_3_link", lock=["shoulder_pan_joint"])
    assert r.nv == 5 and "shoulder_pan_joint" not in r.joint_names
    # the catalog q0 and nominal stiffness of the remaining joints are kept
    full = robot("ur5")
    assert np.array_equal(r.q0, full.q0[1:])
    assert np.array_equal(r.nominal_stiffness, full.nominal_stiffness[1:])
    locked = sp.load_robot("ur5", lock={"elbow_joint": 1.0})  # any angle
    assert locked.locked == {"elbow_joint": 1.0}
    tip = locked.tip_position(locked.q0)
    q = full.q0.copy()
    q[2] = 1.0
    # the locked joint becomes a fixed placement: the same product of SE(3) up to rounding
    assert np.allclose(tip, full.tip_position(q), rtol=0, atol=1e-14)


# --- bad robot descriptions --------------------------------------------------------------------

LINK = '<link name="{}"/>'
REV = ('<joint name="{n}" type="revolute"><parent link="{p}"/><child link="{c}"/>'
       '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>')


def _urdf(body: str) -> str:
    return f'<?xml version="1.0"?><robot name="bad">{body}</robot>'


def _chain(extra: str = "") -> str:
    return _urdf(LINK.format("a") + LINK.format("b") + REV.format(n="j1", p="a", c="b") + extra)


BAD = {
    "empty": ("", "empty"),
    "not_xml": ("this is not xml <robot", "not valid XML"),
    "not_urdf": ("<sdf><model/></sdf>", "not a URDF"),
    "no_links": (_urdf(""), "no <link>"),
    "no_movable": (_urdf(LINK.format("a") + LINK.format("b") + '<joint name="j" type="fixed">'
                         '<parent link="a"/><child link="b"/></joint>'), "no movable joint"),
    "floating": (_urdf(LINK.format("a") + LINK.format("b") + '<joint name="j" type="floating">'
                       '<parent link="a"/><child link="b"/></joint>'), "floating"),
    "unknown_link": (_urdf(LINK.format("a") + REV.format(n="j1", p="a", c="ghost")),
                     "child link 'ghost' is not defined"),
    "duplicate_link": (_chain(LINK.format("b")), "link 'b' is defined twice"),
    "two_parents": (_chain(LINK.format("c") + REV.format(n="j2", p="c", c="b")),
                    "already has parent joint"),
    "loop": (_urdf(LINK.format("a") + LINK.format("b") + REV.format(n="j1", p="a", c="b")
                   + REV.format(n="j2", p="b", c="a")), "cycle"),
    "detached_cycle": (_urdf("".join(LINK.format(x) for x in "abcd")
                             + REV.format(n="j1", p="a", c="b") + REV.format(n="j2", p="c", c="d")
                             + REV.format(n="j3", p="d", c="c")), "cycle unreachable"),
    "two_roots": (_urdf(LINK.format("a") + LINK.format("b") + LINK.format("x")
                        + REV.format(n="j1", p="a", c="b")), "several root links"),
    "zero_axis": (_chain().replace('xyz="0 0 1"', 'xyz="0 0 0"'),
                  r"axis \(0.0, 0.0, 0.0\) is zero"),
    "bad_origin": (_chain().replace("<axis", '<origin xyz="0 a 0"/><axis'), "origin xyz"),
    "nan_axis": (_chain().replace('xyz="0 0 1"', 'xyz="0 nan 1"'), "finite"),
    "inverted_limits": (_chain().replace('lower="-1" upper="1"', 'lower="1" upper="-1"'),
                        "exceeds upper"),
    "no_limit": (_chain().replace('<limit lower="-1" upper="1" effort="1" velocity="1"/>', ""),
                 "needs a <limit>"),
    "unknown_type": (_chain().replace('type="revolute"', 'type="hinge"'), "unknown type 'hinge'"),
    "no_name": (_urdf('<link/>'), "has no name"),
}


@pytest.mark.parametrize("case", list(BAD))
def test_bad_urdf_is_refused_with_a_clear_message(case, tmp_path, capfd):
    text, message = BAD[case]
    path = tmp_path / f"{case}.urdf"
    path.write_text(text)
    with pytest.raises(sp.RobotModelError, match=message) as info:
        sp.load_robot(path)
    assert str(path) in str(info.value)
    assert "\n" not in str(info.value)
    out, err = capfd.readouterr()
    assert out == "" and err == ""  # no parser dump on the terminal


def test_missing_file_and_directory(tmp_path):
    with pytest.raises(sp.RobotModelError, match="no such file"):
        sp.load_robot(tmp_path / "nothing.urdf")
    with pytest.raises(sp.RobotModelError, match="is a directory"):
        sp.load_robot(str(tmp_path) + "/")


def test_unknown_catalog_name():
    with pytest.raises(sp.RobotModelError, match="unknown robot 'ur6'.*ur5"):
        sp.load_robot("ur6")


def test_unknown_tip_and_lock(tmp_path):
    with pytest.raises(sp.RobotModelError, match="unknown tip 'hand'"):
        sp.load_robot("ur5", tip="hand")
    with pytest.raises(sp.RobotModelError, match="cannot lock 'elbow'.*movable joints"):
        sp.load_robot("ur5", lock=["elbow"])
    path = tmp_path / "chain.urdf"
    path.write_text(_chain())
    with pytest.raises(sp.RobotModelError, match="no movable joint left"):
        sp.load_robot(path, lock=["j1"])


def test_several_chains_need_a_tip(tmp_path):
    text = _urdf(LINK.format("a") + LINK.format("b") + LINK.format("c")
                 + REV.format(n="j1", p="a", c="b") + REV.format(n="j2", p="a", c="c"))
    path = tmp_path / "fork.urdf"
    path.write_text(text)
    with pytest.raises(sp.RobotModelError,
                       match=r"2 candidate tips: choose one with --tip NAME .*"
                             r": b \(1\), c \(1\)\)$"):
        sp.load_robot(path)
    r = sp.load_robot(path, tip="c")
    # the other branch is off the chain to the tip: locked, the analysis follows a → c
    assert r.joint_names == ["j2"] and r.locked == {"j1": 0.0}


def test_branch_off_the_chain_is_locked_automatically():
    r = sp.load_robot("panda")
    full = pin.buildModelFromUrdf(str(CATALOG["panda"].path()))
    assert full.nv == 9 and r.nv == 7  # 7 arm joints + 2 finger joints
