"""From a grid path (or a polyline) to the few waypoints an autopilot flies.

A most-likely path is a chain of cells; every cell on one straight leg is redundant for an
autopilot, which flies straight between waypoints anyway.  :func:`simplify_path` keeps the first
and last point and every *turning point* — a point where the direction of travel changes — and
drops the points in between.  The kept polyline covers exactly the same ground as the input, so
its flight time (:func:`~windpath.evaluation.timing.time_along_polyline`) is the same.

With ``tolerance_m > 0`` the polyline is further thinned by Douglas–Peucker (shapely): points
closer than ``tolerance_m`` to the chord are dropped.  That cuts corners, so the thinned path may
cross cells the planned one avoided; the planning pipeline uses the exact form (tolerance 0).
"""

from __future__ import annotations

import numpy as np

from windpath.errors import InvalidParameterError

__all__ = ["simplify_path", "turning_point_indices"]

#: relative tolerance for "the same direction": |cross| ≤ this · |a|·|b| (about 0.06°)
_COLLINEAR_RTOL = 1e-3


def _as_points(points) -> np.ndarray:
    arr = np.asarray(points, dtype=np.float64)
    if arr.ndim != 2 or arr.shape[1] != 2 or len(arr) == 0:
        raise InvalidParameterError(f"a path must be an (n, 2) array of points with n >= 1, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InvalidParameterError("a path must hold finite coordinates only")
    return arr


def turning_point_indices(points) -> np.ndarray:
    """Indices of the points kept by :func:`simplify_path` (tolerance 0), first and last included.

    Repeated points are dropped; a point is kept when the direction of the step into it differs
    from the direction of the step out of it (a turn, or a reversal).
    """
    pts = _as_points(points)
    # drop exact repeats: a zero-length step has no direction
    keep = np.concatenate([[True], np.any(np.diff(pts, axis=0) != 0, axis=1)])
    idx = np.flatnonzero(keep)
    if len(idx) <= 2:
        return idx
    steps = np.diff(pts[idx], axis=0)
    a, b = steps[:-1], steps[1:]
    cross = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    dot = np.einsum("ij,ij->i", a, b)
    scale = np.hypot(*a.T) * np.hypot(*b.T)
    straight = (np.abs(cross) <= _COLLINEAR_RTOL * scale) & (dot > 0)
    interior = idx[1:-1][~straight]
    return np.concatenate([[idx[0]], interior, [idx[-1]]])


def simplify_path(points, *, tolerance_m: float = 0.0) -> np.ndarray:
    """(m, 2) waypoints of the (n, 2) polyline ``points``: start, turning points, end.

    ``points`` may be grid cells ([row, col]) or coordinates in metres ((x, y)); the result has
    the same kind.  ``tolerance_m > 0`` also drops points within that distance of the chord
    (Douglas–Peucker; see the module docstring before using it for flight).
    """
    pts = _as_points(points)
    tolerance_m = float(tolerance_m)
    if not (np.isfinite(tolerance_m) and tolerance_m >= 0):
        raise InvalidParameterError(f"tolerance_m must be a non-negative number, got {tolerance_m}")
    out = pts[turning_point_indices(pts)]
    if tolerance_m > 0 and len(out) > 2:
        from shapely.geometry import LineString

        out = np.asarray(LineString(out).simplify(tolerance_m, preserve_topology=False).coords)
    return out

