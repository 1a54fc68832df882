"""``stiffness-pin sag ROBOT``: the loaded static equilibrium (how far the tool sags).

The nonlinear elastostatic equilibrium of :func:`stiffness_pin.flexible.static_equilibrium`
under a tip wrench, the link weights (``--gravity``) and with flexible links (``--links``) and
passive joints (``--passive``): the deformed configuration, the joint and spring deflections,
the joint torques, the tip's translation and rotation from the unloaded pose, and the tangent
stiffness there ((142)/(147) at the deformed state). The wrench keeps its components in
``--wrench-frame`` (default world_aligned: a dead load at the tip point, e.g. a payload; body:
a follower load); the tangent stiffness is expressed in that frame.
"""

from __future__ import annotations

import argparse
import io
import sys
from contextlib import redirect_stdout

import numpy as np

from ...errors import AnalysisError, SingularConfigurationError, UsageError

# The numerical modules are imported inside the functions that use them, for start-up
# time: registering the parser (stiffness-pin --help) imports no Pinocchio or scipy.
from ...options import FRAMES, MAX_CONDITION, SPACE_DIM, SPACES
from ..arguments import (
    WRENCH_FRAME,
    add_format_argument,
    add_robot_arguments,
    add_stiffness_check_argument,
    parse_configuration,
    parse_floats,
    parse_joint_stiffness,
    parse_max_condition,
    robot_from_args,
)
from ..links import add_flexible_arguments, flexible_options
from ..output import (
    JSON_ORDER,
    atomic_write,
    check_output_path,
    format_matrix,
    format_vector,
    json_text,
)

UNITS = {"tip_translation": "m", "tip_translation_mm": "mm", "tip_rotation": "rad (rotation "
         "vector, world axes)", "tip_rotation_mrad": "mrad", "joint_deflections": "rad or m",
         "joint_torques": "N·m or N", "link_deflections": "[m, m, m, rad, rad, rad] (PX..RZ)",
         "K": "blocks [[N/m, N/rad], [N·m/m, N·m/rad]] (se3) or N/m",
         "wrench": "[N, N, N, N·m, N·m, N·m] (se3) or N"}


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "sag", help="loaded static equilibrium: tip sag under a wrench and the link weights",
        description="Solve the elastostatic equilibrium K (q - q_cmd) + g(q) = J(q)^T F of ROBOT "
        "(elastic joints, optional flexible links and passive joints, optional link weights) by "
        "Newton's method and print the tip's displacement from the unloaded pose, the "
        "deformed configuration, the deflections, the joint torques and the tangent stiffness "
        "(Table III (142)/(147) at the deformed state). SI units, linear-angular order.",
        epilog="Example: stiffness-pin sag ur5 --wrench 0,0,-200,0,0,0 --gravity "
        "--links links.json")
    add_robot_arguments(p)
    p.add_argument("--q", default="q0", metavar="Q",
                   help="commanded configuration (springs relaxed): 'q0' (default), "
                   "'random[:SEED]' or joint coordinates, comma-separated (rad/m)")
    p.add_argument("--degrees", action="store_true", help="--q angles in degrees")
    p.add_argument("--joint-stiffness", metavar="K",
                   help="K_θ: a scalar, nv values or a matrix file (default: nominal)")
    p.add_argument("--wrench", metavar="F",
                   help="tip wrench fx,fy,fz,mx,my,mz (se3) or the task force; default: none")
    p.add_argument("--wrench-frame", choices=FRAMES, default=WRENCH_FRAME,
                   help="the frame in which the wrench keeps its components (default "
                   "world_aligned: a dead load at the tip point; body: a follower load)")
    p.add_argument("--space", choices=SPACES, default=None,
                   help="task space (default: the robot's default)")
    p.add_argument("--max-condition", type=float, default=MAX_CONDITION, metavar="X",
                   help=f"largest accepted condition number (default {MAX_CONDITION:g})")
    p.add_argument("-o", "--output", metavar="FILE",
                   help="also write the output (table or JSON) to FILE, atomically")
    add_stiffness_check_argument(p)
    add_flexible_arguments(p)
    add_format_argument(p)
    p.set_defaults(func=run)


def _inputs(args):
    parse_max_condition(args.max_condition)
    robot = robot_from_args(args)
    space = args.space or robot.default_space
    if space != "se3" and args.wrench_frame != "world_aligned":
        raise UsageError(f"--wrench-frame {args.wrench_frame}: on space {space!r} the load is a "
                         "force in world axes (world_aligned)")
    q, _, q_label = parse_configuration(robot, args.q, args.degrees)
    Kt, k_label = parse_joint_stiffness(robot, args.joint_stiffness,
                                        allow_indefinite=args.allow_indefinite)
    m = SPACE_DIM[space]
    wrench = np.zeros(m) if args.wrench is None else parse_floats(args.wrench, "--wrench", m)
    flexible = flexible_options(args, robot)
    return robot, space, q, q_label, Kt, k_label, wrench, flexible


def sag_report(robot, q, Kt, wrench, *, wrench_frame: str, space: str, flexible,
               max_condition: float) -> dict:
    """The ``sag`` JSON object (before :func:`to_jsonable`)."""
    from ...flexible import static_equilibrium
    links = {} if flexible is None else flexible.links
    passive = () if flexible is None else flexible.passive
    gravity = False if flexible is None else flexible.gravity
    eq = static_equilibrium(robot, q, Kt, wrench, links=links, passive=passive, gravity=gravity,
                            frame=wrench_frame, space=space, max_condition=max_condition)
    t = eq.stiffness
    free = t.zero_stiffness_directions.shape[1] > 0
    dp, dth = eq.tip_translation, eq.tip_rotation
    return {
        "command": "sag", "robot": robot.name, "source": robot.source, "tip": robot.tip,
        "joint_names": robot.joint_names, "q_command": q,
        "angles_command": robot.angles_from_configuration(q), "q": eq.q,
        "angles": robot.angles_from_configuration(eq.q), "joint_stiffness": Kt,
        "wrench": eq.wrench, "wrench_frame": eq.frame, "space": space, "order": JSON_ORDER,
        "gravity": gravity, "links": sorted(links), "passive": list(passive),
        "iterations": eq.iterations, "residual": eq.residual,
        "tip_position_unloaded": robot.tip_position(q),
        "tip_position": eq.arm.augmented.tip_position(eq.q_augmented),
        "tip_translation": dp, "tip_translation_mm": 1e3 * dp,
        "tip_translation_norm_mm": 1e3 * float(np.linalg.norm(dp)),
        "tip_rotation": dth, "tip_rotation_mrad": 1e3 * dth,
        "tip_rotation_norm_mrad": 1e3 * float(np.linalg.norm(dth)),
        "tip_displacement": eq.tip_displacement, "joint_deflections": eq.joint_deflections,
        "joint_torques": eq.joint_torques, "link_deflections": eq.link_deflections,
        "tangent": {"equation": t.equation, "frame": t.frame, "K": t.K,
                    "compliance": None if free else t.compliance,
                    "principal_stiffnesses": None if free else t.principal_stiffnesses,
                    "principal_directions": None if free else t.principal_directions,
                    "zero_stiffness_directions": t.zero_stiffness_directions},
        "max_condition": max_condition, "units": UNITS,
    }


def run(args: argparse.Namespace) -> int:
    if args.output:
        check_output_path(args.output, "--output")
    robot, space, q, q_label, Kt, k_label, wrench, flexible = _inputs(args)
    try:
        report = sag_report(robot, q, Kt, wrench, wrench_frame=args.wrench_frame, space=space,
                            flexible=flexible, max_condition=args.max_condition)
    except SingularConfigurationError as exc:
        raise AnalysisError(f"{robot.name} at q = {format_vector(q, '.4g')} ({q_label}): "
                            f"{exc}") from None
    report["q_source"], report["joint_stiffness_source"] = q_label, k_label
    if args.format == "json":
        text = json_text(report)
    else:
        buf = io.StringIO()
        with redirect_stdout(buf):
            print_table(report)
        text = buf.getvalue()
    if args.output:
        atomic_write(args.output, lambda p: p.write_text(text, encoding="utf-8"))
    sys.stdout.write(text)
    return 0


def print_table(r: dict) -> None:
    """The ``sag`` report for people."""
    se3 = r["space"] == "se3"
    print(f"robot        {r['robot']}, tip {r['tip']}")
    print(f"q_cmd        {format_vector(r['angles_command'], '.6g')} rad ({r['q_source']})")
    print(f"K_theta      diag {format_vector(np.diag(r['joint_stiffness']), '.4g')} "
          f"({r['joint_stiffness_source']})")
    print(f"wrench       {format_vector(r['wrench'], '.6g')} in {r['wrench_frame']} (held "
          "there), link weights " + ("on" if r["gravity"] else "off"))
    print(f"links        {', '.join(r['links']) or 'rigid'}; passive "
          f"{', '.join(r['passive']) or 'none'}")
    print(f"Newton       {r['iterations']} iterations, residual {r['residual']:.3g}")
    print()
    print(f"tip sag      δp = {format_vector(r['tip_translation_mm'], '.4g')} mm "
          f"(|δp| = {r['tip_translation_norm_mm']:.4g} mm, world axes)"
          + (f", δθ = {format_vector(r['tip_rotation_mrad'], '.4g')} mrad "
             f"(|δθ| = {r['tip_rotation_norm_mrad']:.4g} mrad)" if se3 else ""))
    print(f"q            {format_vector(r['angles'], '.6g')} rad (deformed)")
    print(f"joint defl.  {format_vector(1e3 * np.asarray(r['joint_deflections']), '.4g')} "
          "mrad (mm for prismatic)")
    print(f"torques      {format_vector(r['joint_torques'], '.5g')} N·m (N)")
    for name, d in r["link_deflections"].items():
        d = np.asarray(d)
        print(f"  {name:<18} δ = {format_vector(1e3 * d[:3], '.4g')} mm, "
              f"θ = {format_vector(1e3 * d[3:], '.4g')} mrad (PX..RZ)")
    t = r["tangent"]
    print()
    print(f"tangent stiffness at the equilibrium {t['equation']} ({t['frame']} axes):")
    K = np.asarray(t["K"])
    print(format_matrix(K, zero_below=1e-12 * float(np.abs(K).max())))
    if t["principal_stiffnesses"] is not None:
        print("principal translational stiffnesses (N/m), force only: "
              + format_vector(t["principal_stiffnesses"], ".6g"))
    else:
        print(f"zero stiffness along {np.asarray(t['zero_stiffness_directions']).shape[1]} "
              "direction(s) left free by the passive joints")
