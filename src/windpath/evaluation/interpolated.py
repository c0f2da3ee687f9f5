"""Flight time along a route in the wind interpolated between cell centres, with its gradient.

A forecast gives the wind at points (cell centres); between them windpath takes the bilinear
interpolation of the cell-centre means (u_mps, v_mps), clamped to the edge values outside the
centres' hull, so a linear field (a shear u = s·y) is represented exactly.  This is the wind model
of every mission plan (:mod:`windpath.evaluation.timing` with ``wind_model="interpolated"``) and of
the continuous refinement (:mod:`windpath.paths.refine`); the paper's Eq. 17 takes the wind cell by
cell instead (``wind_model="cells"``).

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
  threshold, so it becomes large (≥ 1e4 / V s per metre) but stays smooth and an optimiser
  remains usable.  :func:`route_time_s` reports ``inf`` for such a route.
* **Obstacle penalty.**  The same kernel optionally integrates weight·∫ max(0, margin − c)² ds
  of a clearance field c given at the cell centres (used by the refinement), split where c
  crosses the margin so that it too is integrated exactly.
"""

from __future__ import annotations

import functools
import math

import numpy as np
from numba import njit

from windpath.errors import InvalidParameterError
from windpath.wind.field import WindField

__all__ = [
    "NO_CLEARANCE",
    "QUADRATURE_ORDER",
    "check_airspeed",
    "check_points",
    "evaluate_route",
    "leg_times_s",
    "load_kernels",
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


NO_CLEARANCE = np.zeros((0, 0))


@functools.cache
def load_kernels() -> None:
    """Compile the route kernel (or load it from numba's cache) once per process, outside any timing."""
    wind = np.zeros((2, 2))
    _route_kernel(
        np.array([[0.0, 0.0], [1.0, 1.0]]), wind, wind, wind, 1.0, 1.0, 0.0, 0.0, 1.0, 1.0, _NODES01, _WEIGHTS01
    )


# ---- public time ---------------------------------------------------------------------------------
def check_points(points_m) -> np.ndarray:
    points = np.ascontiguousarray(np.asarray(points_m, dtype=np.float64))
    if points.ndim != 2 or points.shape[1] != 2 or len(points) < 2:
        raise InvalidParameterError(f"points_m must be an (n, 2) array of x, y with n ≥ 2, got shape {points.shape}")
    if not np.all(np.isfinite(points)):
        raise InvalidParameterError("points_m must be finite")
    return points


def check_airspeed(airspeed_mps) -> float:
    airspeed = float(airspeed_mps)
    if not (math.isfinite(airspeed) and airspeed > 0):
        raise InvalidParameterError(f"airspeed_mps must be a positive number, got {airspeed_mps}")
    return airspeed


def evaluate_route(wind: WindField, airspeed: float, points: np.ndarray, clearance=NO_CLEARANCE, margin=0.0, weight=0.0):
    """(time s, penalty s, (n, 2) gradient of time + penalty, number of unflyable pieces) of a
    checked route, with the optional clearance penalty of the module docstring."""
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
    time_s, _, _, n_bad = evaluate_route(wind, check_airspeed(airspeed_mps), check_points(points_m))
    return math.inf if n_bad else float(time_s)


def route_time_and_gradient(wind: WindField, airspeed_mps: float, points_m) -> tuple[float, np.ndarray]:
    """Flight time (s) and its gradient (n, 2) in s/m with respect to every vertex (x, y).

    Where a leg cannot be flown the time is the smooth penalty of the module docstring (finite,
    large), and the gradient is that penalty's.
    """
    time_s, _, grad, _ = evaluate_route(wind, check_airspeed(airspeed_mps), check_points(points_m))
    return float(time_s), grad


@njit(cache=True)
def _leg_times_kernel(points, u, v, clearance, ox, oy, h, airspeed, nodes, weights):
    n = points.shape[0] - 1
    out = np.empty(n)
    leg = np.empty((2, 2))
    for k in range(n):
        leg[0, 0], leg[0, 1], leg[1, 0], leg[1, 1] = points[k, 0], points[k, 1], points[k + 1, 0], points[k + 1, 1]
        time_s, _, _, n_bad = _route_kernel(leg, u, v, clearance, 0.0, 0.0, ox, oy, h, airspeed, nodes, weights)
        out[k] = math.inf if n_bad > 0 else time_s
    return out


def leg_times_s(wind: WindField, airspeed_mps: float, points_m) -> np.ndarray:
    """(n − 1,) flight time (s) of each leg of ``points_m`` in the interpolated wind; inf where a
    leg cannot be flown."""
    airspeed, points = check_airspeed(airspeed_mps), check_points(points_m)
    return _leg_times_kernel(
        points, wind.u_mps, wind.v_mps, NO_CLEARANCE, wind.origin_x_m, wind.origin_y_m, wind.cell_size_m,
        airspeed, _NODES01, _WEIGHTS01,
    )
