"""Loading robots: the catalog, URDF paths, locking, tips, configurations, and bad files."""

from __future__ import annotations

import ast
import importlib
import inspect
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from support import robot

import stiffness_pin as sp
from stiffness_pin.robot_catalog import CATALOG, project_robots_dir

# built-in robots the README lists (its "What it computes" section), the two-link arm of
# [G] Sec. VI-A
REQUIRED = {"ur3", "ur5", "ur10", "panda", "kinova", "xarm7", "z1", "twodofs", "two-link"}


def test_catalog_lists_the_required_arms():
    names = [e.name for e in sp.catalog()]
    assert REQUIRED <= set(names)
    assert len([n for n in names if n != "two-link"]) >= 8
    for e in sp.catalog():
        assert e.path().is_file(), e.name
        assert e.dof == len(e.theta0) == len(e.nominal_stiffness)


@pytest.mark.parametrize("name", list(CATALOG))
def test_every_catalog_robot_loads_with_a_non_singular_q0(name):
    r = robot(name)
    entry = CATALOG[name]
    assert r.name == name and r.tip == entry.tip
    assert r.model.frames[r.tip_id].name == entry.tip
    assert r.nv == entry.dof and len(r.joint_names) == r.nv
    assert r.q0.shape == (r.nq,)
    frame = "body" if entry.space == "se3" else "world_aligned"
    J = sp.task_jacobian(r, r.q0, frame=frame, space=entry.space)
    s = np.linalg.svd(J, compute_uv=False)
    # full rank min(m, n) with a comfortable margin: q0 is far from singularities
    assert s[-1] / s[0] > 1e-2, f"{name}: cond(J(q0)) = {s[0] / s[-1]:.3g}"
    lo, hi = r.angle_limits()
    theta = r.theta_from_configuration(r.q0)
    assert np.all(theta >= lo - 1e-12) and np.all(theta <= hi + 1e-12)


def test_panda_fingers_are_locked():
    r = robot("panda")
    assert r.nv == 7 and set(r.locked) == {"panda_finger_joint1", "panda_finger_joint2"}
    assert all("finger" not in n for n in r.joint_names)


def test_kinova_has_continuous_joints():
    r = robot("kinova")
    assert (r.nq, r.nv) == (9, 6)
    theta = np.array([0.3, 2.9, 1.3, -2.07, 1.4, 0.0])  # any angles inside the limits
    q = r.configuration_from_theta(theta)
    assert q.shape == (9,)
    # (cos, sin) and back by atan2: a few roundings of O(1) numbers
    assert np.allclose(r.theta_from_configuration(q), theta, rtol=0, atol=1e-15)
    # a continuous joint stores (cos θ, sin θ)
    j1 = r.joints[0]
    assert j1.nq == 2 and np.allclose(q[j1.idx_q:j1.idx_q + 2], [np.cos(0.3), np.sin(0.3)],
                                      rtol=0, atol=1e-15)
    with pytest.raises(sp.InvalidInputError, match="nq=9.*continuous joints"):
        r.check_configuration(theta)


def test_random_configurations_respect_limits(rng):
    for name in ("ur5", "panda", "kinova", "z1"):
        r = robot(name)
        lo, hi = r.angle_limits()
        for _ in range(20):
            theta = r.theta_from_configuration(r.random_configuration(rng))
            finite = np.isfinite(lo)
            assert np.all(theta[finite] >= lo[finite] - 1e-12)
            assert np.all(theta[finite] <= hi[finite] + 1e-12)


def test_load_from_path_and_default_tip():
    path = project_robots_dir() / "two_link.urdf"
    r = sp.load_robot(path)
    assert r.tip == "tip" and r.nv == 2 and r.name == "two_link"
    # stretched along x: l1 + l2 = 0.29 + 0.23 m ([G] Sec. VI-A)
    assert np.allclose(r.tip_position(np.zeros(2)), [0.52, 0.0, 0.0], rtol=0, atol=1e-15)


def test_custom_tip_and_lock_on_a_catalog_robot():
    r = sp.load_robot("ur5", tip="wrist_3_link", lock=["shoulder_pan_joint"])
    assert r.nv == 5 and "shoulder_pan_joint" not in r.joint_names
    # the catalog q0 and nominal stiffness of the remaining joints are kept
    full = robot("ur5")
    assert np.array_equal(r.q0, full.q0[1:])
    assert np.array_equal(r.nominal_stiffness, full.nominal_stiffness[1:])
    locked = sp.load_robot("ur5", lock={"elbow_joint": 1.0})  # any angle
    assert locked.locked == {"elbow_joint": 1.0}
    tip = locked.tip_position(locked.q0)
    q = full.q0.copy()
    q[2] = 1.0
    # the locked joint becomes a fixed placement: the same product of SE(3) up to rounding
    assert np.allclose(tip, full.tip_position(q), rtol=0, atol=1e-14)


# --- bad robot descriptions --------------------------------------------------------------------

LINK = '<link name="{}"/>'
REV = ('<joint name="{n}" type="revolute"><parent link="{p}"/><child link="{c}"/>'
       '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>')


def _urdf(body: str) -> str:
    return f'<?xml version="1.0"?><robot name="bad">{body}</robot>'


def _chain(extra: str = "") -> str:
    return _urdf(LINK.format("a") + LINK.format("b") + REV.format(n="j1", p="a", c="b") + extra)


BAD = {
    "empty": ("", "empty"),
    "not_xml": ("this is not xml <robot", "not valid XML"),
    "not_urdf": ("<sdf><model/></sdf>", "not a URDF"),
    "no_links": (_urdf(""), "no <link>"),
    "no_movable": (_urdf(LINK.format("a") + LINK.format("b") + '<joint name="j" type="fixed">'
                         '<parent link="a"/><child link="b"/></joint>'), "no movable joint"),
    "floating": (_urdf(LINK.format("a") + LINK.format("b") + '<joint name="j" type="floating">'
                       '<parent link="a"/><child link="b"/></joint>'), "floating"),
    "unknown_link": (_urdf(LINK.format("a") + REV.format(n="j1", p="a", c="ghost")),
                     "child link 'ghost' is not defined"),
    "duplicate_link": (_chain(LINK.format("b")), "link 'b' is defined twice"),
    "two_parents": (_chain(LINK.format("c") + REV.format(n="j2", p="c", c="b")),
                    "already has parent joint"),
    "loop": (_urdf(LINK.format("a") + LINK.format("b") + REV.format(n="j1", p="a", c="b")
                   + REV.format(n="j2", p="b", c="a")), "cycle"),
    "detached_cycle": (_urdf("".join(LINK.format(x) for x in "abcd")
                             + REV.format(n="j1", p="a", c="b") + REV.format(n="j2", p="c", c="d")
                             + REV.format(n="j3", p="d", c="c")), "cycle unreachable"),
    "two_roots": (_urdf(LINK.format("a") + LINK.format("b") + LINK.format("x")
                        + REV.format(n="j1", p="a", c="b")), "several root links"),
    "zero_axis": (_chain().replace('xyz="0 0 1"', 'xyz="0 0 0"'),
                  r"axis \(0.0, 0.0, 0.0\) is zero"),
    "bad_origin": (_chain().replace("<axis", '<origin xyz="0 a 0"/><axis'), "origin xyz"),
    "nan_axis": (_chain().replace('xyz="0 0 1"', 'xyz="0 nan 1"'), "finite"),
    "inverted_limits": (_chain().replace('lower="-1" upper="1"', 'lower="1" upper="-1"'),
                        "exceeds upper"),
    "no_limit": (_chain().replace('<limit lower="-1" upper="1" effort="1" velocity="1"/>', ""),
                 "needs a <limit>"),
    "unknown_type": (_chain().replace('type="revolute"', 'type="hinge"'), "unknown type 'hinge'"),
    "no_name": (_urdf('<link/>'), "has no name"),
}


@pytest.mark.parametrize("case", list(BAD))
def test_bad_urdf_is_refused_with_a_clear_message(case, tmp_path, capfd):
    text, message = BAD[case]
    path = tmp_path / f"{case}.urdf"
    path.write_text(text)
    with pytest.raises(sp.RobotModelError, match=message) as info:
        sp.load_robot(path)
    assert str(path) in str(info.value)
    assert "\n" not in str(info.value)
    out, err = capfd.readouterr()
    assert out == "" and err == ""  # no parser dump on the terminal


def test_missing_file_and_directory(tmp_path):
    with pytest.raises(sp.RobotModelError, match="no such file"):
        sp.load_robot(tmp_path / "nothing.urdf")
    with pytest.raises(sp.RobotModelError, match="is a directory"):
        sp.load_robot(str(tmp_path) + "/")


def test_unknown_catalog_name():
    with pytest.raises(sp.RobotModelError, match="unknown robot 'ur6'.*ur5"):
        sp.load_robot("ur6")


def test_unknown_tip_and_lock(tmp_path):
    with pytest.raises(sp.RobotModelError, match="unknown tip 'hand'"):
        sp.load_robot("ur5", tip="hand")
    with pytest.raises(sp.RobotModelError, match="cannot lock 'elbow'.*movable joints"):
        sp.load_robot("ur5", lock=["elbow"])
    path = tmp_path / "chain.urdf"
    path.write_text(_chain())
    with pytest.raises(sp.RobotModelError, match="no movable joint left"):
        sp.load_robot(path, lock=["j1"])


def test_several_chains_need_a_tip(tmp_path):
    text = _urdf(LINK.format("a") + LINK.format("b") + LINK.format("c")
                 + REV.format(n="j1", p="a", c="b") + REV.format(n="j2", p="a", c="c"))
    path = tmp_path / "fork.urdf"
    path.write_text(text)
    with pytest.raises(sp.RobotModelError,
                       match=r"2 candidate tips: choose one with --tip NAME .*"
                             r": b \(1\), c \(1\)\)$"):
        sp.load_robot(path)
    r = sp.load_robot(path, tip="c")
    # the other branch is off the chain to the tip: locked, the analysis follows a → c
    assert r.joint_names == ["j2"] and r.locked == {"j1": 0.0}


def test_branch_off_the_chain_is_locked_automatically():
    r = sp.load_robot("panda")
    full = pin.buildModelFromUrdf(str(CATALOG["panda"].path()))
    assert full.nv == 9 and r.nv == 7  # 7 arm joints + 2 finger joints


# --- a Robot is complete when built ------------------------------------------------------------

def test_a_robot_is_immutable():
    r = sp.load_robot("ur5")
    for name, value in [("q0", np.zeros(6)), ("tcp", None), ("build_recipe", None),
                        ("name", "x"), ("tip", "x"), ("q0_source", "x"), ("model", None),
                        ("data", None), ("nominal_stiffness", None), ("default_space", "planar")]:
        with pytest.raises(AttributeError, match="immutable"):
            setattr(r, name, value)
    with pytest.raises(AttributeError, match="immutable"):
        del r.q0
    with pytest.raises(ValueError, match="read-only"):
        r.q0[0] = 1.0
    with pytest.raises(ValueError, match="read-only"):
        r.nominal_stiffness[0] = 1.0
    # the mutable-looking attributes hand out copies
    r.locked["x"] = 1.0
    r.build_recipe["tip"] = "x"
    assert r.locked == {} and r.build_recipe["tip"] == "tool0"
    # a pickled robot (process pools) stays read-only
    import pickle

    back = pickle.loads(pickle.dumps(r))
    assert np.array_equal(back.q0, r.q0) and not back.q0.flags.writeable


def test_with_tcp_gives_the_robot_load_robot_builds():
    r = sp.load_robot("ur5")
    offset = [0.01, -0.02, 0.15, 0.1, -0.2, 0.3]  # any offset and rpy
    tool = r.with_tcp(offset)
    loaded = sp.load_robot("ur5", tcp=offset)
    assert r.tcp is None and r.tip == "tool0"  # the original is unchanged
    assert tool.tip == loaded.tip == "tool0_tcp"
    assert tool.tcp.isApprox(loaded.tcp, 0.0)
    assert np.array_equal(tool.q0, r.q0) and tool.q0_source == r.q0_source
    q = r.q0
    # the same model built the same way: the same placements bit for bit
    assert np.array_equal(tool.tip_placement(q).homogeneous, loaded.tip_placement(q).homogeneous)
    assert tool.build_recipe["tcp"].isApprox(loaded.build_recipe["tcp"], 0.0)
    assert [f.name for f in tool.model.frames] == [f.name for f in loaded.model.frames]
    # a new offset replaces the old one (measured from the tip link), None removes it
    again = tool.with_tcp([0.0, 0.0, 0.3])
    assert again.model.nframes == tool.model.nframes
    M = r.tip_placement(q) * pin.SE3(np.eye(3), np.array([0.0, 0.0, 0.3]))
    assert np.allclose(again.tip_placement(q).homogeneous, M.homogeneous, rtol=0, atol=1e-15)
    plain = tool.with_tcp(None)
    assert plain.tip == "tool0" and plain.tcp is None and plain.build_recipe["tcp"] is None
    with pytest.raises(sp.InvalidInputError, match="tcp"):
        r.with_tcp([0.0, 1.0])


def test_with_q0_gives_a_new_robot():
    r = sp.load_robot("ur5")
    q = np.linspace(-0.5, 0.5, 6)  # any configuration
    moved = r.with_q0(q)
    assert np.array_equal(moved.q0, q) and moved.q0_source == "given"
    assert r.q0_source == "q0" and not np.array_equal(r.q0, q)
    assert moved.model is r.model and moved.data is not r.data  # its own workspace
    with pytest.raises(sp.InvalidInputError, match="q0 must be a configuration vector"):
        r.with_q0(np.zeros(5))
    with pytest.raises(sp.InvalidInputError, match="q0"):
        r.with_q0([np.nan] * 6)


def test_a_robot_built_in_python_has_no_recipe():
    r = sp.load_robot("two-link")
    bare = sp.Robot("arm", r.model, "tip")
    assert bare.build_recipe is None and bare.q0_source == "neutral"
    assert np.array_equal(bare.q0, pin.neutral(r.model))
    with pytest.raises(sp.RobotModelError, match="unknown tip frame 'hand'"):
        sp.Robot("arm", r.model, "hand")
    with pytest.raises(sp.InvalidInputError, match="default_space"):
        sp.Robot("arm", r.model, "tip", default_space="plane")


# --- the project's robot files: one way to find them -------------------------------------------

ROOT = Path(__file__).resolve().parent.parent
ROBOT_FILES = sorted(p.name for p in (ROOT / "robots").glob("*.urdf"))


def test_the_robot_files_are_found_where_the_package_runs_from():
    found = project_robots_dir()
    assert ROBOT_FILES and sorted(p.name for p in found.glob("*.urdf")) == ROBOT_FILES
    if Path(sp.__file__).resolve().parent == ROOT / "stiffness_pin":  # a development install
        assert found.resolve() == (ROOT / "robots").resolve()


def _build_wheel(tmp: Path) -> Path:
    """The wheel of a copy of the source tree (the checkout is left untouched), built offline
    with the installed setuptools (>= 70.1, the test extra)."""
    src = tmp / "src"
    shutil.copytree(ROOT, src, ignore=shutil.ignore_patterns(
        ".git", "build", "dist", "*.egg-info", "__pycache__", "*.nbi", "*.nbc", ".ruff_cache",
        "benchmarks", "tests", "docs", ".ci"))
    out = tmp / "wheel"
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation",
                    "--no-index", "-q", str(src), "-w", str(out)], check=True, timeout=120,
                   capture_output=True)
    (wheel,) = out.glob("stiffness_pin-*.whl")
    return wheel


@pytest.mark.process
def test_an_installed_wheel_finds_its_robot_files(tmp_path):
    """Build the wheel, check it ships the robot files, the stub and py.typed, install it into a
    folder and find the files from there: in a bare interpreter (``-S``: no site-packages, so
    neither this checkout nor its development install is visible), then by loading the two-link
    arm through Pinocchio."""
    import zipfile

    wheel = _build_wheel(tmp_path)
    names = set(zipfile.ZipFile(wheel).namelist())
    assert {f"stiffness_pin/robots/{n}" for n in ROBOT_FILES} <= names
    assert {"stiffness_pin/__init__.pyi", "stiffness_pin/py.typed"} <= names
    target = tmp_path / "site"
    subprocess.run([sys.executable, "-m", "pip", "install", "--no-deps", "--no-index", "-q",
                    "--target", str(target), str(wheel)], check=True, timeout=120,
                   capture_output=True)
    probe = ("import sys; sys.path.insert(0, {t!r}); import stiffness_pin; "
             "from stiffness_pin.robot_catalog import project_robots_dir; "
             "print(stiffness_pin.__file__); print(project_robots_dir()); {extra}")
    bare = subprocess.run([sys.executable, "-S", "-c", probe.format(t=str(target), extra="")],
                          capture_output=True, text=True, timeout=60, cwd=tmp_path, check=True)
    module, folder = bare.stdout.split("\n")[:2]
    assert Path(module).is_relative_to(target) and Path(folder) == target / "stiffness_pin/robots"
    assert sorted(p.name for p in Path(folder).glob("*.urdf")) == ROBOT_FILES
    extra = "print(stiffness_pin.load_robot('two-link').source)"
    full = subprocess.run([sys.executable, "-c", probe.format(t=str(target), extra=extra)],
                          capture_output=True, text=True, timeout=60, cwd=tmp_path, check=True)
    assert Path(full.stdout.split("\n")[2]) == target / "stiffness_pin/robots/two_link.urdf"



@pytest.mark.process
def test_a_source_checkout_finds_its_robot_files():
    """A command started in the checkout imports the checkout's ``stiffness_pin`` (the folder
    comes first on ``sys.path``), whatever is installed (a regular install, as CI makes, or a
    development one): the robot files are the checkout's ``robots/``."""
    root = Path(__file__).resolve().parent.parent
    probe = ("import stiffness_pin.robot_catalog as c; print(c.__file__); "
             "print(c.project_robots_dir())")
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                         timeout=60, cwd=root, check=True).stdout.split("\n")
    assert Path(out[0]).is_relative_to(root)
    assert Path(out[1]).resolve() == root / "robots"
    assert sorted(p.name for p in Path(out[1]).glob("*.urdf")) == ROBOT_FILES

# --- the top level -------------------------------------------------------------------------------

def _stub_names() -> dict[str, str]:
    """name -> the module the stub ``__init__.pyi`` imports it from (``""``: a subpackage)."""
    tree = ast.parse((Path(sp.__file__).parent / "__init__.pyi").read_text(encoding="utf-8"))
    out = {}
    for node in tree.body:
        if isinstance(node, ast.ImportFrom):
            assert node.level == 1, ast.unparse(node)
            for a in node.names:
                assert a.asname == a.name, f"the stub re-exports {a.name} as {a.asname}"
                out[a.name] = node.module or ""
        elif isinstance(node, ast.Assign) and node.targets[0].id == "__all__":
            stub_all = ast.literal_eval(node.value)
    assert stub_all == list(sp.__all__), "the stub's __all__ differs from the package's"
    return out


def test_the_top_level_and_its_stub_list_the_same_names():
    assert len(sp.__all__) == len(set(sp.__all__)) <= 70
    stub = _stub_names()
    assert set(stub) == set(sp.__all__)
    for name, module in stub.items():
        value = getattr(sp, name)
        if module == "":
            assert inspect.ismodule(value) and value.__name__ == f"stiffness_pin.{name}"
        else:  # the stub names the module the value comes from
            assert getattr(importlib.import_module(f"stiffness_pin.{module}"), name) is value
    assert set(sp.__all__) <= set(dir(sp))


def test_no_old_names_at_the_top_level():
    for old in ("prompt", "stewart", "to_paper_order", "from_paper_order", "cross_matrix",
                "two_link_loop", "fig5_study", "fig7_study", "stewart_loop", "UsageError",
                "Beam", "sample_theta"):
        assert not hasattr(sp, old), old
    # the families and the core modules are reached as modules
    assert sp.flexible.Beam and sp.studies.prompt and sp.kinematics.jacobian is sp.jacobian


@pytest.mark.process
def test_importing_the_package_loads_neither_pinocchio_nor_scipy():
    code = ("import sys, stiffness_pin; "
            "print(sorted(m for m in ('pinocchio', 'scipy', 'numpy') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=60, check=True)
    assert out.stdout.strip() == "[]"


# -- issue 22 item 8: q0 well conditioned in every space the arm serves, found near the middle --

def _cond(robot, q, space):
    return np.linalg.cond(sp.task_jacobian(robot, q, space=space))


def test_q0_of_a_three_joint_finger_is_well_conditioned_in_translation():
    # finger_edu: 3 joints, default space se3 (6 rows: no finite stiffness there); the middle of
    # its limits is singular in translation, where its stiffness exists
    r = sp.load_robot("erd:finger_edu/finger_edu")
    middle = r.configuration_from_theta(0.5 * np.add(*r.angle_limits()))
    assert _cond(r, middle, "translation") > 1e12
    assert _cond(r, r.q0, "translation") <= 100
    assert "nearest well-conditioned" in r.q0_source and "(translation)" in r.q0_source


def test_q0_of_an_industrial_wrist_is_the_nearest_well_conditioned_pose_to_the_middle():
    # a KR10-like 6R arm by path (no catalog q0): A5 = 0 at the middle of the limits, the wrist
    # singular. q0 stays next to the middle (no random pose) and is the same on every load.
    path = project_robots_dir() / "industrial_6r.urdf"
    r = sp.load_robot(path)
    lo, hi = r.angle_limits()
    middle = 0.5 * (lo + hi)
    assert _cond(r, r.configuration_from_theta(middle), "se3") > 1e12
    theta = r.theta_from_configuration(r.q0)
    for space in ("se3", "translation", "planar_xz"):
        assert _cond(r, r.q0, space) <= 100
    assert np.linalg.norm(theta - middle) <= 0.2  # a few small steps, not a random draw
    assert np.count_nonzero(theta - middle) <= 2
    assert "coordinate descent" in r.q0_source
    np.testing.assert_array_equal(sp.load_robot(path).q0, r.q0)
    # nearest along the search's moves: every single-joint move from the middle at most as
    # large leaves the wrist worse conditioned than the limit
    step = np.linalg.norm(theta - middle)
    for j in range(r.nv):
        for sign in (1.0, -1.0):
            trial = middle.copy()
            trial[j] += sign * 0.5 * step
            assert _cond(r, r.configuration_from_theta(trial), "se3") > 100
