"""Reading the files a user names: regular files only, at most a bounded size, UTF-8 text.

One home for the URDF loader and the CLI's input files. A FIFO, a device, a socket or a folder is
refused from ``stat`` before it is opened (opening a FIFO would block; ``/dev/zero`` never ends),
and the read itself stops one byte past the bound.
"""

from __future__ import annotations

import os
import stat


def file_kind(mode: int) -> str:
    """What a non-regular file is, for messages."""
    for test, kind in ((stat.S_ISDIR, "directory"), (stat.S_ISFIFO, "FIFO (named pipe)"),
                       (stat.S_ISCHR, "character device"), (stat.S_ISBLK, "block device"),
                       (stat.S_ISSOCK, "socket")):
        if test(mode):
            return kind
    return "special file"


def read_bounded(path: str | os.PathLike, *, max_bytes: int, error: type[Exception], label: str,
                 expected: str = "a file", limit_hint: str = "",
                 binary: bool = False) -> str | bytes:
    """The content of the regular file ``path`` (symlinks followed), at most ``max_bytes`` long.

    Every failure raises ``error`` with a one-line message starting with ``label`` (the path as
    the caller quotes it): no such file, unreadable, not a regular file, too large (with
    ``limit_hint``, how to raise the bound), or not UTF-8 (unless ``binary``).
    """
    try:
        info = os.stat(path)
    except FileNotFoundError:
        raise error(f"{label}: no such file") from None
    except OSError as exc:
        raise error(f"{label}: cannot be read ({exc.strerror})") from None
    if not stat.S_ISREG(info.st_mode):
        raise error(f"{label}: is a {file_kind(info.st_mode)}, not a regular file; "
                    f"expected {expected}")
    too_large = f"{label}: larger than the {max_bytes} bytes allowed{limit_hint}"
    if info.st_size > max_bytes:
        raise error(too_large)
    try:
        # O_NONBLOCK: if the path was swapped for a FIFO since the stat, open does not block
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
        with os.fdopen(fd, "rb") as fh:
            if not stat.S_ISREG(os.fstat(fh.fileno()).st_mode):
                raise error(f"{label}: not a regular file; expected {expected}")
            data = fh.read(max_bytes + 1)
    except OSError as exc:
        raise error(f"{label}: cannot be read ({exc.strerror})") from None
    if len(data) > max_bytes:
        raise error(too_large)
    if binary:
        return data
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        raise error(f"{label}: not UTF-8 text; expected {expected}") from None
