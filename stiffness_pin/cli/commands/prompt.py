"""``stiffness-pin prompt``: the PROMPT procedure of [P], step by step, and the
comparison with the direct solve of the same physics (see :mod:`stiffness_pin.studies.prompt`)."""

from __future__ import annotations

import argparse

import numpy as np

# The numerical modules are imported inside the functions that use them, for start-up
# time: registering the parser (stiffness-pin --help) imports no Pinocchio or scipy.
from ...options import MAX_CONDITION
from ...studies.options import PROMPT_FY as DEFAULT_FY
from ...studies.options import PROMPT_L1 as L1
from ...studies.options import PROMPT_L2 as L2
from ...studies.options import PROMPT_THETA
from ..arguments import NUMBER, number_type, parse_floats, parse_max_condition, shown
from ..errors import UsageError
from ..output import format_vector, print_json

_TASK = ("x", "y", "phi")


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "prompt", help="the PROMPT procedure ([P]) for the two-link arm with a wrist",
        description="Run the PROMPT procedure of [P], 'Primer Regulated and Oriented Modeling "
        "and Parameter Tuning for Stiffness Modeling in Robotics', on the planar two-link arm "
        "with a wrist joint ([P] Appendix I, task coordinates x, y, phi): link stiffness [P] (1), "
        "the HPV theorem steps (i)-(v), K_c of [P] (8) from Pinocchio's Jacobian derivative, "
        "K_theta of [P] (4), the joint rotation of [P] (10) and the tuning of [P] Sec. 4. Then "
        "compare with the direct solve of [P] (1) under the payload alone and with the "
        "CCT-consistent solve of [P] (9). SI units.")
    p.add_argument("--l1", type=number_type("--l1"),
                   default=L1, help=f"length of link 1, m (default {L1})")
    p.add_argument("--l2", type=number_type("--l2"),
                   default=L2, help=f"length of link 2, m (default {L2})")
    p.add_argument("--theta", default=",".join(f"{v:g}" for v in PROMPT_THETA),
                   help="joint angles theta1,theta2[,theta3] (rad, or deg with --degrees; "
                   "default 1.21,-1.09,0; --theta is the same option)")
    p.add_argument("--degrees", action="store_true", help="--theta is in degrees")
    p.add_argument("--E", dest="E", default="steel",
                   help="Young's modulus in Pa, or a material: steel, aluminium, titanium "
                   "(default steel)")
    p.add_argument("--section", default="solid:0.03",
                   help="link cross-section, metres: solid:D, hollow:D,d or rect:H,W "
                   "(H along y; default solid:0.03)")
    p.add_argument("--length", type=number_type("--length"), default=None,
                   help="beam length L of [P] (1), m (default l1, as in Appendix I)")
    p.add_argument("--Fy", dest="Fy", type=number_type("--Fy"), default=DEFAULT_FY,
                   help=f"payload F_y, N (default {DEFAULT_FY})")
    p.add_argument("--table", action="store_true",
                   help="print instead the comparison table over the configurations (θ1, θ2) = "
                   "(1.21, -1.09), (0.5, 1), (0.3, 2) and the materials steel, aluminium, for "
                   "the given section, F_y, lengths and L (--theta and --E are not used)")
    p.add_argument("--max-condition", type=parse_max_condition, default=MAX_CONDITION,
                   metavar="X",
                   help="largest accepted condition number of the joint stiffnesses solved in "
                   f"the comparison (default {MAX_CONDITION:g})")
    p.add_argument("--format", choices=("table", "json"), default="table",
                   help="output: a table for people (default) or one JSON object")
    p.set_defaults(func=run)


def _vec(v) -> str:
    return format_vector(v, ".6g")


def _mat(M, indent: str = "    ") -> str:
    # + 0.0 prints an exact zero of Pinocchio's (−0.0) as 0
    return "\n".join(indent + " ".join(f"{float(x) + 0.0:>14.6g}" for x in row) for row in M)


def _check_finite_flags(args: argparse.Namespace) -> None:
    for flag, value in (("--l1", args.l1), ("--l2", args.l2), ("--Fy", args.Fy),
                        ("--length", args.length)):
        if value is not None and not np.isfinite(value):
            raise UsageError(f"{flag}: must be finite, got {value}")


def _theta(args: argparse.Namespace) -> np.ndarray:
    theta = parse_floats(args.theta, "--theta")
    if theta.size not in (2, 3):
        raise UsageError(f"--theta: expected 2 or 3 values, got {theta.size} "
                         f"({shown(args.theta)})")
    return np.deg2rad(theta) if args.degrees else theta


def analyse(args: argparse.Namespace) -> dict:
    """Every quantity of the run as one JSON-ready object (stable keys, SI units)."""
    from ...screening import condition_number
    from ...studies.prompt import (
        compare_prompt,
        link_stiffness,
        parse_section,
        wrist_arm,
        youngs_modulus,
    )
    theta = _theta(args)
    _check_finite_flags(args)
    max_condition = parse_max_condition(args.max_condition)
    robot = wrist_arm(args.l1, args.l2)  # checks the lengths before L defaults to l1
    E = youngs_modulus(args.E)
    section = parse_section(args.section)
    L = args.l1 if args.length is None else args.length
    K = link_stiffness(section, E, L)
    cmp = compare_prompt(robot, theta, K, args.Fy, max_condition=max_condition)
    r = cmp.prompt
    return {
        "order": "linear-angular",
        "task_coordinates": list(_TASK),
        "units": {"length": "m", "angle": "rad", "force": "N (third component: N·m)",
                  "stiffness": "N/m (third: N·m/rad, valued 3EI_z/L^3 as in [P] (1))",
                  "joint_stiffness": "N·m/rad", "torque": "N·m", "E": "Pa"},
        "inputs": {"l1": args.l1, "l2": args.l2, "theta": r.theta, "E": E,
                   "material": args.E if not _is_number(args.E) else None,
                   "section": {"kind": section.kind, "dimensions": list(section.dimensions),
                               "area": section.area, "I_y": section.i_y, "I_z": section.i_z},
                   "length": L, "Fy": r.f_y},
        "link_stiffness": np.diag(K),
        "steps": {
            "pivotal_coefficients": r.pivotal, "constraint_coefficients": r.constraint,
            "h": r.h, "delta_x": r.delta_x, "force": r.force, "F_v": r.f_v,
            "J": r.J, "dJ_dtheta": [r.dJ[:, :, k] for k in range(3)],
            "K_c": r.k_complementary, "K_x_bar": r.k_x_bar, "K_theta": r.k_theta, "tau": r.tau,
            "h_theta": r.h_theta, "delta_theta": r.delta_theta,
            "residual_9": r.residual,
        },
        "tuning": {"lambda": r.tuners, "K_theta_tuned": r.k_theta_tuned, "torque_11": r.torque},
        "comparison": {
            "force_physical": cmp.force_physical, "delta_x_direct": cmp.delta_x_direct,
            "deflection_error": cmp.deflection_error, "force_error": cmp.force_error,
            "relative_force_error": cmp.relative_force_error,
            "K_theta_cct": cmp.k_theta_cct,
            "K_theta_cct_condition": condition_number(cmp.k_theta_cct),
            "delta_theta_cct": cmp.delta_theta_cct,
            "delta_theta_solve_9": cmp.delta_theta_prompt_solve,
            "rotation_error": cmp.rotation_error,
            "relative_rotation_error": cmp.relative_rotation_error,
            "relative_solve_error": cmp.relative_solve_error,
        },
    }


def _is_number(text: str) -> bool:
    return NUMBER.fullmatch(text.strip()) is not None


def _print_table(out: dict) -> None:
    i, s, t, c = out["inputs"], out["steps"], out["tuning"], out["comparison"]
    sec = i["section"]
    dims = ", ".join(f"{d:g}" for d in sec["dimensions"])
    mat = f" ({i['material']})" if i["material"] else ""
    print("PROMPT procedure, two-link arm with a wrist (Appendix I), task (x, y, phi), SI units")
    print(f"  l1 = {i['l1']:g} m, l2 = {i['l2']:g} m, theta = {_vec(i['theta'])} rad, "
          f"F_y = {i['Fy']:g} N")
    print(f"  E = {i['E']:.6g} Pa{mat}; section {sec['kind']}({dims} m): A = {sec['area']:.6g} "
          f"m^2, I_y = {sec['I_y']:.6g}, I_z = {sec['I_z']:.6g} m^4; L = {i['length']:g} m")
    print(f"[P] (1)  K = diag(AE/L, 3EI_y/L^3, 3EI_z/L^3) = {_vec(out['link_stiffness'])}")
    print(f"(i)   pivotal [P] (5) a = {_vec(s['pivotal_coefficients'])}, constraint [P] (6) "
          f"c = {_vec(s['constraint_coefficients'])}, d = F_y")
    print(f"(ii)  primer adapter [P] (7) h = {s['h']:.6g} m")
    print(f"(iii) deflection dX = {_vec(s['delta_x'])} (m, m, rad)")
    print(f"(iv)  force F = {_vec(s['force'])} (N, N, N·m); F_v = sum F = {s['F_v']:.6g}")
    print("      J (Pinocchio, rows x, y, phi):")
    print(_mat(s["J"], "        "))
    for k, d in enumerate(s["dJ_dtheta"]):
        print(f"      dJ/dtheta{k + 1}:")
        print(_mat(d, "        "))
    print("      K_c [P] (8):")
    print(_mat(s["K_c"], "        "))
    print("      J^T K J:")
    print(_mat(s["K_x_bar"], "        "))
    print("      K_theta = K_c + J^T K J, [P] (4):")
    print(_mat(s["K_theta"], "        "))
    print(f"      tau = J^T F = {_vec(s['tau'])} N·m")
    print(f"(v)   h_theta = {s['h_theta']:.6g}; dtheta = {_vec(s['delta_theta'])} rad")
    print(f"      residual of (9) K_theta dtheta - J^T F = {_vec(s['residual_9'])}")
    print(f"Sec.4 lambda = {_vec(t['lambda'])} (sign as K_thetaT dtheta = J^T F requires)")
    print("      K_thetaT:")
    print(_mat(t["K_theta_tuned"], "        "))
    print(f"      [P] (11) K_thetaT dtheta = {_vec(t['torque_11'])} N·m")
    print("Comparison (physical load F = [0, F_y, 0])")
    print(f"      dX direct K^-1 F = {_vec(c['delta_x_direct'])}; PROMPT - direct = "
          f"{_vec(c['deflection_error'])}")
    print(f"      F PROMPT - physical = {_vec(c['force_error'])}; |dF|/|F_y| = "
          f"{c['relative_force_error']:.6g}")
    print("      K_theta CCT = J^T K J + K_g(F):")
    print(_mat(c["K_theta_cct"], "        "))
    print(f"      dtheta CCT = {_vec(c['delta_theta_cct'])} rad "
          f"(cond {c['K_theta_cct_condition']:.3g})")
    print(f"      dtheta PROMPT - CCT = {_vec(c['rotation_error'])}; relative "
          f"{c['relative_rotation_error']:.6g}")
    print(f"      dtheta of (9) solved with PROMPT's K_theta, F = "
          f"{_vec(c['delta_theta_solve_9'])}; relative to CCT {c['relative_solve_error']:.6g}")


def comparison(args: argparse.Namespace) -> list[dict]:
    """The rows of :func:`stiffness_pin.studies.prompt.comparison_table` for the flags given."""
    from ...studies.prompt import DEFAULT_THETA, comparison_table, parse_section, wrist_arm
    _check_finite_flags(args)
    max_condition = parse_max_condition(args.max_condition)
    wrist_arm(args.l1, args.l2)
    return comparison_table(DEFAULT_THETA, section=parse_section(args.section), f_y=args.Fy,
                            l1=args.l1,
                            l2=args.l2, length=args.length, max_condition=max_condition)


def run(args: argparse.Namespace) -> int:
    from ...studies.prompt import format_comparison_table
    if args.table:
        rows = comparison(args)
        if args.format == "json":
            print_json({"order": "linear-angular", "task_coordinates": list(_TASK),
                        "units": {"length": "m", "angle": "rad", "force": "N",
                                  "eigenvalue": "N·m/rad"},
                        "section": args.section, "Fy": args.Fy, "rows": rows})
        else:
            print(format_comparison_table(rows))
        return 0
    out = analyse(args)
    if args.format == "json":
        print_json(out)
    else:
        _print_table(out)
    return 0
