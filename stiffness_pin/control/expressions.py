"""A small, safe expression language for the commanded stiffness ``K_ctrl(θ)`` of [G] (83).

The text is parsed with :mod:`ast` and only whitelisted nodes are accepted (numbers, the
variables ``theta1..thetan`` and ``d1..dn``, arithmetic, calls of the listed functions, lists); the
tree is turned into closures, nothing is passed to ``eval``. The variables: ``theta_i`` are the
joint coordinates (the paper's ξ), ``d_i = theta_i − theta0_i`` their offsets from the rest point.
Expressions are also read from files (:func:`read_stiffness_file`, through the one bounded reader
:func:`stiffness_pin.files.read_bounded`): JSON ``{"k_ctrl": ...}`` or text.
"""

from __future__ import annotations

import ast
import json
import math
from collections.abc import Callable

import numpy as np

from ..errors import InvalidInputError
from ..files import read_bounded
from ..validation import as_vector
from .controller import StiffnessField
from .options import EXPRESSION_HELP, MAX_EXPRESSION_FILE_BYTES  # noqa: F401 (the language)

_FUNCS1: dict[str, Callable[[float], float]] = {
    "sin": np.sin, "cos": np.cos, "tan": np.tan, "exp": np.exp, "log": np.log, "sqrt": np.sqrt,
    "tanh": np.tanh, "sinh": np.sinh, "cosh": np.cosh, "abs": np.abs, "atan": np.arctan,
}
_BINOPS = {ast.Add: np.add, ast.Sub: np.subtract, ast.Mult: np.multiply, ast.Div: np.divide,
           ast.Pow: np.power, ast.MatMult: np.matmul}
_UNOPS = {ast.UAdd: np.positive, ast.USub: np.negative}
MAX_EXPRESSION_LENGTH = 5000


def parse_stiffness_expression(text: str, n: int, theta0) -> StiffnessField:
    """Compile ``text`` (see :data:`~stiffness_pin.control.options.EXPRESSION_HELP`) into
    ``K_ctrl(theta) -> (n, n)``, with ``d = theta − theta0``.

    Only whitelisted syntax is accepted (module docstring). Errors raise ``InvalidInputError``
    naming k_ctrl; so does a field that is not finite at the rest point ``theta0``.
    """
    if not isinstance(text, str) or not text.strip():
        raise InvalidInputError("k_ctrl: expected a non-empty expression")
    if len(text) > MAX_EXPRESSION_LENGTH:
        raise InvalidInputError(f"k_ctrl: expression longer than {MAX_EXPRESSION_LENGTH} "
                                f"characters")
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError as exc:
        raise InvalidInputError(f"k_ctrl: syntax error in {text!r}: {exc.msg}") from None
    x0 = as_vector("theta0", theta0, n)
    names = ({f"theta{i + 1}": ("theta", i) for i in range(n)}
             | {f"d{i + 1}": ("d", i) for i in range(n)})
    fn = _Compiler(names, n, text).compile(tree.body)

    def K(theta):
        theta = np.asarray(theta, dtype=float)
        with np.errstate(all="ignore"):
            val = np.asarray(fn(theta, theta - x0), dtype=float)
        if val.ndim == 0:
            return float(val) * np.eye(n)
        if val.shape == (n,):
            return np.diag(val)
        if val.shape == (n, n):
            return val
        raise InvalidInputError(f"k_ctrl {text!r} must give a scalar, {n} values or an ({n}, {n})"
                                f" matrix; got shape {val.shape}")

    # shape errors and a field undefined at the rest point surface now, not mid-run (values
    # that turn non-finite elsewhere are caught by the controller during the run)
    if not np.all(np.isfinite(K(x0))):
        raise InvalidInputError(f"k_ctrl {text!r} is not finite at the rest point d = 0 "
                                f"(theta0 = {x0.tolist()})")
    return K


class _Compiler:
    """Turns a whitelisted :mod:`ast` tree into closures ``f(theta, d)``."""

    def __init__(self, names: dict, n: int, text: str):
        self.names, self.n, self.text = names, n, text

    def error(self, what: str) -> InvalidInputError:
        n = self.n
        return InvalidInputError(
            f"k_ctrl: {what} is not allowed in {self.text!r} (allowed: numbers, pi, "
            f"theta1..theta{n}, d1..d{n}, + - * / ** @, {', '.join(_FUNCS1)}, diag, eye, "
            "[..] lists)")

    def compile(self, node: ast.AST):
        if isinstance(node, ast.Constant):
            if isinstance(node.value, bool) or not isinstance(node.value, (int, float)):
                raise self.error(f"constant {node.value!r}")
            c = float(node.value)
            return lambda th, d: c
        if isinstance(node, ast.Name):
            return self.name(node.id)
        if isinstance(node, ast.BinOp) and type(node.op) in _BINOPS:
            op, a, b = _BINOPS[type(node.op)], self.compile(node.left), self.compile(node.right)
            return lambda th, d: op(np.asarray(a(th, d)), np.asarray(b(th, d)))
        if isinstance(node, ast.UnaryOp) and type(node.op) in _UNOPS:
            op, a = _UNOPS[type(node.op)], self.compile(node.operand)
            return lambda th, d: op(np.asarray(a(th, d)))
        if isinstance(node, (ast.List, ast.Tuple)):
            items = [self.compile(e) for e in node.elts]
            return lambda th, d: np.array([it(th, d) for it in items], dtype=float)
        if isinstance(node, ast.Call):
            return self.call(node)
        raise self.error(f"syntax {type(node).__name__}")

    def name(self, name: str):
        if name == "pi":
            return lambda th, d: math.pi
        if name not in self.names:
            raise InvalidInputError(
                f"k_ctrl: unknown name {name!r} in {self.text!r} (variables: "
                f"theta1..theta{self.n}, d1..d{self.n}, pi)")
        kind, i = self.names[name]
        return (lambda th, d: th[i]) if kind == "theta" else (lambda th, d: d[i])

    def call(self, node: ast.Call):
        if not isinstance(node.func, ast.Name) or node.keywords:
            raise self.error("this call")
        name, n, text = node.func.id, self.n, self.text
        args = [self.compile(e) for e in node.args]
        if name in _FUNCS1:
            if len(args) != 1:
                raise InvalidInputError(f"k_ctrl: {name}() takes one argument in {text!r}")
            f, a = _FUNCS1[name], args[0]
            return lambda th, d: f(np.asarray(a(th, d), dtype=float))
        if name == "diag":
            if len(args) != n:
                raise InvalidInputError(f"k_ctrl: diag() needs {n} arguments (one per joint); "
                                        f"got {len(args)} in {text!r}")
            return lambda th, d: np.diag([float(a(th, d)) for a in args])
        if name == "eye":
            if args:
                raise InvalidInputError(f"k_ctrl: eye() takes no argument in {text!r}")
            return lambda th, d: np.eye(n)
        raise self.error(f"function {name!r}")


def default_stiffness_expression(n: int, *, gain: float = 20.0) -> str:
    """The documented exact default: ``gain·diag(1 + d1**2, ..., 1 + dn**2)`` (N·m/rad)."""
    return f"{gain:g}*diag(" + ", ".join(f"1 + d{i + 1}**2" for i in range(n)) + ")"


# -- expressions from files -------------------------------------------------------------------

def expression_from_json(raw: str, source: str = "the document") -> str:
    """The expression text of a JSON document ``{"k_ctrl": EXPR}``: EXPR is an expression
    string or a number, a list of them (a diagonal) or a list of lists (a matrix).
    ``source`` names the document in errors (``InvalidInputError`` naming k_ctrl)."""
    try:
        doc = json.loads(raw)
    except json.JSONDecodeError as exc:
        raise InvalidInputError(f"k_ctrl: {source} is not valid JSON: {exc.msg} "
                                f"(line {exc.lineno})") from None
    if not isinstance(doc, dict) or "k_ctrl" not in doc:
        raise InvalidInputError(f"k_ctrl: {source} must hold an object with a 'k_ctrl' key")
    k = doc["k_ctrl"]

    def item(x) -> str:
        if isinstance(x, bool) or not isinstance(x, (str, int, float)):
            raise InvalidInputError(f"k_ctrl: {source}: entries must be expressions or numbers, "
                                    f"got {x!r}")
        return f"({x})"

    if isinstance(k, (str, int, float)) and not isinstance(k, bool):
        return str(k)
    if isinstance(k, list) and k and all(isinstance(r, list) for r in k):
        return "[" + ", ".join("[" + ", ".join(item(x) for x in r) + "]" for r in k) + "]"
    if isinstance(k, list) and k:
        return "[" + ", ".join(item(x) for x in k) + "]"
    raise InvalidInputError(f"k_ctrl: {source}: 'k_ctrl' must be an expression, a list or a "
                            f"matrix")


def read_stiffness_file(path) -> str:
    """The expression text of a file: ``.json`` through :func:`expression_from_json`, any other
    file as text where ``#`` starts a comment (lines are joined).

    The file is read by :func:`stiffness_pin.files.read_bounded`: a regular UTF-8 file of at most
    :data:`~stiffness_pin.control.options.MAX_EXPRESSION_FILE_BYTES` (a FIFO or a device is
    refused at once, without opening it). Errors: ``InvalidInputError`` naming k_ctrl.
    """
    name = str(path)
    raw = read_bounded(path, max_bytes=MAX_EXPRESSION_FILE_BYTES, error=InvalidInputError,
                       label=f"k_ctrl: cannot read {name!r}", expected="an expression file")
    if name.lower().endswith(".json"):
        return expression_from_json(raw, name)
    return " ".join(line.split("#")[0] for line in raw.splitlines()).strip()
