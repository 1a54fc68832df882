"""``stiffness-pin loop``: output formats, files, and errors (one line, exit code, no file)."""

from __future__ import annotations

import json
import sys

import numpy as np
import pytest

from stiffness_pin.cli.app import main
from stiffness_pin.studies import two_link_loop

STEPS = "360"


def run(capsys, *argv):
    code = main(["loop", *argv, "--quiet"])
    out, err = capsys.readouterr()
    return code, out, err


def test_json_single_case_matches_the_api(capsys):
    code, out, err = run(capsys, "two-link", "--joint-stiffness", "K3", "--mapping", "cct",
                         "--steps", STEPS, "--format", "json")
    assert code == 0 and err == ""
    body = json.loads(out)
    for key in ("force_closure", "work_cartesian", "work_joint", "steps", "mapping", "k_name",
                "c", "order", "units", "max_condition", "singular"):
        assert key in body
    assert body["steps"] == 360 and body["mapping"] == "cct" and body["k_name"] == "K3"
    assert body["c"] is None and body["order"] == "linear-angular"
    api = two_link_loop("K3", mapping="cct", steps=360)
    assert body["force_closure"] == pytest.approx(api.force_closure, rel=1e-12)
    assert body["work_cartesian"] == pytest.approx(api.work_cartesian, rel=1e-12)
    assert body["work_joint"] == pytest.approx(api.work_joint, rel=1e-12, abs=1e-15)


def test_ect_with_named_and_numeric_c(capsys):
    _, out, _ = run(capsys, "two-link", "--mapping", "ect", "--c", "c2", "--steps", STEPS,
                    "--format", "json")
    named = json.loads(out)
    _, out, _ = run(capsys, "two-link", "--mapping", "ect", "--c", "10,20", "--steps", STEPS,
                    "--format", "json")
    numeric = json.loads(out)
    assert named["c"] == numeric["c"] == [10.0, 20.0]
    assert named["work_cartesian"] == pytest.approx(numeric["work_cartesian"], rel=1e-12)


def test_all_cases_table_and_csv(capsys, tmp_path):
    csv = tmp_path / "fig5.csv"
    code, out, _ = run(capsys, "two-link", "--all", "--steps", STEPS, "--csv", str(csv))
    assert code == 0
    for label in ("CT K1", "CCT K4", "ECT K1 c3", "ECT K2 c1"):
        assert label in out
    lines = csv.read_text().splitlines()
    header = lines[0].split(",")
    assert header[:5] == ["case", "step", "alpha_rad", "force_fx", "force_fy"]
    assert header[-2:] == ["W_cartesian", "W_joint"]
    assert len(lines) == 1 + 9 * 361
    rows = [ln.split(",") for ln in lines[1:] if ln.startswith("CT K1,")]
    W = np.array([float(r[header.index("W_cartesian")]) for r in rows])
    api = two_link_loop("K1", mapping="ct", steps=360)
    # the one CSV format writes the exact binary value: the file reads back to the same floats
    assert W[0] == 0.0 and np.array_equal(W, api.W_cartesian)
    theta = np.array([[float(r[header.index(f"theta_{j}")]) for j in (1, 2)] for r in rows])
    assert np.array_equal(theta, api.theta) and "xi_1" not in header


def test_stewart_json_lists_the_pairing(capsys):
    code, out, _ = run(capsys, "stewart", "--motion", "t3", "--joint-stiffness", "K2",
                       "--steps", STEPS, "--format", "json")
    body = json.loads(out)
    assert code == 0 and body["motion"] == "t3" and body["k_name"] == "K2"
    assert body["leg_pairing"] == ["O-r", "O-s", "P-s", "P-t", "Q-t", "Q-r"]
    assert len(body["force_start"]) == 6


def test_robot_circle(capsys):
    code, out, _ = run(capsys, "ur5", "--radius", "0.03", "--plane", "zx", "--steps", "200",
                       "--wrench", "0,0,-50,0,0,0", "--format", "json")
    body = json.loads(out)
    assert code == 0 and body["target"] == "ur5" and body["plane"] == "zx"
    assert body["joint_closure"] < 1e-9 and body["space"] == "se3"
    assert body["wrench_frame"] == "world_aligned"


def test_robot_loop_wrench_follows_the_load_rule(capsys):
    """``loop ur5 --wrench F`` and the API give the same start: τ0 = J_Aᵀ F_A with F in
    world_aligned by default (the wrench the CLI's analyze and the API take by default)."""
    from stiffness_pin import load_robot
    from stiffness_pin.studies.loops import circle_path, integrate_closed_path, wrench_torque

    F = [5.0, 0.0, -50.0, 0.0, 0.0, 0.0]
    code, out, _ = run(capsys, "ur5", "--radius", "0.03", "--steps", "120", "--wrench",
                       ",".join(map(str, F)), "--format", "json")
    body = json.loads(out)
    ur5 = load_robot("ur5")
    path = circle_path(ur5, 0.03, 120)
    api = integrate_closed_path(path, ur5.nominal_stiffness, wrench_torque(ur5, path.q[0], F))
    assert code == 0
    assert np.allclose(body["tau_start"], api.tau[0], rtol=1e-12, atol=1e-12)
    assert np.allclose(body["force_start"], api.force[0], rtol=1e-12, atol=1e-12)
    # the same force given in the body frame moves the start torque accordingly
    code, out, _ = run(capsys, "ur5", "--radius", "0.03", "--steps", "120", "--wrench",
                       ",".join(map(str, F)), "--wrench-frame", "body", "--format", "json")
    body_frame = json.loads(out)
    assert np.allclose(body_frame["tau_start"],
                       wrench_torque(ur5, path.q[0], F, wrench_frame="body"), atol=1e-12)
    assert not np.allclose(body_frame["tau_start"], body["tau_start"])


def test_plot_writes_a_png(capsys, tmp_path):
    pytest.importorskip("matplotlib")
    png = tmp_path / "f.png"
    code, _, _ = run(capsys, "two-link", "--all", "--steps", "120", "--plot", str(png))
    assert code == 0 and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_plot_without_matplotlib_says_so_and_writes_nothing(capsys, tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "matplotlib", None)  # import matplotlib -> ImportError
    png, csv = tmp_path / "f.png", tmp_path / "f.csv"
    code, out, err = run(capsys, "two-link", "--steps", "120", "--plot", str(png),
                         "--csv", str(csv))
    assert code == 1 and out == ""
    assert "matplotlib" in err and "pip install" in err and len(err.strip().splitlines()) == 1
    assert not png.exists() and not csv.exists()


@pytest.mark.parametrize("argv, needle", [
    (["two-link", "--joint-stiffness", "K9"], "--joint-stiffness"),
    (["two-link", "--mapping", "ect"], "--c is required"),
    (["two-link", "--c", "c1"], "only used with --mapping ect"),
    (["two-link", "--motion", "se3"], "--motion"),
    (["two-link", "--steps", "1"], "--steps"),
    (["two-link", "--all", "--joint-stiffness", "K2"], "--all"),
    (["two-link", "--mapping", "symmetric"], "--S is required"),
    (["two-link", "--singular", "mask"], "singular='mask' does not apply"),
    (["two-link", "--space", "se3"], "--space does not apply"),
    (["ur5", "--tau0", "1,2,3,4,5,6", "--wrench", "1,0,0,0,0,0"], "--tau0 and --wrench"),
    (["two-link", "--k", "K2"], "--k"),
    (["stewart", "--radius", "1"], "--radius"),
    (["stewart", "--mapping", "ect", "--c", "1,2"], "6 values"),
    (["ur5", "--radius", "-1"], "--radius"),
    (["two-link", "--plot", "x.pdf"], ".png"),
    (["two-link", "--tau0", "1,2,3"], "--tau0"),
])
def test_usage_errors_exit_2_with_one_line(capsys, tmp_path, argv, needle):
    csv = tmp_path / "never.csv"
    code, out, err = run(capsys, *argv, "--csv", str(csv))
    assert code == 2, err
    assert needle in err and "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert out == "" and not csv.exists()


def test_csv_into_missing_folder_is_refused(capsys, tmp_path):
    code, _, err = run(capsys, "two-link", "--steps", "50", "--csv",
                       str(tmp_path / "nope" / "a.csv"))
    assert code == 2 and "does not exist" in err


def test_unknown_robot_and_unreachable_path_are_analysis_errors(capsys):
    code, _, err = run(capsys, "nosuchbot")
    assert code == 1 and "unknown robot" in err and "Traceback" not in err
    code, _, err = run(capsys, "twodofs", "--radius", "0.5", "--steps", "50")
    assert code == 1 and "inverse kinematics did not converge" in err
