"""``stiffness-pin loop two-link|stewart|ROBOT``: force and work around a closed path ([G] Sec. VI).

The joint-based strategy of [G] Sec. VI: τ integrated in joint space (68c), the Cartesian force
with K_C (68a)/(79a), the work on both sides (68b), (68d)/(79b) with the force before each step
(:mod:`stiffness_pin.studies.loops`). Targets:

- ``two-link``: [G] Sec. VI-A / Fig. 5 (circle (60), τ0 = [10, 20] N·m, K1–K4, c1–c3);
- ``stewart``: [G] Sec. VI-B / Fig. 7 (motion (70) ``--motion t3`` or (71) ``--motion se3``);
- any other robot (catalog name or URDF): a circle of ``--radius`` around the tip position at
  q0, in the x–y plane (or the plane of a planar ``--space``), else in ``--plane`` with the
  orientation held (se3) or free (translation). ``--wrench`` is the tip load at the start
  (``--wrench-frame``, default world_aligned: the one load rule), ``τ0 = J_Aᵀ F_A``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from types import SimpleNamespace
from typing import TYPE_CHECKING

import numpy as np

# The numerical modules are imported inside the functions that use them, for start-up
# time: registering the parser (stiffness-pin --help) imports no Pinocchio or scipy.
from ...options import SPACE_DIM
from ...studies.options import LOOP_RADIUS, MAX_STEPS, PAPER_STEPS
from ...textio import format_csv_rows
from ..arguments import (
    add_format_argument,
    add_frame_argument,
    add_joint_stiffness_argument,
    add_mapping_argument,
    add_solve_arguments,
    add_space_argument,
    add_wrench_arguments,
    integer_type,
    number_type,
    parse_floats,
    parse_lock,
    parse_matrix_option,
)
from ..errors import UsageError
from ..output import (
    JSON_ORDER,
    atomic_write,
    check_output_path,
    check_plot_path,
    format_vector,
    print_json,
)
from ..progress import Progress

if TYPE_CHECKING:
    from ...studies.loops import LoopResult

COMPONENTS = ("fx", "fy", "fz", "mx", "my", "mz")
#: options that apply to a robot circle only (not to the paper's two studies)
ROBOT_ONLY = ("radius", "plane", "space", "tip", "wrench", "frame")


# long: the parser of one command with its many study and robot options
def register(subparsers) -> None:
    p = subparsers.add_parser(
        "loop", help="force and work around a closed path ([G] Sec. VI, Figs. 5 and 7)",
        description="Integrate the force and the work along a closed path with the joint-based "
        "strategy of [G] Sec. VI: joint torques by (68c), the Cartesian force by (68a)/(79a) "
        "with K_C from the chosen mapping and F = J^-T tau, the work on both sides by "
        "(68b)/(79b) and (68d). TARGET is 'two-link' (Sec. VI-A, Fig. 5), 'stewart' (Sec. VI-B, "
        "Fig. 7) or a robot (catalog name or URDF path), which runs a circle of --radius around "
        "the tip position at q0. --joint-stiffness also takes the paper's names K1..K4 on "
        "two-link and stewart. Reports the closure figures: force_closure = |F_end - F_0|, the "
        "net Cartesian and joint work. Order linear-angular, SI units.",
        epilog="Examples: stiffness-pin loop two-link --joint-stiffness K4 --mapping cct;  "
        "stiffness-pin loop two-link --all --plot fig5.png;  "
        "stiffness-pin loop stewart --motion se3 --joint-stiffness K2;  "
        "stiffness-pin loop ur5 --radius 0.05 --wrench 0,0,-50,0,0,0")
    p.add_argument("target", metavar="TARGET",
                   help="two-link, stewart, or a robot (catalog name, erd: name or URDF path)")
    add_joint_stiffness_argument(p)
    add_mapping_argument(p)
    p.add_argument("--c", metavar="C",
                   help="ECT parameter: c1..c3 (studies) or m comma-separated values")
    p.add_argument("--S", metavar="S", dest="S",
                   help="symmetric term of --mapping symmetric ([G] (51)): nv*nv values "
                   "(row-major) or a matrix file")
    add_solve_arguments(p)
    p.add_argument("--all", action="store_true",
                   help="run every (K, mapping) combination of Fig. 5 (two-link, stewart)")
    p.add_argument("--steps", type=integer_type("--steps"), default=PAPER_STEPS,
                   help=f"steps around the loop ({PAPER_STEPS})")
    p.add_argument("--motion", choices=("t3", "se3"),
                   help="stewart: translation (70) or spatial motion (71) (default se3)")
    p.add_argument("--radius", type=number_type("--radius"),
                   help=f"robot: circle radius in m (default {LOOP_RADIUS:g})")
    p.add_argument("--plane", choices=("xy", "yz", "zx"),
                   help="robot: plane of the circle, world axes (default xy, or the plane of a "
                   "planar --space)")
    add_space_argument(p)
    add_frame_argument(p)
    p.add_argument("--tip", help="robot: tip frame (link)")
    p.add_argument("--lock", action="append", default=[], metavar="JOINT[=VALUE]",
                   help="robot: lock joints (comma-separated or repeated)")
    p.add_argument("--tau0", metavar="TAU",
                   help="joint torques at the start (n values; two-link default 10,20; "
                   "stewart default 10 N per leg); not with --wrench")
    add_wrench_arguments(p)
    p.add_argument("--component", choices=COMPONENTS,
                   help="force component for --plot and the CSV highlight (default fx, or mz "
                   "on the SE(3) motion)")
    add_format_argument(p)
    p.add_argument("--csv", metavar="FILE", help="write the time series to FILE (CSV)")
    p.add_argument("--plot", metavar="FILE.png",
                   help="draw the force component and the work against alpha (needs matplotlib)")
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")
    p.set_defaults(func=run)


# -- parsing -----------------------------------------------------------------------------------

def _stiffness(text: str | None, n: int, named: dict | None, default):
    """``--joint-stiffness``: a paper name (studies), or values/a file (the one grammar)."""
    if text is None:
        if default is None:
            raise UsageError("--joint-stiffness is required: this robot has no nominal joint "
                             "stiffness")
        return default
    key = text.strip()
    if named is not None and key.upper() in named:
        return key.upper()
    try:
        return parse_matrix_option(SimpleNamespace(nv=n), text, "--joint-stiffness")
    except UsageError as exc:
        if not named:
            raise
        raise UsageError(f"--joint-stiffness: expected {', '.join(named)}, or values; "
                         f"{exc}") from None


def _c_vector(args, m: int, named: dict | None):
    if args.mapping != "ect":
        if args.c is not None:
            raise UsageError("--c is only used with --mapping ect")
        return None
    if args.c is None:
        hint = f" ({', '.join(named)} or {m} values)" if named else f" ({m} values)"
        raise UsageError(f"--c is required with --mapping ect{hint}")
    if named is not None and args.c.strip().lower() in named:
        return args.c.strip().lower()
    return parse_floats(args.c, "--c", m)


def _s_matrix(args, n: int):
    if args.mapping != "symmetric":
        if args.S is not None:
            raise UsageError("--S is only used with --mapping symmetric")
        return None
    if args.S is None:
        raise UsageError(f"--S is required with --mapping symmetric ({n}*{n} values)")
    return parse_matrix_option(SimpleNamespace(nv=n), args.S, "--S")


def _reject(args, allowed: set[str], target: str) -> None:
    for opt in ("motion", *ROBOT_ONLY):
        given = getattr(args, opt)
        if opt == "frame":
            given = None if given == "body" else given
        if opt not in allowed and given not in (None, []):
            raise UsageError(f"--{opt} does not apply to {target}")
    if args.wrench_frame != "world_aligned" and args.wrench is None:
        raise UsageError("--wrench-frame needs --wrench")
    if "lock" not in allowed and args.lock:
        raise UsageError(f"--lock does not apply to {target}")


def _integrate(path, cases, tau0, args):
    from ...studies.loops import integrate_closed_path
    return {label: integrate_closed_path(path, kv, tau0, mapping=mp, c=cv, S=sv, k_name=kn,
                                         max_condition=args.max_condition,
                                         singular=args.singular)
            for label, kv, kn, mp, cv, sv in cases}


# -- running -----------------------------------------------------------------------------------

def _run_cases(args, progress: Progress) -> tuple[dict[str, LoopResult], dict]:
    from ... import studies
    from ...studies import stewart
    target = args.target
    if not 2 <= args.steps <= MAX_STEPS:
        raise UsageError(f"--steps must be an integer from 2 to {MAX_STEPS}, got {args.steps}")
    if target == "two-link":
        _reject(args, set(), target)
        path = studies.two_link_path(args.steps, progress=progress.update)
        tau0 = studies.TWO_LINK_TAU0 if args.tau0 is None else parse_floats(args.tau0, "--tau0", 2)
        named_k, named_c = studies.TWO_LINK_K, studies.TWO_LINK_C
        info = {"target": "two-link", "section": "[G] VI-A, Fig. 5"}
    elif target == "stewart":
        _reject(args, {"motion"}, target)
        motion = args.motion or "se3"
        path = stewart.stewart_path(motion, args.steps)
        tau0 = stewart.TAU0 if args.tau0 is None else parse_floats(args.tau0, "--tau0", 6)
        named_k, named_c = stewart.STEWART_K, stewart.STEWART_C
        info = {"target": "stewart", "section": "[G] VI-B, Fig. 7", "motion": motion,
                "leg_pairing": ["-".join(p) for p in stewart.LEG_PAIRING]}
    else:
        return _run_robot(args, progress)
    m, n = path.J.shape[1], path.J.shape[2]
    if args.all:
        if args.joint_stiffness is not None or args.c is not None or args.S is not None:
            raise UsageError("--all runs the Fig. 5 set: do not combine it with "
                             "--joint-stiffness, --c or --S")
        cases = [(cs.label, named_k[cs.k_name], cs.k_name, cs.mapping,
                  None if cs.c_name is None else named_c[cs.c_name], None)
                 for cs in studies.FIG5_CASES]
    else:
        k = _stiffness(args.joint_stiffness, n, named_k, "K1")
        kval, kname = (named_k[k], k) if isinstance(k, str) else (k, "given")
        c = _c_vector(args, m, named_c)
        cval = named_c[c] if isinstance(c, str) else c
        label = f"{args.mapping.upper()} {kname}" + (f" {c}" if isinstance(c, str) else "")
        cases = [(label, kval, kname, args.mapping, cval, _s_matrix(args, n))]
    return _integrate(path, cases, tau0, args), info


def _run_robot(args, progress: Progress) -> tuple[dict[str, LoopResult], dict]:
    from ...robot import load_robot
    from ...studies.loops import SPACE_PLANES, circle_path, wrench_torque
    if args.motion is not None:
        raise UsageError("--motion applies to stewart only")
    if args.all:
        raise UsageError("--all applies to two-link and stewart only")
    if args.tau0 is not None and args.wrench is not None:
        raise UsageError("--tau0 and --wrench both give the start load: give one")
    robot = load_robot(args.target, tip=args.tip, lock=parse_lock(args.lock))
    space = args.space or robot.default_space
    plane = args.plane or SPACE_PLANES.get(space, "xy")
    radius = LOOP_RADIUS if args.radius is None else args.radius
    if not (np.isfinite(radius) and radius > 0):
        raise UsageError(f"--radius must be a positive length in m, got {radius!r}")
    if space in SPACE_PLANES and plane != SPACE_PLANES[space]:
        raise UsageError(f"--plane must be {SPACE_PLANES[space]} on the {space} space")
    n, m = robot.nv, SPACE_DIM[space]
    if n < m:
        raise UsageError(f"{robot.name} has {n} joints for the {m} coordinates of space "
                         f"{space!r}: choose a smaller --space")
    default_k = None if robot.nominal_stiffness is None else robot.nominal_stiffness
    k = _stiffness(args.joint_stiffness, n, None, default_k)
    c = _c_vector(args, m, None)
    S = _s_matrix(args, n)
    if args.wrench is not None:  # refused before the inverse kinematics runs
        F0 = parse_floats(args.wrench, "--wrench", m)
        if space != "se3" and args.wrench_frame != "world_aligned":
            raise UsageError(f"--wrench-frame must be world_aligned on space {space!r} (the "
                             "wrench is the task force in world axes)")
    path = circle_path(robot, radius, args.steps, plane=plane, frame=args.frame, space=space,
                       progress=progress.update)
    if args.tau0 is not None:
        tau0 = parse_floats(args.tau0, "--tau0", n)
    elif args.wrench is not None:
        tau0 = wrench_torque(robot, path.q[0], F0, wrench_frame=args.wrench_frame, space=space)
    else:
        tau0 = np.zeros(n)
    kname = "given" if args.joint_stiffness else "nominal"
    result = _integrate(path, [(f"{args.mapping.upper()} {kname}", k, kname, args.mapping, c, S)],
                        tau0, args)
    info = {"target": robot.name, "radius": radius, "plane": plane,
            "wrench_frame": args.wrench_frame}
    if n > m:
        info["note"] = REDUNDANT_NOTE.format(n=n, m=m)
    return result, info


REDUNDANT_NOTE = (
    "redundant arm ({n} joints, {m} task coordinates): the joint path is the inverse-kinematics "
    "solution nearest q0 and F = J^-T tau is a least-squares wrench, while the compliance form "
    "of K_C describes the joint motion that the stiffness itself would choose; the CCT force "
    "closure is then not a pure discretisation error ([G] Sec. VI assumes n = m)")


# -- output ------------------------------------------------------------------------------------

def _component(args, result: LoopResult) -> tuple[int, str]:
    m = result.force.shape[1]
    name = args.component or ("mz" if result.name.startswith("stewart SE(3)") else "fx")
    idx = COMPONENTS.index(name)
    if idx >= m:
        raise UsageError(f"--component {name} does not exist on a {m}-dimensional task space")
    return idx, name


UNITS = {"force": "N (planar, translation) or [N, N, N, N·m, N·m, N·m] (se3)",
         "work": "J", "torque": "N·m (revolute) or N (prismatic, Stewart legs)",
         "alpha": "rad"}


def _fig8(r: LoopResult):
    """The [G] Fig. 8 comparison when it applies (CCT on se3, body frame), else ``None``."""
    from ...studies.loops import wrench_from_skew_path
    if r.mapping != "cct" or r.space != "se3" or r.frame != "body" or not r.k_symmetric:
        return None
    return wrench_from_skew_path(r)


def _summary(label: str, r: LoopResult) -> dict:
    out = {"case": label, **r.summary()}
    fig8 = _fig8(r)
    if fig8 is not None:
        out["skew_wrench_max_relative_difference"] = fig8[1]
    return out


def _table(results: dict[str, LoopResult], info: dict) -> str:
    first = next(iter(results.values()))
    head = (f"{first.name}: {first.steps} steps, space {first.space}, frame {first.frame}, "
            f"joint closure |θ_N − θ_0| = {first.joint_closure:.2e}")
    if "note" in info:
        head += "\nnote: " + info["note"]
    if "leg_pairing" in info:
        head += "\nleg pairing: " + ", ".join(info["leg_pairing"])
    unit = "N" if first.force.shape[1] < 6 else "|F|"
    lines = [head, f"{'case':<14}{'force_closure':>16}{'work_cartesian':>16}{'work_joint':>14}"
                   f"{'torque_closure':>16}",
             f"{'':<14}{unit:>16}{'J':>16}{'J':>14}{'':>16}"]
    for label, r in results.items():
        lines.append(f"{label:<14}{r.force_closure:>16.4e}{r.work_cartesian:>16.4e}"
                     f"{r.work_joint:>14.4e}{r.torque_closure:>16.4e}")
    fig8 = [(label, _fig8(r)) for label, r in results.items()]
    fig8 = [(label, f[1]) for label, f in fig8 if f is not None]
    if fig8:
        lines.append("Fig. 8, wrench from skew(K_C) (44) vs the integrated wrench, largest "
                     "difference / largest wrench: "
                     + ", ".join(f"{lb} {d:.2e}" for lb, d in fig8))
    return "\n".join(lines)


def _write_csv(path: Path, results: dict[str, LoopResult]) -> None:
    first = next(iter(results.values()))
    m, n = first.force.shape[1], first.tau.shape[1]
    cols = ["case", "step", "alpha_rad"] + [f"force_{COMPONENTS[i]}" for i in range(m)] + \
        [f"tau_{j + 1}" for j in range(n)] + [f"theta_{j + 1}" for j in range(n)] + \
        ["W_cartesian", "W_joint"]
    with open(path, "w", encoding="utf-8", newline="") as fh:
        fh.write(",".join(cols) + "\n")
        for label, r in results.items():
            block = np.column_stack([np.arange(r.steps + 1), r.alpha, r.force, r.tau, r.theta,
                                     r.W_cartesian, r.W_joint])
            # the one CSV number format (textio), each row prefixed with its case
            fh.write("".join(f"{label},{line}\n"
                             for line in format_csv_rows(block).splitlines()))


def _plot(path: Path, results: dict[str, LoopResult], args) -> None:
    """The ``--plot`` figure (:func:`stiffness_pin.plots.plot_loops`), with the Fig. 8 curve
    recovered from skew(K_C) (44) for a single CCT case on SE(3) in the body frame."""
    from ...plots import plot_loops

    first = next(iter(results.values()))
    idx, comp = _component(args, first)
    fig8 = {}
    if len(results) == 1:
        label, r = next(iter(results.items()))
        skew = _fig8(r)
        if skew is not None:
            fig8[label] = skew[0]
    plot_loops(results, idx, comp, path, fig8=fig8,
               load=f"τ0 = {format_vector(first.tau[0], '.4g')}")


def run(args: argparse.Namespace) -> int:
    if args.plot is not None:
        check_plot_path(args.plot)  # before any work or any file is written
    if args.csv is not None:
        check_output_path(args.csv, "--csv")  # an empty name or a folder: before the work
    progress = Progress(args.steps + 1, "loop: inverse kinematics", args.quiet, min_total=5000)
    try:
        results, info = _run_cases(args, progress)
    finally:
        progress.close()
    first = next(iter(results.values()))
    _component(args, first)  # validate --component before writing anything
    if args.csv is not None:
        atomic_write(args.csv, lambda tmp: _write_csv(tmp, results))
    if args.plot is not None:
        atomic_write(args.plot, lambda tmp: _plot(tmp, results, args))
    if args.format == "json":
        body = {**info, "order": JSON_ORDER, "units": UNITS}
        if len(results) == 1 and not args.all:
            label, r = next(iter(results.items()))
            body.update(_summary(label, r))
        else:
            body.update({"steps": first.steps, "cases": [_summary(lb, r)
                                                         for lb, r in results.items()]})
        print_json(body)
    else:
        sys.stdout.write(_table(results, info) + "\n")
    return 0
