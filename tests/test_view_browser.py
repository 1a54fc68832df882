"""``stiffness-pin view ur5`` in a real browser: headless Chromium (playwright's Python API, the
system's ``chromium``) loads the page, the canvas shows the robot and the compliance ellipsoid
(pixel counts of their palette colours), moving a joint through the page changes the
ellipsoid, and a wrench typed in the page reaches the scene with its decimals (issue 24).

The screenshots are saved in ``$STIFFNESS_PIN_ARTIFACTS`` (default ``tests/artifacts/``);
with ``STIFFNESS_PIN_UPDATE_SCREENSHOT=1`` the first one also replaces the documentation's
``docs/figures/view_ur5.png``. Where no browser can run the test is skipped with the reason,
except in CI (``CI`` or ``STIFFNESS_PIN_REQUIRE_BROWSER=1`` set, as ``.ci/run`` does): there the
reason is a failure.
"""

from __future__ import annotations

import io
import os
import queue
import re
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

pytestmark = pytest.mark.process

ROOT = Path(__file__).resolve().parent.parent
ARTIFACTS = Path(os.environ.get("STIFFNESS_PIN_ARTIFACTS", ROOT / "tests" / "artifacts"))
FIGURE = ROOT / "docs" / "figures" / "view_ur5.png"
READY = re.compile(r"viewing \S+ at (?P<url>http://\S+) \(listening on")
#: the page's size (CSS px): the canvas fills it, the GUI panel covers its right side
WIDTH, HEIGHT = 1000, 700
#: the longest waits (s): the server up, the first frame drawn, a change drawn; swiftshader on a
#: loaded CI machine is slow, the bounds fail the test instead of hanging it
START, DRAWN, CHANGED = 90.0, 60.0, 30.0
#: the smallest pixel counts accepted. The camera frames the arm to about half the canvas
#: height (350 px of 700); measured here at 1000x700: ~1.1e4 robot px (the ellipsoid, largest
#: semi-axis 15 % of the reach, hides the wrist) and 0.8e4 to 1.5e4 ellipsoid px. About a
#: quarter of that fails a scene where either is missing or drawn tiny; without the robot the
#: grey count is the few hundred px of antialiased edges
MIN_ROBOT, MIN_ELLIPSOID = 3000, 3000
#: a change of the ellipsoid: its pixel count by 10 %, or its centroid by 10 px
MIN_COUNT_CHANGE, MIN_SHIFT = 0.10, 10.0


def _required() -> bool:
    return bool(os.environ.get("CI")) or os.environ.get("STIFFNESS_PIN_REQUIRE_BROWSER") == "1"


def _cannot_run(reason: str):
    if _required():
        pytest.fail(f"the browser test must run in CI: {reason}")
    pytest.skip(reason)


@pytest.fixture(scope="module")
def browser():
    executable = shutil.which("chromium") or shutil.which("chromium-browser")
    if executable is None:
        _cannot_run("no chromium executable on PATH (Debian: apt-get install chromium)")
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        _cannot_run("playwright is not installed (pip install \".[test]\")")
    with sync_playwright() as p:
        try:
            b = p.chromium.launch(executable_path=executable, args=[
                "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
                "--disable-background-networking", "--disable-dev-shm-usage"])
        except Exception as exc:  # the reason is the browser's, whatever its type
            _cannot_run(f"chromium does not start: {str(exc).splitlines()[0]}")
        yield b
        b.close()


def _masks(png: bytes, right: int) -> tuple[np.ndarray, np.ndarray]:
    """The robot's and the ellipsoid's pixels in the canvas left of the GUI panel (x < right).

    The palette (stiffness_pin.scene.style): the robot is grey (170, 170, 170), lit into greys:
    the three channels within 12 of each other, not the white background (> 240) nor the black
    of text (< 70). The ellipsoid is orange (255, 110, 0), lit into R > G + 50 > B + 70: no other
    drawn colour has a green channel so far above its blue (the wrench is red, the screws blue
    and green, the ghost blue)."""
    from PIL import Image

    a = np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)[:, :right]
    r, g, b = a[..., 0], a[..., 1], a[..., 2]
    spread, mean = a.max(axis=-1) - a.min(axis=-1), a.mean(axis=-1)
    robot = (spread <= 12) & (mean >= 70) & (mean <= 240)
    ellipsoid = (r > 120) & (r > g + 50) & (g > b + 20)
    return robot, ellipsoid


def _centroid(mask: np.ndarray) -> np.ndarray:
    ys, xs = np.nonzero(mask)
    return np.array([xs.mean(), ys.mean()]) if xs.size else np.array([np.nan, np.nan])


def _poll(page, right: int, done, timeout: float):
    """Screenshots until ``done(robot, ellipsoid)``; the last one and its masks."""
    end = time.monotonic() + timeout
    while True:
        png = page.screenshot()
        robot, ellipsoid = _masks(png, right)
        if done(robot, ellipsoid) or time.monotonic() > end:
            return png, robot, ellipsoid
        page.wait_for_timeout(250)


def _save(name: str, png: bytes) -> Path:
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    path = ARTIFACTS / name
    path.write_bytes(png)
    return path


def _start() -> tuple[subprocess.Popen, str, list[str]]:
    p = subprocess.Popen([sys.executable, "-m", "stiffness_pin", "view", "ur5", "--no-browser",
                          "--port", "0"], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                         text=True)
    lines: queue.Queue = queue.Queue()
    threading.Thread(target=lambda: [lines.put(x) for x in p.stderr] + [lines.put(None)],
                     daemon=True).start()
    seen: list[str] = []
    end = time.monotonic() + START
    while True:
        try:
            line = lines.get(timeout=max(end - time.monotonic(), 0.01))
        except queue.Empty:
            line = None
        if line is None:
            p.kill()
            pytest.fail(f"view did not come up in {START} s: {seen}")
        seen.append(line.rstrip("\n"))
        match = READY.search(line)
        if match:
            return p, match["url"], seen


def test_the_page_draws_the_robot_and_the_ellipsoid_and_a_slider_changes_it(browser):
    p, url, _ = _start()
    try:
        page = browser.new_page(viewport={"width": WIDTH, "height": HEIGHT})
        page.goto(url)
        # the notifications (swiftshader's "software WebGL" warning) cover the canvas' corner
        page.add_style_tag(content=".mantine-Notifications-root { display: none !important; }")
        page.get_by_text("elbow_joint", exact=True).wait_for(timeout=DRAWN * 1000)
        right = int(page.get_by_text("Connected").bounding_box()["x"]) - 45  # the panel's edge
        png, robot, ellipsoid = _poll(page, right, lambda r, e: e.sum() >= MIN_ELLIPSOID,
                                      DRAWN)
        _save("view_ur5.png", png)
        if os.environ.get("STIFFNESS_PIN_UPDATE_SCREENSHOT") == "1":
            FIGURE.write_bytes(png)
        # the eigenscrews' labels are text on white (greys): off for the robot's count
        page.get_by_label("eigenscrew axes").click()
        png, robot, ellipsoid = _poll(page, right, lambda r, e: r.sum() >= MIN_ROBOT, CHANGED)
        _save("view_ur5_no_screws.png", png)
        assert robot.sum() >= MIN_ROBOT, f"robot: {robot.sum()} px"
        assert ellipsoid.sum() >= MIN_ELLIPSOID, f"ellipsoid: {ellipsoid.sum()} px"
        before, where = ellipsoid.sum(), _centroid(ellipsoid)

        def changed(r, e) -> bool:
            return (abs(e.sum() - before) > MIN_COUNT_CHANGE * before
                    or np.linalg.norm(_centroid(e) - where) > MIN_SHIFT)

        row = page.locator("div.mantine-Flex-root").filter(
            has=page.locator("label", has_text=re.compile(r"^elbow_joint$"))).last
        field = row.locator("input.mantine-NumberInput-input")
        field.fill("0.3")  # the elbow from 1.5 rad (q0) to 0.3: the arm stretches
        field.press("Enter")
        png, robot, ellipsoid = _poll(page, right, changed, CHANGED)
        _save("view_ur5_elbow_0.3.png", png)
        assert changed(robot, ellipsoid), (
            f"the ellipsoid did not change: {before} -> {ellipsoid.sum()} px, centroid {where}"
            f" -> {_centroid(ellipsoid)}")
        # a wrench typed in the page reaches the scene with its decimals (viser's precision
        # followed the 1 N step: -12.5 arrived as -12); the panel echoes the wrench used
        row = page.locator("div.mantine-Flex-root").filter(
            has=page.locator("label", has_text=re.compile(r"^force$"))).last
        fz = row.locator("input.mantine-NumberInput-input").nth(2)
        fz.fill("-12.5")
        fz.press("Enter")
        page.get_by_text("f = [0, 0, -12.5] N", exact=False).wait_for(timeout=CHANGED * 1000)
        _save("view_ur5_wrench.png", page.screenshot())
        page.close()
    finally:
        if p.poll() is None:
            p.send_signal(signal.SIGINT)
        code = p.wait(timeout=30)
    assert code == 130
