"""Issue 22 item 6: a flexible link's own weight bends its own beam.

Each flexible link's mass is split into two halves at ``c ∓ (ℓ/3) u``
(:func:`stiffness_pin.equilibrium.split_link_inertia`), the distal one beyond the link's spring.
For a uniform bar (centre of mass at mid-segment) the spring then carries ``W/2`` at ``5ℓ/6``:
the consistent load ``P = W/2`` and, about the beam's end, the moment ``M = −Wℓ/12`` (the half
sits ``ℓ/6`` inboard), so that the Euler–Bernoulli cantilever gives

    δ = Pℓ³/3EI + Mℓ²/2EI = Wℓ³/6EI − Wℓ³/24EI = Wℓ³/8EI = wℓ⁴/8EI
    θ = Pℓ²/2EI + Mℓ/EI  = Wℓ²/4EI − Wℓ²/12EI = Wℓ²/6EI = wℓ³/6EI

the exact end deflection and rotation of a cantilever under its own distributed weight
``w = W/ℓ``. The references below are those closed forms, written from beam theory and not from
the package: a straight horizontal arm of one and of three uniform bars with rigid joints.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from support import robot

import stiffness_pin as sp
from stiffness_pin.equilibrium import flexible_arm
from stiffness_pin.flexible import Beam, solid_circular_section
from stiffness_pin.robot import build_robot

G0 = 9.81  # |g| of the robots' model.gravity (0, 0, −9.81)


def bar_arm_urdf(lengths, masses) -> str:
    """A straight arm along +x of uniform bars: bar i spans [x_i, x_i + ℓ_i], its revolute
    joint (about y) at x_i, its centre of mass at mid-segment; a massless tip link at the end."""
    links, joints = ['<link name="base"/>'], []
    parent = "base"
    for i, (ell, m) in enumerate(zip(lengths, masses, strict=True), start=1):
        inertia = m * ell**2 / 12  # a slender bar about y and z (unused by statics)
        links.append(
            f'<link name="bar{i}"><inertial><mass value="{m}"/><origin xyz="{ell / 2} 0 0"/>'
            f'<inertia ixx="1e-6" iyy="{inertia}" izz="{inertia}" ixy="0" ixz="0" iyz="0"/>'
            "</inertial></link>")
        origin = 0.0 if i == 1 else lengths[i - 2]
        joints.append(
            f'<joint name="j{i}" type="revolute"><parent link="{parent}"/>'
            f'<child link="bar{i}"/><origin xyz="{origin} 0 0"/><axis xyz="0 1 0"/>'
            '<limit lower="-3" upper="3" effort="1" velocity="1"/></joint>')
        parent = f"bar{i}"
    links.append('<link name="tip"/>')
    joints.append(f'<joint name="jt" type="fixed"><parent link="{parent}"/><child link="tip"/>'
                  f'<origin xyz="{lengths[-1]} 0 0"/></joint>')
    return '<robot name="bars">' + "".join(links + joints) + "</robot>"


def cantilever_chain(lengths, masses, EI, k_joint):
    """The end deflection δ (down, m) and rotation θ (about +y, rad) of a horizontal chain of
    uniform bars clamped at x = 0, from beam theory: bar i under its own weight (wℓ⁴/8EI,
    wℓ³/6EI) and the shear V_i and moment M_i that the bars beyond transmit at its end
    (Vℓ³/3EI + Mℓ²/2EI, Vℓ²/2EI + Mℓ/EI), its end rotation carried rigidly to the arm's end;
    plus the joints' rotations τ_j/k_joint (τ_j the weight moment about joint j)."""
    x = np.concatenate([[0.0], np.cumsum(lengths)])
    L = x[-1]
    weights = G0 * np.asarray(masses, dtype=float)
    centres = x[:-1] + np.asarray(lengths) / 2
    delta = theta = 0.0
    for i, ell in enumerate(lengths):
        W, end = weights[i], x[i + 1]
        V = weights[i + 1:].sum()
        M = (weights[i + 1:] * (centres[i + 1:] - end)).sum()
        d = W * ell**3 / (8 * EI) + V * ell**3 / (3 * EI) + M * ell**2 / (2 * EI)
        t = W * ell**2 / (6 * EI) + V * ell**2 / (2 * EI) + M * ell / EI
        delta += d + t * (L - end)
        theta += t
        tau = (weights[i:] * (centres[i:] - x[i])).sum()  # the weight moment about joint i
        delta += tau / k_joint * (L - x[i])
        theta += tau / k_joint
    return delta, theta


# E and the section make δ/ℓ ≈ 1e-8 (the linear limit): the geometric nonlinearity (the bars'
# rotation of ~1e-8 rad changes the weights' lever arms and the spring axes) is of relative
# size ~1e-8, far below the 1e-6 tolerance; Newton's residual (tol 1e-13) adds nothing visible.
E_STEEL = 2e11
ROD = solid_circular_section(0.6)           # Ø 600 mm: EI = 1.27e9 N·m²
K_JOINT = 1e14                              # nearly rigid joints (their term is in the reference)
RTOL = 1e-6


@pytest.mark.parametrize(("lengths", "masses"), [
    ((0.8,), (12.0,)),
    ((0.5, 0.4, 0.3), (9.0, 6.0, 4.0)),
])
def test_self_weight_of_uniform_bars_is_the_closed_form_cantilever(lengths, masses):
    arm = build_robot(bar_arm_urdf(lengths, masses), name="bars", source="bar_arm_urdf")
    beam = Beam(ROD, E=E_STEEL, G=79.3e9)
    links = {f"bar{i}": beam for i in range(1, len(lengths) + 1)}
    eq = sp.static_equilibrium(arm, np.zeros(arm.nq), K_JOINT, links=links, gravity=True,
                               frame="world_aligned")
    EI = E_STEEL * ROD.i_y
    delta, theta = cantilever_chain(lengths, masses, EI, K_JOINT)
    assert 1e-9 < delta / sum(lengths) < 1e-7  # the linear limit, as designed
    assert eq.tip_translation[2] == pytest.approx(-delta, rel=RTOL)
    assert eq.tip_rotation[1] == pytest.approx(theta, rel=RTOL)
    # nothing out of the vertical plane (x, z): the other components vanish to round-off
    assert abs(eq.tip_translation[1]) < 1e-12 * delta
    assert np.abs(eq.tip_rotation[[0, 2]]).max() < 1e-12 * theta
    # and the one bar whose own weight is all there is: without the split its spring would not
    # deflect at all (the mass was on its proximal side): the last bar's spring now does
    last = eq.link_deflections[f"bar{len(lengths)}"]
    assert abs(last[2]) > 0.1 * masses[-1] * G0 * lengths[-1] ** 3 / (8 * EI)


def test_the_split_leaves_every_joints_gravity_torque_unchanged():
    # the halves keep the total mass and the first moment: Pinocchio's generalized gravity of
    # the augmented model at zero deflection equals the robot's own on the robot's joints, for
    # every link flexible (the wildcard), a locked joint on the chain and a flexible tool
    beam = Beam(solid_circular_section(0.05), "steel")
    cases = [(robot("ur5"), {"*": beam}), (robot("panda"), {"*": beam}),
             (sp.load_robot("ur5", lock={"wrist_2_joint": 0.4}, tcp=[0.0, 0.05, 0.2]),
              {"*": beam, "tool": beam})]
    for r, links in cases:
        arm = flexible_arm(r, links)
        for seed in range(3):
            q = r.random_configuration(seed)
            qa = arm.augmented_configuration(q)
            g = pin.computeGeneralizedGravity(r.model, r.data, q)
            ga = pin.computeGeneralizedGravity(arm.augmented.model, arm.augmented.data, qa)
            # 1e-12 relative to the largest torque: the sums of the halves' moments differ from
            # the whole's by round-off only
            assert np.abs(ga[arm.original_v] - g).max() <= 1e-12 * np.abs(g).max()
        total = sum(i.mass for i in arm.augmented.model.inertias)
        assert total == pytest.approx(sum(i.mass for i in r.model.inertias), rel=1e-14)


def test_the_distal_half_sits_beyond_the_spring():
    # one uniform bar: the spring's subtree carries m/2 at 5ℓ/6 from the joint (m/2 at ℓ/6
    # stays before it), read from the augmented model's bodies
    ell, m = 0.8, 12.0
    arm = build_robot(bar_arm_urdf((ell,), (m,)), name="bars", source="bar_arm_urdf")
    flex = flexible_arm(arm, {"bar1": Beam(ROD, E=E_STEEL, G=79.3e9)})
    model = flex.augmented.model
    data = model.createData()
    pin.forwardKinematics(model, data, flex.augmented_configuration(np.zeros(1)))
    j1, rz = model.getJointId("j1"), model.getJointId("bar1_RZ")
    assert model.inertias[j1].mass == pytest.approx(m / 2)
    assert model.inertias[rz].mass == pytest.approx(m / 2)
    assert (data.oMi[j1] * model.inertias[j1].lever)[0] == pytest.approx(ell / 6, abs=1e-15)
    assert (data.oMi[rz] * model.inertias[rz].lever)[0] == pytest.approx(5 * ell / 6, abs=1e-15)
    assert np.linalg.eigvalsh(model.inertias[rz].inertia).min() >= 0  # a valid inertia
