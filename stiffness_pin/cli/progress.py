"""A progress line on stderr for the long commands (``map``, ``loop``, ``control``)."""

from __future__ import annotations

import sys


class Progress:
    """A progress line on stderr for long runs; silent with ``quiet`` or when not needed.

    ``update(done)`` is the ``progress`` callback of the API functions; the line is rewritten
    only when the percentage changes. ``close()`` ends it with a newline.
    """

    def __init__(self, total: int, label: str, quiet: bool = False, min_total: int = 1):
        self.total, self.label = total, label
        self.enabled = not quiet and total >= min_total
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
