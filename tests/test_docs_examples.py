"""Every example in the README and on the docs site runs, and prints what the page shows.

The rules (docs/development.md, "Examples"):

- A ````console```` block holds commands, each on a line starting with ``$ ``, followed by the
  output it prints (stdout). ``stiffness-pin`` runs the installed command line of this checkout.
- A ````python```` block runs; the blocks of one page run in order in one namespace. A
  ````text```` block right after it is the output the block prints.
- Any other fenced block that looks runnable (``bash``, ``sh``, ``shell``) must be marked, and a
  ``console`` or ``python`` block may be marked, with ``<!-- not run: REASON -->`` on the line
  right before its fence; the reason is required.
- Output comparison: lines after whitespace normalisation; a line ``...`` matches any number of
  lines; a number matches when it differs from the printed one by at most one unit of its last
  shown digit (the digits below are round-off from one machine to the next). Everything else must
  be equal.

Commands and blocks run in a scratch folder that holds the repository's ``docs``, ``robots`` and
``tests/data`` (as links), so the examples may read those files and write their own.
"""

from __future__ import annotations

import contextlib
import io
import os
import re
import shlex
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PAGES = sorted([ROOT / "README.md", *(ROOT / "docs").rglob("*.md")])
RUNNABLE = ("console", "python", "bash", "sh", "shell")
NOT_RUN = re.compile(r"<!--\s*not run:\s*(\S.*?)\s*-->")
FENCE = re.compile(r"^(`{3,})([\w+-]*)[^\n]*\n(.*?)^\1[ \t]*$", re.S | re.M)
NUMBER = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")


@dataclass
class Block:
    page: Path
    line: int
    lang: str
    text: str
    skip_reason: str | None
    output: str | None = None  # the text block that follows a python block


def blocks(page: Path) -> list[Block]:
    text = page.read_text(encoding="utf-8")
    found: list[Block] = []
    for m in FENCE.finditer(text):
        before = text[:m.start()].rstrip("\n").rsplit("\n", 1)[-1]
        skip = NOT_RUN.search(before)
        found.append(Block(page, text.count("\n", 0, m.start()) + 1, m.group(2).lower(),
                           m.group(3), skip.group(1) if skip else None))
    out: list[Block] = []
    for i, b in enumerate(found):
        if b.lang == "text" and out and out[-1].lang == "python" and out[-1].output is None \
                and found[i - 1] is out[-1]:
            out[-1].output = b.text
        elif b.lang in RUNNABLE:
            out.append(b)
    return out


def _unit_of_last_digit(token: str) -> float:
    mantissa, _, exponent = token.lower().partition("e")
    decimals = len(mantissa.partition(".")[2]) if "." in mantissa else 0
    return 10.0 ** (-decimals + (int(exponent) if exponent else 0))


def _line_matches(expected: str, actual: str) -> bool:
    e_parts, a_parts = NUMBER.split(expected), NUMBER.split(actual)
    e_nums, a_nums = NUMBER.findall(expected), NUMBER.findall(actual)
    if len(e_nums) != len(a_nums) or [p.split() for p in e_parts] != [p.split() for p in a_parts]:
        return False
    for e, a in zip(e_nums, a_nums, strict=True):
        if abs(float(e) - float(a)) > 1.0001 * _unit_of_last_digit(e):
            return False
    return True


def output_matches(expected: str, actual: str) -> bool:
    """``expected`` (a page's output, with ``...`` lines) against what ran (whole lines)."""
    exp = [ln.strip() for ln in expected.strip("\n").splitlines() if ln.strip()]
    act = [ln.strip() for ln in actual.strip("\n").splitlines() if ln.strip()]

    def match(i: int, j: int) -> bool:
        if i == len(exp):
            return j == len(act)
        if exp[i] == "...":
            return any(match(i + 1, k) for k in range(j, len(act) + 1))
        return j < len(act) and _line_matches(exp[i], act[j]) and match(i + 1, j + 1)

    return match(0, 0)


@pytest.fixture(scope="module")
def scratch(tmp_path_factory):
    folder = tmp_path_factory.mktemp("examples")
    for name in ("docs", "robots"):
        (folder / name).symlink_to(ROOT / name)
    (folder / "tests").mkdir()
    (folder / "tests" / "data").symlink_to(ROOT / "tests" / "data")
    return folder


def _run_console(block: Block, cwd: Path) -> None:
    commands: list[tuple[str, list[str]]] = []
    for ln in block.text.splitlines():
        if ln.startswith("$ "):
            commands.append((ln[2:], []))
        elif commands:
            commands[-1][1].append(ln)
        elif ln.strip():
            pytest.fail(f"{block.page.name}:{block.line}: output before the first '$ ' command")
    assert commands, f"{block.page.name}:{block.line}: a console block without a '$ ' command"
    env = {**os.environ, "COLUMNS": "100", "PYTHONWARNINGS": "ignore"}
    for command, expected in commands:
        argv = shlex.split(command)
        assert argv[0] == "stiffness-pin", (
            f"{block.page.name}:{block.line}: only stiffness-pin commands run here: {command}")
        p = subprocess.run([sys.executable, "-m", "stiffness_pin", *argv[1:]], cwd=cwd, env=env,
                           capture_output=True, text=True, timeout=300)
        assert p.returncode == 0, f"{block.page.name}:{block.line}: {command}\n{p.stderr}"
        shown = "\n".join(expected)
        assert output_matches(shown, p.stdout), (
            f"{block.page.name}:{block.line}: {command} printed\n{p.stdout}\n"
            f"the page shows\n{shown}")


def _run_python(block: Block, namespace: dict, cwd: Path) -> None:
    out = io.StringIO()
    old = Path.cwd()
    os.chdir(cwd)
    try:
        with contextlib.redirect_stdout(out):
            exec(compile(block.text, f"{block.page.name}:{block.line}", "exec"), namespace)
    finally:
        os.chdir(old)
    if block.output is not None:
        assert output_matches(block.output, out.getvalue()), (
            f"{block.page.name}:{block.line} printed\n{out.getvalue()}\n"
            f"the page shows\n{block.output}")


@pytest.mark.parametrize("page", PAGES, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_example_runs_and_prints_what_the_page_shows(page, scratch):
    namespace: dict = {"__name__": "__docs__"}
    for block in blocks(page):
        if block.skip_reason is not None:
            continue
        assert block.lang in ("console", "python"), (
            f"{page.name}:{block.line}: a ```{block.lang} block runs nowhere: make it console or "
            "python, or mark it <!-- not run: REASON -->")
        if block.lang == "console":
            _run_console(block, scratch)
        else:
            _run_python(block, namespace, scratch)


def test_the_matcher_tolerates_round_off_only():
    assert output_matches("k = 1.23 N/m\n...\nend", "k = 1.2301 N/m\na\nb\nend")
    assert output_matches("x 1.5e+03", "x 1.5004e+03")
    assert not output_matches("k = 1.23 N/m", "k = 1.25 N/m")
    assert not output_matches("k = 1.23 N/m", "k = 1.23 N")
    assert not output_matches("a\nb", "a")
    assert output_matches("q 0 1", "q 0.4 1")  # an integer shown: its unit is 1
    assert not output_matches("q 0 1", "q 2 1")
