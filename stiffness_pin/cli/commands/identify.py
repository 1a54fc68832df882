"""``stiffness-pin identify``: stiffness identification from measured data ([G] Sec. VII-C).

``identify cartesian DATA.csv --m0 mx,my,mz``: the SO(3) stiffness ``K_C = K_pd + ½[m0]`` with
``K_pd`` SPD [G] (87)–(93) from columns ``dm_x,dm_y,dm_z,dw_x,dw_y,dw_z``; with
``--wrench0 fx,fy,fz,mx,my,mz`` instead, the 6×6 SE(3) version from the columns
``df_*, dm_*, dp_*, dw_*``.

``identify joints ROBOT DATA.csv [--mapping ct|cct]``: the joint stiffness from tip
deflections under load (columns ``q1..qn, f0_*, df_*, dp_*``; see the README). The wrenches of
the file are given in ``--wrench-frame`` (default world_aligned, the one load rule), the
deflections in ``--frame`` (default body); on translation / planar spaces both are world axes.

Data files are read through the one bounded reader (a FIFO or a device fails at once).
"""

from __future__ import annotations

import argparse

from ...errors import AnalysisError, DataError

# The numerical modules are imported inside the functions that use them, for start-up
# time: registering the parser (stiffness-pin --help) imports no Pinocchio or scipy.
from ...options import FRAMES, IDENTIFIED_MAPPINGS, MAX_CONDITION, WRENCH_FRAME
from ..arguments import (
    add_format_argument,
    add_frame_argument,
    add_mapping_argument,
    add_robot_arguments,
    add_space_argument,
    parse_floats,
    parse_max_condition,
    robot_from_args,
)
from ..output import format_matrix, format_vector, print_json


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "identify", help="identify a stiffness from measured data (Cartesian or joint)",
        description="Stiffness identification from measured data: 'cartesian' (Sec. VII-C, "
        "the SE(3)-structured K_C = K_pd + skew part of the initial load) or 'joints' (joint "
        "stiffness from tip deflections, CT or CCT model). CSV files: header row, SI units.")
    sub = p.add_subparsers(dest="identify_kind", metavar="KIND", parser_class=type(p))
    sub.required = True

    c = sub.add_parser(
        "cartesian", help="K_C = K_pd + ½[m0] (SO(3)) or + skew_identity(F0) (SE(3))",
        description="Identify the Cartesian stiffness at one posture from load increments and "
        "the displacements they produce (body frame), with K_pd symmetric positive definite "
        "[G] (87)-(93). SO(3) with --m0 (columns dm_x,dm_y,dm_z,dw_x,dw_y,dw_z: N·m, rad); SE(3) "
        "with --wrench0 (columns df_*,dm_*,dp_*,dw_*: N, N·m, m, rad; order [f; m]).")
    c.add_argument("data", metavar="DATA.csv", help="the samples, one per row")
    g = c.add_mutually_exclusive_group(required=True)
    g.add_argument("--m0", metavar="MX,MY,MZ", help="initial load m0 (N·m, body frame): SO(3)")
    g.add_argument("--wrench0", metavar="FX,FY,FZ,MX,MY,MZ",
                   help="initial wrench [f0; m0] (N, N·m, body frame): SE(3), 6×6")
    add_format_argument(c)
    c.set_defaults(func=run_cartesian)

    j = sub.add_parser(
        "joints", help="joint stiffness K_θ from tip deflections (CT or CCT)",
        description="Estimate the joint stiffness of ROBOT from samples (q, preload F0, load "
        "increment ΔF, measured tip deflection Δx). Columns q1..qn (rad), f0_*, df_* (N), "
        "dp_* (m), with the axes of the space (x,y,z for translation; x,y / x,z / y,z for "
        "planar, planar_xz, planar_yz; world axes at the tip point); se3 adds m0_*, dm_* (N·m, "
        "in --wrench-frame) and dw_* (rad, in --frame). Without --space the space is read "
        "from the columns (dm_x -> se3, df_x,df_y,df_z -> translation, df_x,df_z -> planar_xz, "
        "df_y,df_z -> planar_yz, else planar).")
    add_robot_arguments(j)
    j.add_argument("data", metavar="DATA.csv", help="the samples, one per row")
    add_mapping_argument(j, choices=IDENTIFIED_MAPPINGS)
    j.add_argument("--structure", choices=("diagonal", "full"), default="diagonal",
                   help="diagonal K_θ (default) or a full SPD matrix")
    j.add_argument("--method", choices=("lm", "trf"), default="lm",
                   help="scipy least_squares method for cct (default lm)")
    add_space_argument(j)
    add_frame_argument(j)
    j.add_argument("--wrench-frame", choices=FRAMES, default=WRENCH_FRAME,
                   help=f"frame of the file's wrenches f0/m0, df/dm (default {WRENCH_FRAME}: "
                   "world axes at the tip point); body, spatial")
    j.add_argument("--max-condition", type=parse_max_condition, default=MAX_CONDITION,
                   metavar="X", help="largest accepted condition number of K_θ − K_g at the "
                   f"solution (default {MAX_CONDITION:g}; inf: no limit)")
    add_format_argument(j)
    j.set_defaults(func=run_joints)


def _read(fn, *args, **kwargs):
    try:
        return fn(*args, **kwargs)
    except DataError as exc:          # a bad data file is an analysis error (exit 1)
        raise AnalysisError(str(exc)) from None


def run_cartesian(args: argparse.Namespace) -> int:
    from ...identification import (
        identify_rotational_stiffness,
        identify_se3_stiffness,
        read_cartesian_csv,
        read_se3_csv,
    )
    if args.m0 is not None:
        m0 = parse_floats(args.m0, "--m0", 3)
        dm, dw = _read(read_cartesian_csv, args.data)
        res = _read(identify_rotational_stiffness, dm, dw, m0)
        group, initial = "SO(3)", {"m0": m0}
        units = {"K": "N·m/rad", "residual_rms": "N·m"}
    else:
        w0 = parse_floats(args.wrench0, "--wrench0", 6)
        dF, dX = _read(read_se3_csv, args.data)
        res = _read(identify_se3_stiffness, dF, dX, w0, frame="body")
        group, initial = "SE(3)", {"wrench0": w0}
        units = {"K": "[[N/m, N/rad], [N·m/m, N·m/rad]]", "residual_rms": "N, N·m (mixed)"}
    out = {
        "group": group, "frame": "body", **initial,
        "K": res.K, "K_pd": res.K_pd, "K_skew": res.K_skew,
        "eigenvalues_K_pd": res.eigenvalues, "std_err_K_pd": res.std_err,
        "K_unconstrained": res.K_unconstrained,
        "skew_violation_unconstrained": res.skew_violation_unconstrained,
        "residual_rms": res.residual_rms,
        "residual_rms_unconstrained": res.residual_rms_unconstrained,
        "n_samples": res.n_samples, "start_positive_definite": res.start_positive_definite,
        "success": res.success, "units": units,
    }
    if group == "SE(3)":
        out["order"] = "linear-angular"
    if args.format == "json":
        print_json(out)
        return 0
    print(f"{group} stiffness identification, body frame, {res.n_samples} samples "
          f"(K_C = K_pd + skew part of the initial load, (87)-(93))")
    print(f"K_C ({units['K']})\n{format_matrix(res.K)}")
    print(f"K_pd (SPD), eigenvalues {format_vector(res.eigenvalues)}\n{format_matrix(res.K_pd)}")
    print(f"std. errors of K_pd\n{format_matrix(res.std_err)}")
    print(f"residual rms {res.residual_rms:.6g}")
    print(f"unconstrained least squares (for comparison)\n{format_matrix(res.K_unconstrained)}")
    print(f"  ‖skew(K_ls) − K_skew‖_F = {res.skew_violation_unconstrained:.4g}, "
          f"residual rms {res.residual_rms_unconstrained:.6g}")
    return 0


def run_joints(args: argparse.Namespace) -> int:
    from ...identification import DeflectionSamples, identify_joint_stiffness, read_deflection_csv
    robot = robot_from_args(args)
    samples: DeflectionSamples = _read(read_deflection_csv, robot, args.data, space=args.space,
                                       wrench_frame=args.wrench_frame, frame=args.frame)
    res = _read(identify_joint_stiffness, robot, samples, mapping=args.mapping,
                structure=args.structure, method=args.method, max_condition=args.max_condition)
    if not res.success:
        raise AnalysisError(f"the {args.mapping} fit did not converge: {res.message}")
    out = {
        "robot": robot.name, "mapping": res.mapping, "structure": res.structure,
        "method": res.method, "space": res.space, "frame": res.frame,
        "joint_names": res.joint_names, "k_theta": res.k_theta, "std_err": res.std_err,
        "K": res.K, "residual_rms": res.residual_rms, "n_samples": res.n_samples,
        "nfev": res.nfev,
        "units": {"k_theta": "N·m/rad (revolute), N/m (prismatic)",
                  "residual_rms": "m (rad for rotation rows)"},
    }
    if res.space == "se3":
        out["order"] = "linear-angular"
    if args.format == "json":
        print_json(out)
        return 0
    print(f"joint stiffness of {robot.name} from {res.n_samples} deflection samples: "
          f"mapping {res.mapping}, {res.structure}, {res.method}; space {res.space} ({res.frame})")
    if res.structure == "diagonal":
        w = max(len(n) for n in res.joint_names)
        print(f"  {'joint':<{w}}  {'k_theta':>12}  {'std. err.':>10}")
        for name, k, s in zip(res.joint_names, res.k_theta, res.std_err, strict=True):
            print(f"  {name:<{w}}  {k:>12.6g}  {s:>10.3g}")
    else:
        print(f"K_θ\n{format_matrix(res.K)}\nstd. errors\n{format_matrix(res.std_err)}")
    print(f"residual rms {res.residual_rms:.4g} ({out['units']['residual_rms']})")
    return 0
