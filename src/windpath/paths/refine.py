"""Continuous refinement of a route: move its vertices to the least flight time in the smooth wind.

A grid planner finds the right corridor, but its 8-connected metric biases the curve (2.4 % slower
than Zermelo's optimum in a linear shear at every resolution), and shortcutting
(:func:`windpath.smoothing.smooth_path`) only straightens that route.  Here the route is refined
in a continuous model of the wind:

* **Wind and time.**  The route's flight time and its exact gradient come from
  :mod:`windpath.evaluation.interpolated`: the wind interpolated bilinearly between cell centres
  (a linear shear is represented exactly), each leg flown holding its track, integrated by
  Gauss–Legendre quadrature between the cuts at the cell-centre grid lines; unflyable legs get a
  large but smooth penalty.
* **Refinement.**  :func:`refine_route` subdivides the route into vertices about
  ``vertex_spacing_m`` apart (:func:`default_vertex_spacing_m`; its own vertices kept, so the
  geometry is unchanged), then minimises the flight time over the interior vertices with scipy's
  L-BFGS-B (``jac=True``), first on every fourth vertex and then on all of them (coarse-to-fine:
  the fine problem starts close to its optimum).  The ends stay fixed, and the vertices are bounded to a window of the grid around the
  input route (a quarter of its extent, at least 8 cells, beyond its bounding box).
* **Obstacles** (blocked cells, no-fly polygons) enter as a smooth penalty
  weight·∫ max(0, margin − clearance)² ds with a margin of half a cell, the clearance being the
  signed distance to the nearest obstacle at the cell centres (exact for squares and polygons),
  interpolated bilinearly; pieces are split where it crosses the margin, so the penalty too is
  integrated exactly.  The weight is raised while the route touches.  The result is checked
  exactly with shapely (touching counts); a route that still touches is backed off toward the
  input.  The returned route is never slower than the input, and is clear whenever the input was.

Measured (shear u = 2e-4 s⁻¹·y, 60 km square, V = 20 m/s, the tests' case; one busy core): from
the shortcut grid path (+2.41 % against Zermelo's optimum) refinement reaches +0.00026 % at 121²
cells (111 vertices, 92 iterations, 0.015 s CPU) and +0.00007 % at 241² (221 vertices, 241
iterations, 0.06 s CPU).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
import shapely
from numba import njit
from scipy.optimize import Bounds, minimize
from threadpoolctl import ThreadpoolController

from windpath.errors import InvalidParameterError
from windpath.evaluation.interpolated import (
    NO_CLEARANCE,
    check_airspeed,
    check_points,
    evaluate_route,
    leg_times_s,
    route_time_s,
)
from windpath.evaluation.interpolated import load_kernels as load_time_kernels
from windpath.wind.field import WindField

__all__ = [
    "RefinedRoute",
    "blocked_geometry",
    "default_vertex_spacing_m",
    "load_kernels",
    "obstacle_geometry",
    "refine_route",
    "route_clear",
]


#: at most this many vertices on a route by default, however large the grid
_MAX_DEFAULT_VERTICES = 256
#: vertices per leg of the coarse stage of the coarse-to-fine refinement
_COARSE_FACTOR = 4
#: a refined route must be faster than the input by more than this fraction to replace it
_REL_IMPROVEMENT = 1e-12
#: the share of the refined route's time its vertices may give up together to be dropped (a
#: tenth of a millisecond an hour: far below what wind forecasts resolve)
THIN_REL = 3e-8
#: obstacle penalty per metre at zero clearance, in units of the still-air pace, raised in these
#: steps while the route still touches an obstacle
_PENALTY_STEPS = (1.0, 10.0, 100.0, 1000.0)
#: L-BFGS-B stops when an iteration lowers the time by less than this fraction
_FTOL = 1e-9
#: ... or when the last _STALL_ITERATIONS iterations together lowered it by less than this fraction:
#: the slow tail where vertices only slide along the route (the accuracy target is 1e-4)
_STALL_FRACTION = 1e-7
_STALL_ITERATIONS = 20
#: ... or when every gradient component, in units of (initial time) per (vertex spacing), is below this
_GTOL = 1e-7


# ---- the numba kernel ----------------------------------------------------------------------------
# ---- obstacles -----------------------------------------------------------------------------------
def _check_mask(mask, shape: tuple[int, int], name: str = "blocked") -> np.ndarray:
    mask = np.asarray(mask)
    if mask.shape != tuple(shape):
        raise InvalidParameterError(f"{name} must have shape {tuple(shape)}, got {mask.shape}")
    return mask.astype(bool, copy=False)


def blocked_geometry(blocked, cell_size_m: float, origin_x_m: float = 0.0, origin_y_m: float = 0.0):
    """The union of the blocked cells' squares (side ``cell_size_m`` around each centre), a shapely geometry.

    Each row's blocked cells are merged into runs first (vectorised), and runs repeated unchanged in
    consecutive rows into rectangles, so the union handles thousands of rectangles rather than
    millions of squares.  Empty geometry when nothing is blocked.
    """
    mask = np.asarray(blocked, dtype=bool)
    if mask.ndim != 2:
        raise InvalidParameterError(f"blocked must be a (rows, cols) mask, got shape {mask.shape}")
    h = float(cell_size_m)
    if not (math.isfinite(h) and h > 0):
        raise InvalidParameterError(f"cell_size_m must be a positive number, got {cell_size_m}")
    rows, cols = mask.shape
    padded = np.zeros((rows, cols + 2), dtype=np.int8)
    padded[:, 1:-1] = mask
    edges = np.diff(padded, axis=1)
    start_r, start_c = np.nonzero(edges == 1)  # row-major, so starts and ends pair up in order
    _, end_c = np.nonzero(edges == -1)
    if start_r.size == 0:
        return shapely.Polygon()
    # merge a run with the identical run in the row below it into one taller rectangle
    order = np.lexsort((start_r, end_c, start_c))
    sr, sc, ec = start_r[order], start_c[order], end_c[order]
    new_block = np.ones(sr.size, dtype=bool)
    new_block[1:] = (sc[1:] != sc[:-1]) | (ec[1:] != ec[:-1]) | (sr[1:] != sr[:-1] + 1)
    first = np.nonzero(new_block)[0]
    last = np.append(first[1:] - 1, sr.size - 1)
    r_lo, r_hi = sr[first], sr[last]
    c_lo, c_hi = sc[first], ec[first]  # end is one past the run's last cell
    boxes = shapely.box(
        origin_x_m + (c_lo - 0.5) * h,
        origin_y_m + (r_lo - 0.5) * h,
        origin_x_m + (c_hi - 0.5) * h,
        origin_y_m + (r_hi + 0.5) * h,
    )
    return shapely.union_all(boxes)


def _prepared_union(parts: list, obstacles):
    """The prepared union of ``parts`` and the ``obstacles`` geometry (either may be empty), or None."""
    if obstacles is not None and not shapely.is_empty(obstacles):
        parts = [*parts, obstacles]
    if not parts:
        return None
    geometry = parts[0] if len(parts) == 1 else shapely.union_all(parts)
    shapely.prepare(geometry)
    return geometry


def obstacle_geometry(wind: WindField, blocked=None, obstacles=None):
    """Prepared shapely geometry of the blocked cells of ``wind``'s grid and the ``obstacles`` polygons, or None."""
    parts = []
    if blocked is not None:
        mask = _check_mask(blocked, wind.shape)
        if mask.any():
            parts.append(blocked_geometry(mask, wind.cell_size_m, wind.origin_x_m, wind.origin_y_m))
    return _prepared_union(parts, obstacles)


def route_clear(points_m, blocked_geometry) -> bool:
    """True when the polyline ``points_m`` ((n, 2) metres) neither enters nor touches ``blocked_geometry``.

    ``blocked_geometry`` is a shapely geometry (prepared or not, e.g. from :func:`obstacle_geometry`);
    None means no obstacles.
    """
    if blocked_geometry is None or shapely.is_empty(blocked_geometry):
        return True
    points = np.asarray(points_m, dtype=np.float64).reshape(-1, 2)
    line = shapely.LineString(points) if len(points) >= 2 else shapely.Point(points[0])
    return not bool(shapely.intersects(blocked_geometry, line))


@njit(cache=True)
def _square_clearance(mask, reach):
    """(rows, cols) signed distance, in cells, from each cell centre to the nearest square of the other kind.

    Positive at free cells (distance to the nearest blocked square), negative at blocked ones
    (distance to the nearest free square), capped at ``reach`` cells; exact for squares.
    """
    rows, cols = mask.shape
    out = np.empty((rows, cols))
    for r in range(rows):
        for c in range(cols):
            inside = mask[r, c]
            best = float(reach)
            for dr in range(-reach, reach + 1):
                rr = r + dr
                if rr < 0 or rr >= rows:
                    continue
                ey = max(abs(dr) - 0.5, 0.0)
                if ey >= best:
                    continue
                for dc in range(-reach, reach + 1):
                    cc = c + dc
                    if cc < 0 or cc >= cols or mask[rr, cc] == inside:
                        continue
                    ex = max(abs(dc) - 0.5, 0.0)
                    d = math.sqrt(ex * ex + ey * ey)
                    best = min(best, d)
            out[r, c] = -best if inside else best
    return out


@functools.cache
def load_kernels() -> None:
    """Compile the refinement's own kernels (or load them from numba's cache) once per process."""
    _square_clearance(np.zeros((2, 2), np.bool_), 1)


@dataclass(frozen=True)
class _Window:
    """Cells [r0, r1] × [c0, c1] (inclusive) that the refined route is kept inside.

    The vertices are bounded to the window's cell centres (its outer edge where it is the grid's
    edge), so the route stays at least half a cell from every square outside it: obstacles need
    only be built, and checked, inside.
    """

    r0: int
    r1: int
    c0: int
    c1: int

    @classmethod
    def around(cls, wind: WindField, points: np.ndarray) -> _Window:
        rows, cols = wind.shape
        h = wind.cell_size_m
        lo = (points.min(axis=0) - (wind.origin_x_m, wind.origin_y_m)) / h
        hi = (points.max(axis=0) - (wind.origin_x_m, wind.origin_y_m)) / h
        # room for the refined route to bend away from the input: a quarter of its extent, 8 cells at least
        pad = max(8.0, 0.25 * float(np.max(hi - lo)))
        c0, r0 = (max(int(math.floor(v - pad)), 0) for v in lo)
        c1 = min(int(math.ceil(hi[0] + pad)), cols - 1)
        r1 = min(int(math.ceil(hi[1] + pad)), rows - 1)
        return cls(r0, max(r1, r0 + 1), c0, max(c1, c0 + 1))

    def bounds_m(self, wind: WindField):
        """((x_lo, y_lo), (x_hi, y_hi)) metres that the vertices are kept inside."""
        rows, cols = wind.shape
        h = wind.cell_size_m
        half = 0.5 * h
        x_lo = wind.origin_x_m + self.c0 * h - (half if self.c0 == 0 else 0.0)
        x_hi = wind.origin_x_m + self.c1 * h + (half if self.c1 == cols - 1 else 0.0)
        y_lo = wind.origin_y_m + self.r0 * h - (half if self.r0 == 0 else 0.0)
        y_hi = wind.origin_y_m + self.r1 * h + (half if self.r1 == rows - 1 else 0.0)
        return (x_lo, y_lo), (x_hi, y_hi)

    def cells(self, array: np.ndarray) -> np.ndarray:
        return array[self.r0 : self.r1 + 1, self.c0 : self.c1 + 1]


def _polygon_clearance(wind: WindField, obstacles, reach_m: float, window: _Window) -> np.ndarray:
    """Signed distance (m) from each window cell centre to ``obstacles`` (negative inside).

    Exact (shapely) at the centres within ``reach_m`` of a part's bounding box; ``inf`` elsewhere,
    where it only has to exceed the penalty's margin.
    """
    h = wind.cell_size_m
    clearance = np.full((window.r1 - window.r0 + 1, window.c1 - window.c0 + 1), np.inf)
    for part in shapely.get_parts(obstacles):
        x0, y0, x1, y1 = part.bounds
        c0 = max(int(math.floor((x0 - reach_m - wind.origin_x_m) / h)), window.c0)
        c1 = min(int(math.ceil((x1 + reach_m - wind.origin_x_m) / h)), window.c1)
        r0 = max(int(math.floor((y0 - reach_m - wind.origin_y_m) / h)), window.r0)
        r1 = min(int(math.ceil((y1 + reach_m - wind.origin_y_m) / h)), window.r1)
        if c1 < c0 or r1 < r0:
            continue
        cc, rr = np.meshgrid(np.arange(c0, c1 + 1), np.arange(r0, r1 + 1))
        centres = shapely.points(wind.origin_x_m + cc * h, wind.origin_y_m + rr * h)
        shapely.prepare(part)
        distance = shapely.distance(part.boundary, centres)
        signed = np.where(shapely.contains(part, centres), -distance, distance)
        view = clearance[r0 - window.r0 : r1 - window.r0 + 1, c0 - window.c0 : c1 - window.c0 + 1]
        np.minimum(view, signed, out=view)
    return clearance


#: cells within which the clearance field is resolved (beyond, it is capped)
_REACH_CELLS = 3


def _clearance_field(wind: WindField, blocked, obstacles, window: _Window) -> np.ndarray:
    """(rows, cols) signed distance (m) from each cell centre to the nearest obstacle (negative inside).

    Exact at the centres inside ``window`` up to :data:`_REACH_CELLS` cells (blocked squares:
    :func:`_square_clearance`; polygons: shapely), capped there, and the cap outside the window
    (the route never goes there).  Between centres the field is interpolated bilinearly: across an
    edge between a free and a blocked cell it is then 0 on the square's side.
    """
    h = wind.cell_size_m
    cap = _REACH_CELLS * h
    local = np.full((window.r1 - window.r0 + 1, window.c1 - window.c0 + 1), cap)
    if blocked is not None:
        sub = np.ascontiguousarray(window.cells(blocked))
        if sub.any():
            local = _square_clearance(sub, _REACH_CELLS) * h
    if obstacles is not None and not shapely.is_empty(obstacles):
        local = np.minimum(local, _polygon_clearance(wind, obstacles, cap, window))
    clearance = np.full(wind.shape, cap)
    window.cells(clearance)[...] = np.minimum(local, cap)
    return clearance


def _window_geometry(wind: WindField, blocked, obstacles, window: _Window):
    """Prepared geometry of the blocked squares inside ``window`` and the polygons, or None."""
    parts = []
    if blocked is not None:
        sub = window.cells(blocked)
        if sub.any():
            h = wind.cell_size_m
            parts.append(
                blocked_geometry(sub, h, wind.origin_x_m + window.c0 * h, wind.origin_y_m + window.r0 * h)
            )
    return _prepared_union(parts, obstacles)


# ---- refinement ----------------------------------------------------------------------------------
@dataclass(frozen=True)
class RefinedRoute:
    """A route after :func:`refine_route`.

    Attributes:
        points_m: (n, 2) vertices x, y in metres; the first and last are the input's.
        time_s: flight time of ``points_m`` in the bilinear wind (:func:`route_time_s`).
        initial_time_s: flight time of the input route.
        iterations: L-BFGS-B iterations, all stages together.
        evaluations: time-and-gradient evaluations, all stages together.
        converged: True when the last L-BFGS-B stage met its tolerance.
        message: L-BFGS-B's last message, or why the input was returned.
        vertex_spacing_m: the spacing the route was subdivided to.
        clear: True when the route touches no obstacle (always True without obstacles).
        improved: False when the input's own points were returned.
    """

    points_m: np.ndarray
    time_s: float
    initial_time_s: float
    iterations: int
    evaluations: int
    converged: bool
    message: str
    vertex_spacing_m: float
    clear: bool
    improved: bool

    def __post_init__(self) -> None:
        points = np.array(self.points_m, dtype=np.float64)
        if points.ndim != 2 or points.shape[1] != 2 or len(points) < 2 or not np.all(np.isfinite(points)):
            raise InvalidParameterError(f"points_m must be a finite (n, 2) array with n ≥ 2, got shape {points.shape}")
        for name in ("time_s", "initial_time_s", "vertex_spacing_m"):
            value = float(getattr(self, name))
            if math.isnan(value) or value < 0:
                raise InvalidParameterError(f"{name} must be a non-negative number, got {value}")
            object.__setattr__(self, name, value)
        points.flags.writeable = False
        object.__setattr__(self, "points_m", points)

    @property
    def gain_pct(self) -> float:
        """(initial − refined) / initial × 100."""
        if not math.isfinite(self.initial_time_s):
            return math.nan
        return (self.initial_time_s - self.time_s) / self.initial_time_s * 100.0


def default_vertex_spacing_m(cell_size_m: float, route_length_m: float) -> float:
    """Default vertex spacing (m): one cell, but never more than :data:`_MAX_DEFAULT_VERTICES` vertices.

    A polyline's error against the continuous optimum falls as the spacing squared.  Measured on
    the 55 km shear route of the tests (u = 2e-4 s⁻¹·y, V = 20 m/s, the optimum turns by about
    30°): 0.014 % at 4 km spacing (15 vertices), 0.0037 % at 2 km, 0.0011 % at 1 km, 0.00026 % at
    500 m, 0.00007 % at 250 m; 0.01 % needs about 17 vertices.  One cell also follows the wind's
    structure at the grid's own scale; the cap keeps a route across a 4096² grid at 256 vertices.
    """
    return max(float(cell_size_m), float(route_length_m) / _MAX_DEFAULT_VERTICES)


def _subdivide(points: np.ndarray, spacing_m: float) -> tuple[np.ndarray, np.ndarray]:
    """Each leg cut into equal pieces at most about ``spacing_m`` long; (vertices, indices of the input's)."""
    legs = np.hypot(*np.diff(points, axis=0).T)
    keep = np.concatenate([[True], legs > 0])
    points, legs = points[keep], legs[legs > 0]
    pieces = np.maximum(np.ceil(legs / spacing_m - 1e-9), 1).astype(np.int64)
    kept = np.concatenate([[0], np.cumsum(pieces)])
    frac = np.concatenate([np.arange(k) / k for k in pieces] + [np.array([1.0])])
    leg_of = np.concatenate([np.full(k, i) for i, k in enumerate(pieces)] + [np.array([len(legs) - 1])])
    out = points[leg_of] + frac[:, None] * (points[np.minimum(leg_of + 1, len(points) - 1)] - points[leg_of])
    out[-1] = points[-1]
    return out, kept


def _arc_length(points: np.ndarray) -> np.ndarray:
    return np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(points, axis=0).T))])


class _Objective:
    """Flight time (+ obstacle penalty) over the interior vertices, scaled to order one for L-BFGS-B."""

    def __init__(self, wind, airspeed, ends, scale_m, time_scale_s, clearance, margin, weight):
        self.wind, self.airspeed, self.ends = wind, airspeed, ends
        self.scale_m, self.time_scale_s = scale_m, time_scale_s
        self.clearance, self.margin, self.weight = clearance, margin, weight
        self.evaluations = 0

    def points(self, z: np.ndarray) -> np.ndarray:
        return np.vstack([self.ends[0], z.reshape(-1, 2) * self.scale_m, self.ends[1]])

    def __call__(self, z: np.ndarray):
        self.evaluations += 1
        time_s, penalty, grad, _ = evaluate_route(
            self.wind, self.airspeed, self.points(z), self.clearance, self.margin, self.weight
        )
        scale = self.scale_m / self.time_scale_s
        return (time_s + penalty) / self.time_scale_s, grad[1:-1].ravel() * scale


def _touching_legs(points: np.ndarray, geometry) -> np.ndarray:
    """(n - 1,) True for the legs of ``points`` that touch ``geometry``."""
    legs = shapely.linestrings(np.stack([points[:-1], points[1:]], axis=1))
    return shapely.intersects(geometry, legs)


def _blend_back(start: np.ndarray, refined: np.ndarray, geometry) -> np.ndarray:
    """The clear route nearest ``refined`` on the blend start + α (refined − start), by bisection on α."""
    lo, hi = 0.0, 1.0
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        if route_clear(start + mid * (refined - start), geometry):
            lo = mid
        else:
            hi = mid
    return start + lo * (refined - start)


def _back_off(start: np.ndarray, refined: np.ndarray, geometry, rounds: int = 30) -> np.ndarray:
    """``refined`` with the vertices of legs that touch ``geometry`` moved back toward ``start``.

    ``start`` (same vertex count) must be clear.  Each round halves the step from ``start`` of both
    vertices of every touching leg, so only the part of the route near an obstacle gives up its
    gain (good for a grazed corner, poor for a deep cut, where the moved vertices zig-zag); after
    ``rounds`` the remaining offenders go back to ``start`` outright, then :func:`_blend_back`.
    """
    step = np.ones(len(start))
    trial = refined
    for k in range(rounds + 1):
        trial = start + step[:, None] * (refined - start)
        touching = _touching_legs(trial, geometry)
        if not touching.any():
            return trial
        vertices = np.zeros(len(start), bool)
        vertices[:-1] |= touching
        vertices[1:] |= touching
        step[vertices] = 0.0 if k == rounds - 1 else 0.5 * step[vertices]
    return _blend_back(start, trial, geometry)


@functools.cache
def _blas_threads() -> ThreadpoolController:
    return ThreadpoolController()


def _minimise(objective: _Objective, start: np.ndarray, bounds_m, max_iter: int):
    """L-BFGS-B from the interior of ``start`` ((n, 2) metres); returns (points, iterations, converged, message)."""
    z0 = start[1:-1].ravel() / objective.scale_m
    (x_lo, y_lo), (x_hi, y_hi) = bounds_m
    n = len(start) - 2
    lower = np.tile([x_lo, y_lo], n) / objective.scale_m
    upper = np.tile([x_hi, y_hi], n) / objective.scale_m
    history: list[float] = []
    stalled = []

    def stop_when_stalled(intermediate_result) -> None:
        history.append(float(intermediate_result.fun))
        if len(history) > _STALL_ITERATIONS:
            before = history[-_STALL_ITERATIONS - 1]
            if before - history[-1] <= _STALL_FRACTION * abs(before):
                stalled.append(True)
                raise StopIteration

    # L-BFGS-B's BLAS calls work on vectors of a few hundred numbers: threading them costs far
    # more than it saves (4-10x slower whole refinements measured on a busy 2-core machine)
    with _blas_threads().limit(limits=1, user_api="blas"):
        result = minimize(
            objective,
            z0,
            jac=True,
            method="L-BFGS-B",
            bounds=Bounds(lower, upper),
            callback=stop_when_stalled,
            options={"maxiter": int(max_iter), "ftol": _FTOL, "gtol": _GTOL, "maxcor": 10},
        )
    converged = bool(result.success) or bool(stalled)
    if stalled:
        message = f"converged: the last {_STALL_ITERATIONS} iterations gained under {_STALL_FRACTION:g}"
    else:
        message = str(result.message)
    return objective.points(result.x), int(result.nit), converged, message


def refine_route(
    wind: WindField,
    airspeed_mps: float,
    points_m,
    *,
    blocked=None,
    obstacles=None,
    vertex_spacing_m: float | None = None,
    max_iter: int = 400,
) -> RefinedRoute:
    """Move the interior vertices of ``points_m`` ((n, 2) metres) to lower its flight time (module doc).

    Args:
        wind: the wind; its cell-centre means are interpolated bilinearly.
        airspeed_mps: V, m/s.
        points_m: (n, 2) the route, e.g. the shortcut grid path with the exact start and goal as ends.
        blocked: (rows, cols) bool mask of cells the route must not enter, or None.
        obstacles: a shapely geometry in the grid's local metres the route must not touch, or None.
        vertex_spacing_m: target distance between vertices; None → :func:`default_vertex_spacing_m`.
        max_iter: L-BFGS-B iterations per stage.

    Returns:
        A :class:`RefinedRoute`, never slower than the input, clear of obstacles when the input is.
    """
    airspeed = check_airspeed(airspeed_mps)
    original = check_points(points_m)
    if int(max_iter) < 1:
        raise InvalidParameterError(f"max_iter must be at least 1, got {max_iter}")
    load_time_kernels()
    load_kernels()
    length = float(_arc_length(original)[-1])
    h = wind.cell_size_m
    spacing = default_vertex_spacing_m(h, length) if vertex_spacing_m is None else float(vertex_spacing_m)
    if not (math.isfinite(spacing) and spacing > 0):
        raise InvalidParameterError(f"vertex_spacing_m must be a positive distance, got {vertex_spacing_m}")
    mask = None if blocked is None else _check_mask(blocked, wind.shape)
    window = _Window.around(wind, original)
    geometry = _window_geometry(wind, mask, obstacles, window)
    initial_time = route_time_s(wind, airspeed, original)
    input_clear = route_clear(original, geometry)

    def unchanged(message: str) -> RefinedRoute:
        return RefinedRoute(original.copy(), initial_time, initial_time, 0, 0, False, message, spacing, input_clear, False)

    if length == 0.0:
        return unchanged("the route has no length")
    n_target = int(math.ceil(length / spacing)) + 1
    if len(original) > 2 * n_target:
        # a dense input (an unsmoothed grid path): evenly spaced vertices along it instead of all of
        # its own; the geometry then changes slightly, and a back-off falls back to the input itself
        s_in = _arc_length(original)
        s_out = np.linspace(0.0, length, n_target)
        fine = np.column_stack([np.interp(s_out, s_in, original[:, 0]), np.interp(s_out, s_in, original[:, 1])])
        fine[0], fine[-1] = original[0], original[-1]
        input_index = np.array([0, n_target - 1])
    else:
        fine, input_index = _subdivide(original, spacing)
    if len(fine) <= 2:
        return unchanged("a single leg: nothing to move")

    # obstacles: a penalty on the clearance field keeps the route off them during the optimisation
    if geometry is None:
        clearance, margin, weights = NO_CLEARANCE, 0.0, (0.0,)
    else:
        margin = 0.5 * h
        clearance = _clearance_field(wind, mask, obstacles, window)
        # penalty per metre at zero clearance = k × the still-air pace, raised while the route touches
        weights = tuple(k / (airspeed * margin * margin) for k in _PENALTY_STEPS)

    bounds_m = window.bounds_m(wind)
    ends = (original[0], original[-1])
    time_scale = initial_time if math.isfinite(initial_time) else length / airspeed

    # coarse-to-fine: every _COARSE_FACTOR-th vertex (and the input's own) first
    s_fine = _arc_length(fine)
    coarse_index = np.union1d(np.arange(0, len(fine), _COARSE_FACTOR), input_index)
    coarse_index = np.union1d(coarse_index, [len(fine) - 1])
    iterations = evaluations = 0
    current = fine
    converged, message = False, ""
    for weight in weights:
        stages = [coarse_index, np.arange(len(fine))] if len(coarse_index) > 2 and weight == weights[0] else [None]
        for stage in stages:
            objective = _Objective(wind, airspeed, ends, spacing, time_scale, clearance, margin, weight)
            if stage is not None and len(stage) < len(fine):
                coarse, nit, converged, message = _minimise(objective, current[stage], bounds_m, max_iter)
                # fine vertices at their arc-length fractions between the moved coarse ones
                s_c = s_fine[stage]
                current = np.column_stack([np.interp(s_fine, s_c, coarse[:, 0]), np.interp(s_fine, s_c, coarse[:, 1])])
            else:
                current, nit, converged, message = _minimise(objective, current, bounds_m, max_iter)
            iterations += nit
            evaluations += objective.evaluations
        if route_clear(current, geometry):
            break

    candidates = [current]
    if not route_clear(current, geometry) and input_clear:
        # two ways back to a clear route: vertex by vertex, or the whole route at once
        candidates = [_back_off(fine, current, geometry), _blend_back(fine, current, geometry)]
    best, best_time = None, initial_time
    for candidate in candidates:
        t = route_time_s(wind, airspeed, candidate)
        ok = route_clear(candidate, geometry)
        # an improvement must beat float rounding, else the input's own points are returned
        if t < best_time - _REL_IMPROVEMENT * abs(best_time) and (ok or not input_clear):
            best, best_time = candidate, t
    if best is None:
        return RefinedRoute(
            original.copy(), initial_time, initial_time, iterations, evaluations, converged,
            "refinement did not improve the route (or left it touching an obstacle); input returned",
            spacing, input_clear, False,
        )
    best[0], best[-1] = original[0], original[-1]
    best, best_time = _thinned(wind, airspeed, best, best_time, geometry)
    return RefinedRoute(
        best, best_time, initial_time, iterations, evaluations, converged, message,
        spacing, route_clear(best, geometry), True,
    )


def _thinned(wind: WindField, airspeed: float, points: np.ndarray, time_s: float, geometry):
    """``points`` without the interior vertices that buy less than THIN_REL of its time together.

    The optimiser leaves a vertex every ``spacing`` metres, also where the route runs straight (a
    uniform wind) or bends by millimetres (a crosswind of 1e-4 m/s): a pilot's mission wants the
    bends that matter.  Passes from start to goal drop each vertex whose removal keeps the route
    clear and within ``time_s · (1 + THIN_REL)``, until a pass drops none.  In a steady wind a
    route's time is the sum of its legs' (the same quadrature, leg by leg), so a candidate costs
    the one new leg, and, on a clear route, only that leg is checked against the obstacles.
    """
    budget = time_s * (1.0 + THIN_REL)
    current = points
    legs = list(leg_times_s(wind, airspeed, current))
    current_time = math.fsum(legs)
    clear = route_clear(current, geometry)
    dropped = True
    while dropped and len(current) > 2:
        dropped = False
        i = 1
        while i < len(current) - 1:
            joined = current[[i - 1, i + 1]]
            leg = float(leg_times_s(wind, airspeed, joined)[0])
            t = current_time - legs[i - 1] - legs[i] + leg
            if t <= budget:
                candidate = np.delete(current, i, axis=0)
                ok = route_clear(joined, geometry) if clear else route_clear(candidate, geometry)
                if ok:
                    current, current_time, clear, dropped = candidate, t, True, True
                    legs[i - 1:i + 1] = [leg]
                    continue
            i += 1
    if current is points:
        return points, time_s
    return current, route_time_s(wind, airspeed, current)  # the sum again, in one pass: no drift
