"""``map`` on Dask distributed: byte-identical to the process pool, robust to a dead worker.

Every cluster here listens on 127.0.0.1 only and is stopped by the test that starts it. The maps
are small (a few chunks of 2048 configurations): what is checked is the identity of the bytes, the
retry, the errors and the clean-up, not the speed (benchmarks/test_bench_dask.py, the README).
Every test starts processes (``process`` marker: ``pytest -m "not process"`` skips them in the
inner loop, CI runs all) and waits for events (workers registered, the first progress line of a
map), never for a fixed time.
"""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import time
from contextlib import redirect_stdout
from pathlib import Path

import distributed
import numpy as np
import pinocchio as pin
import psutil
import pytest

from stiffness_pin import InvalidInputError, RobotModelError, load_robot
from stiffness_pin.cli.app import main
from stiffness_pin.workspace import CHUNK_SIZE, ClusterError, sample_theta, stiffness_map
from stiffness_pin.workspace.dask_backend import dask_client, map_chunks

pytestmark = pytest.mark.process

HOST = "127.0.0.1"
N = 5000  # 3 chunks of the CLI, the last one partial
MAP = ["map", "panda", "-n", str(N), "--seed", "3", "--wrench", "0,0,-50,0,0,0", "--quiet"]
ARRAYS = ("Q", "tip_position", "wrench", "K", "deflection", "condition_number", "singular",
          "singular_jacobian", "k_min", "k_min_direction", "k_max")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind((HOST, 0))
        return s.getsockname()[1]


def _stop(proc: subprocess.Popen) -> None:
    if proc.poll() is None:
        proc.terminate()
        try:
            proc.wait(timeout=15)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


@pytest.fixture(scope="module")
def scheduler(tmp_path_factory):
    """``dask scheduler`` and ``dask worker --nworkers 2 --nthreads 1`` on a free loopback port:
    the README's cluster recipe (run from an empty folder: they import only what is installed)."""
    address = f"tcp://{HOST}:{_free_port()}"
    quiet = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL,
             "cwd": tmp_path_factory.mktemp("dask")}
    dask = [sys.executable, "-m", "dask"]
    sched = subprocess.Popen([*dask, "scheduler", "--host", HOST, "--port",
                              address.rsplit(":", 1)[1], "--no-dashboard",
                              "--dashboard-address", f"{HOST}:0"], **quiet)
    workers = None
    try:
        workers = subprocess.Popen([*dask, "worker", address, "--nworkers", "2", "--nthreads", "1",
                                    "--host", HOST, "--no-dashboard", "--dashboard-address",
                                    f"{HOST}:0"], **quiet)
        with distributed.Client(address, timeout=60, set_as_default=False) as client:
            client.wait_for_workers(2, timeout=60)
        yield address
    finally:
        for proc in (workers, sched):
            if proc is not None:
                _stop(proc)


def _run_cli(tmp_path: Path, name: str, *extra: str) -> tuple[bytes, bytes, dict]:
    csv, npz = tmp_path / f"{name}.csv", tmp_path / f"{name}.npz"
    out = tmp_path / f"{name}.json"
    with open(out, "w") as fh, redirect_stdout(fh):
        assert main([*MAP, "-o", str(csv), "--npz", str(npz), "--format", "json", *extra]) == 0
    report = json.loads(out.read_text())
    del report["csv"], report["npz"]
    return csv.read_bytes(), npz.read_bytes(), report


def test_dask_local_and_a_scheduler_write_the_bytes_of_the_pool(tmp_path, scheduler):
    reference = _run_cli(tmp_path, "serial", "--workers", "1")
    assert _run_cli(tmp_path, "pool", "--workers", "2") == reference
    assert _run_cli(tmp_path, "local", "--dask", "local", "--workers", "2") == reference
    assert _run_cli(tmp_path, "tcp", "--dask", scheduler) == reference
    assert sorted(p.name for p in tmp_path.iterdir() if p.name.startswith(".")) == []


def test_gravity_and_flexible_links_on_a_scheduler_write_the_bytes_of_the_pool(tmp_path,
                                                                             scheduler):
    """--gravity (the link weights: inertias from the URDF) and --links (a chunk evaluator
    pickled by reference) reach the workers as they do the pool."""
    links = tmp_path / "links.json"
    links.write_text(json.dumps({"forearm_link": {"section": "hollow:0.06,0.05",
                                                  "material": "aluminium"},
                                 "wrist_3_link": (5e6 * np.eye(6)).tolist()}))
    argv = ["map", "ur5", "-n", "2100", "--wrench", "0,0,-50,0,0,0", "--gravity", "--links",
            str(links), "--quiet"]
    files = []
    for name, extra in (("pool", ["--workers", "2"]), ("tcp", ["--dask", scheduler])):
        csv, npz = tmp_path / f"{name}.csv", tmp_path / f"{name}.npz"
        with open(tmp_path / f"{name}.txt", "w") as fh, redirect_stdout(fh):
            assert main([*argv, "-o", str(csv), "--npz", str(npz), *extra]) == 0
        files.append((csv.read_bytes(), npz.read_bytes()))
    assert files[0] == files[1]


@pytest.fixture(scope="module")
def kinova():
    return load_robot("kinova")  # continuous joints: nq = 9 != nv = 6, built from its URDF


@pytest.mark.parametrize("chunk_size", [512, 64])
def test_api_client_gives_the_arrays_of_the_pool(scheduler, kinova, chunk_size):
    """6 chunks: one a task; 47 chunks on 2 threads: two a task (fewer futures, same bytes)."""
    theta = sample_theta(kinova, 3000, 1)
    kw = {"wrench": [5.0, -3.0, -40.0, 0.5, 0.0, 1.0], "wrench_frame": "world_aligned",
          "frame": "world_aligned", "chunk_size": chunk_size, "csv": True}
    ref = stiffness_map(kinova, theta, kinova.nominal_stiffness, **kw)
    done: list[int] = []
    with distributed.Client(scheduler, timeout=30, set_as_default=False) as client:
        got = stiffness_map(kinova, theta, kinova.nominal_stiffness, client=client,
                            progress=done.append, **kw)
    for key in ARRAYS:
        assert np.array_equal(getattr(got, key), getattr(ref, key), equal_nan=True), key
    assert got.csv_text() == ref.csv_text()
    # progress from the futures as they complete: one call per task, up to N
    assert len(done) == (6 if chunk_size == 512 else 24)
    assert done == sorted(done) and done[-1] == 3000


def test_api_client_checks_its_arguments(scheduler, kinova):
    with pytest.raises(InvalidInputError, match="client must be a distributed.Client"):
        stiffness_map(kinova, sample_theta(kinova, 3, 0), 1e4, client=scheduler)
    robot = load_robot("kinova")
    # a Robot assembled in Python (no build recipe): no URDF text to send
    robot = type(robot)(robot.name, robot.model, robot.tip)
    with distributed.Client(scheduler, timeout=30, set_as_default=False) as client, \
            pytest.raises(InvalidInputError, match="load_robot or build_robot"):
        stiffness_map(robot, sample_theta(robot, 3, 0), 1e4, client=client)


def test_a_model_changed_after_loading_is_refused_by_the_workers(scheduler):
    """The workers rebuild the robot from its URDF text: a model edited in memory (here its
    gravity) would give other numbers, so the fingerprint check refuses it."""
    robot = load_robot("kinova")
    robot.model.gravity = pin.Motion(np.array([0.0, 0.0, -1.62, 0.0, 0.0, 0.0]))
    with distributed.Client(scheduler, timeout=30, set_as_default=False) as client, \
            pytest.raises(RobotModelError, match="differs from the client's"):
        stiffness_map(robot, sample_theta(robot, 10, 0), robot.nominal_stiffness, client=client)


def _evaluate_elsewhere(robot, job, theta, start):  # pragma: no cover - never runs
    raise AssertionError("the workers cannot import this test module")


def test_a_worker_without_the_code_is_a_cluster_error(scheduler, kinova):
    """The chunk function is pickled by reference: a scheduler (and workers) that cannot import
    its module (here this test module; in real life stiffness-pin itself) is one ClusterError."""
    with distributed.Client(scheduler, timeout=30, set_as_default=False) as client, \
            pytest.raises(ClusterError, match="install stiffness-pin .* on the scheduler"):
        map_chunks(client, kinova, _evaluate_elsewhere, None, [(0, np.zeros((2, 6)))])


def test_a_dead_worker_is_replaced_and_the_map_is_unchanged():
    robot = load_robot("panda")
    theta = sample_theta(robot, 6 * CHUNK_SIZE, 2)
    kw = {"wrench": [0, 0, -50, 0, 0, 0], "wrench_frame": "world_aligned", "csv": True}
    ref = stiffness_map(robot, theta, robot.nominal_stiffness, **kw)
    killed: dict = {}
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host=HOST,
                                  dashboard_address=f"{HOST}:0", silence_logs=50) as cluster, \
            distributed.Client(cluster, set_as_default=False) as client:
        client.wait_for_workers(2, timeout=60)
        pids = client.run(os.getpid)

        def kill_a_busy_worker(done: int) -> None:
            if killed:
                return
            busy = [w for w, keys in client.processing().items() if keys]
            if busy:  # SIGKILL the worker process while it computes a chunk
                killed.update(worker=busy[0], keys=client.processing()[busy[0]])
                os.kill(pids[busy[0]], signal.SIGKILL)

        got = stiffness_map(robot, theta, robot.nominal_stiffness, client=client,
                            progress=kill_a_busy_worker, **kw)
        assert killed["keys"], "no worker was busy when the first chunk came back"
        assert pids[killed["worker"]] not in client.run(os.getpid).values()
    for key in ARRAYS:
        assert np.array_equal(getattr(got, key), getattr(ref, key), equal_nan=True), key
    assert got.csv_text() == ref.csv_text()


def test_an_unreachable_scheduler_is_one_line_and_no_file(tmp_path, capfd):
    address = f"tcp://{HOST}:{_free_port()}"  # nothing listens there
    t0 = time.monotonic()
    code = main([*MAP, "-o", str(tmp_path / "m.csv"), "--npz", str(tmp_path / "m.npz"),
                 "--dask", address, "--dask-timeout", "2"])
    elapsed = time.monotonic() - t0
    err = capfd.readouterr().err
    assert code == 1
    assert err.count("\n") == 1 and err.startswith(
        f"stiffness-pin: error: cannot reach the Dask scheduler {address} within 2 s"), err
    assert elapsed < 30  # the timeout, not a hang (generous: a busy machine)
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(ClusterError, match="cannot reach"), \
            dask_client(address, timeout=1):
        pass


def test_a_scheduler_without_workers_is_one_line_and_no_file(tmp_path, capfd):
    with distributed.LocalCluster(n_workers=0, host=HOST, dashboard_address=f"{HOST}:0",
                                  silence_logs=50) as empty:
        code = main([*MAP, "-o", str(tmp_path / "m.csv"), "--dask", empty.scheduler_address,
                     "--dask-timeout", "1"])
    err = capfd.readouterr().err
    assert code == 1
    assert err.count("\n") == 1 and "has no worker after 1 s: start some with 'dask worker" in err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("where", ["local", "scheduler"])
def test_sigint_cancels_the_futures_and_leaves_no_file(tmp_path, scheduler, where):
    address = "local" if where == "local" else scheduler
    cmd = [sys.executable, "-m", "stiffness_pin", "map", "panda", "-n", "400000", "--workers",
           "2", "--dask", address, "-o", "m.csv", "--npz", "m.npz"]
    env = {**os.environ, "STIFFNESS_PIN_PROGRESS": "1"}  # progress on the pipe, to wait for
    proc = subprocess.Popen(cmd, cwd=tmp_path, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                            env=env, start_new_session=True)
    try:
        seen = b""
        while b"map panda: " not in seen:  # the first chunk is back: the run is under way
            byte = proc.stderr.read(1)
            assert byte, f"the command ended before its first chunk: {seen!r}"
            seen += byte
        children = psutil.Process(proc.pid).children(recursive=True)
        os.killpg(proc.pid, signal.SIGINT)  # as a terminal's Ctrl-C: the whole process group
        rest = proc.communicate(timeout=60)[1]
    finally:
        _stop(proc)
    assert proc.returncode == 130, rest
    lines = [ln for ln in rest.split(b"\n") if ln.strip() and b"map panda: " not in ln]
    assert lines == [b"stiffness-pin: interrupted"], rest  # no worker's traceback
    assert list(tmp_path.iterdir()) == []
    if where == "local":  # the LocalCluster's processes are gone with it
        gone, alive = psutil.wait_procs(children, timeout=20)
        assert alive == []
    else:  # the scheduler forgot the run's tasks: they were cancelled, not left to finish
        with distributed.Client(scheduler, timeout=30, set_as_default=False) as client:
            deadline = time.monotonic() + 20
            while (tasks := client.run_on_scheduler(lambda dask_scheduler: len(
                    dask_scheduler.tasks))) and time.monotonic() < deadline:
                time.sleep(0.2)
        assert tasks == 0
