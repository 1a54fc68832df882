"""docs/reproductions.md is what docs/scripts/reproductions.py generates, and the papers' numbers.

The script computes every table of the page with the public API; this test runs the same
generation in memory and compares it with the committed page (a change in a number shows as a
failure: rerun ``python docs/scripts/reproductions.py``). It then asserts the papers' printed
numbers (to their printed digits) and the observations of [G] Sec. VI on the same runs.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from support import load_file_module

from stiffness_pin import studies
from stiffness_pin.studies import closed_paths, stewart, tables

ROOT = Path(__file__).resolve().parent.parent
SCRIPT = ROOT / "docs" / "scripts" / "reproductions.py"


def _load_script():
    return load_file_module(SCRIPT, "docs_reproductions")


@pytest.fixture(scope="module")
def script():
    return _load_script()


@pytest.fixture(scope="module")
def numbers(script):
    return script.compute()


def test_the_committed_page_is_what_the_script_generates(script, numbers):
    text = script.PAGE.read_text(encoding="utf-8")
    generated = script.render(text, script.blocks(numbers))
    assert generated == text, (
        "docs/reproductions.md is not what docs/scripts/reproductions.py generates: the numbers "
        "changed; run python docs/scripts/reproductions.py and review the diff")


def test_every_observation_on_the_page_holds(script, numbers):
    for claim, ok, evidence in (script.fig5_observations(numbers.fig5)
                                + script.fig7_observations(numbers.t3, numbers.se3,
                                                           numbers.fig5)):
        assert ok, f"{claim}: {evidence}"


def test_the_render_rejects_unknown_and_missing_blocks(script):
    with pytest.raises(KeyError):
        script.render("<!-- generated: nope -->\n<!-- /generated: nope -->", {})
    with pytest.raises(KeyError):
        script.render("no blocks", {"steps": "x"})
    assert script.num(1e-12) == "≈ 0" and script.num(0.0) == "0" and script.num(12.96) == "13.0"
    assert script.num(1e-5, scale=1e6) == "≈ 0" and script.num(1.5e-7) == "1.50e-7"


# -- the papers' printed numbers ---------------------------------------------------------------

def test_two_link_parameters_are_the_papers():
    # [G] Sec. VI-A: l1, l2, tau0, xi0, the circle (60), (61)-(67), 7200 steps
    robot = closed_paths.two_link_robot()
    assert robot.nv == 2 and studies.PAPER_STEPS == 7200
    np.testing.assert_array_equal(closed_paths.TWO_LINK_TAU0, [10, 20])
    np.testing.assert_array_equal(closed_paths.TWO_LINK_THETA0, [1.21, -1.09])
    np.testing.assert_array_equal(closed_paths.TWO_LINK_CENTER, [0.25, 0.30])
    assert closed_paths.TWO_LINK_RADIUS == 0.08
    K = closed_paths.TWO_LINK_K
    np.testing.assert_array_equal(K["K1"], np.diag([10, 20]))
    np.testing.assert_array_equal(K["K2"], [[10, 0], [10, 20]])
    xi = np.array([0.3, -0.7])
    np.testing.assert_allclose(K["K3"](xi), np.diag([10 * np.sin(xi[0]), 20 * np.cos(xi[1])]))
    np.testing.assert_allclose(K["K4"](xi), np.diag([10 * np.sin(xi[1]), 20 * np.cos(xi[0])]))
    for name, c in (("c1", [5, 10]), ("c2", [10, 20]), ("c3", [15, 30])):
        np.testing.assert_array_equal(closed_paths.TWO_LINK_C[name], c)
    # the tip reaches the circle's start at l1 = 0.29 m, l2 = 0.23 m
    path = closed_paths.two_link_path(36)
    tip = robot.tip_placement(robot.configuration_from_theta(path.theta[0])).translation
    np.testing.assert_allclose(tip[:2], [0.33, 0.30], atol=1e-9)


def test_stewart_parameters_are_the_papers():
    # [G] (69) and the stiffnesses and c printed after (71)
    for name, p in (("O", [0, 0, 0]), ("P", [7, 0, 0]), ("Q", [3.5, 6, 0])):
        np.testing.assert_array_equal(stewart.BASE[name], p)
    for name, p in (("r", [10, 4, 12]), ("s", [14, 8, 16]), ("t", [14.5, 1.1, 16.5])):
        np.testing.assert_array_equal(stewart.PLATFORM[name], p)
    np.testing.assert_array_equal(stewart.STEWART_K["K1"], np.diag([1, 2, 3, 4, 5, 6]))
    np.testing.assert_array_equal(stewart.STEWART_K["K2"], [
        [1, 1, 0, 1, 0, 2], [0, 2, 1, 0, 10, 0], [2, 0, 3, 0, 0, 0],
        [0, 0, 0, 4, 2, 0], [2, 0, 3, 0, 5, 0], [0, 0, 0, 3, 2, 6]])
    for name, v in (("c1", 0.5), ("c2", 1.0), ("c3", 1.5)):
        np.testing.assert_array_equal(stewart.STEWART_C[name], np.full(6, v))


def test_table_iv_as_printed_and_its_skew_part():
    # [G] Table IV, to its printed digits
    np.testing.assert_array_equal(tables.TABLE_IV_R0, [[0.9843, -0.0807, 0.1567],
                                                       [0.0764, 0.9965, 0.0332],
                                                       [-0.1588, -0.0207, 0.9871]])
    np.testing.assert_array_equal(tables.TABLE_IV_M0, [0.0705, -2.4331, 1.0767])
    K = tables.TABLE_IV_K
    np.testing.assert_array_equal(K, [[18.4938, 7.3535, -1.5249],
                                      [8.4302, 27.5198, -3.7162],
                                      [0.9082, -3.6457, 13.6723]])
    # (87)/(93): skew(K_C*) = ½[m0]; 4-decimal rounding of K and m0 allows 7.5e-5
    gap = np.abs(0.5 * (K - K.T) - 0.5 * pin.skew(tables.TABLE_IV_M0)).max()
    assert gap <= 7.5e-5
    np.testing.assert_allclose(np.linalg.eigvalsh(0.5 * (K + K.T)), [11.889, 15.109, 32.688],
                               atol=5e-4)


def test_table_v_as_printed_and_the_rotations_it_predicts():
    np.testing.assert_array_equal(tables.TABLE_V_DM, [[0.5295, -0.4180, -3.5344],
                                                      [1.8026, 1.1485, -1.4490],
                                                      [0.7633, -0.0896, -2.9031],
                                                      [0.7895, 2.4847, 0.1006]])
    np.testing.assert_array_equal(tables.TABLE_V_ERRORS, [0.0499, 0.0609, 0.0678, 0.0683])
    assert tables.TABLE_V_ROWS == (1, 2, 4, 5)
    rotations = np.linalg.norm(np.linalg.solve(tables.TABLE_IV_K, tables.TABLE_V_DM.T), axis=0)
    np.testing.assert_allclose(rotations, [0.2855, 0.1427, 0.2358, 0.0974], atol=5e-5)
    ratio = tables.TABLE_V_ERRORS / rotations
    assert 0.17 <= ratio.min() < 0.18 and 0.70 <= ratio.max() < 0.71


# -- the observations of [G] Sec. VI, on the page's runs ----------------------------------------

def test_fig5_point_functions_and_work(numbers):
    lp = numbers.fig5
    assert lp.full["CCT K1"].steps == 7200
    for label in ("CCT K1", "CCT K2", "CCT K3", "ECT K1 c1", "ECT K1 c2", "ECT K1 c3"):
        assert 0.45 < lp.ratio(label) < 0.55, label       # a first-order error: halves
    for label in ("CT K1", "CCT K4", "ECT K2 c1"):
        assert 0.95 < lp.ratio(label) < 1.05, label       # a finite closure
    w = [lp.full[f"ECT K1 {c}"].work_cartesian for c in ("c1", "c2", "c3")]
    np.testing.assert_allclose(np.array(w) / w[0], [1, 2, 3], rtol=2e-3)  # linear in |c|
    assert abs(lp.full["CT K1"].work_cartesian) > 2.0                    # CT does net work
    joint_k1 = [lp.full[label].work_joint for label in lp.full if " K1" in label]
    assert max(joint_k1) - min(joint_k1) < 1e-9 and max(abs(x) for x in joint_k1) < 1e-9
    for label in ("CCT K1", "CCT K2", "CCT K3", "CCT K4"):           # Proposition 3
        r = lp.full[label]
        assert abs(r.work_cartesian - r.work_joint) < 5e-3, label


def test_fig7_point_functions_and_work(numbers):
    for lp in (numbers.t3, numbers.se3):
        for label in ("CCT K1", "CCT K2", "CCT K3"):
            assert 0.45 < lp.ratio(label) < 0.55, label
        for label in ("CT K1", "CCT K4", "ECT K2 c1"):
            assert 0.95 < lp.ratio(label) < 1.1, label
        for label in ("CCT K2", "CCT K4"):
            assert abs(lp.full[label].work_cartesian) > 5.0, label
        for label in ("CCT K1", "CCT K2", "CCT K3", "CCT K4"):
            r = lp.full[label]
            assert abs(r.work_cartesian - r.work_joint) < 0.1, label


def test_fig8_the_wrench_from_skew(numbers):
    d_full, d_half = numbers.fig8
    assert d_full < 2e-3 and 0.45 < d_full / d_half < 0.55
