"""Boundary checks shared by the public functions: shapes, finiteness and option names."""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any

import numpy as np

from .errors import InvalidInputError
from .options import FRAMES, SINGULAR


def check_option(name: str, value: Any, allowed: Iterable[str]) -> str:
    """Return ``value`` if it is one of ``allowed``; raise naming the parameter otherwise."""
    allowed = tuple(allowed)
    if not isinstance(value, str) or value not in allowed:
        raise InvalidInputError(
            f"{name} must be one of {', '.join(repr(a) for a in allowed)}; got {value!r}"
        )
    return value


def as_float_array(name: str, value: Any) -> np.ndarray:
    """Convert to a float array, refusing non-numeric content with a message naming ``name``."""
    if type(value) is np.ndarray and value.dtype == np.float64:  # fast path of the hot loops
        return value
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"{name} must be numeric; got {value!r}") from exc
    return arr


def check_finite(name: str, arr: np.ndarray) -> np.ndarray:
    # a finite sum implies finite entries (NaN and ±inf propagate): the cheap test first; an
    # overflowing sum of finite entries falls through to the exact test
    if not math.isfinite(arr.sum()) and not np.isfinite(arr).all():
        raise InvalidInputError(f"{name} must contain only finite numbers (found NaN or inf)")
    return arr


def real_scalar(name: str, value: Any) -> float:
    """``value`` as a finite float; :class:`InvalidInputError` naming ``name`` otherwise."""
    arr = as_float_array(name, value)
    if arr.ndim != 0:
        raise InvalidInputError(f"{name} must be a scalar; got shape {arr.shape}")
    return float(check_finite(name, arr))


def as_vector(name: str, value: Any, size: int) -> np.ndarray:
    """A finite float vector of length ``size`` (a copy)."""
    arr = as_float_array(name, value)
    if arr.ndim != 1 or arr.shape[0] != size:
        raise InvalidInputError(
            f"{name} must be a vector of length {size}; got shape {arr.shape}"
        )
    return check_finite(name, arr.copy())


def as_square_matrix(name: str, value: Any, size: int) -> np.ndarray:
    """A finite float ``(size, size)`` matrix (a copy)."""
    arr = as_float_array(name, value)
    if arr.shape != (size, size):
        raise InvalidInputError(
            f"{name} must be a ({size}, {size}) matrix; got shape {arr.shape}"
        )
    return check_finite(name, arr.copy())


def as_stiffness_matrix(name: str, value: Any, size: int) -> np.ndarray:
    """Accept a scalar, a length-``size`` vector (diagonal) or a ``(size, size)`` matrix."""
    arr = as_float_array(name, value)
    if arr.ndim == 0:
        out = float(arr) * np.eye(size)
    elif arr.ndim == 1 and arr.shape[0] == size:
        out = np.zeros((size, size))
        out.flat[:: size + 1] = arr
    elif arr.shape == (size, size):
        out = arr.copy()
    else:
        raise InvalidInputError(
            f"{name} must be a scalar, a vector of length {size} or a ({size}, {size}) matrix; "
            f"got shape {arr.shape}"
        )
    return check_finite(name, out)


def check_max_condition(value: Any) -> float:
    """``max_condition``: the largest accepted condition number, a real number ``≥ 1`` (``inf``
    accepts every non-singular matrix). Refuses booleans, strings, NaN and values below 1."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer,
                                                                      np.floating)):
        raise InvalidInputError(f"max_condition must be a number >= 1; got {value!r}")
    value = float(value)
    if not value >= 1.0:
        raise InvalidInputError(f"max_condition must be a number >= 1; got {value!r}")
    return value


def check_bool(name: str, value: Any) -> bool:
    """``value`` if it is ``True`` or ``False`` (numpy booleans too); refuses "no", 0, 1."""
    if not isinstance(value, (bool, np.bool_)):
        raise InvalidInputError(f"{name} must be True or False; got {value!r}")
    return bool(value)


def check_singular(value: Any) -> str:
    """``singular``: one of :data:`~stiffness_pin.options.SINGULAR` (docs: conventions)."""
    if value not in SINGULAR or not isinstance(value, str):
        check_option("singular", value, SINGULAR)
    return value


def check_frame(name: str, value: Any) -> str:
    """A frame option (``frame``, ``wrench_frame``): one of ``options.FRAMES``."""
    if value not in FRAMES or not isinstance(value, str):
        check_option(name, value, FRAMES)
    return value


def quoted(value: Any, limit: int = 60) -> str:
    """``repr(str(value))`` cut to ``limit`` characters with an ellipsis: how messages quote a
    user's value (a name, a path, a text), so that a huge one cannot flood the message."""
    out = repr(str(value))
    return out if len(out) <= limit else out[:limit - 2] + "…" + out[0]
