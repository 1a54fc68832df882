"""What the commands print and write: JSON, aligned numbers, atomic files.

JSON (``--format json``) is one object with plain floats and nested lists, ``null`` for a
non-finite number (:func:`to_jsonable`); tables print numbers with :func:`format_matrix` and
:func:`format_vector`; files go through :func:`atomic_write`, so a failed run leaves no partial
file, after :func:`check_output_path` has refused an impossible path before any long work.

Output paths: a regular file (new or existing) is written atomically (a temporary file in the
same folder, renamed into place) and keeps the mode of the file it replaces; a symlink is written
through to its target (the link stays); an existing FIFO or character device (``/dev/null``,
``/dev/stdout``) is written directly, never replaced; an empty name, a folder, a name ending in
``/``, a block device or a socket is a usage error.
"""

from __future__ import annotations

import json
import os
import re
import stat
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np

from ..validation import quoted
from .errors import UsageError
from .signals import commit

#: the order of twists and wrenches in every JSON object: ``[v; ω]`` and ``[f; m]``
JSON_ORDER = "linear-angular"


# -- the one wording of each kind of bad value on the command line ------------------------------

def not_finite(option: str, text) -> UsageError:
    """``OPTION: values must be finite (no NaN or inf), got '…'``."""
    return UsageError(f"{option}: values must be finite (no NaN or inf), got {quoted(text)}")


def too_large(option: str, text, bound: float, units: str) -> UsageError:
    """``OPTION: |values| must be at most BOUND (UNITS), got '…'``."""
    return UsageError(f"{option}: |values| must be at most {bound:g} ({units}), got "
                      f"{quoted(text)}")


#: the longest user value quoted in a message (argparse's own messages included)
QUOTED_LENGTH = 60

_QUOTED_VALUE = re.compile(r"'(?:[^'\\]|\\.)*'|\"(?:[^\"\\]|\\.)*\"")
_LONG_WORD = re.compile(rf"\S{{{QUOTED_LENGTH + 1},}}")


def cut_values(message: str, limit: int = QUOTED_LENGTH) -> str:
    """``message`` with every quoted value (``'…'`` or ``"…"``) and every unquoted word longer
    than ``limit`` characters cut to ``limit`` with an ellipsis: argparse's "invalid choice" and
    "unrecognized arguments" echo the user's whole value."""
    def cut_quoted(m: re.Match) -> str:
        t = m.group(0)
        return t if len(t) <= limit else t[:limit - 2] + "…" + t[0]

    def cut_word(m: re.Match) -> str:
        return m.group(0)[:limit - 1] + "…"

    parts = []
    last = 0
    for m in _QUOTED_VALUE.finditer(message):
        parts.append(_LONG_WORD.sub(cut_word, message[last:m.start()]))
        parts.append(cut_quoted(m))
        last = m.end()
    parts.append(_LONG_WORD.sub(cut_word, message[last:]))
    return "".join(parts)


# -- notes: printed after a successful command, folded into the error line otherwise ------------

_NOTES: list[str] = []


def note(message: str) -> None:
    """A note or warning for stderr (``"warning: q is outside the joint limits of …"``): printed
    once the command has succeeded, or folded into the error line when it fails, so that an
    error stays one line. Give notes only for what the user did not ask for."""
    _NOTES.append(" ".join(message.split()))


def take_notes() -> list[str]:
    """The pending notes, cleared."""
    notes = list(_NOTES)
    _NOTES.clear()
    return notes


def print_notes() -> None:
    """Print the pending notes on stderr, one line each (``stiffness-pin: note: …``)."""
    for text in take_notes():
        print(f"stiffness-pin: {text}", file=sys.stderr)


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

    ``write(tmp_path)`` fills the temporary file; on any failure (an exception, SIGINT, SIGTERM)
    it is removed and ``path`` is left untouched, so a failed run leaves no partial file. The new
    file keeps the mode of the one it replaces (else ``0666 & ~umask``); a symlink is written
    through to its target; an existing FIFO or character device is written directly.
    """
    target = check_output_path(path)
    info = _stat(target)
    if info is not None and not stat.S_ISREG(info.st_mode):  # a FIFO or a character device
        return _write_directly(target, info, write)
    real = Path(os.path.realpath(target))  # through symlinks: the link itself stays
    mode = stat.S_IMODE(info.st_mode) if info is not None else 0o666 & ~_umask()
    import secrets  # here, not at the top: 7 ms (hashlib, random) of every start-up

    # the name is chosen first and the file created inside the try: a signal that lands at any
    # point after the file exists is inside it, so the temporary is always removed
    tmp_path = real.parent / f".{real.name[:100]}.{secrets.token_hex(6)}.tmp"
    try:
        os.close(os.open(tmp_path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600))
        write(tmp_path)
        os.chmod(tmp_path, mode)  # mkstemp creates 0600
        commit()  # from here a signal is ignored: the file is replaced and the exit is 0
        os.replace(tmp_path, real)
    except OSError as exc:
        tmp_path.unlink(missing_ok=True)
        raise UsageError(f"cannot write {_shown(target)}: {exc.strerror or exc}") from None
    except BaseException:
        tmp_path.unlink(missing_ok=True)
        raise
    return target


def _write_directly(target: Path, info: os.stat_result, write: Callable[[Path], None]) -> Path:
    """Write an existing FIFO or character device in place (``/dev/null``, ``/dev/stdout``).

    The writer fills a regular file in a private temporary folder (a writer may seek or read
    back, as a zip archive's does: a device or a pipe cannot), whose bytes are then copied to
    the target in order; the folder is removed on every exit path."""
    import shutil
    import tempfile

    keep = None
    if stat.S_ISFIFO(info.st_mode):  # a FIFO without a reader would block forever
        try:
            keep = os.open(target, os.O_WRONLY | os.O_NONBLOCK)
        except OSError as exc:
            raise UsageError(f"cannot write {_shown(target)}: a FIFO with no reader "
                             f"({exc.strerror})") from None
    try:
        with tempfile.TemporaryDirectory(prefix="stiffness-pin-") as folder:
            staged = Path(folder) / "output"
            write(staged)
            with open(staged, "rb") as source, open(target, "wb") as sink:
                shutil.copyfileobj(source, sink, 1 << 20)
    except BrokenPipeError:  # a reader that stopped early (-o /dev/stdout | head): as stdout
        raise
    except OSError as exc:
        raise UsageError(f"cannot write {_shown(target)}: {exc.strerror or exc}") from None
    finally:
        if keep is not None:
            os.close(keep)
    return target


def _stat(path: Path) -> os.stat_result | None:
    """``os.stat`` (through symlinks), ``None`` when nothing is there (or a dangling link)."""
    try:
        return os.stat(path)
    except FileNotFoundError:
        return None
    except OSError as exc:
        raise UsageError(f"cannot write {_shown(path)}: {exc.strerror}") from None


def _shown(path, limit: int = 120) -> str:
    text = str(path)
    return text if len(text) <= limit else text[:limit - 1] + "…"


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def check_output_path(path: str | os.PathLike, option: str = "") -> Path:
    """Fail early (usage error) when ``path`` cannot be an output file: an empty name, a folder
    (or a name ending in ``/``), a block device or a socket, a read-only file, or a folder that
    does not exist or cannot be written. Call it before a long computation."""
    text = os.fspath(path)
    where = f"{option}: " if option else ""
    if not str(text).strip():
        raise UsageError(f"{where}empty file name")
    target = Path(text)
    if str(text).endswith(("/", os.sep)):
        raise UsageError(f"{where}cannot write {_shown(target)}: a folder name, expected a "
                         "file name")
    info = _stat(target)
    if info is not None and stat.S_ISDIR(info.st_mode):
        raise UsageError(f"{where}cannot write {_shown(target)}: it is a directory, expected a "
                         "file name")
    if info is not None and not (stat.S_ISREG(info.st_mode) or stat.S_ISFIFO(info.st_mode)
                                 or stat.S_ISCHR(info.st_mode)):
        raise UsageError(f"{where}cannot write {_shown(target)}: not a regular file, FIFO or "
                         "character device")
    if info is not None and not stat.S_ISREG(info.st_mode):
        return target  # written in place
    real = Path(os.path.realpath(target))
    folder = real.parent
    if not folder.is_dir():
        raise UsageError(f"{where}cannot write {_shown(target)}: folder {_shown(folder)} does "
                         "not exist")
    if not os.access(folder, os.W_OK | os.X_OK) or (info is not None
                                                    and not os.access(real, os.W_OK)):
        raise UsageError(f"{where}cannot write {_shown(target)}: permission denied")
    return target


def private_matplotlib_config() -> None:
    """Point ``MPLCONFIGDIR`` at a private temporary folder (removed at exit) when matplotlib's
    own configuration or cache folder cannot be created or written (an unwritable ``HOME``):
    matplotlib would otherwise print two lines about a temporary cache on every plot. Call it
    before matplotlib is imported; a ``MPLCONFIGDIR`` already set is left alone."""
    if os.environ.get("MPLCONFIGDIR") or "matplotlib" in sys.modules:
        return
    try:
        home = Path.home()
    except (RuntimeError, KeyError, OSError):
        home = None
    folders = []
    for variable, default in (("XDG_CONFIG_HOME", ".config"), ("XDG_CACHE_HOME", ".cache")):
        base = os.environ.get(variable) or (None if home is None else str(home / default))
        folders.append(None if base is None else Path(base) / "matplotlib")
    if all(f is not None and _writable_folder(f) for f in folders):
        return
    import atexit
    import shutil
    import tempfile

    folder = tempfile.mkdtemp(prefix="stiffness-pin-mpl-")
    atexit.register(shutil.rmtree, folder, True)
    os.environ["MPLCONFIGDIR"] = folder


def _writable_folder(folder: Path) -> bool:
    """Whether ``folder`` exists as a writable folder or can be created (as matplotlib does)."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError:
        return False
    return folder.is_dir() and os.access(folder, os.W_OK | os.X_OK)


def check_plot_path(path: str | os.PathLike, option: str = "--plot") -> Path:
    """A ``.png`` file name that :func:`check_output_path` accepts, with matplotlib installed
    (the ``plot`` extra): checked before any work, so a failed plot costs no computation."""
    if Path(path).suffix.lower() != ".png":
        raise UsageError(f"{option}: expected a .png file name, got {quoted(path)}")
    target = check_output_path(path, option)
    private_matplotlib_config()
    from ..plots import require_matplotlib

    require_matplotlib()
    return target


def format_matrix(M: np.ndarray, indent: str = "  ", width: int = 12,
                  zero_below: float = 0.0) -> str:
    """Rows of ``M`` with aligned ``%.5g`` numbers; entries with ``|x| < zero_below`` print as 0
    (rounding noise of a matrix whose scale is much larger; JSON keeps every digit)."""
    M = np.atleast_2d(np.asarray(M, dtype=float))
    M = np.where(np.abs(M) < zero_below, 0.0, M)
    return "\n".join(indent + " ".join(f"{x:>{width}.5g}" for x in row) for row in M)


def format_vector(v, fmt: str = ".5g") -> str:
    """``[a, b, …]`` with each number in ``fmt`` (``None``, a JSON null, prints as nan)."""
    return "[" + ", ".join(f"{float('nan') if x is None else float(x):{fmt}}"
                           for x in np.ravel(np.asarray(v, dtype=object))) + "]"
