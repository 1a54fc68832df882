"""Issue 22 item 4: unit slips in the ``--links`` sections are refused (one line, exit 2, no
file) with the metre value suggested, sizes may carry units (mm, cm, m), and ``analyze``,
``sag`` and ``map`` echo the link model (:func:`stiffness_pin.flexible.link_model`).

References are independent of the package: the section formulas and the handbook moduli
written out here, Pinocchio's URDF model built here from the URDF file, the URDF's masses read
from its XML, the masses beyond a spring summed by walking ``parents``.
"""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import stiffness_pin as sp
from stiffness_pin.cli.app import main
from stiffness_pin.cli.links import read_links_file
from stiffness_pin.equilibrium import flexible_arm
from stiffness_pin.errors import InvalidInputError
from stiffness_pin.flexible import SIZE_RANGE, link_model, parse_section

ROOT = Path(__file__).resolve().parent.parent
TUBES = ROOT / "docs" / "ur5_tube_links.json"
UR5_LINKS = ("shoulder_link", "upper_arm_link", "forearm_link", "wrist_1_link", "wrist_2_link",
             "wrist_3_link")
#: aluminium 6061-T6 as the docs list it (Pa)
E_AL, G_AL = 68.9e9, 26e9


def links_file(tmp_path, section: str, name: str = "upper_arm_link") -> Path:
    spec = {lk: {"section": "hollow:0.06,0.05", "material": "aluminium"} for lk in UR5_LINKS}
    spec[name] = {"section": section, "material": "aluminium"}
    path = tmp_path / f"links_{abs(hash(section))}.json"
    path.write_text(json.dumps(spec))
    return path


def run_json(capsys, *argv) -> dict:
    assert main([*argv, "--format", "json"]) == 0
    return json.loads(capsys.readouterr().out)


# -- the unit slip -----------------------------------------------------------------------------

@pytest.mark.parametrize("command,output", [("analyze", "out.txt"), ("sag", "out.txt"),
                                            ("map", "map.csv")])
def test_a_section_in_mm_is_one_line_suggesting_metres_and_writes_nothing(
        capsys, tmp_path, command, output):
    path = links_file(tmp_path, "hollow:60,50")
    out = tmp_path / output
    argv = [command, "ur5", "--links", str(path), "-o", str(out)]
    if command == "map":
        argv += ["-n", "3"]
    assert main(argv) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err.count("\n") == 1
    assert "--links: link 'upper_arm_link': section 'hollow:60,50': 60 m is outside 1 mm..2 m" \
        in captured.err
    assert "did you mean 'hollow:0.06,0.05'?" in captured.err
    assert "Traceback" not in captured.err and not out.exists()


def test_units_in_a_section_give_the_metre_stiffness(capsys, tmp_path):
    metres = run_json(capsys, "analyze", "ur5", "--links", str(links_file(tmp_path,
                                                                        "hollow:0.06,0.05")))
    for written in ("hollow:60mm,50mm", "hollow:6cm,5cm", "hollow:0.06m, 50 mm"):
        res = run_json(capsys, "analyze", "ur5", "--links", str(links_file(tmp_path, written)))
        # the sizes parse to the same doubles (60/1000 is the double nearest 0.06): K agrees to
        # round-off, 1e-14 relative allows for nothing else
        K, K0 = np.array(res["results"]["vjm"]["K"]), np.array(metres["results"]["vjm"]["K"])
        assert np.abs(K - K0).max() <= 1e-14 * np.abs(K0).max()
    assert parse_section("rect:40mm,2cm") == parse_section("rect:0.04,0.02")


@pytest.mark.parametrize("text,words", [
    ("hollow:60,50", ["60 m is outside", "did you mean 'hollow:0.06,0.05'?"]),
    ("hollow:60,0.05", ["did you mean 'hollow:0.06,0.05'?"]),  # only the slipped size divided
    ("rect:40,20", ["did you mean 'rect:0.04,0.02'?"]),
    ("solid:0.5mm", ["0.0005 m is outside 1 mm..2 m", "write the unit"]),
    ("solid:3m", ["3 m is outside"]),  # a unit written: no guess
    ("solid:3000", ["3000 m is outside", "write the unit"]),  # 3 m in mm is still too long
])
def test_the_range_rule_names_the_size(text, words):
    with pytest.raises(InvalidInputError) as info:
        parse_section(text, size_range=SIZE_RANGE)
    message = str(info.value)
    assert message.startswith(f"section {text!r}: ") and "\n" not in message
    assert all(w in message for w in words), message
    if "m" in text.split(":")[1]:
        assert "did you mean" not in message


def test_the_range_is_the_links_files_and_no_inch():
    assert parse_section("hollow:0.06,0", size_range=SIZE_RANGE).dimensions == (0.06, 0.0)
    assert parse_section("solid:1e-5").dimensions == (1e-5,)  # no range asked: [P]'s wires
    with pytest.raises(InvalidInputError, match="section must be"):
        parse_section("solid:2in")


def test_a_unit_in_the_section_grammar_of_the_links_file(capsys, tmp_path):
    for bad in ("hollow:0.06,0_05mm", "hollow:60 mm m,50mm", "hollow:mm,50mm"):
        assert main(["analyze", "ur5", "--links", str(links_file(tmp_path, bad))]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "upper_arm_link" in err and "section" in err


# -- the echo ------------------------------------------------------------------------------------

def _urdf_segments(path: str) -> dict[str, float]:
    """link → the length of its segment, from Pinocchio's URDF model built here: the next joint's
    placement on the chain, or the tip frame's for the last link."""
    model = pin.buildModelFromUrdf(path)
    out = {}
    for name in UR5_LINKS:
        j = model.frames[model.getFrameId(name)].parentJoint
        children = [k for k in range(1, model.njoints) if model.parents[k] == j]
        if children:
            out[name] = float(np.linalg.norm(model.jointPlacements[children[0]].translation))
        else:
            out[name] = float(np.linalg.norm(model.frames[model.getFrameId("tool0")]
                                             .placement.translation))
    return out


def _tube_compliances(length: float) -> np.ndarray:
    D, d = 0.06, 0.05
    A = np.pi * (D**2 - d**2) / 4
    inertia = np.pi * (D**4 - d**4) / 64
    J = np.pi * (D**4 - d**4) / 32
    return np.array([length / (E_AL * A), length**3 / (3 * E_AL * inertia),
                     length**3 / (3 * E_AL * inertia), length / (G_AL * J),
                     length / (E_AL * inertia), length / (E_AL * inertia)])


def test_the_echo_states_lengths_sections_moduli_and_closed_form_compliances(capsys):
    r = sp.load_robot("ur5")
    lengths = _urdf_segments(r.source)
    echo = run_json(capsys, "analyze", "ur5", "--links", str(TUBES))["link_model"]
    assert [row["link"] for row in echo] == list(UR5_LINKS)  # from the root
    for row in echo:
        # the URDF's origins are given to 5 digits and read as doubles: 1e-12 is round-off
        assert row["length"] == pytest.approx(lengths[row["link"]], rel=1e-12)
        assert row["section"] == "hollow(0.06, 0.05 m)" and row["role"] == "link"
        assert (row["E"], row["G"]) == (E_AL, G_AL) and row["compliance_axes"] == "beam"
        # closed forms of the same doubles in another order of operations: round-off only
        assert np.allclose(row["compliances"], _tube_compliances(row["length"]), rtol=1e-12,
                           atol=0)
    sag = run_json(capsys, "sag", "ur5", "--links", str(TUBES))["link_model"]
    wmap = run_json(capsys, "map", "ur5", "-n", "3", "--links", str(TUBES))["link_model"]
    assert sag == echo and wmap == echo  # per arm, the same in the three commands


def _beyond(model: pin.Model, joint: int) -> list[int]:
    """The joints whose chain of parents passes through ``joint`` (itself included)."""
    out = []
    for k in range(1, model.njoints):
        a = k
        while a not in (0, joint):
            a = model.parents[a]
        if a == joint:
            out.append(k)
    return out


def _urdf_mass(path: str) -> float:
    return sum(float(m.get("value")) for m in ET.parse(path).getroot().iter("mass"))


@pytest.mark.parametrize("lock", [[], ["--lock", "wrist_3_joint"]])
def test_the_mass_carried_is_every_body_beyond_the_spring(capsys, lock):
    echo = run_json(capsys, "analyze", "ur5", *lock, "--links", str(TUBES))["link_model"]
    r = sp.load_robot("ur5", lock=[x for x in lock if x != "--lock"])
    model = flexible_arm(r, read_links_file(str(TUBES))).augmented.model
    masses = [model.inertias[k].mass for k in range(model.njoints)]
    for row in echo:
        beyond = _beyond(model, model.getJointId(f"{row['link']}_PX"))
        # the same URDF masses summed in another order: round-off
        assert row["mass_carried"] == pytest.approx(sum(masses[k] for k in beyond), rel=1e-12)
    first = _beyond(model, model.getJointId(f"{echo[0]['link']}_PX"))
    proximal = sum(m for k, m in enumerate(masses) if k not in first)
    # the whole robot: what the first spring carries and what stays before it
    assert echo[0]["mass_carried"] + proximal == pytest.approx(_urdf_mass(r.source), rel=1e-12)
    assert echo[-1]["mass_carried"] < echo[0]["mass_carried"]
    # and from the URDF's XML alone (the augmented model above is the package's): a spring
    # carries its link's distal half (the split of item 6) and every URDF link downstream of it,
    # a locked joint's link included (its mass is welded, not removed)
    urdf = _urdf_link_masses(r.source)
    for row in echo:
        expected = urdf[row["link"]][0] / 2 + sum(urdf[x][0] for x in urdf[row["link"]][1])
        assert row["mass_carried"] == pytest.approx(expected, rel=1e-12), row["link"]


def _urdf_link_masses(path: str) -> dict[str, tuple[float, list[str]]]:
    """URDF link → (its mass, the links below it in the URDF tree), from the XML."""
    root = ET.parse(path).getroot()
    mass = {}
    for link in root.findall("link"):
        m = link.find("inertial/mass")
        mass[link.get("name")] = 0.0 if m is None else float(m.get("value"))
    children: dict[str, list[str]] = {}
    for joint in root.findall("joint"):  # not the <joint> of a <transmission>
        children.setdefault(joint.find("parent").get("link"), []).append(
            joint.find("child").get("link"))

    def below(name: str) -> list[str]:
        out = []
        for c in children.get(name, []):
            out += [c, *below(c)]
        return out

    return {name: (m, below(name)) for name, m in mass.items()}


def test_a_matrix_link_is_echoed_with_its_inverse_diagonal(capsys, tmp_path):
    k = np.array([1e6, 2e6, 4e6, 1e3, 2e3, 5e3])
    path = tmp_path / "matrix.json"
    path.write_text(json.dumps({"forearm_link": np.diag(k).tolist()}))
    (row,) = run_json(capsys, "sag", "ur5", "--links", str(path))["link_model"]
    assert row["section"] == "6x6 matrix" and row["E"] is None and row["G"] is None
    assert row["compliance_axes"] == "PX..RZ"
    assert np.allclose(row["compliances"], 1 / k, rtol=1e-14, atol=0)  # a diagonal inverted


def test_no_links_no_link_model(capsys):
    out = run_json(capsys, "analyze", "ur5", "--gravity")
    assert out["link_model"] is None
    assert main(["sag", "ur5", "--gravity"]) == 0
    assert "link model" not in capsys.readouterr().out
    assert link_model(sp.load_robot("ur5")) == ()


def test_the_table_shows_units_and_every_spring(capsys):
    assert main(["analyze", "ur5", "--links", str(TUBES)]) == 0
    out = capsys.readouterr().out
    head = next(line for line in out.splitlines() if "carried (kg)" in line)
    for unit in ("ℓ (m)", "E (Pa)", "G (Pa)", "c_x (m/N)", "c_θz (rad/N·m)"):
        assert unit in head
    assert sum("hollow(0.06, 0.05 m)" in line for line in out.splitlines()) == len(UR5_LINKS)


@pytest.mark.parametrize("moduli, culprit, hint", [
    ({"E": 200, "G": 80e9}, "E = 200 Pa", "did you mean 2e+11 (200 GPa)?"),
    ({"E": 200e9, "G": 80}, "G = 80 Pa", "did you mean 8e+10 (80 GPa)?"),
    ({"E": 1e20, "G": 80e9}, "E = 1e+20 Pa", "moduli are in Pa"),
])
def test_a_modulus_typed_in_gpa_is_a_one_line_error(tmp_path, capsys, moduli, culprit, hint):
    # E = 200 (GPa meant) made the links 1e9 times softer, silently
    path = tmp_path / "links.json"
    path.write_text(json.dumps({"*": {"section": "hollow:60mm,50mm", **moduli}}))
    assert main(["analyze", "ur5", "--links", str(path)]) == 2
    out, err = capsys.readouterr()
    (line,) = err.splitlines()
    assert out == "" and culprit in line and hint in line, line
