"""Any-angle smoothing of a grid path (string pulling).

An 8-connected grid path zig-zags: in still air it is up to 8 % longer than the straight line
between its ends.  Smoothing replaces runs of legs by one straight leg wherever that leg

    * stays on the grid and crosses no obstacle cell, and
    * is no slower, in the mean wind, than the run of legs it replaces
      (both timed cell by cell, as :func:`~windpath.evaluation.timing.time_along_polyline`
      with ``wind_model="cells"``, by a compiled kernel).

From an anchor vertex the leg is stretched forward one vertex at a time while both hold; at the
first vertex where one fails, the previous vertex becomes the next anchor.  Every replacement is
no slower than what it replaces, so the smoothed path is never slower than the grid path (a
greedy rule, not the optimal any-angle path).  The vertices kept are cell centres of the path.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from windpath.errors import InvalidParameterError
from windpath.vehicle.model import Vehicle
from windpath.wind.field import WindField

__all__ = ["no_slower", "smooth_path"]

# a shortcut may be slower than the legs it replaces by this relative amount of float rounding
_REL_TOL = 1e-12


def no_slower(time_s: float, than_s: float) -> bool:
    """Whether a route of ``time_s`` seconds is no slower than one of ``than_s``, up to float
    rounding (two sums of the same legs in other orders differ in their last digits); False
    for NaN."""
    return time_s <= than_s * (1 + _REL_TOL)


@njit(cache=True)
def _leg_time(x0, y0, x1, y1, u, v, blocked, ox, oy, h, airspeed):
    """Time of the straight leg (x0, y0) → (x1, y1) holding its track, each piece at its cell's
    wind (as :func:`~windpath.evaluation.timing.time_along_polyline` with ``wind_model="cells"``);
    ``inf`` when it leaves the grid, crosses a blocked cell or cannot be flown."""
    rows, cols = u.shape
    dx, dy = x1 - x0, y1 - y0
    length = math.hypot(dx, dy)
    if length == 0.0:
        return 0.0
    te, tn = dx / length, dy / length
    # parameters of the crossings of cell boundaries (x = ox + (k + ½)h, y = oy + (k + ½)h)
    cuts = [0.0, 1.0]
    for a, b, origin in ((x0, x1, ox), (y0, y1, oy)):
        if a != b:
            lo, hi = min(a, b), max(a, b)
            k = math.ceil((lo - origin) / h - 0.5)
            while origin + (k + 0.5) * h <= hi:
                s = (origin + (k + 0.5) * h - a) / (b - a)
                if 0.0 < s < 1.0:
                    cuts.append(s)
                k += 1
    cuts.sort()
    total = 0.0
    for i in range(len(cuts) - 1):
        s0, s1 = cuts[i], cuts[i + 1]
        if s1 <= s0:
            continue
        sm = 0.5 * (s0 + s1)
        col = int(math.floor((x0 + sm * dx - ox) / h + 0.5))
        row = int(math.floor((y0 + sm * dy - oy) / h + 0.5))
        if row < 0 or row >= rows or col < 0 or col >= cols or blocked[row, col]:
            return math.inf
        along = u[row, col] * te + v[row, col] * tn
        cross = u[row, col] * tn - v[row, col] * te
        root = airspeed * airspeed - cross * cross
        if root < 0.0:
            return math.inf
        g = along + math.sqrt(root)
        if not g > 0.0:
            return math.inf
        total += (s1 - s0) * length / g
    return total


def _leg_ok(wind: WindField, vehicle: Vehicle, blocked: np.ndarray, p0, p1) -> float:
    """Time of the straight leg p0 → p1, or ``inf`` when it leaves the grid or crosses an obstacle."""
    return _leg_time(
        float(p0[0]), float(p0[1]), float(p1[0]), float(p1[1]), wind.u_mps, wind.v_mps, blocked,
        wind.origin_x_m, wind.origin_y_m, wind.cell_size_m, float(vehicle.airspeed_mps),
    )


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
        if np.isfinite(shortcut) and no_slower(shortcut, along):
            j = candidate
        else:
            kept.append(j)
            anchor, j = j, j + 1
    kept.append(len(points) - 1)
    return points[kept]
