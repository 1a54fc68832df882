"""``stiffness-pin pose`` and ``stiffness-pin path`` (docs/guides/tasks.md): the same numbers as
the API, the files, and bad input as one-line errors with nothing written."""

from __future__ import annotations

import json

import numpy as np
import pytest

import stiffness_pin as sp
from stiffness_pin.cli.app import main
from stiffness_pin.taskspace import machining_setup, path_stiffness

TCP = "0,0,0.1,0,1.5707963267948966,0"
RPY = "0,1.5707963267948966,0"


@pytest.fixture(scope="module")
def poses_file(tmp_path_factory):
    s = machining_setup("ur5")
    P, _ = s.path()
    path = tmp_path_factory.mktemp("tasks") / "poses.csv"
    rows = ["x,y,z,roll,pitch,yaw"] + [",".join(f"{v!r}" for v in [*map(float, M[:3, 3]),
                                                                      0.0, np.pi / 2, 0.0])
                                       for M in P[:12:4]]
    path.write_text("\n".join(rows) + "\n")
    return path, P[:12:4]


def _run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_pose_json_is_the_api(capsys):
    code, out, err = _run(capsys, "pose", "ur5", "--tcp", TCP, "--xyz", "0.5,0.01,0.25", "--rpy",
                          RPY, "--force", "-200,0,-100", "--free-axis", "z", "--samples", "2",
                          "--format", "json")
    assert code == 0, err
    data = json.loads(out)
    arm = sp.load_robot("ur5", tcp=[float(x) for x in TCP.split(",")])
    M = np.eye(4)
    import pinocchio as pin

    M[:3, :3], M[:3, 3] = pin.rpy.rpyToMatrix(0, np.pi / 2, 0), [0.5, 0.01, 0.25]
    res = sp.taskspace.pose_stiffness(arm, M, arm.nominal_stiffness, [-200, 0, -100],
                                      free_axis="z", samples=2)
    best = data["solutions"][0]
    for key in ("q", "pose_error", "phi", "compliance_along_force", "deflection"):
        assert key in best
    assert best["compliance_along_force"] == res.best.compliance_along_force
    np.testing.assert_allclose(best["deflection"], res.best.deflection, rtol=0, atol=0)


def test_path_writes_csv_plot_and_json(capsys, poses_file, tmp_path):
    path, P = poses_file
    out_csv, out_png = tmp_path / "out.csv", tmp_path / "out.png"
    code, out, err = _run(capsys, "path", "ur5", str(path), "--tcp", TCP, "--force",
                          "0,-200,-100", "--free-axis", "z", "--samples", "4", "--compensate",
                          "-o", str(out_csv), "--plot", str(out_png), "--format", "json")
    assert code == 0, err
    data = json.loads(out)
    assert set(data["summary"]["strategies"]) == {"fixed", "pointwise", "planned"}
    assert len(data["points"]) == 3 and "compensated_q" in data["points"][0]
    arm = sp.load_robot("ur5", tcp=[float(x) for x in TCP.split(",")])
    res = path_stiffness(arm, P, arm.nominal_stiffness, [0, -200, -100], free_axis="z",
                         samples=4)
    for name, s in res.strategies.items():
        assert data["summary"]["strategies"][name]["mean_deflection"] == pytest.approx(
            s.summary()["mean_deflection"], rel=1e-9)
    lines = out_csv.read_text().splitlines()
    assert lines[0].startswith("point,x,y,z,fx,fy,fz,phi_fixed") and len(lines) == 4
    assert out_png.read_bytes()[:4] == b"\x89PNG"


def test_path_forces_file(capsys, poses_file, tmp_path):
    path, _ = poses_file
    forces = tmp_path / "forces.csv"
    forces.write_text("fx,fy,fz\n0,-200,-100\n0,-200,-100\n0,-200,-100\n")
    code, out, err = _run(capsys, "path", "ur5", str(path), "--tcp", TCP, "--forces",
                          str(forces), "--free-axis", "z", "--samples", "2", "--quiet")
    assert code == 0, err
    assert "planned" in out and "fixed" in out


def _bad(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    return str(p)


@pytest.mark.parametrize(("case", "code", "match"), [
    ("bad_row", 2, r"line 3 \(row 2\): expected 6 values"),
    ("quaternion", 2, r"line 2 \(row 1\): the quaternion"),
    ("zero_force", 2, "force is zero"),
    ("zero_force_row", 2, r"line 2 \(row 1\): the force is zero"),
    ("no_force", 2, "--force"),
    ("unreachable", 1, "path point 1 of 2 is out of reach"),
    ("no_redundancy", 2, "no redundancy to use"),
])
def test_bad_input_is_one_line_and_writes_nothing(capsys, tmp_path, case, code, match):
    good = "x,y,z,roll,pitch,yaw\n0.5,0.01,0.25,0,1.5707963267948966,0\n"
    poses = {"bad_row": good + "0.5,0.02,0.25,0,1.57\n",
             "quaternion": "x,y,z,qx,qy,qz,qw\n0.5,0.01,0.25,0,0.7,0,0.8\n",
             "unreachable": good + "3,0,0.3,0,1.5707963267948966,0\n"}.get(case, good)
    argv = ["path", "ur5", _bad(tmp_path, "p.csv", poses), "--free-axis", "z", "--samples",
            "2", "-o", str(tmp_path / "out.csv"), "--plot", str(tmp_path / "out.png")]
    if case != "no_redundancy":
        argv += ["--tcp", TCP]
    if case == "zero_force":
        argv += ["--force", "0,0,0"]
    elif case == "zero_force_row":
        argv += ["--forces", _bad(tmp_path, "f.csv", "fx,fy,fz\n0,0,0\n")]
    elif case != "no_force":
        argv += ["--force", "0,-200,-100"]
    got, out, err = _run(capsys, *argv)
    assert got == code, err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert pytest.importorskip("re").search(match, err), err
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        {"p.csv", *(["f.csv"] if case == "zero_force_row" else [])})


def test_pose_errors(capsys):
    code, _, err = _run(capsys, "pose", "ur5", "--xyz", "0.4,0.1,0.4", "--rpy", "0,0,0",
                        "--force", "0,0,-100", "--free-axis", "z")
    assert code == 2 and "no redundancy to use" in err
    code, _, err = _run(capsys, "pose", "ur5", "--xyz", "3,0,0", "--rpy", "0,0,0", "--force",
                        "0,0,-100")
    assert code == 1 and len(err.strip().splitlines()) == 1
    code, _, err = _run(capsys, "pose", "ur5", "--xyz", "0.4,0.1", "--rpy", "0,0,0", "--force",
                        "0,0,-100")
    assert code == 2 and "--xyz" in err
