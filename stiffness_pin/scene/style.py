"""The one palette of the 3-D scenes: the GLB file (:mod:`.glb`) and the browser view use the
same colours (RGBA, 0–255), so a screenshot's pixels can be counted by colour.

The ellipsoid's saturated orange (translucent) appears nowhere else; the robot is a neutral
grey; the eigenscrews are blue (positive pitch, right-handed) and green (negative pitch); the
wrench is red; the deformed arm a translucent blue ghost. Numbers colour the map's points through
:func:`colormap` (viridis, as the package's figures, :data:`stiffness_pin.plots.style.COLORMAP`).
"""

from __future__ import annotations

import numpy as np

ROBOT = (170, 170, 170, 255)
#: translucent, so the tool and the deformed arm stay visible through it
ELLIPSOID = (255, 110, 0, 165)
SCREW_POSITIVE = (30, 90, 255, 255)
SCREW_NEGATIVE = (0, 170, 60, 255)
WRENCH = (220, 20, 20, 255)
MOMENT = (150, 0, 90, 255)
DEFORMED = (90, 150, 255, 110)
#: the tip frame's x, y, z axes
TIP_AXES = ((230, 50, 50, 255), (50, 190, 50, 255), (50, 90, 230, 255))
#: points of a map without a value (a singular or masked sample)
NO_VALUE = (120, 120, 120, 255)

#: the sizes drawn, as fractions of the robot's reach (the GLB file and the view alike): the tip
#: frame's axes, an eigenscrew's segment (centred on its point), a wrench arrow (a direction:
#: the numbers are in the panel and the file's extras), the radius of thin parts
TIP_AXIS_LENGTH = 0.1
SCREW_LENGTH = 0.5
ARROW_LENGTH = 0.2
THIN = 0.005

#: viridis at nine evenly spaced stops (0, 1/8, …, 1), interpolated linearly by :func:`colormap`
VIRIDIS = ((68, 1, 84), (71, 45, 123), (59, 82, 139), (44, 114, 142), (33, 145, 140),
           (40, 174, 128), (94, 201, 98), (173, 220, 48), (253, 231, 37))


def colormap(values, lo: float | None = None, hi: float | None = None) -> np.ndarray:
    """RGBA colours (N, 4) uint8 of ``values`` on viridis between ``lo`` and ``hi`` (default: the
    finite values' range), :data:`NO_VALUE` where a value is NaN."""
    v = np.asarray(values, dtype=float).ravel()
    ok = np.isfinite(v)
    out = np.tile(np.array(NO_VALUE, dtype=np.uint8), (v.size, 1))
    if not ok.any():
        return out
    lo = float(v[ok].min()) if lo is None else float(lo)
    hi = float(v[ok].max()) if hi is None else float(hi)
    t = np.zeros(v.size) if hi <= lo else np.clip((v - lo) / (hi - lo), 0.0, 1.0)
    stops = np.linspace(0.0, 1.0, len(VIRIDIS))
    table = np.array(VIRIDIS, dtype=float)
    for c in range(3):
        out[ok, c] = np.round(np.interp(t[ok], stops, table[:, c])).astype(np.uint8)
    return out
