"""Seeded fuzzing of the inputs (issue 25, item 6): mutated URDFs and command lines.

Two generators, each seeded (``STIFFNESS_PIN_FUZZ_SEED``, default 25), and one contract for every
case:

- **mutated URDFs** (the UR5 with a number respelled, an attribute removed or added, a huge or
  tiny value): through the gate and Pinocchio in this process; either a one-line
  :class:`RobotModelError` naming the link or joint mutated, or the model built equals the
  gate's reading (no misread: :func:`stiffness_pin.urdf.check_built_model` passes and the mutated
  value is the one Pinocchio built); a sample of them also through ``info``/``analyze``/``sag``.
- **command lines** (numbers respelled, choices, long values, output files): through
  :func:`stiffness_pin.cli.app.main` in this process; exit 0, 1 or 2; on failure one stderr line
 (a value quoted at most 60 characters), no traceback, no Python warning, nothing on stdout,
  and no file left in the output folder; a number the CLI accepted is one of its grammar.

The default run takes about 20-30 s; ``-m fuzz_long`` runs thousands of cases. The process
classes (signals, pools, Dask) are the signal helper's (their own module).
"""

from __future__ import annotations

import os
import random
import re
import warnings

import numpy as np
import pytest

import stiffness_pin as sp
from stiffness_pin.cli.app import main
from stiffness_pin.robot import resolve_source
from stiffness_pin.urdf import URDF_NUMBER, build_pinocchio_model, check_urdf

SEED = int(os.environ.get("STIFFNESS_PIN_FUZZ_SEED", "25"))
UR5 = resolve_source("ur5")[1].read_text()

#: an independent statement of the CLI grammar: ASCII, an optional sign, digits and point, an
#: optional exponent; nothing else (checked against what the CLI accepted)
_CLI_NUMBER = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?", re.ASCII)

# -- the URDF generator -----------------------------------------------------------------------

#: numeric attributes of the UR5: (element regex with the value as group 1, what names it)
_URDF_SITES = [
    (r'<link name="(?P<n>\w+)">(?:(?!</link>).)*?<mass value="([^"]*)"', "link", "mass"),
    (r'<link name="(?P<n>\w+)">(?:(?!</link>).)*?<inertia ixx="([^"]*)"', "link", "inertia ixx"),
    (r'<link name="(?P<n>\w+)">(?:(?!</link>).)*?<inertia [^>]*izz="([^"]*)"', "link",
     "inertia izz"),
    (r'<link name="(?P<n>\w+)">(?:(?!</link>).)*?<inertial>\s*<mass [^>]*>\s*'
     r'<origin rpy="[^"]*" xyz="([^"]*)"', "link", "origin xyz"),
    (r'<joint name="(?P<n>\w+)" type="revolute">(?:(?!</joint>).)*?<origin rpy="[^"]*" '
     r'xyz="([^"]*)"', "joint", "origin xyz"),
    (r'<joint name="(?P<n>\w+)" type="revolute">(?:(?!</joint>).)*?<origin rpy="([^"]*)"',
     "joint", "origin rpy"),
    (r'<joint name="(?P<n>\w+)" type="revolute">(?:(?!</joint>).)*?<axis xyz="([^"]*)"', "joint",
     "axis"),
    (r'<joint name="(?P<n>\w+)" type="revolute">(?:(?!</joint>).)*?lower="([^"]*)"', "joint",
     "limit lower"),
    (r'<joint name="(?P<n>\w+)" type="revolute">(?:(?!</joint>).)*?effort="([^"]*)"', "joint",
     "limit effort"),
]
_SITE_MATCHES = [(kind, attr, m) for pattern, kind, attr in _URDF_SITES
                 for m in re.finditer(pattern, UR5, re.S)]

_SPACES = [" ", "&#9;", "&#10;", "\t", "\n", "\u00a0", "\u2003", "&#13;"]


def _respell(rng: random.Random, value: str) -> str:
    """One number spelled another way: what users and generators write."""
    x = float(value) if value.strip() else 1.0
    choices = [
        lambda: repr(x), lambda: f"{x:.3e}", lambda: f"{x:+g}", lambda: f"{x:g}.",
        lambda: f".{abs(int(x * 1000)) % 1000:03d}", lambda: f"{x:g}".replace(".", "_", 1),
        lambda: f"{x:g}" + rng.choice(_SPACES), lambda: rng.choice(_SPACES) + f"{x:g}",
        lambda: f"{x:g}".translate(str.maketrans("0123456789", "０１２３４５６７８９")),
        lambda: rng.choice(["inf", "-inf", "nan", "NaN", "Infinity"]),
        lambda: rng.choice(["1e400", "-1e400", "1e-400", "4.9e-324", "1e-310", "1e300", "1e7"]),
        lambda: rng.choice(["0x1A", "1d3", "1e", ".", "", " ", "1,5", "--1", "+-1", "e3"]),
        lambda: f"{x:g}e0", lambda: "0" * rng.randint(1, 5) + f"{abs(x):g}",
        lambda: "1" + "0" * rng.randint(300, 320), lambda: "9" * rng.randint(20, 400),
    ]
    return rng.choice(choices)()


def _mutated_urdf(rng: random.Random):
    """``(text, element words, description)``: the UR5 with one mutation."""
    kind, attr, m = rng.choice(_SITE_MATCHES)
    name = m.group("n")
    value = m.group(2)
    roll = rng.random()
    if roll < 0.75:  # respell one number of the attribute
        pieces = value.split(" ")
        i = rng.randrange(len(pieces))
        pieces[i] = _respell(rng, pieces[i] or "0")
        new = " ".join(pieces)
    elif roll < 0.85:  # a separator respelled
        new = value.replace(" ", rng.choice(_SPACES), 1) if " " in value else value + " 0"
    elif roll < 0.92:  # a number too many or too few
        new = value + " 0" if rng.random() < 0.5 else value.rsplit(" ", 1)[0]
    else:  # the attribute removed (an empty text: urdfdom reads it as absent or refuses)
        new = ""
    text = UR5[:m.start(2)] + new + UR5[m.end(2):]
    return text, (f"{kind} '{name}'", attr), f"{kind} {name} {attr}: {value!r} -> {new!r}"


def _check_urdf_case(text: str, words, what: str) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no Python warning
        try:
            tree = check_urdf(text, "F.urdf")
            model = build_pinocchio_model(text, "F.urdf", tree)
        except sp.RobotModelError as exc:
            msg = str(exc)
            assert "\n" not in msg and msg.startswith("F.urdf: "), (what, msg)
            assert len(msg) <= 1000, (what, msg)
            # the mutated element is named (a tree/limit consequence may name it as the joint)
            assert words[0] in msg, (what, msg)
            return
    # accepted: every number the gate read is urdfdom's, and the model equals the reading
    # (check_built_model ran inside build_pinocchio_model); an independent look at one value:
    assert model.nq == 6, what
    j = model.getJointId("elbow_joint")
    assert tree.joints["elbow_joint"].limit[2] == model.effortLimit[model.joints[j].idx_v]


def _urdf_cases(count: int, seed: int):
    rng = random.Random(seed)
    return [_mutated_urdf(rng) for _ in range(count)]


@pytest.mark.parametrize("chunk", range(4))
def test_fuzz_mutated_urdfs(chunk):
    for text, words, what in _urdf_cases(400, SEED * 100 + chunk):
        _check_urdf_case(text, words, what)


def test_fuzz_the_gates_number_is_urdfdoms():
    """On random tokens, the gate's scalar grammar agrees with Pinocchio's own reading of an
    ixx (a bad one zeroes all six moments: iyy tells)."""
    from test_urdf_gate import _raw_build, spelled  # noqa: PLC0415 - the oracle of that module

    rng = random.Random(SEED)
    for _ in range(60):
        token = _respell(rng, "0.05")
        raw = _raw_build(spelled("forearm ixx", token))
        reads = raw.inertias[raw.getJointId("elbow_joint")].inertia[1, 1] > 0.04
        plain = token.replace("&#9;", "\t").replace("&#10;", "\n").replace("&#13;", "\r")
        ours = bool(URDF_NUMBER.fullmatch(plain)) and np.isfinite(
            float(plain.strip(" \t\n\r")) if URDF_NUMBER.fullmatch(plain) else np.nan)
        assert ours == reads, token


# -- the command-line generator ---------------------------------------------------------------

_COMMANDS = [
    ["analyze", "ur5"], ["analyze", "two-link"], ["sag", "ur5"], ["info", "ur5"],
    ["map", "ur5", "-n", "3"],
]
_CHOICE_OPTIONS = ["--frame", "--wrench-frame", "--space", "--mapping", "--singular", "--format"]


def _number_text(rng: random.Random) -> str:
    x = rng.choice([0.0, 1.0, -2.5, 1e4, 3.14159, 1e-3])
    return _respell(rng, repr(x)).replace("&#9;", "\t").replace("&#10;", "\n") \
        .replace("&#13;", "\r")


def _command_line(rng: random.Random, folder: str) -> list[str]:
    argv = list(rng.choice(_COMMANDS))
    robot_nv = 2 if argv[1] == "two-link" else 6
    for _ in range(rng.randint(1, 3)):
        roll = rng.random()
        if roll < 0.35:
            values = [repr(rng.choice([0.0, 0.5, -0.3, 1.0])) for _ in range(robot_nv)]
            values[rng.randrange(robot_nv)] = _number_text(rng)
            argv += ["--q", rng.choice([",", ", ", " ,"]).join(values)]
        elif roll < 0.55:
            argv += ["--joint-stiffness", _number_text(rng)]
        elif roll < 0.65 and argv[0] != "info":
            m = 6 if robot_nv == 6 else 2
            values = ["0"] * m
            values[rng.randrange(m)] = _number_text(rng)
            argv += ["--wrench", ",".join(values)]
        elif roll < 0.75:
            argv += [rng.choice(_CHOICE_OPTIONS),
                     rng.choice(["body", "se3", "cct", "mask", "json", "x" * rng.randint(1, 900),
                                 "b\u00f6dy", ""])]
        elif roll < 0.82:
            argv += ["--tcp", ",".join(_number_text(rng) for _ in range(3))]
        elif roll < 0.9 and argv[0] in ("analyze", "sag", "map"):
            argv += ["-o", rng.choice(["out.json", "", "sub/", "x" * 300, "out.csv"])]  # in cwd
        else:
            argv += [rng.choice(["--max-condition", "--lock", "--tip"]),
                     rng.choice([_number_text(rng), "elbow_joint=" + _number_text(rng),
                                 "y" * rng.randint(1, 500)])]
    return argv


def _check_command_line(argv: list[str], folder, capfd) -> None:
    before = sorted(os.listdir(folder))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        code = main(argv)
    out, err = capfd.readouterr()
    what = f"{argv!r}"[:300]
    assert code in (0, 1, 2), (what, code, err)
    assert "Traceback" not in err and "Warning" not in err, (what, err)
    assert "internal error" not in err, (what, err)
    if code != 0:
        lines = err.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("stiffness-pin"), (what, err)
        assert len(lines[0]) <= 1000, (what, lines[0][:200])
        for i, value in enumerate(argv):  # a value is quoted cut to 60 characters, a path 120
            limit = 120 if i and argv[i - 1] == "-o" else 60
            assert len(value) <= limit or value[:limit + 1] not in lines[0], (what, lines[0][:200])
        assert out == "", what
        assert sorted(os.listdir(folder)) == before, (what, os.listdir(folder))
    else:
        for option in ("--joint-stiffness",):  # what the CLI accepted is of its grammar
            if option in argv:
                last = len(argv) - 1 - argv[::-1].index(option)  # argparse keeps the last
                value = argv[last + 1].strip()
                assert _CLI_NUMBER.fullmatch(value), (what, value)
        for name in os.listdir(folder):
            if name not in before:
                assert not name.startswith("."), (what, name)  # no temporary left
                os.remove(os.path.join(folder, name))


@pytest.mark.parametrize("chunk", range(4))
def test_fuzz_command_lines(chunk, tmp_path, capfd, monkeypatch):
    monkeypatch.chdir(tmp_path)
    rng = random.Random(SEED * 1000 + chunk)
    for _ in range(80):
        _check_command_line(_command_line(rng, str(tmp_path)), str(tmp_path), capfd)


def test_fuzz_urdf_through_the_commands(tmp_path, capfd, monkeypatch):
    monkeypatch.chdir(tmp_path)  # a short path: messages quote a URDF path up to 200 characters
    rng = random.Random(SEED + 7)
    path = tmp_path / "mutated.urdf"
    for _ in range(30):
        text, words, what = _mutated_urdf(rng)
        path.write_text(text)
        command = rng.choice([["info", path.name],
                              ["analyze", path.name, "--joint-stiffness", "1e4"],
                              ["sag", path.name, "--tip", "tool0", "--joint-stiffness", "1e4",
                               "--gravity"]])
        _check_command_line(command, str(tmp_path), capfd)


# -- the long run -----------------------------------------------------------------------------

def _long_run_only(request) -> None:
    if "fuzz_long" not in (request.config.getoption("markexpr") or ""):
        pytest.skip("the long fuzz run: pytest -m fuzz_long")


@pytest.mark.fuzz_long
def test_fuzz_long_urdfs(request):
    _long_run_only(request)
    for text, words, what in _urdf_cases(3000, SEED * 7919):
        _check_urdf_case(text, words, what)


@pytest.mark.fuzz_long
def test_fuzz_long_command_lines(request, tmp_path, capfd, monkeypatch):
    _long_run_only(request)
    monkeypatch.chdir(tmp_path)
    rng = random.Random(SEED * 104729)
    for _ in range(1500):
        _check_command_line(_command_line(rng, str(tmp_path)), str(tmp_path), capfd)
