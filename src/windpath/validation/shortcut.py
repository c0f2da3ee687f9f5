"""Any-angle shortcut of a grid path: replace runs of legs by one straight leg where it is no slower.

A grid path is 8-connected, so at most bearings it is longer than the line it follows (up to
about 8 %).  Walking from the first cell, the straight leg to each later cell is timed in the
wind (:func:`windpath.evaluation.time_along_polyline`, pieces cut at cell boundaries) and kept
while it is feasible and no slower than the grid legs it replaces; the walk then restarts from the
farthest cell so reached.  The result's time is never above the grid path's.
"""

from __future__ import annotations

import numpy as np

from ..evaluation import time_along_polyline
from ..vehicle import Vehicle
from ..wind import WindField

__all__ = ["shortcut_path"]


def shortcut_path(wind: WindField, vehicle: Vehicle, cells) -> np.ndarray:
    """(m, 2) polyline points (x, y metres) through a subset of the centres of ``cells`` ((n, 2) [row, col])."""
    centres = wind.cell_centre_m(np.asarray(cells, dtype=np.int64).reshape(-1, 2))
    n = len(centres)
    if n <= 2:
        return centres
    leg = np.array([time_along_polyline(wind, vehicle, centres[i : i + 2]).time_s for i in range(n - 1)])
    cumulative = np.concatenate([[0.0], np.cumsum(leg)])
    points = [centres[0]]
    i = 0
    while i < n - 1:
        best = i + 1
        for j in range(i + 2, n):
            straight = time_along_polyline(wind, vehicle, centres[[i, j]]).time_s
            # a small relative slack absorbs rounding when the straight leg equals the grid legs
            if np.isfinite(straight) and straight <= (cumulative[j] - cumulative[i]) * (1 + 1e-12):
                best = j
            else:
                break
        points.append(centres[best])
        i = best
    return np.array(points)
