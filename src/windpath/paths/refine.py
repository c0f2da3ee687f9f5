"""Continuous refinement of a route: move its vertices to the least flight time in the smooth wind.

A grid planner finds the right corridor, but its 8-connected metric biases the curve (2.4 % slower
than Zermelo's optimum in a linear shear at every resolution), and shortcutting
(:func:`windpath.smoothing.smooth_path`) only straightens that route.  Here the route is refined
in a continuous model of the wind:

* **Wind.**  Between cell centres the wind is the bilinear interpolation of the WindField's
  cell-centre means (u_mps, v_mps), clamped to the edge values outside the centres' hull.  A
  linear field (a shear u = s·y) is represented exactly.
* **Flight time.**  Each leg is flown holding its ground track (the aircraft crabs): with t the
  leg's unit vector and w the wind, the ground speed is g = w·t + √(V² − (w × t)²).  A leg is cut
  at the cell-centre grid lines (where the bilinear field has kinks) and wherever a piece would be
  longer than one cell; each piece is integrated by Gauss–Legendre quadrature of order
  :data:`QUADRATURE_ORDER` = 8.  Against a 40-point rule, at V = 20 m/s, the relative error of a
  route's time is 7e-15 in a field whose cell-to-cell changes are ~3 m/s, and 3e-12 at ~7 m/s
  (order 6: 2e-13 and 6e-10; order 4: 1e-9 and 2e-7).  The kernel returns the time and its
  exact gradient with respect to every vertex: the integrand is continuous across the cuts, so
  by Leibniz's rule the moving cut points contribute nothing and the gradient is the quadrature of
  the integrand's derivative at fixed quadrature fractions.
* **Unflyable legs.**  Where the crosswind leaves less than 1e-4·V of along-track airspeed, or
  the ground speed falls below 1e-4·V, the integrand is continued linearly (C¹) from that
  threshold, so it becomes large (≥ 1e4 / V s per metre) but stays smooth and L-BFGS-B remains
  usable.  :func:`route_time_s` reports ``inf`` for such a route.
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
from windpath.wind.field import WindField

__all__ = [
    "QUADRATURE_ORDER",
    "RefinedRoute",
    "blocked_geometry",
    "default_vertex_spacing_m",
    "load_kernels",
    "obstacle_geometry",
    "refine_route",
    "route_clear",
    "route_time_and_gradient",
    "route_time_s",
]

#: Gauss–Legendre points per piece (a piece is at most one cell long)
QUADRATURE_ORDER = 8
_GL_NODES, _GL_WEIGHTS = np.polynomial.legendre.leggauss(QUADRATURE_ORDER)
# map [-1, 1] to [0, 1]
_NODES01 = 0.5 * (_GL_NODES + 1.0)
_WEIGHTS01 = 0.5 * _GL_WEIGHTS

#: below this fraction of the airspeed (along-track air speed, ground speed) a leg counts as unflyable
_FLYABLE_MARGIN = 1e-4
#: at most this many vertices on a route by default, however large the grid
_MAX_DEFAULT_VERTICES = 256
#: vertices per leg of the coarse stage of the coarse-to-fine refinement
_COARSE_FACTOR = 4
#: a refined route must be faster than the input by more than this fraction to replace it
_REL_IMPROVEMENT = 1e-12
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
@njit(cache=True)
def _bilinear(field, fx, fy, ix, iy):
    """Value and (d/dfx, d/dfy) of the bilinear interpolant of ``field`` in cell (iy, ix) at (fx, fy)."""
    a = fx - ix
    b = fy - iy
    f00 = field[iy, ix]
    f01 = field[iy, ix + 1]
    f10 = field[iy + 1, ix]
    f11 = field[iy + 1, ix + 1]
    value = (1 - a) * (1 - b) * f00 + a * (1 - b) * f01 + (1 - a) * b * f10 + a * b * f11
    dfa = (1 - b) * (f01 - f00) + b * (f11 - f10)
    dfb = (1 - a) * (f10 - f00) + a * (f11 - f01)
    return value, dfa, dfb


@njit(cache=True)
def _locate(p, origin, h, n):
    """Lattice coordinate of ``p`` clamped to [0, n-1], its cell index, and d(coordinate)/dp."""
    f = (p - origin) / h
    scale = 1.0 / h
    if f <= 0.0:
        f = 0.0
        scale = 0.0
    elif f >= n - 1:
        f = n - 1.0
        scale = 0.0
    i = int(math.floor(f))
    i = min(i, n - 2)
    return f, i, scale


@njit(cache=True)
def _leg_cuts(p0, p1, ox, oy, h, rows, cols):
    """Sorted fractions in [0, 1] where the leg p0→p1 crosses a cell-centre grid line (0 and 1 included)."""
    ax, bx = (p0[0] - ox) / h, (p1[0] - ox) / h
    ay, by = (p0[1] - oy) / h, (p1[1] - oy) / h
    nx = 0
    ny = 0
    if ax != bx:
        lo = max(math.ceil(min(ax, bx)), 0.0)
        hi = min(math.floor(max(ax, bx)), cols - 1.0)
        nx = max(int(hi - lo) + 1, 0)
    if ay != by:
        lo = max(math.ceil(min(ay, by)), 0.0)
        hi = min(math.floor(max(ay, by)), rows - 1.0)
        ny = max(int(hi - lo) + 1, 0)
    cuts = np.empty(nx + ny + 2)
    cuts[0] = 0.0
    cuts[1] = 1.0
    k = 2
    if nx > 0:
        lo = max(math.ceil(min(ax, bx)), 0.0)
        for j in range(nx):
            cuts[k] = min(max((lo + j - ax) / (bx - ax), 0.0), 1.0)
            k += 1
    if ny > 0:
        lo = max(math.ceil(min(ay, by)), 0.0)
        for j in range(ny):
            cuts[k] = min(max((lo + j - ay) / (by - ay), 0.0), 1.0)
            k += 1
    return np.sort(cuts)


@njit(cache=True)
def _pace(wx, wy, tx, ty, airspeed):
    """Seconds per metre 1/g and its derivatives with respect to (wx, wy) and (tx, ty); unflyable flag.

    Below the flyable margin the square root and then 1/g are continued linearly (C¹), so the
    penalty grows smoothly with how far the leg is from flyable.
    """
    cross = wx * ty - wy * tx
    r2 = airspeed * airspeed - cross * cross
    r_min = _FLYABLE_MARGIN * airspeed
    bad = False
    if r2 >= r_min * r_min:
        r = math.sqrt(r2)
        dr_dr2 = 0.5 / r
    else:
        bad = True
        r = r_min + (r2 - r_min * r_min) / (2.0 * r_min)
        dr_dr2 = 0.5 / r_min
    g = wx * tx + wy * ty + r
    # dg/dw and dg/dt, through r2 = V² − cross²
    dcross_coef = -2.0 * cross * dr_dr2
    dg_dwx = tx + dcross_coef * ty
    dg_dwy = ty - dcross_coef * tx
    dg_dtx = wx - dcross_coef * wy
    dg_dty = wy + dcross_coef * wx
    g_min = _FLYABLE_MARGIN * airspeed
    if g >= g_min:
        f = 1.0 / g
        df_dg = -1.0 / (g * g)
    else:
        bad = True
        f = 1.0 / g_min - (g - g_min) / (g_min * g_min)
        df_dg = -1.0 / (g_min * g_min)
    return f, df_dg * dg_dwx, df_dg * dg_dwy, df_dg * dg_dtx, df_dg * dg_dty, bad


@njit(cache=True)
def _clearance_at(clearance, px, py, ox, oy, h, rows, cols):
    fx, ix, _ = _locate(px, ox, h, cols)
    fy, iy, _ = _locate(py, oy, h, rows)
    return _bilinear(clearance, fx, fy, ix, iy)[0]


@njit(cache=True)
def _unit_roots(c, b, a):
    """Roots in (0, 1) of a·u² + b·u + c, ascending: (low, high, how many)."""
    if abs(a) <= 1e-12 * (abs(b) + abs(c)):
        if b != 0.0 and 0.0 < -c / b < 1.0:
            return -c / b, -c / b, 1
        return 0.0, 0.0, 0
    disc = b * b - 4.0 * a * c
    if disc <= 0.0:
        return 0.0, 0.0, 0
    # the numerically stable pair
    qv = -0.5 * (b + math.copysign(math.sqrt(disc), b))
    r1 = qv / a
    r2 = c / qv if qv != 0.0 else r1
    lo = min(r1, r2)
    hi = max(r1, r2)
    lo_in = 0.0 < lo < 1.0
    hi_in = 0.0 < hi < 1.0 and hi != lo
    if lo_in and hi_in:
        return lo, hi, 2
    if lo_in:
        return lo, lo, 1
    if hi_in:
        return hi, hi, 1
    return 0.0, 0.0, 0


@njit(cache=True)
def _route_kernel(points, u, v, clearance, margin, weight, ox, oy, h, airspeed, nodes, weights):
    """Flight time (plus the clearance penalty) of a polyline, its gradient, and the unflyable count.

    Args:
        points: (n, 2) vertices, metres.
        u, v: (rows, cols) cell-centre wind, m/s.
        clearance: (rows, cols) distance to the nearest obstacle at the cell centres, metres (signed:
            negative inside), or a (0, 0) array for no obstacles.
        margin, weight: the penalty weight·∫ max(0, margin − clearance)² ds (s·m⁻³, m).
        ox, oy, h: origin of cell [0, 0] and cell size, metres.
        airspeed: V, m/s.
        nodes, weights: Gauss–Legendre rule on [0, 1].

    Returns:
        (time_s, penalty, gradient (n, 2) of time + penalty, number of unflyable quadrature points).
    """
    n = points.shape[0]
    rows, cols = u.shape
    use_penalty = clearance.shape[0] == rows and clearance.shape[1] == cols and weight > 0.0
    grad = np.zeros((n, 2))
    splits = np.empty(4)
    total = 0.0
    penalty = 0.0
    n_bad = 0
    for leg in range(n - 1):
        p0 = points[leg]
        p1 = points[leg + 1]
        dx = p1[0] - p0[0]
        dy = p1[1] - p0[1]
        length = math.sqrt(dx * dx + dy * dy)
        if length == 0.0:
            continue
        tx = dx / length
        ty = dy / length
        cuts = _leg_cuts(p0, p1, ox, oy, h, rows, cols)
        for c in range(cuts.shape[0] - 1):
            ua = cuts[c]
            ub = cuts[c + 1]
            if ub <= ua:
                continue
            # pieces beyond the hull can be long: keep each at most one cell
            n_sub = max(int(math.ceil((ub - ua) * length / h)), 1)
            step = (ub - ua) / n_sub
            for sub in range(n_sub):
                sa = ua + sub * step
                sb = sa + step
                # split where the clearance crosses the margin, so the penalty is smooth on each part
                # (the clearance is quadratic along a piece inside one cell) and integrated exactly
                splits[0] = sa
                n_split = 1
                if use_penalty:
                    c0 = _clearance_at(clearance, p0[0] + sa * dx, p0[1] + sa * dy, ox, oy, h, rows, cols) - margin
                    cm = _clearance_at(
                        clearance, p0[0] + (sa + 0.5 * step) * dx, p0[1] + (sa + 0.5 * step) * dy, ox, oy, h, rows, cols
                    ) - margin
                    c1 = _clearance_at(clearance, p0[0] + sb * dx, p0[1] + sb * dy, ox, oy, h, rows, cols) - margin
                    r_lo, r_hi, n_roots = _unit_roots(c0, 4.0 * cm - 3.0 * c0 - c1, 2.0 * (c0 + c1) - 4.0 * cm)
                    if n_roots >= 1:
                        splits[n_split] = sa + r_lo * step
                        n_split += 1
                    if n_roots == 2:
                        splits[n_split] = sa + r_hi * step
                        n_split += 1
                splits[n_split] = sb
                for part in range(n_split):
                    pa = splits[part]
                    width = splits[part + 1] - pa
                    if width <= 0.0:
                        continue
                    for q in range(nodes.shape[0]):
                        s = pa + width * nodes[q]
                        wq = width * weights[q]
                        px = p0[0] + s * dx
                        py = p0[1] + s * dy
                        fx, ix, sx = _locate(px, ox, h, cols)
                        fy, iy, sy = _locate(py, oy, h, rows)
                        wx, dux_a, dux_b = _bilinear(u, fx, fy, ix, iy)
                        wy, dvy_a, dvy_b = _bilinear(v, fx, fy, ix, iy)
                        f, df_dwx, df_dwy, df_dtx, df_dty, bad = _pace(wx, wy, tx, ty, airspeed)
                        if bad:
                            n_bad += 1
                        # ∂f/∂p through the wind's spatial gradient
                        bx = df_dwx * dux_a * sx + df_dwy * dvy_a * sx
                        by = df_dwx * dux_b * sy + df_dwy * dvy_b * sy
                        # ∂f/∂t projected across the track: (I − t tᵀ) ∂f/∂t
                        along = df_dtx * tx + df_dty * ty
                        cx = df_dtx - along * tx
                        cy = df_dty - along * ty
                        if use_penalty:
                            cl, dcl_a, dcl_b = _bilinear(clearance, fx, fy, ix, iy)
                            depth = margin - cl
                            if depth > 0.0:
                                pen = weight * depth * depth
                                dpen = -2.0 * weight * depth
                                penalty += wq * length * pen
                                f_all = f + pen
                                bx += dpen * dcl_a * sx
                                by += dpen * dcl_b * sy
                            else:
                                f_all = f
                        else:
                            f_all = f
                        total += wq * length * f
                        grad[leg + 1, 0] += wq * (f_all * tx + length * s * bx + cx)
                        grad[leg + 1, 1] += wq * (f_all * ty + length * s * by + cy)
                        grad[leg, 0] += wq * (-f_all * tx + length * (1.0 - s) * bx - cx)
                        grad[leg, 1] += wq * (-f_all * ty + length * (1.0 - s) * by - cy)
    return total, penalty, grad, n_bad


_NO_CLEARANCE = np.zeros((0, 0))


@functools.cache
def load_kernels() -> None:
    """Compile the route kernel (or load it from numba's cache) once per process, outside any timing."""
    wind = np.zeros((2, 2))
    _route_kernel(
        np.array([[0.0, 0.0], [1.0, 1.0]]), wind, wind, wind, 1.0, 1.0, 0.0, 0.0, 1.0, 1.0, _NODES01, _WEIGHTS01
    )
    _square_clearance(np.zeros((2, 2), np.bool_), 1)


# ---- public time ---------------------------------------------------------------------------------
def _check_points(points_m) -> np.ndarray:
    points = np.ascontiguousarray(np.asarray(points_m, dtype=np.float64))
    if points.ndim != 2 or points.shape[1] != 2 or len(points) < 2:
        raise InvalidParameterError(f"points_m must be an (n, 2) array of x, y with n ≥ 2, got shape {points.shape}")
    if not np.all(np.isfinite(points)):
        raise InvalidParameterError("points_m must be finite")
    return points


def _check_airspeed(airspeed_mps) -> float:
    airspeed = float(airspeed_mps)
    if not (math.isfinite(airspeed) and airspeed > 0):
        raise InvalidParameterError(f"airspeed_mps must be a positive number, got {airspeed_mps}")
    return airspeed


def _evaluate(wind: WindField, airspeed: float, points: np.ndarray, clearance=_NO_CLEARANCE, margin=0.0, weight=0.0):
    return _route_kernel(
        points,
        wind.u_mps,
        wind.v_mps,
        clearance,
        float(margin),
        float(weight),
        wind.origin_x_m,
        wind.origin_y_m,
        wind.cell_size_m,
        airspeed,
        _NODES01,
        _WEIGHTS01,
    )


def route_time_s(wind: WindField, airspeed_mps: float, points_m) -> float:
    """Flight time (s) along the polyline ``points_m`` ((n, 2) x, y metres) in the bilinear wind.

    ``inf`` when some leg cannot be flown (module docstring).
    """
    time_s, _, _, n_bad = _evaluate(wind, _check_airspeed(airspeed_mps), _check_points(points_m))
    return math.inf if n_bad else float(time_s)


def route_time_and_gradient(wind: WindField, airspeed_mps: float, points_m) -> tuple[float, np.ndarray]:
    """Flight time (s) and its gradient (n, 2) in s/m with respect to every vertex (x, y).

    Where a leg cannot be flown the time is the smooth penalty of the module docstring (finite,
    large), and the gradient is that penalty's.
    """
    time_s, _, grad, _ = _evaluate(wind, _check_airspeed(airspeed_mps), _check_points(points_m))
    return float(time_s), grad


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


def obstacle_geometry(wind: WindField, blocked=None, obstacles=None):
    """Prepared shapely geometry of the blocked cells of ``wind``'s grid and the ``obstacles`` polygons, or None."""
    parts = []
    if blocked is not None:
        mask = _check_mask(blocked, wind.shape)
        if mask.any():
            parts.append(blocked_geometry(mask, wind.cell_size_m, wind.origin_x_m, wind.origin_y_m))
    if obstacles is not None and not shapely.is_empty(obstacles):
        parts.append(obstacles)
    if not parts:
        return None
    geometry = parts[0] if len(parts) == 1 else shapely.union_all(parts)
    shapely.prepare(geometry)
    return geometry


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
    if obstacles is not None and not shapely.is_empty(obstacles):
        parts.append(obstacles)
    if not parts:
        return None
    geometry = parts[0] if len(parts) == 1 else shapely.union_all(parts)
    shapely.prepare(geometry)
    return geometry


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
        time_s, penalty, grad, _ = _evaluate(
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
    airspeed = _check_airspeed(airspeed_mps)
    original = _check_points(points_m)
    if int(max_iter) < 1:
        raise InvalidParameterError(f"max_iter must be at least 1, got {max_iter}")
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
        clearance, margin, weights = _NO_CLEARANCE, 0.0, (0.0,)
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
    return RefinedRoute(
        best, best_time, initial_time, iterations, evaluations, converged, message,
        spacing, route_clear(best, geometry), True,
    )
