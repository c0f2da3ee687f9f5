"""Time and energy along a path, the straight-line baseline, and Eq. 17.

A path is a polyline in metres.  Each leg is cut where it crosses a cell boundary and each piece
is flown holding its track (the aircraft crabs: the paper's "drift neglected"), in one of two
models of the wind between the forecast's points (``wind_model``):

* ``"cells"`` — the wind of the cell that holds the piece, constant across the cell: the paper's
  reading of Eq. 17 ("wind taken cell by cell"); the piece's time is its length over the wind
  triangle's ground speed, exactly;
* ``"interpolated"`` — the wind interpolated bilinearly between cell centres, integrated along
  the piece (:mod:`windpath.evaluation.interpolated`): what mission plans fly and report, and what
  the continuous refinement minimises.

Either way the cut is exact, so the time of a leg does not depend on any sampling step.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from windpath.angles import bearing_rad
from windpath.errors import InvalidParameterError
from windpath.evaluation.interpolated import leg_times_s
from windpath.vehicle.model import Vehicle
from windpath.wind.field import WindField
from windpath.wind.triangle import track_ground_speed

__all__ = ["WIND_MODELS", "PathTiming", "time_along_polyline", "time_along_cells", "straight_line", "efficiency_pct"]


@dataclass(frozen=True)
class PathTiming:
    """Flight along a polyline, piece by piece.

    Attributes:
        time_s: total flight time, seconds (inf when ``feasible`` is False).
        distance_m: total ground distance, metres.
        feasible: False when some piece cannot be flown (crosswind ≥ airspeed, a headwind the
            aircraft cannot beat, or a piece off the grid).
        energy_wh: battery energy at constant throttle, Wh (∝ time).
        points_m: (m + 1, 2) piece boundaries (x, y), metres.
        cumulative_time_s, cumulative_distance_m: (m + 1,) at those boundaries, starting at 0.
        cells: (m, 2) the [row, col] of the cell that holds each piece.
        ground_speed_mps: (m,) ground speed on each piece (NaN where infeasible).
    """

    time_s: float
    distance_m: float
    feasible: bool
    energy_wh: float
    points_m: np.ndarray
    cumulative_time_s: np.ndarray
    cumulative_distance_m: np.ndarray
    cells: np.ndarray
    ground_speed_mps: np.ndarray


@njit(cache=True)
def _leg_cuts(a0, a1, b0, b1, ox, oy, h):
    """Sorted distinct parameters t in [0, 1] where the leg (a0, b0) → (a1, b1) crosses the
    boundaries between cells of side h centred at ox + i·h, oy + j·h (0 and 1 included)."""
    cuts = [0.0, 1.0]
    for a, b, origin in ((a0, a1, ox), (b0, b1, oy)):
        if a == b:
            continue
        lo, hi = min(a, b), max(a, b)
        first = np.ceil((lo - origin) / h - 0.5)
        last = np.floor((hi - origin) / h - 0.5)
        for i in range(int(last - first) + 1):
            cuts.append(((origin + (first + i + 0.5) * h) - a) / (b - a))
    t = np.minimum(np.maximum(np.array(cuts), 0.0), 1.0)
    t.sort()
    keep = np.ones(t.size, np.bool_)
    keep[1:] = t[1:] != t[:-1]
    return t[keep]


@njit(cache=True)
def _cut_polyline(points, ox, oy, h):
    """The polyline's pieces between the cell boundaries it crosses.

    Legs whose ends are equal to numpy's ``allclose`` are skipped.  Returns the piece boundaries
    (m + 1, 2) (the first point, then each piece's end), the pieces' midpoints (m, 2) and the
    leg (m,) each piece lies on.
    """
    bounds = [points[0].copy()]
    mids = []
    legs = []
    for k in range(points.shape[0] - 1):
        x0, y0, x1, y1 = points[k, 0], points[k, 1], points[k + 1, 0], points[k + 1, 1]
        if abs(x0 - x1) <= 1e-8 + 1e-5 * abs(x1) and abs(y0 - y1) <= 1e-8 + 1e-5 * abs(y1):
            continue
        t = _leg_cuts(x0, x1, y0, y1, ox, oy, h)
        px, py = x0 + t * (x1 - x0), y0 + t * (y1 - y0)
        for i in range(t.size - 1):
            mids.append(np.array([0.5 * (px[i] + px[i + 1]), 0.5 * (py[i] + py[i + 1])]))
            bounds.append(np.array([px[i + 1], py[i + 1]]))
            legs.append(k)
    out_bounds = np.empty((len(bounds), 2))
    for i in range(len(bounds)):
        out_bounds[i] = bounds[i]
    out_mids = np.empty((len(mids), 2))
    for i in range(len(mids)):
        out_mids[i] = mids[i]
    return out_bounds, out_mids, np.array(legs, dtype=np.int64)


#: the models of the wind between cell centres (module docstring)
WIND_MODELS = ("cells", "interpolated")


def time_along_polyline(wind: WindField, vehicle: Vehicle, points_m, *, wind_model: str = "cells") -> PathTiming:
    """Fly the polyline ``points_m`` ((n, 2) x, y in metres) through ``wind`` at the vehicle's airspeed."""
    if wind_model not in WIND_MODELS:
        raise InvalidParameterError(f"wind_model must be one of {', '.join(WIND_MODELS)}, got {wind_model!r}")
    points = np.ascontiguousarray(points_m, dtype=np.float64).reshape(-1, 2)
    bounds_arr, mids, leg = _cut_polyline(points, wind.origin_x_m, wind.origin_y_m, wind.cell_size_m)
    rows, cols = wind.shape
    row, col = wind.cell_of(mids[:, 0], mids[:, 1])
    inside = (row >= 0) & (row < rows) & (col >= 0) & (col < cols)
    rr, cc = np.clip(row, 0, rows - 1), np.clip(col, 0, cols - 1)
    if wind_model == "cells":
        d = np.diff(points, axis=0)[leg]
        g = track_ground_speed(wind.u_mps[rr, cc], wind.v_mps[rr, cc], bearing_rad(d[:, 0], d[:, 1]), vehicle.airspeed_mps)
    elif len(bounds_arr) > 1:
        with np.errstate(divide="ignore", invalid="ignore"):  # a zero-length piece: NaN, refused below
            g = np.hypot(*np.diff(bounds_arr, axis=0).T) / leg_times_s(wind, vehicle.airspeed_mps, bounds_arr)
        g = np.where(g > 0, g, np.nan)
    else:
        g = np.zeros(0)
    speed = np.where(inside, g, np.nan)
    cells = np.stack([row, col], axis=1)
    seg_len = np.hypot(*np.diff(bounds_arr, axis=0).T) if len(bounds_arr) > 1 else np.zeros(0)
    feasible = bool(np.all(np.isfinite(speed)))
    seg_time = seg_len / speed if feasible else np.full_like(seg_len, np.inf)
    cum_t = np.concatenate([[0.0], np.cumsum(seg_time)])
    cum_d = np.concatenate([[0.0], np.cumsum(seg_len)])
    total = float(cum_t[-1]) if feasible else float("inf")
    return PathTiming(
        time_s=total,
        distance_m=float(cum_d[-1]),
        feasible=feasible,
        energy_wh=vehicle.energy_wh(total),
        points_m=bounds_arr,
        cumulative_time_s=cum_t,
        cumulative_distance_m=cum_d,
        cells=cells,
        ground_speed_mps=speed,
    )


def time_along_cells(wind: WindField, vehicle: Vehicle, cells, *, wind_model: str = "cells") -> PathTiming:
    """Fly from cell centre to cell centre along a grid path ((n, 2) [row, col])."""
    return time_along_polyline(wind, vehicle, wind.cell_centre_m(np.asarray(cells)), wind_model=wind_model)


def straight_line(wind: WindField, vehicle: Vehicle, start, goal) -> PathTiming:
    """The baseline: the straight leg from the start cell's centre to the goal cell's centre."""
    return time_along_polyline(wind, vehicle, wind.cell_centre_m(np.array([start, goal])))


def efficiency_pct(straight_line_time_s: float, path_time_s: float) -> float:
    """Eq. 17: (T_SL − T_path) / T_SL × 100; positive when the path is faster."""
    if not np.isfinite(straight_line_time_s):
        return float("nan")
    return (straight_line_time_s - path_time_s) / straight_line_time_s * 100.0
