"""``stiffness-pin analyze ROBOT``: the Cartesian stiffness at one configuration under a wrench.

For each requested mapping (CT, CCT (32), ECT (57)/(58), symmetric (51)) it reports ``K_C``, its
symmetric and skew parts, the skew residual against the SE(3) identity (44)–(47) in the body and
spatial frames, the principal translational stiffnesses (force only, ``(C_tt)⁻¹``, and with the
rotations held, ``K_C[:3, :3]``), the eigenscrews and the centre of stiffness (se3), the tip
deflection ``δx = C F`` and the condition number of ``J``. The wrench may be given in another
frame than the analysis frame (``--wrench-frame``, default world_aligned); it is re-expressed with
the tip placement.
"""

from __future__ import annotations

import argparse
import io
import sys
from contextlib import redirect_stdout

import numpy as np

from ...errors import AnalysisError, InvalidInputError, SingularConfigurationError

# The numerical modules are imported inside the functions that use them, for start-up
# time: registering the parser (stiffness-pin --help) imports no Pinocchio or scipy.
from ...options import FRAMES, MAX_CONDITION, SPACE_DIM
from ...quantities import is_positive_definite
from ..arguments import (
    WRENCH_FRAME,
    add_format_argument,
    add_robot_arguments,
    add_stiffness_check_argument,
    angular_coordinates,
    coordinate_units,
    joint_stiffness_units,
    parse_configuration,
    parse_floats,
    parse_joint_stiffness,
    parse_matrix_option,
    parse_max_condition,
    robot_from_args,
)
from ..errors import UsageError
from ..links import add_flexible_arguments, flexible_options, flexible_report, print_flexible
from ..output import (
    JSON_ORDER,
    atomic_write,
    check_output_path,
    check_plot_path,
    format_matrix,
    format_vector,
    json_text,
)

SPACES = tuple(SPACE_DIM)
ALL_MAPPINGS = ("ct", "cct", "ect", "symmetric")
TITLES = {"ct": "CT, conventional K_C = J^-T K_θ J^-1",
          "cct": "CCT (32), K_C = J^-T (K_θ - K_g) J^-1",
          "ect": "ECT (57)/(58), K_C = CCT - c F^T",
          "symmetric": "symmetric (51), K_C = J^-T (K_θ + S) J^-1",
          "vjm": "virtual joints, Table III (145)/(142)/(147): flexible links, passive joints, "
                 "link weights"}
UNITS = {
    "K_se3": "blocks [[N/m, N/rad], [N·m/m, N·m/rad]] in linear-angular order",
    "K_task": "N/m",
    "wrench": "[N, N, N, N·m, N·m, N·m] (se3) or N (translation, planar)",
    "deflection": "[m, m, m, rad, rad, rad] (se3) or m",
    "deflection_mm": "mm", "rotation_mrad": "mrad",
    "joint_stiffness": "N·m/rad (revolute), N/m (prismatic)",
    "angles": "rad (revolute), m (prismatic)", "position": "m",
    "principal_stiffnesses": "N/m (force only, (C_tt)^-1; rotations_held: K_C[:3, :3])",
    "eigenscrews": "stiffness N/rad, pitch m/rad, point m (in frame, from its origin), "
                   "rotational_stiffness N·m/rad, translational_stiffness N/m",
}


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "analyze", help="Cartesian stiffness of a robot at one configuration under a wrench",
        description="Map the joint stiffness of ROBOT (a built-in name or a URDF path) to the "
        "Cartesian stiffness K_C at the tip under a tip wrench: CT, CCT (32), ECT (57)/(58) or "
        "the symmetric mapping (51). Prints K_C, its symmetric and skew parts, the skew residual "
        "against the SE(3) identity (44)-(47) (body and spatial frames), the principal "
        "translational stiffnesses (force only, (C_tt)^-1, and rotations held, K_C[:3, :3]), the "
        "eigenscrews and the centre of stiffness (se3), the deflection under the wrench (mm, "
        "mrad) and the condition number of J. Order: linear-angular, [v; ω] and [f; m]. SI units.",
        epilog="Example: stiffness-pin analyze ur5 --wrench 0,0,-50,0,0,0")
    add_robot_arguments(p)
    p.add_argument("--q", default="q0", metavar="Q",
                   help="configuration: 'q0' (default), 'random[:SEED]', or one joint "
                   "coordinate per velocity coordinate in joint order, comma-separated "
                   "(rad/m; continuous joints take an angle)")
    p.add_argument("--degrees", action="store_true",
                   help="--q angles (and the printed angles) in degrees")
    p.add_argument("--joint-stiffness", metavar="K",
                   help="K_θ: a scalar, nv comma-separated values (diagonal), or a .npy/.csv/"
                   ".json file with a scalar, a vector or an (nv, nv) matrix (N·m/rad, N/m); "
                   "default: the robot's nominal stiffness")
    p.add_argument("--wrench", metavar="F",
                   help="tip wrench fx,fy,fz,mx,my,mz in N and N·m (se3), or the task force "
                   "fx,fy,fz (translation) / fx,fy (planar) in world axes; default: no load")
    p.add_argument("--wrench-frame", choices=FRAMES, default=WRENCH_FRAME,
                   help="frame in which --wrench is given (default world_aligned: world axes at "
                   "the tip point, e.g. a weight); re-expressed in --frame with the tip "
                   "placement. The spatial frame refers the moment to the world origin")
    p.add_argument("--mapping", choices=ALL_MAPPINGS + ("all",), default="cct",
                   help="stiffness mapping (default cct); 'all' runs ct, cct, and ect / "
                   "symmetric when --c / --S are given")
    p.add_argument("--c", metavar="C", help="ECT vector c (m comma-separated values)")
    p.add_argument("--S", metavar="S", dest="S",
                   help="symmetric mapping's S: a scalar, nv values or an (nv, nv) matrix file")
    p.add_argument("--frame", choices=FRAMES, default="body",
                   help="frame of J, K_C and the deflection (default body)")
    p.add_argument("--space", choices=SPACES, default=None,
                   help="task space (default: the robot's default, se3 for most): se3, "
                   "translation, or a plane of world axes: planar (x, y), planar_xz, planar_yz")
    p.add_argument("--max-condition", type=float, default=MAX_CONDITION, metavar="X",
                   help=f"largest accepted condition number (default {MAX_CONDITION:g})")
    p.add_argument("--pinv", action="store_true",
                   help="at a singular configuration use pseudo-inverses instead of failing")
    p.add_argument("-o", "--output", metavar="FILE",
                   help="also write the output (table or JSON) to FILE, atomically")
    p.add_argument("--plot", metavar="FILE.png",
                   help="draw the arm's frames, the force-only stiffness ellipsoid at the tip and "
                   "the eigenscrew axes (of the CCT result, else the first; se3 or translation; "
                   "needs matplotlib)")
    add_stiffness_check_argument(p)
    add_flexible_arguments(p)
    add_format_argument(p)
    p.set_defaults(func=run)


def _wrench_in_frame(robot, q, given: np.ndarray, given_frame: str, frame: str,
                     space: str) -> np.ndarray:
    from ...frames import change_wrench_frame_arrays
    if space != "se3":
        return given.copy()
    M = robot.tip_placement(q)
    return change_wrench_frame_arrays(given, M.rotation, M.translation, given_frame, frame)


def analyze(robot, q, k_theta, wrench_given=None, *, wrench_frame: str = WRENCH_FRAME,
            frame: str = "body", space: str | None = None, mappings=("cct",), c=None, S=None,
            max_condition: float = MAX_CONDITION, singular: str = "raise",
            flexible=None) -> dict:
    """The ``analyze`` JSON object (before :func:`to_jsonable`) for one configuration ``q``;
    with ``flexible`` (:class:`~stiffness_pin.cli.links.FlexibleOptions`) the one result is the
    virtual-joint stiffness ``"vjm"``."""
    from ...mappings import cartesian_stiffness
    space = robot.default_space if space is None else space
    m = SPACE_DIM[space]
    tf = frame if space == "se3" else "world_aligned"
    given = np.zeros(m) if wrench_given is None else np.asarray(wrench_given, dtype=float)
    F = _wrench_in_frame(robot, q, given, wrench_frame, tf, space)
    M = robot.tip_placement(q)
    results, skipped = {}, {}
    if flexible is not None:  # --links / --passive / --gravity: Table III on the augmented model
        from ...flexible import vjm_stiffness  # only here: scipy.optimize, for start-up time
        res = vjm_stiffness(robot, q, k_theta, F, links=flexible.links, passive=flexible.passive,
                            gravity=flexible.gravity, frame=tf, space=space,
                            max_condition=max_condition)
        free = res.zero_stiffness_directions.shape[1] > 0
        results["vjm"] = flexible_report(
            res, None if free else _result(res, F, tf, space, M.translation))
        mappings = ()
    for name in mappings:
        if name == "ect" and c is None:
            skipped[name] = "needs --c (the ECT vector c of (57))"
            continue
        if name == "symmetric" and S is None:
            skipped[name] = "needs --S (the symmetric matrix S of (51))"
            continue
        res = cartesian_stiffness(robot, q, k_theta, F, wrench_frame=tf, frame=tf, space=space,
                                  mapping=name,
                                  c=c if name == "ect" else None,
                                  S=S if name == "symmetric" else None,
                                  max_condition=max_condition, singular=singular)
        results[name] = _result(res, F, tf, space, M.translation)
    return {
        "command": "analyze", "robot": robot.name, "source": robot.source, "tip": robot.tip,
        "nq": robot.nq, "nv": robot.nv, "joint_names": robot.joint_names,
        "locked": robot.locked, "q": q, "angles": robot.angles_from_configuration(q),
        "joint_stiffness": k_theta, "wrench_given": given, "wrench_frame": wrench_frame,
        "wrench": F, "frame": tf, "space": space, "order": JSON_ORDER,
        "max_condition": max_condition, "tip_position": M.translation,
        "tip_rotation": M.rotation, "mappings": list(results), "results": results,
        "skipped": skipped, "units": UNITS,
    }


def _result(res, F: np.ndarray, frame: str, space: str, tip_position: np.ndarray) -> dict:
    from ...frames import tip_translation
    from ...properties import skew_identity, skew_residual
    C = res.compliance
    defl = C @ F
    dp = tip_translation(defl, tip_position, frame, space)  # the tip point, also for spatial
    out = {
        "mapping": res.mapping, "finite": res.finite, "note": res.note,
        "K": res.K, "symmetric": None, "skew": None, "skew_identity": None,
        "skew_residual": None, "skew_residual_abs": None, "compliance": C, "k_g": res.k_g,
        "principal_stiffnesses": None, "principal_directions": None,
        "principal_stiffnesses_rotations_held": None, "principal_directions_rotations_held": None,
        "eigenscrews": None, "center_of_stiffness": None, "screw_note": "",
        "deflection": defl, "deflection_mm": 1e3 * dp,
        "deflection_norm_mm": 1e3 * float(np.linalg.norm(dp)),
        "rotation_mrad": 1e3 * defl[3:] if space == "se3" else None,
        "rotation_norm_mrad": 1e3 * float(np.linalg.norm(defl[3:])) if space == "se3" else None,
        "condition_number": res.condition_number, "pseudo_inverse": res.singular,
        "c": res.c, "S": res.S,
    }
    try:  # force only, (C_tt)⁻¹: needs the compliance only (also for n < m, where C_tt is full)
        out.update(principal_stiffnesses=res.principal_stiffnesses,
                   principal_directions=res.principal_directions)
    except SingularConfigurationError:
        pass
    if res.finite:
        out.update(symmetric=res.symmetric, skew=res.skew,
                   principal_stiffnesses_rotations_held=res.principal_stiffnesses_rotations_held,
                   principal_directions_rotations_held=res.principal_directions_rotations_held)
        if space == "se3":
            out.update(_screws(res.K))
        if space == "se3" and frame in ("body", "spatial"):
            out.update(skew_identity=skew_identity(F, frame),
                       skew_residual=skew_residual(res.K, F, frame),
                       skew_residual_abs=skew_residual(res.K, F, frame, relative=False))
    return out


def _screws(K: np.ndarray) -> dict:
    """The ``eigenscrews`` and ``center_of_stiffness`` JSON blocks of a 6×6 ``K`` (of its
    symmetric part), or ``None`` with the reason in ``screw_note``."""
    from ...screws import center_of_stiffness, eigenscrews
    try:
        e, c = eigenscrews(K), center_of_stiffness(K)
    except InvalidInputError as exc:
        return {"screw_note": str(exc)}
    return {"screw_note": e.note,
            "eigenscrews": {"stiffness": e.stiffness, "pitch": e.pitch, "direction": e.direction,
                            "point": e.point, "rotational_stiffness": e.rotational_stiffness,
                            "translational_stiffness": e.translational_stiffness},
            "center_of_stiffness": {
                "point": c.point, "translational_stiffnesses": c.translational_stiffnesses,
                "translational_axes": c.translational_axes,
                "rotational_stiffnesses": c.rotational_stiffnesses,
                "rotational_axes": c.rotational_axes, "coupling": c.coupling,
                "coupling_axes": c.coupling_axes}}


# -- argument handling ------------------------------------------------------------------------

def _inputs(args: argparse.Namespace):
    parse_max_condition(args.max_condition)
    robot = robot_from_args(args)
    space = args.space or robot.default_space
    m = SPACE_DIM[space]
    if space != "se3" and args.wrench_frame not in ("world_aligned",):
        raise UsageError(f"--wrench-frame {args.wrench_frame}: on space {space!r} the wrench is a "
                         "force in world axes (world_aligned)")
    if space != "se3" and args.frame != "body":
        print(f"stiffness-pin: note: on space {space!r} the frame is world_aligned "
              f"(--frame {args.frame} ignored)", file=sys.stderr)
    q, angles, q_label = parse_configuration(robot, args.q, args.degrees)
    lo, hi = robot.angle_limits()
    outside = [n for n, a, lo_, hi_ in zip(robot.joint_names, angles, lo, hi, strict=True)
               if not lo_ - 1e-9 <= a <= hi_ + 1e-9]
    if outside:
        print(f"stiffness-pin: warning: q is outside the joint limits of {', '.join(outside)}",
              file=sys.stderr)
    Kt, k_label = parse_joint_stiffness(robot, args.joint_stiffness,
                                        allow_indefinite=args.allow_indefinite)
    wrench = None if args.wrench is None else parse_floats(args.wrench, "--wrench", m)
    mappings = ALL_MAPPINGS if args.mapping == "all" else (args.mapping,)
    c = None if args.c is None else parse_floats(args.c, "--c", m)
    S = None if args.S is None else parse_matrix_option(robot, args.S, "--S")
    if S is not None and not np.allclose(S, S.T, rtol=1e-10, atol=1e-12 * max(1.0, abs(S).max())):
        raise UsageError("--S must be a symmetric matrix (51)")
    if args.mapping == "ect" and c is None:
        raise UsageError(f"--mapping ect needs --c (the ECT vector c of (57), {m} values)")
    if args.mapping == "symmetric" and S is None:
        raise UsageError("--mapping symmetric needs --S (a symmetric matrix, scalar or vector)")
    return robot, space, q, q_label, Kt, k_label, wrench, mappings, c, S


def run(args: argparse.Namespace) -> int:
    if args.output is not None:  # "" is an error, not "no file"
        check_output_path(args.output, "--output")
    if args.plot is not None:
        check_plot_path(args.plot)
    robot, space, q, q_label, Kt, k_label, wrench, mappings, c, S = _inputs(args)
    flexible = flexible_options(args, robot)
    if flexible is not None and args.mapping != "cct":
        raise UsageError("--links, --passive and --gravity give the virtual-joint stiffness "
                         "(Table III), a load mapping: use them with --mapping cct (default)")
    if args.plot is not None and space.startswith("planar"):
        raise UsageError("--plot draws in 3-D: use --space se3 or translation")
    try:
        report = analyze(robot, q, Kt, wrench, wrench_frame=args.wrench_frame, frame=args.frame,
                         space=space, mappings=mappings, c=c, S=S,
                         max_condition=args.max_condition,
                         singular="pinv" if args.pinv else "raise", flexible=flexible)
    except SingularConfigurationError as exc:
        raise AnalysisError(f"{robot.name} at q = {format_vector(q, '.4g')} ({q_label}): {exc} "
                            "(choose another configuration, e.g. --q random:SEED or --q with "
                            "joint coordinates, or use --pinv)") from None
    check_finite_report(report)
    report["flexible"] = None if flexible is None else flexible.describe()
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
    if args.plot is not None:
        atomic_write(args.plot, lambda p: _plot(p, report, robot, q))
    if args.output is not None:
        atomic_write(args.output, lambda p: p.write_text(text, encoding="utf-8"))
    sys.stdout.write(text)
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
    plot_stiffness(robot, q, report["frame"], res["principal_stiffnesses"],
                   res["principal_directions"], screw_points=e.get("point"),
                   screw_directions=e.get("direction"), screw_pitches=e.get("pitch"),
                   mapping=name, load=format_load(report["wrench_given"], report["wrench_frame"]),
                   path=path)


def check_finite_report(report: dict) -> None:
    """Non-finite numbers in a finite result (an overflow of huge inputs) are an error, never
    printed as ``nan`` with exit 0."""
    for name, res in report["results"].items():
        for key in ("K", "compliance", "deflection", "k_g"):
            value = res.get(key)
            if value is not None and not np.all(np.isfinite(value)):
                raise AnalysisError(
                    f"{name}: the {key} is not finite (the inputs overflow the floating-point "
                    "range: reduce the wrench, the stiffness or the robot's dimensions)")


def print_table(r: dict, robot, degrees: bool = False) -> None:
    """The ``analyze`` report ``r`` as the table for people (the JSON keeps every digit)."""
    _print_inputs(r, robot, degrees)
    for name, res in r["results"].items():
        print()
        print(f"== {TITLES[name]} ==")
        if name == "vjm":
            print_flexible(res)
        if res["compliance"] is not None or name != "vjm":
            _print_result(name, res, r)
    for name, why in r["skipped"].items():
        print()
        print(f"== {name}: skipped, {why} ==")


def _print_inputs(r: dict, robot, degrees: bool) -> None:
    ang = angular_coordinates(robot)
    a = np.where(ang, np.rad2deg(r["angles"]) if degrees else r["angles"], r["angles"])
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
    if res["pseudo_inverse"]:
        print("(singular configuration: pseudo-inverses used)")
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


def _print_principal(res: dict, frame: str) -> None:
    print("principal translational stiffnesses (N/m), force only (C_tt)^-1, the tip free to "
          "rotate: " + format_vector(res["principal_stiffnesses"], ".6g"))
    V = np.asarray(res["principal_directions"])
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
