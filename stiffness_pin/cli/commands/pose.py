"""``stiffness-pin pose ROBOT --xyz X,Y,Z --rpy R,P,Y``: the stiffness at a tool pose.

Every inverse-kinematics solution of the pose (and, with ``--free-axis``, every rotation of the
tool about that axis on a grid of ``--samples``) with its compliance along the force ``c = fᵀ C_tt
f / |f|²`` (m/N) and the deflection of the loaded equilibrium, best first
(:func:`stiffness_pin.taskspace.pose_stiffness`). The options shared with ``path`` are registered
here (:func:`add_task_arguments`).
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

from ...taskspace.options import FREE_AXES, SAMPLES
from ..arguments import (
    add_format_argument,
    add_joint_stiffness_argument,
    add_robot_arguments,
    integer_type,
    parse_floats,
    parse_joint_stiffness,
    parse_max_condition,
    robot_from_args,
)
from ..errors import UsageError
from ..output import JSON_ORDER, json_text

#: the most rotations on the grid of a free axis
MAX_SAMPLES = 3600


def add_task_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``pose`` and ``path``: the joint stiffness, the free axis and its grid,
    flexible links, weights, the condition limit, the output format."""
    add_joint_stiffness_argument(parser)
    parser.add_argument("--free-axis", choices=FREE_AXES, default=None,
                        help="a tool axis about which the target may turn (the spindle: z); the "
                        "rotation φ is chosen on a grid of --samples values")
    parser.add_argument("--samples", type=integer_type("--samples", 1, MAX_SAMPLES + 1),
                        default=SAMPLES, metavar="M",
                        help=f"rotations about the free axis, 2π j/M from 0 (default {SAMPLES})")
    parser.add_argument("--links", metavar="FILE",
                        help="flexible links: a JSON file as for analyze --links")
    parser.add_argument("--gravity", action="store_true",
                        help="count the link weights (URDF inertias) in the index and the "
                        "deflection")
    parser.add_argument("--max-condition", type=parse_max_condition, default=1e8, metavar="X",
                        help="drop candidates whose Jacobian is more ill-conditioned (default "
                        "1e8; inf: no limit)")
    add_format_argument(parser)


def task_options(args: argparse.Namespace, robot) -> dict:
    """``links``, ``gravity`` and ``max_condition`` of the API from the options."""
    links = None
    if args.links is not None:
        from ..links import flexible_options

        args.passive = None
        links = flexible_options(args, robot).links or None
    return {"links": links, "gravity": bool(args.gravity), "max_condition": args.max_condition}


def parse_force(text: str | None, option: str = "--force") -> np.ndarray:
    """``--force FX,FY,FZ`` (N, world axes, on the tool) or a wrench of 6 values."""
    if text is None:
        raise UsageError(f"{option} is required: the index c = fᵀ C_tt f / |f|² is along the "
                         "force on the tool (FX,FY,FZ in N, world axes)")
    values = parse_floats(text, option)
    if values.size not in (3, 6):
        raise UsageError(f"{option}: expected FX,FY,FZ (or FX,FY,FZ,MX,MY,MZ), got "
                         f"{values.size} values")
    if not np.linalg.norm(values[:3]) > 0:
        raise UsageError(f"{option}: the force is zero (the index needs a direction)")
    return values


def describe(robot, k_label: str) -> dict:
    """The robot's part of the JSON of ``pose`` and ``path``."""
    return {"robot": robot.name, "source": robot.source, "tip": robot.tip,
            "joint_names": robot.joint_names, "locked": robot.locked,
            "joint_stiffness_source": k_label, "order": JSON_ORDER, "wrench_frame":
            "world_aligned", "load": "a force on the tool in world axes (a dead load)"}


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "pose", help="stiffness at a tool pose: every IK solution, the best posture",
        description="Solve the inverse kinematics of a tool pose (every branch, and every "
        "rotation about --free-axis), and report for each solution the compliance along the "
        "force c = f^T C_tt f / |f|^2 (m/N, the force-only translational compliance in world "
        "axes), the deflection of the loaded equilibrium (m, world axes) and cond(J); best "
        "first (smallest c, ties by the distance to the joint limits).",
        epilog="Example: stiffness-pin pose ur5 --tcp 0,0,0.1,0,1.5707963,0 --xyz 0.5,0.1,0.3 "
        "--rpy 0,1.5707963,0 --force 0,-200,-100 --free-axis z")
    add_robot_arguments(p)
    p.add_argument("--xyz", required=True, metavar="X,Y,Z",
                   help="tool position (m, world frame)")
    p.add_argument("--rpy", required=True, metavar="R,P,Y",
                   help="tool orientation roll,pitch,yaw (rad; URDF rpy, world frame)")
    p.add_argument("--degrees", action="store_true", help="--rpy in degrees")
    p.add_argument("--force", metavar="FX,FY,FZ",
                   help="force on the tool (N, world axes; a dead load at the tool point)")
    add_task_arguments(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import pinocchio as pin

    from ...taskspace import pose_stiffness

    xyz = parse_floats(args.xyz, "--xyz", 3)
    rpy = parse_floats(args.rpy, "--rpy", 3)
    if args.degrees:
        rpy = np.deg2rad(rpy)
    force = parse_force(args.force)
    robot = robot_from_args(args)
    Kt, k_label = parse_joint_stiffness(robot, args.joint_stiffness)
    M = np.eye(4)
    M[:3, :3], M[:3, 3] = pin.rpy.rpyToMatrix(*rpy), xyz
    result = pose_stiffness(robot, M, Kt, force, free_axis=args.free_axis,
                            samples=args.samples, **task_options(args, robot))
    report = {"command": "pose", **describe(robot, k_label), **result.summary()}
    if args.format == "json":
        sys.stdout.write(json_text(report))
    else:
        _print(report, robot)
    return 0


def _print(r: dict, robot) -> None:
    f = np.asarray(r["wrench"][:3])
    print(f"pose         {r['robot']}, tip {r['tip']}: {len(r['solutions'])} solutions "
          f"({r['infeasible']} dropped: joint limits, max_condition)")
    print(f"force        {np.round(f, 6).tolist()} N (world axes), free axis "
          f"{r['free_axis'] or 'none'}" + (f", {r['samples']} rotations" if r["free_axis"]
                                            else ""))
    print()
    print(f"  {'#':>3} {'phi (deg)':>9} {'c (m/N)':>11} {'k (N/um)':>9} {'defl (mm)':>9} "
          f"{'cond(J)':>9} {'margin':>7}  q (rad)")
    for i, s in enumerate(r["solutions"]):
        print(f"  {i:>3} {np.degrees(s['phi']):>9.1f} {s['compliance_along_force']:>11.4g} "
              f"{1e-6 / s['compliance_along_force']:>9.4g} {1e3 * s['deflection_norm']:>9.4g} "
              f"{s['condition_number']:>9.3g} {s['joint_limit_margin']:>7.3f}  "
              + ", ".join(f"{x:.4f}" for x in s["q"]))
    print()
    print("best: solution 0 (smallest compliance along the force)")
