"""Any-angle smoothing of a grid path (string pulling).

An 8-connected grid path zig-zags: in still air it is up to 8 % longer than the straight line
between its ends.  Smoothing replaces runs of legs by one straight leg wherever that leg

    * stays on the grid and crosses no obstacle cell, and
    * is no slower, in the mean wind, than the run of legs it replaces
      (both timed by :func:`~windpath.evaluation.timing.time_along_polyline`).

From an anchor vertex the leg is stretched forward one vertex at a time while both hold; at the
first vertex where one fails, the previous vertex becomes the next anchor.  Every replacement is
no slower than what it replaces, so the smoothed path is never slower than the grid path (a
greedy rule, not the optimal any-angle path).  The vertices kept are cell centres of the path.
"""

from __future__ import annotations

import numpy as np

from windpath.errors import InvalidParameterError
from windpath.evaluation.timing import time_along_polyline
from windpath.vehicle.model import Vehicle
from windpath.wind.field import WindField

__all__ = ["smooth_path"]

# a shortcut may be slower than the legs it replaces by this relative amount of float rounding
_REL_TOL = 1e-12


def _leg_ok(wind: WindField, vehicle: Vehicle, blocked: np.ndarray, p0, p1) -> float:
    """Time of the straight leg p0 → p1, or ``inf`` when it leaves the grid or crosses an obstacle."""
    timing = time_along_polyline(wind, vehicle, np.array([p0, p1]))
    if not timing.feasible:  # off the grid, or the wind triangle has no solution
        return float("inf")
    if blocked[timing.cells[:, 0], timing.cells[:, 1]].any():
        return float("inf")
    return timing.time_s


def smooth_path(wind: WindField, vehicle: Vehicle, cells, blocked: np.ndarray | None = None) -> np.ndarray:
    """Shortcut the grid path ``cells`` ((n, 2) [row, col]) where it is no slower (module doc).

    Returns:
        (m, 2) x, y of the smoothed path's vertices in metres, m ≤ n, starting at the first cell's
        centre and ending at the last one's.
    """
    cells = np.asarray(cells)
    if cells.ndim != 2 or cells.shape[1] != 2 or len(cells) == 0:
        raise InvalidParameterError(f"cells must be an (n, 2) array of [row, col], got shape {cells.shape}")
    rows, cols = wind.shape
    blocked = np.zeros((rows, cols), bool) if blocked is None else np.asarray(blocked, bool)
    if blocked.shape != (rows, cols):
        raise InvalidParameterError(f"blocked must have shape {(rows, cols)}, got {blocked.shape}")
    points = wind.cell_centre_m(cells)
    if len(points) <= 2:
        return points.copy()
    leg_times = np.array([_leg_ok(wind, vehicle, blocked, a, b) for a, b in zip(points[:-1], points[1:])])
    cumulative = np.concatenate([[0.0], np.cumsum(leg_times)])
    kept = [0]
    anchor, j = 0, 1
    while j < len(points) - 1:
        candidate = j + 1
        shortcut = _leg_ok(wind, vehicle, blocked, points[anchor], points[candidate])
        along = cumulative[candidate] - cumulative[anchor]
        if np.isfinite(shortcut) and shortcut <= along * (1 + _REL_TOL):
            j = candidate
        else:
            kept.append(j)
            anchor, j = j, j + 1
    kept.append(len(points) - 1)
    return points[kept]
