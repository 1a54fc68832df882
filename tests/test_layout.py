"""The architecture rules of the package, checked on its source (see README, "Layout").

- The core (the modules directly in ``stiffness_pin/``) imports no family, not even through the
  top-level package (``from stiffness_pin import vjm_stiffness`` or ``sp.flexible`` inside a core
  module); a family (``studies``, ``identification``, ``control``, ``workspace``, ``flexible``,
  ``plots``, ``reports``) imports the core and no CLI (the studies and the reports may use every
  family); only ``cli`` imports
  from every layer.
- Private names stay in their module: no module imports a private name from another module or
  reads ``module._x`` of another of our modules, and neither do the tests and benchmarks.
- The modules import each other without a cycle (top-level imports; imports inside functions and
  under ``if TYPE_CHECKING`` are not executed at import time).
- Every exception class is defined in an ``errors.py`` module (the core's, or a family's own),
  derives from :class:`~stiffness_pin.errors.StiffnessPinError` and is reachable from the top
  level or from its family.
- Function bodies hold at most 60 lines and modules at most 600, unless a comment says why
  (``# long: <reason>`` on the line before the ``def``, or in the first ten lines of the module).
- The source cites the papers' equations or the project's own documents, never a file outside the
  repository (no "SPEC §" references).
"""

from __future__ import annotations

import ast
import importlib
import inspect
from pathlib import Path

import pytest

import stiffness_pin as sp

#: the checkout: the rules are read on its sources (the tests may import an installed copy)
ROOT = Path(__file__).resolve().parent.parent
PACKAGE = ROOT / "stiffness_pin"
FAMILIES = ("studies", "reports", "identification", "control", "workspace", "flexible", "plots",
            "taskspace", "scene")
MAX_FUNCTION_LINES = 60
MAX_MODULE_LINES = 600

SOURCES = sorted(p for p in PACKAGE.rglob("*.py") if "robots" not in p.relative_to(PACKAGE).parts)
#: the tests and benchmarks, which use the public API only
CLIENTS = sorted([*(ROOT / "tests").rglob("*.py"), *(ROOT / "benchmarks").rglob("*.py")])


def _dotted(path: Path) -> str:
    """``stiffness_pin.flexible.vjm`` for ``stiffness_pin/flexible/vjm.py`` (packages without
    ``.__init__``)."""
    parts = ("stiffness_pin", *path.relative_to(PACKAGE).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _is_module(dotted: str) -> bool:
    """Whether ``dotted`` names a module or package of ``stiffness_pin`` (from the files)."""
    parts = dotted.split(".")
    if parts[0] != "stiffness_pin":
        return False
    base = PACKAGE.joinpath(*parts[1:])
    return base.with_suffix(".py").is_file() or (base / "__init__.py").is_file()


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


def _module_layer(dotted: str) -> str:
    parts = dotted.split(".")
    if len(parts) == 1:
        return "core"
    if parts[1] in ("cli", "__main__"):
        return "cli"
    return parts[1] if parts[1] in FAMILIES else "core"


def _top_level_layer(name: str) -> str:
    """The layer that a name of the top-level package comes from: ``sp.flexible`` and
    ``sp.vjm_stiffness`` are the flexible family, ``sp.Robot`` is the core."""
    if _is_module(f"stiffness_pin.{name}"):
        return _module_layer(f"stiffness_pin.{name}")
    obj = getattr(sp, name, None)
    home = getattr(obj, "__name__", "") if inspect.ismodule(obj) else getattr(obj, "__module__", "")
    return _module_layer(home) if home and home.startswith("stiffness_pin") else "core"


def _target_layer(module: str, names: list[str]) -> str | None:
    """The layer an import reaches; through the top-level package, the layer of each name."""
    parts = module.split(".")
    if parts[0] != "stiffness_pin":
        return None
    if len(parts) == 1:  # "from stiffness_pin import x": x is a module or a name
        layers = {_top_level_layer(n) for n in names} - {"core"}
        return sorted(layers)[0] if layers else "core"
    return _module_layer(module)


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
            everything = layer in ("studies", "reports", "scene") and target in FAMILIES
            assert target in ("core", layer) or everything, (
                f"{path.name}:{node.lineno} family {layer} imports {module}")
        private = [n for n in names if n.startswith("_") and not n.startswith("__")]
        assert not private, f"{path.name}:{node.lineno} imports private {private} from {module}"
    if layer == "core":
        for lineno, name in _top_level_attributes(path, tree):
            assert _top_level_layer(name) == "core", (
                f"{path.name}:{lineno} core reaches {name} of the {_top_level_layer(name)} "
                "family through the top-level package")


def _module_aliases(path: Path | None, tree: ast.Module) -> dict[str, str]:
    """The local names that ``tree``'s imports bind to modules of ``stiffness_pin``
    (``import stiffness_pin as sp`` -> ``{"sp": "stiffness_pin"}``, ``from . import frames``
    -> ``{"frames": "stiffness_pin.frames"}``). ``path`` is ``None`` outside the package."""
    out = {}
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                if a.name.split(".")[0] == "stiffness_pin":
                    out[a.asname] = a.name if a.asname else None
                    if not a.asname:
                        out["stiffness_pin"] = "stiffness_pin"
        elif isinstance(node, ast.ImportFrom):
            if node.level and path is not None:
                package = ["stiffness_pin", *path.relative_to(PACKAGE).with_suffix("").parts[:-1]]
                base = ".".join(package[: len(package) - node.level + 1]
                                + ([node.module] if node.module else []))
            else:
                base = node.module or ""
            for a in node.names:
                if _is_module(f"{base}.{a.name}"):
                    out[a.asname or a.name] = f"{base}.{a.name}"
    out.pop(None, None)
    return out


def _attribute_chains(tree: ast.Module, aliases: dict[str, str]):
    """(line, dotted module, attribute) of every ``alias.a.b`` whose value is one of our
    modules: ``sp.cli.app._x`` gives ``("stiffness_pin.cli.app", "_x")``."""
    for node in ast.walk(tree):
        if not isinstance(node, ast.Attribute):
            continue
        chain, value = [], node.value
        while isinstance(value, ast.Attribute):
            chain.append(value.attr)
            value = value.value
        if isinstance(value, ast.Name) and value.id in aliases:
            dotted = ".".join([aliases[value.id], *reversed(chain)])
            if _is_module(dotted):
                yield node.lineno, dotted, node.attr


def _top_level_attributes(path: Path, tree: ast.Module):
    """(line, name) of every ``stiffness_pin.name`` read through the top-level package."""
    for lineno, dotted, attr in _attribute_chains(tree, _module_aliases(path, tree)):
        if dotted == "stiffness_pin":
            yield lineno, attr


def _private(name: str) -> bool:
    return name.startswith("_") and not name.startswith("__")


def _private_uses(path: Path | None, tree: ast.Module, own: str | None = None) -> list[str]:
    """``module._x`` (and ``getattr(module, "_x")``, ``"stiffness_pin.m._x"`` strings) for our
    modules other than ``own``."""
    aliases = _module_aliases(path, tree)
    chains = _attribute_chains(tree, aliases)
    found = [f"{lineno}: {dotted}.{attr}" for lineno, dotted, attr in chains
             if _private(attr) and dotted != own]
    for node in ast.walk(tree):
        if (isinstance(node, ast.Call) and isinstance(node.func, ast.Name)
                and node.func.id in ("getattr", "setattr", "hasattr", "delattr")
                and len(node.args) >= 2 and isinstance(node.args[0], ast.Name)
                and node.args[0].id in aliases and isinstance(node.args[1], ast.Constant)
                and isinstance(node.args[1].value, str) and _private(node.args[1].value)):
            found.append(f"{node.lineno}: {node.func.id}({aliases[node.args[0].id]}, "
                         f"{node.args[1].value!r})")
        elif isinstance(node, ast.Constant) and isinstance(node.value, str) \
                and node.value.startswith("stiffness_pin."):
            parts = node.value.split(".")
            if any(_private(p) for p in parts) and _is_module(".".join(parts[:-1])):
                found.append(f"{node.lineno}: {node.value!r}")
    return found


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: str(p.relative_to(PACKAGE)))
def test_no_private_access_across_modules(path):
    tree = ast.parse(path.read_text(encoding="utf-8"))
    found = _private_uses(path, tree, own=_dotted(path))
    assert not found, f"{path.relative_to(PACKAGE)} reads private names of other modules: {found}"


@pytest.mark.parametrize("path", CLIENTS, ids=lambda p: str(p.relative_to(ROOT)))
def test_tests_and_benchmarks_use_no_private_names(path):
    tree = ast.parse(path.read_text(encoding="utf-8"))
    found = _private_uses(None, tree)
    for node, module, names in _imported_modules(PACKAGE / "__init__.py", tree):
        if module.split(".")[0] == "stiffness_pin" and not isinstance(node, ast.Import):
            found += [f"{node.lineno}: from {module} import {n}" for n in names if _private(n)]
    assert not found, f"{path.relative_to(ROOT)} uses private names of stiffness_pin: {found}"


def _top_level_imports(tree: ast.Module):
    """The import statements that run when the module is imported: the module body, inside
    ``try``/``if``/``with`` blocks, but not in functions, classes or ``if TYPE_CHECKING``."""
    stack = list(tree.body)
    while stack:
        node = stack.pop()
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            yield node
        elif isinstance(node, ast.If):
            test = ast.unparse(node.test)
            if test not in ("TYPE_CHECKING", "typing.TYPE_CHECKING"):
                stack += node.body
            stack += node.orelse
        elif isinstance(node, ast.Try):
            stack += node.body + node.orelse + node.finalbody
            for handler in node.handlers:
                stack += handler.body
        elif isinstance(node, ast.With):
            stack += node.body


def _import_graph() -> dict[str, set[str]]:
    """Module -> the modules of ``stiffness_pin`` its top-level imports load."""
    graph: dict[str, set[str]] = {}
    for path in SOURCES:
        tree = ast.parse(path.read_text(encoding="utf-8"))
        package = ["stiffness_pin", *path.relative_to(PACKAGE).with_suffix("").parts[:-1]]
        edges = set()
        for node in _top_level_imports(tree):
            if isinstance(node, ast.Import):
                edges |= {a.name for a in node.names if _is_module(a.name)}
                continue
            base = ".".join(package[: len(package) - node.level + 1]
                            + ([node.module] if node.module else [])) if node.level \
                else node.module or ""
            if not _is_module(base):
                continue
            subs = {f"{base}.{a.name}" for a in node.names if _is_module(f"{base}.{a.name}")}
            edges |= subs or {base}
            if len(subs) < len(node.names):  # names of the package itself
                edges.add(base)
        graph[_dotted(path)] = edges - {_dotted(path)}
    return graph


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """One cycle per strongly connected component with more than one module (Tarjan)."""
    index, low, on_stack, stack, components = {}, {}, set(), [], []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                components.append(component)

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return [_one_cycle(graph, sorted(c)) for c in components]


def _one_cycle(graph: dict[str, set[str]], component: list[str]) -> list[str]:
    """A path ``a -> b -> ... -> a`` inside a strongly connected ``component``."""
    members, start = set(component), component[0]
    paths, seen = [[start]], {start}
    while paths:
        path = paths.pop(0)
        for w in sorted(graph[path[-1]] & members):
            if w == start:
                return [*path, start]
            if w not in seen:
                seen.add(w)
                paths.append([*path, w])
    return component


def test_no_import_cycles():
    cycles = _cycles(_import_graph())
    assert not cycles, "import cycles: " + "; ".join(" -> ".join(c) for c in cycles)


def test_the_cycle_finder_finds_cycles():
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a", "d"}, "d": set()}
    assert _cycles(graph) == [["a", "b", "c", "a"]]
    assert _cycles({"a": {"b"}, "b": set()}) == []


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


def test_every_exception_lives_in_an_errors_module_and_is_reachable():
    for path in SOURCES:
        if path.name == "errors.py":
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ClassDef):
                bases = {getattr(b, "id", getattr(b, "attr", "")) for b in node.bases}
                assert not any(b.endswith(("Error", "Exception")) for b in bases), (
                    f"{path.relative_to(PACKAGE)} defines exception {node.name}")
    from stiffness_pin.errors import StiffnessPinError

    defined = []
    for path in SOURCES:
        if path.name != "errors.py":
            continue
        module = importlib.import_module(_dotted(path))
        home = sp if path.parent == PACKAGE else importlib.import_module(
            _dotted(path).rsplit(".", 1)[0])
        for name, value in vars(module).items():
            if not (isinstance(value, type) and issubclass(value, BaseException)
                    and value.__module__ == module.__name__):
                continue
            defined.append(name)
            assert value is StiffnessPinError or issubclass(value, StiffnessPinError), (
                f"{module.__name__}.{name} does not derive from StiffnessPinError")
            assert getattr(home, name, None) is value or getattr(sp, name, None) is value, (
                f"{module.__name__}.{name} is reachable neither from {home.__name__} nor from "
                "the top level")
    assert len(defined) >= 4


def test_no_references_to_files_outside_the_repository():
    offenders = [f"{p.relative_to(PACKAGE)}:{i}" for p in SOURCES
                 for i, ln in enumerate(p.read_text(encoding="utf-8").splitlines(), 1)
                 if "SPEC §" in ln or "SPEC.md" in ln]
    assert not offenders, offenders


def test_the_catalog_module_is_not_shadowed():
    import importlib

    module = importlib.import_module("stiffness_pin.robot_catalog")
    assert callable(sp.catalog) and sp.catalog is module.catalog


def test_every_subpackage_is_packaged():
    """pyproject lists the packages explicitly: a new family missing there is absent from the
    wheel (the source checkout would not show it)."""
    tomllib = pytest.importorskip("tomllib")  # Python 3.11+

    root = Path(__file__).resolve().parent.parent  # the checkout (PACKAGE may be installed)
    listed = set(tomllib.loads((root / "pyproject.toml").read_text())["tool"]
                 ["setuptools"]["packages"])
    source = root / "stiffness_pin"
    found = {".".join(("stiffness_pin", *p.parent.relative_to(source).parts))
             for p in source.rglob("__init__.py")}
    assert "stiffness_pin.robots" in listed  # mapped from the top-level robots/ folder
    assert found - listed == set(), f"not in pyproject's packages: {sorted(found - listed)}"
