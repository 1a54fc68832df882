"""Issue 22 items 3 and 5: the tool offset is rigid unless a ``"tool"`` entry makes it a spring;
the wildcard ``"*"`` gives every link on the chain with a nonzero segment the same spec, and the
zero-length links are reported all at once (rigid under the wildcard, one error when named).

References: the wildcard against the same links named one by one; the zero-length links from
Pinocchio's joint placements (written here, not through the package's chain walk); the rigid
tool against the tool0 stiffness carried rigidly to the tool point; the flexible tool against
the closed-form cantilever compliance of its beam in series.
"""

from __future__ import annotations

import json

import numpy as np
import pinocchio as pin
import pytest
from support import rel, robot, serial_urdf

import stiffness_pin as sp
from stiffness_pin.cli.app import main
from stiffness_pin.equilibrium import MIN_LENGTH, flexible_arm
from stiffness_pin.errors import InvalidInputError
from stiffness_pin.flexible import Beam, hollow_circular_section
from stiffness_pin.robot import build_robot

TUBE = Beam(hollow_circular_section(0.06, 0.05), "aluminium")
TUBE_SPEC = {"section": "hollow:0.06,0.05", "material": "aluminium"}
F_TEST = np.array([10.0, -5.0, -20.0, 0.5, 1.0, -0.3])

#: the ERD robots of the issue (tip: the arm's gripper frame `info` suggests)
ERD = {"pr2": ("erd:pr2/pr2", "r_gripper_led_frame"), "icub": ("erd:icub/icub", "l_gripper")}


def erd(name: str) -> sp.Robot:
    path, tip = ERD[name]
    return sp.load_robot(path, tip=tip)


def child_link(model: pin.Model, joint: int) -> str:
    """The URDF link a joint moves first: the body frame whose parent frame is the joint's."""
    jframe = next(i for i, f in enumerate(model.frames)
                  if f.type == pin.FrameType.JOINT and f.name == model.names[joint])
    return next(f.name for f in model.frames
                if f.type == pin.FrameType.BODY and f.parentFrame == jframe)


def segments_from_joint_placements(r: sp.Robot) -> dict[str, float]:
    """Link (moved by a joint on the chain) → segment length: the next chain joint's placement
    in its parent joint's frame, the tip frame's placement for the last (no tool offset)."""
    model = r.model
    tip = model.frames[r.tip_id]
    chain = [j for j in model.supports[tip.parentJoint] if j > 0]
    out = {}
    for j, k in zip(chain, chain[1:], strict=False):
        out[child_link(model, j)] = float(np.linalg.norm(model.jointPlacements[k].translation))
    out[child_link(model, chain[-1])] = float(np.linalg.norm(tip.placement.translation))
    return out


def run_json(capsys, *argv) -> dict:
    assert main([*argv, "--format", "json"]) == 0
    return json.loads(capsys.readouterr().out)


def write(tmp_path, name: str, content: dict):
    path = tmp_path / f"{name}.json"
    path.write_text(json.dumps(content))
    return str(path)


# -- item 5: the wildcard and the zero-length links ----------------------------------------------

@pytest.mark.parametrize("name", ["ur5", "pr2", "icub"])
def test_wildcard_is_every_nonzero_link_named(name):
    r = robot("ur5") if name == "ur5" else erd(name)
    lengths = segments_from_joint_placements(r)
    zero = [lk for lk, ell in lengths.items() if ell < MIN_LENGTH]
    nonzero = [lk for lk, ell in lengths.items() if ell >= MIN_LENGTH]
    assert (len(zero) > 0) == (name != "ur5")  # PR2, iCub: 3 zero-length links each
    k = r.nominal_stiffness if r.nominal_stiffness is not None else 1e4
    wild = sp.vjm_stiffness(r, r.q0, k, F_TEST, links={"*": TUBE}, gravity=True)
    named = sp.vjm_stiffness(r, r.q0, k, F_TEST, links=dict.fromkeys(nonzero, TUBE),
                             gravity=True)
    # the same augmented model built twice: equal to round-off (1e-12 relative)
    assert rel(wild.K, named.K) < 1e-12
    assert set(wild.links) == set(nonzero)
    assert list(wild.zero_length) == zero and wild.summary()["zero_length"] == zero
    eq = sp.static_equilibrium(r, r.q0, k, F_TEST, links={"*": TUBE}, gravity=True)
    assert eq.zero_length == tuple(zero) and eq.summary()["zero_length"] == zero


def test_named_entries_override_the_wildcard():
    r = robot("ur5")
    stiff = 1e7 * np.eye(6)
    a = sp.vjm_stiffness(r, r.q0, r.nominal_stiffness, links={"*": TUBE, "forearm_link": stiff})
    links = dict.fromkeys(("shoulder_link", "upper_arm_link", "wrist_1_link", "wrist_2_link",
                           "wrist_3_link"), TUBE)
    links["forearm_link"] = stiff
    b = sp.vjm_stiffness(r, r.q0, r.nominal_stiffness, links=links)
    assert rel(a.K, b.K) < 1e-12
    # another name of the body a wildcard link names (tool0 is wrist_3_link's body) overrides it
    c = sp.vjm_stiffness(r, r.q0, r.nominal_stiffness, links={"*": TUBE, "tool0": stiff})
    assert "tool0" in c.links and "wrist_3_link" not in c.links


def test_a_matrix_may_sit_on_a_zero_length_segment_but_not_a_beam():
    r = erd("pr2")
    zero = ["r_shoulder_lift_link", "r_elbow_flex_link", "r_wrist_flex_link"]
    arm = flexible_arm(r, {"*": TUBE, "r_elbow_flex_link": 1e6 * np.eye(6)})
    assert arm.zero_length == ("r_shoulder_lift_link", "r_wrist_flex_link")
    assert "r_elbow_flex_link" in [lk.name for lk in arm.links]
    # every beam named on a zero-length segment in ONE error, in chain order
    with pytest.raises(InvalidInputError) as err:
        flexible_arm(r, {n: TUBE for n in [*reversed(zero), "r_forearm_roll_link"]})
    message = str(err.value)
    assert message.startswith("links: 'r_shoulder_lift_link', 'r_elbow_flex_link', "
                              "'r_wrist_flex_link': zero-length segments")
    assert "r_forearm_roll_link" not in message


def test_cli_wildcard_and_zero_length_list(capsys, tmp_path):
    path, tip = ERD["pr2"]
    wild = write(tmp_path, "wild", {"*": TUBE_SPEC})
    out = run_json(capsys, "analyze", path, "--tip", tip, "--joint-stiffness", "1e4",
                   "--links", wild)
    flexible = out["flexible"]
    assert flexible["zero_length"] == ["r_shoulder_lift_link", "r_elbow_flex_link",
                                       "r_wrist_flex_link"]
    assert flexible["tool"] is None and "*" not in flexible["links"]
    assert len(flexible["links"]) == 5
    r = erd("pr2")
    api = sp.vjm_stiffness(r, r.q0, 1e4, links={"*": TUBE})
    assert rel(np.array(out["results"]["vjm"]["K"]), api.K) < 1e-12
    # named with beams: one line naming all three, exit 2
    named = write(tmp_path, "named", dict.fromkeys(flexible["zero_length"], TUBE_SPEC))
    assert main(["analyze", path, "--tip", tip, "--joint-stiffness", "1e4", "--links",
                 named]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1
    assert all(n in err for n in flexible["zero_length"]) and "zero-length segments" in err


# -- item 3: the tool offset ---------------------------------------------------------------------

TCP = pin.SE3(pin.rpy.rpyToMatrix(0.3, -0.2, 0.5), np.array([0.02, -0.03, 0.2]))


def test_a_tool_offset_is_rigid_by_default():
    # the issue: with a tcp the wrist_3 beam ran to the tool point (0.082 m → 0.282 m); now it
    # ends at tool0 and the tool point's compliance is tool0's carried rigidly:
    # C_tcp = X C_tool0 Xᵀ, X = Ad(tcp⁻¹) the twist map from tool0's frame to the tool frame
    r = robot("ur5")
    rt = sp.load_robot("ur5", tcp=TCP)
    links = {"*": TUBE}
    arm = flexible_arm(rt, links)
    w3 = next(lk for lk in arm.links if lk.name == "wrist_3_link")
    assert w3.length == pytest.approx(0.0823, abs=1e-12) and w3.distal == "tool0"
    assert arm.tool == "rigid" and "tool" not in [lk.name for lk in arm.links]
    k = r.nominal_stiffness
    X = TCP.inverse().action
    C0 = sp.vjm_stiffness(r, r.q0, k, links=links).compliance
    Ct = sp.vjm_stiffness(rt, rt.q0, k, links=links).compliance
    assert rel(Ct, X @ C0 @ X.T) < 1e-10  # two augmented models, one physics: round-off
    eq = sp.static_equilibrium(rt, rt.q0, k, F_TEST, links=links)
    assert eq.tool == "rigid" and eq.summary()["tool"] == "rigid"
    assert sp.vjm_stiffness(r, r.q0, k, links=links).tool is None


def tool_beam_compliance(beam: Beam, ell: float) -> np.ndarray:
    """The cantilever end compliance of a round beam along z of its frame ([v; ω], wrench at
    its end): axial ℓ/EA, torsion ℓ/GJ, bending ℓ³/3EI, ℓ/EI with the couplings
    δx/m_y = θy/f_x = ℓ²/2EI and δy/m_x = θx/f_y = −ℓ²/2EI (right-handed about z)."""
    s, E, G = beam.section, beam.E, beam.G
    EI = E * s.i_y
    C = np.zeros((6, 6))
    C[2, 2], C[5, 5] = ell / (E * s.area), ell / (G * s.torsion_constant)
    C[0, 0] = C[1, 1] = ell**3 / (3 * EI)
    C[3, 3] = C[4, 4] = ell / EI
    C[0, 4] = C[4, 0] = ell**2 / (2 * EI)
    C[1, 3] = C[3, 1] = -(ell**2) / (2 * EI)
    return C


def test_a_tool_entry_makes_the_offset_a_spring():
    # a straight tool along tool0's z: in series with the arm, its cantilever compliance adds
    # at the tool point (spring axes = the tool frame's = tool0's here)
    offset = [0.0, 0.0, 0.15]
    r, rt = robot("ur5"), sp.load_robot("ur5", tcp=offset)
    tool = Beam(hollow_circular_section(0.04, 0.03), "steel")
    k = r.nominal_stiffness
    X = pin.SE3(np.eye(3), np.array(offset)).inverse().action
    C0 = sp.vjm_stiffness(r, r.q0, k, links={"*": TUBE}).compliance
    res = sp.vjm_stiffness(rt, rt.q0, k, links={"*": TUBE, "tool": tool})
    assert res.tool == "flexible" and "tool" in res.links
    expected = X @ C0 @ X.T + tool_beam_compliance(tool, 0.15)
    assert rel(res.compliance, expected) < 1e-10
    arm = flexible_arm(rt, {"tool": tool})
    (lk,) = arm.links
    assert (lk.role, lk.name, lk.distal, lk.joint) == ("tool", "tool", "tool0_tcp",
                                                       "wrist_3_joint")
    assert lk.length == pytest.approx(0.15) and lk.model is tool
    # a 6×6 tool spring too; and zero deflection is the robot
    qa = arm.augmented_configuration(rt.q0)
    assert np.allclose(arm.augmented.tip_placement(qa).homogeneous,
                       rt.tip_placement(rt.q0).homogeneous, atol=1e-14)
    assert flexible_arm(rt, {"tool": 1e6 * np.eye(6)}).links[0].role == "tool"


def test_tool_entry_errors():
    r = robot("ur5")
    with pytest.raises(InvalidInputError, match="'tool' is the tool offset's spring, and ur5 "
                       "has no tool offset"):
        flexible_arm(r, {"tool": TUBE})
    # a pure rotation offset has no length: no beam (a matrix is fine)
    rot = sp.load_robot("ur5", tcp=[0, 0, 0, 0, 0, 0.5])
    with pytest.raises(InvalidInputError, match="'tool': zero-length segment"):
        flexible_arm(rot, {"tool": TUBE})
    assert flexible_arm(rot, {"tool": 1e6 * np.eye(6)}).tool == "flexible"


TOOL_LINK_URDF = serial_urdf("withtool", [("arm", 1, 0.2, "j1", 0.0, "0 0 1"),
                                          ("tool", 0.5, 0.1, "j2", 0.4, "0 1 0")], "flange",
                             0.2)


def test_a_urdf_link_named_tool():
    # without a tool offset "tool" is that link; with one the entry is ambiguous: refused
    r = build_robot(TOOL_LINK_URDF, name="withtool", source="TOOL_LINK_URDF", tip="flange")
    arm = flexible_arm(r, {"tool": TUBE})
    (lk,) = arm.links
    assert (lk.role, lk.joint, lk.length) == ("link", "j2", pytest.approx(0.2))
    with pytest.raises(InvalidInputError, match="'tool' is ambiguous"):
        flexible_arm(r.with_tcp([0, 0, 0.1]), {"tool": TUBE})
    # its other name still works with a tool offset
    assert flexible_arm(r.with_tcp([0, 0, 0.1]), {"flange": TUBE}).tool == "rigid"


def test_cli_says_whether_the_tool_is_rigid(capsys, tmp_path):
    wild = write(tmp_path, "wild", {"*": TUBE_SPEC})
    with_tool = write(tmp_path, "tool", {"*": TUBE_SPEC, "tool": TUBE_SPEC})
    rigid = run_json(capsys, "analyze", "ur5", "--tcp", "0,0,0.2", "--links", wild)
    assert rigid["flexible"]["tool"] == "rigid" and "tool" not in rigid["flexible"]["links"]
    flex = run_json(capsys, "analyze", "ur5", "--tcp", "0,0,0.2", "--links", with_tool)
    assert flex["flexible"]["tool"] == "flexible" and "tool" in flex["flexible"]["links"]
    none = run_json(capsys, "analyze", "ur5", "--links", wild)
    assert none["flexible"]["tool"] is None and none["flexible"]["zero_length"] == []
    sag = run_json(capsys, "sag", "ur5", "--tcp", "0,0,0.2", "--links", wild, "--gravity")
    assert sag["tool"] == "rigid" and sag["zero_length"] == []
    # a tool entry without --tcp: one line naming it, exit 2
    assert main(["analyze", "ur5", "--links", with_tool]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "'tool'" in err and "tool offset" in err
    # the option named once: not "--links: links: 'tool' ..." (the API's parameter repeated)
    assert err.startswith("stiffness-pin: error: --links: 'tool' is the tool offset's spring")
