"""The URDF gate reads numbers exactly as urdfdom does, and the model Pinocchio builds is compared
with the gate's reading (issue 25, item 1).

urdfdom reads a number with ``strToDouble`` (``std::istringstream >> double`` in the classic
locale, the whole text consumed) and, on an ``<inertial>`` it cannot read, keeps a partial or
empty one without failing: ``<mass value="2.275 "/>`` on the UR5's forearm gave the sag of a
massless forearm with exit 0. Here every spelling of the issue is either refused naming the
element, or accepted and then built as read; the oracle for "what urdfdom reads" is Pinocchio
itself, built from the raw text without the gate.
"""

from __future__ import annotations

import os
import re

import numpy as np
import pinocchio as pin
import pytest

import stiffness_pin as sp
from stiffness_pin.cli.app import main
from stiffness_pin.robot import resolve_source
from stiffness_pin.urdf import (
    SMALLEST_NUMBER,
    URDF_NUMBER,
    build_pinocchio_model,
    check_built_model,
    check_urdf,
    first_log_error,
)

UR5_PATH = resolve_source("ur5")[1]
UR5 = UR5_PATH.read_text()

#: where a spelling goes: (name, pattern with one group: the text replaced)
SITES = {
    "forearm mass": r'<link name="forearm_link">.*?<mass value="([^"]*)"',
    "forearm ixx": r'<link name="forearm_link">.*?<inertia ixx="([^"]*)"',
    "elbow origin z": r'<joint name="elbow_joint".*?<origin rpy="[^"]*" xyz="0.0 -0.1197 ([^"]*)"',
    "forearm inertial origin z":
        r'<link name="forearm_link">.*?<inertial>.*?<origin rpy="[^"]*" xyz="0.0 0.0 ([^"]*)"',
    "elbow limit upper": r'<joint name="elbow_joint".*?upper="([^"]*)"',
}
#: the spellings of issue 25 item 1 and their neighbours (XML text: entities as written)
SPELLINGS = ["2.275", "2.275 ", " 2.275", "2.275&#10;", "&#10;2.275", "2.275&#9;", "&#9;2.275",
             "2_275", "\uff12.\uff12\uff17\uff15", "2.275\u00a0", "\u00a02.275", "2_5e-1",
             "+2.275", ".5", "5.", "1e3", "1E+3", "0x1A", "inf", "nan", "-inf", "1e400", "1e-400",
             "4.9e-324", "", " ", "1e", ".", "e3", "1,5", "2.275\u2003", "1d3", "0002.5", "-0",
             "2.275\r"]
VECTOR_SITES = ("elbow origin z", "forearm inertial origin z")
ELEMENT = {"forearm mass": "link 'forearm_link' inertial mass",
           "forearm ixx": "link 'forearm_link' inertial inertia ixx",
           "elbow origin z": "joint 'elbow_joint' origin xyz",
           "forearm inertial origin z": "link 'forearm_link' inertial origin xyz",
           "elbow limit upper": "joint 'elbow_joint' limit upper"}


def spelled(site: str, text: str, base: str = UR5) -> str:
    m = re.search(SITES[site], base, re.S)
    return base[:m.start(1)] + text + base[m.end(1):]


def _raw_build(text: str):
    """Pinocchio's model from the raw text, without the gate (urdfdom's dumps silenced), or the
    exception."""
    fd = os.dup(2)
    null = os.open(os.devnull, os.O_WRONLY)
    os.dup2(null, 2)
    try:
        return pin.buildModelFromXML(text)
    except Exception as exc:  # noqa: BLE001 - the oracle reports whatever Pinocchio raised
        return exc
    finally:
        os.dup2(fd, 2)
        os.close(fd)
        os.close(null)


def _built_value(model, site: str) -> float:
    j = model.getJointId("elbow_joint")
    if site == "forearm mass":
        return model.inertias[j].mass
    if site == "forearm ixx":  # about the centre of mass, the forearm's axes are the joint's
        return model.inertias[j].inertia[0, 0]
    if site == "elbow origin z":
        return model.jointPlacements[j].translation[2]
    if site == "forearm inertial origin z":
        return model.inertias[j].lever[2]
    return model.upperPositionLimit[model.joints[j].idx_q]


def _xml_unescape(text: str) -> str:
    return text.replace("&#10;", "\n").replace("&#9;", "\t").replace("&#13;", "\r")


@pytest.mark.parametrize("site", list(SITES))
@pytest.mark.parametrize("spelling", SPELLINGS, ids=[repr(s) for s in SPELLINGS])
def test_every_spelling_is_refused_naming_the_element_or_built_as_read(site, spelling):
    text = spelled(site, spelling)
    token = _xml_unescape(spelling)
    raw = _raw_build(text)
    try:
        model = build_pinocchio_model(text, "F.urdf", check_urdf(text, "F.urdf"))
    except sp.RobotModelError as exc:
        message = str(exc)
        assert "\n" not in message and message.startswith("F.urdf: ")
        assert ELEMENT[site] in message, message
        return
    # accepted: the token is urdfdom's number, and Pinocchio built exactly that value
    if site in VECTOR_SITES:  # the last of three numbers: spaces separate, they are not in it
        pieces = [p for p in token.split(" ") if p]
        assert len(pieces) == 1
        token = pieces[0]
    assert URDF_NUMBER.fullmatch(token), token
    assert not isinstance(raw, Exception)
    expected = float(token.strip(" \t\n\r"))
    # (Pinocchio stores the moments about the centre of mass: round-off of the parallel axis)
    assert _built_value(model, site) == pytest.approx(expected, rel=1e-12, abs=1e-15)
    assert _built_value(raw, site) == _built_value(model, site)


@pytest.mark.parametrize("spelling", SPELLINGS, ids=[repr(s) for s in SPELLINGS])
def test_the_grammar_is_urdfdoms(spelling):
    """The gate's grammar accepts a scalar exactly when urdfdom reads it, apart from its stated
    bounds (subnormals, the magnitude bound): a bad ixx makes urdfdom zero all six moments, so
    iyy tells whether it read the spelling."""
    raw = _raw_build(spelled("forearm ixx", spelling))
    urdfdom_reads = raw.inertias[raw.getJointId("elbow_joint")].inertia[1, 1] > 0.04
    token = _xml_unescape(spelling)
    ours = bool(URDF_NUMBER.fullmatch(token)) and np.isfinite(float(token.strip(" \t\n\r")))
    assert ours == urdfdom_reads, (spelling, ours, urdfdom_reads)


@pytest.mark.parametrize("vector,urdfdom", [
    ("0.0 -0.1197 0.425", True), ("  0.0  -0.1197 0.425 ", True), ("0.0 &#9;-0.1197 0.425", True),
    ("&#10;0.0 -0.1197 0.425", True), ("0.0 \n-0.1197 0.425", True),
    ("0.0&#9;-0.1197 0.425", False), ("0.0\t-0.1197 0.425", False), ("0.0\n-0.1197 0.425", False),
    ("0.0\r\n-0.1197 0.425", False), ("0.0 -0.1197 0.425&#10;", False),
    ("0.0,-0.1197,0.425", False),
    ("0.0 -0.1197", False), ("0.0 -0.1197 0.425 0", False), ("0.0\u00a0-0.1197 0.425", False),
])
def test_vector_separators_are_spaces_only(vector, urdfdom):
    """A vector splits at spaces only; a literal tab or line break inside the attribute is kept
    as tinyxml2 keeps it (not normalised to a space as Python's XML parser would)."""
    text = UR5.replace('xyz="0.0 -0.1197 0.425"', f'xyz="{vector}"')
    assert not isinstance(_raw_build(text), Exception) == urdfdom
    if urdfdom:
        model = build_pinocchio_model(text, "F.urdf")
        j = model.getJointId("elbow_joint")
        assert np.allclose(model.jointPlacements[j].translation, [0, -0.1197, 0.425])
    else:
        with pytest.raises(sp.RobotModelError, match="joint 'elbow_joint' origin xyz"):
            check_urdf(text, "F.urdf")


def test_the_sag_reproducer_fails_instead_of_a_massless_forearm(tmp_path, capfd):
    path = tmp_path / "ur5_space.urdf"
    path.write_text(spelled("forearm mass", "2.275 "))
    argv = ["sag", str(path), "--tip", "tool0", "--joint-stiffness", "1e4", "--gravity"]
    assert main(argv) == 1
    out, err = capfd.readouterr()
    assert out == "" and len(err.strip().splitlines()) == 1
    assert "forearm_link" in err and "mass" in err and "trailing whitespace" in err
    path.write_text(spelled("forearm mass", "2.275"))
    assert main(argv) == 0  # the same file, plainly written: a real sag
    capfd.readouterr()


def test_subnormals_are_refused():
    with pytest.raises(sp.RobotModelError, match="subnormal"):
        check_urdf(spelled("forearm ixx", "1e-310"))
    assert check_urdf(spelled("forearm ixx", "1e-400")).inertials["forearm_link"].inertia[0] == 0
    assert check_urdf(spelled("forearm ixx", repr(SMALLEST_NUMBER)))


# -- what urdfdom would misread: refused before Pinocchio ----------------------------------------

INERTIAL = r'<link name="forearm_link">.*?(<inertial>.*?</inertial>)'
JOINT_TAIL = r'<joint name="elbow_joint".*?(<dynamics [^>]*/>)'
LIMIT = r'<joint name="elbow_joint".*?(<limit [^>]*/>)'
AXIS = r'<joint name="elbow_joint".*?(<axis [^>]*/>)'


def _replace(pattern: str, new: str, text: str = UR5) -> str:
    m = re.search(pattern, text, re.S)
    return text[:m.start(1)] + new + text[m.end(1):]


@pytest.mark.parametrize("pattern,new,words", [
    (INERTIAL, '<inertial><origin xyz="0 0 0.25"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" '
     'iyz="0" izz="1"/></inertial>', ["forearm_link", "needs <mass value"]),
    (INERTIAL, '<inertial><mass/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>'
     '</inertial>', ["forearm_link", "needs <mass value"]),
    (INERTIAL, '<inertial><mass value="2"/></inertial>', ["forearm_link", "needs <inertia"]),
    (INERTIAL, '<inertial><mass value="2"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" izz="1"/>'
     '</inertial>', ["forearm_link", "iyz is missing"]),
    (LIMIT, '<limit lower="-1" upper="1" velocity="3"/>', ["elbow_joint", "effort is missing"]),
    (LIMIT, '<limit lower="-1" upper="1" effort="3"/>', ["elbow_joint", "velocity is missing"]),
    (AXIS, "<axis/>", ["elbow_joint", "without xyz"]),
    (JOINT_TAIL, "<dynamics/>", ["elbow_joint", "dynamics", "damping or friction"]),
    (JOINT_TAIL, '<dynamics damping="0.0 "/>', ["elbow_joint", "dynamics damping"]),
    (JOINT_TAIL, '<calibration rising="1_0"/>', ["elbow_joint", "calibration rising"]),
    (JOINT_TAIL, '<safety_controller k_velocity="1" soft_lower_limit="x"/>',
     ["elbow_joint", "safety_controller soft_lower_limit"]),
    (JOINT_TAIL, "<safety_controller/>", ["elbow_joint", "k_velocity is missing"]),
    (JOINT_TAIL, '<mimic joint="shoulder_lift_joint" multiplier="1_0"/>',
     ["elbow_joint", "mimic multiplier"]),
    (JOINT_TAIL, "<mimic/>", ["elbow_joint", "mimic", "needs joint"]),
])
def test_what_urdfdom_drops_or_refuses_is_refused_naming_the_element(pattern, new, words):
    text = _replace(pattern, new)
    raw = _raw_build(text)
    if pattern == INERTIAL:  # urdfdom kept the model, with an inertial it misread
        assert raw.inertias[raw.getJointId("elbow_joint")].inertia[0, 0] == 0
    elif pattern != AXIS:  # a bad joint element fails the whole model
        assert isinstance(raw, Exception)
    with pytest.raises(sp.RobotModelError) as info:
        check_urdf(text, "F.urdf")
    for w in words:
        assert w in str(info.value), (w, str(info.value))


def test_what_urdfdom_ignores_is_not_refused():
    """urdfdom reads no axis of a fixed joint, no visual number into the model, no quaternion."""
    fixed = UR5.replace('<joint name="ee_fixed_joint" type="fixed">',
                        '<joint name="ee_fixed_joint" type="fixed"><axis xyz="1_0 0 0"/>')
    visual = UR5.replace('<link name="forearm_link">', '<link name="forearm_link"><visual>'
                         '<origin xyz="1 1 1_0"/><geometry><box size="1 1 1"/></geometry>'
                         '</visual>')
    for text in (fixed, visual):
        build_pinocchio_model(text, "F.urdf")


@pytest.mark.parametrize("where", ["joint", "link"])
def test_the_name_universe_is_refused(where, tmp_path, capfd):
    text = UR5.replace('"elbow_joint"', '"universe"') if where == "joint" else \
        UR5.replace('"forearm_link"', '"universe"')
    with pytest.raises(sp.RobotModelError, match=f"{where} 'universe': the name of Pinocchio's"):
        check_urdf(text, "F.urdf")
    path = tmp_path / "universe.urdf"
    path.write_text(text)
    for argv in (["info", str(path), "--tip", "tool0", "--lock", "universe=0.5"],
                 ["analyze", str(path), "--tip", "tool0", "--lock", "wrist_3_joint"]):
        assert main(argv) == 1
        out, err = capfd.readouterr()
        assert out == "" and len(err.strip().splitlines()) == 1 and "'universe'" in err


# -- the differential check: the built model against the reading ----------------------------

def _mismatch(read_text: str, built_text: str):
    tree = check_urdf(read_text, "F.urdf")
    model = _raw_build(built_text)
    with pytest.raises(sp.RobotModelError) as info:
        check_built_model(model, tree, "F.urdf")
    return str(info.value)


def test_differential_check_names_the_element_and_attribute():
    msg = _mismatch(UR5, spelled("forearm mass", "2.5"))
    assert msg.startswith("F.urdf: link 'forearm_link' inertial mass: the check read 2.275")
    assert "inertial origin xyz" in _mismatch(UR5, spelled("forearm inertial origin z", "0.3"))
    assert "inertial inertia" in _mismatch(UR5, spelled("forearm ixx", "0.06"))
    assert "joint 'elbow_joint' origin xyz" in _mismatch(UR5, spelled("elbow origin z", "0.5"))
    assert "joint 'elbow_joint' origin rpy" in _mismatch(
        UR5, UR5.replace('<origin rpy="0.0 0.0 0.0" xyz="0.0 -0.1197 0.425"/>',
                         '<origin rpy="0.0 0.1 0.0" xyz="0.0 -0.1197 0.425"/>'))
    assert "joint 'elbow_joint' limit upper" in _mismatch(UR5, spelled("elbow limit upper", "3"))
    assert "joint 'elbow_joint' limit effort" in _mismatch(
        UR5, _replace(LIMIT, '<limit effort="15.0" lower="-3.14159265359" '
                      'upper="3.14159265359" velocity="3.15"/>'))
    assert "joint 'elbow_joint' axis" in _mismatch(UR5, _replace(AXIS, '<axis xyz="0 0 1"/>'))


def test_differential_check_of_a_link_behind_a_fixed_joint():
    """ee_link hangs on a fixed joint: Pinocchio merges its inertia into wrist_3_joint's body and
    keeps it on the fixed joint's frame; both are compared."""
    heavy = UR5.replace('<link name="ee_link">', '<link name="ee_link"><inertial><mass value="3"/>'
                        '<origin xyz="0.1 0 0"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" '
                        'izz="1"/></inertial>')
    build_pinocchio_model(heavy, "F.urdf")  # read and built alike
    assert "link 'ee_link' inertial mass" in _mismatch(heavy, heavy.replace('value="3"',
                                                                            'value="4"'))
    assert "link 'wrist_3_link' inertial mass" not in _mismatch(heavy, UR5)


def test_a_model_pinocchio_cannot_build_names_the_first_element():
    """The gate bypassed (a tree read from the good text): urdfdom's log names the joint."""
    bad = spelled("elbow origin z", "2_5")
    with pytest.raises(sp.RobotModelError) as info:
        build_pinocchio_model(bad, "F.urdf", check_urdf(UR5, "F.urdf"))
    msg = str(info.value)
    assert msg.startswith("F.urdf: Pinocchio cannot build the model: joint 'elbow_joint': ")
    assert "2_5" in msg and "valid URDF model" not in msg and "\n" not in msg


def test_first_log_error_reads_urdfdoms_log():
    log = ("Error:   Unable to parse component [2_5] to a double (while parsing a vector value)\n"
           "         at line 105 in /project/urdfdom/urdf_parser/src/pose.cpp\n"
           "Error:   Malformed parent origin element for joint [elbow_joint]\n"
           "         at line 508 in /project/urdfdom/urdf_parser/src/joint.cpp\n"
           "Error:   joint xml is not initialized correctly\n")
    assert first_log_error(log) == ("joint 'elbow_joint': Unable to parse component [2_5] to a "
                                     "double (while parsing a vector value)")
    assert first_log_error("") is None
    assert first_log_error("Error: joint xml is not initialized correctly\n") is None


def test_every_example_robot_data_file_is_built_as_read():
    """The differential check passes on every file the gate accepts (the corpus users load)."""
    import glob

    root = resolve_source("ur5")[1].parents[2]
    checked = 0
    for path in sorted(glob.glob(str(root / "**" / "*.urdf"), recursive=True)):
        text = open(path, encoding="utf-8").read()
        try:
            tree = check_urdf(text, path)
        except sp.RobotModelError:
            continue  # no movable joint, no link: refused before Pinocchio
        build_pinocchio_model(text, path, tree)
        checked += 1
    assert checked >= 60


def test_the_environment_bounds_take_ascii_digits_only(monkeypatch):
    for bad in ("1_0", "\uff11\uff10", "1e2", "-3"):
        monkeypatch.setenv("STIFFNESS_PIN_MAX_JOINTS", bad)
        with pytest.raises(sp.RobotModelError, match="positive integer"):
            check_urdf(UR5)
    monkeypatch.setenv("STIFFNESS_PIN_MAX_JOINTS", " 12 ")
    assert check_urdf(UR5)
