"""Workspace stiffness maps (stiffness_pin.workspace): numbers against the single-configuration
API (the same wrench, read in the same default frame, gives the same K as cartesian_stiffness and
as ``stiffness-pin map``), wrench frame changes against Pinocchio's SE(3) action, sampling,
grids, the singular= vocabulary, every mapping of [G] Table II, frozen results, the exact CSV
and process-level parallelism."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from support import equilibrium_compliance, pin_jacobian, robot

import stiffness_pin as sp
from stiffness_pin.cli.app import main
from stiffness_pin.cli.arguments import parse_grid_axes
from stiffness_pin.cli.errors import UsageError
from stiffness_pin.frames import change_wrench_frame, change_wrench_frame_arrays, tip_translation
from stiffness_pin.options import SPACE_DIM
from stiffness_pin.workspace import GridAxis, grid_theta, sample_theta, stiffness_map

FRAMES = ("body", "spatial", "world_aligned")
LOAD = np.array([3.0, -4.0, -50.0, 0.7, -0.2, 0.4])  # N, N·m: a 50 N class tip load


def _placement(rng) -> pin.SE3:
    return pin.SE3(pin.exp3(rng.normal(size=3)), rng.normal(size=3))


def _frame_pose(M: pin.SE3, frame: str) -> pin.SE3:
    """The placement in the world of each wrench frame, for Pinocchio's own action."""
    if frame == "body":
        return M
    if frame == "world_aligned":
        return pin.SE3(np.eye(3), M.translation)
    return pin.SE3.Identity()


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), a=st.sampled_from(FRAMES), b=st.sampled_from(FRAMES))
def test_wrench_frame_change_matches_pinocchio_force_action(seed, a, b):
    # frame a -> world: oMa.act(F); world -> frame b: oMb.actInv(F), on pin.Force.
    # A handful of flops on O(1) numbers: agreement to 1e-12 is rounding only.
    rng = np.random.default_rng(seed)
    M = _placement(rng)
    F = rng.normal(size=6) * [50, 50, 50, 5, 5, 5]
    ref = _frame_pose(M, b).actInv(_frame_pose(M, a).act(pin.Force(F))).vector
    got = change_wrench_frame_arrays(F, M.rotation, M.translation, a, b)
    np.testing.assert_allclose(got, ref, rtol=0, atol=1e-12 * np.abs(F).max())
    back = change_wrench_frame_arrays(got, M.rotation, M.translation, b, a)
    np.testing.assert_allclose(back, F, rtol=0, atol=1e-12 * np.abs(F).max())


def test_wrench_frame_change_by_hand_and_power_invariance(rng):
    r = robot("ur5")
    q = r.q0
    M = r.tip_placement(q)
    Fw = np.array([0.0, 0.0, -50.0, 0.0, 0.0, 0.0])  # a weight hanging at the tip
    # spatial: the same force, with its moment about the world origin p × f
    Fs = change_wrench_frame(r, q, Fw, "world_aligned", "spatial")
    np.testing.assert_allclose(Fs[:3], Fw[:3], atol=1e-12)
    np.testing.assert_allclose(Fs[3:], np.cross(M.translation, Fw[:3]), atol=1e-12)
    # body: the force in tip axes, no moment (same point)
    Fb = change_wrench_frame(r, q, Fw, "world_aligned", "body")
    np.testing.assert_allclose(Fb, np.r_[M.rotation.T @ Fw[:3], 0, 0, 0], atol=1e-12)
    # the power F·V of any joint motion is the same in every frame (the definition of a dual);
    # V from pin.computeFrameJacobian in each frame
    qd = rng.normal(size=r.nv)
    F = rng.normal(size=6) * 10
    powers = [change_wrench_frame(r, q, F, "body", f) @ (pin_jacobian(r, q, f) @ qd)
              for f in FRAMES]
    np.testing.assert_allclose(powers, powers[0], rtol=1e-11)


def test_samples_are_the_robot_random_configurations_and_inside_limits():
    r = robot("kinova")  # three continuous joints: drawn in [-π, π]
    A = sample_theta(r, 40, seed=7)
    rng = np.random.default_rng(7)
    seq = np.array([r.theta_from_configuration(r.random_configuration(rng)) for _ in range(40)])
    np.testing.assert_allclose(A, seq, atol=1e-12)  # continuous angles round-trip via atan2
    lo, hi = r.angle_limits()
    lo, hi = np.where(np.isfinite(lo), lo, -np.pi), np.where(np.isfinite(hi), hi, np.pi)
    assert np.all((A >= lo) & (A <= hi))
    np.testing.assert_array_equal(sample_theta(r, 40, seed=7), A)
    assert not np.array_equal(sample_theta(r, 40, seed=8), A)


def test_grid_is_the_cartesian_product_with_the_rest_at_base():
    r = robot("ur5")
    base = r.theta_from_configuration(r.q0)
    G = grid_theta(r, parse_grid_axes(["shoulder_lift_joint=-2:-1:3", "wrist_3_joint=0:1:2"]))
    assert G.shape == (6, 6)
    # -2:-1:3 is {-2, -1.5, -1} and 0:1:2 is {0, 1}: 3 × 2 rows, the first axis slowest
    np.testing.assert_allclose(G[:, 1], [-2, -2, -1.5, -1.5, -1, -1])
    np.testing.assert_allclose(G[:, 5], [0, 1, 0, 1, 0, 1])
    np.testing.assert_array_equal(G[:, [0, 2, 3, 4]], np.tile(base[[0, 2, 3, 4]], (6, 1)))
    with pytest.raises(sp.InvalidInputError, match="not a movable joint"):
        grid_theta(r, [GridAxis("nope", 0, 1, 2)])
    with pytest.raises(UsageError, match="JOINT=LO:HI:COUNT"):  # a CLI flag: exit code 2
        parse_grid_axes(["shoulder_lift_joint=0:1"])


@pytest.mark.parametrize("name,space", [("ur5", "se3"), ("panda", "se3"), ("kinova", "se3"),
                                        ("so101", "translation"), ("two-link", "planar")])
@pytest.mark.parametrize("frame", ["body", "spatial"])
def test_map_rows_equal_cartesian_stiffness(name, space, frame):
    r = robot(name)
    m = SPACE_DIM[space]
    # a small force for the small arms (so101, two-link: K_θ of 10–500 N·m/rad)
    W = LOAD[:m] if space == "se3" else np.array([2.0, -3.0, -5.0])[:m]
    A = sample_theta(r, 30, seed=3)
    wm = stiffness_map(r, A, r.nominal_stiffness, W, frame=frame, space=space)  # world_aligned
    assert wm.n == 30
    checked = 0
    for i in range(30):
        q = r.configuration_from_theta(A[i])
        F = change_wrench_frame(r, q, W, "world_aligned", frame) if space == "se3" else W
        try:
            ref = sp.cartesian_stiffness(r, q, r.nominal_stiffness, W, frame=frame, space=space)
        except sp.SingularConfigurationError:
            assert wm.singular[i] and np.isnan(wm.K[i]).all()
            continue
        assert not wm.singular[i]  # the map flags exactly the rows the API refuses
        checked += 1
        # the same LAPACK calls on the same numbers: equal up to rounding of batched vs single
        scale = np.abs(ref.K).max()
        np.testing.assert_allclose(wm.K[i], ref.K, rtol=0, atol=1e-10 * scale)
        np.testing.assert_allclose(wm.wrench[i], F, atol=1e-12 * 50)  # |W| ≤ 50 N
        # the map takes C = J (K_θ − K_g)⁻¹ Jᵀ, the API K_C⁻¹: they agree to rounding times
        # κ(K_C) ~ κ(J)², the accuracy of inverting K_C (tested against J δθ below)
        d = ref.compliance @ F
        tol = max(1e-9, 1e-15 * np.linalg.cond(ref.K))
        np.testing.assert_allclose(wm.deflection[i], d, rtol=tol, atol=tol * np.abs(d).max())
        # force only: (C_tt)⁻¹ is the Schur complement K_tt − K_tr K_rr⁻¹ K_rt of the API's K_C
        # (the block-inverse identity, any invertible K with K_rr invertible); C and K agree to
        # κ(K_C) ε (above)
        Kf = (ref.K[:3, :3] - ref.K[:3, 3:] @ np.linalg.solve(ref.K[3:, 3:], ref.K[3:, :3])
              if space == "se3" else ref.K)
        w, V = np.linalg.eigh(0.5 * (Kf + Kf.T))
        np.testing.assert_allclose(wm.k_min[i], w[0], rtol=tol)
        np.testing.assert_allclose(wm.k_max[i], w[-1], rtol=tol)
        assert abs(abs(wm.k_min_direction[i] @ V[:, 0]) - 1) < 1e-9
        np.testing.assert_allclose(wm.k_min[i], ref.principal_stiffnesses[0], rtol=1e-12)
        np.testing.assert_allclose(wm.condition_number[i], ref.condition_number, rtol=1e-9)
        np.testing.assert_allclose(wm.tip_position[i], r.tip_position(q), atol=1e-14)
    assert checked >= 25  # most of the 30 random samples are regular: the check is not vacuous


@pytest.mark.parametrize("frame", FRAMES)
def test_the_wrench_is_read_in_world_aligned_axes_by_default_as_everywhere(frame):
    # issue 20, one rule for loads: the map, cartesian_stiffness and the command read a wrench
    # in world_aligned axes unless told otherwise, so the same F gives the same K_C (batched vs
    # single rounding); wrench_frame=frame takes it as already expressed in the frame of J
    r = robot("ur5")
    A = sample_theta(r, 8, seed=21)
    wm = stiffness_map(r, A, r.nominal_stiffness, LOAD, frame=frame)
    assert wm.wrench_frame == "world_aligned"
    np.testing.assert_array_equal(wm.wrench_given, LOAD)
    for i in np.flatnonzero(~wm.singular):
        ref = sp.cartesian_stiffness(r, wm.Q[i], r.nominal_stiffness, LOAD, frame=frame)
        np.testing.assert_allclose(wm.K[i], ref.K, rtol=0, atol=1e-10 * np.abs(ref.K).max())
        # the load in the frame of J: Pinocchio's own action on pin.Force (tests' reference)
        M = r.tip_placement(wm.Q[i])
        F = _frame_pose(M, frame).actInv(_frame_pose(M, "world_aligned").act(pin.Force(LOAD)))
        np.testing.assert_allclose(wm.wrench[i], F.vector, rtol=0, atol=1e-12 * 50)
    given = stiffness_map(r, A, r.nominal_stiffness, LOAD, frame=frame, wrench_frame=frame)
    np.testing.assert_array_equal(given.wrench, np.tile(LOAD, (8, 1)))


def test_map_command_gives_the_numbers_of_stiffness_map_for_the_same_wrench(tmp_path, capfd):
    """``stiffness-pin map ur5 --wrench F`` and ``stiffness_map(robot, theta, k, F)`` with the
    defaults of both: the same arrays bit for bit, the same CSV byte for byte."""
    F = [3.0, -4.0, -50.0, 0.7, -0.2, 0.4]
    csv, npz = tmp_path / "m.csv", tmp_path / "m.npz"
    assert main(["map", "ur5", "-n", "40", "--seed", "5", "--wrench", ",".join(map(str, F)),
                 "-o", str(csv), "--npz", str(npz), "--quiet"]) == 0
    capfd.readouterr()
    r = robot("ur5")
    wm = stiffness_map(r, sample_theta(r, 40, seed=5), r.nominal_stiffness, F)
    z = np.load(npz)
    for key in ("theta", "Q", "K", "wrench", "deflection", "k_min", "k_max", "singular"):
        np.testing.assert_array_equal(z[key], getattr(wm, key), err_msg=key)
    assert csv.read_text() == wm.csv_text()


def test_deflection_is_the_joint_space_equilibrium():
    # the map's deflection C F against the tangent compliance of the loaded equilibrium
    # K_θ Δξ = J(ξ)ᵀ F by central differences (support.equilibrium_compliance: no mapping, no
    # K_g, accurate to ~(ε|F|/k)^⅔ ≈ 1e-13 relative whatever cond(J))
    r = robot("ur5")
    A = sample_theta(r, 20, seed=11)
    wm = stiffness_map(r, A, r.nominal_stiffness, LOAD, wrench_frame="body")  # a follower load
    for i in np.flatnonzero(~wm.singular):
        F = wm.wrench[i]
        d = equilibrium_compliance(r, wm.Q[i], r.nominal_stiffness, F) @ F
        np.testing.assert_allclose(wm.deflection[i], d, rtol=1e-8, atol=1e-10 * np.abs(d).max())


def test_zero_load_cct_is_ct_and_the_load_matters():
    r = robot("panda")
    A = sample_theta(r, 50, seed=5)
    cct0 = stiffness_map(r, A, r.nominal_stiffness, None)
    ct = stiffness_map(r, A, r.nominal_stiffness, LOAD, mapping="ct")
    cct = stiffness_map(r, A, r.nominal_stiffness, LOAD)
    ok = ~(cct.singular | ct.singular)
    # |K| ~ 1e4–1e6 N/m: atol 1e-6 only serves the entries that cancel to ~0
    np.testing.assert_allclose(cct0.K[ok], ct.K[ok], rtol=1e-12, atol=1e-6)
    # K_g of a 50 N load changes k_min by a measurable fraction (here > 1e-4 relative)
    rel = np.abs(cct.k_min[ok] - ct.k_min[ok]) / ct.k_min[ok]
    assert rel.max() > 1e-4
    assert np.all(np.isfinite(cct0.deflection[~cct0.singular]))
    np.testing.assert_array_equal(cct0.deflection[~cct0.singular], 0.0)


def test_singular_samples_are_counted_not_raised():
    r = robot("ur5")
    # wrist_2 = 0 aligns the wrist axes: J is singular for every value of the other joints
    G = grid_theta(r, [GridAxis("wrist_2_joint", -0.5, 0.5, 5)])
    wm = stiffness_map(r, G, r.nominal_stiffness, LOAD)
    np.testing.assert_array_equal(wm.singular, [False, False, True, False, False])
    assert wm.singular_jacobian[2] and wm.condition_number[2] > 1e8
    assert np.isnan(wm.K[2]).all() and np.isnan(wm.k_min[2]) and np.isnan(wm.deflection[2]).all()
    s = wm.summary()
    assert s["singular"] == 1 and s["singular_jacobian"] == 1 and s["samples"] == 5
    assert np.isfinite(s["k_min"]["min"]) and s["worst_k_min"]["sample"] != 2
    names, table = wm.columns()
    assert table.shape == (5, len(names)) and table[2, names.index("singular")] == 1.0


@pytest.mark.process
def test_workers_give_identical_results():
    r = robot("panda")
    A = sample_theta(r, 700, seed=2)
    one = stiffness_map(r, A, r.nominal_stiffness, LOAD, chunk_size=128, csv=True)
    two = stiffness_map(r, A, r.nominal_stiffness, LOAD, chunk_size=128, workers=2, csv=True)
    for key in ("K", "deflection", "k_min", "k_min_direction", "condition_number", "singular",
                "tip_position", "Q"):
        np.testing.assert_array_equal(getattr(one, key), getattr(two, key), err_msg=key)
    assert one.csv_text() == two.csv_text()
    # the worker-formatted CSV is the one formatted from the arrays afterwards
    plain = stiffness_map(r, A, r.nominal_stiffness, LOAD, chunk_size=128)
    assert plain.csv_text() == one.csv_text()


def test_map_input_errors():
    r = robot("ur5")
    A = sample_theta(r, 4, seed=0)
    with pytest.raises(sp.InvalidInputError, match="theta must be an"):
        stiffness_map(r, A[:, :5], 1e4)
    with pytest.raises(sp.InvalidInputError, match="wrench must be a vector of length 6"):
        stiffness_map(r, A, 1e4, [1, 2, 3])
    with pytest.raises(sp.InvalidInputError, match="k_theta"):
        stiffness_map(r, A, np.ones((3, 3)))
    with pytest.raises(sp.InvalidInputError, match="wrench_frame"):
        stiffness_map(r, A, 1e4, [1, 2, 3], space="translation", wrench_frame="body")
    with pytest.raises(sp.InvalidInputError, match="no finite"):
        stiffness_map(robot("so101"), sample_theta(robot("so101"), 3), 1e3, space="se3")
    with pytest.raises(sp.InvalidInputError, match="positive integer"):
        sample_theta(r, 0)


def test_tip_translation_is_the_same_physical_motion_in_every_frame():
    # With no K_g (CT) the joint deflection δθ = K_θ⁻¹ Jᵀ F is the same for one physical wrench
    # whatever the frame, so the tip point must move the same: body δp rotated to the world,
    # world_aligned δp, and spatial δv + δθ × p all agree (to rounding of cond(J) ≲ 1e3).
    r = robot("ur5")
    A = sample_theta(r, 25, seed=9)
    maps = {f: stiffness_map(r, A, r.nominal_stiffness, LOAD, frame=f, mapping="ct",
                             wrench_frame="world_aligned") for f in FRAMES}
    ok = ~np.any([m.singular for m in maps.values()], axis=0)
    R = np.array([r.tip_placement(q).rotation for q in maps["body"].Q])
    body_world = np.einsum("nij,nj->ni", R, maps["body"].translation_deflection)
    for f in ("world_aligned", "spatial"):
        np.testing.assert_allclose(maps[f].translation_deflection[ok], body_world[ok],
                                   rtol=1e-8, atol=1e-12)
    # the raw spatial twist is not the tip motion (the lever arm of δθ about the origin)
    raw = maps["spatial"].deflection[ok, :3]
    assert np.abs(raw - body_world[ok]).max() > 1e-2 * np.abs(body_world[ok]).max()
    # the linear part of the spatial twist seen at the tip point in world axes: Pinocchio's
    # SE3(I, p).actInv on pin.Motion; a few roundings of v + ω × p
    d = maps["spatial"].deflection[ok]
    p = maps["spatial"].tip_position[ok]
    at_tip = np.array([pin.SE3(np.eye(3), pi).actInv(pin.Motion(di)).linear
                       for di, pi in zip(d, p, strict=True)])
    np.testing.assert_allclose(tip_translation(d, p, "spatial", "se3"), at_tip, rtol=0,
                               atol=4 * np.finfo(float).eps * np.abs(d).max()
                               * (1 + np.abs(p).max()))


@pytest.mark.parametrize("workers", [1, pytest.param(2, marks=pytest.mark.process)])
@pytest.mark.parametrize("space", ["se3", "translation"])
def test_streamed_map_is_the_collected_map_byte_for_byte(workers, space):
    """The ``map`` command's stream (CSV rows chunk by chunk, the summary from per-row scalars)
    gives the CSV text and the summary of the whole map held in memory, exactly."""
    from stiffness_pin.cli.output import json_text
    from stiffness_pin.workspace import MapSummary, iter_stiffness_map

    r = robot("ur5")
    A = sample_theta(r, 300, seed=3)
    A[::7, r.joint_names.index("wrist_2_joint")] = 0.0  # singular rows in every chunk
    A[200:] = A[100:200]  # equal rows in other chunks: the worst row is the first of its ties
    kw = dict(chunk_size=64, workers=workers, csv=True, space=space,
              wrench=LOAD if space == "se3" else LOAD[:3], wrench_frame="world_aligned")
    whole = stiffness_map(r, A, r.nominal_stiffness, **kw)
    stream = iter_stiffness_map(r, A, r.nominal_stiffness, **kw)
    summary, text = MapSummary(stream), []
    for i, part in enumerate(stream):
        if i == 0:
            text.append(stream.csv_header(part))
        text.append(part.pop("csv"))
        summary.add(part)
    assert "".join(text) == whole.csv_text()
    assert json_text(summary.summary()) == json_text(whole.summary())
    assert whole.summary()["worst_k_min"]["sample"] < 200
    assert whole.summary()["singular"] > 0 or space != "se3"
    # collect() is stiffness_map; the arguments are checked before any chunk runs
    again = iter_stiffness_map(r, A, r.nominal_stiffness, **kw).collect()
    assert again.csv_text() == whole.csv_text()
    np.testing.assert_array_equal(again.K, whole.K)
    with pytest.raises(sp.InvalidInputError, match="theta must be an"):
        iter_stiffness_map(r, A[:, :5], 1e4)
    early = iter(iter_stiffness_map(r, A, r.nominal_stiffness, **kw))
    first = next(early)
    early.close()  # a consumer that stops early ends the pool
    np.testing.assert_array_equal(first["K"], whole.K[:64])


def test_singular_raise_pinv_and_mask():
    """One ``singular=`` vocabulary: ``"mask"`` (the default on stacks) counts the singular row
    with NaN, ``"raise"`` stops at it naming its row of theta, the condition number and the real
    limit, ``"pinv"`` flags it and keeps the pseudo-inverse stiffness of the single API."""
    r = robot("ur5")
    G = grid_theta(r, [GridAxis("wrist_2_joint", -0.5, 0.5, 5)])  # row 2: wrist_2 = 0
    with pytest.raises(sp.SingularConfigurationError, match="row 2 of theta") as err:
        stiffness_map(r, G, r.nominal_stiffness, LOAD, singular="raise")
    assert err.value.limit == 1e8 and err.value.condition_number > 1e8
    regular = stiffness_map(r, G[[0, 1, 3, 4]], r.nominal_stiffness, LOAD, singular="raise")
    assert not regular.singular.any() and regular.policy == "raise"
    pinv = stiffness_map(r, G, r.nominal_stiffness, LOAD, singular="pinv")
    np.testing.assert_array_equal(pinv.singular, [False, False, True, False, False])
    ref = sp.cartesian_stiffness(r, pinv.Q[2], r.nominal_stiffness, LOAD, singular="pinv")
    assert ref.singular
    np.testing.assert_allclose(pinv.K[2], ref.K, rtol=0, atol=1e-9 * np.abs(ref.K).max())
    mask = stiffness_map(r, G, r.nominal_stiffness, LOAD)
    assert mask.policy == "mask" and np.isnan(mask.K[2]).all()
    # the regular rows do not depend on the policy
    np.testing.assert_array_equal(pinv.K[[0, 1, 3, 4]], mask.K[[0, 1, 3, 4]])
    np.testing.assert_array_equal(regular.K, mask.K[[0, 1, 3, 4]])
    with pytest.raises(sp.InvalidInputError, match="singular"):
        stiffness_map(r, G, 1e4, singular="ignore")


@pytest.mark.process
def test_a_singular_row_in_a_worker_raises_in_the_caller():
    """The error of a worker process reaches the caller as the same exception (it carries extra
    constructor arguments, which plain pickling between processes would lose)."""
    r = robot("ur5")
    A = sample_theta(r, 300, seed=1)
    A[250, r.joint_names.index("wrist_2_joint")] = 0.0
    with pytest.raises(sp.SingularConfigurationError, match="row 250 of theta") as err:
        stiffness_map(r, A, r.nominal_stiffness, LOAD, singular="raise", workers=2,
                      chunk_size=64)
    assert err.value.limit == 1e8


@pytest.mark.parametrize("mapping", ["ct", "cct", "ect", "symmetric"])
def test_every_mapping_of_table_ii_is_the_single_api_row_by_row(mapping):
    """The map accepts the mappings of the core (options.MAPPINGS), with ECT's c and the
    symmetric term S shared by all rows, and gives cartesian_stiffness's K row by row."""
    r = robot("panda")
    A = sample_theta(r, 12, seed=4)
    rng = np.random.default_rng(0)
    B = rng.normal(size=(r.nv, r.nv))
    extra = {"ect": {"c": [0.01, 0.02, -0.01, 0.0, 0.1, 0.0]},
             "symmetric": {"S": 50.0 * (B @ B.T)}}.get(mapping, {})
    wm = stiffness_map(r, A, r.nominal_stiffness, LOAD, mapping=mapping, **extra)
    assert wm.mapping == mapping
    for i in np.flatnonzero(~wm.singular):
        ref = sp.cartesian_stiffness(r, wm.Q[i], r.nominal_stiffness, LOAD, mapping=mapping,
                                     **extra)
        np.testing.assert_allclose(wm.K[i], ref.K, rtol=0, atol=1e-9 * np.abs(ref.K).max())
    with pytest.raises(sp.InvalidInputError, match="c is required"):
        stiffness_map(r, A, 1e4, LOAD, mapping="ect")
    with pytest.raises(sp.InvalidInputError, match="mapping"):
        stiffness_map(r, A, 1e4, LOAD, mapping="vjm")


def test_an_evaluator_replaces_the_mapping():
    r = robot("ur5")
    with pytest.raises(sp.InvalidInputError, match="evaluator replaces the mapping"):
        stiffness_map(r, sample_theta(r, 3), 1e4, mapping="ct",
                      evaluator=sp.cartesian_stiffness_batch)


def test_the_map_is_frozen_and_its_summary_a_dict():
    import dataclasses

    r = robot("ur5")
    wm = stiffness_map(r, sample_theta(r, 10, seed=2), r.nominal_stiffness, LOAD)
    with pytest.raises(dataclasses.FrozenInstanceError):
        wm.K = None
    with pytest.raises(ValueError, match="read-only"):
        wm.K[0, 0, 0] = 1.0
    assert wm.k_theta.shape == (r.nv, r.nv)  # the matrix, as in every result
    s = wm.summary()
    assert isinstance(s, dict) and s["samples"] == 10
    assert set(s["worst_k_min"]) >= {"sample", "theta", "tip_position", "k_min"}


def test_the_csv_holds_the_exact_numbers():
    """17 significant digits (stiffness_pin.textio.CSV_FORMAT): reading the file back gives the
    map's float64 values exactly; mm and mrad are 1e3 times the SI values."""
    r = robot("ur5")
    wm = stiffness_map(r, sample_theta(r, 25, seed=6), r.nominal_stiffness, LOAD)
    lines = wm.csv_text().splitlines()
    names = lines[0].split(",")
    table = np.array([[float(x) for x in ln.split(",")] for ln in lines[1:]])
    col = {n: table[:, names.index(n)] for n in names}
    np.testing.assert_array_equal(table, wm.columns()[1])
    np.testing.assert_array_equal(col["k_min"], wm.k_min)
    np.testing.assert_array_equal(col["shoulder_pan_joint"], wm.theta[:, 0])
    np.testing.assert_array_equal(col["tip_z"], wm.tip_position[:, 2])
    np.testing.assert_allclose(col["deflection_mm"],
                               1000.0 * np.linalg.norm(wm.deflection[:, :3], axis=1),
                               rtol=1e-15)
    np.testing.assert_allclose(col["rotation_z_mrad"], 1000.0 * wm.deflection[:, 5], rtol=1e-15)


# -- issue 22 item 9: the statistics of stable samples, the floor and self-collision filters ---

def test_map_statistics_leave_out_the_unstable_samples_and_count_them():
    # a soft arm under a heavy load: most samples buckle (K_C indefinite). The count and the
    # statistics are recomputed here from K itself, the stable rows only.
    r = robot("ur5")
    wm = stiffness_map(r, sample_theta(r, 200, seed=3), 100.0, [0, 0, -400, 0, 0, 0])
    s = wm.summary()
    K = np.asarray(wm.K)
    sym_min = np.full(wm.n, np.nan)
    ok = ~wm.singular
    sym_min[ok] = np.linalg.eigvalsh(0.5 * (K[ok] + K[ok].transpose(0, 2, 1)))[:, 0]
    unstable = ok & (sym_min <= 0)
    stable = ok & ~unstable
    assert 0 < unstable.sum() < wm.n and s["not_positive_definite"] == int(unstable.sum())
    assert np.all(unstable[wm.k_min <= 0] | wm.singular[wm.k_min <= 0])  # k_min ≤ 0: unstable
    assert s["deflection_mm"]["max"] == pytest.approx(wm.deflection_mm[stable].max(), rel=1e-12)
    assert s["k_min"]["min"] == pytest.approx(wm.k_min[stable].min(), rel=1e-12)
    assert s["k_min"]["min"] > 0
    assert stable[s["worst_k_min"]["sample"]] and stable[s["worst_deflection"]["sample"]]
    # the streamed summary (the CLI's) agrees with the in-memory one
    stream = sp.workspace.iter_stiffness_map(r, sample_theta(r, 200, seed=3), 100.0,
                                             [0, 0, -400, 0, 0, 0])
    acc = sp.workspace.MapSummary(stream)
    for part in stream:
        acc.add(part)
    streamed = acc.summary()
    assert streamed["not_positive_definite"] == s["not_positive_definite"]
    assert streamed["worst_deflection"]["sample"] == s["worst_deflection"]["sample"]


def _ur5_pin():
    """The UR5 built by Pinocchio from its URDF, without stiffness_pin (the reference)."""
    from stiffness_pin.robot_catalog import example_robot_data_dir

    erd = example_robot_data_dir()
    urdf = erd / "ur_description" / "urdf" / "ur5_robot.urdf"
    model = pin.buildModelFromUrdf(str(urdf))
    geom = pin.buildGeomFromUrdf(model, str(urdf), pin.COLLISION,
                                 package_dirs=[str(erd.parent.parent)])
    geom.addAllCollisionPairs()
    pin.removeCollisionPairs(model, geom, str(erd / "ur_description" / "srdf" / "ur5.srdf"))
    return model, geom


def test_floor_and_collision_filters_count_on_a_ur5_map(capsys):
    r = robot("ur5")
    theta = sample_theta(r, 300, seed=0)
    model, geom = _ur5_pin()
    data, gdata = model.createData(), pin.GeometryData(geom)
    low, hit = [], []
    for q in theta:  # revolute joints with limits: q = theta; the base link on z = 0 is kept
        pin.framesForwardKinematics(model, data, q)
        low.append(min(data.oMf[i].translation[2] for i, f in enumerate(model.frames)
                       if f.type == pin.FrameType.BODY) < 0.0)
        hit.append(pin.computeCollisions(model, data, geom, gdata, q, True))
    low, hit = np.array(low), np.array(hit)
    assert 0 < low.sum() < 300 and 0 < (hit & ~low).sum()
    np.testing.assert_array_equal(sp.workspace.below_floor(r, theta, 0.0), low)
    np.testing.assert_array_equal(sp.workspace.self_colliding(r, theta), hit)
    assert sp.workspace.collision_pairs_source(r).endswith("ur5.srdf")
    # the command: the same counts in the JSON summary and the table, the rest mapped
    import json

    assert main(["map", "ur5", "-n", "300", "--floor", "0", "--collision",
                 "--format", "json"]) == 0
    f = json.loads(capsys.readouterr().out)["summary"]
    assert f["filters"] == {"drawn": 300, "floor": 0.0, "below_floor": int(low.sum()),
                            "collision": True, "self_colliding": int((hit & ~low).sum()),
                            "collision_pairs": sp.workspace.collision_pairs_source(r)}
    assert f["samples"] == int((~low & ~hit).sum())
    assert main(["map", "ur5", "-n", "300", "--floor", "0", "--collision"]) == 0
    out = capsys.readouterr().out
    assert (f"dropped      {low.sum()} below the floor z = 0 m; {(hit & ~low).sum()} "
            f"self-colliding (pairs: SRDF ur5.srdf): {f['samples']} of 300 mapped") in out
    assert main(["map", "ur5", "-n", "5", "--floor", "9"]) == 2
    assert "every one of the 5 configurations was dropped" in capsys.readouterr().err


def test_collision_pairs_without_an_srdf_leave_out_the_adjacent_links(tmp_path):
    # two boxes on a revolute joint, touching at the joint: adjacent, so never a collision;
    # a third link two joints away that reaches back into the first one is one
    box = '<collision><geometry><box size="0.1 0.1 1"/></geometry>' \
          '<origin xyz="0 0 0.5"/></collision>'
    urdf = f"""<robot name="bars">
  <link name="base">{box}</link><link name="a">{box}</link><link name="b">{box}</link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="a"/>
    <origin xyz="0 0 1"/><axis xyz="1 0 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <joint name="j2" type="revolute"><parent link="a"/><child link="b"/>
    <origin xyz="0 0 0.6"/><axis xyz="1 0 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
</robot>"""
    path = tmp_path / "urdf" / "bars.urdf"
    path.parent.mkdir()
    path.write_text(urdf)
    r = sp.load_robot(path, tip="b")
    assert sp.workspace.collision_pairs_source(r) == "adjacent links"
    # straight: only adjacent links touch; folded back (j2 = 3.1 rad) b reaches into base
    assert list(sp.workspace.self_colliding(r, [[0.0, 0.0], [0.0, 3.1]])) == [False, True]


def test_a_part_of_a_robot_takes_the_whole_robots_srdf():
    # talos_left_arm.urdf has no talos_left_arm.srdf: its package's talos.srdf names its pairs
    # (without it q0 itself was "self-colliding": arm_left_5 against arm_left_7, adjacent in the
    # SRDF's sense though two joints apart)
    r = sp.load_robot("erd:talos/talos_left_arm", tip="gripper_left_base_link")
    assert sp.workspace.collision_pairs_source(r).endswith("talos_data/srdf/talos.srdf")
    assert not sp.workspace.self_colliding(r, r.theta_from_configuration(r.q0)[None])[0]
