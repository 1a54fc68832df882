"""``stiffness-pin path ROBOT POSES.csv``: stiffness, posture and deflection along a tool path.

The poses file (:mod:`stiffness_pin.taskspace.table`: ``x,y,z,qx,qy,qz,qw`` or
``x,y,z,roll,pitch,yaw``, world frame) and one force for all points (``--force``) or one per
point (``--forces``) go to :func:`stiffness_pin.taskspace.path_stiffness`: the three strategies
(fixed φ = 0, pointwise best, planned by dynamic programming) side by side, and with
``--compensate`` the compensated commands. ``-o`` writes the CSV and ``--plot`` the figure, both
atomically and only when the study succeeds.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from ..arguments import (
    add_robot_arguments,
    number_type,
    parse_integer,
    parse_joint_stiffness,
    read_input_file,
    robot_from_args,
)
from ..errors import UsageError
from ..output import atomic_write, check_output_path, check_plot_path, json_text
from ..progress import Progress
from .pose import add_task_arguments, describe, parse_force, task_options

#: paths at least this long draw a progress line (on a terminal)
PROGRESS_POINTS = 20


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "path", help="stiffness along a tool path: three posture strategies, compensation",
        description="For every pose of POSES.csv (a header, then x,y,z,qx,qy,qz,qw or "
        "x,y,z,roll,pitch,yaw per row; m, rad, world frame, for the tip frame or --tcp): solve "
        "the inverse kinematics per rotation about --free-axis and per IK branch (warm-started "
        "along the path), the compliance along the force c (m/N), then choose the rotation "
        "three ways: fixed (phi = 0), pointwise best (smallest c) and planned (dynamic "
        "programme on sum c + lambda sum |dq|^2, one branch); per point the deflection of the "
        "loaded equilibrium. --compensate: the commands whose loaded pose is the target.",
        epilog="Example: stiffness-pin path ur5 poses.csv --tcp 0,0,0.1,0,1.5707963,0 "
        "--force 0,-200,-100 --free-axis z -o path.csv --plot path.png")
    add_robot_arguments(p)
    p.add_argument("poses", metavar="POSES.csv", help="the tool poses, one per row")
    load = p.add_mutually_exclusive_group()
    load.add_argument("--force", metavar="FX,FY,FZ",
                      help="one force on the tool for every point (N, world axes)")
    load.add_argument("--forces", metavar="FORCES.csv",
                      help="one force per point: a header fx,fy,fz then one row per pose")
    p.add_argument("--smoothness", type=number_type("--smoothness", lo=0), default=None,
                   metavar="LAMBDA", help="λ of the programme (m/N per rad²; default: the "
                   "median index of the states, per rad²)")
    p.add_argument("--branch", default=None, metavar="B|any",
                   help="IK branch (index at the first point; default: the best planned one), "
                   "or 'any' to let the posture switch branches")
    p.add_argument("--compensate", action="store_true",
                   help="also the compensated commands of the planned path")
    p.add_argument("-o", "--output", metavar="OUT.csv", help="write one row per point")
    p.add_argument("--plot", metavar="OUT.png",
                   help="figure: the deflection along the path and the chosen φ")
    p.add_argument("--quiet", action="store_true", help="no progress line")
    add_task_arguments(p)
    p.set_defaults(func=run)


def _branch(text: str | None):
    if text is None or text == "any":
        return text
    return parse_integer(text, "--branch", lo=0)


def _loads(args: argparse.Namespace, points: int) -> np.ndarray:
    from ...taskspace import read_forces

    if args.forces is not None:
        return read_forces(read_input_file(Path(args.forces), "--forces"), points,
                           source=args.forces)
    return parse_force(args.force, "--force (or --forces)")


def run(args: argparse.Namespace) -> int:
    from ...taskspace import path_stiffness, read_poses

    csv_path = None if args.output is None else check_output_path(args.output, "--output")
    plot_path = None if args.plot is None else check_plot_path(args.plot)
    branch = _branch(args.branch)
    if args.force is None and args.forces is None:
        raise UsageError("give --force FX,FY,FZ (one force for all points) or --forces "
                         "FORCES.csv (one per point)")
    poses = read_poses(read_input_file(Path(args.poses), "POSES.csv"), source=args.poses)
    wrench = _loads(args, poses.shape[0])
    robot = robot_from_args(args)
    Kt, k_label = parse_joint_stiffness(robot, args.joint_stiffness)
    progress = Progress(poses.shape[0], f"path {robot.name}", quiet=args.quiet,
                        min_total=PROGRESS_POINTS)
    try:
        result = path_stiffness(robot, poses, Kt, wrench, free_axis=args.free_axis,
                                samples=args.samples, smoothness=args.smoothness,
                                branch=branch, compensate=args.compensate,
                                progress=progress.update, **task_options(args, robot))
    finally:
        progress.close()
    _write(result, robot, csv_path, plot_path)
    report = {"command": "path", **describe(robot, k_label), "poses": args.poses,
              "summary": result.summary(), "points": result.points(),
              "csv": None if csv_path is None else str(csv_path),
              "plot": None if plot_path is None else str(plot_path)}
    if args.format == "json":
        sys.stdout.write(json_text(report))
    else:
        _print(report)
    return 0


def _write(result, robot, csv_path, plot_path) -> None:
    from ...taskspace.table import path_csv

    if csv_path is not None:
        text = path_csv(result, robot.joint_names)
        atomic_write(csv_path, lambda p: p.write_text(text, encoding="utf-8"))
    if plot_path is not None:
        from ...taskspace import plot_path as draw

        atomic_write(plot_path, lambda p: draw(result, p, title=f"{robot.name}: deflection "
                                                              "along the path"))


def _print(r: dict) -> None:
    s = r["summary"]
    branch = "switching allowed" if s["branch"] == -1 else f"branch {s['branch']} of " \
        f"{s['branches']}"
    print(f"path         {r['robot']}, tip {r['tip']}: {s['points']} points, free axis "
          f"{s['free_axis'] or 'none'} ({s['samples']} rotations), {branch}")
    print(f"programme    sum c + λ sum |dq|², λ = {s['smoothness']:.4g} m/N/rad²; "
          f"{s['infeasible_states']} infeasible states")
    print()
    print(f"  {'strategy':<10} {'max defl (mm)':>13} {'mean defl (mm)':>14} "
          f"{'max joint step (rad)':>20} {'sum c (m/N)':>12}")
    for name, st in s["strategies"].items():
        if not st["feasible"]:
            print(f"  {name:<10} {'infeasible (φ = 0 out of reach somewhere)':>40}")
            continue
        print(f"  {name:<10} {1e3 * st['max_deflection']:>13.4g} "
              f"{1e3 * st['mean_deflection']:>14.4g} {st['max_joint_step']:>20.4g} "
              f"{st['sum_compliance']:>12.4g}")
    if "compensation" in s:
        c = s["compensation"]
        print()
        worst = max(c["max_residual_translation"], c["max_residual_rotation"])
        print(f"compensated  at most {c['max_iterations']} iterations; residual "
              f"{'below 1e-8' if worst < 1e-8 else f'{worst:.2g}'} m and rad")
    files = [x for x in (r["csv"], r["plot"]) if x]
    print()
    print("wrote " + ", ".join(files) if files else "no file written (-o OUT.csv, --plot "
          "OUT.png)")
