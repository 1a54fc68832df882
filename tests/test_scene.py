"""The 3-D stiffness scene (issue 24): the layers, the meshes, the GLB file and ``--scene``.

References are independent of :mod:`stiffness_pin.scene`: the compliance computed here from
``sp.cartesian_stiffness`` in the world_aligned and spatial frames, ``sp.eigenscrews``,
``sp.static_equilibrium``, and Pinocchio's own placements.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import stiffness_pin as sp
from stiffness_pin.errors import InvalidInputError
from stiffness_pin.scene.layers import map_cloud, reach, stiffness_scene


@pytest.fixture(scope="module")
def ur5():
    return sp.load_robot("ur5")


# -- layers -------------------------------------------------------------------------------------

def test_ellipsoid_against_the_world_aligned_compliance(ur5):
    q, k = ur5.q0, ur5.nominal_stiffness
    scene = stiffness_scene(ur5, q, k, ellipsoid_scale=0.05)
    e = scene.ellipsoid
    C = sp.cartesian_stiffness(ur5, q, k, frame="world_aligned").compliance[:3, :3]
    lam = np.linalg.eigvalsh(0.5 * (C + C.T))[::-1]  # descending compliance
    # eigenvalues of a well-conditioned 3×3 (cond ≈ 7): agreement to rounding, 1e-10 relative
    np.testing.assert_allclose(e.compliances, lam, rtol=1e-10)
    np.testing.assert_allclose(e.semi_axes, 0.05 * np.sqrt(lam), rtol=1e-10)
    # the axes are C's eigenvectors in world axes, orthonormal
    np.testing.assert_allclose(C @ e.axes, e.axes * lam, atol=1e-10 * lam[0])
    np.testing.assert_allclose(e.axes.T @ e.axes, np.eye(3), atol=1e-12)
    np.testing.assert_allclose(e.center, ur5.tip_position(q), atol=1e-15)
    # unloaded, 1/λ are the force-only principal stiffnesses of the body-frame result
    body = sp.cartesian_stiffness(ur5, q, k)
    np.testing.assert_allclose(np.sort(1 / lam), body.principal_stiffnesses, rtol=1e-9)
    np.testing.assert_allclose(scene.numbers["principal_stiffnesses"],
                               body.principal_stiffnesses, rtol=1e-12)


def test_default_ellipsoid_scale_is_fifteen_percent_of_the_reach(ur5):
    scene = stiffness_scene(ur5, ur5.q0, ur5.nominal_stiffness)
    e = scene.ellipsoid
    assert e.semi_axes.max() == pytest.approx(0.15 * reach(ur5), rel=1e-12)
    assert scene.numbers["ellipsoid_scale"] == e.scale
    # the reach: the distances between successive joint origins from the root to the tip frame,
    # here from Pinocchio's placements at q0 (a sum of 7 lengths: round-off only)
    pin.framesForwardKinematics(ur5.model, ur5.data, ur5.q0)
    origins = [ur5.data.oMi[j].translation for j in ur5.model.supports[ur5.model.frames[
        ur5.tip_id].parentJoint]] + [ur5.data.oMf[ur5.tip_id].translation]
    chain = sum(np.linalg.norm(b - a) for a, b in zip(origins[:-1], origins[1:], strict=True))
    assert reach(ur5) == pytest.approx(chain, rel=1e-12)


def test_eigenscrews_in_world_against_the_spatial_frame(ur5):
    q, k = ur5.q0, ur5.nominal_stiffness
    scene = stiffness_scene(ur5, q, k)
    body = sp.eigenscrews(sp.cartesian_stiffness(ur5, q, k).K)
    np.testing.assert_allclose([s.pitch for s in scene.eigenscrews], body.pitch, rtol=1e-9)
    # K in the spatial frame (world axes, the world origin) has the same screws as lines in the
    # world: a direction parallel and a point on the line; K_spatial is K_body carried by
    # Ad⁻ᵀ·Ad⁻¹, which keeps the eigenscrews up to rounding (1e-8 m on a 1 m arm)
    spatial = sp.eigenscrews(sp.cartesian_stiffness(ur5, q, k, frame="spatial").K)
    for s, d, r, h in zip(scene.eigenscrews, spatial.direction, spatial.point, spatial.pitch,
                          strict=True):
        assert s.kind == "rotational"
        assert h == pytest.approx(s.pitch, rel=1e-8)
        assert abs(abs(s.direction @ d) - 1) < 1e-9
        off = s.point - r
        assert np.linalg.norm(off - (off @ d) * d) < 1e-8


def test_deformed_tip_link_against_static_equilibrium(ur5):
    q, k = ur5.q0, ur5.nominal_stiffness
    F = np.array([0.0, 0.0, -5.0, 0.0, 0.0, 0.0])
    scene = stiffness_scene(ur5, q, k, F, magnification=10.0)
    eq = sp.static_equilibrium(ur5, q, k, F)
    tip = ur5.tip  # tool0, a URDF link
    drawn = scene.deformed_placements[tip][:3, 3] - scene.link_placements[tip][:3, 3]
    # the drawn deflection is 10 × d in the joint coordinates: its tip displacement is 10 × the
    # equilibrium's to first order; the second order is |10 d|·|10 Δx| ~ (10·5e-5 rad)·10 Δx,
    # below 1e-2 relative
    np.testing.assert_allclose(drawn, 10.0 * eq.tip_translation,
                               rtol=1e-2, atol=1e-2 * np.linalg.norm(eq.tip_translation))
    assert scene.magnification == 10.0
    np.testing.assert_allclose(scene.numbers["tip_translation"], eq.tip_translation, rtol=1e-12)
    np.testing.assert_allclose(scene.wrench.force, F[:3])
    # the unloaded placements are Pinocchio's
    data = ur5.model.createData()
    pin.framesForwardKinematics(ur5.model, data, q)
    fid = ur5.model.getFrameId(tip)
    np.testing.assert_allclose(scene.link_placements[tip], data.oMf[fid].homogeneous, atol=1e-14)


def test_default_magnification_draws_a_tenth_of_the_reach(ur5):
    F = [0.0, 0.0, -50.0, 0.0, 0.0, 0.0]
    scene = stiffness_scene(ur5, ur5.q0, ur5.nominal_stiffness, F)
    eq = sp.static_equilibrium(ur5, ur5.q0, ur5.nominal_stiffness, F)
    s = scene.magnification
    assert s * np.linalg.norm(eq.tip_translation) == pytest.approx(0.1 * reach(ur5), rel=1e-12)
    tip = ur5.tip
    drawn = scene.deformed_placements[tip][:3, 3] - scene.link_placements[tip][:3, 3]
    # drawn at a tenth of the reach the deflection is no longer small: within 25 % of linear
    assert np.linalg.norm(drawn) == pytest.approx(0.1 * reach(ur5), rel=0.25)
    unloaded = stiffness_scene(ur5, ur5.q0, ur5.nominal_stiffness)
    assert unloaded.deformed_placements is None and unloaded.wrench is None
    assert unloaded.magnification == 1.0


def test_flexible_links_and_gravity(ur5):
    links = {"forearm_link": np.diag([1e6, 1e6, 1e6, 1e4, 1e4, 1e4])}
    scene = stiffness_scene(ur5, ur5.q0, ur5.nominal_stiffness, [0, 0, -20, 0, 0, 0],
                            links=links, gravity=True, magnification=1.0)
    eq = sp.static_equilibrium(ur5, ur5.q0, ur5.nominal_stiffness, [0, 0, -20, 0, 0, 0],
                               links=links, gravity=True)
    tip = ur5.tip
    drawn = scene.deformed_placements[tip][:3, 3] - scene.link_placements[tip][:3, 3]
    # magnification 1: the drawn arm is the equilibrium itself (rounding of the FK, 1e-12 m)
    np.testing.assert_allclose(drawn, eq.tip_translation, atol=1e-12)
    assert scene.numbers["equation"].startswith("[G] (147)")
    vjm = sp.vjm_stiffness(ur5, ur5.q0, ur5.nominal_stiffness, [0, 0, -20, 0, 0, 0],
                           links=links, gravity=True)
    np.testing.assert_allclose(scene.numbers["principal_stiffnesses"],
                               vjm.principal_stiffnesses, rtol=1e-12)


def test_singular_pose_has_no_ellipsoid(ur5):
    q = np.zeros(ur5.nq)  # the UR5 stretched out with its wrist aligned: a singular pose
    scene = stiffness_scene(ur5, q, ur5.nominal_stiffness)
    assert scene.ellipsoid is None and scene.eigenscrews == ()
    assert "no compliance ellipsoid" in scene.numbers["note"]


def test_planar_ellipsoid_is_flat():
    robot = sp.load_robot("two-link")
    scene = stiffness_scene(robot, robot.q0, 100.0)
    e = scene.ellipsoid
    assert e.compliances[-1] == 0.0 and e.semi_axes[-1] == 0.0
    assert abs(e.axes[2, -1]) == pytest.approx(1.0)  # the rigid axis: the plane's normal z
    assert scene.eigenscrews == ()
    # in the plane: the eigenvalues of the planar compliance (x, y; world axes on a planar
    # space), from sp.cartesian_stiffness; a 2×2 of cond ≈ 60 here: rounding, 1e-10 relative
    C = np.linalg.inv(sp.cartesian_stiffness(robot, robot.q0, 100.0).K)
    lam, U = np.linalg.eigh(0.5 * (C + C.T))
    np.testing.assert_allclose(e.compliances[:2], lam[::-1], rtol=1e-10)
    np.testing.assert_allclose(np.abs(e.axes[:2, :2].T @ U[:, ::-1]), np.eye(2), atol=1e-9)
    assert e.semi_axes.max() == pytest.approx(0.15 * reach(robot), rel=1e-12)


@pytest.mark.parametrize("kwargs, name", [
    ({"wrench": [0, 0, np.nan, 0, 0, 0]}, "wrench"),
    ({"wrench": [0, 0, 1]}, "wrench"),
    ({"q": [0.0, 1.0]}, "q"),
    ({"q": [np.inf] * 6}, "q"),
    ({"k_theta": np.ones(4)}, "k_theta"),
    ({"magnification": -1.0}, "magnification"),
    ({"magnification": np.nan}, "magnification"),
    ({"ellipsoid_scale": 0.0}, "ellipsoid_scale"),
    ({"wrench_frame": "tool"}, "wrench_frame"),
    ({"gravity": "yes"}, "gravity"),
])
def test_bad_input_is_named(ur5, kwargs, name):
    args = {"q": ur5.q0, "k_theta": ur5.nominal_stiffness, **kwargs}
    q, k = args.pop("q"), args.pop("k_theta")
    with pytest.raises(InvalidInputError, match=name):
        stiffness_scene(ur5, q, k, **args)


def test_robot_must_be_a_robot():
    with pytest.raises(InvalidInputError, match="robot"):
        stiffness_scene("ur5", np.zeros(6), 1.0)


def test_map_cloud_checks_shapes():
    cloud = map_cloud(np.zeros((4, 3)), [1.0, 2.0, np.nan, 3.0])
    assert cloud.quantity == "k_min" and cloud.values.shape == (4,)
    with pytest.raises(InvalidInputError, match="points"):
        map_cloud(np.zeros((4, 2)), np.ones(4))
    with pytest.raises(InvalidInputError, match="values"):
        map_cloud(np.zeros((4, 3)), np.ones(3))


# -- meshes -------------------------------------------------------------------------------------

_TWO_LINK = """<?xml version="1.0"?>
<robot name="meshed">
  <link name="base"/>
  <link name="link1">
    <inertial><mass value="1.0"/><inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0"
      izz="1e-3"/></inertial>
    {visual1}
    {collision1}
  </link>
  <link name="link2">
    <inertial><mass value="1.0"/><inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0"
      izz="1e-3"/></inertial>
  </link>
  <link name="tip"/>
  <joint name="joint1" type="revolute">
    <parent link="base"/><child link="link1"/><origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="100" velocity="10"/>
  </joint>
  <joint name="joint2" type="revolute">
    <parent link="link1"/><child link="link2"/><origin xyz="0.3 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="100" velocity="10"/>
  </joint>
  <joint name="tip_joint" type="fixed">
    <parent link="link2"/><child link="tip"/><origin xyz="0.2 0 0" rpy="0 0 0"/>
  </joint>
</robot>
"""


def _meshed_robot(tmp_path, visual="", collision=""):
    path = tmp_path / "urdf" / "meshed.urdf"
    path.parent.mkdir(exist_ok=True)
    path.write_text(_TWO_LINK.format(visual1=visual, collision1=collision), encoding="utf-8")
    return sp.load_robot(path, tip="tip")


def test_ur5_visual_meshes_in_link_frames(ur5):
    from stiffness_pin.scene.meshes import robot_meshes

    m = robot_meshes(ur5)
    assert m.source == "visual" and m.note.startswith("meshes: visual")
    assert robot_meshes(ur5) is m  # cached
    scene = stiffness_scene(ur5, ur5.q0, ur5.nominal_stiffness)
    assert set(m.meshes) <= set(scene.link_placements)
    # the upper arm's mesh runs along the link's z axis from the shoulder to the elbow: the
    # UR5's upper arm is 0.425 m (URDF joint offset), the mesh overhangs by the joint housings
    z = m.meshes["upper_arm_link"][0].bounds[:, 2]
    assert z[0] < 0.0 and 0.425 < z[1] < 0.5


def test_missing_visual_mesh_falls_back_to_collision(tmp_path):
    from stiffness_pin.scene.meshes import robot_meshes

    robot = _meshed_robot(
        tmp_path,
        visual='<visual><geometry><mesh filename="meshes/missing.stl"/></geometry></visual>',
        collision='<collision><origin xyz="0.15 0 0" rpy="0 0 0"/><geometry>'
                  '<box size="0.3 0.04 0.04"/></geometry></collision>')
    m = robot_meshes(robot)
    assert m.source == "collision"
    assert "meshes/missing.stl not found" in m.note and "collision geometry drawn" in m.note
    assert "\n" not in m.note
    # the collision box with its origin applied, in link1's frame
    np.testing.assert_allclose(m.meshes["link1"][0].bounds,
                               [[0.0, -0.02, -0.02], [0.3, 0.02, 0.02]], atol=1e-12)


def test_relative_mesh_path_resolved_from_the_urdf_folder(tmp_path):
    import trimesh

    from stiffness_pin.scene.meshes import resolve_mesh_path, robot_meshes

    (tmp_path / "urdf" / "meshes").mkdir(parents=True)
    trimesh.creation.box(extents=[0.1, 0.2, 0.3]).export(tmp_path / "urdf" / "meshes" / "b.stl")
    robot = _meshed_robot(
        tmp_path,
        visual='<visual><origin xyz="0 0 1" rpy="0 0 0"/><geometry>'
               '<mesh filename="meshes/b.stl" scale="2 2 2"/></geometry></visual>')
    m = robot_meshes(robot)
    assert m.source == "visual"
    # scale 2, then the visual origin's 1 m along z
    np.testing.assert_allclose(m.meshes["link1"][0].bounds,
                               [[-0.1, -0.2, 0.7], [0.1, 0.2, 1.3]], atol=1e-6)
    erd = resolve_mesh_path(
        "package://example-robot-data/robots/ur_description/meshes/ur5/visual/base.dae", None)
    assert erd.is_file() and erd.name == "base.dae"


def test_no_geometry_gives_a_stick_figure():
    from stiffness_pin.scene.meshes import robot_meshes

    robot = sp.load_robot("two-link")
    m = robot_meshes(robot)
    assert m.source == "stick"
    assert m.note == ("no visual geometry in the URDF, no collision geometry in the URDF: "
                      "stick figure drawn")
    # link1 carries the rod from joint1 to joint2 (0.29 m along its x) and joint1's ball;
    # link2 the rod to the tip (0.23 m) and joint2's ball
    rod1 = max(m.meshes["link1"], key=lambda mesh: mesh.extents[0])
    assert rod1.bounds[1, 0] == pytest.approx(0.29, abs=1e-9)
    rod2 = max(m.meshes["link2"], key=lambda mesh: mesh.extents[0])
    assert rod2.bounds[1, 0] == pytest.approx(0.23, abs=1e-9)


def test_missing_collision_too_gives_a_stick_figure(tmp_path):
    from stiffness_pin.scene.meshes import robot_meshes

    robot = _meshed_robot(
        tmp_path,
        visual='<visual><geometry><mesh filename="package://nowhere/a.dae"/></geometry></visual>',
        collision='<collision><geometry><mesh filename="b.stl"/></geometry></collision>')
    m = robot_meshes(robot)
    assert m.source == "stick"
    assert m.note == ("visual meshes missing (package://nowhere/a.dae not found), collision "
                      "meshes missing (b.stl not found): stick figure drawn")
    assert {"link1", "link2"} <= set(m.meshes)


# -- the GLB file -------------------------------------------------------------------------------

def _read_glb(path):
    import trimesh

    return trimesh.load(path)


def _world(g, node):
    return g.graph.get(node)[0]


def test_glb_nodes_ellipsoid_screws_and_deformed(ur5, tmp_path):
    from stiffness_pin.scene.glb import write_scene
    from stiffness_pin.scene.meshes import robot_meshes

    q, k = ur5.q0, ur5.nominal_stiffness
    F = np.array([0.0, 0.0, -2.0, 0.0, 0.0, 0.0])
    scene = stiffness_scene(ur5, q, k, F, magnification=20.0)
    path = write_scene(scene, robot_meshes(ur5), tmp_path / "ur5.glb")
    g = _read_glb(path)
    top = {n for n in g.graph.nodes if "/" not in n} - {"world"}
    assert top == {"robot", "tip_frame", "stiffness_ellipsoid", "wrench", "deformed",
                   *(f"eigenscrew_{i}" for i in range(6))}
    links = {n.split("/")[1] for n in g.graph.nodes if n.startswith("robot/")}
    assert links == set(scene.link_placements)
    # the ellipsoid: extents in its own axes are 2·semi_axes (float32 vertices in the GLB:
    # 1e-7 relative, 1e-6 allowed)
    e = scene.ellipsoid
    np.testing.assert_allclose(_extents(g, e.axes), 2 * e.semi_axes, rtol=1e-6)
    # under load the body-frame tangent (what the scene draws, as analyze prints it) and the
    # world-aligned one differ by the frames' own K_g terms, 2 N on a 1e5 N/m arm: 1e-4
    C = sp.cartesian_stiffness(ur5, q, k, F, frame="world_aligned").compliance[:3, :3]
    np.testing.assert_allclose(np.sort(e.compliances), np.linalg.eigvalsh(0.5 * (C + C.T)),
                               rtol=1e-4)
    # the eigenscrews' pitches (the scene's extras) against sp.eigenscrews of the body K
    body = sp.cartesian_stiffness(ur5, q, k, F)
    pitches = [s["pitch"] for s in g.metadata["eigenscrews"]]
    np.testing.assert_allclose(pitches, sp.eigenscrews(body.K).pitch, rtol=1e-9)
    # the deformed tip link moved by 20 × the equilibrium's tip translation (2 N: 2e-5 m; the
    # second order of the drawn motion, 20·|d| ~ 4e-4 rad times it, is below 1e-2 relative)
    eq = sp.static_equilibrium(ur5, q, k, F)
    moved = _world(g, f"deformed/{ur5.tip}")[:3, 3] - _world(g, f"robot/{ur5.tip}")[:3, 3]
    np.testing.assert_allclose(moved, 20.0 * eq.tip_translation,
                               rtol=1e-2, atol=1e-2 * np.linalg.norm(eq.tip_translation))
    np.testing.assert_allclose(_world(g, "tip_frame"), ur5.tip_placement(q).homogeneous,
                               atol=1e-12)


def _extents(g, axes):
    """The extents of the GLB's ellipsoid node along the columns of ``axes`` (world)."""
    T, name = g.graph.get("stiffness_ellipsoid")
    v = g.geometry[name].vertices @ T[:3, :3].T + T[:3, 3]
    proj = v @ axes
    return proj.max(0) - proj.min(0)


def test_glb_ellipsoid_extents_against_principal_stiffnesses(ur5, tmp_path):
    from stiffness_pin.scene.glb import write_scene
    from stiffness_pin.scene.meshes import robot_meshes

    q, k = ur5.q0, ur5.nominal_stiffness
    scene = stiffness_scene(ur5, q, k, ellipsoid_scale=0.04)
    g = _read_glb(write_scene(scene, robot_meshes(ur5), tmp_path / "ur5.glb"))
    # independent: the world-aligned compliance's translational block, its eigenvectors U;
    # unloaded its eigenvalues are 1/principal_stiffnesses of the body-frame result
    C = sp.cartesian_stiffness(ur5, q, k, frame="world_aligned").compliance[:3, :3]
    lam, U = np.linalg.eigh(0.5 * (C + C.T))
    k_principal = sp.cartesian_stiffness(ur5, q, k).principal_stiffnesses
    np.testing.assert_allclose(np.sort(1 / lam), k_principal, rtol=1e-9)
    # extents along U: 2 · 0.04 · √λ (float32 vertices in the GLB: 1e-7 relative, 1e-6 allowed)
    np.testing.assert_allclose(_extents(g, U), 2 * 0.04 * np.sqrt(lam), rtol=1e-6)
    assert g.metadata["ellipsoid"]["scale"] == 0.04


def test_glb_without_load_has_no_wrench_nor_deformed(tmp_path):
    from stiffness_pin.scene.glb import write_scene
    from stiffness_pin.scene.meshes import robot_meshes

    robot = sp.load_robot("two-link")
    scene = stiffness_scene(robot, robot.q0, 100.0)
    g = _read_glb(write_scene(scene, robot_meshes(robot), tmp_path / "two.glb"))
    top = {n for n in g.graph.nodes if "/" not in n} - {"world"}
    assert top == {"robot", "tip_frame", "stiffness_ellipsoid"}
    assert g.metadata["mesh_source"] == "stick"


def test_glb_write_is_atomic(ur5, tmp_path, monkeypatch):
    from stiffness_pin.scene import glb
    from stiffness_pin.scene.meshes import robot_meshes

    scene = stiffness_scene(ur5, ur5.q0, ur5.nominal_stiffness)
    target = tmp_path / "keep.glb"
    target.write_bytes(b"old")

    def fail(*args, **kwargs):
        raise OSError("disk full")

    monkeypatch.setattr(glb.os, "replace", fail)
    with pytest.raises(OSError, match="disk full"):
        glb.write_scene(scene, robot_meshes(ur5), target)
    assert target.read_bytes() == b"old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep.glb"]  # no temporary left


# -- the command line ---------------------------------------------------------------------------

def _cli(capsys, *args):
    from stiffness_pin.cli.app import main

    code = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return code, out, err


def test_analyze_scene_writes_the_file_and_says_so(tmp_path, capsys):
    path = tmp_path / "out.glb"
    code, out, err = _cli(capsys, "analyze", "ur5", "--wrench", "0,0,-50,0,0,0", "--scene", path)
    assert code == 0, err
    assert out.splitlines()[-1] == f"wrote {path}" and err == ""
    g = _read_glb(path)
    assert {"robot", "stiffness_ellipsoid", "wrench", "deformed", "eigenscrew_5"} <= set(
        g.graph.nodes)
    # the ellipsoid's compliances against analyze's own report (reports.analyze, body frame)
    code, out, _ = _cli(capsys, "analyze", "ur5", "--wrench", "0,0,-50,0,0,0", "--format",
                        "json")
    import json

    principal = json.loads(out)["results"]["cct"]["principal_stiffnesses"]
    compliances = g.metadata["ellipsoid"]["compliances"]
    # under load C_tt is not symmetric (CCT, ‖skew K‖/‖K‖ = 4e-5 here): the ellipsoid is drawn
    # from sym(C_tt), the principal stiffnesses are those of sym(C_tt⁻¹); the two differ at the
    # second order of the skew part, 4e-8 measured: 1e-6 allowed
    np.testing.assert_allclose(np.sort(1 / np.array(compliances)), principal, rtol=1e-6)


def test_a_failing_scene_writes_no_file(tmp_path, capsys):
    scene, table = tmp_path / "fail.glb", tmp_path / "fail.txt"
    # 1 MN down buckles the UR5 in the equilibrium of the deformed arm (analyze itself, linear,
    # succeeds): the run fails with one line and neither file is written
    code, out, err = _cli(capsys, "analyze", "ur5", "--wrench", "0,0,-1e6,0,0,0", "--scene",
                          scene, "-o", table)
    assert code == 1
    assert err.count("\n") == 1 and err.startswith("stiffness-pin: error: --scene:")
    assert sorted(tmp_path.iterdir()) == []


@pytest.mark.parametrize("args, words", [
    (("--scene", "x.png"), "expected a .glb file name"),
    (("--scene", "x.glb", "--space", "translation"), "default space 'se3'"),
    (("--scene", "x.glb", "--mapping", "ect", "--c", "0,0,0,0,0,0"), "use --mapping cct"),
])
def test_scene_usage_errors(tmp_path, capsys, monkeypatch, args, words):
    monkeypatch.chdir(tmp_path)
    code, _, err = _cli(capsys, "analyze", "ur5", *args)
    assert code == 2 and words in err and err.count("\n") == 1
    assert list(tmp_path.iterdir()) == []


def test_sag_scene_draws_the_equilibrium(tmp_path, capsys):
    import json

    path = tmp_path / "sag.glb"
    code, out, err = _cli(capsys, "sag", "ur5", "--wrench", "0,0,-100,0,0,0", "--format", "json",
                          "--scene", path)
    assert code == 0, err
    report = json.loads(out)  # JSON: stdout is the one object (no 'wrote' line)
    g = _read_glb(path)
    s = g.metadata["magnification"]
    tip = report["tip"]
    moved = _world(g, f"deformed/{tip}")[:3, 3] - _world(g, f"robot/{tip}")[:3, 3]
    # drawn at s × the deflection (10 % of the reach): first order in s·d, within 25 %
    np.testing.assert_allclose(moved, s * np.array(report["tip_translation"]), rtol=0.25,
                               atol=0.25 * s * np.linalg.norm(report["tip_translation"]))
    code, out, _ = _cli(capsys, "sag", "ur5", "--wrench", "0,0,-100,0,0,0", "--scene", path)
    assert out.splitlines()[-1] == f"wrote {path}"


def test_map_scene_has_the_cloud(tmp_path, capsys):
    import json

    path = tmp_path / "map.glb"
    code, out, err = _cli(capsys, "map", "ur5", "-n", "40", "--quiet", "--format", "json",
                          "--scene", path, "-o", tmp_path / "map.csv")
    assert code == 0, err
    report = json.loads(out)
    assert report["scene"] == str(path)
    g = _read_glb(path)
    cloud = g.geometry[g.graph.get("map_cloud")[1]]
    assert len(cloud.vertices) == 40
    # the points are the samples' tips: Pinocchio's forward kinematics of the map's own
    # configurations (its CSV's joint columns, 17 digits), float32 in the GLB: 1e-6 m on a 1 m arm
    robot = sp.load_robot("ur5")
    header, *rows = (tmp_path / "map.csv").read_text().splitlines()
    names = header.split(",")
    table = np.array([[float(x) for x in r.split(",")] for r in rows])
    tips = []
    for theta in table[:, [names.index(j) for j in robot.joint_names]]:
        pin.framesForwardKinematics(robot.model, robot.data,
                                    robot.configuration_from_theta(theta))
        tips.append(robot.data.oMf[robot.tip_id].translation.copy())
    np.testing.assert_allclose(cloud.vertices, tips, atol=1e-6)
    k = report["summary"]["k_min"]
    assert g.metadata["map"]["range"] == pytest.approx([k["min"], k["max"]], rel=1e-12)


def test_stick_figure_note(tmp_path, capsys):
    path = tmp_path / "two.glb"
    code, out, err = _cli(capsys, "analyze", "two-link", "--scene", path)
    assert code == 0
    assert err == ("stiffness-pin: note: --scene: no visual geometry in the URDF, no collision "
                   "geometry in the URDF: stick figure drawn\n")


def _gltf_json(path) -> dict:
    """The GLB's JSON chunk parsed strictly (RFC 8259: no NaN nor Infinity, as JSON.parse in a
    browser's glTF loader reads it)."""
    import json
    import struct

    data = path.read_bytes()
    length, kind = struct.unpack("<I4s", data[12:20])
    assert kind == b"JSON"

    def refuse(constant):
        raise ValueError(f"{constant} is not JSON")

    return json.loads(data[20:20 + length], parse_constant=refuse)


def test_glb_of_a_singular_pose_is_strict_json(ur5, tmp_path):
    from stiffness_pin.scene.glb import write_scene
    from stiffness_pin.scene.meshes import robot_meshes

    q = np.zeros(ur5.nq)  # singular: the masked principal stiffnesses are NaN
    scene = stiffness_scene(ur5, q, ur5.nominal_stiffness, [0, 0, -5.0, 0, 0, 0])
    assert scene.numbers["principal_stiffnesses"] is None  # none at this pose, not NaN
    doc = _gltf_json(write_scene(scene, robot_meshes(ur5), tmp_path / "singular.glb"))
    extras = doc["scenes"][0]["extras"] if "extras" in doc["scenes"][0] else doc["extras"]
    assert extras["ellipsoid"] is None and extras["numbers"]["principal_stiffnesses"] is None
    # a cloud whose samples have no value (NaN k_min) keeps its JSON strict too
    cloud = map_cloud(np.zeros((2, 3)), [np.nan, np.nan])
    _gltf_json(write_scene(scene, robot_meshes(ur5), tmp_path / "cloud.glb", cloud))
