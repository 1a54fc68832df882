"""Names that load on first use (PEP 562): the one loader of the package's ``__init__`` modules.

A family's ``__init__`` lists where each public name lives; importing the family then costs no
numerical import (``stiffness-pin --help`` registers the parsers without Pinocchio or scipy), and
the first access of a name imports its module once.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Iterable, Mapping


def lazy_names(package: str, namespace: dict, names: Mapping[str, Iterable[str]],
               modules: Iterable[str] = ()) -> tuple[Callable, Callable]:
    """``(__getattr__, __dir__)`` for the package ``package`` whose globals are ``namespace``.

    Parameters
    ----------
    package:
        The package's ``__name__``.
    namespace:
        The package's ``globals()``: a loaded name is stored there, so it loads once.
    names:
        ``{module: (name, ...)}``, the public names of each submodule.
    modules:
        Submodules reachable as attributes themselves (``stiffness_pin.control.options``).

    Returns
    -------
    tuple
        The module-level ``__getattr__`` and ``__dir__`` functions.
    """
    where = {name: module for module, members in names.items() for name in members}
    submodules = set(modules)

    def __getattr__(name: str):
        if name in submodules:
            value = importlib.import_module(f".{name}", package)
        elif name in where:
            value = getattr(importlib.import_module(f".{where[name]}", package), name)
        else:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        namespace[name] = value
        return value

    def __dir__():
        return sorted(set(namespace) | submodules | set(where))

    return __getattr__, __dir__
