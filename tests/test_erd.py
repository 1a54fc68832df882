"""Every URDF example-robot-data ships, by its ``erd:`` name: info, robots --all, load_robot.

The expectations are computed independently of the package: the movable joints and the leaf
links come from the XML read with ElementTree, the joints on each chain from Pinocchio's own
model (``model.supports``). ``info`` runs in-process (one Python start-up for the 69 files: about
3 s on the 2-core machine instead of about a minute in subprocesses).
"""

from __future__ import annotations

import contextlib
import functools
import io
import json
import shlex
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin
import pytest

import stiffness_pin as sp
from stiffness_pin.cli.app import main
from stiffness_pin.robot_catalog import CATALOG, erd_robot, example_robot_data_dir

MOVABLE = {"revolute", "continuous", "prismatic", "planar", "floating"}
INFO_KEYS = {"robot", "source", "tip", "nq", "nv", "default_space", "joints", "locked", "q0",
             "theta0", "nominal_stiffness", "nominal_stiffness_units", "tip_position_q0",
             "tip_rotation_q0", "units", "root", "candidate_tips", "q0_source"}
ERD_ROW_KEYS = {"name", "joints", "root", "tip", "candidate_tips", "catalog", "source", "path",
                "error"}
NAMES = [e.name for e in sp.erd_robots()]


def run(*argv: str) -> tuple[int, str, str]:
    """``stiffness-pin ARGV`` in-process: (exit code, stdout, stderr)."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(list(argv))
    return code, out.getvalue(), err.getvalue()


@functools.cache
def xml_facts(name: str) -> dict:
    """Movable joints, leaf links and link count of the file, from the XML alone."""
    root = ET.parse(erd_robot(name).path()).getroot()
    links = [el.get("name") for el in root.findall("link")]
    joints = root.findall("joint")
    parents = {j.find("parent").get("link") for j in joints}
    movable = [j.get("name") for j in joints if j.get("type") in MOVABLE]
    return {"links": links, "movable": movable, "leaves": [lk for lk in links if lk not in parents]}


@functools.cache
def info_json(name: str) -> tuple[int, dict | None, str]:
    code, out, err = run("info", name, "--format", "json")
    return code, (json.loads(out) if code == 0 else None), err


def chain_counts(name: str) -> dict[str, int]:
    """Leaf link -> movable joints between the root and it, from Pinocchio's supports."""
    model = pin.buildModelFromUrdf(str(erd_robot(name).path()))
    out = {}
    for leaf in xml_facts(name)["leaves"]:
        fid = next(i for i, f in enumerate(model.frames)
                   if f.name == leaf and f.type == pin.FrameType.BODY)
        support = model.supports[model.frames[fid].parentJoint]
        n = sum(1 for j in support[1:] if model.joints[j].nv > 0)
        if n:
            out[leaf] = n
    return out


def test_the_names_cover_every_shipped_file():
    root = example_robot_data_dir()
    files = sorted(p.relative_to(root).as_posix() for p in root.rglob("*.urdf"))
    assert sorted(erd_robot(n).relative for n in NAMES) == files
    assert len(set(NAMES)) == len(NAMES) == len(files)
    assert "erd:talos/talos_left_arm" in NAMES and "erd:ur/ur5_robot" in NAMES


@pytest.mark.parametrize("name", NAMES)
def test_info_on_every_shipped_urdf(name):
    code, info, err = info_json(name)
    facts = xml_facts(name)
    if not facts["movable"]:
        # a clean refusal: one line naming the file and the reason, exit 1, no traceback
        assert code == 1 and err.count("\n") == 1 and "Traceback" not in err
        assert ("no movable joint" in err) or ("defines no <link>" in err), err
        return
    assert code == 0, err
    assert set(info) == INFO_KEYS
    expected = chain_counts(name)
    assert {t["name"]: t["movable_joints"] for t in info["candidate_tips"]} == expected
    if len(expected) > 1:  # a branched tree: the whole model, no tip
        assert info["tip"] is None and info["tip_position_q0"] is None
        assert [j["name"] for j in info["joints"]] == [
            n for n in pin.buildModelFromUrdf(str(erd_robot(name).path())).names[1:]
            if n in facts["movable"]]
        assert info["locked"] == {} and len(info["q0"]) == info["nq"]
    else:  # a chain: today's view, the only candidate is the tip
        assert info["tip"] == next(iter(expected))
        assert len(info["joints"]) == expected[info["tip"]]
    assert all(j["lower"] is None or j["upper"] is None or j["lower"] <= j["upper"]
               for j in info["joints"])


@pytest.mark.parametrize("name", NAMES)
def test_info_with_the_longest_chain_as_tip(name):
    counts = chain_counts(name) if xml_facts(name)["movable"] else {}
    if not counts:
        pytest.skip("no movable joint")
    tip = max(counts, key=counts.get)
    code, out, err = run("info", name, "--tip", tip, "--format", "json")
    assert code == 0, err
    info = json.loads(out)
    # the joints off the chain are locked: the analysis sees exactly the chain's joints
    assert info["tip"] == tip and len(info["joints"]) == counts[tip]
    assert len(info["locked"]) == len(xml_facts(name)["movable"]) - counts[tip]


def test_branched_info_text_gives_a_command_that_runs():
    code, out, err = run("info", "erd:talos/talos_left_arm")
    assert code == 0, err
    assert "branched: 5 candidate tips, no --tip given" in out
    tips = chain_counts("erd:talos/talos_left_arm")
    for name, n in tips.items():
        assert any(line.split() == [name, str(n)] for line in out.splitlines())
    command = next(line.strip() for line in out.splitlines()
                   if line.strip().startswith("stiffness-pin analyze"))
    argv = shlex.split(command)[1:]
    # the gripper's frame, its joint off the chain (locked), not the longest chain's leaf
    assert argv[:4] == ["analyze", "erd:talos/talos_left_arm", "--tip", "gripper_left_base_link"]
    code, out, err = run(*argv, "--format", "json")
    assert code == 0, err
    report = json.loads(out)
    assert report["tip"] == "gripper_left_base_link" and "gripper_left_joint" in report["locked"]


def test_branched_tree_without_tip_names_the_candidates_in_one_line():
    with pytest.raises(sp.RobotModelError) as exc:
        sp.load_robot("erd:solo/solo12")
    msg = str(exc.value)
    assert "\n" not in msg and "tip=" not in msg and "choose one with --tip NAME" in msg
    assert msg.endswith("FL_FOOT (3), FR_FOOT (3), HL_FOOT (3), HR_FOOT (3))")
    for argv in (["analyze", "erd:solo/solo12", "--joint-stiffness", "100"],
                 ["map", "erd:solo/solo12", "-n", "3", "--joint-stiffness", "100"],
                 ["loop", "erd:solo/solo12", "--joint-stiffness", "100"]):
        code, out, err = run(*argv)
        assert code == 1 and out == "", argv
        assert err.count("\n") == 1 and "--tip NAME" in err and "tip=" not in err, err
        assert "HR_FOOT (3)" in err
    code, _, err = run("info", "erd:solo/solo12", "--lock", "FL_HFE")
    assert code == 2 and "give --tip too" in err


def test_load_robot_by_erd_name_is_the_same_file():
    ur5 = sp.load_robot("ur5")
    for name in ("erd:ur/ur5_robot", "erd:ur_description/urdf/ur5_robot.urdf"):
        r = sp.load_robot(name, tip="tool0")
        assert r.source == ur5.source and r.joint_names == ur5.joint_names
        # the same URDF: the same product of SE(3), bit for bit
        assert np.array_equal(r.tip_position(ur5.q0), ur5.tip_position(ur5.q0))
    arm = sp.load_robot("erd:talos/talos_left_arm", tip="arm_left_7_link")
    # the gripper joint hangs off the chain to arm_left_7_link: locked at its neutral value
    assert arm.name == "talos_left_arm" and arm.nv == 6
    assert arm.locked == {"gripper_left_joint": 0.0}
    with pytest.raises(sp.RobotModelError, match="did you mean erd:talos/talos_left_arm"):
        sp.load_robot("erd:talos/talos_left")
    with pytest.raises(sp.RobotModelError, match="path; did you mean erd:talos/talos_left_arm"):
        sp.load_robot("talos_left_arm")  # a file stem without erd:
    tree = sp.load_tree("erd:talos/talos_left_arm")
    assert tree.tip is None and tree.root == "arm_left_1_link" and len(tree.movable_joints) == 7
    assert sp.load_tree("panda").tip == CATALOG["panda"].tip


def test_robots_all_lists_every_file_and_keeps_the_catalog_default():
    code, out, err = run("robots", "--all", "--format", "json")
    assert code == 0, err
    rows = json.loads(out)["robots"]
    assert [r["name"] for r in rows] == NAMES
    assert all(set(r) == ERD_ROW_KEYS for r in rows)
    for r in rows:
        facts = xml_facts(r["name"])
        if r["error"] is None:
            assert r["joints"] == len(facts["movable"])
            assert {t["name"] for t in r["candidate_tips"]} <= set(facts["leaves"])
        else:
            assert not facts["movable"] and r["joints"] == 0
    aliases = {r["catalog"]: r["source"] for r in rows if r["catalog"]}
    assert aliases == {e.name: "example-robot-data:" + e.source.removeprefix("erd:")
                       for e in CATALOG.values() if e.source.startswith("erd:")}
    code, out, _ = run("robots", "--all")
    lines = out.splitlines()
    assert lines[0].split() == ["name", "joints", "root", "catalog", "tips"]
    assert any(line.split()[:5] == ["erd:ur/ur5_robot", "6", "world", "ur5", "2:"]
               for line in lines)
    code, out, _ = run("robots")
    assert code == 0 and len(out.splitlines()) == 1 + len(sp.catalog())


def test_what_example_robot_data_needs_of_the_loader():
    """icub writes principal moments of -2⁻⁶⁴ kg·m² (round-off of 0) and tiago_dual has 101
    movable joints: both load; a real negative moment is still refused."""
    from stiffness_pin.urdf import INERTIA_ROUNDOFF, MAX_JOINTS, check_urdf

    assert len(sp.load_tree("erd:tiago/tiago_dual").movable_joints) == 101 <= MAX_JOINTS
    text = ('<robot name="r"><link name="a"/><link name="b"><inertial><mass value="1"/>'
            '<inertia ixx="{}" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>'
            '<joint name="j" type="continuous"><parent link="a"/><child link="b"/></joint></robot>')
    assert check_urdf(text.format(-5.42101e-20)).root == "a"
    with pytest.raises(sp.RobotModelError, match="ixx: a moment of inertia must be non-negative"):
        check_urdf(text.format(-10 * INERTIA_ROUNDOFF))


# -- issue 22 item 8: the suggested tip is the arm's flange or gripper frame --------------------

@pytest.mark.parametrize(("name", "tip", "locked_finger"), [
    ("erd:baxter/baxter", "left_gripper", "l_gripper_l_finger_joint"),  # not a finger tip
    ("erd:talos/talos_full_v2", "gripper_left_base_link", "gripper_left_joint"),
    ("erd:pr2/pr2", "r_gripper_led_frame", "r_gripper_l_finger_joint"),
    ("erd:tiago/tiago", "hand_tool_link", "hand_index_joint"),
])
def test_info_suggests_the_arms_gripper_frame_with_the_fingers_locked(name, tip, locked_finger):
    code, out, err = run("info", name)
    assert code == 0, err
    command = next(line.strip() for line in out.splitlines()
                   if line.strip().startswith("stiffness-pin analyze"))
    argv = shlex.split(command)[1:]
    assert argv[argv.index("--tip") + 1] == tip
    code, out, err = run("info", name, "--tip", tip, "--format", "json")
    assert code == 0, err
    info = json.loads(out)
    kinds = {j["name"]: j["kind"] for j in info["joints"]}
    # the fingers are off the chain and locked; the arm's joints stay (none prismatic at the end)
    assert locked_finger in info["locked"] and locked_finger not in kinds
    assert list(kinds.values())[-1] != "prismatic" and len(kinds) >= 6


def test_a_hands_finger_stays_the_suggestion():
    code, out, _ = run("info", "erd:allegro_hand/allegro_right_hand")
    assert code == 0 and "--tip link_3.0_tip" in out
