"""The README is the front door: its Quick start, CI script and API example must stay true."""

from __future__ import annotations

import contextlib
import io
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"

pytestmark = pytest.mark.skipif(not README.exists(), reason="README.md not in this checkout")


def _section(title: str) -> str:
    text = README.read_text(encoding="utf-8")
    m = re.search(rf"^## {re.escape(title)}\n(.*?)(?=^## |\Z)", text, re.S | re.M)
    assert m, f"README has no '## {title}' section"
    return m.group(1)


def _commands(block_text: str) -> list[str]:
    blocks = re.findall(r"```(?:bash|sh|shell|console)?\n(.*?)```", block_text, re.S)
    return [ln.strip() for b in blocks for ln in b.splitlines()
            if ln.strip() and not ln.strip().startswith("#")]


def test_quick_start_has_exactly_two_commands():
    cmds = _commands(_section("Quick start"))
    assert len(cmds) == 2, cmds
    assert cmds[0].startswith("pip install .") and "stiffness-pin analyze" in cmds[0]
    assert "pip install \".[test]\"" in cmds[1] and "pytest" in cmds[1]


def test_ci_runs_the_readme_test_command_verbatim():
    test_command = _commands(_section("Quick start"))[1]
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8").splitlines()
    assert test_command in [ln.strip() for ln in ci]


def test_python_api_example_prints_what_the_readme_shows():
    section = _section("Python API")
    code = re.findall(r"```python\n(.*?)```", section, re.S)[0]
    shown = re.findall(r"```text\n(.*?)```", section, re.S)[0]
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(code, "README-api", "exec"), {})
    assert out.getvalue().split() == shown.split()


def test_equation_map_names_exist():
    import stiffness_pin as sp

    section = _section("Equation map")
    names = set(re.findall(r"`([a-z_]+(?:\.[A-Za-z_]+)*)(?:\(|`)", section))
    assert len(names) > 20
    for name in names:
        obj = sp
        for part in name.split("."):
            assert hasattr(obj, part), f"README equation map names {name}, which does not exist"
            obj = getattr(obj, part)
