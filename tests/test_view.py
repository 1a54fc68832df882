"""``stiffness-pin view``: the server binds where asked, stops cleanly on SIGINT/SIGTERM, refuses a
port in use and a missing viser in one line; the view moves its handles where Pinocchio puts the
links; the view module and viser are imported by this command only (issue 24).

The process tests wait for the command's own stderr line (``viewing ... at http://...``), each
wait bounded by a timeout that fails the test.
"""

from __future__ import annotations

import os
import queue
import re
import signal
import socket
import subprocess
import sys
import threading
import time

import numpy as np
import pinocchio as pin
import psutil
import pytest

import stiffness_pin as sp
from stiffness_pin.cli.app import main

pytest.importorskip("viser")

#: the command's line once the server is up
READY = re.compile(r"viewing \S+ at http://(?P<host>[^\s:]+):(?P<port>\d+) \(listening on")
#: the longest wait for the server to come up (loading ur5 and its meshes takes ~3 s here; a
#: loaded CI machine may be several times slower)
START_TIMEOUT = 90.0


def _command(*argv: str) -> list[str]:
    return [sys.executable, "-m", "stiffness_pin", *argv]


class Command:
    """A command whose stderr lines are read by a thread (so a wait can be bounded)."""

    def __init__(self, *argv: str):
        self.p = subprocess.Popen(_command(*argv), stdout=subprocess.PIPE,
                                  stderr=subprocess.PIPE, text=True)
        self.lines: queue.Queue = queue.Queue()
        self.seen: list[str] = []
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self) -> None:
        for line in self.p.stderr:
            self.lines.put(line.rstrip("\n"))
        self.lines.put(None)

    def wait_for(self, pattern: re.Pattern, timeout: float = START_TIMEOUT) -> re.Match:
        end = time.monotonic() + timeout
        while True:
            try:
                line = self.lines.get(timeout=max(end - time.monotonic(), 0.01))
            except queue.Empty:
                self.kill()
                pytest.fail(f"no line matching {pattern.pattern!r} in {timeout} s: {self.seen}")
            if line is None:
                pytest.fail(f"the command ended (exit {self.p.wait()}) before "
                            f"{pattern.pattern!r}: {self.seen}")
            self.seen.append(line)
            match = pattern.search(line)
            if match:
                return match

    def finish(self, timeout: float = 30.0) -> tuple[int, list[str]]:
        code = self.p.wait(timeout=timeout)
        while True:
            line = self.lines.get(timeout=timeout)
            if line is None:
                return code, self.seen
            self.seen.append(line)

    def kill(self) -> None:
        if self.p.poll() is None:
            self.p.kill()
            self.p.wait()


def _connects(host: str, port: int) -> bool:
    try:
        with socket.create_connection((host, port), timeout=5):
            return True
    except OSError:
        return False


def _listening(pid: int) -> set[tuple[str, int]]:
    return {(c.laddr.ip, c.laddr.port) for c in psutil.Process(pid).net_connections("tcp")
            if c.status == psutil.CONN_LISTEN}


def _other_address() -> str | None:
    """An IPv4 address of this machine outside the loopback network, if any."""
    for addresses in psutil.net_if_addrs().values():
        for a in addresses:
            if a.family == socket.AF_INET and not a.address.startswith("127."):
                return a.address
    return None


@pytest.mark.process
@pytest.mark.parametrize(("sig", "code", "line", "host"), [
    (signal.SIGINT, 130, "stiffness-pin: interrupted", None),
    (signal.SIGTERM, 143, "stiffness-pin: terminated", "127.0.0.2"),
])
def test_the_server_binds_where_asked_and_stops_cleanly(sig, code, line, host):
    argv = ["view", "ur5", "--no-browser", "--port", "0"] + (["--host", host] if host else [])
    cmd = Command(*argv)
    try:
        ready = cmd.wait_for(READY)
        port, expected = int(ready["port"]), host or "127.0.0.1"
        assert ready["host"] == expected
        assert "loopback only" in cmd.seen[-1]
        # the one listening socket is on the asked address (psutil reads /proc/net/tcp)
        assert _listening(cmd.p.pid) == {(expected, port)}
        assert _connects(expected, port)
        other = "127.0.0.1" if host else _other_address()  # another address of this machine
        if other is not None:
            assert not _connects(other, port), f"reachable on {other}"
        cmd.p.send_signal(sig)
        exit_code, lines = cmd.finish()
    finally:
        cmd.kill()
    assert exit_code == code
    text = "\n".join(lines)
    assert "Traceback" not in text and "Exception" not in text, text
    assert lines[-1] == line
    assert cmd.p.stdout.read() == ""  # viser's banner and its "stopped" line kept off stdout


@pytest.mark.process
def test_a_port_in_use_is_one_line():
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen(1)
        port = taken.getsockname()[1]
        out = subprocess.run(_command("view", "ur5", "--no-browser", "--port", str(port)),
                             capture_output=True, text=True, timeout=120)
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1, out.stderr
    assert lines[0].startswith(f"stiffness-pin: error: --port {port}: cannot listen on "
                               f"127.0.0.1:{port}")


@pytest.mark.process
@pytest.mark.parametrize(("host", "port", "words"), [
    # 192.0.2.1 is TEST-NET-1 (RFC 5737), an address of no machine: the bind fails with
    # EADDRNOTAVAIL; with --port 0 the check was skipped and viser, trying 1000 ports on it,
    # never came up (the command hung with a thread's traceback)
    ("192.0.2.1", "0", "--host '192.0.2.1': not an address of this machine"),
    ("192.0.2.1", "8080", "--host '192.0.2.1': not an address of this machine"),
    ("999.1.1.1", "0", "--host '999.1.1.1': not an address of this machine"),
])
def test_a_host_not_of_this_machine_is_one_line(host, port, words):
    out = subprocess.run(_command("view", "ur5", "--no-browser", "--host", host, "--port", port),
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 2, out.stderr
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"stiffness-pin: error: {words}"), lines
    assert "another program" not in lines[0]  # not called a port in use


def test_the_port_range_includes_65535(monkeypatch, capsys):
    from stiffness_pin.cli.commands import view as command

    seen = []
    # stop at the port check: the parsed port is what the test is after
    monkeypatch.setattr(command, "check_port", lambda host, port: seen.append(port) or
                        (_ for _ in ()).throw(KeyboardInterrupt))
    assert main(["view", "ur5", "--no-browser", "--port", "65535"]) == 130
    assert seen == [65535]
    assert main(["view", "ur5", "--no-browser", "--port", "65536"]) == 2
    assert "--port: expected an integer in [0, 65536)" in capsys.readouterr().err


def test_without_viser_one_line_names_the_extra(monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "viser", None)  # ``import viser`` raises ImportError
    assert main(["view", "ur5", "--no-browser"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ['stiffness-pin: error: view needs viser, which is not installed: pip install '
                   '"stiffness-pin[view]"']


@pytest.mark.process
@pytest.mark.parametrize("argv", [["--help"], ["analyze", "ur5"], ["view", "--help"]])
def test_other_commands_import_neither_viser_nor_the_view(argv):
    code = ("import sys, contextlib, io\n"
            "from stiffness_pin.cli.app import main\n"
            "with contextlib.redirect_stdout(io.StringIO()):\n"
            "    try:\n"
            f"        main({argv!r})\n"
            "    except SystemExit:\n"
            "        pass\n"
            "print(sorted(m for m in sys.modules if m.split('.')[0] in ('viser', 'trimesh',\n"
            "      'yourdfpy') or m.startswith('stiffness_pin.scene.')))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, timeout=120)
    assert out.stdout.strip() == "[]"


def test_the_map_csv_becomes_the_cloud(tmp_path, capsys):
    from stiffness_pin.cli.commands.view import read_map

    path = tmp_path / "map.csv"
    assert main(["map", "ur5", "-n", "12", "--seed", "3", "-o", str(path)]) == 0
    capsys.readouterr()
    points, k_min = read_map(str(path))
    # the reference: the sampled configurations' tip positions by Pinocchio directly, and the
    # CSV's own k_min column (the map's numbers; their correctness is test_workspace's)
    robot = sp.load_robot("ur5")
    header, *rows = path.read_text().splitlines()
    names = header.split(",")
    table = np.array([[float(x) for x in r.split(",")] for r in rows])
    theta = table[:, [names.index(j) for j in robot.joint_names]]
    for p, t in zip(points, theta, strict=True):
        q = robot.configuration_from_theta(t)
        pin.framesForwardKinematics(robot.model, robot.data, q)
        # 1e-9 m: the CSV's numbers carry 17 significant digits
        assert np.allclose(p, robot.data.oMf[robot.tip_id].translation, atol=1e-9)
    assert np.array_equal(k_min, table[:, names.index("k_min")])


def test_a_map_of_another_robot_is_a_usage_error(tmp_path, capsys):
    # a panda map drawn on the UR5 put the panda's tip points around the UR5, silently
    path = tmp_path / "panda.csv"
    assert main(["map", "panda", "-n", "4", "--quiet", "-o", str(path)]) == 0
    capsys.readouterr()
    assert main(["view", "ur5", "--no-browser", "--map", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "is not a map of ur5 (no column 'shoulder_pan_joint'" in err[0], err


def test_a_csv_without_the_columns_is_a_usage_error(tmp_path, capsys):
    path = tmp_path / "other.csv"
    path.write_text("a,b\n1,2\n")
    assert main(["view", "ur5", "--no-browser", "--map", str(path)]) == 2
    err = capsys.readouterr().err
    assert "has no column tip_x, tip_y, tip_z, k_min" in err


@pytest.fixture
def view():
    from stiffness_pin.scene.viewer import ViewOptions, serve

    robot = sp.load_robot("ur5")
    notes: list[str] = []
    with serve(robot, robot.q0, robot.nominal_stiffness, np.array([0, 0, -50.0, 0, 0, 0]),
               "127.0.0.1", 0, ViewOptions(), log=notes.append) as v:
        v.notes = notes
        yield v


def test_a_slider_moves_the_meshes_where_pinocchio_puts_the_links(view):
    robot = view.robot
    assert view.notes and view.notes[0].startswith(("meshes:", "visual", "collision", "stick"))
    view.set_joint(2, 0.4)  # the elbow
    q = robot.configuration_from_theta(view.theta)
    assert view.theta[2] == 0.4
    model = robot.model
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    moved = 0
    for link, handle in view.links.items():
        fid = model.getFrameId(link, pin.FrameType.BODY)
        M = data.oMf[fid]
        # 1e-6: viser stores positions and quaternions as float64 but the handles round-trip
        # through its message encoding; Pinocchio's own numbers are exact to 1e-15
        assert np.allclose(handle.position, M.translation, atol=1e-6), link
        R = pin.Quaternion(*handle.wxyz).toRotationMatrix()  # (w, x, y, z)
        assert np.allclose(R, M.rotation, atol=1e-6), link
        moved += 1
    assert moved >= 6  # base, shoulder, upper arm, forearm, three wrists (ur5's meshed links)
    e = view.scene.ellipsoid
    assert np.allclose(view.ellipsoid.scale, e.semi_axes, rtol=1e-6)
    assert np.allclose(view.ellipsoid.position, data.oMf[robot.tip_id].translation, atol=1e-9)
    assert view.latency is not None and view.latency > 0
    assert "update:" in view.panel.content and "cond(J)" in view.panel.content


def test_the_ghost_shows_the_loaded_arm_and_hides_without_load(view):
    scene = view.scene
    assert scene.deformed_placements is not None
    shown = [link for link, h in view.ghosts.items() if h.visible]
    assert shown and all(np.allclose(view.ghosts[k].position,
                                     scene.deformed_placements[k][:3, 3]) for k in shown)
    view.set_wrench(np.zeros(6))  # as the wrench fields emptied: no load, no ghost
    assert view.wrench is None
    assert not any(h.visible for h in view.ghosts.values())
    assert view.arrows is None or not view.arrows.visible


def test_the_panel_states_the_load_and_a_singular_pose(view):
    # the load as applied: a wrench field's text is read by the page (its number input drops
    # an exponent: '-1e7' arrives as -17), the panel shows the value the scene was computed with
    panel = view.panel.content
    assert "wrench: f = [0, 0, -50] N, m = [0, 0, 0] N·m (world_aligned)" in panel
    eq = sp.static_equilibrium(view.robot, view.robot.q0, view.robot.nominal_stiffness,
                               [0, 0, -50.0, 0, 0, 0])
    mm = 1e3 * np.linalg.norm(eq.tip_translation)
    assert f"tip deflection (static equilibrium under the wrench): {mm:.4g} mm" in panel
    view.set_wrench(np.array([0, 0, -17.0, 0, 0, 0]))
    assert "wrench: f = [0, 0, -17] N" in view.panel.content
    for i in range(view.robot.nv):  # q = 0: the UR5 stretched, its wrist aligned (singular)
        view.set_joint(i, 0.0)
    panel = view.panel.content
    assert "principal stiffnesses (force only, N/m): none at this pose (singular)" in panel
    assert "nan" not in panel.lower()


def test_the_ellipsoid_keeps_the_first_scale_as_a_joint_moves(view):
    # the scale s of the first scene is kept: after a slider the semi-axes are s·√λ(C_tt) of the
    # new pose, C_tt computed here from sp.cartesian_stiffness in world axes under the same load
    robot, s = view.robot, view.ellipsoid_scale
    view.set_joint(2, 0.9)
    q = robot.configuration_from_theta(view.theta)
    C = np.linalg.inv(sp.cartesian_stiffness(robot, q, robot.nominal_stiffness,
                                             [0, 0, -50.0, 0, 0, 0]).K)[:3, :3]
    R = robot.tip_placement(q).rotation
    lam = np.linalg.eigvalsh(R @ (0.5 * (C + C.T)) @ R.T)[::-1]
    # the handle's scale is the semi-axes (float64 through viser's message encoding); the
    # eigenvalues agree to rounding on a well-conditioned 3×3: 1e-9 relative
    np.testing.assert_allclose(view.ellipsoid.scale, s * np.sqrt(lam), rtol=1e-9)
    assert f"{s:.3g} m/√(m/N)" in view.panel.content


def test_the_module_imports_no_viser_at_import_time():
    # viser is imported when a server starts (serve, start_server), not by the module itself,
    # so that the view's helpers can be used and tested without it
    code = ("import sys\nimport stiffness_pin.scene.viewer\n"
            "print('viser' in sys.modules)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, timeout=120, env={**os.environ})
    assert out.stdout.strip() == "False"


def test_the_first_camera_sees_every_point_it_frames():
    # the robot's points and a map's cloud spread wider than the robot: each one inside the
    # vertical and the horizontal half-angles of the canvas (ASPECT wide), none behind the camera
    from stiffness_pin.scene.viewer import ASPECT, FILL, FOV, camera

    rng = np.random.default_rng(3)
    points = np.vstack([rng.normal(0.0, 0.3, (20, 3)), rng.uniform(-1.2, 1.2, (500, 3))])
    position, look_at = camera(points)
    back = (position - look_at) / np.linalg.norm(position - look_at)
    right = np.cross([0.0, 0.0, 1.0], back)
    right /= np.linalg.norm(right)
    up = np.cross(back, right)
    rel = points - position
    depth = -(rel @ back)
    assert depth.min() > 0
    vertical = np.abs(rel @ up) / depth
    horizontal = np.abs(rel @ right) / depth
    assert vertical.max() < np.tan(FOV / 2) and horizontal.max() < ASPECT * np.tan(FOV / 2)
    # and the extent is not lost in the canvas: the farthest point past FILL/2 of its height
    assert vertical.max() > FILL / 2 * np.tan(FOV / 2)


def test_a_maps_cloud_is_in_the_first_view():
    # a cloud wider than the arm: the initial camera is set on the robot's and the cloud's points
    from stiffness_pin.scene.layers import map_cloud
    from stiffness_pin.scene.viewer import ViewOptions, camera, serve

    robot = sp.load_robot("ur5")
    points = np.random.default_rng(5).uniform(-2.0, 2.0, (200, 3))
    cloud = map_cloud(points, np.linspace(1e4, 1e5, 200))
    with serve(robot, robot.q0, robot.nominal_stiffness, None, "127.0.0.1", 0,
               ViewOptions(cloud=cloud), log=lambda line: None) as view:
        cam = view.server.initial_camera
        position, look_at = np.array(cam.position), np.array(cam.look_at)
    # farther than the robot alone puts it: the cloud's 4 m box against the UR5's ~1 m
    cloud_position, cloud_look_at = camera(points)
    assert np.linalg.norm(position - look_at) >= \
        0.9 * np.linalg.norm(cloud_position - cloud_look_at)
