"""The ``--format json`` output of every command against its JSON Schema (docs/schemas/).

Each schema (JSON Schema draft 2020-12) lists every key of its output as ``required`` and closes
every object with ``additionalProperties: false``, so an undocumented key or a missing one fails
here. The cases below run each command in-process on inputs chosen so that every optional branch
of its output appears (with and without a load, each mapping, se3/translation/planar, flexible
links, link weights, passive and locked joints, a tool offset, singular configurations, branched
trees, a free tool axis, one force per path point, an infeasible strategy, compensation, ...). A
new command with ``--format json`` fails :func:`test_every_json_command_has_a_schema_and_cases`
until it has a schema and cases.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import pytest
from jsonschema import Draft202012Validator

from stiffness_pin.cli.app import build_parser, main

ROOT = Path(__file__).resolve().parent.parent
SCHEMAS = ROOT / "docs" / "schemas"
DATA = ROOT / "tests" / "data"
LINKS = str(ROOT / "docs" / "ur5_tube_links.json")
RRP = str(DATA / "rrp_arm.urdf")
LOAD = ["--wrench", "0,0,-50,0,0,0"]
#: the tool of the task-space examples (docs/guides/tasks.md) and a target pointing it along x
TCP = ["--tcp", "0,0,0.1,0,1.5707963267948966,0"]
TOOL_X = "0,1.5707963267948966,0"

#: the input files of the cases, written into the scratch folder "{tmp}" before each run: three
#: poses of the worked example, one force per pose, and two poses near the edge of the UR5's
#: reach with the tool vertical, where φ = 0 is out of reach (the fixed strategy infeasible)
INPUTS = {
    "poses.csv": "x,y,z,roll,pitch,yaw\n" + "".join(
        f"0.5,{y},0.25,{TOOL_X}\n" for y in ("0.01", "0.0299259", "0.0498518")),
    "forces.csv": "fx,fy,fz\n0,-200,-100\n0,-150,-100\n10,-200,-100\n",
    "edge.csv": "x,y,z,roll,pitch,yaw\n0.8,0.01,0.2,3.141592653589793,0,0\n"
                "0.8,0.03,0.2,3.141592653589793,0,0\n",
    # a 6x6 link and a beam with units: the link model's matrix row (E, G null) and a beam row
    "matrix_links.json": '{"forearm_link": [' + ", ".join(
        "[" + ", ".join("1e6" if i == j else "0" for j in range(6)) + "]" for i in range(6))
        + '], "upper_arm_link": {"section": "hollow:60mm,50mm", "material": "steel"}}',
}

#: schema name (the command path joined by "-") -> the argument lists run with --format json;
#: "{tmp}" is replaced by a scratch folder
CASES: dict[str, list[list[str]]] = {
    "analyze": [
        ["ur5"],
        ["ur5", *LOAD, "--mapping", "all"],
        ["ur5", *LOAD, "--mapping", "all", "--c", "0.1,0.2,0.3,0,0,0", "--S", "100",
         "--frame", "spatial"],
        ["ur5", *LOAD, "--frame", "world_aligned", "--wrench-frame", "body"],
        ["ur5", "--space", "translation", "--wrench", "0,0,-50"],
        ["two-link", "--space", "planar", "--wrench", "0,-10"],
        ["ur5", "--wrench", "0,0,-50", "--tcp", "0,0,0.1,0,0,0.5", "--lock",
         "wrist_3_joint=0.2", "--space", "translation", "--joint-stiffness", "1e4"],
        [RRP, "--joint-stiffness", "1e4,2e4,1e5", "--wrench", "0,0,-10,0,0,0"],
        ["ur5", "--q", "0,0,0,0,0,0", "--singular", "pinv"],
        ["ur5", *LOAD, "--joint-stiffness", "1e5,1e5,-5e4,2e4,2e4,2e4", "--allow-indefinite"],
        ["ur5", *LOAD, "--links", LINKS, "--gravity"],
        # balanced: a dead force at a point of the passive axis (world_aligned: no follower)
        ["ur5", *LOAD, "--passive", "wrist_3_joint", "--frame", "world_aligned"],
        ["ur5", "--wrench", "0,0,-50", "--gravity", "--space", "translation"],
    ],
    "sag": [
        ["ur5"],
        ["ur5", "--wrench", "0,0,-200,0,0,0", "--gravity", "--links", LINKS],
        ["ur5", *LOAD, "--wrench-frame", "body", "--frame", "spatial"],
        ["ur5", "--space", "translation", "--wrench", "0,0,-50", "--gravity"],
        [RRP, "--joint-stiffness", "1e4", "--wrench", "0,0,-10,0,0,0"],
        ["ur5", "--q", "0,0,0,0,0,0", "--gravity"],  # singular pose: compliance, no K
        ["ur5", "--links", "{tmp}/matrix_links.json"],  # link model: a matrix and a beam
    ],
    "map": [
        ["ur5", "-n", "20"],
        ["ur5", "-n", "20", *LOAD, "-o", "{tmp}/map.csv", "--npz", "{tmp}/map.npz"],
        ["ur5", *LOAD, "--grid", "shoulder_lift_joint=-2:-1:3", "--grid", "elbow_joint=0.5:1.5:2",
         "--singular", "pinv", "--frame", "spatial"],
        ["ur5", "-n", "10", *LOAD, "--mapping", "ect", "--c", "0.1,0.2,0.3,0,0,0"],
        ["ur5", "-n", "10", *LOAD, "--mapping", "ct", "--singular", "raise"],
        ["ur5", "-n", "10", *LOAD, "--mapping", "symmetric", "--S", "100"],
        ["ur5", "-n", "30", *LOAD, "--floor", "0", "--collision"],
        ["ur5", "-n", "10", "--space", "translation", "--wrench", "0,0,-50", "--tcp", "0,0,0.1"],
        ["ur5", "-n", "10", *LOAD, "--links", LINKS, "--gravity"],
        ["panda", "-n", "10", *LOAD, "--gravity", "--lock", "panda_joint7"],
        ["ur5", "--q", "0,0,0,0,0,0", "--grid", "wrist_1_joint=0:0.1:2",
         "--joint-stiffness", "1e5,1e5,-5e4,2e4,2e4,2e4", "--allow-indefinite"],
    ],
    "info": [
        ["ur5"],
        ["erd:talos/talos_left_arm"],
        ["erd:talos/talos_left_arm", "--tip", "gripper_left_motor_double_link"],
        ["panda", "--lock", "panda_joint7=0.3", "--tcp", "0,0,0.1"],
        [RRP],
        ["kinova"],
    ],
    "robots": [
        [],
    ],
    "identify-cartesian": [
        [str(DATA / "identification_cartesian.csv"), "--m0", "0.0705,-2.4331,1.0767"],
        [str(DATA / "identification_se3.csv"), "--wrench0", "5,-3,-20,0.5,1,-0.3"],
    ],
    "identify-joints": [
        ["two-link", str(DATA / "identification_two_link.csv")],
        ["two-link", str(DATA / "identification_two_link.csv"), "--mapping", "ct",
         "--structure", "full"],
        ["ur5", str(DATA / "identification_ur5.csv"), "--wrench-frame", "body", "--method",
         "trf"],
    ],
    "loop": [
        ["two-link", "--steps", "120"],
        ["two-link", "--steps", "60", "--all"],
        ["two-link", "--steps", "60", "--mapping", "ect", "--c", "10,20"],
        ["stewart", "--steps", "60", "--motion", "se3", "--joint-stiffness", "K2"],
        ["stewart", "--steps", "60", "--motion", "t3"],
        ["ur5", "--steps", "60", "--radius", "0.05", "--plane", "yz", *LOAD],
        ["ur5", "--steps", "60", "--space", "translation", "--frame", "world_aligned"],
    ],
    "prompt": [
        [],
        ["--theta", "0.5,1", "--E", "aluminium", "--section", "hollow:0.03,0.02"],
        ["--table"],
    ],
    "control": [
        ["two-link", "--duration", "0.2"],
        ["two-link", "--k-ctrl", "diag(20 + 10*sin(theta2), 10 + 20*cos(theta1))", "--cycle",
         "0.3", "--damping", "0.05", "--period", "0.4", "--duration", "0.5"],
        ["two-link", "--duration", "0.1", "--torque", "1,0", "--plot", "{tmp}/energy.png"],
        ["ur5", "--duration", "0.1", "--wrench", "5,0,-5,0,0,0.5", "--frame", "spatial"],
    ],
    "pose": [
        ["ur5", *TCP, "--xyz", "0.5,0.01,0.25", "--rpy", TOOL_X, "--force", "-200,0,-100"],
        ["ur5", *TCP, "--xyz", "0.5,0.01,0.25", "--rpy", "0,90,0", "--degrees", "--force",
         "-200,0,-100", "--free-axis", "z", "--samples", "2"],
        ["ur5", *TCP, "--xyz", "0.5,0.01,0.25", "--rpy", TOOL_X, "--force", "-200,0,-100,0,0,1",
         "--free-axis", "y", "--samples", "2", "--gravity", "--links", LINKS,
         "--joint-stiffness", "1e5", "--max-condition", "inf"],
        ["panda", "--lock", "panda_joint7=0.3", "--xyz", "0.4,0,0.45", "--rpy",
         "3.141592653589793,0,0.4856", "--force", "0,0,-50"],
    ],
    "path": [
        ["ur5", "{tmp}/poses.csv", *TCP, "--force", "0,-200,-100", "--free-axis", "z",
         "--samples", "2"],
        ["ur5", "{tmp}/poses.csv", *TCP, "--forces", "{tmp}/forces.csv", "--branch", "any",
         "--gravity", "--links", LINKS],
        ["ur5", "{tmp}/poses.csv", *TCP, "--force", "0,-200,-100,0,0,1", "--free-axis", "z",
         "--samples", "2", "--compensate", "--smoothness", "0", "-o", "{tmp}/path.csv",
         "--plot", "{tmp}/path.png"],
        ["ur5", "{tmp}/edge.csv", *TCP, "--force", "0,-200,-100", "--free-axis", "z",
         "--samples", "4", "--branch", "0"],
    ],
}

#: the robots --all listing loads every example-robot-data URDF (a few seconds): run once
SLOW_CASES = {"robots": [["--all"]]}


def schema(name: str) -> dict:
    return json.loads((SCHEMAS / f"{name}.json").read_text(encoding="utf-8"))


def json_commands(parser: argparse.ArgumentParser | None = None,
                  prefix: tuple[str, ...] = ()) -> list[str]:
    """The command paths (joined by "-") whose parser has ``--format`` with a ``json`` choice."""
    parser = parser or build_parser()
    found = []
    for action in parser._actions:
        if "--format" in action.option_strings and "json" in (action.choices or ()):
            found.append("-".join(prefix))
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                found += json_commands(sub, (*prefix, name))
    return found


#: outputs of the cases that write no file, by (name, argv): each runs once per session
_OUTPUTS: dict[tuple[str, tuple[str, ...]], dict] = {}


def run_json(capsys, name: str, argv: list[str], tmp_path: Path) -> dict:
    key = (name, tuple(argv))
    if key in _OUTPUTS:
        return json.loads(json.dumps(_OUTPUTS[key]))  # a copy
    cached = not any("{tmp}" in a for a in argv)
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    for file, text in INPUTS.items():
        (tmp_path / file).write_text(text, encoding="utf-8")
    command = name.split("-") if name.startswith("identify") else [name]
    quiet = ["--quiet"] if name in ("loop", "control", "path") else []
    code = main([*command, *argv, "--format", "json", *quiet])
    out = capsys.readouterr()
    assert code == 0, f"{name} {' '.join(argv)}: exit {code}\n{out.err}"
    if cached:
        _OUTPUTS[key] = json.loads(out.out)
    return json.loads(out.out)


def _errors(name: str, data: dict) -> list[str]:
    validator = Draft202012Validator(schema(name))
    return [f"{'/'.join(map(str, e.absolute_path)) or '(top)'}: {e.message[:300]}"
            for e in sorted(validator.iter_errors(data), key=lambda e: list(e.absolute_path))]


CASE_IDS = [(name, i) for name, cases in CASES.items() for i in range(len(cases))]


@pytest.mark.parametrize(("name", "index"), CASE_IDS, ids=[f"{n}-{i}" for n, i in CASE_IDS])
def test_output_validates_against_its_schema(capsys, tmp_path, name, index):
    data = run_json(capsys, name, CASES[name][index], tmp_path)
    assert not _errors(name, data), "\n".join(_errors(name, data))


@pytest.mark.parametrize(("name", "argv"), [(n, a) for n, c in SLOW_CASES.items() for a in c])
def test_slow_output_validates_against_its_schema(capsys, tmp_path, name, argv):
    data = run_json(capsys, name, argv, tmp_path)
    assert not _errors(name, data), "\n".join(_errors(name, data))


def test_every_json_command_has_a_schema_and_cases():
    commands = json_commands()
    assert "analyze" in commands and "identify-joints" in commands
    for name in commands:
        assert (SCHEMAS / f"{name}.json").is_file(), f"{name}: no docs/schemas/{name}.json"
        assert CASES.get(name), f"{name}: no cases in tests/test_schemas.py"
    extra = {p.stem for p in SCHEMAS.glob("*.json")} - set(commands)
    assert not extra, f"schemas of no command: {sorted(extra)}"


#: the keywords whose subschemas are conditions on an object described elsewhere, not objects
CONDITIONS = ("if", "then", "else", "not")


def _objects(node, path="#"):
    """Every schema object of ``node`` that describes a JSON object, with its path."""
    if isinstance(node, dict):
        if node.get("type") == "object" or "properties" in node:
            yield path, node
        for key, value in node.items():
            if key not in CONDITIONS:
                yield from _objects(value, f"{path}/{key}")
    elif isinstance(node, list):
        for i, value in enumerate(node):
            yield from _objects(value, f"{path}/{i}")


@pytest.mark.parametrize("path", sorted(SCHEMAS.glob("*.json")), ids=lambda p: p.stem)
def test_schema_is_valid_closed_and_described(path):
    doc = json.loads(path.read_text(encoding="utf-8"))
    Draft202012Validator.check_schema(doc)
    assert doc["$schema"] == "https://json-schema.org/draft/2020-12/schema"
    assert doc.get("title") and doc.get("description")
    for where, obj in _objects(doc):
        if "properties" not in obj:  # a map keyed by names: its values are described
            assert "additionalProperties" in obj or "propertyNames" in obj, where
            continue
        assert obj.get("additionalProperties") is False, f"{where}: not closed"
        optional = set(obj["properties"]) - set(obj.get("required", []))
        assert optional <= set(obj.get("x-optional", [])), (
            f"{where}: keys not required: {sorted(optional)}")
        for key, prop in obj["properties"].items():
            assert prop.get("description") or "$ref" in prop, f"{where}/{key}: no description"


@pytest.mark.parametrize("name", sorted(CASES))
def test_an_undocumented_or_a_missing_key_fails(capsys, tmp_path, name):
    data = run_json(capsys, name, CASES[name][0], tmp_path)
    assert _errors(name, {**data, "undocumented": 1}), "an extra key passes"
    first = next(iter(data))
    assert _errors(name, {k: v for k, v in data.items() if k != first}), "a missing key passes"
