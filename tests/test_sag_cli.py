"""The command line of the virtual-joint family: ``sag``, and ``--links`` / ``--passive`` /
``--gravity`` on ``analyze`` and ``map``. Numbers are checked against the Python API (itself
tested against closed forms and finite differences in test_flexible.py and test_gravity.py);
bad input gives one line on stderr, exit 2 (usage) or 1 (analysis), and no file."""

from __future__ import annotations

import json

import numpy as np
import pytest
from support import rel, robot

import stiffness_pin as sp
from stiffness_pin.cli.app import main
from stiffness_pin.flexible import Beam, hollow_circular_section, rectangular_section

UR5_LINKS = ("shoulder_link", "upper_arm_link", "forearm_link", "wrist_1_link", "wrist_2_link",
             "wrist_3_link")
TUBE = {"section": "hollow:0.06,0.05", "material": "aluminium"}
SAG_KEYS = {"command", "robot", "source", "tip", "joint_names", "q_command", "theta_command",
            "q", "theta", "joint_stiffness", "joint_stiffness_source", "wrench", "wrench_frame",
            "load", "frame", "space", "order", "gravity", "links", "tool", "zero_length",
            "passive", "iterations",
            "residual",
            "tip_position_unloaded", "tip_position", "tip_translation", "tip_translation_mm",
            "tip_translation_norm_mm", "tip_rotation", "tip_rotation_mrad",
            "tip_rotation_norm_mrad", "tip_displacement", "joint_deflections", "joint_torques",
            "link_deflections", "tangent", "max_condition", "units", "q_source", "link_model"}
TANGENT_KEYS = {"equation", "frame", "wrench", "K", "compliance", "note", "rigid_directions",
                "principal_stiffnesses", "principal_directions"}
VJM_KEYS = {"equation", "links", "passive", "gravity", "zero_stiffness_directions",
            "coordinates"}


@pytest.fixture
def links_file(tmp_path):
    path = tmp_path / "links.json"
    spec = {lk: TUBE for lk in UR5_LINKS}
    spec["forearm_link"] = {"section": "rect:0.05,0.03", "E": 200e9, "G": 79.3e9,
                            "height_axis": [1, 0, 0]}
    spec["wrist_3_link"] = (5e6 * np.eye(6)).tolist()
    path.write_text(json.dumps(spec))
    return path


def api_links():
    beam = Beam(hollow_circular_section(0.06, 0.05), "aluminium")
    links = {lk: beam for lk in UR5_LINKS}
    links["forearm_link"] = Beam(rectangular_section(0.05, 0.03), E=200e9, G=79.3e9,
                                    height_axis=[1, 0, 0])
    links["wrist_3_link"] = 5e6 * np.eye(6)
    return links


def run_json(capsys, *argv):
    assert main([*argv, "--format", "json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_sag_and_the_api_read_a_wrench_the_same_way(capsys):
    # the one load rule: sp.static_equilibrium(ur5, q0, k, F) and `sag ur5 --wrench F` both
    # read F in world axes at the tip point (a dead load): 200 N along −z moves the tip DOWN,
    # by the same amount to round-off (the issue: the API moved it up 1.763 mm, the CLI down)
    r = robot("ur5")
    F = [0.0, 0.0, -200.0, 0.0, 0.0, 0.0]
    eq = sp.static_equilibrium(r, r.q0, r.nominal_stiffness, F)
    out = run_json(capsys, "sag", "ur5", "--wrench", "0,0,-200,0,0,0")
    assert eq.tip_translation[2] < -1.7e-3  # down, world z
    assert out["tip_translation"][2] == pytest.approx(eq.tip_translation[2], rel=1e-12)
    assert rel(np.array(out["tip_translation"]), eq.tip_translation) < 1e-12
    assert out["load"] == eq.load == "dead" and out["wrench_frame"] == "world_aligned"
    # the tangent in --frame (default body) is the API's K in frame="body"
    assert out["frame"] == out["tangent"]["frame"] == "body"
    assert rel(np.array(out["tangent"]["K"]), eq.K) < 1e-12
    # a follower load (the tip frame's −z, which points up at q0) is asked for explicitly
    fol = sp.static_equilibrium(r, r.q0, r.nominal_stiffness, F, wrench_frame="body")
    out = run_json(capsys, "sag", "ur5", "--wrench", "0,0,-200,0,0,0", "--wrench-frame", "body")
    assert out["load"] == fol.load == "follower" and fol.tip_translation[2] > 1.7e-3
    assert rel(np.array(out["tip_translation"]), fol.tip_translation) < 1e-12
    # --frame is the analysis frame only: the same equilibrium, K in another frame
    wa = run_json(capsys, "sag", "ur5", "--wrench", "0,0,-200,0,0,0", "--frame",
                  "world_aligned")
    assert rel(np.array(wa["tip_translation"]), eq.tip_translation) < 1e-15
    eq_wa = sp.static_equilibrium(r, r.q0, r.nominal_stiffness, F, frame="world_aligned")
    assert rel(np.array(wa["tangent"]["K"]), eq_wa.K) < 1e-12
    code = main(["sag", "two-link", "--wrench", "0,-5", "--wrench-frame", "body"])
    assert code == 2 and "wrench_frame must be 'world_aligned'" in capsys.readouterr().err


def test_sag_json_is_the_api_equilibrium(capsys, links_file):
    r = robot("ur5")
    out = run_json(capsys, "sag", "ur5", "--wrench", "0,0,-200,0,0,0", "--gravity", "--links",
                   str(links_file), "--frame", "world_aligned")
    assert set(out) == SAG_KEYS | {"joint_stiffness_source"}
    assert set(out["tangent"]) == TANGENT_KEYS
    eq = sp.static_equilibrium(r, r.q0, r.nominal_stiffness, [0, 0, -200, 0, 0, 0],
                               links=api_links(), gravity=True, frame="world_aligned")
    assert rel(np.array(out["tip_translation"]), eq.tip_translation) < 1e-12
    assert rel(np.array(out["tip_rotation"]), eq.tip_rotation) < 1e-12
    assert rel(np.array(out["q"]), eq.q) < 1e-15
    assert rel(np.array(out["tangent"]["K"]), eq.K) < 1e-12
    assert out["tangent"]["equation"] == "(147)"
    assert out["tip_translation_norm_mm"] == pytest.approx(
        1e3 * np.linalg.norm(eq.tip_translation), rel=1e-12)
    assert set(out["link_deflections"]) == set(UR5_LINKS)
    assert out["wrench_frame"] == "world_aligned" and out["gravity"] is True


def test_sag_table_and_output_file(capsys, tmp_path, links_file):
    target = tmp_path / "sag.txt"
    assert main(["sag", "ur5", "--wrench", "0,0,-200,0,0,0", "--gravity", "--links",
                 str(links_file), "-o", str(target)]) == 0
    text = capsys.readouterr().out
    assert target.read_text() == text
    for words in ("tip sag", "|δp| =", "tangent stiffness at the equilibrium (147)",
                  "principal translational stiffnesses", "wrist_3_link"):
        assert words in text


def test_analyze_with_links_passive_and_gravity_is_the_api(capsys, links_file):
    r = robot("ur5")
    out = run_json(capsys, "analyze", "ur5", "--wrench", "0,0,-50,0,0,0", "--gravity",
                   "--links", str(links_file))
    assert out["mappings"] == ["vjm"] and out["flexible"]["gravity"] is True
    res = out["results"]["vjm"]
    assert VJM_KEYS <= set(res)
    # the same wrench, read in world axes by both (the one load rule)
    api = sp.vjm_stiffness(r, r.q0, r.nominal_stiffness, [0, 0, -50, 0, 0, 0],
                           links=api_links(), gravity=True)
    assert rel(np.array(res["K"]), api.K) < 1e-12
    assert rel(np.array(res["deflection"]), api.compliance @ api.wrench) < 1e-12
    assert res["equation"] == "(147)"
    # passive joints, unloaded: K_C singular along J_q, no compliance or deflection
    out = run_json(capsys, "analyze", "ur5", "--passive", "elbow_joint,wrist_2_joint")
    res = out["results"]["vjm"]
    Z = np.array(res["zero_stiffness_directions"])
    assert Z.shape == (6, 2) and res["compliance"] is None and res["deflection"] is None
    Jq = sp.jacobian(r, r.q0)[:, [2, 4]]
    assert np.abs(np.array(res["K"]) @ Jq).max() < 1e-9 * np.abs(np.array(res["K"])).max()
    assert main(["analyze", "ur5", "--passive", "elbow_joint"]) == 0
    assert "zero stiffness along 1 direction" in capsys.readouterr().out


def test_map_gravity_is_the_batched_weighted_cct(capsys):
    out = run_json(capsys, "map", "ur5", "-n", "50", "--wrench", "0,0,-50,0,0,0", "--gravity",
                   "--quiet")
    assert out["gravity"] is True
    plain = run_json(capsys, "map", "ur5", "-n", "50", "--wrench", "0,0,-50,0,0,0", "--quiet")
    assert plain["gravity"] is False
    wmap = sp.stiffness_map(robot("ur5"), sp.workspace.sample_theta(robot("ur5"), 50, seed=0),
                            robot("ur5").nominal_stiffness, [0, 0, -50, 0, 0, 0],
                            wrench_frame="world_aligned", gravity=True)
    assert out["summary"]["k_min"]["min"] == pytest.approx(float(np.nanmin(wmap.k_min)),
                                                          rel=1e-12)
    assert out["summary"]["k_min"]["min"] != plain["summary"]["k_min"]["min"]


def test_map_with_flexible_links_sweeps_the_vjm_stiffness(capsys, links_file):
    # map --links: every row is vjm_stiffness at that configuration (the softest direction's
    # stiffness of the force-only (C_tt)⁻¹, as for the CCT map)
    r = robot("ur5")
    out = run_json(capsys, "map", "ur5", "-n", "12", "--wrench", "0,0,-50,0,0,0", "--links",
                   str(links_file), "--quiet")
    assert out["flexible"]["links"] == sorted(UR5_LINKS) and out["summary"]["singular"] == 0
    k_min = []
    for a in sp.workspace.sample_theta(r, 12, seed=0):
        q = r.configuration_from_theta(a)
        res = sp.vjm_stiffness(r, q, r.nominal_stiffness, [0, 0, -50, 0, 0, 0],
                               links=api_links())  # world_aligned, as the map reads it
        k_min.append(res.principal_stiffnesses[0])
    assert out["summary"]["k_min"]["min"] == pytest.approx(min(k_min), rel=1e-10)
    assert out["summary"]["k_min"]["max"] == pytest.approx(max(k_min), rel=1e-10)


def _bad_files(tmp_path):
    files = {}
    for name, content in {
        "unknown": {"elbow": TUBE},
        "offchain": {"ee_link": TUBE},
        "asym": {"forearm_link": (np.eye(6) + np.triu(np.ones((6, 6)), 1)).tolist()},
        "negative": {"forearm_link": (-np.eye(6)).tolist()},
        "shape": {"forearm_link": [[1, 0], [0, 1]]},
        "key": {"forearm_link": {"section": "solid:0.05", "material": "steel", "colour": 1}},
        "nosection": {"forearm_link": {"material": "steel"}},
        "both": {"forearm_link": {"section": "solid:0.05", "material": "steel", "E": 1e9}},
        "badsection": {"forearm_link": {"section": "oval:0.05", "material": "steel"}},
        "rect": {"forearm_link": {"section": "rect:0.05,0.03", "material": "steel"}},
        "nog": {"forearm_link": {"section": "solid:0.05", "E": 2e11}},
        "panda1": {"panda_link1": TUBE},
        "empty": {},
    }.items():
        files[name] = tmp_path / f"{name}.json"
        files[name].write_text(json.dumps(content))
    files["notjson"] = tmp_path / "notjson.json"
    files["notjson"].write_text("{link: 1")
    return files


BAD = [
    (["analyze", "ur5", "--links", "{unknown}"], 2, "'elbow' is not a link of ur5 (tip tool0)"),
    (["analyze", "ur5", "--links", "{offchain}"], 2, "not on the chain from the root"),
    (["analyze", "ur5", "--links", "{asym}"], 2, "must be symmetric"),
    (["analyze", "ur5", "--links", "{negative}"], 2, "must be positive definite"),
    (["analyze", "ur5", "--links", "{shape}"], 2, "must be 6x6"),
    (["analyze", "ur5", "--links", "{key}"], 2, "unknown key(s) colour"),
    (["analyze", "ur5", "--links", "{nosection}"], 2, "needs \"section\""),
    (["analyze", "ur5", "--links", "{both}"], 2, "either \"material\" or \"E\""),
    (["analyze", "ur5", "--links", "{badsection}"], 2, "section must be"),
    (["analyze", "ur5", "--links", "{rect}"], 2, "height_axis"),
    (["analyze", "ur5", "--links", "{nog}"], 2, "G (the shear modulus"),
    (["analyze", "panda", "--links", "{panda1}"], 2, "zero-length segment"),
    (["analyze", "ur5", "--links", "{empty}"], 2, "non-empty JSON object"),
    (["analyze", "ur5", "--links", "{notjson}"], 2, "is not JSON"),
    (["analyze", "ur5", "--links", "{missing}"], 2, "no such file"),
    (["analyze", "ur5", "--passive", "knee"], 2, "'knee' is not a movable joint"),
    (["analyze", "ur5", "--passive", ","], 2, "give joint names"),
    (["analyze", "ur5", "--gravity", "--mapping", "ct"], 2, "use them with --mapping cct"),
    (["analyze", "ur5", "--q", "0,-1.2,1.5,-1.9,0,0.3", "--passive",
      "wrist_1_joint,wrist_3_joint"], 1, "mechanism"),
    (["map", "ur5", "-n", "10", "--links", "{unknown}"], 2, "'elbow' is not a link"),
    (["map", "ur5", "-n", "10", "--passive", "elbow_joint", "--mapping", "ct"], 2,
     "use them with --mapping cct"),
    (["map", "ur5", "-n", "10", "--gravity", "--mapping", "ct"], 2,
     "--gravity needs --mapping cct"),
    (["sag", "two-link", "--passive", "joint1"], 1, "passive joints joint1"),
    (["sag", "two-link", "--q", "1.5708,0", "--wrench", "0,-200"], 1, "unstable"),
    (["sag", "ur5", "--links", "{offchain}"], 2, "not on the chain"),
]


@pytest.mark.parametrize("argv,code,words", BAD, ids=[" ".join(b[0][:4]) for b in BAD])
def test_bad_input_is_one_line_and_no_file(capsys, tmp_path, argv, code, words):
    files = _bad_files(tmp_path)
    files["missing"] = tmp_path / "missing.json"
    argv = [a.format(**{k: str(v) for k, v in files.items()}) for a in argv]
    target = tmp_path / "out.txt"
    extra = ["-o", str(target)] if argv[0] in ("analyze", "sag") else []
    assert main(argv + extra) == code
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err
    assert words in err
    assert not target.exists()


@pytest.mark.parametrize("command", ["analyze", "sag"])
def test_lock_composes_with_links(capsys, command):
    # the issue: `analyze ur5 --lock wrist_3_joint --links docs/ur5_tube_links.json` refused
    # shoulder_link as "not on the chain"; now the API's result on the locked robot
    out = run_json(capsys, command, "ur5", "--lock", "wrist_3_joint", "--links",
                   "docs/ur5_tube_links.json", "--gravity")
    r = sp.load_robot("ur5", lock=["wrist_3_joint"])
    links = {lk: Beam(hollow_circular_section(0.06, 0.05), "aluminium") for lk in UR5_LINKS}
    if command == "sag":
        eq = sp.static_equilibrium(r, r.q0, r.nominal_stiffness, links=links, gravity=True)
        assert rel(np.array(out["tip_translation"]), eq.tip_translation) < 1e-9
        assert sorted(out["links"]) == sorted(UR5_LINKS)
    else:
        vjm = sp.vjm_stiffness(r, r.q0, r.nominal_stiffness, links=links, gravity=True)
        assert rel(np.array(out["results"]["vjm"]["K"]), vjm.K) < 1e-9


def test_sag_at_the_stretched_singular_pose_is_the_linear_hand_calculation(capsys):
    # the UR5 stretched (q = 0, the worst-case sag) is singular for the Cartesian stiffness,
    # not for the equilibrium: K_θ δq + g = 0, δq = −K_θ⁻¹ g(0), δp = J δq (world axes, at
    # the tip) in the linear limit. With k = 1e8 N·m/rad, |δq| ~ 6e-7 rad and the second-order
    # term is below |δq|² times twice the reach (~1 m): ~7e-13 m against |δp| ~ 6e-7 m
    import pinocchio as pin
    r = robot("ur5")
    k = 1e8
    out = run_json(capsys, "sag", "ur5", "--q", "0,0,0,0,0,0", "--gravity",
                   "--joint-stiffness", f"{k:g}")
    q = np.zeros(r.nq)
    g = pin.computeGeneralizedGravity(r.model, r.data, q)
    dq = -g / k
    J = pin.computeFrameJacobian(r.model, r.data, q, r.tip_id, pin.LOCAL_WORLD_ALIGNED)
    dp = J @ dq
    second = np.linalg.norm(dq) ** 2 * 2.0  # |δq|² times twice the reach (m): a bound
    assert np.linalg.norm(dp[:3]) > 1e-7
    assert np.abs(np.array(out["tip_translation"]) - dp[:3]).max() <= second
    assert np.abs(np.array(out["tip_rotation"]) - dp[3:]).max() <= second
    # δq = −K⁻¹ g(q + δq): it differs from −K⁻¹ g(0) by K⁻¹ (∂g/∂q) δq, relative size
    # ‖∂g/∂q‖ / k ≤ 60 N·m/rad / 1e8 ≈ 6e-7 (the weight moments |g| ≤ 60 N·m bound ∂g/∂q;
    # stretched, ∂g/∂q is near zero: 2e-9 measured); 1e-5 leaves a margin of 15 on the bound
    assert np.abs(np.array(out["joint_deflections"]) - dq).max() <= 1e-5 * np.abs(dq).max()
    t = out["tangent"]
    assert t["K"] is None and "singular pose" in t["note"] and len(t["rigid_directions"]) == 1
    # the compliance exists and leaves the rigid direction immobile
    C = np.array(t["compliance"])
    assert np.abs(C @ np.array(t["rigid_directions"][0])).max() <= 1e-9 * np.abs(C).max()
    # --max-condition is the limit that decides, in the table too (exit 0, no error)
    assert main(["sag", "ur5", "--q", "0,0,0,0,0,0", "--gravity", "--max-condition",
                 "1e19"]) == 0
    text = capsys.readouterr().out
    assert "limit max_condition=1e+19" in text and "no finite stiffness along" in text


def test_output_dash_is_standard_output_not_a_file(capsys, tmp_path, monkeypatch):
    # issue 22 item 11: `-o -` means standard output (analyze and map do so); sag wrote a file
    # named "-" in the working directory
    monkeypatch.chdir(tmp_path)
    assert main(["sag", "ur5", "--gravity", "-o", "-"]) == 0
    once = capsys.readouterr().out
    assert not (tmp_path / "-").exists() and once.count("tip sag") == 1
    assert main(["sag", "ur5", "--gravity"]) == 0
    assert capsys.readouterr().out == once
