"""Small formulas have one home (issue 20, item 7): a second copy in ``stiffness_pin/`` fails.

Each rule of :data:`RULES` names a formula, the one place where it may be written (its home) and
a detector over the source (AST, or a regular expression over the code without its comments and
strings). :data:`ALLOWED` lists the places that write a similar expression for a different
question, each with its reason.
"""

from __future__ import annotations

import ast
import io
import re
import tokenize
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

import pytest

import stiffness_pin as sp
from stiffness_pin.options import FRAMES, MAPPINGS, SINGULAR, SPACES

PACKAGE = Path(sp.__file__).resolve().parent
SOURCES = sorted(p for p in PACKAGE.rglob("*.py") if "robots" not in p.relative_to(PACKAGE).parts)


def _rel(path: Path) -> str:
    return path.relative_to(PACKAGE).as_posix()


def _code_lines(text: str) -> list[str]:
    """The source lines with comments and string literals blanked (positions kept)."""
    lines = text.splitlines()
    out = [list(line) for line in lines]
    for tok in tokenize.generate_tokens(io.StringIO(text).readline):
        if tok.type in (tokenize.COMMENT, tokenize.STRING) or tok.type == getattr(
                tokenize, "FSTRING_MIDDLE", -1):
            (r0, c0), (r1, c1) = tok.start, tok.end
            for r in range(r0, r1 + 1):
                row = out[r - 1]
                lo = c0 if r == r0 else 0
                hi = c1 if r == r1 else len(row)
                row[lo:hi] = " " * (hi - lo)
    return ["".join(row) for row in out]


# -- detectors: (tree, text) -> line numbers -------------------------------------------------

def _same(a: ast.AST, b: ast.AST) -> bool:
    return ast.dump(a) == ast.dump(b)


def _transposed(node: ast.AST) -> ast.AST | None:
    """``X`` when ``node`` is ``X.T``, ``X.mT``, ``np.swapaxes(X, …)``, ``X.swapaxes(…)``,
    ``np.transpose(X, …)`` or ``X.transpose(…)``."""
    if isinstance(node, ast.Attribute) and node.attr in ("T", "mT"):
        return node.value
    if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute):
        if node.func.attr in ("swapaxes", "transpose"):
            is_np = isinstance(node.func.value, ast.Name) and node.func.value.id in ("np", "numpy")
            if is_np and node.args:
                return node.args[0]
            if not is_np:
                return node.func.value
    return None


def symmetric_or_skew_part(tree: ast.AST, _text: str) -> Iterator[int]:
    """``X ± Xᵀ`` in any spelling: ``½(K + Kᵀ)``, ``½(K − Kᵀ)``, a symmetry residual."""
    for node in ast.walk(tree):
        if isinstance(node, ast.BinOp) and isinstance(node.op, (ast.Add, ast.Sub)):
            left, right = _transposed(node.right), _transposed(node.left)
            if (left is not None and _same(left, node.left)) or (
                    right is not None and _same(right, node.right)):
                yield node.lineno


def _calls(node: ast.AST, names: tuple[str, ...]) -> bool:
    return any(isinstance(n, ast.Call) and (getattr(n.func, "attr", None) in names
                                            or getattr(n.func, "id", None) in names)
               for n in ast.walk(node))


def cholesky(tree: ast.AST, _text: str) -> Iterator[int]:
    """A Cholesky factorisation (the positive-definiteness test of the package)."""
    for node in ast.walk(tree):
        if _is_call(node, ("cholesky", "cho_factor")):
            yield node.lineno


def eigenvalue_sign_test(tree: ast.AST, _text: str) -> Iterator[int]:
    """``eigvalsh(K)[0] <= 0``, ``eigvalsh(K).min() > 0``, ``np.all(eigvals(K) > 0)``."""
    for node in ast.walk(tree):
        if isinstance(node, ast.Compare):
            sides = [node.left, *node.comparators]
            zero = any(isinstance(s, ast.Constant) and s.value == 0 for s in sides)
            if zero and any(_calls(s, ("eigvalsh", "eigvals", "eigh", "eig")) for s in sides):
                yield node.lineno


def _is_call(node: ast.AST, names: tuple[str, ...]) -> bool:
    return isinstance(node, ast.Call) and (getattr(node.func, "attr", None) in names
                                           or getattr(node.func, "id", None) in names)


def order_permutation(tree: ast.AST, _text: str) -> Iterator[int]:
    """``[[0, I], [I, 0]]`` (``np.block`` of zeros and identities) or ``concat(x[3:], x[:3])``."""
    for node in ast.walk(tree):
        if isinstance(node, ast.List) and len(node.elts) == 2 and all(
                isinstance(r, ast.List) and len(r.elts) == 2 for r in node.elts):
            (a, b), (c, d) = (r.elts for r in node.elts)
            if (_is_call(a, ("zeros",)) and _is_call(d, ("zeros",))
                    and _is_call(b, ("eye", "identity")) and _is_call(c, ("eye", "identity"))):
                yield node.lineno
        if isinstance(node, (ast.List, ast.Tuple)) and len(node.elts) == 2:
            a, b = node.elts
            if (isinstance(a, ast.Subscript) and isinstance(b, ast.Subscript)
                    and _same(a.value, b.value)
                    and ast.unparse(a.slice) == "3:" and ast.unparse(b.slice) == ":3"):
                yield node.lineno


def _negated(a: ast.AST, b: ast.AST) -> bool:
    return (isinstance(b, ast.UnaryOp) and isinstance(b.op, ast.USub) and _same(a, b.operand)) or (
        isinstance(a, ast.UnaryOp) and isinstance(a.op, ast.USub) and _same(a.operand, b))


def cross_matrix_or_vee(tree: ast.AST, _text: str) -> Iterator[int]:
    """A hand-written ``[a]×`` (3×3, zero diagonal, ``M[j][i] = −M[i][j]``) or its inverse, the
    vee ``M[2, 1] − M[1, 2]``."""
    for node in ast.walk(tree):
        if isinstance(node, (ast.List, ast.Tuple)) and len(node.elts) == 3 and all(
                isinstance(r, (ast.List, ast.Tuple)) and len(r.elts) == 3 for r in node.elts):
            M = [r.elts for r in node.elts]
            diagonal = all(isinstance(M[i][i], ast.Constant) and M[i][i].value == 0
                           for i in range(3))
            if diagonal and all(_negated(M[i][j], M[j][i]) for i, j in ((0, 1), (0, 2), (1, 2))):
                yield node.lineno
        if (isinstance(node, ast.BinOp) and isinstance(node.op, ast.Sub)
                and isinstance(node.left, ast.Subscript) and isinstance(node.right, ast.Subscript)
                and _same(node.left.value, node.right.value)):
            li, ri = (ast.unparse(x.slice).strip("()") for x in (node.left, node.right))
            pair = re.fullmatch(r"(.*?)(\d), (\d)", li)
            if pair and pair.group(2) != pair.group(3) and \
                    ri == f"{pair.group(1)}{pair.group(3)}, {pair.group(2)}":
                yield node.lineno


def _regex(pattern: str) -> Callable[[ast.AST, str], Iterator[int]]:
    compiled = re.compile(pattern)

    def detect(_tree: ast.AST, text: str) -> Iterator[int]:
        for i, line in enumerate(_code_lines(text), 1):
            if compiled.search(line):
                yield i

    detect.__doc__ = f"the code (comments and strings aside) matches ``{pattern}``"
    return detect


def condition_number(tree: ast.AST, text: str) -> Iterator[int]:
    """``np.linalg.cond`` or a ratio of extreme singular values (``s[0] / s[-1]``,
    ``s[:, 0] / s[:, -1]``, ``s.max() / s.min()``)."""
    for node in ast.walk(tree):
        if _is_call(node, ("cond",)):
            yield node.lineno
    yield from _regex(r"(\w+)\[([:.,\s]*)0\]\s*/\s*\1\[\2-1\]|(\w+)\.max\(\)\s*/\s*\3\.min\(\)"
                      r"|max\((\w+)\)\s*/\s*(?:np\.)?min\(\4\)")(tree, text)


def milli_scaling(tree: ast.AST, text: str) -> Iterator[int]:
    """``1e3 *`` or ``* 1e3`` (also ``1000``, ``1000.0``): metres to mm, radians to mrad."""
    yield from _regex(r"(?<![\w.])1(?:e3|000(?:\.0*)?)\s*\*|\*\s*1(?:e3|000(?:\.0*)?)(?![\w.])")(
        tree, text)


def csv_number_format(tree: ast.AST, text: str) -> Iterator[int]:
    """A full-precision number format (``%.10g``, ``{:.12g}``, ``repr(float(…))``) or
    ``np.savetxt``: what a CSV writes its numbers with."""
    for node in ast.walk(tree):
        if isinstance(node, ast.Constant) and isinstance(node.value, str) and re.search(
                r"%\.(1\d|[2-9]\d)g|^\.(1\d|[2-9]\d)[geEf]$", node.value):
            yield node.lineno
        if _is_call(node, ("savetxt",)) or (_is_call(node, ("repr",)) and node.args
                                            and _is_call(node.args[0], ("float",))):
            yield node.lineno


#: the grammar functions of :mod:`stiffness_pin.cli.arguments`, where text becomes a number
GRAMMAR = ("parse_number", "number_list", "parse_integer", "parse_max_condition", "parse")
#: ``type=`` callables of ``add_argument`` that follow the grammar (``float``/``int`` do not:
#: they read ``"1_0"`` as 10 and ``" nan"`` as NaN)
STR_METHODS = ("split", "rsplit", "partition", "rpartition", "strip", "lstrip", "rstrip",
               "removeprefix", "removesuffix", "splitlines", "replace", "lower")


def _texts(function: ast.AST) -> set[str]:
    """Names that hold text in ``function``: ``str`` parameters, and names bound from a string
    method (``parts = spec.split(":")``, ``for x in row.split(",")``)."""
    names = set()
    if isinstance(function, (ast.FunctionDef, ast.AsyncFunctionDef)):
        for a in [*function.args.args, *function.args.kwonlyargs]:
            if a.annotation is not None and ast.unparse(a.annotation) in ("str", "str | None"):
                names.add(a.arg)
    for node in ast.walk(function):
        targets, value = [], None
        if isinstance(node, ast.Assign):
            targets, value = node.targets, node.value
        elif isinstance(node, (ast.For, ast.comprehension)):
            targets, value = [node.target], node.iter
        if value is not None and _calls(value, STR_METHODS):
            names |= {n.id for t in targets for n in ast.walk(t) if isinstance(n, ast.Name)}
    return names


def cli_number_parsing(tree: ast.AST, _text: str) -> Iterator[int]:
    """``float(text)``/``int(text)`` in the command line, or ``type=float``/``type=int`` on an
    option: numbers from text go through the grammar of :mod:`stiffness_pin.cli.arguments`."""
    for node in ast.walk(tree):
        if isinstance(node, ast.keyword) and node.arg == "type" and isinstance(
                node.value, ast.Name) and node.value.id in ("float", "int"):
            yield node.value.lineno
    for function in ast.walk(tree):
        if not isinstance(function, (ast.FunctionDef, ast.AsyncFunctionDef)) or \
                function.name in GRAMMAR:
            continue
        texts = _texts(function)
        for node in ast.walk(function):
            if not (_is_call(node, ("float", "int")) and isinstance(node.func, ast.Name)
                    and node.args):
                continue
            arg = node.args[0]
            base = arg.value if isinstance(arg, ast.Subscript) else arg
            if (isinstance(base, ast.Name) and base.id in texts) or _calls(arg, STR_METHODS):
                yield node.lineno


VOCABULARIES = {"space": set(SPACES), "frame": set(FRAMES), "singular": set(SINGULAR),
                "mapping": set(MAPPINGS)}


def cli_vocabulary(tree: ast.AST, _text: str) -> Iterator[int]:
    """A tuple or list of two or more words of one option vocabulary (spaces, frames,
    ``singular``, mappings) written out in the command line: ``choices=("planar", "se3")``
    (a membership test such as ``frame in ("body", "spatial")`` is a condition, not a
    vocabulary)."""
    tested = {id(c) for node in ast.walk(tree) if isinstance(node, ast.Compare)
              and all(isinstance(op, (ast.In, ast.NotIn)) for op in node.ops)
              for c in node.comparators}  # ``frame in ("body", "spatial")``: a condition
    for node in ast.walk(tree):
        if id(node) in tested:
            continue
        if isinstance(node, (ast.Tuple, ast.List, ast.Set)) and len(node.elts) >= 2 and all(
                isinstance(e, ast.Constant) and isinstance(e.value, str) for e in node.elts):
            words = {e.value for e in node.elts}
            if any(words <= vocabulary for vocabulary in VOCABULARIES.values()):
                yield node.lineno


@dataclass(frozen=True)
class Rule:
    formula: str
    homes: tuple[str, ...]  # the files (relative to stiffness_pin/) where it may be written
    detect: Callable[[ast.AST, str], Iterator[int]]
    within: str = ""  # only files under this folder are searched ("" for all)


RULES = {
    "symmetric/skew part": Rule("½(K ± Kᵀ) and the symmetry test: quantities.symmetric_part, "
                                "skew_part, is_symmetric_matrix", ("quantities.py",),
                                symmetric_or_skew_part),
    "cholesky": Rule("positive definiteness: quantities.is_positive_definite",
                     ("quantities.py",), cholesky),
    "eigenvalue sign": Rule("positive definiteness: quantities.is_positive_definite",
                            ("quantities.py",), eigenvalue_sign_test),
    "order permutation": Rule("P = [[0, I], [I, 0]]: properties.reorder", ("properties.py",),
                              order_permutation),
    "cross matrix / vee": Rule("[a]× and vee: pin.skew / pin.unSkew", (), cross_matrix_or_vee),
    "condition number": Rule("the 2-norm condition number: screening.condition_numbers",
                             ("screening.py",), condition_number),
    "milli": Rule("metres → mm, rad → mrad: textio.milli", ("textio.py",), milli_scaling),
    "csv number format": Rule("the CSV number format: textio.CSV_FORMAT / format_csv_rows",
                              ("textio.py",), csv_number_format),
    "cli number parsing": Rule("numbers from text: cli.arguments.NUMBER (the functions of "
                               "GRAMMAR)", (), cli_number_parsing, "cli"),
    "cli vocabulary": Rule("option vocabularies: options.SPACES, FRAMES, SINGULAR, MAPPINGS "
                           "(through cli.arguments.add_*_argument)", (), cli_vocabulary, "cli"),
}

#: (rule, file) -> why a match there answers a different question
ALLOWED = {
    ("cholesky", "screws.py"): "the eigenscrews use the factor L of K = L Lᵀ itself (a change "
    "of variables for the generalized eigenproblem), not a yes/no test",
    ("cholesky", "identification/spd.py"): "the Cholesky parameters of an SPD estimate: the "
    "factor is the parameterisation of the fit",
}


def _findings(rule_name: str, rule: Rule) -> list[str]:
    found = []
    for path in SOURCES:
        rel = _rel(path)
        if rel in rule.homes or (rule_name, rel) in ALLOWED:
            continue
        if rule.within and not rel.startswith(rule.within + "/"):
            continue
        text = path.read_text(encoding="utf-8")
        lines = sorted(set(rule.detect(ast.parse(text), text)))
        source = text.splitlines()
        found += [f"{rel}:{n}: {source[n - 1].strip()}" for n in lines]
    return found


@pytest.mark.parametrize("rule_name", list(RULES))
def test_one_home(rule_name):
    rule = RULES[rule_name]
    found = _findings(rule_name, rule)
    home = ", ".join(rule.homes) or "Pinocchio / the shared module"
    assert not found, (f"{rule.formula}: written outside its home ({home}):\n  "
                       + "\n  ".join(found))


def test_allowed_places_exist():
    for (rule_name, rel), reason in ALLOWED.items():
        assert rule_name in RULES and (PACKAGE / rel).is_file() and reason, (rule_name, rel)


SAMPLES = {
    "symmetric/skew part": ["S = 0.5 * (K + K.T)", "S = (K + K.T) / 2",
                            "S = 0.5 * (K + np.swapaxes(K, -1, -2))", "r = np.abs(K - K.T).max()",
                            "S = 0.5 * (K[i] + K[i].swapaxes(0, 1))"],
    "cholesky": ["np.linalg.cholesky(K)", "scipy.linalg.cho_factor(K)"],
    "eigenvalue sign": ["ok = np.linalg.eigvalsh(K)[0] <= 0", "ok = eigvalsh(S).min() > 0",
                        "ok = np.all(np.linalg.eigvals(K) > 0)"],
    "order permutation": ["P = np.block([[np.zeros((3, 3)), np.eye(3)], [np.eye(3), "
                          "np.zeros((3, 3))]])", "y = np.concatenate([x[3:], x[:3]])"],
    "cross matrix / vee": ["S = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])",
                           "S = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])",
                           "w = M[2, 1] - M[1, 2]", "w = M[..., 2, 1] - M[..., 1, 2]"],
    "condition number": ["c = np.linalg.cond(J)", "c = s[0] / s[-1]", "c = s[:, 0] / s[:, -1]",
                         "c = s.max() / s.min()"],
    "milli": ["d = 1e3 * x", "d = x * 1e3", "d = 1000.0 * x"],
    "csv number format": ["t = '%.10g' % x", "t = f'{x:.12g}'", "t = repr(float(x))",
                          "np.savetxt(f, a)"],
    "cli number parsing": ["def f(text: str):\n    return float(text)",
                           "def f(spec):\n    parts = spec.split(':')\n    return int(parts[2])",
                           "p.add_argument('--x', type=float)",
                           "def f(r):\n    return [float(x) for x in r.split(',')]"],
    "cli vocabulary": ["p.add_argument('--space', choices=('planar', 'translation', 'se3'))",
                       "MAPS = ('ct', 'cct')"],
}

CLEAN = ["if frame in ('body', 'spatial'): pass", "x = K @ K.T", "y = 0.5 * (A + B.T)",
         "w = M[2, 1] - N[1, 2]", "s = 1e3", "n = 1e-3 * x",
         "t = f'{x:.5g}'", "u = float(np.max(a))", "c = (\"body\",)", "k = 2 * x[3:]"]


@pytest.mark.parametrize("rule_name", list(SAMPLES))
def test_detectors_find_each_spelling(rule_name):
    for sample in SAMPLES[rule_name]:
        assert list(RULES[rule_name].detect(ast.parse(sample), sample)), (rule_name, sample)


def test_detectors_leave_other_code_alone():
    for sample in CLEAN:
        tree = ast.parse(sample)
        hits = [name for name, rule in RULES.items() if list(rule.detect(tree, sample))]
        assert not hits, (sample, hits)
