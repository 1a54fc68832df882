"""``stiffness-pin info ROBOT``: joints, limits, tip, sizes and the default configuration.

A branched tree without ``--tip`` (a humanoid, a quadruped, a hand, a dual arm) is described as a
whole: every movable joint with its limits, and the leaf links as candidate tips with the number
of movable joints on each chain from the root, with the command that analyses one.
"""

from __future__ import annotations

import argparse
import shlex
from typing import TYPE_CHECKING

import numpy as np

from ..arguments import (
    add_format_argument,
    add_robot_arguments,
    angular_coordinates,
    robot_from_args,
)
from ..errors import UsageError
from ..output import format_vector, print_json

# The numerical modules are imported inside the functions that use them, for start-up
# time: registering the parser (stiffness-pin --help) imports no Pinocchio or scipy.
if TYPE_CHECKING:
    from ...robot import RobotTree

#: the example joint stiffness (N·m/rad or N/m) of the suggested analyze command of a tree
EXAMPLE_STIFFNESS = "1e4"


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "info", help="describe a robot: joints, limits, tip, nq/nv, default configuration",
        description="Describe ROBOT (a built-in name or a URDF path) as the analysis sees it: the "
        "movable joints on the chain to the tip (name, type, limits), the locked joints, nq/nv, "
        "the default configuration q0, the nominal joint stiffness and the tip placement at q0. "
        "A branched tree without --tip is described whole: every movable joint, and the leaf "
        "links as candidate tips with the movable joints on their chains.")
    add_robot_arguments(p)
    p.add_argument("--degrees", action="store_true", help="show angles in degrees")
    add_format_argument(p)
    p.set_defaults(func=run)


def joint_kind(pin_type: str) -> str:
    """``revolute``, ``continuous`` or ``prismatic`` from a Pinocchio joint short name."""
    t = pin_type.removeprefix("JointModel")
    if t.startswith("RUB"):
        return "continuous"
    if t.startswith("P") and not t.startswith("Planar"):
        return "prismatic"
    if t.startswith("R"):
        return "revolute"
    return t.lower()


def describe(robot, tree: RobotTree | None = None) -> dict:
    """The JSON object of ``info`` (SI units: rad for angles, m for displacements).

    With ``tree``, also ``root`` and ``candidate_tips`` (``name``, ``movable_joints``).
    """
    angular = angular_coordinates(robot)
    angles = robot.theta_from_configuration(robot.q0)
    M = robot.tip_placement(robot.q0)
    joints = []
    for j in robot.joints:
        k = j.idx_v
        joints.append({
            "name": j.name, "kind": joint_kind(j.type), "type": j.type,
            "nq": j.nq, "nv": j.nv, "idx_v": j.idx_v,
            "lower": j.lower if np.isfinite(j.lower) else None,
            "upper": j.upper if np.isfinite(j.upper) else None,
            "unit": "rad" if angular[k] else "m", "q0": float(angles[k]),
            "limit_note": j.limit_note or None,
        })
    nominal = robot.nominal_stiffness
    return {
        "robot": robot.name, "source": robot.source, "tip": robot.tip,
        "nq": robot.nq, "nv": robot.nv, "default_space": robot.default_space,
        "joints": joints, "locked": robot.locked, "q0": robot.q0, "theta0": angles,
        "q0_source": getattr(robot, "q0_source", "neutral"),
        "nominal_stiffness": None if nominal is None else nominal,
        "nominal_stiffness_units": "N·m/rad (revolute), N/m (prismatic)",
        "tip_position_q0": M.translation, "tip_rotation_q0": M.rotation,
        "units": {"angles": "rad", "displacements": "m", "position": "m"},
        "root": None if tree is None else tree.root,
        "candidate_tips": [] if tree is None else [
            {"name": name, "movable_joints": n} for name, n in tree.candidate_tips.items()],
    }


def describe_tree(tree: RobotTree) -> dict:
    """The JSON object of ``info`` for a branched tree: the whole model, ``tip`` is ``null``."""
    whole = tree.whole_robot()
    info = describe(whole, tree)
    info.update(tip=None, tip_position_q0=None, tip_rotation_q0=None)
    return info


def run(args: argparse.Namespace) -> int:
    from ...robot import load_tree
    tree = load_tree(args.robot)
    if args.tip is None and tree.tip is None:
        return _run_tree(args, tree)
    robot = robot_from_args(args)
    info = describe(robot, tree)
    if args.format == "json":
        print_json(info)
        return 0
    print(f"robot   {robot.name}  ({robot.source})")
    print(f"tip     {robot.tip}   nq = {robot.nq}, nv = {robot.nv}, "
          f"default space {robot.default_space}")
    if robot.locked:
        print("locked  " + ", ".join(f"{k} = {v:g}" for k, v in robot.locked.items()))
    print()
    _print_joints(info, args.degrees)
    print()
    for j in info["joints"]:
        if j["limit_note"]:
            print(f"  note: {j['name']}: {j['limit_note']}")
    print(f"q0 (configuration, nq)    {format_vector(robot.q0)} ({info['q0_source']})")
    nominal = robot.nominal_stiffness
    print("nominal joint stiffness   "
          + ("none (pass --joint-stiffness to analyze)" if nominal is None
             else f"{format_vector(nominal)} N·m/rad (the catalog value, not an identified "
             "stiffness)"))
    print(f"tip position at q0        {format_vector(info['tip_position_q0'])} m")
    return 0


def analyze_command(robot_arg: str, tip: str, movable_joints: int) -> str:
    """The command line that analyses ``tip`` of a tree given as ``robot_arg``.

    A chain of 3 to 5 joints cannot have a finite stiffness in all six directions of SE(3): the
    command asks for the translation space.
    """
    space = " --space translation" if 3 <= movable_joints < 6 else ""
    return (f"stiffness-pin analyze {shlex.quote(robot_arg)} --tip {shlex.quote(tip)} "
            f"--joint-stiffness {EXAMPLE_STIFFNESS}{space}")


def _run_tree(args: argparse.Namespace, tree: RobotTree) -> int:
    """``info`` of a branched tree without ``--tip``: the whole model and its candidate tips."""
    if args.lock:
        raise UsageError(f"info: --lock applies to the chain to a tip: give --tip too "
                         f"({tree.name} is a branched tree)")
    info = describe_tree(tree)
    if args.format == "json":
        print_json(info)
        return 0
    tips = tree.candidate_tips
    print(f"robot   {tree.name}  ({tree.source})")
    print(f"tree    root {tree.root}, {len(info['joints'])} movable joints (nq = {info['nq']}, "
          f"nv = {info['nv']}), branched: {len(tips)} candidate tips, no --tip given")
    print()
    _print_joints(info, args.degrees)
    print("q0 above: the neutral configuration (the default q0 of a chain is chosen with its tip)")
    print()
    print("candidate tips (leaf links) and the movable joints on their chains from the root:")
    width = max(len(name) for name in tips)
    for name, n in tips.items():
        print(f"  {name:<{width}}  {n}")
    best, joints = tree.suggested_tip
    print()
    print("analyse one (the arm's flange or gripper frame, finger joints off the chain and "
          "locked; any link can be the tip; the joint stiffness here is an example value):")
    print(f"  {analyze_command(args.robot, best, joints)}")
    print(f"  stiffness-pin info {shlex.quote(args.robot)} --tip {shlex.quote(best)}")
    return 0


def _print_joints(info: dict, degrees: bool) -> None:
    """The joint table of ``info``: name, type, limits and q0 (angles in deg with ``degrees``)."""
    scale = np.rad2deg(1.0) if degrees else 1.0
    unit = "deg" if degrees else "rad"
    w = max([28] + [len(j["name"]) for j in info["joints"]])
    print(f"  {'#':>2}  {'joint':<{w}} {'type':<12} {'lower':>10} {'upper':>10} {'q0':>10}  unit")
    for i, j in enumerate(info["joints"]):
        s = scale if j["unit"] == "rad" else 1.0
        lower = "-inf" if j["lower"] is None else f"{j['lower'] * s:.4g}"
        upper = "inf" if j["upper"] is None else f"{j['upper'] * s:.4g}"
        u = unit if j["unit"] == "rad" else "m"
        print(f"  {i:>2}  {j['name']:<{w}} {j['kind']:<12} {lower:>10} "
              f"{upper:>10} {j['q0'] * s:>10.4g}  {u}")
