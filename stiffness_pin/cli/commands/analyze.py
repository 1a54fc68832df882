"""``stiffness-pin analyze ROBOT``: the Cartesian stiffness at one configuration under a wrench.

The report is computed by the library (:func:`stiffness_pin.reports.analyze.analyze`: K_C of CT, CCT
[G] (32), ECT [G] (57)/(58) or the symmetric mapping [G] (51), its parts, the skew residual
against [G] (44)–(47), the principal stiffnesses, the eigenscrews, the centre of stiffness, the
deflection, the condition number of J); this command parses the options and formats the report
as a table or JSON. The wrench is given in ``--wrench-frame`` (default world_aligned: the one
load rule), the results are in ``--frame`` (default body).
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
from ...options import MAPPINGS, SPACE_DIM
from ...quantities import is_positive_definite, is_symmetric_matrix
from ..arguments import (
    add_configuration_arguments,
    add_format_argument,
    add_frame_argument,
    add_joint_stiffness_argument,
    add_mapping_argument,
    add_robot_arguments,
    add_solve_arguments,
    add_space_argument,
    add_stiffness_check_argument,
    add_wrench_arguments,
    angular_coordinates,
    coordinate_units,
    joint_stiffness_units,
    parse_configuration,
    parse_floats,
    parse_joint_stiffness,
    parse_matrix_option,
    robot_from_args,
)
from ..errors import UsageError
from ..link_model import link_model_json, print_link_model
from ..links import add_flexible_arguments, flexible_options, print_flexible
from ..output import (
    atomic_write,
    check_output_path,
    check_plot_path,
    format_matrix,
    format_vector,
    json_text,
    note,
)
from ..scene import (
    add_scene_argument,
    check_scene_options,
    check_scene_path,
    scene_bytes,
    write_scene_file,
)

#: the section titles of the table (equation numbers of [G])
TITLES = {"ct": "CT, conventional K_C = J^-T K_θ J^-1",
          "cct": "CCT (32), K_C = J^-T (K_θ - K_g) J^-1",
          "ect": "ECT (57)/(58), K_C = CCT - c F^T",
          "symmetric": "symmetric (51), K_C = J^-T (K_θ + S) J^-1",
          "vjm": "virtual joints, Table III (145)/(142)/(147): flexible links, passive joints, "
                 "link weights"}


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "analyze", help="Cartesian stiffness of a robot at one configuration under a wrench",
        description="Map the joint stiffness of ROBOT (a built-in name or a URDF path) to the "
        "Cartesian stiffness K_C at the tip under a tip wrench: CT, CCT [G] (32), ECT [G] "
        "(57)/(58) or the symmetric mapping [G] (51). Prints K_C, its symmetric and skew parts, "
        "the skew residual against the SE(3) identity [G] (44)-(47) (body and spatial frames), "
        "the principal translational stiffnesses (force only, (C_tt)^-1, and rotations held, "
        "K_C[:3, :3]), the eigenscrews and the centre of stiffness (se3), the deflection under "
        "the wrench (mm, mrad) and the condition number of J. Order: linear-angular, [v; ω] "
        "and [f; m]. SI units. [G]: A Geometric Framework for Stiffness Mappings of Compliant "
        "Robotic Systems on the Special Euclidean Group.",
        epilog="Example: stiffness-pin analyze ur5 --wrench 0,0,-50,0,0,0")
    add_robot_arguments(p)
    add_configuration_arguments(p, "--q")
    add_joint_stiffness_argument(p)
    add_wrench_arguments(p)
    add_frame_argument(p)
    add_space_argument(p)
    add_mapping_argument(p, extra=("all",))
    p.add_argument("--c", metavar="C", help="ECT vector c (m comma-separated values)")
    p.add_argument("--S", metavar="S", dest="S",
                   help="symmetric mapping's S: a scalar, nv values or an (nv, nv) matrix file")
    add_solve_arguments(p)
    p.add_argument("-o", "--output", metavar="FILE",
                   help="also write the output (table or JSON) to FILE, atomically ('-': "
                   "standard output, where it is printed anyway)")
    p.add_argument("--plot", metavar="FILE.png",
                   help="draw the arm's frames, the force-only stiffness ellipsoid at the tip and "
                   "the eigenscrew axes (of the CCT result, else the first; se3 or translation; "
                   "needs matplotlib)")
    add_scene_argument(p, "; the stiffness of --mapping cct at --q")
    add_stiffness_check_argument(p)
    add_flexible_arguments(p)
    add_format_argument(p)
    p.set_defaults(func=run)


# -- argument handling ------------------------------------------------------------------------

def _inputs(args: argparse.Namespace):
    robot = robot_from_args(args)
    space = args.space or robot.default_space
    m = SPACE_DIM[space]
    if space != "se3" and args.wrench_frame != "world_aligned":
        raise UsageError(f"--wrench-frame {args.wrench_frame}: on space {space!r} the wrench is a "
                         "force in world axes (world_aligned)")
    if space != "se3" and args.frame not in ("body", "world_aligned"):  # body: the default
        note(f"note: on space {space!r} the frame is world_aligned (--frame {args.frame} "
             "ignored)")
    q, angles, q_label = parse_configuration(robot, args.q, args.degrees)
    lo, hi = robot.angle_limits()
    outside = [n for n, a, lo_, hi_ in zip(robot.joint_names, angles, lo, hi, strict=True)
               if not lo_ - 1e-9 <= a <= hi_ + 1e-9]
    if outside:
        note(f"warning: q is outside the joint limits of {', '.join(outside)}")
    Kt, k_label = parse_joint_stiffness(robot, args.joint_stiffness,
                                        allow_indefinite=args.allow_indefinite)
    wrench = None if args.wrench is None else parse_floats(args.wrench, "--wrench", m)
    mappings = MAPPINGS if args.mapping == "all" else (args.mapping,)
    c = None if args.c is None else parse_floats(args.c, "--c", m)
    S = None if args.S is None else parse_matrix_option(robot, args.S, "--S")
    if S is not None and not is_symmetric_matrix(S):
        raise UsageError("--S must be a symmetric matrix ([G] (51))")
    if args.mapping == "ect" and c is None:
        raise UsageError(f"--mapping ect needs --c (the ECT vector c of [G] (57), {m} values)")
    if args.mapping == "symmetric" and S is None:
        raise UsageError("--mapping symmetric needs --S (a symmetric matrix, scalar or vector)")
    return robot, space, q, q_label, Kt, k_label, wrench, mappings, c, S


def run(args: argparse.Namespace) -> int:
    from ...reports.analyze import analyze

    if args.output == "-":  # standard output, as in most tools: the report printed once
        args.output = None
    if args.output is not None:  # "" is an error, not "no file"
        check_output_path(args.output, "--output")
    if args.plot is not None:
        check_plot_path(args.plot)
    scene_path = check_scene_path(args)
    robot, space, q, q_label, Kt, k_label, wrench, mappings, c, S = _inputs(args)
    flexible = flexible_options(args, robot)
    if flexible is not None and args.mapping != "cct":
        raise UsageError("--links, --passive and --gravity give the virtual-joint stiffness "
                         "([G] Table III), a load mapping: use them with --mapping cct (default)")
    if args.plot is not None and space.startswith("planar"):
        raise UsageError("--plot draws in 3-D: use --space se3 or translation")
    if scene_path is not None:
        check_scene_options(robot, space, args.mapping)
    options = {} if flexible is None else {"links": flexible.links, "passive": flexible.passive,
                                           "gravity": flexible.gravity}
    try:
        report = analyze(robot, q, Kt, wrench, wrench_frame=args.wrench_frame, frame=args.frame,
                         space=space, mappings=mappings, c=c, S=S, **options,
                         max_condition=args.max_condition, singular=args.singular)
    except SingularConfigurationError as exc:
        raise AnalysisError(f"{robot.name} at q = {format_vector(q, '.4g')} ({q_label}): {exc} "
                            "(choose another configuration, e.g. --q random:SEED or --q with "
                            "joint coordinates, or use --singular pinv)") from None
    check_finite_report(report)
    report["skipped"] = {name: why.replace("needs c ", "needs --c ").replace("needs S ",
                                                                            "needs --S ")
                         for name, why in report["skipped"].items()}
    report["flexible"] = None if flexible is None else flexible.describe()
    report["link_model"] = link_model_json(robot, flexible)
    report["q_source"] = q_label
    report["joint_stiffness_source"] = k_label
    report["joint_stiffness_positive_definite"] = is_positive_definite(Kt)
    report["tcp"] = None if robot.tcp is None else robot.tcp.homogeneous
    if args.format == "json":
        text = json_text(report)
    else:
        buf = io.StringIO()
        with redirect_stdout(buf):
            print_table(report, robot, degrees=args.degrees)
        text = buf.getvalue()
    scene = None if scene_path is None else scene_bytes(
        robot, q, Kt, wrench, wrench_frame=args.wrench_frame, flexible=flexible,
        max_condition=args.max_condition)  # computed before any file is written
    if scene is not None:
        write_scene_file(scene_path, scene)
    if args.plot is not None:
        atomic_write(args.plot, lambda p: _plot(p, report, robot, q))
    if args.output is not None:
        atomic_write(args.output, lambda p: p.write_text(text, encoding="utf-8"))
    sys.stdout.write(text)
    written = [x for x in (args.output, args.plot, args.scene) if x is not None]
    if written and args.format != "json":  # as map does; JSON's stdout is the one object and a
        print("wrote " + ", ".join(str(x) for x in written))  # success leaves stderr empty
    return 0


def _plot(path, report: dict, robot, q) -> None:
    """The ``--plot`` figure of the CCT result (else the first with a force-only stiffness)."""
    from ...plots import plot_stiffness
    from ...plots.style import format_load

    results = report["results"]
    usable = [n for n, res in results.items() if res["principal_stiffnesses"] is not None]
    if not usable:
        raise AnalysisError("--plot: no mapping gave a finite force-only stiffness to draw")
    name = "cct" if "cct" in usable else usable[0]
    res = results[name]
    e = res["eigenscrews"] or {}
    plot_stiffness(robot, q, res["principal_stiffnesses"], res["principal_directions"],
                   frame=report["frame"], screw_points=e.get("point"),
                   screw_directions=e.get("direction"), screw_pitches=e.get("pitch"),
                   mapping=name, load=format_load(report["wrench_given"], report["wrench_frame"]),
                   path=path)


def check_finite_report(report: dict) -> None:
    """Non-finite numbers in a finite result (an overflow of huge inputs) are an error, never
    printed as ``nan`` with exit 0."""
    for name, res in report["results"].items():
        if res.get("singular") and not np.all(np.isfinite(res["K"] if res["K"] is not None
                                                          else res["compliance"])):
            continue  # masked (--singular mask): NaN by request, reported as singular
        for key in ("K", "compliance", "deflection", "k_g"):
            value = res.get(key)
            if value is not None and not np.all(np.isfinite(value)):
                raise AnalysisError(
                    f"{name}: the {key} is not finite (the inputs overflow the floating-point "
                    "range: reduce the wrench, the stiffness or the robot's dimensions)")


def print_table(r: dict, robot, degrees: bool = False) -> None:
    """The ``analyze`` report ``r`` as the table for people (the JSON keeps every digit)."""
    _print_inputs(r, robot, degrees)
    print_link_model(r["link_model"])
    for name, res in r["results"].items():
        print()
        print(f"== {TITLES[name]} ==")
        if name == "vjm":
            print_flexible(res, r["flexible"])
        if res["compliance"] is not None or name != "vjm":
            _print_result(name, res, r)
        if name == "vjm":
            _print_sag(res)
    for name, why in r["skipped"].items():
        print()
        print(f"== {name}: skipped, {why} ==")


def _print_inputs(r: dict, robot, degrees: bool) -> None:
    ang = angular_coordinates(robot)
    a = np.where(ang, np.rad2deg(r["theta"]) if degrees else r["theta"], r["theta"])
    unit = coordinate_units(robot, degrees)
    se3 = r["space"] == "se3"
    print(f"robot        {r['robot']}, tip {r['tip']} (nq = {r['nq']}, nv = {r['nv']})")
    print(f"q            {format_vector(a, '.6g')} {unit} ({r['q_source']})")
    Kt = r["joint_stiffness"]
    diag = np.allclose(Kt, np.diag(np.diag(Kt)))
    label = ("nominal: the catalog value, not an identified stiffness"
             if r["joint_stiffness_source"] == "nominal" else "given")
    if not r.get("joint_stiffness_positive_definite", True):
        label += "; not positive definite, accepted with --allow-indefinite"
    units = joint_stiffness_units(robot, Kt, r["joint_stiffness_source"])
    print(f"K_theta      {'diag ' + format_vector(np.diag(Kt), '.4g') if diag else '(matrix)'}"
          f" {units} ({label})")
    if not diag:
        print(format_matrix(Kt, indent="             "))
    wl = "N, N·m" if se3 else "N"
    print(f"wrench       {format_vector(r['wrench_given'], '.6g')} {wl} in {r['wrench_frame']}")
    if se3 and r["wrench_frame"] != r["frame"]:
        print(f"             = {format_vector(r['wrench'], '.6g')} in {r['frame']}")
    print(f"frame        {r['frame']}, space {r['space']}, order linear-angular ([v; ω], [f; m])")
    print(f"tip position {format_vector(r['tip_position'], '.6g')} m")


def _print_result(name: str, res: dict, r: dict) -> None:
    se3 = r["space"] == "se3"
    if res["singular"]:
        print("(singular configuration: "
              + ("pseudo-inverses used)" if np.all(np.isfinite(res["compliance"]))
                 else "masked, NaN)"))
    if not res["finite"]:
        print(res["note"])
        print("compliance C (m/N):")
        print(format_matrix(res["compliance"],
                            zero_below=1e-12 * float(np.abs(res["compliance"]).max())))
        if res["principal_stiffnesses"] is not None:
            _print_principal(res, r["frame"])
    else:
        tiny = 1e-12 * float(np.abs(res["K"]).max())
        units = ("blocks [[N/m, N/rad], [N·m/m, N·m/rad]]" if se3 else "N/m")
        print(f"K_C ({units}; |entries| < 1e-12 max|K_C| shown as 0):")
        print(format_matrix(res["K"], zero_below=tiny))
        print("symmetric part ½(K_C + K_Cᵀ):")
        print(format_matrix(res["symmetric"], zero_below=tiny))
        print("skew part ½(K_C - K_Cᵀ):")
        print(format_matrix(res["skew"], zero_below=tiny))
        if res["skew_residual"] is not None:
            eq = "(44)/(45)" if r["frame"] == "body" else "(47)"
            print(f"skew residual vs the SE(3) identity {eq}: "
                  f"{res['skew_residual']:.3g} (relative Frobenius; "
                  f"{res['skew_residual_abs']:.3g} absolute)"
                  + ("" if name in ("cct", "vjm") else " [the identity is a CCT property]"))
        elif se3:
            print("skew residual: no SE(3) identity in the world_aligned frame")
        _print_principal(res, r["frame"])
        _print_screws(res, r["frame"])
    dm = res["deflection_mm"]
    at = " (tip point, world axes)" if r["frame"] == "spatial" and se3 else ""
    line = (f"deflection   δp = {format_vector(dm, '.4g')} mm{at} "
            f"(|δp| = {res['deflection_norm_mm']:.4g} mm)")
    if se3:
        line += (f", δθ = {format_vector(res['rotation_mrad'], '.4g')} mrad "
                 f"(|δθ| = {res['rotation_norm_mrad']:.4g} mrad)")
    print(line)
    print(f"condition number of J: {res['condition_number']:.4g}")


def _print_sag(res: dict) -> None:
    """With the link weights: what the deflection above is, and the total sag."""
    if not res["gravity"]:
        return
    if res["compliance"] is not None:
        print(f"  (the deflection above is {res['deflection_what']})")
    sag = res["sag"]
    if sag is None:
        print(f"total sag    none ({res['sag_note']})")
        return
    print(f"total sag    δp = {format_vector(sag['tip_translation_mm'], '.4g')} mm (|δp| = "
          f"{sag['tip_translation_norm_mm']:.4g} mm), δθ = "
          f"{format_vector(sag['tip_rotation_mrad'], '.4g')} mrad (|δθ| = "
          f"{sag['tip_rotation_norm_mrad']:.4g} mrad), world axes")
    print(f"  ({sag['what']}; {sag['iterations']} Newton steps)")


def _print_principal(res: dict, frame: str) -> None:
    if res["principal_stiffnesses"] is None:  # no finite compliance to invert (near-singular)
        print("principal translational stiffnesses (N/m), force only (C_tt)^-1: none (C_tt "
              "cannot be inverted here)")
    else:
        print("principal translational stiffnesses (N/m), force only (C_tt)^-1, the tip free "
              "to rotate: " + format_vector(res["principal_stiffnesses"], ".6g"))
        V = np.asarray(res["principal_directions"], dtype=float)
        print(f"  directions ({frame} axes): "
              + ", ".join(format_vector(V[:, i], ".3f") for i in range(V.shape[1])))
    if res["principal_stiffnesses_rotations_held"] is not None:
        print("principal translational stiffnesses (N/m), rotations held, K_C[:3, :3]: "
              + format_vector(res["principal_stiffnesses_rotations_held"], ".6g"))


def _print_screws(res: dict, frame: str) -> None:
    e, c = res["eigenscrews"], res["center_of_stiffness"]
    if e is None:
        if res["screw_note"]:
            print(f"eigenscrews: none ({res['screw_note']})")
        return
    print(f"eigenscrews K t = λ Γ t, Γ = [[0, I], [I, 0]] ({frame} axes, points from its origin)"
          + (": of the symmetric part, the skew part is above" if res["screw_note"] else ""))
    print(f"  {'λ (N/rad)':>12} {'pitch (m/rad)':>14} {'λh (N·m/rad)':>13} {'λ/h (N/m)':>12}"
          f"  {'direction':<26} point (m)")
    for i in range(6):
        print(f"  {e['stiffness'][i]:>12.5g} {e['pitch'][i]:>14.5g} "
              f"{e['rotational_stiffness'][i]:>13.5g} {e['translational_stiffness'][i]:>12.5g}"
              f"  {format_vector(e['direction'][i], '.3f'):<26} "
              f"{format_vector(e['point'][i], '.4g')}")
    print(f"centre of stiffness {format_vector(c['point'], '.4g')} m ({frame} axes): the "
          "coupling block is symmetric there")
    print(f"  K_rr there {format_vector(c['rotational_stiffnesses'], '.5g')} N·m/rad, coupling "
          f"{format_vector(c['coupling'], '.4g')} N/rad (eigenvalues)")
