"""A progress line on stderr for the long commands (``map``, ``loop``, ``control``).

The line is shown only when stderr is a terminal (a log file or a pipe gets no carriage-return
noise), unless ``STIFFNESS_PIN_PROGRESS=1`` forces it; ``--quiet`` always hides it.
"""

from __future__ import annotations

import os
import sys


def stderr_is_terminal() -> bool:
    """Whether progress should be drawn: stderr is a terminal, or ``STIFFNESS_PIN_PROGRESS=1``."""
    if os.environ.get("STIFFNESS_PIN_PROGRESS", "") == "1":
        return True
    try:
        return bool(sys.stderr) and sys.stderr.isatty()
    except (AttributeError, ValueError, OSError):
        return False


class Progress:
    """A progress line on stderr for long runs; silent with ``quiet``, when stderr is not a
    terminal (:func:`stderr_is_terminal`) or when ``total < min_total``.

    ``update(done)`` is the ``progress`` callback of the API functions; the line is rewritten
    only when the percentage changes. ``close()`` ends it with a newline.
    """

    def __init__(self, total: int, label: str, quiet: bool = False, min_total: int = 1):
        self.total, self.label = total, label
        self.enabled = not quiet and total >= min_total and stderr_is_terminal()
        self._last = -1

    def update(self, done: int) -> None:
        if not self.enabled:
            return
        pct = int(100 * done / max(self.total, 1))
        if pct != self._last:
            self._last = pct
            sys.stderr.write(f"\r{self.label}: {done}/{self.total} ({pct}%)")
            sys.stderr.flush()

    def close(self) -> None:
        if self.enabled and self._last >= 0:  # a line was written: end it
            sys.stderr.write("\n")
            sys.stderr.flush()
