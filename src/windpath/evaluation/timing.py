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


def _cut_leg(wind: WindField, p0: np.ndarray, p1: np.ndarray) -> np.ndarray:
    """Parameters t in [0, 1] where the leg p0→p1 crosses cell boundaries (with 0 and 1)."""
    cuts = [0.0, 1.0]
    h = wind.cell_size_m
    for axis, origin in ((0, wind.origin_x_m), (1, wind.origin_y_m)):
        a, b = p0[axis], p1[axis]
        if a == b:
            continue
        lo, hi = sorted((a, b))
        first = np.ceil((lo - origin) / h - 0.5)
        last = np.floor((hi - origin) / h - 0.5)
        boundaries = origin + (np.arange(first, last + 1) + 0.5) * h
        cuts.extend(((boundaries - a) / (b - a)).tolist())
    t = np.unique(np.clip(cuts, 0.0, 1.0))
    return t


#: the models of the wind between cell centres (module docstring)
WIND_MODELS = ("cells", "interpolated")


def time_along_polyline(wind: WindField, vehicle: Vehicle, points_m, *, wind_model: str = "cells") -> PathTiming:
    """Fly the polyline ``points_m`` ((n, 2) x, y in metres) through ``wind`` at the vehicle's airspeed."""
    if wind_model not in WIND_MODELS:
        raise InvalidParameterError(f"wind_model must be one of {', '.join(WIND_MODELS)}, got {wind_model!r}")
    points = np.asarray(points_m, dtype=np.float64).reshape(-1, 2)
    bounds, cells, speeds = [points[0]], [], []
    rows, cols = wind.shape
    for p0, p1 in zip(points[:-1], points[1:]):
        if np.allclose(p0, p1):
            continue
        t = _cut_leg(wind, p0, p1)
        pieces = p0 + t[:, None] * (p1 - p0)
        mids = 0.5 * (pieces[:-1] + pieces[1:])
        row, col = wind.cell_of(mids[:, 0], mids[:, 1])
        inside = (row >= 0) & (row < rows) & (col >= 0) & (col < cols)
        rr, cc = np.clip(row, 0, rows - 1), np.clip(col, 0, cols - 1)
        if wind_model == "cells":
            track = bearing_rad(p1[0] - p0[0], p1[1] - p0[1])
            g = track_ground_speed(wind.u_mps[rr, cc], wind.v_mps[rr, cc], track, vehicle.airspeed_mps)
        else:
            with np.errstate(divide="ignore"):
                g = np.hypot(*np.diff(pieces, axis=0).T) / leg_times_s(wind, vehicle.airspeed_mps, pieces)
            g = np.where(g > 0, g, np.nan)
        speeds.append(np.where(inside, g, np.nan))
        cells.append(np.stack([row, col], axis=1))
        bounds.extend(pieces[1:])
    bounds_arr = np.array(bounds)
    seg_len = np.hypot(*np.diff(bounds_arr, axis=0).T) if len(bounds_arr) > 1 else np.zeros(0)
    speed = np.concatenate(speeds) if speeds else np.zeros(0)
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
        cells=np.concatenate(cells) if cells else np.zeros((0, 2), np.int64),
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
