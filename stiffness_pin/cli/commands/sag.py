"""``stiffness-pin sag ROBOT``: the loaded static equilibrium (how far the tool sags).

The nonlinear elastostatic equilibrium of :func:`stiffness_pin.static_equilibrium` under a tip
wrench, the link weights (``--gravity``) and with flexible links (``--links``) and passive joints
(``--passive``). The library computes the report (:meth:`stiffness_pin.equilibrium.Equilibrium.
summary`); this command adds the robot's description and formats it. ``--wrench`` is given in
``--wrench-frame`` (default world_aligned: a dead load at the tip point, e.g. a payload; body: a
follower load; spatial: a wrench fixed in space); ``--frame`` (default body) is the frame of the
results (the tangent stiffness, the tip displacement), as in ``analyze``.
"""

from __future__ import annotations

import argparse
import io
import sys
from contextlib import redirect_stdout

import numpy as np

from ...errors import AnalysisError, SingularConfigurationError

# The numerical modules are imported inside the functions that use them, for start-up
# time: registering the parser (stiffness-pin --help) imports no Pinocchio or scipy.
from ...options import MAX_CONDITION, SPACE_DIM
from ...textio import milli
from ..arguments import (
    add_configuration_arguments,
    add_format_argument,
    add_frame_argument,
    add_joint_stiffness_argument,
    add_robot_arguments,
    add_space_argument,
    add_stiffness_check_argument,
    add_wrench_arguments,
    joint_stiffness_units,
    parse_configuration,
    parse_floats,
    parse_joint_stiffness,
    parse_max_condition,
    robot_from_args,
)
from ..link_model import link_model_json, print_link_model
from ..links import add_flexible_arguments, flexible_notes, flexible_options
from ..output import (
    JSON_ORDER,
    atomic_write,
    check_output_path,
    format_matrix,
    format_vector,
    json_text,
)
from ..scene import (
    add_scene_argument,
    check_scene_options,
    check_scene_path,
    scene_bytes,
    write_scene_file,
)


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "sag", help="loaded static equilibrium: tip sag under a wrench and the link weights",
        description="Solve the elastostatic equilibrium K (q - q_cmd) + g(q) = J(q)^T F of ROBOT "
        "(elastic joints, optional flexible links and passive joints, optional link weights) by "
        "Newton's method and print the tip's displacement from the unloaded pose, the "
        "deformed configuration, the deflections, the joint torques and the tangent stiffness "
        "at the deformed state ([G] Table III (142)/(147)). The wrench is a dead load by "
        "default (--wrench-frame world_aligned), a follower load with --wrench-frame body. "
        "SI units, linear-angular order.",
        epilog="Example: stiffness-pin sag ur5 --wrench 0,0,-200,0,0,0 --gravity "
        "--links links.json")
    add_robot_arguments(p)
    add_configuration_arguments(p, "--q")
    add_joint_stiffness_argument(p)
    add_wrench_arguments(p)
    add_frame_argument(p)
    add_space_argument(p)
    p.add_argument("--max-condition", type=parse_max_condition, default=MAX_CONDITION,
                   metavar="X", help=f"largest accepted condition number of the Newton tangent "
                   f"and of the tangent stiffness (default {MAX_CONDITION:g}; inf: no limit)")
    p.add_argument("-o", "--output", metavar="FILE",
                   help="also write the output (table or JSON) to FILE, atomically ('-': "
                   "standard output, where it is printed anyway: no file)")
    add_scene_argument(p, "; the deformed arm is this equilibrium")
    add_stiffness_check_argument(p)
    add_flexible_arguments(p)
    add_format_argument(p)
    p.set_defaults(func=run)


def sag_report(args: argparse.Namespace, inputs: dict | None = None) -> dict:
    """The ``sag`` JSON object: the robot's description (this command) and
    :meth:`Equilibrium.summary` (the library); ``inputs``, when given, receives the parsed
    robot, q, K_θ, wrench and flexible options (for ``--scene``, checked before the solve)."""
    from ...equilibrium import static_equilibrium
    robot = robot_from_args(args)
    space = args.space or robot.default_space
    q, _, q_label = parse_configuration(robot, args.q, args.degrees)
    Kt, k_label = parse_joint_stiffness(robot, args.joint_stiffness,
                                        allow_indefinite=args.allow_indefinite)
    m = SPACE_DIM[space]
    wrench = np.zeros(m) if args.wrench is None else parse_floats(args.wrench, "--wrench", m)
    flexible = flexible_options(args, robot)
    if inputs is not None:
        if getattr(args, "scene", None) is not None:
            check_scene_options(robot, space)
        inputs.update(robot=robot, q=q, Kt=Kt, wrench=wrench, flexible=flexible)
    try:
        eq = static_equilibrium(
            robot, q, Kt, wrench, wrench_frame=args.wrench_frame, frame=args.frame, space=space,
            links=None if flexible is None else flexible.links,
            passive=() if flexible is None else flexible.passive,
            gravity=False if flexible is None else flexible.gravity,
            max_condition=args.max_condition)
    except SingularConfigurationError as exc:
        raise AnalysisError(f"{robot.name} at q = {format_vector(q, '.4g')} ({q_label}): "
                            f"{exc}") from None
    report = {"command": "sag", "robot": robot.name, "source": robot.source, "tip": robot.tip,
              "joint_names": robot.joint_names, "q_source": q_label,
              "joint_stiffness_source": k_label, "order": JSON_ORDER, **eq.summary()}
    report["units"] = {**report["units"],
                       "joint_stiffness": joint_stiffness_units(robot, Kt, k_label)}
    report["link_model"] = link_model_json(robot, flexible)
    return report


def run(args: argparse.Namespace) -> int:
    if args.output == "-":  # standard output, as analyze's: the report printed once, no file
        args.output = None
    if args.output is not None:  # -o '' is refused, as by the other commands
        check_output_path(args.output, "--output")
    scene_path = check_scene_path(args)
    inputs: dict = {}
    report = sag_report(args, inputs)
    scene = None if scene_path is None else scene_bytes(
        inputs["robot"], inputs["q"], inputs["Kt"], inputs["wrench"],
        wrench_frame=args.wrench_frame, flexible=inputs["flexible"],
        max_condition=args.max_condition)  # computed before any file is written
    if args.format == "json":
        text = json_text(report)
    else:
        buf = io.StringIO()
        with redirect_stdout(buf):
            print_table(report)
        text = buf.getvalue()
    if scene is not None:
        write_scene_file(scene_path, scene)
    if args.output is not None:
        atomic_write(args.output, lambda p: p.write_text(text, encoding="utf-8"))
    sys.stdout.write(text)
    if scene is not None and args.format != "json":  # JSON's stdout is the one object
        print(f"wrote {args.scene}")
    return 0


def print_table(r: dict) -> None:
    """The ``sag`` report for people."""
    se3 = r["space"] == "se3"
    print(f"robot        {r['robot']}, tip {r['tip']}")
    print(f"q_cmd        {format_vector(r['theta_command'], '.6g')} rad ({r['q_source']})")
    print(f"K_theta      diag {format_vector(np.diag(r['joint_stiffness']), '.4g')} "
          f"{r['units']['joint_stiffness']} ({r['joint_stiffness_source']})")
    print(f"wrench       {format_vector(r['wrench'], '.6g')} in {r['wrench_frame']}: a "
          f"{r['load']} load; link weights " + ("on" if r["gravity"] else "off"))
    print(f"links        {', '.join(r['links']) or 'rigid'}; passive "
          f"{', '.join(r['passive']) or 'none'}")
    for line in flexible_notes(r):
        print(line)
    print_link_model(r["link_model"])
    print(f"Newton       {r['iterations']} iterations, residual {r['residual']:.3g}")
    print()
    print(f"tip sag      δp = {format_vector(r['tip_translation_mm'], '.4g')} mm "
          f"(|δp| = {r['tip_translation_norm_mm']:.4g} mm, world axes)"
          + (f", δθ = {format_vector(r['tip_rotation_mrad'], '.4g')} mrad "
             f"(|δθ| = {r['tip_rotation_norm_mrad']:.4g} mrad)" if se3 else ""))
    print(f"q            {format_vector(r['theta'], '.6g')} rad (deformed)")
    print(f"joint defl.  {format_vector(milli(r['joint_deflections']), '.4g')} "
          "mrad (mm for prismatic)")
    print(f"torques      {format_vector(r['joint_torques'], '.5g')} N·m (N)")
    for name, d in r["link_deflections"].items():
        d = milli(d)
        print(f"  {name:<18} δ = {format_vector(d[:3], '.4g')} mm, "
              f"θ = {format_vector(d[3:], '.4g')} mrad (PX..RZ)")
    t = r["tangent"]
    print()
    print(f"tangent stiffness at the equilibrium {t['equation']} ({t['frame']} axes):")
    if t["K"] is None:
        print(t["note"])
        if t.get("rigid_directions"):
            C = np.asarray(t["compliance"])
            print(f"tangent compliance ({t['frame']} axes; [[m/N, m/(N·m)], [rad/N, rad/(N·m)]]):")
            print(format_matrix(C, zero_below=1e-12 * float(np.abs(C).max())))
            print("no finite stiffness along (twists, linear first): "
                  + "; ".join(format_vector(d, ".4f") for d in t["rigid_directions"]))
        return
    K = np.asarray(t["K"])
    print(format_matrix(K, zero_below=1e-12 * float(np.abs(K).max())))
    print("principal translational stiffnesses (N/m), force only: "
          + format_vector(t["principal_stiffnesses"], ".6g"))
