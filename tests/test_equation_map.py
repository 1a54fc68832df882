"""The equation map of the docs (docs/theory/equation-map.md) against the code.

(a) Every name the map gives (`module.function`, relative to ``stiffness_pin``) exists.
(b) Equation-numbered docstrings: for each row of the table "Equations of the papers", the
    docstring of every function named in the row, or of the module that defines it, cites the
    row's equation with its paper key (the row "[G] (32)" → the docstring holds "[G]" and "(32)").
"""

from __future__ import annotations

import importlib
import inspect
import re
from pathlib import Path

import pytest

import stiffness_pin

ROOT = Path(__file__).resolve().parent.parent
PAGE = ROOT / "docs" / "theory" / "equation-map.md"
NAME = re.compile(r"`([A-Za-z_][\w.]*)`")
KEY = re.compile(r"^\[(G|P)\]\s*(.+)$")
#: the first reference of a citation: an equation number, or a named table, figure, section...
REFERENCE = re.compile(r"\((\d+[a-z]?)|((?:Table|Fig\.|Sec\.|Appendix|Proposition|Lemma)\s+"
                       r"[\w.-]+)")


def _tables(text: str) -> dict[str, list[list[str]]]:
    """``{section heading: rows of cells}`` of the page's Markdown tables (header rows dropped)."""
    out: dict[str, list[list[str]]] = {}
    heading = ""
    for line in text.splitlines():
        if line.startswith("## "):
            heading = line[3:].strip()
        elif line.startswith("|") and not re.match(r"^\|[\s|:-]+\|$", line):
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            out.setdefault(heading, []).append(cells)
    return {h: rows[1:] for h, rows in out.items()}  # the first row of each table is its header


TABLES = _tables(PAGE.read_text(encoding="utf-8"))
PAPER_ROWS = TABLES["Equations of the papers"]
OTHER_ROWS = TABLES["Formulas that are not numbered in the papers"]


def resolve(name: str):
    """``stiffness_pin.<name>`` at any depth: attributes, then submodules."""
    obj, parts = stiffness_pin, name.split(".")
    for i, part in enumerate(parts):
        try:
            obj = getattr(obj, part)
        except AttributeError:
            try:
                obj = importlib.import_module("stiffness_pin." + ".".join(parts[:i + 1]))
            except ImportError:
                return None
    return obj


def _names(cell: str) -> list[str]:
    # `mapping="ct"` and the like qualify a name: they are not names
    return [n for n in NAME.findall(cell) if "=" not in n]


def _docstrings(obj) -> str:
    """The object's docstring and its defining module's (a property: its getter's)."""
    target = obj.fget if isinstance(obj, property) else obj
    own = inspect.getdoc(target) or ""
    module = inspect.getmodule(target)
    return own + "\n" + ((module.__doc__ or "") if module is not None else "")


def test_theory_equation_map_has_both_tables():
    assert len(PAPER_ROWS) >= 30 and len(OTHER_ROWS) >= 5
    for row in PAPER_ROWS:
        assert len(row) == 3 and KEY.match(row[0]), row
        assert _names(row[2]), row


ALL_NAMES = sorted({n for row in PAPER_ROWS for n in _names(row[2])}
                   | {n for row in OTHER_ROWS for n in _names(row[-1])})


@pytest.mark.parametrize("name", ALL_NAMES)
def test_theory_every_name_in_the_map_exists(name):
    assert resolve(name) is not None, f"docs/theory/equation-map.md names {name!r}: not found"


def _citation(cell: str) -> tuple[str, re.Pattern]:
    key, rest = KEY.match(cell).groups()
    ref = REFERENCE.search(rest)
    assert ref, f"no equation, table, figure or section in {cell!r}"
    if ref.group(1):  # "(32)" also matches "(32)/(58)"; "(68a" matches "(68a–d)"
        return f"[{key}]", re.compile(r"\(" + re.escape(ref.group(1)) + r"(?![0-9])")
    return f"[{key}]", re.compile(re.escape(ref.group(2)) + r"(?![0-9])")


CITED = [(row[0], name) for row in PAPER_ROWS for name in _names(row[2])]


@pytest.mark.parametrize(("citation", "name"), CITED, ids=[f"{c} {n}" for c, n in CITED])
def test_theory_each_mapped_function_cites_its_equation(citation, name):
    key, ref = _citation(citation)
    obj = resolve(name)
    assert obj is not None, name
    doc = _docstrings(obj)
    assert key in doc and ref.search(doc), (
        f"the docstring of {name} (or of its module) does not cite {citation}: the map says it "
        "implements it")


def test_theory_citation_parsing():
    assert _citation("[G] (57)/(58)")[1].search("ECT [G] (57)")
    assert not _citation("[G] (5)")[1].search("(57)")
    assert _citation("[G] (68a)")[1].search("(68a–d)")
    assert _citation("[P] Appendix II")[1].search("[P] Appendix II")
    assert _citation("[G] Fig. 8")[0] == "[G]"
