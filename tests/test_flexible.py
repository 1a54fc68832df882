"""The virtual-joint family ([G] Table III rows 2, 4–6): beam links, the augmented model, (145),
(142), (147), passive joints, the static equilibrium and its tangent, (128) on the Stewart–Gough
platform. Every reference is computed independently: closed-form beam theory, finite
differences of Pinocchio quantities or of the package's own solutions, the rigid CCT."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from support import rel, robot, serial_urdf, well_conditioned_configuration

import stiffness_pin as sp
from stiffness_pin import flexible as fx
from stiffness_pin.equilibrium import VIRTUAL_AXES, chain_links, flexible_arm, tip_displacement
from stiffness_pin.errors import (
    ConvergenceError,
    InvalidInputError,
    SingularConfigurationError,
    UnstableEquilibriumError,
)
from stiffness_pin.flexible import (
    Beam,
    hollow_circular_section,
    rectangular_section,
    solid_circular_section,
)
from stiffness_pin.flexible.vjm import vjm_at
from stiffness_pin.robot import build_robot

UR5_LINKS = ("shoulder_link", "upper_arm_link", "forearm_link", "wrist_1_link", "wrist_2_link",
             "wrist_3_link")
PANDA_LINKS = ("panda_link0", "panda_link2", "panda_link3", "panda_link4", "panda_link6",
               "panda_link7")
TUBE = hollow_circular_section(0.06, 0.05)
F_TEST = np.array([10.0, -5.0, -20.0, 0.5, 1.0, -0.3])

#: a straight arm along x: joints at x = 0, 0.4, 0.7 (z, y, z axes), tip at x = 0.95
STRAIGHT_URDF = serial_urdf("straight", [("l1", 1, 0.2, "j1", 0.0, "0 0 1"),
                                         ("l2", 1, 0.15, "j2", 0.4, "0 1 0"),
                                         ("l3", 1, 0.1, "j3", 0.3, "0 0 1")], "tip", 0.25)
SEGMENTS = ((0.0, 0.4), (0.4, 0.7), (0.7, 0.95))


def straight_arm() -> sp.Robot:
    return build_robot(STRAIGHT_URDF, name="straight", source="STRAIGHT_URDF")


def cantilever_compliance(segments, beams, L: float) -> np.ndarray:
    """Maxwell–Mohr integrals of a straight cantilever of piecewise sections clamped at x = 0,
    loaded at its tip x = L (beam axes = world axes, [v; ω], wrench at the tip):
    δ_y/f_y = Σ ∫ (L−x)²/(E i_y), θ_z/f_y = Σ ∫ (L−x)/(E i_y), θ_z/m_z = Σ ∫ 1/(E i_y), the same
    in z with i_z and the opposite coupling sign, axial ∫ 1/EA, torsion ∫ 1/GJ."""
    C = np.zeros((6, 6))
    for (a, b), beam in zip(segments, beams, strict=True):
        s, E, G = beam.section, beam.E, beam.G
        sq = ((L - a) ** 2 - (L - b) ** 2) / 2
        cube = ((L - a) ** 3 - (L - b) ** 3) / 3
        C[0, 0] += (b - a) / (E * s.area)
        C[3, 3] += (b - a) / (G * s.torsion_constant)
        C[1, 1] += cube / (E * s.i_y)
        C[5, 5] += (b - a) / (E * s.i_y)
        C[1, 5] += sq / (E * s.i_y)
        C[2, 2] += cube / (E * s.i_z)
        C[4, 4] += (b - a) / (E * s.i_z)
        C[2, 4] -= sq / (E * s.i_z)
    C[5, 1], C[4, 2] = C[1, 5], C[2, 4]
    return C


def straight_beams():
    return (Beam(hollow_circular_section(0.05, 0.04), "aluminium"),
            Beam(rectangular_section(0.04, 0.02), E=200e9, G=79.3e9, height_axis=[0, 1, 0]),
            Beam(solid_circular_section(0.02), "titanium"))


@pytest.mark.parametrize("k_joint", [1e20, 3e4])
def test_straight_beam_chain_equals_the_closed_form_cantilever(k_joint):
    # the tip compliance of the virtual-joint model (145) of a straight arm at zero
    # configuration is the Euler–Bernoulli cantilever by superposition of segments, plus the
    # joints' J K_θ⁻¹ Jᵀ; 1e-9 relative (the model is exact, the rest is rounding)
    r = straight_arm()
    beams = straight_beams()
    q = r.neutral()
    res = sp.vjm_stiffness(r, q, k_joint, links=dict(zip(("l1", "l2", "l3"), beams,
                                                            strict=True)))
    J = sp.jacobian(r, q)
    expected = cantilever_compliance(SEGMENTS, beams, 0.95) + J @ J.T / k_joint
    assert res.equation == "(145)"
    assert rel(res.compliance, expected) < 1e-9
    assert rel(np.linalg.inv(res.K), expected) < 1e-9


def test_rectangular_orientation_follows_height_axis():
    # a rectangle's height along y stiffens δy (i_y = w h³/12); turning its height to z
    # swaps the two bending compliances of that segment
    r = straight_arm()
    q = r.neutral()
    rect = rectangular_section(0.04, 0.02)
    along_y = sp.vjm_stiffness(r, q, 1e20, links={"l3": Beam(rect, "steel",
                                                                    height_axis=[0, 1, 0])})
    along_z = sp.vjm_stiffness(r, q, 1e20, links={"l3": Beam(rect, "steel",
                                                                    height_axis=[0, 0, 1])})
    Cy, Cz = along_y.compliance, along_z.compliance
    assert Cy[1, 1] == pytest.approx(Cz[2, 2], rel=1e-9)
    assert Cy[2, 2] == pytest.approx(Cz[1, 1], rel=1e-9)
    assert Cy[1, 1] < Cy[2, 2]


def test_sections_torsion_constants():
    D, d = 0.06, 0.05
    assert solid_circular_section(D).torsion_constant == pytest.approx(np.pi * D**4 / 32,
                                                                          rel=1e-15)
    assert hollow_circular_section(D, d).torsion_constant == pytest.approx(
        np.pi * (D**4 - d**4) / 32, rel=1e-15)
    # square: Saint-Venant's exact 0.1406 a⁴; the approximation is within 0.5 %
    assert rectangular_section(0.02, 0.02).torsion_constant == pytest.approx(
        0.1406 * 0.02**4, rel=5e-3)
    # thin strip: J → a b³ / 3 (1 − 0.63 b/a)
    assert rectangular_section(0.1, 0.002).torsion_constant == pytest.approx(
        0.1 * 0.002**3 / 3 * (1 - 0.63 * 0.02), rel=1e-6)


@pytest.mark.parametrize("name,links", [("ur5", UR5_LINKS), ("panda", PANDA_LINKS)])
@pytest.mark.parametrize("case", ["unloaded", "loaded", "gravity", "loaded+gravity"])
def test_rigid_links_reproduce_the_cct(name, links, case):
    # 6×6 of 1e16 in every link: (145)/(142)/(147) equal cartesian_stiffness (CT without load,
    # CCT with it, with the weights) to 1e-8; the remaining gap (~1e-9) is the physical
    # compliance 1e-16 of the springs, not rounding
    r = robot(name)
    q = well_conditioned_configuration(r, np.random.default_rng(3))
    wrench = None if case in ("unloaded", "gravity") else F_TEST
    gravity = "gravity" in case
    rigid = {lk: 1e16 * np.eye(6) for lk in links}
    res = sp.vjm_stiffness(r, q, r.nominal_stiffness, wrench, links=rigid, gravity=gravity)
    mapping = "ct" if case == "unloaded" else "cct"
    ref = sp.cartesian_stiffness(r, q, r.nominal_stiffness, wrench, mapping=mapping,
                                 gravity=gravity)
    assert res.equation == {"unloaded": "(145)", "loaded": "(142)"}.get(case, "(147)")
    assert rel(res.K, ref.K) < 1e-8
    assert rel(res.compliance, ref.compliance) < 1e-8


@pytest.mark.parametrize("name,frame,space", [("kinova", "spatial", "se3"),
                                               ("kinova", "body", "translation"),
                                               ("so101", "world_aligned", "translation")])
def test_rigid_links_reproduce_the_cct_in_other_frames_and_spaces(name, frame, space):
    # continuous joints (kinova: nq = 9, nv = 6), a 5-dof arm, the spatial frame and T(3):
    # every link of the chain with a segment made nearly rigid, loaded and weighted
    r = robot(name)
    q = well_conditioned_configuration(r, np.random.default_rng(7), space)
    arm_links = {}
    for link, joint in chain_links(r).items():
        if joint not in arm_links.values():
            arm_links[link] = joint
    rigid = {lk: 1e16 * np.eye(6) for lk in arm_links}
    F = F_TEST if space == "se3" else F_TEST[:3]
    res = sp.vjm_stiffness(r, q, r.nominal_stiffness, F, links=rigid, gravity=True,
                           frame=frame, space=space)
    ref = sp.cartesian_stiffness(r, q, r.nominal_stiffness, F, gravity=True, frame=frame,
                                 space=space)
    assert len(res.links) == len(arm_links) and rel(res.K, ref.K) < 1e-8


def _fd_load_term(aug, qa, F, frame, gravity, h=1e-6):
    """Central differences of ``Jᵀ F − g`` along ``pin.integrate`` on the augmented model."""
    out = np.empty((aug.nv, aug.nv))
    for k in range(aug.nv):
        e = np.zeros(aug.nv)
        e[k] = h
        vals = []
        for s in (1, -1):
            qk = pin.integrate(aug.model, qa, s * e)
            val = sp.jacobian(aug, qk, frame=frame).T @ F
            if gravity:
                val = val - pin.computeGeneralizedGravity(aug.model, aug.model.createData(), qk)
            vals.append(val)
        out[:, k] = (vals[0] - vals[1]) / (2 * h)
    return out


@pytest.mark.parametrize("frame", ["body", "world_aligned"])
@pytest.mark.parametrize("gravity", [False, True])
def test_load_blocks_are_finite_differences_of_jt_f(frame, gravity):
    # H of (142)/(147) on the augmented model (actuated, virtual and passive coordinates) from
    # Pinocchio's kinematic Hessians (and −∂g/∂ξ) against central differences of Jᵀ F (− g),
    # at a configuration with deflected springs; truncation O(h²) ~ 1e-12, rounding ~ε/h ~ 1e-10
    r = robot("ur5")
    q = well_conditioned_configuration(r, np.random.default_rng(5))
    beam = Beam(TUBE, "aluminium")
    links = {lk: beam for lk in UR5_LINKS[:3]}
    arm = flexible_arm(r, links, ("wrist_2_joint",))
    rng = np.random.default_rng(6)
    qa = arm.augmented_configuration(
        q, {lk: 1e-3 * rng.standard_normal(6) for lk in UR5_LINKS[:3]})
    F = 20 * rng.standard_normal(6)
    # (142)/(147) need a balanced passive joint: F corrected along J_q so that J_qᵀ F = g_q
    Jq = sp.jacobian(arm.augmented, qa, frame=frame)[:, arm.passive_v[0]]
    g_q = (pin.computeGeneralizedGravity(arm.augmented.model, arm.augmented.model.createData(),
                                         qa)[arm.passive_v[0]] if gravity else 0.0)
    F = F - Jq * (Jq @ F - g_q) / (Jq @ Jq)
    res = vjm_at(arm, qa, np.diag(r.nominal_stiffness), F, gravity=gravity,
                                 frame=frame, space="se3", max_condition=1e8)
    fd = _fd_load_term(arm.augmented, qa, F, frame, gravity)
    H = res.k_g - res.k_gravity if gravity else res.k_g
    assert np.abs(H - fd).max() < 1e-7 * np.abs(fd).max()
    assert set(res.coordinates) >= {f"{UR5_LINKS[0]}_{a}" for a in VIRTUAL_AXES}


def test_augmented_model_is_the_robot_at_zero_deflection():
    # zero spring coordinates: the same tip placement, the same Jacobian columns of the
    # robot's joints, the same gravity torques; the spring columns at the distal joint origin
    r = robot("panda")
    q = r.random_configuration(2)
    arm = flexible_arm(r, {lk: Beam(TUBE, "aluminium") for lk in PANDA_LINKS})
    aug, qa = arm.augmented, arm.augmented_configuration(q)
    assert np.allclose(aug.tip_placement(qa).homogeneous, r.tip_placement(q).homogeneous,
                       atol=1e-14)
    assert np.abs(sp.jacobian(aug, qa)[:, arm.original_v] - sp.jacobian(r, q)).max() < 1e-14
    g = pin.computeGeneralizedGravity(r.model, r.data, q)
    ga = pin.computeGeneralizedGravity(aug.model, aug.data, qa)
    assert np.abs(ga[arm.original_v] - g).max() < 1e-12
    link = arm.links[1]
    assert (link.name, link.distal) == ("panda_link2", "panda_joint3")
    assert link.length == pytest.approx(0.316, abs=1e-12)


def test_passive_joints_leave_their_twists_free():
    # unloaded (145): K_C J_q = 0 for the passive joints' columns, the zero-stiffness
    # directions span J_q, and there is no finite compliance
    r = robot("ur5")
    q = well_conditioned_configuration(r, np.random.default_rng(8))
    passive = ("elbow_joint", "wrist_2_joint")
    res = sp.vjm_stiffness(r, q, r.nominal_stiffness, passive=passive,
                           links={lk: Beam(TUBE, "aluminium") for lk in UR5_LINKS})
    Jq = sp.jacobian(r, q)[:, [2, 4]]
    assert np.abs(res.K @ Jq).max() < 1e-10 * np.abs(res.K).max() * np.abs(Jq).max()
    Z = res.zero_stiffness_directions
    assert Z.shape == (6, 2)
    assert np.abs(Z @ Z.T @ Jq - Jq).max() < 1e-10
    with pytest.raises(InvalidInputError, match="leave the tip free along 2 direction"):
        _ = res.compliance
    # the stiffness in the other directions is the elastic model's restricted to them
    P = np.eye(6) - Z @ Z.T
    assert np.linalg.matrix_rank(P @ res.symmetric @ P, tol=1e-8 * np.abs(res.K).max()) == 4


def test_gravity_follows_the_robot_model():
    # robot.model.gravity is settable: the augmented model (cached) follows it; no gravity
    # makes (147) the (145) of the same arm
    r = sp.load_robot("ur5")  # a private copy: its gravity is changed below
    links = {lk: Beam(TUBE, "aluminium") for lk in UR5_LINKS}
    weighted = sp.vjm_stiffness(r, r.q0, r.nominal_stiffness, links=links, gravity=True)
    r.model.gravity = pin.Motion.Zero()
    weightless = sp.vjm_stiffness(r, r.q0, r.nominal_stiffness, links=links, gravity=True)
    plain = sp.vjm_stiffness(r, r.q0, r.nominal_stiffness, links=links)
    assert rel(weightless.K, plain.K) < 1e-14
    assert rel(weighted.K, plain.K) > 1e-4


def test_passive_joint_held_by_gravity_is_stiffened_by_it():
    # a passive shoulder_lift under the arm's own weight: (147) gives it a finite stiffness
    # exactly when ∂g/∂ξ makes the bordered matrix regular; its K_C J_q is no longer zero. The
    # pose: the shoulder_lift angle where the weights leave no torque on it (bisection; the arm
    # hangs below the axis there, g' > 0), since (147) linearises at an equilibrium
    r = robot("ur5")

    def pose(t):
        return r.configuration_from_theta([0, t, 1.0, -1.2, -1.57, 0])

    lo, hi = 1.0, 1.5  # g(1.0) < 0 < g(1.5)
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if pin.computeGeneralizedGravity(r.model, r.data,
                                                            pose(mid))[1] < 0 else (lo, mid)
    q = pose(0.5 * (lo + hi))
    unloaded = sp.vjm_stiffness(r, q, r.nominal_stiffness, passive=["shoulder_lift_joint"])
    assert unloaded.zero_stiffness_directions.shape[1] == 1
    weighted = sp.vjm_stiffness(r, q, r.nominal_stiffness, passive=["shoulder_lift_joint"],
                                gravity=True)
    assert weighted.equation == "(147)"
    assert weighted.zero_stiffness_directions.shape[1] == 0


def test_equilibrium_tangent_is_the_derivative_of_re_solved_equilibria():
    # UR5 with aluminium tube links, its own weight and a 200 N dead load at the tip point
    # (world_aligned); the tangent (147) at the deformed equilibrium against central
    # differences of re-solved equilibria (±1 N, ±0.1 N·m per component; the tip displacement
    # from the equilibrium pose in the same frame); the difference is O(ε²) of the third
    # derivative: measured 2.1e-9 at ±4 N, 1.3e-10 at ±1 N (ε²), 3e-11 at ±0.25 N
    r = robot("ur5")
    q = r.q0
    links = {lk: Beam(TUBE, "aluminium") for lk in UR5_LINKS}
    F = np.array([0.0, 0.0, -200.0, 0.0, 0.0, 0.0])
    eq = sp.static_equilibrium(r, q, r.nominal_stiffness, F, links=links, gravity=True,
                               frame="world_aligned", space="se3")
    assert (eq.load, eq.wrench_frame, eq.equation) == ("dead", "world_aligned", "(147)")
    C = eq.compliance
    eps = 1.0
    fd = np.empty((6, 6))
    for k in range(6):
        d = np.zeros(6)
        d[k] = eps if k < 3 else eps / 10
        xs = [tip_displacement(
            eq.arm.augmented, eq.q_augmented,
            sp.static_equilibrium(r, q, r.nominal_stiffness, F + s * d, links=links,
                                  gravity=True, frame="world_aligned").q_augmented,
            frame="world_aligned") for s in (1, -1)]
        fd[:, k] = (xs[0] - xs[1]) / (2 * d[k])
    assert rel(C, fd) < 1e-8
    # the equilibrium itself: K d + g = Jᵀ F on the augmented model
    arm = eq.arm
    Kd = arm.stiffness(np.diag(r.nominal_stiffness)) @ np.concatenate(
        [pin.difference(arm.augmented.model, arm.augmented_configuration(q), eq.q_augmented)])
    g = pin.computeGeneralizedGravity(arm.augmented.model, arm.augmented.data, eq.q_augmented)
    JtF = sp.jacobian(arm.augmented, eq.q_augmented, frame="world_aligned").T @ F
    assert np.abs(Kd + g - JtF).max() < 1e-9 * np.abs(JtF).max()
    assert eq.tip_translation[2] < 0 and np.linalg.norm(eq.tip_translation) > 1e-4
    assert eq.joint_torques.shape == (6,)
    assert set(eq.link_deflections) == set(UR5_LINKS)


def test_equilibrium_linear_limit_is_the_vjm_deflection():
    # a small load: the equilibrium displacement is C F of the unloaded (145) to O(|F|²)
    r = robot("ur5")
    links = {lk: Beam(TUBE, "aluminium") for lk in UR5_LINKS}
    F = np.array([0.0, 0.0, -0.01, 0.0, 0.0, 0.0])
    eq = sp.static_equilibrium(r, r.q0, r.nominal_stiffness, F, links=links,
                               frame="world_aligned", space="se3")
    C = sp.vjm_stiffness(r, r.q0, r.nominal_stiffness, links=links,
                         frame="world_aligned").compliance
    assert rel(eq.tip_displacement, C @ F) < 1e-6


def test_equilibrium_errors():
    r = robot("two-link")
    up = r.configuration_from_theta([np.pi / 2, 0.0])
    with pytest.raises(UnstableEquilibriumError, match="unstable") as info:
        sp.static_equilibrium(r, up, [10.0, 20.0], [0.0, -200.0], space="planar")
    assert info.value.smallest_eigenvalue < 0
    with pytest.raises(ConvergenceError, match="did not converge in 1 Newton steps") as info:
        sp.static_equilibrium(r, r.q0, [10.0, 20.0], [0.0, -200.0], space="planar",
                              max_iter=1)
    assert info.value.iterations == 1 and info.value.residual > 0
    # a passive joint with no load holding it: no stable equilibrium
    with pytest.raises(UnstableEquilibriumError, match="passive joints joint1"):
        sp.static_equilibrium(r, r.q0, [10.0, 20.0], [0.0, 0.0], space="planar",
                              passive=["joint1"])
    # one validation of booleans and load frames everywhere
    with pytest.raises(InvalidInputError, match="gravity must be True or False"):
        sp.static_equilibrium(r, r.q0, [10.0, 20.0], [0.0, -1.0], gravity="no")
    with pytest.raises(InvalidInputError, match="wrench_frame must be 'world_aligned'"):
        sp.static_equilibrium(r, r.q0, [10.0, 20.0], [0.0, -1.0], wrench_frame="body")


def test_dead_and_follower_loads():
    # UR5 at q0 under 200 N along −z: a dead load (world_aligned, the default) pushes the tip
    # down; the same components held in the tip frame (a follower load, body) push it along the
    # tip's −z axis, which at q0 points up in the world: the tip rises (the 1.763 mm)
    r = robot("ur5")
    F = [0.0, 0.0, -200.0, 0.0, 0.0, 0.0]
    dead = sp.static_equilibrium(r, r.q0, r.nominal_stiffness, F)
    follower = sp.static_equilibrium(r, r.q0, r.nominal_stiffness, F, wrench_frame="body")
    assert (dead.load, follower.load) == ("dead", "follower")
    assert dead.tip_translation[2] < -1.7e-3 and follower.tip_translation[2] > 1.7e-3
    # the follower load is the dead load whose world direction is the tip's −z at q0
    R0 = r.tip_placement(r.q0).rotation
    f_world = R0 @ np.array(F[:3])
    first = sp.static_equilibrium(r, r.q0, r.nominal_stiffness, np.r_[f_world, 0, 0, 0])
    assert np.abs(first.tip_translation - follower.tip_translation).max() < 0.05 * np.abs(
        follower.tip_translation).max()
    # equilibria: K_θ Δq = J(q)ᵀ F with J in the load's frame, F held there (independent check)
    for eq, frame in ((dead, "world_aligned"), (follower, "body")):
        dq = pin.difference(r.model, r.q0, eq.q)
        JtF = sp.jacobian(r, eq.q, frame=frame).T @ np.array(F)
        assert np.abs(r.nominal_stiffness * dq - JtF).max() < 1e-9 * np.abs(JtF).max()
    # a fixed wrench in space: its moment about the tip changes as the tip moves
    fixed = sp.static_equilibrium(r, r.q0, r.nominal_stiffness, F, wrench_frame="spatial")
    assert fixed.load == "fixed in space"
    dq = pin.difference(r.model, r.q0, fixed.q)
    JtF = sp.jacobian(r, fixed.q, frame="spatial").T @ np.array(F)
    assert np.abs(r.nominal_stiffness * dq - JtF).max() < 1e-9 * np.abs(JtF).max()


@pytest.mark.parametrize("frame", ["body", "world_aligned", "spatial"])
def test_rigid_equilibrium_tangent_is_the_cct_at_the_deformed_configuration(frame):
    # rigid links: the tangent K of the equilibrium in `frame` is cartesian_stiffness at the
    # deformed q with the same wrench and wrench_frame (the one load rule), weights included
    r = robot("ur5")
    F = np.array([10.0, -5.0, -200.0, 1.0, 0.5, -0.3])
    eq = sp.static_equilibrium(r, r.q0, r.nominal_stiffness, F, frame=frame, gravity=True)
    ref = sp.cartesian_stiffness(r, eq.q, r.nominal_stiffness, F, frame=frame, gravity=True)
    assert rel(eq.K, ref.K) < 1e-9 and rel(eq.compliance, ref.compliance) < 1e-9
    assert rel(eq.wrench, ref.wrench) < 1e-12 and eq.frame == frame
    assert eq.equation == "(32)" and isinstance(eq.summary(), dict)
    with pytest.raises(AttributeError):
        eq.q = r.q0  # frozen


def test_bad_inputs_name_the_link_or_joint():
    r = robot("ur5")
    q = r.q0
    k = r.nominal_stiffness
    beam = Beam(TUBE, "aluminium")
    cases = [
        ({"links": {"elbow": beam}}, "'elbow' is not a link of ur5 \\(tip tool0\\)"),
        ({"links": {"ee_link": beam}}, "'ee_link' is not on the chain from the root to the tip"),
        ({"links": {"wrist_3_link": beam, "tool0": beam}}, "are one rigid body"),
        ({"links": {"forearm_link": np.ones((6, 6)) + np.diag(np.arange(6.0))[::-1]}},
         "must be symmetric"),
        ({"links": {"forearm_link": -np.eye(6)}}, "must be positive definite"),
        ({"links": {"forearm_link": np.eye(3)}}, "6×6"),
        ({"links": {"forearm_link": np.full((6, 6), np.nan)}}, "finite"),
        ({"passive": ["knee"]}, "'knee' is not a movable joint"),
        ({"passive": ["elbow_joint", "elbow_joint"]}, "named twice"),
        ({"links": ["forearm_link"]}, "links must be a mapping"),
    ]
    for kwargs, match in cases:
        with pytest.raises(InvalidInputError, match=match):
            sp.vjm_stiffness(r, q, k, **kwargs)
    with pytest.raises(InvalidInputError, match="panda_link1.*zero-length segment"):
        sp.vjm_stiffness(robot("panda"), robot("panda").q0, robot("panda").nominal_stiffness,
                         links={"panda_link1": beam})
    with pytest.raises(InvalidInputError, match="height_axis"):
        sp.vjm_stiffness(r, q, k, links={"forearm_link": Beam(rectangular_section(
            0.04, 0.02), "steel")})
    with pytest.raises(InvalidInputError, match="parallel"):
        sp.vjm_stiffness(r, q, k, links={"forearm_link": Beam(rectangular_section(
            0.04, 0.02), "steel", height_axis=[0, 0, 1])})
    with pytest.raises(InvalidInputError, match="G .*required"):
        Beam(TUBE, E=70e9)
    with pytest.raises(InvalidInputError, match="E .*required"):
        Beam(TUBE)
    with pytest.raises(InvalidInputError, match="gravity must be True or False"):
        sp.vjm_stiffness(r, q, k, gravity="yes")
    with pytest.raises(InvalidInputError, match="wrench must contain only finite"):
        fx.vjm_stiffness_batch(r, np.array([q, q]), k, [np.nan, 0, 0, 0, 0, 0])
    with pytest.raises(InvalidInputError, match="wrench must be a vector of length 6"):
        fx.vjm_stiffness_batch(r, np.array([q, q]), k, np.zeros((3, 6)))


def test_passive_joints_that_form_a_mechanism_are_refused():
    # wrist_2 at 0: the axes of wrist_1 and wrist_3 are parallel; both passive, their twists
    # are dependent and the bordered matrix of (145) is singular: no finite stiffness
    r = robot("ur5")
    q = r.configuration_from_theta([0, -1.2, 1.5, -1.9, 0.0, 0.3])
    with pytest.raises(SingularConfigurationError, match="passive joints wrist_1_joint, "
                       "wrist_3_joint .*mechanism"):
        sp.vjm_stiffness(r, q, r.nominal_stiffness, passive=["wrist_1_joint", "wrist_3_joint"])


def test_batched_vjm_rows_are_the_single_configuration_results():
    vjm_stiffness_batch = fx.vjm_stiffness_batch

    r = robot("ur5")
    rng = np.random.default_rng(9)
    Q = np.array([r.random_configuration(rng) for _ in range(8)])
    links = {lk: Beam(TUBE, "aluminium") for lk in UR5_LINKS}
    b = vjm_stiffness_batch(r, Q, r.nominal_stiffness, F_TEST, links=links, gravity=True)
    for i, q in enumerate(Q):
        s = sp.vjm_stiffness(r, q, r.nominal_stiffness, F_TEST, links=links, gravity=True)
        assert np.array_equal(b.K[i], s.K) and np.array_equal(b.compliance[i], s.compliance)
        assert b.principal_stiffnesses[i] == pytest.approx(s.principal_stiffnesses, rel=1e-12)
    # unloaded passive joints leave the tip free: the rows are masked, not fatal
    free = vjm_stiffness_batch(r, Q[:2], r.nominal_stiffness, passive=["elbow_joint"])
    assert free.singular.all() and np.isnan(free.K).all()
    with pytest.raises(InvalidInputError, match="mapping must be 'cct'"):
        vjm_stiffness_batch(r, Q, r.nominal_stiffness, mapping="ct")


# -- (128): the Stewart–Gough platform with elastic passive joints ------------------------------

def test_stewart_passive_joint_stiffness_is_the_hessian_of_the_potential():
    from stiffness_pin.studies import stewart as st

    platform = st.stewart_platform()
    R, p = st.platform_poses("se3", np.array([0.0, 1.0]))
    K_lambda = np.diag(np.linspace(50.0, 250.0, 24))
    lam_ref = fx.passive_joint_coordinates(platform, R[:1], p[:1])[0]
    pose = pin.SE3(R[1], p[1])
    K_I, G, tau = fx.passive_joint_stiffness(platform, R[1], p[1], K_lambda, lam_ref)
    lengths0 = platform.leg_lengths(R[1:], p[1:])[0]

    K_legs = np.diag([1.0, 2.0, 3.0, 4.0, 5.0, 6.0])
    rest = lengths0 - 10.0 / np.diag(K_legs)  # 10 N of spring force per leg, as in Sec. VI-B

    def potential(lengths):
        """The total elastic potential: the leg springs and the passive joints' springs."""
        g = platform.forward_kinematics(lengths, pose, tol=1e-14)
        lam = fx.passive_joint_coordinates(platform, g.rotation[None], g.translation[None])[0]
        d, e = lam - lam_ref, lengths - rest
        return 0.5 * d @ K_lambda @ d + 0.5 * e @ K_legs @ e

    # second central differences of the potential through the forward kinematics; truncation
    # O(h²): measured 4.4e-3, 4.0e-4, 4.4e-5, 4.0e-6 at h = 1e-2, 3e-3, 1e-3, 3e-4 (the analytic
    # K_I is the limit)
    h = 3e-4
    n = 6
    fd = np.empty((n, n))
    for i in range(n):
        for j in range(n):
            ei, ej = h * np.eye(n)[i], h * np.eye(n)[j]
            fd[i, j] = (potential(lengths0 + ei + ej) - potential(lengths0 + ei - ej)
                        - potential(lengths0 - ei + ej)
                        + potential(lengths0 - ei - ej)) / (4 * h * h)
    assert rel(K_legs + K_I, fd) < 1e-5
    assert np.abs(tau).max() > 1.0  # λ ≠ λ_ref: the (∂Gᵀ/∂ξ) τ_λ term is exercised
    assert rel(K_I, K_I.T) < 1e-10
    # (128): K_C = J⁻ᵀ (K_θ + K_I − K_g) J⁻¹
    F = np.array([5.0, -3.0, 2.0, 1.0, 0.5, -0.2])
    K_C = fx.elastic_passive_stiffness(platform, R[1], p[1], np.diag([1.0, 2, 3, 4, 5, 6]), F,
                                       K_lambda, lam_ref)
    J = platform.jacobian(R[1:], p[1:])[0]
    dJ = platform.jacobian_derivative(R[1:], p[1:])[0]
    Kg = np.einsum("r,rjk->jk", F, dJ)
    A = np.diag([1.0, 2, 3, 4, 5, 6]) + K_I - Kg
    assert rel(K_C, np.linalg.solve(J.T, np.linalg.solve(J.T, A.T).T)) < 1e-12


# -- locked joints on the chain (issue 22 item 1) -------------------------------------------------

STIFF = 1e12  # the reference's spring on the joint that the locked model locks


@pytest.mark.parametrize("gravity", [False, True])
def test_locked_joint_on_the_chain_keeps_every_link_beam(gravity):
    # the UR5 with wrist_3 locked at 0.3 and all six links flexible, against the unlocked UR5
    # with the same links and a joint spring of 1e12 on wrist_3 (an independent path: no joint
    # merged). The difference is the compliance 1/1e12 of that joint seen through K:
    # |K_lock − K_ref| ≲ ‖K‖² / 1e12 (first order), so the bound is 10 ‖K‖₂² / 1e12 / ‖K‖_max
    locked = sp.load_robot("ur5", lock={"wrist_3_joint": 0.3})
    free = robot("ur5")
    links = {lk: Beam(TUBE, "aluminium") for lk in UR5_LINKS}
    theta = np.array([0.4, -1.0, 1.2, -1.6, -1.2])
    k = np.r_[np.full(5, 1e5), STIFF]
    a = sp.vjm_stiffness(locked, theta, 1e5, F_TEST, links=links, gravity=gravity)
    b = sp.vjm_stiffness(free, np.r_[theta, 0.3], k, F_TEST, links=links, gravity=gravity)
    norm = np.linalg.norm(a.K, 2)
    assert a.links == b.links and len(a.links) == 6
    assert np.abs(a.K - b.K).max() <= 10 * norm * norm / STIFF
    ea = sp.static_equilibrium(locked, theta, 1e5, F_TEST, links=links, gravity=gravity)
    eb = sp.static_equilibrium(free, np.r_[theta, 0.3], k, F_TEST, links=links, gravity=gravity)
    assert np.abs(ea.K - eb.K).max() <= 10 * norm * norm / STIFF
    # the tip moves by at most |M| / 1e12 more in the reference (the wrist_3 torque)
    assert np.abs(ea.tip_translation - eb.tip_translation).max() < 1e-9
    arm = flexible_arm(locked, links)
    w2 = next(lk for lk in arm.links if lk.name == "wrist_2_link")
    assert w2.distal == "wrist_3_joint" and w2.length == pytest.approx(0.09465)


def test_talos_arm_with_its_gripper_locked():
    tip = "gripper_left_motor_double_link"
    locked = sp.load_robot("erd:talos/talos_left_arm", tip=tip, lock=["gripper_left_joint"])
    free = sp.load_robot("erd:talos/talos_left_arm", tip=tip)
    assert "gripper_left_joint" not in locked.joint_names
    names = ("arm_left_3_link", "arm_left_4_link", "arm_left_7_link")
    links = {n: Beam(TUBE, "aluminium") for n in names}
    a = sp.vjm_stiffness(locked, locked.q0, 1e4, F_TEST, links=links, gravity=True)
    b = sp.vjm_stiffness(free, np.r_[locked.q0, 0.0], np.r_[np.full(6, 1e4), STIFF], F_TEST,
                         links=links, gravity=True)
    norm = np.linalg.norm(a.K, 2)
    assert np.abs(a.K - b.K).max() <= 10 * norm * norm / STIFF
    # arm_left_7_link's beam runs to the locked gripper joint, not beyond
    seg = {lk.name: lk.distal for lk in flexible_arm(locked, links).links}
    assert seg["arm_left_7_link"] == "gripper_left_joint"


# -- loaded passive joints (issue 22 item 7) ------------------------------------------------------

def _passive_elbow_case(sign=1.0):
    """The UR5 with tube links, a passive elbow and 1271 N at the tip along the line from the
    elbow axis's origin to the tip (``sign=-1``: towards it): Jᵀ W has no elbow component."""
    r = robot("ur5")
    q = np.array([0.4, -1.0, 1.2, -1.6, -1.2, 0.8])
    pin.framesForwardKinematics(r.model, r.data, q)
    d = r.data.oMf[r.tip_id].translation - r.data.oMi[r.model.getJointId("elbow_joint")].translation
    W = np.r_[sign * 1271.0 * d / np.linalg.norm(d), 0.0, 0.0, 0.0]
    return r, q, W, {lk: Beam(TUBE, "aluminium") for lk in UR5_LINKS}


def _fd_compliance(arm, q, k_theta, W, h):
    """Central differences of re-solved equilibria (an independent Newton with a
    finite-difference tangent on the augmented model): the springs' rest chosen so that ``q``
    with zero link deflection is the equilibrium under ``W`` (what (142) linearises at), the tip
    displacement ``[δp; log(R Rᵀ₀)]`` in world axes under ``W ± h e_i`` (h N, h/10 N·m)."""
    model = arm.augmented.model
    data, tip = model.createData(), arm.augmented.tip_id
    K = arm.stiffness(k_theta)
    qref = arm.augmented_configuration(q)

    def jac(qa):
        return pin.computeFrameJacobian(model, data, qa, tip, pin.LOCAL_WORLD_ALIGNED)

    rest = np.linalg.pinv(K) @ (-(jac(qref).T @ W))

    def residual(d, F):
        return K @ (d - rest) - jac(pin.integrate(model, qref, d)).T @ F

    def tip_pose(F):
        d = np.zeros(model.nv)
        for _ in range(30):
            res = residual(d, F)
            if np.linalg.norm(res) < 1e-10:
                break
            T = np.column_stack([(residual(d + 1e-7 * e, F) - residual(d - 1e-7 * e, F)) / 2e-7
                                 for e in np.eye(model.nv)])
            d = d - np.linalg.solve(T, res)
        pin.framesForwardKinematics(model, data, pin.integrate(model, qref, d))
        return data.oMf[tip].translation.copy(), data.oMf[tip].rotation.copy()

    _, R0 = tip_pose(W)
    C = np.empty((6, 6))
    for i in range(6):
        step = h if i < 3 else h / 10
        pp, Rp = tip_pose(W + step * np.eye(6)[i])
        pm, Rm = tip_pose(W - step * np.eye(6)[i])
        C[:3, i] = (pp - pm) / (2 * step)
        C[3:, i] = (pin.log3(Rp @ R0.T) - pin.log3(Rm @ R0.T)) / (2 * step)
    return C


def test_loaded_passive_joint_is_not_refused_when_the_load_holds_it():
    # the reproducer: 1271 N that puts no torque on the passive elbow (the load's
    # geometric stiffness holds it). The screening used to measure the bordered matrix in mixed
    # units (compliances 1e-6 against load stiffnesses 1e3: "condition 1.6e8, a mechanism")
    # while cond(K) is 581; now it is scaled and the default limit passes
    r, q, W, links = _passive_elbow_case()
    res = sp.vjm_stiffness(r, q, r.nominal_stiffness, W, links=links, passive=["elbow_joint"],
                           frame="world_aligned")
    assert np.linalg.cond(res.K) < 1e3 and res.zero_stiffness_directions.shape[1] == 0
    arm = flexible_arm(r, links, ["elbow_joint"])
    Kt = np.diag(r.nominal_stiffness)
    # truncation O(h²) estimated from two steps (error(h) ≈ (C(2h) − C(h))/3), plus the
    # Newton floor (residual 1e-10 N over a 0.1 N step: ~1e-9 relative)
    K1 = np.linalg.inv(_fd_compliance(arm, q, Kt, W, 0.1))
    K2 = np.linalg.inv(_fd_compliance(arm, q, Kt, W, 0.2))
    assert rel(K1, res.K) <= 2 * rel(K1, K2) / 3 + 1e-8
    assert rel(K1, res.K) < 1e-6


def test_unbalanced_passive_joint_is_an_error_naming_it():
    r, q, W, links = _passive_elbow_case()
    W = W + np.array([0.0, 0.0, -50.0, 0.0, 0.0, 0.0])  # now a torque on the elbow
    with pytest.raises(InvalidInputError, match=r"wrench: .*torque of -?\d.* on the passive "
                       r"joint elbow_joint: no equilibrium"):
        sp.vjm_stiffness(r, q, r.nominal_stiffness, W, links=links, passive=["elbow_joint"],
                         frame="world_aligned")


@pytest.mark.parametrize("size", [1.0, 1e-6])
def test_a_negative_tangent_stiffness_is_unstable_in_both_solvers(size):
    # the same load pushing towards the elbow: its geometric stiffness on the passive elbow is
    # negative (an inverted pendulum), however small the force (1e-6 of 1271 N: the passive
    # diagonal −5e-4 N·m/rad). One rule: the scaled tangent's smallest eigenvalue < −1e-12
    r, q, W, links = _passive_elbow_case(sign=-1.0)
    W = size * W
    with pytest.raises(UnstableEquilibriumError) as vjm_err:
        sp.vjm_stiffness(r, q, r.nominal_stiffness, W, links=links, passive=["elbow_joint"],
                         frame="world_aligned")
    with pytest.raises(UnstableEquilibriumError) as eq_err:
        sp.static_equilibrium(r, q, r.nominal_stiffness, W, links=links, passive=["elbow_joint"])
    assert vjm_err.value.smallest_eigenvalue < 0 and eq_err.value.smallest_eigenvalue < 0
    # pulling instead: stable in both, the tangent finite
    r, q, W, links = _passive_elbow_case(sign=1.0)
    eq = sp.static_equilibrium(r, q, r.nominal_stiffness, size * W, links=links,
                               passive=["elbow_joint"], frame="world_aligned")
    assert np.all(np.isfinite(eq.compliance))
    if size == 1.0:
        assert eq.K is not None and np.all(np.isfinite(eq.K))
    else:  # held by 5e-4 N·m/rad: the compliance's condition is beyond the limit, so no K
        assert eq.K is None and "max_condition=1e+08" in eq.note


def test_a_dead_load_held_passive_joint_is_reported_in_body_axes(capsys):
    # the reproducer's equilibrium is stable (Newton's tangent, the load in world_aligned axes,
    # is positive definite), but the CCT of the body frame (the wrench carried into body axes,
    # a follower load's tangent) leaves the passive elbow unheld: singular. The sag's default
    # frame is body: it used to raise from the tangent's report after the solve ("K_θ − K_g ...
    # singular to working precision ... within max_condition=inf", exit 1); now the equilibrium
    # is reported with K and the compliance absent and a note naming the frame to use
    r, q, W, links = _passive_elbow_case()
    k = r.nominal_stiffness
    wa = sp.static_equilibrium(r, q, k, W, links=links, passive=["elbow_joint"],
                               frame="world_aligned")
    body = sp.static_equilibrium(r, q, k, W, links=links, passive=["elbow_joint"])
    assert wa.K is not None and wa.note == ""
    assert body.K is None and "frame='world_aligned'" in body.note
    # one equilibrium whatever the result frame: the same Newton, bit for bit
    assert np.array_equal(body.q_augmented, wa.q_augmented)
    with pytest.raises(SingularConfigurationError, match="no tangent stiffness or compliance"):
        body.compliance  # noqa: B018
    summary = body.summary()["tangent"]
    assert summary["K"] is None and summary["compliance"] is None
    from stiffness_pin.cli.app import main
    argv = ["sag", "ur5", "--q", ",".join(f"{x:.17g}" for x in q), "--links",
            "docs/ur5_tube_links.json", "--passive", "elbow_joint", "--wrench",
            ",".join(f"{x:.17g}" for x in W)]
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "no tangent stiffness or compliance in body axes" in out
    assert main([*argv, "--frame", "world_aligned"]) == 0
    assert "principal translational stiffnesses" in capsys.readouterr().out


def test_a_map_of_a_locked_arm_with_flexible_links_runs_on_se3(capsys):
    """Five joints with links on se3: the virtual joints supply the coordinates (the n < m check
    counted the arm's joints only); every sample gets a finite stiffness."""
    import json
    from pathlib import Path

    from stiffness_pin.cli.app import main

    links = Path(__file__).resolve().parent.parent / "docs" / "ur5_tube_links.json"
    assert main(["map", "ur5", "--lock", "wrist_3_joint", "--links", str(links), "-n", "20",
                 "--quiet", "--format", "json"]) == 0
    summary = json.loads(capsys.readouterr().out)["summary"]
    assert summary["samples"] == 20 and summary["singular"] == 0
