"""Every public signature follows the table "Names, types and defaults" of docs/conventions.md.

The table is read from the markdown itself, so the document is the reference: a row's
``parameter`` column gives the name, its ``default`` column the default and the position
(``required, 2nd``: a positional parameter without default at that place; a literal such as
``"world_aligned"``: a keyword-only option with that default).

The public API is what ``__all__`` declares: the top level (``stiffness_pin.__all__``) and every
module of the package (the families and their modules; the command line excluded) that declares
``__all__``. For each public function:

1. **Positionals.** A parameter named after a positional concept of the table (``robot``, ``q``,
   ``Q``, ``theta``, ``k_theta``, ``k_cart``, ``wrench``) is positional, has no default (the
   wrench: ``None``, or none where the function needs a load: ``geometric_stiffness``), and these
   come in the table's order (robot, q|Q|theta, k_theta|k_cart, wrench), next to each other,
   ``robot`` first when present.
2. **Options.** A parameter named after any other concept of the table is keyword-only (after
   ``*``) and has the table's default. ``singular`` defaults to ``"raise"`` on one configuration
   and to ``"mask"`` on stacks. **The stack rule:** a function works on stacks when its second
   parameter is ``Q``, or its name contains ``batch`` or ``map`` (``stiffness_map(robot, theta,
   ...)`` maps a stack of joint coordinates).
3. **One load rule.** A function that takes a ``wrench`` together with a ``robot`` (or a
   ``result``, which carries one) also takes ``wrench_frame``.
4. **No synonyms.** No parameter (of functions, of class constructors and public methods) and no
   field of a public dataclass uses a synonym of a concept of the table (:data:`SYNONYMS`).
5. **One order.** Two options of the table come in the same relative order in every function
   that has both.
"""

from __future__ import annotations

import ast
import dataclasses
import importlib
import inspect
import re
from pathlib import Path

import pytest

import stiffness_pin as sp

ROOT = Path(__file__).resolve().parent.parent
CONVENTIONS = ROOT / "docs" / "conventions.md"
PACKAGE = Path(sp.__file__).resolve().parent
TABLE_TITLE = "Names, types and defaults"

#: synonyms that the table's names replace (a parameter or field name -> the table's name)
SYNONYMS = {
    r"angles\w*": "theta (joint coordinates)",
    r"xi\d*|xi_\w+": "theta (joint coordinates)",
    r"thetas": "theta",
    r"configurations?": "q / Q",
    r"q_cmd|q_ref|q_unloaded": "q (the unloaded configuration)",
    r"wrenches|tip_wrench|F": "wrench",
    r"k|K_theta|Ktheta|k_joint|joint_stiffness|k_ctrl": "k_theta (joint stiffness, or its field)",
    r"K_c|Kc|k_c|K_cart": "k_cart",
    r"model": "mapping",  # for parameters; a Robot's Pinocchio ``model`` is no mapping
    r"pseudo_inverse|pinv": "singular",
    r"max_cond|cond_max|condition_limit": "max_condition",
    r"load_frame|result_frame|output_frame": "wrench_frame / frame",
}

#: parameters that a function documents as its own positionals although the table lists them as
#: options (by function name: neither keyword-only nor the table's default), with the reason
OWN_POSITIONALS: dict[str, tuple[set[str], str]] = {
    "primer_value": ({"c"}, "[P]'s primer coefficients a, b, c, d: c is not the ECT vector"),
    "map_columns": ({"space", "frame"}, "names the CSV columns of a map already computed in "
                    "that space and frame: the subject of the function, not an option"),
    "deflection_columns": ({"space"}, "names the CSV columns of deflections in that space"),
}

#: functions that take a wrench and a robot without a ``wrench_frame`` option, with the reason
LOAD_RULE_EXEMPT = {
    "change_wrench_frame": "changes a wrench between two frames: from_frame is its wrench frame",
}

#: the second parameter of the table (its position is given as "required, 2nd" by q and Q;
#: theta takes the same place, where joint coordinates are sampled, integrated or fitted)
SECOND = ("q", "Q", "theta")

ORDINAL = re.compile(r"\b(\d)(?:st|nd|rd|th)\b")


# -- the table ------------------------------------------------------------------------------

def _table() -> list[dict]:
    text = CONVENTIONS.read_text(encoding="utf-8")
    m = re.search(rf"^## {re.escape(TABLE_TITLE)}\n(.*?)(?=^## |\Z)", text, re.S | re.M)
    assert m, f"docs/conventions.md has no '## {TABLE_TITLE}' section"
    rows = [ln for ln in m.group(1).splitlines() if ln.startswith("|")]
    header = [c.strip() for c in rows[0].strip("|").split("|")]
    assert header[:2] == ["concept", "parameter"] and header[-1] == "default", header
    out = []
    for ln in rows[2:]:  # after the header and the |---| line
        cells = [c.strip() for c in ln.strip().strip("|").split("|")]
        concept, param, default = cells[0], cells[1], cells[-1]
        name = re.fullmatch(r"`(\w+)`", param)
        assert name, f"row {concept!r}: parameter cell {param!r} is not one `name`"
        out.append(_row(concept, name.group(1), default))
    return out


_NOT_LITERAL = object()


def _literal(text: str):
    """A Python literal (``"cct"``, ``1e8``, ``None``, ``()``), else :data:`_NOT_LITERAL` (a
    name quoted in the cell, such as ``default_space``)."""
    try:
        return ast.literal_eval(text)
    except (ValueError, SyntaxError):
        return _NOT_LITERAL


def _row(concept: str, name: str, default: str) -> dict:
    literals = [_literal(x) for x in re.findall(r"`([^`]+)`", default)]
    literals = [x for x in literals if x is not _NOT_LITERAL]
    ordinal = ORDINAL.search(default)
    required = default.startswith("required")  # not "`None` (required by `"ect"`)"
    positional = required or ordinal is not None or name in SECOND
    slot = int(ordinal.group(1)) if ordinal else (2 if name in SECOND else None)
    return {"concept": concept, "name": name, "positional": positional, "slot": slot,
            "required": required, "defaults": literals, "text": default}


TABLE = _table()
BY_NAME = {r["name"]: r for r in TABLE}
POSITIONAL = {r["name"]: r for r in TABLE if r["positional"]}
OPTIONS = {r["name"]: r for r in TABLE if not r["positional"]}


def test_the_table_is_read():
    assert [n for n in POSITIONAL] == ["robot", "q", "Q", "theta", "pose", "poses", "k_theta",
                                                        "k_cart", "wrench"]
    assert {"wrench_frame", "frame", "space", "mapping", "max_condition", "singular", "gravity",
            "links", "passive"} <= set(OPTIONS)
    assert OPTIONS["wrench_frame"]["defaults"] == ["world_aligned"]
    assert OPTIONS["frame"]["defaults"] == ["body"]
    assert OPTIONS["singular"]["defaults"] == ["raise", "mask"]
    assert "stacks" in OPTIONS["singular"]["text"]
    assert POSITIONAL["wrench"]["defaults"] == [None] and POSITIONAL["wrench"]["slot"] == 4
    assert all(OPTIONS[n]["defaults"] for n in OPTIONS), "every option states its default"


# -- the public API -------------------------------------------------------------------------

def _declares_all(path: Path) -> bool:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    return any(isinstance(node, (ast.Assign, ast.AnnAssign))
               and any(getattr(t, "id", None) == "__all__"
                       for t in (node.targets if isinstance(node, ast.Assign) else [node.target]))
               for node in tree.body)


def _public_modules() -> list:
    modules = [sp]
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE)
        if rel.parts[0] in ("cli", "__main__.py", "__init__.py") or "robots" in rel.parts:
            continue
        if _declares_all(path):
            dotted = ".".join(("stiffness_pin", *rel.with_suffix("").parts))
            modules.append(importlib.import_module(dotted.removesuffix(".__init__")))
    return modules


def _public_objects():
    """(label, object) of every function and class that some ``__all__`` exports, once."""
    seen: dict[int, tuple[str, object]] = {}
    for module in _public_modules():
        for name in module.__all__:
            obj = getattr(module, name)
            if (inspect.isfunction(obj) or inspect.isclass(obj)) and id(obj) not in seen:
                seen[id(obj)] = (f"{module.__name__}.{name}", obj)
    return sorted(seen.values(), key=lambda item: item[0])


OBJECTS = _public_objects()
FUNCTIONS = [(label, f) for label, f in OBJECTS if inspect.isfunction(f)]
CLASSES = [(label, c) for label, c in OBJECTS
           if inspect.isclass(c) and not issubclass(c, BaseException)]


def _is_stack_function(name: str, params: list[inspect.Parameter]) -> bool:
    """The stack rule of the module docstring."""
    return (len(params) > 1 and params[1].name == "Q") or "batch" in name or "map" in name


#: the synonyms that also apply to class attributes
ATTRIBUTE_SYNONYMS = {k: v for k, v in SYNONYMS.items() if k != "model"}


def _synonym(name: str, synonyms: dict[str, str] = SYNONYMS) -> str | None:
    for pattern, replacement in synonyms.items():
        if re.fullmatch(pattern, name):
            return replacement
    return None


# -- the checks -----------------------------------------------------------------------------

def _positional_problems(params: list[inspect.Parameter]) -> list[str]:
    problems = []
    positional_kinds = (inspect.Parameter.POSITIONAL_ONLY, inspect.Parameter.POSITIONAL_OR_KEYWORD)
    table_params = [(i, p) for i, p in enumerate(params) if p.name in POSITIONAL]
    for _, p in table_params:
        row = POSITIONAL[p.name]
        if p.kind not in positional_kinds:
            problems.append(f"{p.name} must be positional ({row['text']})")
        if row["required"] and p.default is not p.empty:
            problems.append(f"{p.name} must be required, has default {p.default!r}")
        if not row["required"] and p.default is not p.empty and p.default not in row["defaults"]:
            problems.append(f"{p.name} defaults to {p.default!r}, the table says "
                            f"{row['defaults'][0]!r}")
    slots = [POSITIONAL[p.name]["slot"] for _, p in table_params]
    if slots != sorted(slots) or len(set(slots)) != len(slots):
        problems.append("positional order must be robot, q|Q|theta, k_theta|k_cart, wrench; got "
                        + ", ".join(p.name for _, p in table_params))
    index = [i for i, _ in table_params]
    if index and index != list(range(index[0], index[0] + len(index))):
        problems.append("the table's positionals must stand together; got "
                        + ", ".join(p.name for p in params[index[0]:index[-1] + 1]))
    if any(p.name == "robot" for _, p in table_params) and params[0].name != "robot":
        problems.append("robot must be the first parameter")
    return problems


def _option_problems(label: str, params: list[inspect.Parameter]) -> list[str]:
    problems = []
    name = label.rsplit(".", 1)[-1]
    own = OWN_POSITIONALS.get(name, (set(), ""))[0]
    stacks = _is_stack_function(name, params)
    for p in params:
        row = OPTIONS.get(p.name)
        if row is None or p.name in own:
            continue
        if p.kind is not inspect.Parameter.KEYWORD_ONLY:
            problems.append(f"{p.name} must be keyword-only (after *)")
        expected = row["defaults"][-1] if p.name == "singular" and stacks else row["defaults"][0]
        if p.default is p.empty or type(p.default) is not type(expected) \
                or p.default != expected:
            shown = "none" if p.default is p.empty else repr(p.default)
            where = " (a function on stacks)" if p.name == "singular" and stacks else ""
            problems.append(f"{p.name} defaults to {shown}, the table says {expected!r}{where}")
    return problems


def _load_problems(label: str, params: list[inspect.Parameter]) -> list[str]:
    names = {p.name for p in params}
    if label.rsplit(".", 1)[-1] in LOAD_RULE_EXEMPT:
        return []
    if "wrench" in names and names & {"robot", "result"} and "wrench_frame" not in names:
        return ["takes a wrench but no wrench_frame option (the one load rule)"]
    return []


def _synonym_problems(names, synonyms: dict[str, str] = SYNONYMS) -> list[str]:
    return [f"{n} is a synonym: the table says {_synonym(n, synonyms)}" for n in names
            if _synonym(n, synonyms)]


@pytest.mark.parametrize("label,function", FUNCTIONS, ids=[label for label, _ in FUNCTIONS])
def test_public_function_follows_the_table(label, function):
    params = list(inspect.signature(function).parameters.values())
    problems = (_positional_problems(params) + _option_problems(label, params)
                + _load_problems(label, params) + _synonym_problems(p.name for p in params))
    assert not problems, f"{label}{inspect.signature(function)}:\n  " + "\n  ".join(problems)


def _class_names(cls) -> list[str]:
    names = []
    if dataclasses.is_dataclass(cls):
        names += [f.name for f in dataclasses.fields(cls)]
    try:
        names += [n for n in inspect.signature(cls).parameters if n not in names]
    except (TypeError, ValueError):
        pass
    for attr, member in vars(cls).items():
        if attr.startswith("_"):
            continue
        if isinstance(member, (property, dataclasses.Field)) or attr in names:
            names.append(attr)
        function = member.__func__ if isinstance(member, (classmethod, staticmethod)) else member
        if inspect.isfunction(function):
            names += [n for n in inspect.signature(function).parameters
                      if n not in ("self", "cls")]
    names += [attr for attr, member in vars(cls).items()
              if isinstance(member, property) and not attr.startswith("_")]
    return list(dict.fromkeys(names))


@pytest.mark.parametrize("label,cls", CLASSES, ids=[label for label, _ in CLASSES])
def test_public_class_uses_no_synonym(label, cls):
    problems = _synonym_problems(_class_names(cls), ATTRIBUTE_SYNONYMS)
    assert not problems, f"{label}:\n  " + "\n  ".join(problems)


def test_options_come_in_one_order():
    order = list(OPTIONS)
    seen: dict[tuple[str, str], str] = {}
    problems = []
    for label, function in FUNCTIONS:
        names = [n for n in inspect.signature(function).parameters if n in OPTIONS]
        for i, a in enumerate(names):
            for b in names[i + 1:]:
                if (b, a) in seen:
                    problems.append(f"{label}: {a} before {b}, {seen[(b, a)]}: {b} before {a}")
                seen.setdefault((a, b), label)
    assert not problems, ("the same options in different orders (table order: "
                          + ", ".join(order) + "):\n  " + "\n  ".join(problems))
