"""docs/reference/cli.md is the rendering of the argparse parsers (docs/scripts/cli_reference.py).

A changed option, help text, choice or default changes the rendering, so the committed page
must be regenerated (``python docs/scripts/cli_reference.py``) in the same change.
"""

from __future__ import annotations

import re
from pathlib import Path

from support import load_file_module

ROOT = Path(__file__).resolve().parent.parent
SCRIPT = ROOT / "docs" / "scripts" / "cli_reference.py"


def _script():
    return load_file_module(SCRIPT, "cli_reference")


def test_the_committed_page_is_the_rendering_of_the_parsers():
    script = _script()
    expected = script.render()
    committed = script.PAGE.read_text(encoding="utf-8")
    assert committed == expected, (
        "docs/reference/cli.md differs from the parsers: run python docs/scripts/cli_reference.py")


def test_every_command_and_option_is_on_the_page():
    import argparse

    from stiffness_pin.cli.app import build_parser

    page = (ROOT / "docs" / "reference" / "cli.md").read_text(encoding="utf-8")

    def walk(parser):
        assert f"`{parser.prog}`" in page, parser.prog
        for action in parser._actions:
            if isinstance(action, argparse._SubParsersAction):
                for sub in action.choices.values():
                    walk(sub)
            elif action.option_strings and not isinstance(action, argparse._HelpAction):
                assert any(f"`{s}" in page for s in action.option_strings), action.option_strings

    walk(build_parser())


def test_each_json_command_links_its_schema():
    page = (ROOT / "docs" / "reference" / "cli.md").read_text(encoding="utf-8")
    linked = set(re.findall(r"\(\.\./schemas/([\w-]+)\.json\)", page))
    assert linked == {p.stem for p in (ROOT / "docs" / "schemas").glob("*.json")}


def test_usage_blocks_are_text_not_run():
    page = (ROOT / "docs" / "reference" / "cli.md").read_text(encoding="utf-8")
    fences = re.findall(r"^```(\w*)", page, re.M)
    assert fences and set(fences) <= {"text", ""}
