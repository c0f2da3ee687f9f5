"""Relaxation of a path: move its vertices continuously to shorten its flight time.

An 8-connected grid planner finds the right corridor but, in a wind that varies, not the right
curve: its optimum follows the grid's own metric, and shortcutting it
(:func:`windpath.paths.smoothing.smooth_path`) only straightens that route.  Relaxation resamples the
polyline to vertices about ``vertex_spacing_m`` apart and minimises its exact flight time
(:func:`windpath.evaluation.timing.time_along_polyline`) over the interior vertices' positions with
L-BFGS-B (finite-difference gradients; deterministic).  The endpoints stay fixed.  It is a local
method: it refines the planner's route, it does not choose it.  The result is never slower than
the input.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import minimize

from windpath.errors import InvalidParameterError
from windpath.evaluation.timing import time_along_polyline
from windpath.vehicle.model import Vehicle
from windpath.wind.field import WindField

__all__ = ["resample_polyline", "relax_path"]


def resample_polyline(points_m, spacing_m: float) -> np.ndarray:
    """(n, 2) points evenly spaced along the polyline, about ``spacing_m`` apart, ends kept."""
    points = np.asarray(points_m, float).reshape(-1, 2)
    if not (np.isfinite(spacing_m) and spacing_m > 0):
        raise InvalidParameterError(f"vertex spacing must be a positive distance, got {spacing_m}")
    seg = np.hypot(*np.diff(points, axis=0).T)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    if s[-1] == 0:
        return points[[0, -1]]
    n = max(2, int(np.ceil(s[-1] / spacing_m)) + 1)
    t = np.linspace(0.0, s[-1], n)
    return np.stack([np.interp(t, s, points[:, 0]), np.interp(t, s, points[:, 1])], axis=1)


def relax_path(
    wind: WindField, vehicle: Vehicle, points_m, *, vertex_spacing_m: float = 1000.0, max_iter: int = 200
) -> np.ndarray:
    """(n, 2) polyline no slower than ``points_m``, with vertices moved to lower the flight time."""
    start = resample_polyline(points_m, vertex_spacing_m)
    original = np.asarray(points_m, float).reshape(-1, 2)
    if len(start) <= 2:
        return start

    def flight_time(z: np.ndarray) -> float:
        trial = start.copy()
        trial[1:-1] = z.reshape(-1, 2)
        t = time_along_polyline(wind, vehicle, trial).time_s
        # an infeasible trial (off the grid, unflyable piece) is steeply penalised, not inf, so the
        # finite-difference gradient stays usable
        return t if np.isfinite(t) else 1e12

    result = minimize(
        flight_time,
        start[1:-1].ravel(),
        method="L-BFGS-B",
        options={"eps": wind.cell_size_m * 1e-3, "maxiter": int(max_iter)},
    )
    relaxed = start.copy()
    relaxed[1:-1] = result.x.reshape(-1, 2)
    t_relaxed = time_along_polyline(wind, vehicle, relaxed).time_s
    t_original = time_along_polyline(wind, vehicle, original).time_s
    return relaxed if t_relaxed <= t_original else original
