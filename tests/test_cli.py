"""The command line, end to end: each subcommand runs as a process on a built-in robot and on a
URDF path, and its JSON is compared numerically with the Python API for the same inputs.

Each process costs about a second of imports, so checks are grouped per call. JSON carries
doubles exactly (repr round-trip), so CLI and API agree to rounding only: tolerances below are
1e-12 relative unless stated.
"""

from __future__ import annotations

import csv
import functools
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import stiffness_pin as sp
from stiffness_pin.cli.app import main
from stiffness_pin.frames import change_wrench_frame
from stiffness_pin.properties import skew_identity, skew_residual
from stiffness_pin.workspace import sample_theta, stiffness_map

DATA = Path(__file__).resolve().parent / "data"
RRP = DATA / "rrp_arm.urdf"
ANALYZE_KEYS = {"command", "robot", "source", "tip", "nq", "nv", "joint_names", "locked", "q",
                "theta", "joint_stiffness", "joint_stiffness_source", "wrench_given",
                "wrench_frame", "wrench", "frame", "space", "order", "max_condition",
                "tip_position", "tip_rotation", "mappings", "results", "skipped", "units",
                "q_source", "joint_stiffness_positive_definite", "tcp", "flexible",
                "link_model"}
RESULT_KEYS = {"mapping", "finite", "note", "K", "symmetric", "skew", "skew_identity",
               "skew_residual", "skew_residual_abs", "compliance", "k_g",
               "principal_stiffnesses", "principal_directions", "deflection", "deflection_mm",
               "deflection_norm_mm", "rotation_mrad", "rotation_norm_mrad", "condition_number",
               "singular", "c", "S", "principal_stiffnesses_rotations_held",
               "principal_directions_rotations_held", "eigenscrews", "center_of_stiffness",
               "screw_note"}
EIGENSCREW_KEYS = {"stiffness", "pitch", "direction", "point", "rotational_stiffness",
                   "translational_stiffness"}
#: the JSON keys that the README's "JSON" paragraph lists for map (and its summary) and info
MAP_KEYS = {"command", "robot", "source", "tip", "joint_names", "locked", "frame", "space",
            "mapping", "order", "wrench_given", "wrench_frame", "joint_stiffness",
            "joint_stiffness_source", "max_condition", "sampling", "units", "csv", "npz",
            "summary", "joint_stiffness_positive_definite", "plot", "gravity", "flexible",
            "c", "S", "load", "policy", "link_model", "scene"}
SUMMARY_KEYS = {"samples", "singular", "singular_jacobian", "not_positive_definite", "k_min",
                "k_max", "deflection_mm", "rotation_mrad", "condition_number", "worst_k_min",
                "worst_deflection", "filters"}
INFO_KEYS = {"robot", "source", "tip", "nq", "nv", "default_space", "joints", "locked", "q0",
             "theta0", "nominal_stiffness", "nominal_stiffness_units", "tip_position_q0",
             "tip_rotation_q0", "units", "root", "candidate_tips", "q0_source"}
INFO_JOINT_KEYS = {"name", "kind", "type", "nq", "nv", "idx_v", "lower", "upper", "unit", "q0",
                   "limit_note"}


@functools.cache
def robot(name: str) -> sp.Robot:
    """Robots loaded once per session (a local loader: ``import conftest`` is ambiguous when
    tests/ and benchmarks/ are collected together)."""
    return sp.load_robot(name)


def run_cli(*args: str, cwd: Path | None = None, exe: list[str] | None = None):
    cmd = (exe or [sys.executable, "-m", "stiffness_pin"]) + [str(a) for a in args]
    return subprocess.run(cmd, capture_output=True, text=True, cwd=cwd, timeout=300)


def ok_json(*args: str, cwd: Path | None = None) -> dict:
    p = run_cli(*args, "--format", "json", cwd=cwd)
    assert p.returncode == 0, p.stderr
    assert "Traceback" not in p.stderr
    return json.loads(p.stdout)


def close(a, b, rtol=1e-12, atol=0.0):
    np.testing.assert_allclose(np.asarray(a, dtype=float), np.asarray(b, dtype=float),
                               rtol=rtol, atol=atol)


def check_result(res: dict, ref: sp.StiffnessResult, F: np.ndarray, frame: str, space: str,
                 tip=None):
    """One mapping's JSON block against the API result for the same inputs (``tip``: the tip
    position, needed in the spatial frame)."""
    assert set(res) == RESULT_KEYS
    scale = np.abs(ref.K).max()
    close(res["K"], ref.K, atol=1e-12 * scale)
    close(res["symmetric"], ref.symmetric, atol=1e-12 * scale)
    close(res["skew"], ref.skew, atol=1e-12 * scale)
    close(res["compliance"], ref.compliance, atol=1e-12 * np.abs(ref.compliance).max())
    # force only: (C_tt)⁻¹ of the API's compliance, the tip free to rotate; rotations held:
    # the symmetric part of K_C's translational block (independent references, rounding of the
    # inversions ~ κ(K) ε ≲ 1e-9)
    t = 2 if space == "planar" else 3
    Kf = np.linalg.inv(ref.compliance[:t, :t])
    close(res["principal_stiffnesses"], np.linalg.eigvalsh(0.5 * (Kf + Kf.T)), rtol=1e-9)
    Ktt = ref.K[:t, :t]
    close(res["principal_stiffnesses_rotations_held"], np.linalg.eigvalsh(0.5 * (Ktt + Ktt.T)),
          rtol=1e-12)
    if space == "se3":
        e = res["eigenscrews"]
        assert set(e) == EIGENSCREW_KEYS and ("not symmetric" in res["screw_note"]) == (
            np.abs(ref.skew).max() > 1e-12 * scale)
        Ks = np.asarray(ref.symmetric)
        for i in range(6):  # K t = λ Γ t for the twist of the printed axis, pitch and λ
            d, h, pt = (np.asarray(e[k][i]) for k in ("direction", "pitch", "point"))
            tw = np.concatenate([h * d + np.cross(pt, d), d])
            gt = np.concatenate([tw[3:], tw[:3]])
            close(Ks @ tw, e["stiffness"][i] * gt, atol=1e-9 * np.abs(Ks @ tw).max())
        B = sp.screws.change_reference_point(Ks, res["center_of_stiffness"]["point"])[:3, 3:]
        assert np.abs(B - B.T).max() < 1e-11 * scale
    else:
        assert res["eigenscrews"] is None and res["center_of_stiffness"] is None
    close(res["condition_number"], ref.condition_number)
    d = ref.compliance @ F
    t = 2 if space == "planar" else 3
    close(res["deflection"], d, atol=1e-15)
    # the tip point's translation; a spatial twist's linear part is the world origin's: δv + δθ × p
    dp = d[:t] + (np.cross(d[3:], tip) if frame == "spatial" else 0.0)
    close(res["deflection_mm"], 1e3 * dp, atol=1e-12)
    if space == "se3":
        close(res["rotation_mrad"], 1e3 * d[3:], atol=1e-12)
    if space == "se3" and frame in ("body", "spatial"):
        close(res["skew_residual"], skew_residual(ref.K, F, frame=frame), rtol=1e-9, atol=1e-18)
        close(res["skew_identity"], skew_identity(F, frame), atol=1e-14)
    else:
        assert res["skew_residual"] is None


def test_analyze_quick_start_json_matches_api():
    """The README's main-job command: UR5, q0, nominal stiffness, 50 N down in world axes."""
    out = ok_json("analyze", "ur5", "--wrench", "0,0,-50,0,0,0")
    assert set(out) == ANALYZE_KEYS
    assert out["order"] == "linear-angular" and out["frame"] == "body"
    assert out["space"] == "se3" and out["mappings"] == ["cct"]
    assert out["joint_stiffness_source"] == "nominal" and out["q_source"] == "q0"
    assert out["wrench_frame"] == "world_aligned"
    r = robot("ur5")
    F = change_wrench_frame(r, r.q0, [0, 0, -50, 0, 0, 0], "world_aligned", "body")
    close(out["wrench"], F, atol=1e-12)
    close(out["q"], r.q0)
    close(out["joint_stiffness"], np.diag(r.nominal_stiffness))
    # the same F, as the user gives it: world axes by default in the API too (one load rule)
    ref = sp.cartesian_stiffness(r, r.q0, r.nominal_stiffness, [0, 0, -50, 0, 0, 0])
    close(ref.wrench, F, atol=1e-12)
    check_result(out["results"]["cct"], ref, F, "body", "se3")
    # CCT on SE(3) obeys (44)/(45): the residual is rounding (‖K‖ ~ 1e6, so ~1e-16 relative)
    assert out["results"]["cct"]["skew_residual"] < 1e-12


def test_analyze_table_via_console_script():
    exe = Path(sys.executable).with_name("stiffness-pin")
    assert exe.exists(), "the stiffness-pin console script is not installed in this venv"
    p = run_cli("analyze", "ur5", "--wrench", "0,0,-50,0,0,0", exe=[str(exe)])
    assert p.returncode == 0, p.stderr
    text = p.stdout
    for needle in ("CCT (32)", "nominal", "symmetric part", "skew part",
                   "skew residual vs the SE(3) identity (44)/(45)",
                   "principal translational stiffnesses (N/m)", "mm", "mrad",
                   "condition number of J", "order linear-angular"):
        assert needle in text, needle
    ref = sp.cartesian_stiffness(robot("ur5"), robot("ur5").q0, robot("ur5").nominal_stiffness,
                                 change_wrench_frame(robot("ur5"), robot("ur5").q0,
                                                     [0, 0, -50, 0, 0, 0], "world_aligned",
                                                     "body"))
    assert f"condition number of J: {ref.condition_number:.4g}" in text


def test_analyze_urdf_all_mappings_degrees_and_files(tmp_path):
    """A URDF path with a prismatic joint: --degrees converts only the angles; K_θ from .npy,
    S from .csv, every mapping compared with the API on the translation space."""
    K = np.array([[300.0, 20.0, 0.0], [20.0, 200.0, 5.0], [0.0, 5.0, 5000.0]])
    np.save(tmp_path / "K.npy", K)
    S = np.array([[10.0, 1.0, 0.0], [1.0, 5.0, 0.0], [0.0, 0.0, 2.0]])
    np.savetxt(tmp_path / "S.csv", S, delimiter=",")
    out = ok_json("analyze", RRP, "--space", "translation", "--q", "30,-20,0.1", "--degrees",
                  "--joint-stiffness", tmp_path / "K.npy", "--S", tmp_path / "S.csv",
                  "--mapping", "all", "--c", "1,2,3", "--wrench", "1,2,-30")
    assert out["mappings"] == ["ct", "cct", "ect", "symmetric"] and out["skipped"] == {}
    r = sp.load_robot(RRP)
    q = np.array([np.deg2rad(30), np.deg2rad(-20), 0.1])  # the slide stays in metres
    close(out["q"], q)
    F = np.array([1.0, 2.0, -30.0])
    assert out["frame"] == "world_aligned" and out["joint_stiffness_source"] == "given"
    for name in out["mappings"]:
        ref = sp.cartesian_stiffness(r, q, K, F, mapping=name, space="translation",
                                     c=[1, 2, 3] if name == "ect" else None,
                                     S=S if name == "symmetric" else None)
        check_result(out["results"][name], ref, F, "world_aligned", "translation")
    # ECT (58): K_ECT = K_CCT − c Fᵀ, read back from the JSON
    close(np.array(out["results"]["ect"]["K"]),
          np.array(out["results"]["cct"]["K"]) - np.outer([1, 2, 3], F), rtol=1e-12, atol=1e-9)


def test_analyze_continuous_joints_spatial_frame_and_wrench_frame():
    """Kinova (continuous joints, nq = 9 ≠ nv = 6): --q takes angles; the wrench is given in the
    body frame and analysed in the spatial one; ECT and symmetric are skipped with a note."""
    angles = [0.3, 2.9, 1.3, -2.07, 1.4, 0.5]
    Fb = [5.0, -3.0, -20.0, 0.4, 0.1, -0.2]
    out = ok_json("analyze", "kinova", "--q", ",".join(map(str, angles)), "--frame", "spatial",
                  "--wrench-frame", "body", "--wrench", ",".join(map(str, Fb)),
                  "--mapping", "all")
    r = robot("kinova")
    q = r.configuration_from_theta(angles)
    assert len(out["q"]) == 9
    close(out["q"], q, atol=1e-15)
    Fs = change_wrench_frame(r, q, Fb, "body", "spatial")
    close(out["wrench"], Fs, atol=1e-12)
    assert out["mappings"] == ["ct", "cct"]
    assert "--c" in out["skipped"]["ect"] and "--S" in out["skipped"]["symmetric"]
    for name in ("ct", "cct"):
        ref = sp.cartesian_stiffness(r, q, r.nominal_stiffness, Fb, wrench_frame="body",
                                     mapping=name, frame="spatial")
        check_result(out["results"][name], ref, Fs, "spatial", "se3", r.tip_position(q))
    assert out["results"]["cct"]["skew_residual"] < 1e-12  # (47) holds for CCT
    assert out["results"]["ct"]["skew_residual"] > 1e-6    # ...and not for CT under a load


def test_robots_json_is_the_catalog():
    out = ok_json("robots")
    names = [e.name for e in sp.catalog()]
    assert [r["name"] for r in out["robots"]] == names
    for row, e in zip(out["robots"], sp.catalog(), strict=True):
        assert row["dof"] == e.dof and row["tip"] == e.tip and row["space"] == e.space
        assert Path(row["path"]).is_file()


def test_robots_table_and_help(capsys):
    assert main(["robots"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].split() == ["name", "dof", "tip", "space", "source"]
    assert len(lines) == 1 + len(sp.catalog())
    assert lines[2].split()[:3] == ["ur5", "6", "tool0"]
    for cmd in ("robots", "info", "analyze", "map"):
        with pytest.raises(SystemExit) as exc:
            main([cmd, "--help"])
        assert exc.value.code == 0
        assert f"usage: stiffness-pin {cmd}" in capsys.readouterr().out


def test_info_builtin_and_urdf():
    out = ok_json("info", "panda")
    assert set(out) == INFO_KEYS and all(set(j) == INFO_JOINT_KEYS for j in out["joints"])
    r = robot("panda")
    assert out["joints"][0]["name"] == "panda_joint1" and len(out["joints"]) == 7
    assert [j["name"] for j in out["joints"]] == r.joint_names
    close([j["lower"] for j in out["joints"]], r.angle_limits()[0])
    assert set(out["locked"]) == {"panda_finger_joint1", "panda_finger_joint2"}
    close(out["q0"], r.q0)
    close(out["tip_position_q0"], r.tip_position(r.q0))
    p = run_cli("info", RRP, "--degrees")
    assert p.returncode == 0, p.stderr
    assert "prismatic" in p.stdout and "revolute" in p.stdout and "nq = 3, nv = 3" in p.stdout
    assert "143.2" in p.stdout  # the yaw limit 2.5 rad in degrees; the slide stays in m
    assert "none (pass --joint-stiffness to analyze)" in p.stdout


def _read_csv(path: Path) -> tuple[list[str], np.ndarray]:
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    return rows[0], np.array(rows[1:], dtype=float)


def test_map_workers_give_the_same_csv_and_match_the_api(tmp_path):
    # 2100 samples: two chunks of 2048 rows, so that two workers really share the work
    args = ("map", "ur5", "-n", "2100", "--seed", "4", "--wrench", "0,0,-50,0,0,0", "--quiet")
    one = ok_json(*args, "--workers", "1", "-o", "one.csv", cwd=tmp_path)
    two = ok_json(*args, "--workers", "2", "-o", "two.csv", cwd=tmp_path)
    assert (tmp_path / "one.csv").read_bytes() == (tmp_path / "two.csv").read_bytes()
    assert one["summary"] == two["summary"]
    assert set(one) == MAP_KEYS and set(one["summary"]) == SUMMARY_KEYS
    assert one["wrench_frame"] == "world_aligned"  # the documented CLI default
    r = robot("ur5")
    wm = stiffness_map(r, sample_theta(r, 2100, seed=4), r.nominal_stiffness,
                       [0, 0, -50, 0, 0, 0], wrench_frame="world_aligned")  # the CLI's default
    names, table = _read_csv(tmp_path / "one.csv")
    assert table.shape == (2100, len(names))
    # the CSV keeps 17 significant digits (textio.CSV_FORMAT: the exact value)
    col = {n: table[:, i] for i, n in enumerate(names)}
    ok = ~wm.singular
    close(col["k_min"][ok], wm.k_min[ok], rtol=1e-9)
    close(col["deflection_mm"][ok], wm.deflection_mm[ok], rtol=1e-9)
    close(col["condition_number"], wm.condition_number, rtol=1e-9)
    close(col["tip_z"], wm.tip_position[:, 2], rtol=1e-9, atol=1e-12)
    close(col["shoulder_lift_joint"], wm.theta[:, 1], rtol=1e-9)
    s = one["summary"]
    assert s["samples"] == 2100 and s["singular"] == int(wm.singular.sum())
    close(s["k_min"]["min"], np.nanmin(wm.k_min), rtol=1e-12)
    assert one["order"] == "linear-angular" and one["mapping"] == "cct"


def test_map_urdf_grid_npz_and_table(tmp_path):
    K = "400,300,8000"
    p = run_cli("map", RRP, "--space", "translation", "--joint-stiffness", K,
                "--grid", "yaw=-90:90:5", "--grid", "pitch=-30:30:3", "--degrees",
                "--wrench", "0,0,-20", "-o", "grid.csv", "--npz", "grid.npz", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert "grid of 15 configurations" in p.stdout and "softest" in p.stdout
    assert "wrote grid.csv, grid.npz" in p.stdout
    names, table = _read_csv(tmp_path / "grid.csv")
    assert table.shape[0] == 15 and "rotation_mrad" not in names
    z = np.load(tmp_path / "grid.npz")
    assert z["K"].shape == (15, 3, 3)
    r = sp.load_robot(RRP)
    yaw = np.repeat(np.deg2rad([-90, -45, 0, 45, 90]), 3)
    pitch = np.tile(np.deg2rad([-30, 0, 30]), 5)
    # the fixed joint sits at the URDF's default q0: the middle of its limits [0, 0.3] m
    close(z["theta"], np.c_[yaw, pitch, np.full(15, 0.15)], atol=1e-15)
    for i in (0, 7, 14):
        ref = sp.cartesian_stiffness(r, z["Q"][i], [400, 300, 8000], [0, 0, -20],
                                     space="translation")
        close(z["K"][i], ref.K, rtol=1e-12, atol=1e-9)
    meta = json.loads(str(z["meta"]))
    assert meta["space"] == "translation" and meta["sampling"]["kind"] == "grid"


def _json_main(capsys, *argv) -> dict:
    assert main([*map(str, argv), "--format", "json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_analyze_options_in_process(capsys, tmp_path):
    """--q random:SEED, --lock JOINT=VALUE, the three --joint-stiffness forms, --output."""
    r = robot("ur5")
    out = _json_main(capsys, "analyze", "ur5", "--q", "random:5", "--joint-stiffness", "2e4")
    q = r.random_configuration(np.random.default_rng(5))
    close(out["q"], q)
    assert out["q_source"] == "random (seed 5)"
    ref = sp.cartesian_stiffness(r, q, 2e4)  # no load: CCT is CT
    close(out["results"]["cct"]["K"], ref.K, atol=1e-12 * np.abs(ref.K).max())
    # a comma list is the diagonal, a .json file a full matrix: the same K_θ both ways
    diag = [1e5, 9e4, 5e4, 2e4, 2e4, 1e4]
    (tmp_path / "K.json").write_text(json.dumps(np.diag(diag).tolist()))
    a = _json_main(capsys, "analyze", "ur5", "--joint-stiffness", ",".join(map(str, diag)))
    b = _json_main(capsys, "analyze", "ur5", "--joint-stiffness", tmp_path / "K.json",
                   "--output", tmp_path / "b.json")
    assert a["results"] == b["results"]
    assert json.loads((tmp_path / "b.json").read_text()) == b
    # lock the Panda's last joint at 0.3 rad: a 6-dof arm, nominal values of the other joints
    out = _json_main(capsys, "analyze", "panda", "--lock", "panda_joint7=0.3",
                     "--wrench", "0,0,-50,0,0,0")
    rl = sp.load_robot("panda", lock={"panda_joint7": 0.3})
    assert out["nv"] == 6 and out["locked"]["panda_joint7"] == 0.3
    F = change_wrench_frame(rl, rl.q0, [0, 0, -50, 0, 0, 0], "world_aligned", "body")
    ref = sp.cartesian_stiffness(rl, rl.q0, rl.nominal_stiffness, F, wrench_frame="body")
    check_result(out["results"]["cct"], ref, F, "body", "se3")
    # a 3-dof arm on se3 has no finite K_C: the compliance alone, and a note saying so
    out = _json_main(capsys, "analyze", RRP, "--joint-stiffness", "100,100,1000",
                     "--wrench", "0,0,-10,0,0,0")
    res = out["results"]["cct"]
    assert res["finite"] is False and res["K"] is None and "3 joints" in res["note"]
    r3 = sp.load_robot(RRP)
    F = change_wrench_frame(r3, r3.q0, [0, 0, -10, 0, 0, 0], "world_aligned", "body")
    ref = sp.cartesian_stiffness(r3, r3.q0, [100, 100, 1000], F)
    close(res["compliance"], ref.compliance, atol=1e-15)
    close(res["deflection"], ref.compliance @ F, atol=1e-15)


def test_map_progress_on_stderr_and_quiet(capsys, tmp_path, monkeypatch):
    argv = ["map", "two-link", "-n", "6000", "-o", str(tmp_path / "m.csv"), "--format", "json"]
    assert main(argv) == 0
    assert capsys.readouterr().err == ""  # stderr is not a terminal: no progress line
    monkeypatch.setenv("STIFFNESS_PIN_PROGRESS", "1")  # as on a terminal
    assert main(argv) == 0
    cap = capsys.readouterr()
    assert "map two-link: 6000/6000 (100%)" in cap.err
    out = json.loads(cap.out)  # stdout stays one JSON object
    assert out["summary"]["samples"] == 6000 and out["space"] == "planar"
    assert main([*argv, "--quiet"]) == 0
    cap = capsys.readouterr()
    assert cap.err == "" and json.loads(cap.out)["summary"] == out["summary"]


def test_no_command_prints_help_and_exits_2(capsys):
    assert main([]) == 2
    err = capsys.readouterr().err
    for cmd in ("analyze", "info", "map", "robots"):
        assert cmd in err


def test_analyze_world_aligned_frame_has_no_skew_identity(capsys):
    r = robot("ur5")
    q = r.q0
    out = _json_main(capsys, "analyze", "ur5", "--frame", "world_aligned",
                     "--wrench-frame", "spatial", "--wrench", "2,0,-50,0,1,0")
    F = change_wrench_frame(r, q, [2, 0, -50, 0, 1, 0], "spatial", "world_aligned")
    # spatial -> world_aligned keeps the force and moves the moment to the tip point: m - p × f
    close(F[3:], np.array([0, 1, 0]) - np.cross(r.tip_position(q), [2, 0, -50]), atol=1e-12)
    close(out["wrench"], F, atol=1e-12)
    ref = sp.cartesian_stiffness(r, q, r.nominal_stiffness, F, frame="world_aligned")
    check_result(out["results"]["cct"], ref, F, "world_aligned", "se3")
    assert main(["analyze", "ur5", "--frame", "world_aligned", "--wrench", "0,0,-50,0,0,0"]) == 0
    assert "no SE(3) identity in the world_aligned frame" in capsys.readouterr().out


# -- issue 22 item 10: analyze --gravity labels its deflection and reports the total sag --------

def test_analyze_gravity_reports_the_incremental_deflection_and_the_total_sag():
    r = robot("ur5")
    F = [0.0, 0.0, -200.0, 0.0, 0.0, 0.0]
    args = ("analyze", "ur5", "--wrench", "0,0,-200,0,0,0", "--gravity", "--frame",
            "world_aligned")
    res = ok_json(*args)["results"]["vjm"]
    assert res["deflection_what"].startswith("incremental")
    eq = sp.static_equilibrium(r, r.q0, r.nominal_stiffness, F, frame="world_aligned",
                               gravity=True)
    close(res["sag"]["tip_translation_mm"], 1e3 * eq.tip_translation, rtol=1e-9)
    close(res["sag"]["tip_rotation_mrad"], 1e3 * eq.tip_rotation, rtol=1e-9)
    assert res["sag_note"] == ""
    # the two differ by the weights' own sag: in the linear limit (joints 1000× stiffer), the
    # total sag is the weights' sag alone plus the incremental deflection under the wrench
    stiff = 1e3 * np.asarray(r.nominal_stiffness)
    k = ",".join(f"{x:.17g}" for x in stiff)
    lin = ok_json(*args, "--joint-stiffness", k)["results"]["vjm"]
    weights = sp.static_equilibrium(r, r.q0, stiff, None, frame="world_aligned", gravity=True)
    assert np.linalg.norm(weights.tip_translation) > 0.1 * 1e-3 * lin["deflection_norm_mm"]
    # superposition holds to first order: the remainder is second order, relative size the
    # joint rotations |δq| ~ 3e-6 rad (2 µm of tip motion over a 0.6 m reach; 1.7e-6 measured);
    # 2e-5 is ~7 times that
    close(lin["sag"]["tip_translation_mm"],
          1e3 * weights.tip_translation + np.asarray(lin["deflection_mm"]), rtol=2e-5,
          atol=2e-5 * lin["sag"]["tip_translation_norm_mm"])
    table = run_cli(*args).stdout
    assert "(the deflection above is incremental: C F under the wrench alone" in table
    shown = ", ".join(format(x, ".4g") for x in res["sag"]["tip_translation_mm"])
    assert f"total sag    δp = [{shown}] mm" in table
    # without the weights: no sag block, the deflection is the whole displacement
    flex = ok_json("analyze", "ur5", "--wrench", "0,0,-200,0,0,0", "--links",
                   str(Path(__file__).resolve().parent.parent / "docs" / "ur5_tube_links.json")
                   )["results"]["vjm"]
    assert flex["sag"] is None and flex["sag_note"].startswith("no link weights")
