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
    # the reach: the sum of the UR5's link offsets (shoulder 0.0892, upper arm 0.425, forearm
    # 0.39225, wrists 0.10915, 0.09465, 0.0823 and the offsets 0.13585 - 0.1197 ...), about 1.3 m
    assert 1.0 < reach(ur5) < 1.5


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
