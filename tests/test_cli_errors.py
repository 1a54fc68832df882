"""Bad input on the command line: exit code 2 for a usage error, 1 for an analysis error, one
line on stderr naming the problem, no traceback, no output file left behind.

The corpus runs through :func:`stiffness_pin.cli.app.main` in this process (capturing the file
descriptors, so that C++ output from Pinocchio or urdfdom would show too); three cases also run as
real processes to check the exit status and stderr of ``python -m stiffness_pin`` itself.
"""

from __future__ import annotations

import os
import stat
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import stiffness_pin as sp
from stiffness_pin.cli.app import EXIT_ANALYSIS, EXIT_USAGE, exit_code, main
from stiffness_pin.cli.arguments import (
    integer_type,
    number_type,
    parse_floats,
    parse_grid_axes,
    parse_integer,
    parse_max_condition,
)
from stiffness_pin.cli.errors import UsageError
from stiffness_pin.cli.output import atomic_write
from stiffness_pin.errors import AnalysisError

BAD = Path(__file__).resolve().parent / "data" / "bad_urdf"
RRP = Path(__file__).resolve().parent / "data" / "rrp_arm.urdf"


@pytest.fixture
def files(tmp_path):
    np.savetxt(tmp_path / "k3.csv", np.eye(3) * 1e4, delimiter=",")   # 3×3 for a 6-dof arm
    (tmp_path / "corrupt.npy").write_bytes(b"\x93NUMPY garbage")
    (tmp_path / "words.json").write_text('["stiff", "very"]')
    return tmp_path


#: (id, argv, exit code, words the one-line message must contain)
CORPUS = [
    ("missing file", ["analyze", str(BAD / "missing.urdf")], 1, ["missing.urdf", "no such file"]),
    ("empty file", ["analyze", str(BAD / "empty.urdf")], 1, ["empty.urdf", "empty"]),
    ("not XML", ["info", str(BAD / "not_xml.urdf")], 1, ["not_xml.urdf", "not valid XML"]),
    ("XML but not URDF", ["analyze", str(BAD / "not_urdf.xml")], 1,
     ["not_urdf.xml", "not a URDF", "<html>"]),
    ("no movable joint", ["map", str(BAD / "no_movable_joint.urdf"), "-o", "-"], 1,
     ["no_movable_joint.urdf", "no movable joint"]),
    ("floating joint", ["analyze", str(BAD / "floating_base.urdf")], 1, ["floating", "'free'"]),
    ("unknown robot name", ["analyze", "ur55"], 1, ["unknown robot", "'ur55'"]),
    ("unknown tip", ["analyze", "ur5", "--tip", "gripper"], 1, ["unknown tip", "'gripper'"]),
    ("unknown locked joint", ["analyze", "panda", "--lock", "elbow"], 1,
     ["cannot lock", "'elbow'"]),
    ("q of the wrong length", ["analyze", "ur5", "--q", "0,1,2"], 2,
     ["--q", "expected 6 joint coordinates", "got 3"]),
    ("NaN in q", ["analyze", "ur5", "--q", "0,nan,0,0,0,0"], 2, ["--q", "finite"]),
    ("q not numbers", ["analyze", "ur5", "--q", "zero"], 2, ["--q", "'zero'"]),
    ("non-numeric stiffness", ["analyze", "ur5", "--joint-stiffness", "stiff"], 2,
     ["--joint-stiffness", "'stiff'"]),
    ("non-numeric stiffness file", ["analyze", "ur5", "--joint-stiffness", "{tmp}/words.json"],
     2, ["--joint-stiffness", "words.json"]),
    ("stiffness matrix of the wrong shape",
     ["analyze", "ur5", "--joint-stiffness", "{tmp}/k3.csv"], 2,
     ["--joint-stiffness", "(6, 6)", "(3, 3)"]),
    ("corrupt .npy", ["analyze", "ur5", "--joint-stiffness", "{tmp}/corrupt.npy"], 2,
     ["--joint-stiffness", "corrupt.npy"]),
    ("missing stiffness file", ["analyze", "ur5", "--joint-stiffness", "{tmp}/nope.npy"], 2,
     ["--joint-stiffness", "no such file"]),
    ("URDF without nominal stiffness", ["analyze", str(RRP)], 2,
     ["--joint-stiffness is required", "rrp_arm"]),
    ("wrench of the wrong length", ["analyze", "ur5", "--wrench", "0,0,-50"], 2,
     ["--wrench", "expected 6 values", "got 3"]),
    ("wrench not finite", ["analyze", "ur5", "--wrench", "0,0,inf,0,0,0"], 2,
     ["--wrench", "finite"]),
    ("singular configuration", ["analyze", "ur5", "--q", "0,0,0,0,0,0"], 1,
     ["singular", "ur5", "condition number", "--singular pinv"]),
    ("unwritable output path", ["map", "ur5", "-n", "5", "-o", "{tmp}/no/such/dir/map.csv"], 2,
     ["--output", "does not exist", "map.csv"]),
    ("output path is a folder", ["analyze", "ur5", "-o", "{tmp}"], 2,
     ["--output", "is a directory"]),
    ("bad choice", ["analyze", "ur5", "--mapping", "cdt"], 2, ["--mapping", "invalid choice"]),
    ("ect without c", ["analyze", "ur5", "--mapping", "ect"], 2, ["--c", "ect"]),
    ("c of the wrong length", ["analyze", "ur5", "--mapping", "ect", "--c", "1,2"], 2,
     ["--c", "expected 6 values"]),
    ("S not symmetric", ["analyze", "ur5", "--mapping", "symmetric", "--S", "{tmp}/S.csv"], 2,
     ["--S", "symmetric"]),
    ("bad grid", ["map", "ur5", "--grid", "elbow_joint=0:1", "-o", "-"], 2,
     ["--grid", "JOINT=LO:HI:COUNT"]),
    ("grid joint unknown", ["map", "ur5", "--grid", "knee=0:1:3", "-o", "-"], 2,
     ["--grid", "'knee'"]),
    ("zero workers", ["map", "ur5", "-n", "5", "--workers", "0", "-o", "-"], 2, ["--workers"]),
    ("max condition below 1", ["analyze", "ur5", "--max-condition", "0.5"], 2,
     ["--max-condition", ">= 1", "0.5"]),
    ("max condition NaN", ["map", "ur5", "-n", "5", "--max-condition", "nan", "-o", "-"], 2,
     ["--max-condition", ">= 1", "nan"]),
    ("bad lock value", ["analyze", "panda", "--lock", "panda_joint7=abc"], 2,
     ["--lock", "'abc'"]),
    ("wrench frame on a translation space",
     ["analyze", "so101", "--wrench", "0,0,-5", "--wrench-frame", "body"], 2,
     ["--wrench-frame", "translation"]),
    ("not a command", ["anlyze", "ur5"], 2, ["invalid choice", "'anlyze'"]),
]


@pytest.mark.parametrize("argv,code,words", [c[1:] for c in CORPUS], ids=[c[0] for c in CORPUS])
def test_bad_input(argv, code, words, files, capfd, monkeypatch):
    monkeypatch.chdir(files)
    S = np.array([[1.0, 2.0] + [0] * 4] + [[0.0] * 6] * 5)  # not symmetric
    np.savetxt(files / "S.csv", S, delimiter=",")
    before = sorted(p.name for p in files.rglob("*"))
    argv = [a.replace("{tmp}", str(files)) for a in argv]
    assert main(argv) == code
    out, err = capfd.readouterr()
    assert "Traceback" not in err and "Traceback" not in out
    lines = err.strip().splitlines()
    assert len(lines) == 1, err  # one line: the message
    assert lines[0].startswith("stiffness-pin")
    for w in words:
        assert w in lines[0], (w, lines[0])
    assert sorted(p.name for p in files.rglob("*")) == before  # no file written or left behind
    assert out == ""


@pytest.mark.parametrize("argv,code,word", [
    (["analyze", str(BAD / "missing.urdf")], 1, "no such file"),
    (["analyze", "ur5", "--q", "0,0,0,0,0,0"], 1, "singular"),
    (["map", "ur5", "-n", "5", "-o", "/nonexistent-folder/map.csv"], 2, "does not exist"),
])
def test_bad_input_as_a_process(argv, code, word):
    p = subprocess.run([sys.executable, "-m", "stiffness_pin", *argv], capture_output=True,
                       text=True, timeout=120)
    assert p.returncode == code
    assert "Traceback" not in p.stderr and word in p.stderr
    assert len(p.stderr.strip().splitlines()) == 1 and p.stdout == ""


def test_debug_shows_the_traceback(capfd):
    assert main(["--debug", "analyze", str(BAD / "empty.urdf")]) == 1
    err = capfd.readouterr().err
    assert "Traceback" in err and "RobotModelError" in err and "empty" in err


def test_atomic_write_leaves_nothing_on_failure(tmp_path):
    target = tmp_path / "out.csv"

    def half(p: Path) -> None:
        p.write_text("a,b\n1,")
        raise RuntimeError("disk full")

    with pytest.raises(RuntimeError):
        atomic_write(target, half)
    assert list(tmp_path.iterdir()) == []
    target.write_text("old")
    with pytest.raises(RuntimeError):
        atomic_write(target, half)
    assert target.read_text() == "old" and len(list(tmp_path.iterdir())) == 1
    atomic_write(target, lambda p: p.write_text("new"))
    assert target.read_text() == "new" and len(list(tmp_path.iterdir())) == 1


def test_parse_floats():
    np.testing.assert_array_equal(parse_floats("1, 2,3e2", "--x"), [1, 2, 300])
    for bad in ("", "1,,a", "nan"):
        with pytest.raises(UsageError, match="--x"):
            parse_floats(bad, "--x")
    with pytest.raises(UsageError, match="expected 2 values"):
        parse_floats("1,2,3", "--x", 2)


def test_atomic_write_gives_the_usual_file_mode(tmp_path):
    mask = os.umask(0o022)
    try:
        out = atomic_write(tmp_path / "out.txt", lambda p: p.write_text("x"))
    finally:
        os.umask(mask)
    assert stat.S_IMODE(out.stat().st_mode) == 0o644
    assert out.read_text() == "x"


def test_exit_codes_by_exception_class():
    """2 for a usage error, 1 for an analysis error; UsageError is no InvalidInputError, so the
    API's own handlers of bad input never catch a command-line mistake."""
    assert not hasattr(sp, "UsageError") and sp.AnalysisError is AnalysisError
    assert issubclass(UsageError, sp.StiffnessPinError)
    assert not issubclass(UsageError, sp.InvalidInputError)
    assert (EXIT_USAGE, EXIT_ANALYSIS) == (2, 1)  # the README's exit codes
    cases = [(UsageError("--q: bad"), 2), (sp.InvalidInputError("k_theta: bad"), 2),
             (sp.RobotModelError("no such file"), 1), (AnalysisError("--plot needs matplotlib"), 1),
             (sp.SingularConfigurationError("singular", float("inf"), 1e8), 1)]
    for exc, code in cases:
        assert exit_code(exc) == code, exc


def test_parse_grid_axes():
    axes = parse_grid_axes(["shoulder_lift_joint=-2:-1:3", "wrist_3_joint=0:1.5:2"])
    assert [(a.joint, a.lower, a.upper, a.count) for a in axes] == [
        ("shoulder_lift_joint", -2.0, -1.0, 3), ("wrist_3_joint", 0.0, 1.5, 2)]
    for bad in ("shoulder_lift_joint=0:1", "=0:1:3", "shoulder_lift_joint:0:1:3"):
        with pytest.raises(UsageError, match=r"^--grid: grid axis must be JOINT=LO:HI:COUNT; got"):
            parse_grid_axes([bad])
    with pytest.raises(UsageError, match=r"JOINT=LO:HI:COUNT with numbers; got 'elbow=a:1:3'"):
        parse_grid_axes(["elbow=a:1:3"])
    with pytest.raises(UsageError, match="with numbers"):
        parse_grid_axes(["elbow=0:1:2.5"])  # COUNT is an integer


def test_parse_max_condition_validates_as_the_api():
    for ok in (1, 1e8, float("inf")):
        assert parse_max_condition(ok) == ok
    for bad in (0.5, -1.0, float("nan"), "0.5", "nan", "1_0", "abc", "-inf"):
        with pytest.raises(UsageError, match="^--max-condition must be a number >= 1, got"):
            parse_max_condition(bad)
    for text, value in (("inf", float("inf")), ("1e8", 1e8), (" 10 ", 10.0), ("+Infinity",
                                                                            float("inf"))):
        assert parse_max_condition(text) == value


def test_one_number_grammar_for_integers_and_types():
    assert parse_integer(" 7 ", "--steps", 1) == 7
    for bad in ("7.0", "1_0", "７", "", "nan"):
        with pytest.raises(UsageError, match="^--steps: expected an integer"):
            parse_integer(bad, "--steps", 1)
    with pytest.raises(UsageError, match=r"^--steps: expected an integer >= 1, got '0'"):
        parse_integer("0", "--steps", 1)
    assert number_type("--l1", lo=0)("0.29") == 0.29
    with pytest.raises(UsageError, match="^--l1: values must be finite"):
        number_type("--l1")("nan")
    with pytest.raises(UsageError, match="^--l1: expected a number in"):
        number_type("--l1", lo=0)("-1")
    assert integer_type("--seed", 0)("3") == 3


def test_one_wording_for_non_finite_values():
    for call in (lambda: parse_floats("0,nan", "--wrench"), lambda: parse_floats("inf", "--c"),
                 lambda: parse_grid_axes(["elbow=0:inf:3"])):
        with pytest.raises(UsageError, match=r"^--\w+: values must be finite \(no NaN or inf\)"):
            call()


# -- issue 25: one number grammar, one line, no internal error, no silent acceptance ------------

LONG_CHOICE = "x" * 3000


@pytest.fixture
def links_files(tmp_path):
    (tmp_path / "dup.json").write_text(
        '{"forearm_link": {"section": "hollow:0.06,0.05", "material": "steel"}, '
        '"forearm_link": {"section": "solid:0.05", "material": "steel"}}')
    (tmp_path / "dup_key.json").write_text(
        '{"forearm_link": {"section": "solid:0.06", "material": "steel", "material": "al"}}')
    (tmp_path / "section_underscore.json").write_text(
        '{"forearm_link": {"section": "hollow:0.06,0_05", "material": "steel"}}')
    (tmp_path / "e_underscore.json").write_text(
        '{"forearm_link": {"section": "solid:0.06", "E": "2_00e9", "G": 79e9}}')
    denormal = [[5e-324 if i == j else 0 for j in range(6)] for i in range(6)]
    (tmp_path / "denormal.json").write_text('{"forearm_link": ' + str(denormal) + "}")
    return tmp_path


#: (id, argv, exit code, words the one line must contain)
ISSUE25 = [
    ("wrench with an inner space", ["analyze", "ur5", "--wrench", "0,0,-5 0,0,0,0"], 2,
     ["--wrench", "'0,0,-5 0,0,0,0'"]),
    ("q with an inner space", ["analyze", "ur5", "--q", "1 2,0,0,0,0,0"], 2, ["--q"]),
    ("underscore in a number", ["analyze", "ur5", "--joint-stiffness", "1_0"], 2,
     ["--joint-stiffness", "'1_0'"]),
    ("full-width digits", ["analyze", "ur5", "--joint-stiffness", "\uff11\uff10"], 2,
     ["--joint-stiffness"]),
    ("underscore in a grid", ["map", "ur5", "--grid", "elbow_joint=0:1_0:3"], 2, ["--grid"]),
    ("underscore in a tcp", ["analyze", "ur5", "--tcp", "0,0,1_0"], 2, ["--tcp"]),
    ("underscore in a lock value", ["analyze", "ur5", "--lock", "elbow_joint=1_0"], 2,
     ["--lock"]),
    ("underscore in a count", ["map", "ur5", "-n", "1_0"], 2, ["--samples", "'1_0'"]),
    ("denormal joint stiffness", ["analyze", "ur5", "--joint-stiffness", "5e-324"], 2,
     ["--joint-stiffness", "at least 1e-300"]),
    ("denormal link stiffness", ["analyze", "ur5", "--links", "{tmp}/denormal.json"], 2,
     ["--links", "forearm_link", "at least 1e-300"]),
    ("duplicate link in --links", ["analyze", "ur5", "--links", "{tmp}/dup.json"], 2,
     ["--links", "'forearm_link'", "twice"]),
    ("duplicate key in a link", ["analyze", "ur5", "--links", "{tmp}/dup_key.json"], 2,
     ["--links", "'material'", "twice"]),
    ("underscore in a section", ["analyze", "ur5", "--links", "{tmp}/section_underscore.json"],
     2, ["section", "0_05"]),
    ("underscore in E", ["analyze", "ur5", "--links", "{tmp}/e_underscore.json"], 2,
     ["E", "'2_00e9'"]),
    ("sag -o ''", ["sag", "ur5", "-o", ""], 2, ["--output", "empty file name"]),
    ("a long invalid choice", ["analyze", "ur5", "--frame", LONG_CHOICE], 2,
     ["invalid choice", "…"]),
    ("a long command", [LONG_CHOICE], 2, ["invalid choice", "…"]),
    ("long unrecognized arguments", ["robots", LONG_CHOICE], 2, ["unrecognized", "…"]),
    ("no command", [], 2, ["usage: stiffness-pin", "analyze", "map"]),
    ("a note before an error is folded", ["analyze", "ur5", "--q", "9,0,0,0,0,0", "--wrench",
                                          "0,0,1_0"], 2,
     ["--wrench", "warning: q is outside the joint limits of shoulder_pan_joint"]),
]


@pytest.mark.parametrize("argv,code,words", [c[1:] for c in ISSUE25],
                         ids=[c[0] for c in ISSUE25])
def test_issue25_reproducers(argv, code, words, links_files, capfd, monkeypatch):
    monkeypatch.chdir(links_files)
    before = sorted(p.name for p in links_files.rglob("*"))
    argv = [a.replace("{tmp}", str(links_files)) for a in argv]
    assert main(argv) == code
    out, err = capfd.readouterr()
    assert "Traceback" not in err and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert len(lines[0]) <= 400, lines[0]  # long values cut: no 3000-character echo
    for w in words:
        assert w in lines[0], (w, lines[0])
    assert sorted(p.name for p in links_files.rglob("*")) == before


def test_npz_and_csv_to_devices_are_written_without_internal_error(capfd):
    assert main(["map", "ur5", "-n", "500", "--npz", "/dev/null"]) == 0
    out, err = capfd.readouterr()
    assert err == "" and "wrote /dev/null" in out


def test_npz_to_a_pipe_is_a_valid_archive():
    p = subprocess.run([sys.executable, "-m", "stiffness_pin", "map", "ur5", "-n", "20", "--npz",
                        "/dev/stdout"], capture_output=True, timeout=120)
    assert p.returncode == 0 and p.stderr == b""
    import io

    start = p.stdout.index(b"PK\x03\x04")  # the archive, then the summary table
    with np.load(io.BytesIO(p.stdout[start:])) as d:
        assert d["theta"].shape == (20, 6)


def test_the_world_aligned_note_only_when_the_frame_was_not_asked_for(capfd):
    assert main(["analyze", "ur5", "--space", "translation", "--frame", "world_aligned"]) == 0
    assert capfd.readouterr().err == ""
    assert main(["analyze", "ur5", "--space", "translation", "--frame", "spatial"]) == 0
    err = capfd.readouterr().err
    assert err.count("\n") == 1 and "--frame spatial ignored" in err


def test_an_unwritable_home_prints_no_matplotlib_line(tmp_path):
    pytest.importorskip("matplotlib")
    env = {k: v for k, v in os.environ.items()
           if k not in ("MPLCONFIGDIR", "XDG_CONFIG_HOME", "XDG_CACHE_HOME")}
    env["HOME"] = "/proc"  # no folder can be created there, not even by root
    p = subprocess.run([sys.executable, "-m", "stiffness_pin", "analyze", "ur5", "--plot",
                        str(tmp_path / "k.png")], capture_output=True, text=True, env=env,
                       timeout=300)
    assert p.returncode == 0, p.stderr
    assert p.stderr == "" and (tmp_path / "k.png").stat().st_size > 0


def test_a_screened_matrix_of_condition_one_is_not_called_ill_conditioned():
    from stiffness_pin.screening import singular_error

    msg = str(singular_error("K_θ", 5e-324 * np.eye(6), 1e8))
    assert "singular to working precision" in msg and "ill-conditioned" not in msg
    assert "ill-conditioned (condition number" in str(singular_error("J", np.diag([1, 1e-12]),
                                                                     1e8))


def test_a_matrix_screened_by_its_one_norm_condition_number_is_called_ill_conditioned():
    # κ₂ ≤ κ₁·… differ by at most n: a matrix between them is ill-conditioned by the screen's
    # measure (1-norm), not "too small or too large for the floating-point range"
    from stiffness_pin.screening import condition_number, kappa1, singular_error

    M = np.array([[1.0, 1.0], [0.0, 1e-4]])
    k1, k2 = float(kappa1(M[None])[0]), condition_number(M)
    limit = 0.5 * (k1 + k2)
    assert k2 < limit < k1
    msg = str(singular_error("K", M, limit))
    assert "1-norm condition number" in msg and "floating-point range" not in msg
