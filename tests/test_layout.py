"""The architecture rules of the package, checked on its source (see README, "Layout").

- The core (the modules directly in ``stiffness_pin/``) imports no family; a family
  (``studies``, ``identification``, ``control``, ``workspace``, ``flexible``) imports the core and
  no CLI (the studies may use every family; identification uses the one equilibrium solver of
  ``flexible``); only
  ``cli`` imports from every layer. No module imports a private name from another module.
- Every exception class is defined in ``errors.py`` (and exported at top level).
- Function bodies hold at most 60 lines and modules at most 600, unless a comment says why
  (``# long: <reason>`` on the line before the ``def``, or in the first ten lines of the module).
- The source cites the papers' equations or the project's own documents, never a file outside the
  repository (no "SPEC §" references).
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import stiffness_pin as sp

PACKAGE = Path(sp.__file__).resolve().parent
FAMILIES = ("studies", "identification", "control", "workspace", "flexible", "plots")
MAX_FUNCTION_LINES = 60
MAX_MODULE_LINES = 600

SOURCES = sorted(p for p in PACKAGE.rglob("*.py") if "robots" not in p.relative_to(PACKAGE).parts)


def _layer(path: Path) -> str:
    parts = path.relative_to(PACKAGE).parts
    if parts[0] in ("cli", "__main__.py"):
        return "cli"
    return parts[0] if parts[0] in FAMILIES else "core"


def _imported_modules(path: Path, tree: ast.Module):
    """(absolute dotted module, imported names) of every ``from … import …`` of ``path``."""
    package = ["stiffness_pin", *path.relative_to(PACKAGE).with_suffix("").parts[:-1]]
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[: len(package) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            yield node, mod, [a.name for a in node.names]
        elif isinstance(node, ast.Import):
            for a in node.names:
                yield node, a.name, []


def _target_layer(module: str, names: list[str]) -> str | None:
    parts = module.split(".")
    if parts[0] != "stiffness_pin":
        return None
    if len(parts) == 1:  # "from stiffness_pin import x": x is a module or a name
        first = names[0] if names else ""
        return "cli" if first == "cli" else first if first in FAMILIES else "core"
    if parts[1] == "cli":
        return "cli"
    return parts[1] if parts[1] in FAMILIES else "core"


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: str(p.relative_to(PACKAGE)))
def test_imports_follow_the_layers(path):
    tree = ast.parse(path.read_text(encoding="utf-8"))
    layer = _layer(path)
    if path.name == "__init__.py" and path.parent == PACKAGE:
        return  # the top-level API re-exports every family (lazily)
    for node, module, names in _imported_modules(path, tree):
        target = _target_layer(module, names)
        if target is None:
            continue
        if layer == "core":
            assert target == "core", f"{path.name}:{node.lineno} core imports {module}"
        elif layer != "cli":
            assert target in ("core", layer) or (layer == "studies" and target in FAMILIES) or (
                layer == "identification" and target == "flexible"), (
                f"{path.name}:{node.lineno} family {layer} imports {module}")
        private = [n for n in names if n.startswith("_") and not n.startswith("__")]
        assert not private, f"{path.name}:{node.lineno} imports private {private} from {module}"


def _comment_before(lines: list[str], lineno: int) -> bool:
    i = lineno - 2  # the line before the def (decorators come after such a comment)
    while i >= 0 and lines[i].lstrip().startswith("@"):
        i -= 1
    return i >= 0 and lines[i].lstrip().startswith("# long:")


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: str(p.relative_to(PACKAGE)))
def test_functions_and_modules_are_short(path):
    text = path.read_text(encoding="utf-8")
    lines = text.splitlines()
    if len(lines) > MAX_MODULE_LINES:
        assert any(ln.startswith("# long:") for ln in lines[:10]), (
            f"{path.name} has {len(lines)} lines (> {MAX_MODULE_LINES}) and no '# long:' reason")
    for node in ast.walk(ast.parse(text)):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            body_start = node.body[0].lineno
            if (isinstance(node.body[0], ast.Expr) and isinstance(node.body[0].value, ast.Constant)
                    and len(node.body) > 1):
                body_start = node.body[1].lineno  # the docstring does not count
            n = node.end_lineno - body_start + 1
            assert n <= MAX_FUNCTION_LINES or _comment_before(lines, node.lineno), (
                f"{path.name}:{node.lineno} {node.name} has a {n}-line body "
                f"(> {MAX_FUNCTION_LINES}) and no '# long:' reason")


def test_every_exception_lives_in_errors_and_is_exported():
    for path in SOURCES:
        if path.name == "errors.py":
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ClassDef):
                bases = {getattr(b, "id", getattr(b, "attr", "")) for b in node.bases}
                assert not any(b.endswith(("Error", "Exception")) for b in bases), (
                    f"{path.relative_to(PACKAGE)} defines exception {node.name}")
    from stiffness_pin import errors

    defined = [n for n, v in vars(errors).items() if isinstance(v, type)
               and issubclass(v, BaseException) and v.__module__ == errors.__name__]
    assert len(defined) >= 4
    for name in defined:
        assert getattr(sp, name) is getattr(errors, name), f"{name} is not exported at top level"


def test_no_references_to_files_outside_the_repository():
    offenders = [f"{p.relative_to(PACKAGE)}:{i}" for p in SOURCES
                 for i, ln in enumerate(p.read_text(encoding="utf-8").splitlines(), 1)
                 if "SPEC §" in ln or "SPEC.md" in ln]
    assert not offenders, offenders


def test_the_catalog_module_is_not_shadowed():
    import importlib

    module = importlib.import_module("stiffness_pin.robot_catalog")
    assert callable(sp.catalog) and sp.catalog is module.catalog
