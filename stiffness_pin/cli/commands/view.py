"""``stiffness-pin view ROBOT``: the stiffness drawn on the robot in the browser (viser).

A local viser server (:mod:`stiffness_pin.scene.viewer`) shows the robot's meshes placed by
Pinocchio, the force-only compliance ellipsoid at the tool point, the eigenscrew axes, the wrench
arrow, the deformed arm under the load and, with ``--map``, a workspace map's tip points coloured
by ``k_min``; joint sliders, a wrench input and layer toggles recompute the scene
(:func:`stiffness_pin.scene.layers.stiffness_scene`). The server listens on ``--host`` (default
127.0.0.1: loopback only, unreachable from other machines) and ``--port``; it runs until Ctrl-C
(exit 130) or SIGTERM (exit 143). A port in use is a usage error (exit 2), as is a missing viser
(``pip install "stiffness-pin[view]"``). viser and the view module are imported only here, when
the command runs.
"""

from __future__ import annotations

import argparse
import csv
import errno
import socket
import sys
import threading
from pathlib import Path

import numpy as np

from ...options import SPACE_DIM
from ..arguments import (
    add_configuration_arguments,
    add_joint_stiffness_argument,
    add_robot_arguments,
    add_wrench_arguments,
    integer_type,
    parse_configuration,
    parse_floats,
    parse_joint_stiffness,
    read_input_file,
    robot_from_args,
    shown,
)
from ..errors import UsageError
from ..links import add_flexible_arguments, flexible_options

#: the default port (viser's own default)
DEFAULT_PORT = 8080
#: the extra that installs viser
EXTRA = 'pip install "stiffness-pin[view]"'
#: the columns of a ``map -o`` CSV that the cloud uses (stiffness_pin.workspace.table)
MAP_COLUMNS = ("tip_x", "tip_y", "tip_z", "k_min")


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "view", help="the stiffness drawn on the robot in a browser (a local viser server)",
        description="Serve a 3D view of ROBOT in the browser (viser): its meshes placed by "
        "Pinocchio at Q, the force-only compliance ellipsoid at the tool point (semi-axes "
        "proportional to the square roots of the eigenvalues of C_tt, the scale in the panel), "
        "the eigenscrew axes with their pitches, the wrench arrow, the deformed arm under the "
        "wrench (static equilibrium, magnified by a stated factor) as a ghost, and with --map a "
        "workspace map's tip points coloured by k_min. Joint sliders, a wrench input and layer "
        "toggles recompute the stiffness on every change; a panel shows the principal "
        "stiffnesses, cond(J), the deflection and the equation used. Listens on loopback only "
        "unless --host says otherwise; Ctrl-C stops it. Needs viser: pip install "
        "\"stiffness-pin[view]\".",
        epilog="Example: stiffness-pin view ur5 --wrench 0,0,-50,0,0,0")
    add_robot_arguments(p)
    add_configuration_arguments(p, "--q")
    add_joint_stiffness_argument(p)
    add_wrench_arguments(p)
    add_flexible_arguments(p)
    p.add_argument("--map", metavar="MAP.csv",
                   help="a CSV written by 'stiffness-pin map -o': its tip points drawn as a "
                   "cloud coloured by k_min, with a colour bar")
    p.add_argument("--host", default="127.0.0.1",
                   help="address to listen on (default 127.0.0.1: loopback only, not reachable "
                   "from other machines; 0.0.0.0: every interface)")
    p.add_argument("--port", type=integer_type("--port", 0, 65536), default=DEFAULT_PORT,
                   metavar="N", help=f"TCP port (default {DEFAULT_PORT}; 0: a free port chosen "
                   "by the system); a port in use is an error")
    p.add_argument("--no-browser", action="store_true",
                   help="do not open a browser (print the URL only)")
    p.set_defaults(func=run)


def read_map(path: str, robot=None) -> tuple[np.ndarray, np.ndarray]:
    """The tip points ``(N, 3)`` (m) and ``k_min`` ``(N,)`` (N/m) of a ``map -o`` CSV; rows
    without a finite ``k_min`` (singular configurations) are left out. With ``robot``, a map
    whose joint columns are not the robot's (a map of another arm) is a usage error."""
    text = read_input_file(Path(path), "--map")
    rows = list(csv.reader(text.splitlines()))
    if not rows:
        raise UsageError(f"--map: {shown(path, 120)} is empty")
    header = [h.strip() for h in rows[0]]
    missing = [c for c in MAP_COLUMNS if c not in header]
    if missing:
        raise UsageError(f"--map: {shown(path, 120)} has no column {', '.join(missing)} (a CSV "
                         "written by 'stiffness-pin map -o' has them)")
    others = [] if robot is None else [j for j in robot.joint_names if j not in header]
    if others:
        raise UsageError(f"--map: {shown(path, 120)} is not a map of {robot.name} (no column "
                         f"{shown(others[0])}{' and more' if len(others) > 1 else ''}; a map of "
                         f"another robot's joints): write one with 'stiffness-pin map "
                         f"{robot.name} -o FILE'")
    index = [header.index(c) for c in MAP_COLUMNS]
    try:
        table = np.array([[r[i] for i in index] for r in rows[1:] if r], dtype=float)
    except (ValueError, IndexError):
        raise UsageError(f"--map: {shown(path, 120)}: a row of {', '.join(MAP_COLUMNS)} is not "
                         "numbers") from None
    table = table.reshape(-1, len(MAP_COLUMNS))
    table = table[np.all(np.isfinite(table), axis=1)]
    if not len(table):
        raise UsageError(f"--map: {shown(path, 120)} has no row with a finite k_min")
    return table[:, :3], table[:, 3]


def check_port(host: str, port: int) -> None:
    """Refuse a host that is not an address of this machine and a port that another program
    listens on, by binding a probe socket as the server will (viser would move to the next port
    silently, and on an address it cannot bind it never comes up). ``--port 0`` is probed too:
    the host is checked whatever the port."""
    try:
        infos = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)
    except (socket.gaierror, UnicodeError) as exc:
        raise UsageError(f"--host {shown(host)}: not an address of this machine ({exc})") \
            from None
    family, kind, proto, _, address = infos[0]
    with socket.socket(family, kind, proto) as probe:
        probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # as the server binds
        try:
            probe.bind(address)
        except OSError as exc:
            reason = exc.strerror or str(exc)
            if exc.errno == errno.EADDRNOTAVAIL:
                raise UsageError(f"--host {shown(host)}: not an address of this machine "
                                 f"({reason}; 127.0.0.1 is loopback, 0.0.0.0 every interface)") \
                    from None
            raise UsageError(f"--port {port}: cannot listen on {host}:{port} ({reason}; another "
                             "program uses it? choose another --port, or 0 for a free one)") \
                from None


def _inputs(args: argparse.Namespace):
    robot = robot_from_args(args)
    space = robot.default_space
    if space != "se3" and args.wrench_frame != "world_aligned":
        raise UsageError(f"--wrench-frame {args.wrench_frame}: on space {space!r} the wrench is a "
                         "force in world axes (world_aligned)")
    q, _, _ = parse_configuration(robot, args.q, args.degrees)
    K, _ = parse_joint_stiffness(robot, args.joint_stiffness)
    wrench = None if args.wrench is None else parse_floats(args.wrench, "--wrench",
                                                           SPACE_DIM[space])
    flexible = flexible_options(args, robot)
    cloud = None
    if args.map is not None:
        from ...scene.layers import map_cloud
        cloud = map_cloud(*read_map(args.map, robot))
    return robot, q, K, wrench, flexible, cloud


def run(args: argparse.Namespace) -> int:
    try:
        import viser  # noqa: F401  (the optional dependency: only this command needs it)
    except ImportError:
        raise UsageError(f"view needs viser, which is not installed: {EXTRA}") from None
    robot, q, K, wrench, flexible, cloud = _inputs(args)
    check_port(args.host, args.port)
    from ...scene.viewer import ViewOptions, serve

    options = ViewOptions(
        wrench_frame=args.wrench_frame,
        links=None if flexible is None else flexible.links,
        passive=() if flexible is None else flexible.passive,
        gravity=False if flexible is None else flexible.gravity,
        cloud=cloud)
    with serve(robot, q, K, wrench, args.host, args.port, options,
               log=lambda line: print(f"stiffness-pin: note: {line}", file=sys.stderr,
                                      flush=True)) as view:
        if view.port != args.port and args.port != 0:  # taken between the check and the bind
            raise UsageError(f"--port {args.port}: in use (choose another --port, or 0)")
        url = f"http://{_url_host(args.host)}:{view.port}"
        where = "loopback only, not reachable from other machines" if _loopback(args.host) \
            else f"{args.host}: reachable from other machines on that network"
        print(f"stiffness-pin: viewing {robot.name} at {url} (listening on {where}; Ctrl-C "
              "stops)", file=sys.stderr, flush=True)
        if not args.no_browser:
            import webbrowser
            webbrowser.open(url)
        _wait_forever()
    return 0


def _loopback(host: str) -> bool:
    return host in ("localhost", "::1") or host.startswith("127.")


def _url_host(host: str) -> str:
    if host in ("0.0.0.0", "::", ""):
        return "127.0.0.1"
    return f"[{host}]" if ":" in host else host


def _wait_forever() -> None:
    """Block the main thread until a signal (SIGINT: KeyboardInterrupt, SIGTERM: Terminated,
    raised here by :mod:`stiffness_pin.cli.signals`); a lock wait is interrupted by both."""
    never = threading.Event()
    while not never.wait(3600.0):
        pass
