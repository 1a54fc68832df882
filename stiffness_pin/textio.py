"""Numbers as text: the one CSV number format and the one metre → millimetre scaling.

Every CSV the package writes (maps, closed-path time series, identification samples) formats its
numbers with :data:`CSV_FORMAT`, and every table or JSON key in mm or mrad scales with
:func:`milli`, so that one number has one text wherever it appears.
"""

from __future__ import annotations

import numpy as np

#: 17 significant digits: the exact binary value (a file read back gives the same float64),
#: integers written without a decimal point, ``nan``/``inf`` as Python spells them
CSV_FORMAT = "%.17g"


def format_csv_number(value: float) -> str:
    """One number in :data:`CSV_FORMAT`."""
    return CSV_FORMAT % float(value)


def format_csv_rows(table: np.ndarray) -> str:
    """Rows of a 2-D ``table`` as CSV text in :data:`CSV_FORMAT`, each ending in a newline.

    One ``%`` over the whole table: the same text as ``np.savetxt``, a quarter faster.
    """
    table = np.asarray(table, dtype=float)
    n, k = table.shape
    if n == 0:
        return ""
    return ((",".join([CSV_FORMAT] * k) + "\n") * n) % tuple(table.ravel().tolist())


def milli(value):
    """``1e3 · value``: metres to millimetres, radians to milliradians (arrays or scalars)."""
    if np.ndim(value) == 0:
        return 1e3 * float(value)
    return 1e3 * np.asarray(value, dtype=float)
