"""What the commands print and write: JSON, aligned numbers, atomic files.

JSON (``--format json``) is one object with plain floats and nested lists, ``null`` for a
non-finite number (:func:`to_jsonable`); tables print numbers with :func:`format_matrix` and
:func:`format_vector`; files go through :func:`atomic_write`, so a failed run leaves no partial
file, after :func:`check_output_path` has refused an impossible path before any long work.
"""

from __future__ import annotations

import json
import os
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path

import numpy as np

from ..errors import UsageError

#: the order of twists and wrenches in every JSON object: ``[v; ω]`` and ``[f; m]``
JSON_ORDER = "linear-angular"


def to_jsonable(obj):
    """Numbers as plain floats, arrays as nested lists, for ``--format json``."""
    if isinstance(obj, dict):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return to_jsonable(obj.tolist())
    if isinstance(obj, (np.floating, float)):
        f = float(obj)
        return f if np.isfinite(f) else None
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    return obj


def json_text(obj) -> str:
    """``obj`` as the indented JSON text of ``--format json``, with the final newline."""
    return json.dumps(to_jsonable(obj), indent=2, allow_nan=False) + "\n"


def print_json(obj) -> None:
    sys.stdout.write(json_text(obj))


def atomic_write(path: str | os.PathLike, write: Callable[[Path], None]) -> Path:
    """Write ``path`` through a temporary file in the same folder, then rename it into place.

    ``write(tmp_path)`` fills the temporary file; on any failure it is removed and ``path`` is
    left untouched, so a failed run leaves no partial file.
    """
    target = check_output_path(path)
    folder = target.parent
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=folder)
    except OSError as exc:
        raise UsageError(f"cannot write {target}: {exc.strerror}") from None
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        write(tmp_path)
        os.chmod(tmp_path, 0o666 & ~_umask())  # mkstemp creates 0600: give the usual mode
        os.replace(tmp_path, target)
    except OSError as exc:
        tmp_path.unlink(missing_ok=True)
        raise UsageError(f"cannot write {target}: {exc.strerror or exc}") from None
    except BaseException:
        tmp_path.unlink(missing_ok=True)
        raise
    return target


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def check_output_path(path: str | os.PathLike, option: str = "") -> Path:
    """Fail early (usage error) when ``path`` cannot be an output file: a folder, or in a
    folder that does not exist. Call it before a long computation."""
    target = Path(path)
    where = f"{option}: " if option else ""
    if target.is_dir():
        raise UsageError(f"{where}cannot write {target}: it is a directory, expected a file name")
    folder = target.parent if str(target.parent) else Path(".")
    if not folder.is_dir():
        raise UsageError(f"{where}cannot write {target}: folder {folder} does not exist")
    return target


def format_matrix(M: np.ndarray, indent: str = "  ", width: int = 12,
                  zero_below: float = 0.0) -> str:
    """Rows of ``M`` with aligned ``%.5g`` numbers; entries with ``|x| < zero_below`` print as 0
    (rounding noise of a matrix whose scale is much larger; JSON keeps every digit)."""
    M = np.atleast_2d(np.asarray(M, dtype=float))
    M = np.where(np.abs(M) < zero_below, 0.0, M)
    return "\n".join(indent + " ".join(f"{x:>{width}.5g}" for x in row) for row in M)


def format_vector(v, fmt: str = ".5g") -> str:
    """``[a, b, …]`` with each number in ``fmt``."""
    return "[" + ", ".join(f"{float(x):{fmt}}" for x in np.ravel(v)) + "]"
