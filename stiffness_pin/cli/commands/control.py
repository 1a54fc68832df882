"""``stiffness-pin control ROBOT``: simulate the variable-stiffness passivity control ([G] (83)).

Closed loop [G] (81) with Pinocchio dynamics, ``τ_c = g(θ) − D θ̇ − ∫_{θ0}^{θ} K_ctrl dθ`` (the
restoring sign, see :mod:`stiffness_pin.control`), driven by a tip wrench (``--wrench`` in
``--wrench-frame``, default world_aligned: the one load rule), a joint torque or a guiding hand
that takes two joints around a closed cycle. Before the run K_ctrl is checked for symmetry and
exactness (84); after it the energy figures are printed: supplied, dissipated,
storage change (with V_f when it exists), the passivity margin and the integrator's balance error.

K_ctrl is an expression (see ``EXPRESSION_HELP``) or a file (``read_stiffness_file``): ``.json``
holding ``{"k_ctrl": "EXPR"}`` or ``{"k_ctrl": [["EXPR", ...], ...]}`` (entries expressions or
numbers), any other file holding the expression as text (``#`` starts a comment). Without
``--k-ctrl`` the exact default ``20·diag(1 + d_i²)`` N·m/rad (``d_i = θ_i − θ0_i``) is used.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

# The numerical modules are imported inside the functions that use them, for start-up
# time: registering the parser (stiffness-pin --help) imports no Pinocchio or scipy.
from ...control.options import DEFAULT_RTOL, EXPRESSION_HELP, MAX_DURATION, MAX_SAMPLES
from ...errors import InvalidInputError
from ...options import SPACE_DIM
from ...validation import as_stiffness_matrix
from ..arguments import (
    add_configuration_arguments,
    add_frame_argument,
    add_space_argument,
    add_wrench_arguments,
    integer_type,
    number_type,
    parse_configuration,
    parse_floats,
    shown,
)
from ..errors import UsageError
from ..output import atomic_write, print_json
from ..progress import Progress

if TYPE_CHECKING:
    from ...control import ControlRun

PLOT_SUFFIXES = (".png", ".pdf", ".svg")
DEFAULT_DAMPING = 0.2
DEFAULT_DURATION = 10.0
DEFAULT_FORCE = 5.0
DEFAULT_FREQUENCY = 0.5


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "control", help="simulate the passivity-based variable-stiffness control ([G] (83))",
        description="Simulate the closed loop [G] (81) of ROBOT (a built-in name or a URDF path) "
        "with Pinocchio dynamics under the joint control law (83), tau_c = g(theta) - D dtheta - "
        "int_{theta0}^{theta} K_ctrl dtheta (restoring sign), driven by a sinusoidal tip wrench "
        "of amplitude --wrench in --wrench-frame (default "
        f"{DEFAULT_FORCE:g} N along world x at {DEFAULT_FREQUENCY:g} Hz), a joint torque, or a "
        "guiding hand around a closed cycle (--cycle). --frame is the frame of the reported "
        "wrench. K_ctrl is checked for symmetry and "
        "exactness (84) first; then the energy figures: supplied, dissipated, storage change "
        "W = 1/2 dtheta^T M dtheta + V_f, passivity margin and the integrator's balance error. "
        "SI units, rad.",
        epilog="Example: stiffness-pin control two-link --k-ctrl "
        "'diag(20 + 10*sin(theta2), 10 + 20*cos(theta1))' --cycle 0.3 --damping 0.05. " +
        EXPRESSION_HELP)
    p.add_argument("robot", metavar="ROBOT",
                   help="a built-in robot name (see 'stiffness-pin robots'), an erd: name "
                   "(see 'stiffness-pin robots --all') or a URDF path")
    p.add_argument("--tip", help="tip frame (default: the catalog's tip, or the tip of a chain; "
                   "a branched tree needs it)")
    _add_law_arguments(p)
    _add_excitation_arguments(p)
    _add_cycle_arguments(p)
    _add_output_arguments(p)
    p.set_defaults(func=run)


def _add_law_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--k-ctrl", metavar="EXPR|FILE",
                   help="the commanded joint stiffness K_ctrl(theta), N·m/rad: an expression or a "
                   "file (.json {\"k_ctrl\": ...} or a text file); default the exact "
                   "20*diag(1 + d1**2, ..., 1 + dn**2)")
    add_configuration_arguments(p, "--q0")
    p.add_argument("--start", metavar="Q",
                   help="initial configuration, the grammar of --q0 (default: --q0)")
    p.add_argument("--damping", default=str(DEFAULT_DAMPING), metavar="D",
                   help="D, N·m·s/rad: a scalar or nv comma-separated values (diagonal); "
                   f"default {DEFAULT_DAMPING:g}")


def _add_excitation_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--duration", type=number_type("--duration"), default=None, metavar="S",
                   help=f"simulated time, s (default {DEFAULT_DURATION:g}, or the cycle time + "
                   "2 s with --cycle)")
    add_wrench_arguments(p)
    p.add_argument("--torque", metavar="TAU",
                   help="joint torque amplitude, nv comma-separated values (N·m), applied as "
                   "TAU sin(2 pi f t); write --torque=-5,0 when the first value is negative "
                   "(likewise --wrench=, --q0=, --start=); --wrench is the amplitude of F "
                   "sin(2 pi f t)")
    p.add_argument("--frequency", type=number_type("--frequency"),
                   default=DEFAULT_FREQUENCY, metavar="HZ",
                   help=f"frequency of --wrench/--torque, Hz (default {DEFAULT_FREQUENCY:g})")
    add_frame_argument(p)
    add_space_argument(p)


def _add_cycle_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--cycle", type=number_type("--cycle"), metavar="A",
                   help="drive joints --joints around a closed cycle of amplitude A rad with a "
                   "guiding hand (PD on the reference) instead of the default wrench")
    p.add_argument("--joints", default="1,2", metavar="I,J",
                   help="the two joints (1-based) of --cycle (default 1,2)")
    p.add_argument("--period", type=number_type("--period"), default=4.0, metavar="S",
                   help="time per cycle, s (default 4)")
    p.add_argument("--cycles", type=integer_type("--cycles"), default=1, metavar="N",
                   help="number of cycles (default 1)")
    p.add_argument("--reverse", action="store_true", help="run the cycle the other way round")
    p.add_argument("--hand-stiffness", type=number_type("--hand-stiffness"),
                   default=200.0, metavar="K",
                   help="stiffness of the guiding hand, N·m/rad (default 200)")
    p.add_argument("--hand-damping", type=number_type("--hand-damping"), default=1.0, metavar="D",
                   help="damping of the guiding hand, N·m·s/rad (default 1)")


def _add_output_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--rtol", type=number_type("--rtol"), default=DEFAULT_RTOL,
                   help=f"solve_ivp (DOP853) relative tolerance (default {DEFAULT_RTOL:g})")
    p.add_argument("--atol", type=number_type("--atol"), default=None,
                   help="absolute tolerance (default: equal to --rtol)")
    p.add_argument("--samples", type=integer_type("--samples"),
                   default=401, help=f"output samples (default 401, at most {MAX_SAMPLES})")
    p.add_argument("--plot", metavar="FILE",
                   help="write the energy curves (.png, .pdf or .svg; needs matplotlib)")
    p.add_argument("--format", choices=("table", "json"), default="table",
                   help="output: a table for people (default) or one JSON object")
    p.add_argument("--quiet", action="store_true", help="no progress line on stderr")


# -- argument parsing ---------------------------------------------------------------------------

def _usage(exc: InvalidInputError, option: str) -> UsageError:
    """The library's error as a one-line usage error naming the option (not the parameter)."""
    return UsageError(f"{option}: {str(exc).removeprefix('k_ctrl: ')}")


def read_k_ctrl(text: str | None, n: int, theta0: np.ndarray):
    """``(K_ctrl callable, expression text, source)`` from ``--k-ctrl``: an expression, or a file
    when the text names one (``.json``, ``.txt`` and ``.expr`` always mean a file)."""
    from ...control import (
        default_stiffness_expression,
        parse_stiffness_expression,
        read_stiffness_file,
    )
    if text is None:
        expr = default_stiffness_expression(n)
        return parse_stiffness_expression(expr, n, theta0), expr, "default"
    path = Path(text)
    looks_like_file = path.suffix.lower() in (".json", ".txt", ".expr")
    source, expr = "expression", text
    try:
        # a file (any kind: stat only, never opened here) goes to the bounded reader, which
        # refuses a FIFO or a device at once
        if looks_like_file or (path.suffix and path.exists()):
            source, expr = f"file {text}", read_stiffness_file(text)
        field = parse_stiffness_expression(expr, n, theta0)
        field(np.asarray(theta0, dtype=float))  # evaluated once: shapes of @, finiteness
        return field, expr, source
    except InvalidInputError as exc:
        raise _usage(_without_content(exc, expr, source), "--k-ctrl") from None
    except (ValueError, TypeError, ArithmeticError) as exc:  # numpy: shapes of @, domains
        reason = " ".join(str(exc).split())[:160]
        what = f"the expression in {source}" if source != "expression" else "the expression"
        raise UsageError(f"--k-ctrl: {what} cannot be evaluated at the rest point "
                         f"({reason})") from None


def _without_content(exc: InvalidInputError, expr: str, source: str) -> InvalidInputError:
    """A file's expression is never echoed: its text in the message becomes the file name."""
    if source.startswith("file "):
        msg = str(exc).replace(repr(expr), f"the expression of {source}").replace(
            expr, "…")
        return InvalidInputError(msg)
    return exc


def _coordinates(robot, text: str, option: str, degrees: bool) -> np.ndarray:
    """``--q0``/``--start``: the grammar of ``--q`` (:func:`parse_configuration`), as joint
    coordinates θ; errors name ``option``."""
    try:
        return parse_configuration(robot, text, degrees)[1]
    except UsageError as exc:
        raise UsageError(str(exc).replace("--q:", f"{option}:", 1)) from None


#: the settling time after a guided cycle (s): the default duration is cycles × period + this
SETTLE_TIME = 2.0


def _positive(value: float | None, option: str) -> None:
    if value is not None and not (np.isfinite(value) and value > 0):
        raise UsageError(f"{option}: must be a positive number, got {value}")


def _check_plot_target(path: str | None) -> None:
    if path is None:
        return
    if Path(path).suffix.lower() not in PLOT_SUFFIXES:
        raise UsageError(f"--plot: the file must end in {', '.join(PLOT_SUFFIXES)}; got "
                         f"{shown(path)}")
    folder = Path(path).parent
    if str(folder) and not folder.is_dir():
        raise UsageError(f"--plot: folder {str(folder)!r} does not exist")
    from ..output import private_matplotlib_config

    private_matplotlib_config()  # an unwritable HOME: no matplotlib lines on stderr
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        raise UsageError("--plot needs matplotlib: pip install 'stiffness-pin[plot]' "
                         "(or pip install matplotlib)") from None


def _check_options(args: argparse.Namespace) -> None:
    """The numbers every run needs, refused before the robot is loaded."""
    for opt in ("duration", "period", "frequency", "rtol", "atol", "hand_stiffness"):
        _positive(getattr(args, opt), "--" + opt.replace("_", "-"))
    if args.duration is not None and args.duration > MAX_DURATION:
        raise UsageError(f"--duration: at most {MAX_DURATION:g} s (the integration would not "
                         f"end in reasonable time), got {args.duration:g}")
    if args.hand_damping is not None and not (np.isfinite(args.hand_damping)
                                              and args.hand_damping >= 0):
        raise UsageError(f"--hand-damping: must be non-negative, got {args.hand_damping}")
    if not 2 <= args.samples <= MAX_SAMPLES:
        raise UsageError(f"--samples: from 2 to {MAX_SAMPLES}, got {args.samples}")
    if args.cycles < 1:
        raise UsageError(f"--cycles: at least 1, got {args.cycles}")
    if args.cycle is not None and args.duration is None \
            and args.cycles * args.period + SETTLE_TIME > MAX_DURATION:
        raise UsageError(f"--cycles × --period: {args.cycles} cycles of {args.period:g} s "
                         f"(+{SETTLE_TIME:g} s to settle) exceed the {MAX_DURATION:g} s bound of "
                         "the simulated time; fewer cycles or a shorter --period")
    if args.cycle is not None and not (np.isfinite(args.cycle) and args.cycle > 0):
        raise UsageError(f"--cycle: the amplitude must be a positive number of rad, "
                         f"got {args.cycle}")
    _check_plot_target(args.plot)


def _damping_matrix(text: str, n: int) -> np.ndarray:
    damping = parse_floats(text, "--damping")
    try:
        return as_stiffness_matrix("--damping", float(damping[0]) if damping.size == 1
                                   else damping, n)
    except InvalidInputError as exc:
        raise UsageError(str(exc)) from None


def _guided_cycle(args: argparse.Namespace, n: int, center: np.ndarray):
    """``(GuidedCycle, its description)`` of ``--cycle``."""
    from ...control import GuidedCycle
    ij = parse_floats(args.joints, "--joints", 2)
    if not np.all(ij == np.round(ij)) or ij.min() < 1 or ij.max() > n or ij[0] == ij[1]:
        raise UsageError(f"--joints: two different joint numbers in 1..{n}, "
                         f"got {shown(args.joints)}")
    hand = GuidedCycle(center=center, amplitude=args.cycle, period=args.period,
                       cycles=args.cycles, joints=(int(ij[0]) - 1, int(ij[1]) - 1),
                       hand_stiffness=args.hand_stiffness, hand_damping=args.hand_damping,
                       direction=-1 if args.reverse else 1)
    described = {"amplitude_rad": args.cycle, "period_s": args.period, "cycles": args.cycles,
                 "joints": [int(ij[0]), int(ij[1])],
                 "direction": "reverse" if args.reverse else "forward",
                 "hand_stiffness": args.hand_stiffness, "hand_damping": args.hand_damping}
    return hand, described


def _excitation(args: argparse.Namespace, n: int, space: str, center: np.ndarray):
    """``(joint_torque, tip_wrench, hand, description)``: the inputs of the run."""
    from ...control import sinusoid
    wrench_fn = torque_fn = hand = None
    excitation: dict = {}
    if args.cycle is not None:
        hand, excitation["cycle"] = _guided_cycle(args, n, center)
    if args.wrench is not None or (args.torque is None and args.cycle is None):
        if args.wrench is None:
            F = np.zeros(SPACE_DIM[space])
            F[0] = DEFAULT_FORCE
        else:
            F = parse_floats(args.wrench, "--wrench", SPACE_DIM[space])
        wrench_fn = sinusoid(F, args.frequency)
        excitation["tip_wrench"] = {"amplitude": F, "frequency_hz": args.frequency,
                                    "wrench_frame": args.wrench_frame, "space": space,
                                    "default": args.wrench is None}
    if args.torque is not None:
        tau = parse_floats(args.torque, "--torque", n)
        torque_fn = sinusoid(tau, args.frequency)
        excitation["joint_torque"] = {"amplitude": tau, "frequency_hz": args.frequency}
    if hand is not None:
        user_torque = torque_fn

        def torque_fn(t, theta, v, _h=hand, _u=user_torque):  # the hand plus any --torque
            return _h(t, theta, v) + (0.0 if _u is None else _u(t, theta, v))

    return torque_fn, wrench_fn, hand, excitation


# -- the command ---------------------------------------------------------------------------------

def run(args: argparse.Namespace) -> int:
    from ...control import VariableStiffnessController, simulate
    from ...robot import load_robot
    _check_options(args)
    robot = load_robot(args.robot, tip=args.tip)
    n = robot.nv
    theta0 = _coordinates(robot, args.q0, "--q0", args.degrees)
    start = None if args.start is None else _coordinates(robot, args.start, "--start",
                                                         args.degrees)
    k_ctrl, expr, source = read_k_ctrl(args.k_ctrl, n, theta0)
    D = _damping_matrix(args.damping, n)
    controller = VariableStiffnessController(robot, k_ctrl, damping=D, theta0=theta0)

    space = args.space or robot.default_space
    torque_fn, wrench_fn, hand, excitation = _excitation(
        args, n, space, theta0 if start is None else start)
    duration = args.duration
    if duration is None:
        duration = hand.cycle_time + SETTLE_TIME if hand is not None else DEFAULT_DURATION
    atol = args.rtol if args.atol is None else args.atol

    bar = Progress(100, f"control {robot.name}", quiet=args.quiet or args.format == "json")
    try:
        result = simulate(controller, duration, wrench_fn, wrench_frame=args.wrench_frame,
                          frame=args.frame, space=space, theta_start=start,
                          joint_torque=torque_fn, samples=args.samples, rtol=args.rtol, atol=atol,
                          progress=lambda f: bar.update(int(100 * min(f, 1.0))))
    finally:
        bar.close()

    out = {"order": "linear-angular", "k_ctrl": {"expression": expr, "source": source},
           "damping": D, "excitation": excitation, **result.summary()}
    if args.plot:
        atomic_write(args.plot, lambda tmp: _plot(result, tmp, Path(args.plot).suffix[1:]))
        out["plot"] = args.plot
    if args.format == "json":
        print_json(out)
    else:
        _print_table(out, result)
    return 0


def _print_table(out: dict, run: ControlRun) -> None:
    print(f"Variable-stiffness passivity control (83) on {out['robot']}, "
          f"{out['duration_s']:g} s, DOP853 rtol {out['integrator']['rtol']:g}, "
          f"atol {out['integrator']['atol']:g} ({out['integrator']['nfev']} evaluations)")
    print(f"  K_ctrl ({out['k_ctrl']['source']}): {out['k_ctrl']['expression']}")
    print(f"  (84) {run.field_check.describe()}")
    print(f"  excitation: {', '.join(out['excitation']) or 'none'}")
    print(f"  storage: {out['storage_kind']}")
    bal = out["balance_error_max_J"]
    rows = [("supplied energy  int tau_e.dtheta dt", out["supplied_J"]),
            ("dissipated       int dtheta.D.dtheta dt", out["dissipated_J"]),
            ("storage change   W(T) - W(0)", out["storage_change_J"]),
            ("passivity margin E_in - dW, at T", out["passivity_margin_final_J"]),
            ("passivity margin, minimum over t", out["passivity_margin_min_J"]),
            ("energy generated (-min margin)", out["energy_generated_J"]),
            ("balance error  max|dW - (E_in - E_d)|", bal),
            ("balance error with int phi.dtheta dt", out["kinetic_balance_error_max_J"])]
    for label, value in rows:
        shown = "n/a (no V_f)" if value is None else f"{value:.6g} J"
        print(f"  {label:<40s} {shown:>16s}")
    print(f"  {'path dependence max|phi - segment int|':<40s} "
          f"{out['path_dependence_max']:>12.3g} N·m")
    verdict = "PASSIVE" if out["passive"] else "NOT PASSIVE"
    print(f"  verdict: {verdict} (margin ≥ −1e-6 × energy scale at every sample)")
    if "plot" in out:
        print(f"  plot: {out['plot']}")


def _plot(run: ControlRun, path: Path, fmt: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax, bx) = plt.subplots(2, 1, figsize=(8, 6.5), sharex=True)
    ax.plot(run.t, run.supplied, label="supplied ∫ τ_eᵀ v dt (v = dθ/dt)")
    ax.plot(run.t, run.dissipated, label="dissipated ∫ vᵀ D v dt")
    ax.plot(run.t, run.storage_change, label="storage change W − W(0)")
    ax.plot(run.t, run.kinetic, ":", label="kinetic ½ vᵀ M v")
    ax.set_ylabel("energy (J)")
    kind = "V_f" if run.potential_exists else "candidate V (K_ctrl not conservative)"
    ax.set_title(f"{run.robot}: passivity control (83), storage with {kind}")
    ax.legend(loc="best", fontsize=8)
    bx.plot(run.t, run.passivity_margin, label="passivity margin E_in − ΔW (≥ 0 if passive)")
    bx.plot(run.t, run.kinetic_balance_error, label="integrator balance error")
    bx.axhline(0.0, color="k", lw=0.5)
    bx.set_xlabel("t (s)")
    bx.set_ylabel("energy (J)")
    bx.legend(loc="best", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, format=fmt)
    plt.close(fig)
