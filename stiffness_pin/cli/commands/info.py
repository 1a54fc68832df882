"""``stiffness-pin info ROBOT``: joints, limits, tip, sizes and the default configuration."""

from __future__ import annotations

import argparse

import numpy as np

from ..arguments import (
    add_format_argument,
    add_robot_arguments,
    angular_coordinates,
    robot_from_args,
)
from ..output import format_vector, print_json


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "info", help="describe a robot: joints, limits, tip, nq/nv, default configuration",
        description="Describe ROBOT (a built-in name or a URDF path) as the analysis sees it: the "
        "movable joints on the chain to the tip (name, type, limits), the locked joints, nq/nv, "
        "the default configuration q0, the nominal joint stiffness and the tip placement at q0.")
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


def describe(robot) -> dict:
    """The JSON object of ``info`` (SI units: rad for angles, m for displacements)."""
    angular = angular_coordinates(robot)
    angles = robot.angles_from_configuration(robot.q0)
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
        })
    nominal = robot.nominal_stiffness
    return {
        "robot": robot.name, "source": robot.source, "tip": robot.tip,
        "nq": robot.nq, "nv": robot.nv, "default_space": robot.default_space,
        "joints": joints, "locked": robot.locked, "q0": robot.q0, "q0_angles": angles,
        "nominal_stiffness": None if nominal is None else nominal,
        "nominal_stiffness_units": "N·m/rad (revolute), N/m (prismatic)",
        "tip_position_q0": M.translation, "tip_rotation_q0": M.rotation,
        "units": {"angles": "rad", "displacements": "m", "position": "m"},
    }


def run(args: argparse.Namespace) -> int:
    robot = robot_from_args(args)
    info = describe(robot)
    if args.format == "json":
        print_json(info)
        return 0
    scale = np.where(angular_coordinates(robot), np.rad2deg(1.0) if args.degrees else 1.0, 1.0)
    unit = "deg" if args.degrees else "rad"
    print(f"robot   {robot.name}  ({robot.source})")
    print(f"tip     {robot.tip}   nq = {robot.nq}, nv = {robot.nv}, "
          f"default space {robot.default_space}")
    if robot.locked:
        print("locked  " + ", ".join(f"{k} = {v:g}" for k, v in robot.locked.items()))
    print()
    head = f"  {'#':>2}  {'joint':<28} {'type':<12} {'lower':>10} {'upper':>10} {'q0':>10}  unit"
    print(head)
    for i, j in enumerate(info["joints"]):
        s = scale[j["idx_v"]]
        lower = "-inf" if j["lower"] is None else f"{j['lower'] * s:.4g}"
        upper = "inf" if j["upper"] is None else f"{j['upper'] * s:.4g}"
        u = unit if j["unit"] == "rad" else "m"
        print(f"  {i:>2}  {j['name']:<28} {j['kind']:<12} {lower:>10} "
              f"{upper:>10} {j['q0'] * s:>10.4g}  {u}")
    print()
    print(f"q0 (configuration, nq)    {format_vector(robot.q0)}")
    nominal = robot.nominal_stiffness
    print("nominal joint stiffness   "
          + ("none (pass --joint-stiffness to analyze)" if nominal is None
             else f"{format_vector(nominal)} N·m/rad (the catalog value, not an identified "
             "stiffness)"))
    print(f"tip position at q0        {format_vector(info['tip_position_q0'])} m")
    return 0
