"""``stiffness-pin control``: output, numbers, and clean failures (runs through ``cli.main``).

Durations are short (1–5.5 s of robot time); the energy figures are asserted with the same
tolerances as tests/test_control.py (balance 1e-8 relative to the energy scale).
"""

from __future__ import annotations

import json

import pytest

from stiffness_pin.cli.app import main

K4_SHIFTED = "diag(20 + 10*sin(theta2), 10 + 20*cos(theta1))"


def run_json(capsys, *argv):
    code = main(["control", *argv, "--format", "json"])
    out, err = capsys.readouterr()
    assert code == 0, err
    return json.loads(out)


def fail(capsys, *argv):
    code = main(["control", *argv])
    out, err = capsys.readouterr()
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    return code, lines[0]


def test_default_run_on_the_two_link_arm_is_passive(capsys):
    out = run_json(capsys, "two-link", "--duration", "3")
    assert out["order"] == "linear-angular"
    assert out["k_ctrl"] == {"expression": "20*diag(1 + d1**2, 1 + d2**2)", "source": "default"}
    assert out["k_ctrl_check"]["conservative"] and out["potential_exists"]
    assert out["excitation"]["tip_wrench"]["default"] is True
    # the documented default: 5 N along world x (DEFAULT_FORCE), planar space of the two-link arm
    assert out["excitation"]["tip_wrench"]["amplitude"] == [5.0, 0.0]
    scale = max(abs(out["supplied_J"]), out["dissipated_J"], 1e-12)
    assert out["supplied_J"] > 0.01
    assert out["balance_error_max_J"] <= 1e-8 * scale
    assert out["passive"] and out["energy_generated_J"] == 0.0
    assert out["passivity_margin_final_J"] == pytest.approx(out["dissipated_J"], abs=1e-8 * scale)
    # the documented integrator defaults (control.DEFAULT_RTOL)
    assert out["integrator"]["method"] == "DOP853" and out["integrator"]["rtol"] == 1e-10
    assert out["units"]["energy"] == "J"


def test_table_output_names_the_verdict(capsys):
    code = main(["control", "two-link", "--duration", "1", "--quiet"])
    out, err = capsys.readouterr()
    assert code == 0 and err == ""
    assert "symmetric and exact: passive by Proposition 6" in out
    assert "verdict: PASSIVE" in out


def test_nonexact_field_on_a_cycle_generates_energy(capsys):
    out = run_json(capsys, "two-link", "--k-ctrl", K4_SHIFTED, "--cycle", "0.3", "--damping",
                   "0.05", "--duration", "5.5", "--rtol", "1e-9", "--samples", "201")
    chk = out["k_ctrl_check"]
    assert chk["symmetric"] and not chk["exact"] and not out["potential_exists"]
    assert out["balance_error_max_J"] is None  # no V_f: no balance through a potential
    assert out["kinetic_balance_error_max_J"] < 1e-8
    # the same run as tests/test_control.py (0.5 s shorter hold): 0.29 J generated (measured)
    assert out["supplied_J"] < -0.25 and out["dissipated_J"] > 0.04
    assert out["energy_generated_J"] > 0.25 and out["passive"] is False
    assert out["excitation"]["cycle"]["joints"] == [1, 2]


def test_k_ctrl_from_a_json_file_equals_the_expression(capsys, tmp_path):
    f = tmp_path / "k.json"
    f.write_text(json.dumps({"k_ctrl": [["20 + 10*sin(theta2)", 0], [0, "10 + 20*cos(theta1)"]]}))
    a = run_json(capsys, "two-link", "--k-ctrl", str(f), "--duration", "1")
    b = run_json(capsys, "two-link", "--k-ctrl", K4_SHIFTED, "--duration", "1")
    assert a["k_ctrl"]["source"] == f"file {f}"
    assert a["supplied_J"] == pytest.approx(b["supplied_J"], rel=1e-12)
    assert a["theta_final_rad"] == pytest.approx(b["theta_final_rad"], abs=1e-12)
    t = tmp_path / "k.txt"
    t.write_text("# K4 + shift\n" + K4_SHIFTED + "\n")
    c = run_json(capsys, "two-link", "--k-ctrl", str(t), "--duration", "1")
    assert c["supplied_J"] == pytest.approx(b["supplied_J"], rel=1e-12)


def test_six_dof_arm_with_gravity(capsys):
    out = run_json(capsys, "ur5", "--duration", "1.5", "--wrench", "5,0,-5,0,0,0.5",
                   "--frequency", "0.8", "--damping", "0.3")
    assert out["excitation"]["tip_wrench"]["space"] == "se3"
    assert out["excitation"]["tip_wrench"]["wrench_frame"] == "world_aligned"
    assert out["wrench_frame"] == "world_aligned" and out["frame"] == "body"
    assert out["passive"] and out["supplied_J"] > 0.01
    assert out["balance_error_max_J"] <= 1e-8 * max(out["supplied_J"], out["dissipated_J"])


def test_plot_is_written(capsys, tmp_path):
    pytest.importorskip("matplotlib")
    target = tmp_path / "energy.png"
    out = run_json(capsys, "two-link", "--duration", "0.5", "--plot", str(target))
    assert out["plot"] == str(target)
    assert target.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert [p.name for p in tmp_path.iterdir()] == ["energy.png"]  # no temporary left


def test_expression_is_never_executed(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    for expr in ("__import__('pathlib').Path('PWNED').touch()",
                 "open('PWNED', 'w')", "[c for c in ().__class__.__base__.__subclasses__()]"):
        code, line = fail(capsys, "two-link", "--k-ctrl", expr)
        assert code == 2 and "not allowed" in line, line
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("argv, needle", [
    (["--k-ctrl", "sin(theta1).imag"], "not allowed"),
    (["--k-ctrl", "diag(theta1)"], "needs 2 arguments"),
    (["--k-ctrl", "theta7"], "unknown name 'theta7'"),
    (["--k-ctrl", "missing.json"], "no such file"),
    (["--duration", "-1"], "--duration"),
    (["--wrench", "1,2,3"], "--wrench: expected 2 values"),
    (["--damping", "1,2,3"], "damping"),
    (["--damping", "-1"], "positive semidefinite"),
    (["--q0", "1"], "--q0: expected 2 joint coordinates"),
    (["--theta0", "1"], "--theta0"),
    (["--frame", "tip"], "--frame"),
    (["--space", "planar", "--wrench-frame", "body", "--wrench", "1,0"], "wrench_frame"),
    (["--cycle", "0.3", "--joints", "1,1"], "--joints"),
    (["--plot", "out.txt"], "--plot"),
    (["--samples", "1"], "--samples"),
])
def test_bad_values_exit_2_with_one_line(capsys, argv, needle):
    code, line = fail(capsys, "two-link", "--duration", "0.2", *argv)
    assert code == 2 and needle in line, line


def test_bad_json_file_and_unknown_robot(capsys, tmp_path):
    f = tmp_path / "k.json"
    f.write_text("{not json")
    code, line = fail(capsys, "two-link", "--k-ctrl", str(f))
    assert code == 2 and "not valid JSON" in line
    f.write_text(json.dumps({"K": 1}))
    code, line = fail(capsys, "two-link", "--k-ctrl", str(f))
    assert code == 2 and "'k_ctrl' key" in line
    code, line = fail(capsys, "no-such-robot")
    assert code == 1


def test_failed_run_leaves_no_plot(capsys, tmp_path):
    pytest.importorskip("matplotlib")  # without it --plot is refused up front (exit 2)
    target = tmp_path / "e.png"
    # a field that turns NaN during the run (log of a negative number once ξ1 < ξ0_1 − 0.001):
    # analysis error, exit 1, no file
    code, line = fail(capsys, "two-link", "--duration", "1", "--k-ctrl",
                      "diag(10 + log(d1 + 0.001), 10)", "--torque=-5,0", "--plot", str(target))
    assert code == 1 and "not finite" in line
    assert not target.exists() and list(tmp_path.iterdir()) == []


def test_control_wrench_follows_the_load_rule(capsys):
    """``control --wrench F`` is the API's ``simulate(controller, T, sinusoid(F, f))`` with the
    default wrench_frame (world_aligned) and the rest point --q0 given as joint coordinates."""
    import numpy as np

    from stiffness_pin.control import (
        VariableStiffnessController,
        default_stiffness_expression,
        parse_stiffness_expression,
        simulate,
        sinusoid,
    )
    from stiffness_pin.robot import load_robot

    cli = run_json(capsys, "ur5", "--duration", "0.5", "--wrench", "5,0,-5,0,0,0.5",
                   "--frequency", "0.8", "--damping", "0.3", "--samples", "21")
    ur5 = load_robot("ur5")
    theta0 = ur5.theta_from_configuration(ur5.q0)
    K = parse_stiffness_expression(default_stiffness_expression(6), 6, theta0)
    api = simulate(VariableStiffnessController(ur5, K, damping=0.3, theta0=theta0), 0.5,
                   sinusoid(np.array([5, 0, -5, 0, 0, 0.5]), 0.8), samples=21)
    assert cli["supplied_J"] == pytest.approx(api.supplied[-1], rel=1e-12, abs=1e-15)
    assert cli["theta_final_rad"] == pytest.approx(api.theta[-1].tolist(), abs=1e-12)
    assert cli["theta0_rad"] == pytest.approx(theta0.tolist(), abs=0)


def test_k_ctrl_fifo_is_refused_at_once(capsys, tmp_path):
    import os

    fifo = tmp_path / "k.expr"
    os.mkfifo(fifo)  # reading it would block for ever: the bounded reader refuses it by stat
    code, line = fail(capsys, "two-link", "--duration", "0.2", "--k-ctrl", str(fifo))
    assert code == 2 and "FIFO" in line and "not a regular file" in line
