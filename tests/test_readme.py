"""The README's Quick start: exactly two commands, and CI runs the second one verbatim.

The README's examples (the command line and the Python one) run in
``tests/test_docs_examples.py`` with the rest of the site; this file keeps only what that
mechanism does not check: the Quick start's shape and its tie to ``.ci/run``.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from test_docs_examples import blocks

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"

pytestmark = pytest.mark.skipif(not README.exists(), reason="README.md not in this checkout")


def _quick_start_commands() -> list[str]:
    """The commands of the code blocks between ``## Quick start`` and the next ``## ``."""
    lines = README.read_text(encoding="utf-8").splitlines()
    start = lines.index("## Quick start") + 1
    end = next((i for i in range(start, len(lines)) if lines[i].startswith("## ")), len(lines))
    inside = [b for b in blocks(README) if start < b.line <= end]
    assert inside, "the Quick start has no code block"
    for b in inside:  # they install the package: marked, never run by the examples test
        assert b.skip_reason, f"README.md:{b.line}: a Quick-start block without <!-- not run -->"
    return [ln.strip().removeprefix("$ ") for b in inside for ln in b.text.splitlines()
            if ln.strip() and not ln.strip().startswith("#")]


def test_quick_start_has_exactly_two_commands():
    cmds = _quick_start_commands()
    assert len(cmds) == 2, cmds
    assert cmds[0].startswith("pip install . ") and "stiffness-pin analyze" in cmds[0]
    assert cmds[1].startswith('pip install ".[test]"') and "pytest" in cmds[1]


def test_ci_runs_the_readme_test_command_verbatim():
    test_command = _quick_start_commands()[1]
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8").splitlines()
    assert test_command in [ln.strip() for ln in ci]
