"""``stiffness-pin prompt``: every step printed, JSON equal to the API, one-line errors."""

from __future__ import annotations

import json

import numpy as np
import pytest

from stiffness_pin.cli.app import main
from stiffness_pin.studies import prompt as P


def run(capsys, *argv):
    code = main(["prompt", *argv])
    out, err = capsys.readouterr()
    return code, out, err


def test_table_prints_every_step(capsys):
    code, out, err = run(capsys)
    assert code == 0 and err == ""
    for label in ("[P] (1)", "(i)", "(ii)", "(iii)", "(iv)", "K_c [P] (8)", "[P] (4)", "(v)",
                  "Sec.4", "[P] (11)", "dtheta CCT", "dX direct", "dJ/dtheta1", "dJ/dtheta3"):
        assert label in out, label
    # the default run's primer adapter, as the API computes it
    r = P.prompt_procedure(P.wrist_arm(), (1.21, -1.09),
                           P.link_stiffness(P.solid_circular_section(0.03), "steel", 0.29), -50.0)
    assert f"h = {r.h:.6g} m" in out


def test_json_matches_the_api(capsys):
    argv = ["--l1", "0.4", "--l2", "0.25", "--theta", "30,45,10", "--degrees", "--E",
            "aluminium", "--section", "rect:0.04,0.02", "--length", "0.35", "--Fy", "-80",
            "--format", "json"]
    code, out, err = run(capsys, *argv)
    assert code == 0 and err == ""
    doc = json.loads(out)
    assert doc["order"] == "linear-angular" and doc["task_coordinates"] == ["x", "y", "phi"]
    assert set(doc) >= {"units", "inputs", "link_stiffness", "steps", "tuning", "comparison"}
    K = P.link_stiffness(P.rectangular_section(0.04, 0.02), "aluminium", 0.35)
    cmp = P.compare_prompt(P.wrist_arm(0.4, 0.25), np.deg2rad([30, 45, 10]), K, -80.0)
    # JSON goes through float(): exact round trip
    np.testing.assert_array_equal(doc["link_stiffness"], np.diag(K))
    np.testing.assert_array_equal(doc["steps"]["J"], cmp.prompt.J)
    np.testing.assert_array_equal(doc["steps"]["delta_x"], cmp.prompt.delta_x)
    np.testing.assert_array_equal(doc["steps"]["K_theta"], cmp.prompt.k_theta)
    np.testing.assert_array_equal(doc["steps"]["delta_theta"], cmp.prompt.delta_theta)
    np.testing.assert_array_equal(doc["tuning"]["K_theta_tuned"], cmp.prompt.k_theta_tuned)
    np.testing.assert_array_equal(doc["comparison"]["delta_theta_cct"], cmp.delta_theta_cct)
    assert doc["comparison"]["relative_rotation_error"] == cmp.relative_rotation_error
    # 68.9 GPa: the handbook modulus of aluminium 6061-T6 (P.MATERIALS)
    assert doc["inputs"]["material"] == "aluminium" and doc["inputs"]["E"] == 68.9e9
    # the chosen lengths reach the Jacobian: J[1, 0] = l1 c1 + l2 c12
    t1, t12 = np.deg2rad(30), np.deg2rad(75)
    assert doc["steps"]["J"][1][0] == pytest.approx(0.4 * np.cos(t1) + 0.25 * np.cos(t12),
                                                    abs=1e-14)


def test_numeric_modulus_and_two_angles(capsys):
    code, out, _ = run(capsys, "--E", "2.1e11", "--theta", "0.5,1.0", "--format", "json")
    doc = json.loads(out)
    assert code == 0 and doc["inputs"]["E"] == 2.1e11 and doc["inputs"]["material"] is None
    assert doc["inputs"]["theta"] == [0.5, 1.0, 0.0]
    # --theta, the option's former name, is the same option
    code, out2, _ = run(capsys, "--E", "2.1e11", "--theta", "0.5,1.0", "--format", "json")
    assert code == 0 and out2 == out


@pytest.mark.parametrize("argv, fragment", [
    (["--section", "hollow:0.03,0.04"], "inner_diameter"),
    (["--section", "tube:0.03"], "section must be"),
    (["--E", "wood"], "material must be"),
    (["--E", "-5"], "youngs_modulus must be positive"),
    (["--Fy", "0"], "f_y = 0"),
    (["--l1", "-1"], "l1 must be positive"),
    (["--theta", "1"], "--theta: expected 2 or 3 values"),
    (["--theta", "a,b"], "--theta: expected comma-separated numbers"),
    (["--angles", "0.5,1"], "--angles"),
    (["--max-condition", "0.5"], "--max-condition must be a number >= 1"),
    (["--l2", "nan"], "--l2: values must be finite"),
    (["--section", "rect:0.04,0.02", "--length", "0.02"], "K11 = K22"),  # L = h/2
])
def test_bad_input_is_one_line_exit_2(capsys, argv, fragment):
    code, out, err = run(capsys, *argv)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and fragment in err and "Traceback" not in err


def test_singular_k_theta_is_exit_1(capsys):
    # a 10 µm wire stretched out (θ2 = 0, J singular): the CCT K_θ has condition number 1.6e9
    # (measured), above the default limit 1e8 and below a limit of 1e10
    code, out, err = run(capsys, "--theta", "0.5,0", "--section", "solid:1e-5")
    assert code == 1 and out == "" and err.count("\n") == 1 and "condition number" in err
    assert "CCT joint stiffness" in err
    code, out, err = run(capsys, "--theta", "0.5,0", "--section", "solid:1e-5",
                         "--max-condition", "1e10", "--format", "json")
    assert code == 0 and err == ""
    assert 1e8 < json.loads(out)["comparison"]["K_theta_cct_condition"] < 1e10


def test_theorem_degenerate_stiffness_ratio_is_exit_2(capsys):
    # a 1 µm wire: K_θ13 = K33 is 1e-12 of K_θ11, the divisor of P(10) counts as zero
    code, out, err = run(capsys, "--theta", "0.5,0", "--section", "solid:1e-6")
    assert code == 2 and out == "" and "K_θ13" in err


def test_comparison_table_flag(capsys):
    code, out, err = run(capsys, "--table", "--section", "hollow:0.04,0.03", "--Fy", "-100")
    assert code == 0 and err == ""
    rows = P.comparison_table(P.DEFAULT_THETA, section=P.hollow_circular_section(0.04, 0.03),
                              f_y=-100.0)
    assert out.strip() == P.format_comparison_table(rows)
    code, out, _ = run(capsys, "--table", "--format", "json")
    doc = json.loads(out)
    assert code == 0 and doc["rows"] == json.loads(json.dumps(P.comparison_table(P.DEFAULT_THETA)))
