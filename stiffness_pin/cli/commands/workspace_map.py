"""``stiffness-pin map ROBOT``: a workspace stiffness map (CSV, optional .npz, a summary).

The computation is :func:`stiffness_pin.workspace.stiffness_map` (the same numbers for the same
``--wrench``: the load is read in ``--wrench-frame``, default world_aligned, as everywhere); this
module parses the options with the shared registrations of :mod:`..arguments`, writes the files
atomically and prints the summary.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import os
import sys
from pathlib import Path

import numpy as np

from ...errors import InvalidInputError
from ...options import SPACE_DIM
from ...quantities import is_positive_definite

# The numerical modules are imported inside the functions that use them, for start-up
# time: registering the parser (stiffness-pin --help) imports no Pinocchio, scipy or Dask.
from ...workspace.options import DASK_CONNECT_TIMEOUT, MAX_DASK_TIMEOUT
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
    integer_type,
    number_type,
    parse_configuration,
    parse_floats,
    parse_grid_axes,
    parse_integer,
    parse_joint_stiffness,
    parse_matrix_option,
    parse_max_condition,
    robot_from_args,
    shown,
)
from ..errors import UsageError
from ..link_model import link_model_of_args, print_link_model
from ..links import add_flexible_arguments, flexible_notes, flexible_options, map_flexible
from ..output import (
    JSON_ORDER,
    atomic_write,
    check_output_path,
    check_plot_path,
    format_vector,
    json_text,
    to_jsonable,
)
from ..progress import Progress
from ..scene import (
    add_scene_argument,
    check_scene_options,
    check_scene_path,
    map_cloud_of,
    scene_bytes,
    write_scene_file,
)

#: the most uniform samples of one run, and the most grid configurations
MAX_SAMPLES = 100_000_000
MAX_GRID = 10_000_000


# long: one add_argument per option of the command, in the order of --help
def register(subparsers) -> None:
    p = subparsers.add_parser(
        "map", help="workspace stiffness map: CCT stiffness under a load over many configurations",
        description="Evaluate the Cartesian stiffness (CCT, [G] (32), by default) of ROBOT under "
        "a tip load at N configurations drawn uniformly inside the joint limits (seeded), or on "
        "a grid over chosen joints (the others at --q). For each: tip position, condition "
        "number of J, tip deflection (mm, mrad), the smallest force-only translational "
        "stiffness (of (C_tt)^-1, the tip free to rotate) and its direction, and the largest. "
        "Writes a CSV (and .npz with --npz) atomically and prints a summary. Singular "
        "configurations are counted and reported (--singular mask, the default of a map).",
        epilog="Example: stiffness-pin map panda -n 100000 --wrench 0,0,-50,0,0,0 --workers 2 "
        "-o panda_map.csv")
    add_robot_arguments(p)
    p.add_argument("-n", "--samples", type=integer_type("-n/--samples", 1, MAX_SAMPLES + 1),
                   default=None, metavar="N",
                   help="number of uniform random configurations (default 1000)")
    p.add_argument("--seed", type=integer_type("--seed", 0, 2**63), default=0,
                   help="seed of the samples (default 0)")
    p.add_argument("--grid", action="append", default=[], metavar="JOINT=LO:HI:COUNT",
                   help="grid over a joint (repeat for more joints; the first is the slowest); "
                   "the other joints stay at --q (--degrees: bounds in degrees)")
    p.add_argument("--floor", type=number_type("--floor"), default=None, metavar="Z",
                   help="drop the configurations with a link origin below the plane z = Z (m, "
                   "world frame); counted in the summary; the rows are numbered after the "
                   "filters")
    p.add_argument("--collision", action="store_true",
                   help="drop the self-colliding configurations (the URDF's collision geometry, "
                   "pairs excluded by the robot's SRDF when example-robot-data ships one, else "
                   "the adjacent links); counted in the summary")
    add_configuration_arguments(p, "--q")
    add_joint_stiffness_argument(p)
    add_wrench_arguments(p)
    add_frame_argument(p)
    add_space_argument(p)
    add_mapping_argument(p)
    p.add_argument("--c", metavar="C", help="ECT vector c of [G] (58) (m comma-separated "
                   "values), for --mapping ect")
    p.add_argument("--S", metavar="S", dest="S", help="the symmetric term S of [G] (51) (a "
                   "scalar, nv values or a matrix file), for --mapping symmetric")
    add_solve_arguments(p, singular="mask")  # a sweep counts its singular samples
    p.add_argument("-o", "--output", metavar="FILE.csv", default=None,
                   help="CSV file to write (default: none, the summary only; '-': the CSV on "
                   "standard output, the summary then on standard error)")
    p.add_argument("--npz", metavar="FILE.npz", help="also write all arrays (including K_C) "
                   "to this NumPy archive (holds the whole map in memory, about 1-2 kB a "
                   "sample; the CSV and the summary alone are streamed, in memory independent "
                   "of N)")
    p.add_argument("--workers", type=integer_type("--workers", 1), default=1, metavar="N",
                   help="worker processes (default 1); results are identical for any N")
    p.add_argument("--dask", metavar="ADDRESS", default=None,
                   help="run the chunks on Dask distributed: 'local' (a LocalCluster of --workers "
                   "processes, one thread each, on 127.0.0.1, at most one per core unless "
                   "--oversubscribe) or a running scheduler's tcp://HOST:PORT (or HOST:PORT; "
                   "no other scheme); the files are byte-identical to the process pool's")
    p.add_argument("--dask-timeout", type=number_type("--dask-timeout", lo=0),
                   default=DASK_CONNECT_TIMEOUT, metavar="S",
                   help=f"seconds to wait for the Dask scheduler and its first worker, in (0, "
                   f"{MAX_DASK_TIMEOUT:g}] (default {DASK_CONNECT_TIMEOUT:g})")
    p.add_argument("--oversubscribe", action="store_true",
                   help="with --dask local: start --workers processes even beyond the number of "
                   "cores (the default caps them at the core count, as the process pool does)")
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")
    p.add_argument("--plot", metavar="FILE.png",
                   help="draw the tip positions coloured by --color, the softest samples marked; "
                   "a heat map over the grid for --grid over two joints (needs matplotlib; holds "
                   "the whole map in memory like --npz)")
    p.add_argument("--color", choices=("k_min", "deflection"), default="k_min",
                   help="what --plot colours by: k_min (N/m, default) or the deflection (mm)")
    add_scene_argument(p, ", drawn at the robot's q0, with the map's tip points coloured by "
                       "k_min (holds the whole map in memory like --npz)")
    add_stiffness_check_argument(p)
    add_flexible_arguments(p)
    add_format_argument(p)
    p.set_defaults(func=run)


def _theta(args: argparse.Namespace, robot) -> tuple[np.ndarray, dict]:
    """The joint coordinates of the run (N, nv) and how they were chosen."""
    from ...workspace import GridAxis, grid_theta, sample_theta
    if args.grid:
        if args.samples is not None:
            raise UsageError("give either -n/--samples or --grid, not both")
        axes = parse_grid_axes(args.grid)
        if args.degrees:
            ang = dict(zip(robot.joint_names, angular_coordinates(robot), strict=True))
            axes = [GridAxis(a.joint, *(np.deg2rad([a.lower, a.upper]) if ang.get(a.joint)
                                        else (a.lower, a.upper)), a.count) for a in axes]
        _, base, label = parse_configuration(robot, args.q, args.degrees)
        total = math.prod(a.count for a in axes) if axes else 0  # Python ints: no overflow
        if total > MAX_GRID:
            raise UsageError(f"--grid: {total} configurations is too many (limit {MAX_GRID})")
        check_map_size(robot, total, "--grid", keep_all=_keeps_all(args))
        try:
            theta = grid_theta(robot, axes, base)
        except InvalidInputError as exc:
            raise UsageError(f"--grid: {exc}") from None
        return theta, {"kind": "grid", "axes": [a.__dict__ for a in axes], "base": base,
                        "base_source": label}
    n = 1000 if args.samples is None else args.samples
    if not 1 <= n <= MAX_SAMPLES:
        raise UsageError(f"-n/--samples must be an integer from 1 to {MAX_SAMPLES}, got "
                         f"{shown(n)}")
    if not 0 <= args.seed < 2**63:
        raise UsageError(f"--seed must be an integer in [0, 2**63), got {shown(args.seed)}")
    check_map_size(robot, n, "-n/--samples", keep_all=_keeps_all(args))
    return sample_theta(robot, n, args.seed), {"kind": "uniform", "samples": n,
                                                 "seed": args.seed}


def _filtered(args: argparse.Namespace, robot, theta: np.ndarray) -> tuple[np.ndarray, dict]:
    """``--floor`` and ``--collision``: the configurations kept and what was dropped (the
    collision check runs on those above the floor only)."""
    from ...workspace import below_floor, collision_pairs_source, self_colliding

    drawn = theta.shape[0]
    out = {"drawn": drawn, "floor": args.floor, "below_floor": None,
           "collision": bool(args.collision), "self_colliding": None, "collision_pairs": None}
    if args.floor is not None:
        low = below_floor(robot, theta, args.floor)
        out["below_floor"] = int(low.sum())
        theta = theta[~low]
    if args.collision:
        hit = self_colliding(robot, theta) if theta.shape[0] else np.zeros(0, dtype=bool)
        out["self_colliding"] = int(hit.sum())
        out["collision_pairs"] = collision_pairs_source(robot)
        theta = theta[~hit]
    if theta.shape[0] == 0:
        raise InvalidInputError(
            f"every one of the {drawn} configurations was dropped ("
            + ", ".join(f"{out[k]} {w}" for k, w in (("below_floor", "below the floor"),
                                                    ("self_colliding", "self-colliding"))
                        if out[k] is not None) + "): nothing to map")
    return theta, out


def _mapping_terms(args: argparse.Namespace, robot, m: int):
    """``--c`` and ``--S`` for ``--mapping ect`` / ``symmetric`` (each only with its mapping)."""
    c = None if args.c is None else parse_floats(args.c, "--c", m)
    S = None if args.S is None else parse_matrix_option(robot, args.S, "--S")
    if c is not None and args.mapping != "ect":
        raise UsageError("--c is the ECT vector of [G] (58): give it with --mapping ect")
    if S is not None and args.mapping != "symmetric":
        raise UsageError("--S is the symmetric term of [G] (51): give it with --mapping "
                         "symmetric")
    if args.mapping == "ect" and c is None:
        raise UsageError(f"--mapping ect needs --c (the ECT vector, {m} comma-separated values)")
    if args.mapping == "symmetric" and S is None:
        raise UsageError("--mapping symmetric needs --S (a symmetric matrix, scalar or vector)")
    return c, S


# long: options checked before any work, the map streamed or held, then each file (CSV, npz, ...)
def run(args: argparse.Namespace) -> int:
    from ...workspace import iter_stiffness_map
    from ...workspace.dask_backend import dask_client
    if args.workers < 1:
        raise UsageError(f"--workers must be a positive integer, got {args.workers}")
    _check_dask(args)
    parse_max_condition(args.max_condition)
    robot = robot_from_args(args)
    space = args.space or robot.default_space
    m = SPACE_DIM[space]
    if robot.nv < m and not (args.links or args.passive):  # virtual joints add coordinates
        raise UsageError(f"{robot.name} has {robot.nv} joints for the {m} coordinates of space "
                         f"{space!r}: no finite stiffness to map; use --space translation")
    if space != "se3" and args.wrench_frame != "world_aligned":
        raise UsageError(f"--wrench-frame {args.wrench_frame}: on space {space!r} the load is a "
                         "force in world axes (world_aligned)")
    to_stdout = args.output == "-"  # the CSV on standard output, the summary on stderr
    csv_path = None if args.output is None or to_stdout else check_output_path(
        args.output, "--output")
    npz_path = check_output_path(args.npz, "--npz") if args.npz is not None else None
    plot_path = check_plot_path(args.plot) if args.plot is not None else None
    scene_path = check_scene_path(args)
    if scene_path is not None:
        check_scene_options(robot, space, args.mapping)
    Kt, k_label = parse_joint_stiffness(robot, args.joint_stiffness,
                                        allow_indefinite=args.allow_indefinite)
    wrench = None if args.wrench is None else parse_floats(args.wrench, "--wrench", m)
    c, S = _mapping_terms(args, robot, m)
    gravity, evaluator, flexible = map_flexible(args, robot)  # --gravity, --links, --passive
    theta, sampling = _theta(args, robot)
    theta, filters = _filtered(args, robot, theta)
    progress = Progress(theta.shape[0], f"map {robot.name}", quiet=args.quiet, min_total=5000)
    cluster = (dask_client(args.dask, workers=dask_workers(args), timeout=args.dask_timeout)
               if args.dask else contextlib.nullcontext())
    keep_all = _keeps_all(args)  # --npz, --plot and --scene need every row in memory
    try:
        with cluster as client:
            # the API's defaults are the command's: the same F gives the same numbers
            stream = iter_stiffness_map(
                robot, theta, Kt, wrench, wrench_frame=args.wrench_frame, frame=args.frame,
                space=space, mapping=args.mapping, c=c, S=S, gravity=gravity,
                max_condition=args.max_condition, singular=args.singular,
                progress=progress.update, workers=args.workers,
                csv=csv_path is not None or to_stdout, client=client, evaluator=evaluator)
            wmap = stream.collect() if keep_all else None
            summary = (_write_streamed(stream, csv_path, to_stdout) if wmap is None
                       else wmap.summary())
    finally:
        progress.close()
    if scene_path is not None:  # the bytes before any file, the file before the CSV on stdout
        write_scene_file(scene_path, scene_bytes(
            robot, robot.q0, Kt, wrench, wrench_frame=args.wrench_frame,
            flexible=flexible_options(args, robot), max_condition=args.max_condition,
            cloud=map_cloud_of(wmap)))
    if wmap is not None:
        _write_in_memory(wmap, (csv_path, npz_path, plot_path), robot, sampling, args.color,
                         filtered=filters["drawn"] != theta.shape[0], to_stdout=to_stdout)
    report = _meta(stream, robot, sampling)
    report["flexible"] = flexible
    report["link_model"] = link_model_of_args(args, robot)  # per arm, not per sample
    summary["filters"] = filters
    report.update(joint_stiffness_source=k_label,
                  joint_stiffness_positive_definite=is_positive_definite(Kt),
                  summary=summary,
                  csv="-" if to_stdout else None if csv_path is None else str(csv_path),
                  npz=None if npz_path is None else str(npz_path),
                  plot=None if plot_path is None else str(plot_path),
                  scene=None if scene_path is None else str(scene_path))
    _print_report(report, args.format, coordinate_units(robot), to_stderr=to_stdout)
    return 0


def _print_report(report: dict, fmt: str, units: str, *, to_stderr: bool = False) -> None:
    """The JSON object or the summary table, on standard error when the CSV has stdout."""
    with contextlib.redirect_stdout(sys.stderr) if to_stderr else contextlib.nullcontext():
        if fmt == "json":
            sys.stdout.write(json_text(report))
        else:
            _print_summary(report, units)


def _write_streamed(stream, csv_path: Path | None, to_stdout: bool = False) -> dict:
    """Consume the map's chunks as they arrive: their CSV rows go to the atomic temporary file of
    ``csv_path`` (when given) or to standard output (``to_stdout``), and only what the summary
    needs is kept (memory independent of N); returns the summary (that of
    ``WorkspaceMap.summary``)."""
    from ...workspace import MapSummary

    summary = MapSummary(stream)
    if to_stdout:
        for i, part in enumerate(stream):
            if i == 0:
                sys.stdout.write(stream.csv_header(part))
            sys.stdout.write(part.pop("csv"))
            summary.add(part)
        return summary.summary()
    if csv_path is None:
        for part in stream:
            summary.add(part)
        return summary.summary()

    def write_csv(p: Path) -> None:
        with open(p, "w", encoding="utf-8", newline="") as fh:
            for i, part in enumerate(stream):
                if i == 0:
                    fh.write(stream.csv_header(part))
                fh.write(part.pop("csv"))
                summary.add(part)
    atomic_write(csv_path, write_csv)
    return summary.summary()


def _write_in_memory(wmap, paths: tuple, robot, sampling: dict, color: str, *,
                     filtered: bool = False, to_stdout: bool = False) -> None:
    """``--npz`` / ``--plot`` (and the CSV with them) from the whole map held in memory
    (``filtered``: rows were dropped, so a grid is drawn as tip positions, not a heat map;
    ``to_stdout``: the CSV on standard output, after the files, so none when one fails)."""
    csv_path, npz_path, plot_path = paths
    if csv_path is not None:
        def write_csv(p: Path) -> None:
            with open(p, "w", encoding="utf-8", newline="") as fh:
                wmap.write_csv(fh)
        atomic_write(csv_path, write_csv)
    if npz_path is not None:
        atomic_write(npz_path, lambda p: _write_npz(p, wmap, robot, sampling))
    if plot_path is not None:
        atomic_write(plot_path, lambda p: _plot(p, wmap, robot, sampling, color, filtered))
    if to_stdout:
        wmap.write_csv(sys.stdout)


def _plot(path: Path, wmap, robot, sampling: dict, color: str, filtered: bool = False) -> None:
    """The ``--plot`` figure: a heat map for a grid over two joints (all of it kept), else the
    tip positions."""
    from ...plots import plot_workspace_map

    grid = None
    if sampling["kind"] == "grid" and len(sampling["axes"]) == 2 and not filtered:
        unit = dict(zip(robot.joint_names, angular_coordinates(robot), strict=True))
        grid = [(a["joint"], np.linspace(a["lower"], a["upper"], a["count"]),
                 "rad" if unit[a["joint"]] else "m") for a in sampling["axes"]]
    plot_workspace_map(wmap, color, path, grid=grid)


def _write_npz(path: Path, wmap, robot, sampling: dict) -> None:
    """``--npz``: every array of the map (K_C included) and the run's conventions as ``meta``."""
    with open(path, "wb") as fh:
        np.savez(
            fh, theta=wmap.theta, Q=wmap.Q, tip_position=wmap.tip_position,
            wrench=wmap.wrench, K=wmap.K, deflection=wmap.deflection,
            condition_number=wmap.condition_number, singular=wmap.singular,
            k_min=wmap.k_min, k_min_direction=wmap.k_min_direction, k_max=wmap.k_max,
            k_theta=wmap.k_theta, joint_names=np.array(wmap.joint_names),
            meta=np.array(json.dumps(to_jsonable(_meta(wmap, robot, sampling)))))


def _check_dask(args: argparse.Namespace) -> None:
    """``--dask``, ``--dask-timeout`` and ``--oversubscribe``, before any work: the schemes of
    :func:`~stiffness_pin.workspace.dask_backend.check_address` (``local``, TCP), a timeout in
    (0, 3600] s."""
    from ...workspace.dask_backend import check_address

    if args.dask is not None:
        try:
            args.dask = check_address(args.dask)
        except InvalidInputError:
            scheme = args.dask.split("://", 1)[0] if "://" in args.dask else None
            why = (f"the {scheme[:20]}:// scheme is not supported" if scheme and scheme != "tcp"
                   else "not a scheduler address")
            raise UsageError(f"--dask: {why}; expected 'local' or tcp://HOST:PORT, got "
                             f"{shown(args.dask)}") from None
    if not 0 < args.dask_timeout <= MAX_DASK_TIMEOUT:
        raise UsageError(f"--dask-timeout: expected seconds in (0, {MAX_DASK_TIMEOUT:g}], got "
                         f"{shown(args.dask_timeout)}")
    if args.oversubscribe and args.dask != "local":
        raise UsageError("--oversubscribe is for --dask local (the process pool and a running "
                         "scheduler have their own number of workers)")


def dask_workers(args: argparse.Namespace) -> int:
    """``--workers`` for ``--dask local``: at most the core count, unless ``--oversubscribe``."""
    return args.workers if args.oversubscribe else min(args.workers, os.cpu_count() or 1)


def _meta(wmap, robot, sampling: dict) -> dict:
    return {"command": "map", "robot": robot.name, "source": robot.source, "tip": robot.tip,
            "joint_names": wmap.joint_names, "locked": robot.locked, "frame": wmap.frame,
            "space": wmap.space, "mapping": wmap.mapping, "c": wmap.c, "S": wmap.S,
            "order": JSON_ORDER, "wrench_given": wmap.wrench_given,
            "wrench_frame": wmap.wrench_frame, "load": _load_words(wmap.wrench_frame),
            "joint_stiffness": wmap.k_theta, "gravity": wmap.gravity,
            "max_condition": wmap.max_condition, "policy": wmap.policy, "sampling": sampling,
            "units": {"theta": "rad (revolute), m (prismatic)", "tip_position": "m",
                      "deflection_mm": "mm", "rotation_mrad": "mrad", "k_min": "N/m",
                      "k_max": "N/m", "wrench": "N, N·m"}}


def _load_words(wrench_frame: str) -> str:
    """How the load is read (docs/conventions.md, "Loads"): a map is linear in each
    configuration, so the frame only says in which axes ``--wrench`` is written."""
    return {"world_aligned": "a force at the tip point in world axes (a weight, a tool force)",
            "body": "in the tip frame's axes (turns with the tip from one configuration to the "
                    "next)",
            "spatial": "in world axes, the moment about the world origin"}[wrench_frame]


def _print_summary(r: dict, units: str = "rad") -> None:
    s = r["summary"]
    drawn = s["filters"]["drawn"]
    how = (f"{drawn} uniform samples (seed {r['sampling']['seed']})"
           if r["sampling"]["kind"] == "uniform" else f"grid of {drawn} configurations")
    print(f"map          {r['robot']}, tip {r['tip']}: {how}")
    f = s["filters"]
    if f["floor"] is not None or f["collision"]:
        dropped = []
        if f["floor"] is not None:
            dropped.append(f"{f['below_floor']} below the floor z = {f['floor']:g} m")
        if f["collision"]:
            dropped.append(f"{f['self_colliding']} self-colliding (pairs: "
                           f"{_pairs_words(f['collision_pairs'])})")
        print(f"dropped      {'; '.join(dropped)}: {s['samples']} of {f['drawn']} mapped")
    print(f"load         {format_vector(r['wrench_given'], '.6g')} in {r['wrench_frame']} "
          f"({r['load']}); mapping {r['mapping']}, frame {r['frame']}, space {r['space']}")
    for line in flexible_notes(r["flexible"] or {}):
        print(line)
    print_link_model(r["link_model"])
    print(f"singular     {s['singular']} of {s['samples']} (J itself: "
          f"{s['singular_jacobian']}; K_θ - K_g, C or K_C to invert: "
          f"{s['singular'] - s['singular_jacobian']}; max_condition {r['max_condition']:g}, "
          f"--singular {r['policy']})")
    if s["not_positive_definite"]:
        print(f"unstable     {s['not_positive_definite']} of {s['samples']}: K_C not positive "
              "definite (buckled under the load), left out of the statistics below")
    rows = [("k_min (N/m)", "k_min"), ("k_max (N/m)", "k_max"),
            ("deflection (mm)", "deflection_mm"), ("rotation (mrad)", "rotation_mrad"),
            ("condition number", "condition_number")]
    print()
    print(f"  {'':<18} {'min':>12} {'median':>12} {'max':>12}")
    for label, key in rows:
        st = s.get(key)
        if st:
            print(f"  {label:<18} {st['min']:>12.5g} {st['median']:>12.5g} {st['max']:>12.5g}")
    for label, key in (("softest", "worst_k_min"), ("largest deflection", "worst_deflection")):
        w = s.get(key)
        if w:
            print()
            print(f"{label}: sample {w['sample']}, k_min = {w['k_min']:.5g} N/m along "
                  f"{format_vector(w['k_min_direction'], '.3f')} ({r['frame']} axes), "
                  f"deflection {w['deflection_mm']:.4g} mm, cond {w['condition_number']:.4g}")
            print(f"  theta {format_vector(w['theta'], '.4f')} {units}, "
                  f"tip {format_vector(w['tip_position'], '.4f')} m")
    print()
    if not r["joint_stiffness_positive_definite"]:
        print("K_theta is not positive definite (accepted with --allow-indefinite)")
    if r["csv"] or r["npz"] or r["plot"] or r["scene"]:
        names = ["the CSV to standard output" if r["csv"] == "-" else r["csv"], r["npz"],
                 r["plot"], r["scene"]]
        print("wrote " + ", ".join(x for x in names if x))
    else:
        print("no file written (-o FILE.csv writes the CSV, --npz FILE.npz the arrays)")


def _pairs_words(source: str) -> str:
    """The excluded collision pairs in words: the SRDF's file name, or adjacent links."""
    return (f"SRDF {Path(source.removeprefix('srdf:')).name}" if source.startswith("srdf:")
            else source)


def _keeps_all(args: argparse.Namespace) -> bool:
    """``--npz``, ``--plot`` and ``--scene`` need every row in memory; the CSV and the summary
    stream."""
    return args.npz is not None or args.plot is not None or args.scene is not None


def check_map_size(robot, n: int, option: str, *, keep_all: bool = True) -> None:
    """Refuse a map whose arrays would not fit in the available memory, before allocating.

    With ``keep_all`` (``--npz``, ``--plot``) the estimate counts the per-sample arrays the map
    keeps (K_C, angles, q, tip, deflection, the summary columns and the CSV text): about
    ``8 (m² + nq + 2 nv + 40) + 400`` bytes. Streamed (the CSV written chunk by chunk), only the
    angles and the summary's per-row scalars stay: about ``8 nv + 48`` bytes.
    """
    per_sample = (8 * (36 + robot.nq + 2 * robot.nv + 40) + 400 if keep_all
                  else 8 * robot.nv + 48)
    need = per_sample * n
    available = _available_memory()
    if available is not None and need > available:
        raise UsageError(
            f"{option}: {n} configurations need about {need / 1e9:.3g} GB, more than the "
            f"{available / 1e9:.3g} GB of memory available; map fewer at a time (-n with "
            "different --seed values)")


def _available_memory() -> int | None:
    """MemAvailable of /proc/meminfo (bytes), else the free pages; ``None`` if unknown."""
    try:
        with open("/proc/meminfo", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return parse_integer(line.split()[1], "MemAvailable") * 1024
    except (OSError, ValueError, IndexError, UsageError):
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return None
