"""The hardening corpus of issue 12: what users and fuzzing hit, one class per row.

Every input is generated in a temporary folder (URDFs with each defect, a FIFO, a symlink, a
character device when run as root, matrix files that are complex, boolean, too deep or out of
range). Each bad input must give its exit code, one line on stderr starting with
``stiffness-pin`` and naming the problem, no traceback, no Python warning, nothing on stdout and
no file left behind; the good ones (spec-valid files yourdfpy rejects, a joint and a link with
the same name, a one-joint chain, values with a minus sign, output onto a symlink, a device or a
file with its own mode) must work and give the right numbers. Some cases run as real processes
(marked ``process``: ``pytest -m "not process"`` skips them in the inner loop, CI runs all): a
600-joint chain under a 2 GB address-space limit, SIGTERM in the middle of writing
``map --workers 2 -o out.csv``, Ctrl-C of a parallel map, a closed stdout, and progress with
stderr on a pipe or a terminal. They wait for events (the child's first progress line, a
reader registered on a FIFO), never for a fixed time.
"""

from __future__ import annotations

import json
import os
import resource
import select
import signal
import stat
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import stiffness_pin as sp
from stiffness_pin.cli.app import main
from stiffness_pin.errors import InvalidInputError, RobotModelError
from stiffness_pin.robot import build_robot
from stiffness_pin.urdf import MAX_JOINTS, check_urdf, read_urdf

RRP = Path(__file__).resolve().parent / "data" / "rrp_arm.urdf"

# -- generated inputs -------------------------------------------------------------------------

ARM = """<robot name="arm">
  <link name="base"/>
  <link name="l1">{inertial}</link>
  <link name="l2"/>
  <link name="tip"/>
  <joint name="j1" type="{type1}"><parent link="base"/><child link="l1"/>
    <axis xyz="{axis}"/><limit {limit} effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0.5 0 0"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="1" velocity="1"/>
  </joint>
  <joint name="tool" type="fixed"><parent link="l2"/><child link="tip"/><origin xyz="0.4 0 0"/>
  </joint>
</robot>
"""


def arm(inertial: str = "", type1: str = "revolute", axis: str = "0 0 1",
        limit: str = 'lower="-2" upper="2"') -> str:
    return ARM.format(inertial=inertial, type1=type1, axis=axis, limit=limit)


def chain(n: int) -> str:
    """A serial chain of ``n`` revolute joints, 0.1 m apart, axes alternating y and z."""
    links = "".join(f'<link name="l{i}"/>' for i in range(n + 1))
    joints = "".join(
        f'<joint name="j{i}" type="revolute"><parent link="l{i}"/><child link="l{i + 1}"/>'
        f'<origin xyz="0 0 0.1"/><axis xyz="0 {i % 2} {1 - i % 2}"/>'
        f'<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>' for i in range(n))
    return f'<robot name="c{n}">{links}{joints}</robot>'


def inertial(mass: str = "1", ixx: str = "0.1") -> str:
    return (f'<inertial><mass value="{mass}"/><inertia ixx="{ixx}" iyy="0.1" izz="0.1" '
            'ixy="0" ixz="0" iyz="0"/></inertial>')


#: a double pendulum moving in the world y-z plane (joints about x, links along z)
PENDULUM_YZ = """<robot name="pend_yz">
  <link name="base"/><link name="l1"/><link name="l2"/><link name="tip"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="1 0 0"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0 0 0.5"/><axis xyz="1 0 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <joint name="t" type="fixed"><parent link="l2"/><child link="tip"/><origin xyz="0 0 0.4"/></joint>
</robot>
"""

#: a joint and a link both called "hip" (anymal_c, b1-z1), the tip a leaf link
SAME_NAMES = """<robot name="leg">
  <link name="base"/><link name="hip"/><link name="thigh"/><link name="shin"/>
  <link name="foot"/><link name="other"/>
  <joint name="hip" type="revolute"><parent link="base"/><child link="hip"/><axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="thigh" type="revolute"><parent link="hip"/><child link="thigh"/>
    <origin xyz="0 0 -0.3"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="knee" type="revolute"><parent link="thigh"/><child link="shin"/>
    <origin xyz="0 0 -0.3"/><axis xyz="0 1 0"/><limit lower="-2" upper="0" effort="1" velocity="1"/>
  </joint>
  <joint name="ankle" type="fixed"><parent link="shin"/><child link="foot"/>
    <origin xyz="0 0 -0.3"/></joint>
  <joint name="other" type="revolute"><parent link="base"/><child link="other"/>
    <origin xyz="0.2 0 0"/><axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
"""


@pytest.fixture
def inputs(tmp_path):
    """Every generated input of the corpus, in ``tmp_path`` (the run's working folder)."""
    w = {}

    def put(name: str, text: str | bytes) -> None:
        p = tmp_path / name
        (p.write_bytes if isinstance(text, bytes) else p.write_text)(text)
        w[name] = p

    put("arm.urdf", arm())
    put("doctype.urdf", '<?xml version="1.0"?>\n<!DOCTYPE robot [<!ENTITY len "0.5">]>\n'
        + arm().replace('xyz="0.5 0 0"', 'xyz="&len; 0 0"'))
    put("planar_joint.urdf", arm(type1="planar"))
    put("huge_axis.urdf", arm(axis="1e160 0 0"))
    put("mass_nan.urdf", arm(inertial("nan")))
    put("mass_negative.urdf", arm(inertial("-1")))
    put("mass_huge.urdf", arm(inertial("1e308")))
    put("inertia_negative.urdf", arm(inertial(ixx="-0.1")))
    put("no_lower_upper.urdf", arm(limit=""))  # spec-valid: lower = upper = 0 by default
    put("equal_limits.urdf", arm(limit='lower="0.5" upper="0.5"'))
    put("huge_limits.urdf", arm(limit='lower="-1e308" upper="1e308"'))
    attrs = " ".join(f'a{i}="1"' for i in range(100_000))
    put("attributes.urdf", arm().replace('<robot name="arm">', f'<robot name="arm" {attrs}>'))
    put("links.urdf", chain(2100))
    put("c600.urdf", chain(600))
    put("latin1.urdf", arm().replace("arm", "arm\xe9").encode("latin-1"))
    put("same_names.urdf", SAME_NAMES)
    put("pend_yz.urdf", PENDULUM_YZ)
    os.mkfifo(tmp_path / "fifo.urdf")
    w["fifo.urdf"] = tmp_path / "fifo.urdf"
    os.mkfifo(tmp_path / "fifo_out.csv")
    w["fifo_out.csv"] = tmp_path / "fifo_out.csv"
    os.symlink(tmp_path / "arm.urdf", tmp_path / "link.urdf")
    os.symlink(tmp_path / "nowhere.urdf", tmp_path / "dangling.urdf")
    (tmp_path / "folder.urdf").mkdir()
    # matrix files for --joint-stiffness
    np.save(tmp_path / "complex.npy", np.eye(6) * (1 + 1j))
    for name in ("link.urdf", "dangling.urdf", "folder.urdf", "complex.npy"):
        w[name] = tmp_path / name
    put("bool.json", json.dumps([True] * 6))
    put("int_huge.json", "[" + str(10**400) + ", 1, 1, 1, 1, 1]")
    put("deep.json", "[" * 3000 + "]" * 3000)
    put("indefinite.csv", "\n".join(",".join(str(v) for v in row)
                                    for row in np.diag([1e4, 1e4, -1e4, 1e4, 1e4, 1e4])))
    put("asymmetric.csv", "\n".join(",".join(str(v) for v in row)
                                    for row in np.eye(6) * 1e4 + np.eye(6, k=1) * 5e3))
    put("latin1.csv", "1e4,\xe9\n".encode("latin-1"))
    put("k_secret.txt", "SECRET_TOKEN + [[1, 2], [3")
    return w


# -- the corpus of bad inputs -------------------------------------------------------------------

LONG = "9" * 20_000

#: (id, argv, environment, exit code, words the one line must contain)
CORPUS = [
    # loader: structure, numbers, declarations
    ("DOCTYPE entity", ["info", "{doctype.urdf}"], {}, 1, ["doctype.urdf", "DOCTYPE"]),
    ("planar joint", ["info", "{planar_joint.urdf}"], {}, 1, ["'j1'", "planar"]),
    ("axis of 1e160", ["info", "{huge_axis.urdf}"], {}, 1, ["'j1' axis", "at most"]),
    ("mass NaN", ["info", "{mass_nan.urdf}"], {}, 1, ["'l1'", "mass", "finite"]),
    ("mass negative", ["info", "{mass_negative.urdf}"], {}, 1, ["'l1'", "mass", "non-negative"]),
    ("mass 1e308", ["info", "{mass_huge.urdf}"], {}, 1, ["'l1'", "mass", "at most"]),
    ("inertia negative", ["info", "{inertia_negative.urdf}"], {}, 1, ["ixx", "non-negative"]),
    # loader: resources
    ("100 000 attributes", ["info", "{attributes.urdf}"], {}, 1,
     ["100001 attributes", "at most 256"]),
    ("2101 links", ["info", "{links.urdf}"], {}, 1, ["2101 links", "2000"]),
    ("600 joints", ["info", "{c600.urdf}"], {}, 1,
     ["600 movable joints", f"limit of {MAX_JOINTS}", "STIFFNESS_PIN_MAX_JOINTS"]),
    ("joint bound from the environment", ["info", "{arm.urdf}"],
     {"STIFFNESS_PIN_MAX_JOINTS": "1"}, 1, ["2 movable joints", "limit of 1"]),
    ("joint bound not a number", ["info", "{arm.urdf}"], {"STIFFNESS_PIN_MAX_JOINTS": "abc"}, 1,
     ["STIFFNESS_PIN_MAX_JOINTS", "positive integer"]),
    ("file larger than the bound", ["info", "{arm.urdf}"],
     {"STIFFNESS_PIN_MAX_URDF_BYTES": "100"}, 1, ["larger than", "STIFFNESS_PIN_MAX_URDF_BYTES"]),
    ("FIFO as the URDF", ["info", "{fifo.urdf}"], {}, 1, ["fifo.urdf", "FIFO"]),
    ("/dev/zero as the URDF", ["info", "/dev/zero"], {}, 1, ["/dev/zero", "character device"]),
    ("folder as the URDF", ["info", "{folder.urdf}"], {}, 1, ["folder.urdf", "directory"]),
    ("dangling symlink", ["info", "{dangling.urdf}"], {}, 1, ["dangling.urdf", "no such file"]),
    ("not UTF-8", ["info", "{latin1.urdf}"], {}, 1, ["latin1.urdf", "UTF-8"]),
    ("branched tree without a tip", ["analyze", "{same_names.urdf}", "--joint-stiffness", "10"],
     {}, 1, ["--tip", "foot", "other"]),
    ("singular configuration names the ways out", ["analyze", "ur5", "--q", "0,0,0,0,0,0"], {},
     1, ["singular", "--q random:SEED", "--singular pinv"]),
    # joint stiffness
    ("zero K_θ", ["analyze", "ur5", "--joint-stiffness", "0"], {}, 2,
     ["--joint-stiffness", "positive definite", "--allow-indefinite"]),
    ("negative K_θ", ["analyze", "ur5", "--joint-stiffness", "-1e4,1e4,1e4,1e4,1e4,1e4"], {}, 2,
     ["--joint-stiffness", "positive definite", "-1e+04"]),
    ("indefinite K_θ file", ["analyze", "ur5", "--joint-stiffness", "{indefinite.csv}"], {}, 2,
     ["--joint-stiffness", "positive definite"]),
    ("asymmetric K_θ file", ["analyze", "ur5", "--joint-stiffness", "{asymmetric.csv}"], {}, 2,
     ["--joint-stiffness", "symmetric positive definite"]),
    ("complex K_θ", ["analyze", "ur5", "--joint-stiffness", "{complex.npy}"], {}, 2,
     ["--joint-stiffness", "complex.npy", "real numbers"]),
    ("boolean K_θ", ["analyze", "ur5", "--joint-stiffness", "{bool.json}"], {}, 2,
     ["--joint-stiffness", "bool.json", "bool"]),
    ("JSON integer beyond the float range", ["map", "ur5", "-n", "5", "--joint-stiffness",
                                             "{int_huge.json}"], {}, 2,
     ["--joint-stiffness", "int_huge.json"]),
    ("3000-deep JSON", ["analyze", "ur5", "--joint-stiffness", "{deep.json}"], {}, 2,
     ["--joint-stiffness", "nested too deeply"]),
    ("non-UTF-8 CSV", ["analyze", "ur5", "--joint-stiffness", "{latin1.csv}"], {}, 2,
     ["--joint-stiffness", "latin1.csv", "UTF-8"]),
    ("file name too long", ["analyze", "ur5", "--joint-stiffness", "k" * 5000 + ".json"], {}, 2,
     ["File name too long"]),
    # huge values and sizes
    ("wrench of 1e300", ["analyze", "ur5", "--wrench", "1e300,0,0,0,0,0"], {}, 2,
     ["--wrench", "at most 1e+15"]),
    ("q of 1e200", ["analyze", "ur5", "--q", "1e200,0,0,0,0,0"], {}, 2, ["--q", "at most"]),
    ("stiffness of 1e308", ["analyze", "ur5", "--joint-stiffness", "1e308"], {}, 2,
     ["--joint-stiffness", "at most"]),
    ("a trillion samples", ["map", "ur5", "-n", "1000000000000"], {}, 2, ["-n/--samples"]),
    ("grid whose product overflows int64",
     ["map", "ur5", "--grid", "shoulder_pan_joint=0:1:10000000",
      "--grid", "shoulder_lift_joint=0:1:10000000", "--grid", "elbow_joint=0:1:10000000"], {}, 2,
     ["--grid", "too many"]),
    # output files
    ("empty output name", ["analyze", "ur5", "-o", ""], {}, 2, ["--output", "empty file name"]),
    ("output name ending in /", ["analyze", "ur5", "-o", "{tmp}/out/"], {}, 2,
     ["--output", "folder name"]),
    ("output onto a FIFO without a reader", ["map", "ur5", "-n", "5", "-o", "{fifo_out.csv}"],
     {}, 2, ["fifo_out.csv", "no reader"]),
    # messages and options
    ("a long value is quoted cut", ["analyze", "ur5", "--q", LONG], {}, 2, ["--q", "…"]),
    ("--k-ctrl file content is not echoed", ["control", "two-link", "--k-ctrl",
                                             "{k_secret.txt}", "--quiet"], {}, 2,
     ["--k-ctrl", "k_secret.txt", "syntax error"]),
    ("shape-mismatched @ in --k-ctrl", ["control", "two-link", "--k-ctrl",
                                        "[[1, 2]] @ [[1, 2]]", "--quiet"], {}, 2,
     ["--k-ctrl", "cannot be evaluated"]),
    ("--tcp of two numbers", ["analyze", "ur5", "--tcp", "0.1,0.2"], {}, 2,
     ["--tcp", "x,y,z"]),
    ("loop of 1e11 steps", ["loop", "two-link", "--steps", "100000000000"], {}, 2,
     ["--steps", "1000000"]),
    ("control for 1e300 s", ["control", "two-link", "--duration", "1e300", "--quiet"], {}, 2,
     ["--duration", "at most 1000 s"]),
    ("non-UTF-8 data for identify", ["identify", "joints", "ur5", "{latin1.csv}"], {}, 1,
     ["latin1.csv", "UTF-8"]),
]


def _argv(argv: list[str], inputs: dict, tmp: Path) -> list[str]:
    out = []
    for a in argv:
        a = a.replace("{tmp}", str(tmp))
        for name, path in inputs.items():
            a = a.replace("{" + name + "}", str(path))
        out.append(a)
    return out


def _listing(folder: Path) -> list[tuple[str, int]]:
    """Every entry (hidden ones too) with its type bits and size: what a run may not change."""
    return sorted((str(p.relative_to(folder)), os.lstat(p).st_mode, os.lstat(p).st_size)
                  for p in folder.rglob("*"))


def _one_clean_line(err: str, out: str) -> str:
    assert "Traceback" not in err and "Traceback" not in out
    assert "Warning" not in err and "warnings.warn" not in err  # no Python warning text
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("stiffness-pin")
    assert "internal error" not in lines[0]
    return lines[0]


@pytest.mark.parametrize("argv,env,code,words", [c[1:] for c in CORPUS],
                         ids=[c[0] for c in CORPUS])
def test_bad_input(argv, env, code, words, inputs, tmp_path, capfd, monkeypatch):
    monkeypatch.chdir(tmp_path)
    for k, v in env.items():
        monkeypatch.setenv(k, v)
    before = _listing(tmp_path)
    t0 = time.perf_counter()
    assert main(_argv(argv, inputs, tmp_path)) == code
    elapsed = time.perf_counter() - t0
    out, err = capfd.readouterr()
    line = _one_clean_line(err, out)
    for w in words:
        assert w in line, (w, line)
    assert out == ""
    assert _listing(tmp_path) == before  # nothing written, nothing left behind
    assert len(line) < 1000
    if "SECRET" in " ".join(words) or "k_secret" in " ".join(argv):
        assert "SECRET" not in line
    # every refusal comes before the expensive step: generous for a shared 2-core machine
    # (100 000 attributes took 30 s inside Pinocchio's parser; a FIFO would hang forever)
    assert elapsed < 20, elapsed


def test_a_long_value_is_cut_in_the_message(capfd):
    assert main(["analyze", "ur5", "--q", LONG]) == 2
    line = _one_clean_line(*capfd.readouterr()[::-1])
    assert len(line) < 300 and LONG not in line


# -- good inputs that used to fail -------------------------------------------------------------

def _run_ok(argv, capfd) -> str:
    assert main(argv) == 0, capfd.readouterr().err
    out, err = capfd.readouterr()
    assert "Traceback" not in err and "Warning" not in err
    return out


def test_values_with_a_minus_sign_as_typed(capfd):
    out = json.loads(_run_ok(["analyze", "ur5", "--q", "-0.5,-1.2,1.5,-1.9,-1.5708,0.3",
                              "--wrench", "-50,0,-1e1,0,0,0", "--format", "json"], capfd))
    np.testing.assert_allclose(out["theta"], [-0.5, -1.2, 1.5, -1.9, -1.5708, 0.3],
                               rtol=0, atol=1e-15)
    assert out["wrench_given"] == [-50.0, 0.0, -10.0, 0.0, 0.0, 0.0]


def test_debug_after_the_subcommand_shows_the_traceback(capfd):
    assert main(["analyze", "ur5", "--q", "0,0,0,0,0,0", "--debug"]) == 1
    err = capfd.readouterr().err
    assert "Traceback" in err and "singular" in err
    assert main(["identify", "joints", "ur5", "/nonexistent.csv", "--debug"]) == 1  # nested
    err = capfd.readouterr().err
    assert "Traceback" in err and "/nonexistent.csv" in err


def test_joint_and_link_with_the_same_name(inputs, capfd):
    """Pinocchio's reduced model looks frames up by name: a joint "hip" and a link "hip" made
    it fail with 'Several frames match the filter'. The tip is a link frame."""
    out = json.loads(_run_ok(["analyze", str(inputs["same_names.urdf"]), "--tip", "foot",
                              "--joint-stiffness", "10", "--space", "translation",
                              "--q", "0.2,0.3,-1", "--format", "json"], capfd))
    assert out["joint_names"] == ["hip", "thigh", "knee"] and out["locked"] == {"other": 0.0}
    r = sp.load_robot(inputs["same_names.urdf"], tip="hip")
    assert r.model.frames[r.tip_id].type == sp.robot.pin.FrameType.BODY


def test_spec_valid_limits_yourdfpy_rejects_are_read_as_unbounded(inputs, capfd):
    """<limit effort velocity/> without lower/upper (centauro) is spec-valid: loaded, and the
    joint is said to be unbounded; so are lower = upper and ±1e308."""
    for name in ("no_lower_upper.urdf", "equal_limits.urdf"):
        out = json.loads(_run_ok(["info", str(inputs[name]), "--format", "json"], capfd))
        j1 = out["joints"][0]
        assert j1["lower"] is None and j1["upper"] is None
        assert "read as unbounded" in j1["limit_note"]
        assert out["joints"][1]["limit_note"] is None
    r = sp.load_robot(inputs["huge_limits.urdf"])
    assert r.joints[0].lower == -np.inf and r.joints[0].upper == np.inf
    out = json.loads(_run_ok(["map", str(inputs["huge_limits.urdf"]), "-n", "50",
                              "--space", "planar", "--joint-stiffness", "10", "--wrench", "0,-1",
                              "--format", "json"], capfd))
    assert out["summary"]["samples"] == 50 and np.isfinite(out["summary"]["k_min"]["max"])


def test_one_joint_chain(capfd):
    """The two-link arm with joint1 locked: J is 2 × 1, only the compliance exists."""
    out = json.loads(_run_ok(["analyze", "two-link", "--lock", "joint1", "--format", "json"],
                             capfd))
    res = out["results"]["cct"]
    assert out["nv"] == 1 and res["finite"] is False
    r = sp.load_robot("two-link", lock=["joint1"])
    J = sp.task_jacobian(r, r.q0, space="planar")
    assert J.shape == (2, 1)
    np.testing.assert_allclose(res["compliance"], J @ J.T / 20.0, rtol=1e-12, atol=0)


def test_default_configuration_of_a_urdf_is_the_middle_of_the_limits():
    r = sp.load_robot(RRP)  # yaw ±2.5, pitch ±1.5, extend [0, 0.3]
    np.testing.assert_allclose(r.theta_from_configuration(r.q0), [0, 0, 0.15], atol=1e-15)
    assert r.q0_source.startswith("middle of the joint limits")
    assert np.linalg.cond(sp.task_jacobian(r, r.q0, space="translation")) < 100


#: a yaw-pitch-pitch arm whose middle of the limits (all 0) is stretched out: J singular there
STRETCHED = """<robot name="ypp">
  <link name="base"/><link name="l1"/><link name="l2"/><link name="l3"/><link name="tool"/>
  <joint name="yaw" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
  <joint name="shoulder" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1" velocity="1"/>
  </joint>
  <joint name="elbow" type="revolute"><parent link="l2"/><child link="l3"/>
    <origin xyz="0.3 0 0"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1" velocity="1"/>
  </joint>
  <joint name="flange" type="fixed"><parent link="l3"/><child link="tool"/><origin xyz="0.3 0 0"/>
  </joint>
</robot>
"""


def test_default_configuration_avoids_a_singular_middle():
    """The middle of the limits of STRETCHED is the arm stretched out along x, where the two
    pitch joints move the tip alike: J singular. The default is the best of the seeded
    candidates instead, well conditioned."""
    r = build_robot(STRETCHED, name="ypp", source="<ypp>", default_space="translation")
    middle = r.configuration_from_theta(np.zeros(3))
    assert np.linalg.cond(sp.task_jacobian(r, middle, space="translation")) > 1e15
    assert "best-conditioned" in r.q0_source
    assert np.linalg.cond(sp.task_jacobian(r, r.q0, space="translation")) < 100


def test_output_through_a_symlink_keeps_the_link_and_mode(tmp_path, capfd):
    target = tmp_path / "real.json"
    target.write_text("old")
    os.chmod(target, 0o600)
    link = tmp_path / "out.json"
    os.symlink(target, link)
    _run_ok(["analyze", "ur5", "--format", "json", "-o", str(link)], capfd)
    assert link.is_symlink() and os.readlink(link) == str(target)
    assert json.loads(target.read_text())["robot"] == "ur5"
    assert stat.S_IMODE(os.stat(target).st_mode) == 0o600
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.json", "real.json"]


def _fifo_reader(fifo: Path, registered: threading.Event, got: list) -> None:
    """Open ``fifo`` for reading without waiting for a writer (the open registers the reader:
    the event the test waits for), then read until the writer closes it (POLLHUP)."""
    fd = os.open(fifo, os.O_RDONLY | os.O_NONBLOCK)
    registered.set()
    chunks = []
    try:
        poller = select.poll()
        poller.register(fd, select.POLLIN | select.POLLHUP)
        while True:
            poller.poll(60_000)
            try:
                data = os.read(fd, 65536)
            except BlockingIOError:  # woken without data (a writer opened): wait again
                continue
            if not data:
                break  # POLLHUP and nothing left: the writer is done
            chunks.append(data)
    finally:
        os.close(fd)
    got.append(b"".join(chunks).decode())


def test_output_onto_a_fifo_with_a_reader(inputs, capfd):
    """An existing FIFO is written in place, never replaced by a plain file."""
    fifo = inputs["fifo_out.csv"]
    got: list[str] = []
    registered = threading.Event()
    reader = threading.Thread(target=_fifo_reader, args=(fifo, registered, got))
    reader.start()
    assert registered.wait(timeout=60)  # a FIFO without a reader is refused: wait for it
    _run_ok(["map", "ur5", "-n", "5", "-o", str(fifo), "--quiet"], capfd)
    reader.join(timeout=60)
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)
    assert got and got[0].startswith("sample,") and len(got[0].splitlines()) == 6


@pytest.mark.skipif(os.geteuid() != 0, reason="creating a character device needs root")
def test_output_onto_a_character_device_keeps_it(tmp_path, capfd):
    """As root, -o /dev/null used to replace /dev/null by a file. A copy of /dev/null (1, 3)."""
    dev = tmp_path / "null"
    os.mknod(dev, stat.S_IFCHR | 0o666, os.makedev(1, 3))
    _run_ok(["analyze", "ur5", "-o", str(dev)], capfd)
    assert stat.S_ISCHR(os.lstat(dev).st_mode)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["null"]
    assert main(["info", str(dev)]) == 1  # and it is no URDF either
    assert "character device" in capfd.readouterr().err


def test_map_without_output_writes_no_file(tmp_path, capfd, monkeypatch):
    monkeypatch.chdir(tmp_path)
    out = _run_ok(["map", "ur5", "-n", "20"], capfd)
    assert list(tmp_path.iterdir()) == [] and "no file written" in out


def test_allow_indefinite_says_so(capfd):
    out = _run_ok(["analyze", "ur5", "--joint-stiffness", "-1e4,2e4,3e4,4e4,5e4,6e4",
                   "--allow-indefinite"], capfd)
    assert "not positive definite, accepted with --allow-indefinite" in out
    js = json.loads(_run_ok(["analyze", "ur5", "--joint-stiffness", "-1e4,2e4,3e4,4e4,5e4,6e4",
                             "--allow-indefinite", "--format", "json"], capfd))
    assert js["joint_stiffness_positive_definite"] is False
    # K_C = J^-T K_θ J^-1 with the negative entry, as the API gives it
    r = sp.load_robot("ur5")
    ref = sp.cartesian_stiffness(r, r.q0, [-1e4, 2e4, 3e4, 4e4, 5e4, 6e4])
    np.testing.assert_allclose(js["results"]["cct"]["K"], ref.K, rtol=1e-12,
                               atol=1e-12 * np.abs(ref.K).max())
    assert main(["analyze", "ur5", "--joint-stiffness", "0", "--allow-indefinite"]) == 1
    assert "singular" in _one_clean_line(*capfd.readouterr()[::-1])


def test_units_follow_the_joint_types(capfd):
    out = _run_ok(["analyze", str(RRP), "--joint-stiffness", "1000", "--space", "translation"],
                  capfd)
    assert "(rad, rad, m)" in out
    assert "N/m on prismatic extend (the given value applies there in N/m)" in out


def test_planar_yz_against_the_closed_form(inputs, capfd):
    """A double pendulum in the world y-z plane (joints about x, links 0.5 and 0.4 m along z):
    tip (y, z) = (−0.5 s1 − 0.4 s12, 0.5 c1 + 0.4 c12), J and ∂J/∂ξ in closed form, K_C of
    CCT [G] (32) = J⁻ᵀ (K_θ − K_g) J⁻¹ with K_g[:, k] = (∂J/∂ξᵏ)ᵀ F. Round-off only: 1e-12."""
    q = np.array([0.3, 0.9])
    F = np.array([1.5, -5.0])
    Kt = np.diag([10.0, 20.0])
    out = json.loads(_run_ok(["analyze", str(inputs["pend_yz.urdf"]), "--space", "planar_yz",
                              "--joint-stiffness", "10,20", "--q", "0.3,0.9", "--wrench",
                              "1.5,-5", "--format", "json"], capfd))
    s1, c1, s12, c12 = np.sin(q[0]), np.cos(q[0]), np.sin(q.sum()), np.cos(q.sum())
    r = sp.load_robot(inputs["pend_yz.urdf"])
    np.testing.assert_allclose(r.tip_position(r.configuration_from_theta(q))[1:],
                               [-0.5 * s1 - 0.4 * s12, 0.5 * c1 + 0.4 * c12], atol=1e-15)
    J = np.array([[-0.5 * c1 - 0.4 * c12, -0.4 * c12], [-0.5 * s1 - 0.4 * s12, -0.4 * s12]])
    dJ1 = np.array([[0.5 * s1 + 0.4 * s12, 0.4 * s12], [-0.5 * c1 - 0.4 * c12, -0.4 * c12]])
    dJ2 = np.array([[0.4 * s12, 0.4 * s12], [-0.4 * c12, -0.4 * c12]])
    Kg = np.column_stack([dJ1.T @ F, dJ2.T @ F])
    Jinv = np.linalg.inv(J)
    K_ref = Jinv.T @ (Kt - Kg) @ Jinv
    np.testing.assert_allclose(out["results"]["cct"]["K"], K_ref, rtol=1e-12,
                               atol=1e-12 * np.abs(K_ref).max())
    assert out["space"] == "planar_yz"
    # the map's CSV names the plane's axes
    assert main(["map", str(inputs["pend_yz.urdf"]), "--space", "planar_yz", "-n", "10",
                 "--joint-stiffness", "10,20", "-o", str(inputs["pend_yz.urdf"].parent / "m.csv"),
                 "--quiet"]) == 0
    capfd.readouterr()
    header = (inputs["pend_yz.urdf"].parent / "m.csv").read_text().splitlines()[0]
    assert "deflection_y_mm,deflection_z_mm" in header and "k_min_dir_y,k_min_dir_z" in header


def test_tcp_adds_a_tool_frame(capfd):
    """--tcp x,y,z,roll,pitch,yaw: the tip frame moved by the offset; the same K_C as the API's
    load_robot(tcp=...), and the tip position is p + R t."""
    offset = [0.0, 0.02, 0.15, 0.0, 0.0, 0.5]
    js = json.loads(_run_ok(["analyze", "ur5", "--tcp", ",".join(map(str, offset)),
                             "--format", "json"], capfd))
    r0 = sp.load_robot("ur5")
    rt = sp.load_robot("ur5", tcp=offset)
    assert js["tip"] == rt.tip == "tool0_tcp"
    M = r0.tip_placement(r0.q0)
    np.testing.assert_allclose(js["tip_position"], M.translation + M.rotation @ offset[:3],
                               rtol=0, atol=1e-14)
    ref = sp.cartesian_stiffness(rt, rt.q0, rt.nominal_stiffness)
    np.testing.assert_allclose(js["results"]["cct"]["K"], ref.K, rtol=1e-12,
                               atol=1e-12 * np.abs(ref.K).max())
    np.testing.assert_allclose(np.array(js["tcp"])[:3, 3], offset[:3], atol=1e-15)
    with pytest.raises(InvalidInputError, match="tcp"):
        sp.load_robot("ur5", tcp=[0.1, 0.2])


# -- the API of the loader ---------------------------------------------------------------------

def test_read_urdf_refuses_special_files_without_opening_them(inputs):
    t0 = time.perf_counter()
    with pytest.raises(RobotModelError, match="FIFO"):
        read_urdf(inputs["fifo.urdf"])
    with pytest.raises(RobotModelError, match="character device"):
        read_urdf("/dev/zero")
    assert time.perf_counter() - t0 < 5
    assert read_urdf(inputs["link.urdf"]) == inputs["arm.urdf"].read_text()


def test_check_urdf_refuses_declarations_and_bounds_joints():
    with pytest.raises(RobotModelError, match="ENTITY"):
        check_urdf('<!ENTITY x "1">' + arm())
    with pytest.raises(RobotModelError, match="max_joints=2"):
        check_urdf(chain(2), max_joints=1)
    assert len(check_urdf(chain(150), max_joints=150).joints) == 150
    for bad in (0, -3, 2.5, True, "10"):
        with pytest.raises(InvalidInputError, match="max_joints must be a positive integer"):
            check_urdf(chain(2), max_joints=bad)
    with pytest.raises(RobotModelError, match="600 movable joints"):
        build_robot(chain(600), name="c", source="<c600>")


# -- as real processes ---------------------------------------------------------------------------

def _process(argv, cwd=None, **kw):
    return subprocess.run([sys.executable, "-m", "stiffness_pin", *map(str, argv)], cwd=cwd,
                          capture_output=True, text=True, timeout=120, **kw)


@pytest.mark.process
def test_600_joint_chain_under_a_memory_limit(inputs):
    """116 KB of URDF took 13.6 GB in createData: refused before, under a 2 GB address space."""
    def limit():
        resource.setrlimit(resource.RLIMIT_AS, (2 * 1024**3, 2 * 1024**3))

    p = _process(["analyze", inputs["c600.urdf"], "--joint-stiffness", "10"],
                 preexec_fn=limit)
    assert p.returncode == 1 and p.stdout == ""
    line = _one_clean_line(p.stderr, p.stdout)
    assert "600 movable joints" in line and "STIFFNESS_PIN_MAX_JOINTS" in line


#: a parallel map far longer than the wait for its first chunk (ur5: ~200 chunks of 2048 rows)
LONG_MAP = ["map", "ur5", "-n", "400000", "--workers", "2", "-o", "out.csv"]


def _start_map(folder: Path, *, new_group: bool) -> subprocess.Popen:
    """``LONG_MAP`` in ``folder`` with its progress forced onto the stderr pipe (the event the
    tests wait for: the first chunk is back, so the pool runs and the CSV's temporary file is
    being written)."""
    env = {**os.environ, "STIFFNESS_PIN_PROGRESS": "1"}
    return subprocess.Popen([sys.executable, "-m", "stiffness_pin", *LONG_MAP], cwd=folder,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env,
                            start_new_session=new_group)


def _wait_for_first_chunk(p: subprocess.Popen) -> None:
    """Read the child's stderr until its progress line appears (it then is mid-map)."""
    seen = b""
    while b"map ur5: " not in seen:
        byte = p.stderr.read(1)
        assert byte, f"the map ended before its first chunk: {seen!r}"
        seen += byte


def _without_progress(err: bytes) -> str:
    """stderr without the progress line's pieces (carriage returns and the final newline)."""
    pieces = err.decode().replace("\r", "\n").split("\n")
    return "\n".join(x for x in pieces if x.strip() and not x.startswith("map ur5: ")).strip()


@pytest.mark.process
def test_sigterm_mid_write_of_a_parallel_map(tmp_path):
    """SIGTERM while the CSV's temporary file is being written: exit 143, one line, no worker
    traceback, no temporary and no output file left."""
    p = _start_map(tmp_path, new_group=False)
    try:
        _wait_for_first_chunk(p)
        assert list(tmp_path.glob(".out.csv.*.tmp")), "the first chunk is back: writing"
        p.send_signal(signal.SIGTERM)
        out, err = p.communicate(timeout=120)
    finally:
        if p.poll() is None:
            p.kill()
            p.wait()
    assert p.returncode == 143, err
    assert _without_progress(err) == "stiffness-pin: terminated" and out == b""
    assert list(tmp_path.iterdir()) == []


@pytest.mark.process
def test_closed_stdout_is_a_usage_error():
    p = subprocess.run(f"{sys.executable} -m stiffness_pin robots >&-", shell=True,
                       capture_output=False, stderr=subprocess.PIPE, text=True, timeout=120)
    assert p.returncode == 2
    assert p.stderr.strip() == "stiffness-pin: error: standard output is closed"


@pytest.mark.process
def test_no_progress_when_stderr_is_a_pipe(tmp_path):
    p = _process(["map", "two-link", "-n", "6000", "-o", "m.csv"], cwd=tmp_path)
    assert p.returncode == 0 and p.stderr == ""
    assert (tmp_path / "m.csv").is_file()


@pytest.mark.process
def test_progress_on_a_terminal(tmp_path):
    """stderr on a pseudo-terminal: the progress line is drawn (and --quiet hides it)."""
    import pty

    def run(*extra):
        master, slave = pty.openpty()
        p = subprocess.Popen([sys.executable, "-m", "stiffness_pin", "map", "two-link", "-n",
                              "6000", "-o", "m.csv", *extra], cwd=tmp_path,
                             stdout=subprocess.PIPE, stderr=slave)
        os.close(slave)
        chunks = []
        while True:
            try:
                data = os.read(master, 4096)
            except OSError:  # EIO: the child closed the terminal
                break
            if not data:
                break
            chunks.append(data)
        p.communicate(timeout=120)
        os.close(master)
        return p.returncode, b"".join(chunks).decode()

    code, err = run()
    assert code == 0 and "map two-link: 6000/6000 (100%)" in err
    code, err = run("--quiet")
    assert code == 0 and err == ""


@pytest.mark.process
def test_ctrl_c_of_a_parallel_map(tmp_path):
    """Ctrl-C reaches the whole process group (the map and its pool's workers): exit 130, one
    line, no worker traceback, no temporary file. The signal goes once the first chunk is back,
    and a Ctrl-C at any moment of the pool's start is covered by the pool itself (the signals
    are blocked across its fork until a worker has set its own handlers)."""
    p = _start_map(tmp_path, new_group=True)
    try:
        _wait_for_first_chunk(p)
        os.killpg(p.pid, signal.SIGINT)
        out, err = p.communicate(timeout=120)
    finally:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
            p.wait()
    assert p.returncode == 130, err
    assert _without_progress(err) == "stiffness-pin: interrupted" and out == b""
    assert list(tmp_path.iterdir()) == []
