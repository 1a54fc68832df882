"""Bad input to the public API: a ValueError subclass naming the parameter and the expectation."""

from __future__ import annotations

import numpy as np
import pytest
from support import robot

import stiffness_pin as sp


@pytest.fixture(scope="module")
def ur5():
    return robot("ur5")


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"q": np.zeros(5)}, r"q must be a configuration vector of length nq=6 .* got shape \(5,\)"),
    ({"q": np.full(6, np.nan)}, "q must contain only finite numbers"),
    ({"q": ["a"] * 6}, "q must be numeric"),
    ({"k_theta": np.ones(5)}, r"k_theta must be a scalar, a vector of length 6 or a \(6, 6\)"),
    ({"k_theta": np.ones((6, 5))}, r"got shape \(6, 5\)"),
    ({"k_theta": "stiff"}, "k_theta must be numeric"),
    ({"k_theta": np.diag([np.inf] * 6)}, "k_theta must contain only finite"),
    ({"wrench": np.ones(5)}, r"wrench must be a vector of length 6; got shape \(5,\)"),
    ({"wrench": [1, 2, 3, 4, 5, np.nan]}, "wrench must contain only finite"),
    ({"mapping": "cctx"}, "mapping must be one of 'ct', 'cct', 'ect', 'symmetric'; got 'cctx'"),
    ({"frame": "tool"}, "frame must be one of 'body', 'spatial', 'world_aligned'; got 'tool'"),
    ({"space": "so3"}, "space must be one of 'se3', 'translation', 'planar', 'planar_xz', "
                       "'planar_yz'; got 'so3'"),
    ({"mapping": "ect"}, "c is required for mapping 'ect': a vector of length 6"),
    ({"mapping": "ect", "c": np.ones(3)}, r"c must be a vector of length 6; got shape \(3,\)"),
    ({"mapping": "symmetric"}, r"S is required for mapping 'symmetric': a \(6, 6\) matrix"),
    ({"mapping": "symmetric", "S": np.ones((5, 5))}, r"S must be a \(6, 6\) matrix"),
    ({"singular": "ignore"}, "singular must be one of 'raise', 'pinv', 'mask'; got 'ignore'"),
    ({"wrench_frame": "tool"}, "wrench_frame must be one of 'body', 'spatial', 'world_aligned'; "
                               "got 'tool'"),
    ({"space": "translation", "wrench": np.ones(3), "wrench_frame": "body"},
     "wrench_frame must be 'world_aligned' on space 'translation'"),
    ({"gravity": "no"}, "gravity must be True or False; got 'no'"),
    ({"gravity": 1}, "gravity must be True or False; got 1"),
    ({"space": "translation", "wrench": np.ones(6)}, "wrench must be a vector of length 3"),
    # max_condition: a real number >= 1 (issue 16: 0.5, −1, NaN and "x" used to give a spurious
    # singular error or a TypeError)
    ({"max_condition": 0.5}, "max_condition must be a number >= 1; got 0.5"),
    ({"max_condition": -1}, "max_condition must be a number >= 1; got -1"),
    ({"max_condition": float("nan")}, "max_condition must be a number >= 1; got nan"),
    ({"max_condition": "x"}, "max_condition must be a number >= 1; got 'x'"),
    ({"max_condition": True}, "max_condition must be a number >= 1; got True"),
])
def test_cartesian_stiffness_rejects_bad_input(ur5, kwargs, message):
    args = {"q": ur5.q0, "k_theta": 1e4, "wrench": np.zeros(6)}
    args.update(kwargs)
    q, k, w = args.pop("q"), args.pop("k_theta"), args.pop("wrench")
    with pytest.raises(sp.InvalidInputError, match=message) as info:
        sp.cartesian_stiffness(ur5, q, k, w, **args)
    assert isinstance(info.value, ValueError)


def test_other_functions_validate_too(ur5):
    with pytest.raises(sp.InvalidInputError, match="frame must be one of"):
        sp.jacobian(ur5, ur5.q0, frame="LOCAL")
    with pytest.raises(sp.InvalidInputError, match="q must be a configuration vector"):
        sp.kinematics.jacobian_derivative(ur5, np.zeros(7))
    with pytest.raises(sp.InvalidInputError, match="wrench must be a vector of length 6"):
        sp.geometric_stiffness(ur5, ur5.q0, np.zeros(3))
    with pytest.raises(sp.InvalidInputError, match=r"k_cart must be a \(6, 6\) matrix"):
        sp.joint_stiffness(ur5, ur5.q0, np.eye(3))
    res = sp.cartesian_stiffness(ur5, ur5.q0, 1e4)
    with pytest.raises(sp.InvalidInputError, match="wrench must be a vector of length 6"):
        sp.deflection(res, np.zeros(2))
    with pytest.raises(sp.InvalidInputError, match="wrench must be a vector of length 6"):
        sp.properties.skew_identity(np.zeros(4))
    with pytest.raises(sp.InvalidInputError, match=r"K must be a \(6, 6\) matrix"):
        sp.skew_residual(np.eye(3), np.zeros(6))
    with pytest.raises(sp.InvalidInputError, match="theta must be a vector of length nv=6"):
        ur5.configuration_from_theta(np.zeros(3))


def _mappings(robot):
    """The single, batched and workspace mappings at q0, taking max_condition; each returns
    its compliance (the quantity computed last)."""
    Q = robot.q0[None]
    return (lambda v: sp.cartesian_stiffness(robot, robot.q0, 1e4, max_condition=v).compliance,
            lambda v: sp.cartesian_stiffness_batch(robot, Q, 1e4, max_condition=v).compliance,
            lambda v: sp.stiffness_map(robot, Q, 1e4, max_condition=v).deflection)


@pytest.mark.parametrize("bad", [0.5, -1, float("nan"), "x", True])
def test_max_condition_is_validated_alike(ur5, bad):
    """The same values are refused with the same message everywhere."""
    for call in _mappings(ur5):
        with pytest.raises(sp.InvalidInputError, match="max_condition must be a number >= 1"):
            call(bad)


def test_max_condition_one_is_a_valid_limit(ur5):
    """1 is accepted as a value, and then refuses every J but an orthogonal one (cond(J(q0))
    of the UR5 catalog pose is 8.6)."""
    with pytest.raises(sp.SingularConfigurationError, match=r"max_condition=1\)"):
        sp.cartesian_stiffness(ur5, ur5.q0, 1e4, max_condition=1)


def test_max_condition_inf_means_no_limit(ur5):
    for call in _mappings(ur5):
        assert np.all(np.isfinite(call(float("inf"))))


#: one bad input of each kind and the one message every entry point gives for it
_BAD_KINDS = [
    ({"wrench": np.ones(5)}, r"wrench must be a vector of length 6"),
    ({"wrench": [1, 2, 3, 4, 5, np.nan]}, "wrench must contain only finite numbers"),
    ({"wrench_frame": "tool"}, "wrench_frame must be one of 'body', 'spatial', 'world_aligned'"),
    ({"frame": "tool"}, "frame must be one of 'body', 'spatial', 'world_aligned'"),
    ({"space": "so3"}, "space must be one of 'se3'"),
    ({"mapping": "cctx"}, "mapping must be one of 'ct', 'cct', 'ect', 'symmetric'"),
    ({"singular": "ignore"}, "singular must be one of 'raise', 'pinv', 'mask'"),
    ({"max_condition": "x"}, "max_condition must be a number >= 1"),
    ({"q": np.full(6, np.nan)}, "must contain only finite numbers"),
]


def _entry_points(robot):
    """Each public entry point of the core mappings as ``call(q, wrench, **options)``, with the
    options it takes."""
    K = 1e5 * np.eye(6)
    all_options = {"wrench_frame", "frame", "space", "mapping", "singular", "max_condition"}
    return {
        "cartesian_stiffness": (lambda q, w, **o: sp.cartesian_stiffness(robot, q, 1e4, w, **o),
                                all_options),
        "cartesian_stiffness_batch": (
            lambda q, w, **o: sp.cartesian_stiffness_batch(robot, np.atleast_2d(q), 1e4, w, **o),
            all_options),
        "joint_stiffness": (lambda q, w, **o: sp.joint_stiffness(robot, q, K, w, **o),
                            all_options),
        "geometric_stiffness": (lambda q, w, **o: sp.geometric_stiffness(robot, q, w, **o),
                                {"wrench_frame", "frame", "space"}),
    }


@pytest.mark.parametrize(("kwargs", "message"), _BAD_KINDS)
def test_every_entry_point_gives_one_message_per_kind(ur5, kwargs, message):
    """Issue 20 item 3: the same validation of shapes, finiteness and option names at every
    entry point, with one message per kind."""
    for name, (call, options) in _entry_points(ur5).items():
        args = {"q": ur5.q0, "wrench": np.ones(6)}
        args.update(kwargs)
        q, w = args.pop("q"), args.pop("wrench")
        if set(args) - options:
            continue
        with pytest.raises(sp.InvalidInputError, match=message):
            call(q, w, **args)
        if name == "cartesian_stiffness":
            res = sp.cartesian_stiffness(ur5, ur5.q0, 1e4)
            if "wrench" in kwargs or "wrench_frame" in kwargs:
                with pytest.raises(sp.InvalidInputError, match=message):
                    sp.deflection(res, w, **{k: v for k, v in args.items()
                                             if k == "wrench_frame"})
