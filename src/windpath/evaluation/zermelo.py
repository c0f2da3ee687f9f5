"""Zermelo's navigation problem: the least time to fly from A to B through a known wind.

Two cases have answers independent of any grid, and the ``time`` planner must converge to them as
the grid is refined.  The planner's most-likely path is smoothed in two steps — an any-angle
shortcut (:func:`windpath.paths.smoothing.smooth_path`), then a relaxation of its vertices
(:func:`~.relax.relax_path`) — and timed by :func:`windpath.evaluation.timing.time_along_polyline`.
Each row of the table keeps all three times: the 8-connected grid path, the shortcut, and the
relaxed path (the "planner" column).

(a) Uniform wind w.  The optimal path is the straight line: the aircraft holds one heading, and
the ground velocity V·ĥ + w must equal d / T, with d the displacement from start to goal.  Then
|d/T − w|² = V², i.e.

    (V² − |w|²) T² + 2 (d·w) T − |d|² = 0,

and T is its positive root.  For |w| < V exactly one root is positive.

(b) Linear shear, u = s·y (east wind growing northward), v = 0.  Write the heading as the angle θ
from east, counter-clockwise (θ = π/2 − bearing), so

    ẋ = V cos θ + s y,   ẏ = V sin θ.

Pontryagin's principle with H = 1 + λ_x (V cos θ + s y) + λ_y V sin θ: the costates obey
λ̇_x = −∂H/∂x = 0 and λ̇_y = −∂H/∂y = −s λ_x, so λ_x is constant and λ_y(t) = λ_y(0) − s λ_x t.
∂H/∂θ = 0 gives tan θ = λ_y / λ_x, hence

    tan θ(t) = tan θ₀ − s t,

and minimising H over θ fixes the branch: (cos θ, sin θ) points along −λ, whose x-part never
changes sign, so cos θ keeps the sign of cos θ₀ for the whole flight.  With q(t) = tan θ₀ − s t
and c = sign(cos θ₀), the heading's unit vector is c·(1, q)/√(1 + q²).  Shooting solves for
(q₀, T) such that the trajectory integrated from the start (scipy ``solve_ivp``) ends at the
goal (scipy ``optimize.root``), starting from the uniform-wind answer in the mean wind.  A
heading near due north or south (cos θ₀ ≈ 0) is outside this parametrisation; the cases below
avoid it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import quad, solve_ivp
from scipy.optimize import root

from windpath.errors import InvalidParameterError, UnreachableGoalError
from windpath.evaluation.timing import time_along_polyline
from windpath.mdp.reachability import require_reachable
from windpath.objectives.time import TimeObjective, build_time_mdp
from windpath.paths.relax import relax_path
from windpath.paths.smoothing import smooth_path
from windpath.paths.walk import most_likely_path
from windpath.solvers import value_iteration
from windpath.vehicle.model import Vehicle
from windpath.wind.field import WindField

__all__ = [
    "zermelo_uniform_time_s",
    "ShearSolution",
    "zermelo_shear",
    "shear_wind",
    "ConvergenceRow",
    "planner_paths",
    "shear_polyline_time_s",
    "uniform_convergence",
    "shear_convergence",
    "validation_table",
    "UNIFORM_CASES",
    "SHEAR_CASES",
]


def zermelo_uniform_time_s(start_m, goal_m, wind_mps, airspeed_mps: float) -> float:
    """Least flight time (s) from ``start_m`` to ``goal_m`` ((x, y) metres) in the uniform wind (u, v)."""
    d = np.asarray(goal_m, float) - np.asarray(start_m, float)
    w = np.asarray(wind_mps, float)
    if not (np.isfinite(airspeed_mps) and airspeed_mps > 0):
        raise InvalidParameterError(f"airspeed_mps must be a positive number, got {airspeed_mps}")
    a = airspeed_mps**2 - w @ w
    b = 2.0 * (d @ w)
    c = -(d @ d)
    if c == 0:
        return 0.0
    if abs(a) < 1e-12:
        if b <= 0:
            raise UnreachableGoalError("the goal lies upwind and the wind equals the airspeed: it cannot be reached")
        return -c / b
    disc = b * b - 4 * a * c
    if disc < 0:
        raise UnreachableGoalError("the wind is stronger than the airspeed and blows away from the goal")
    roots = np.array([(-b + math.sqrt(disc)) / (2 * a), (-b - math.sqrt(disc)) / (2 * a)])
    positive = roots[roots > 0]
    if positive.size == 0:
        raise UnreachableGoalError("the wind is stronger than the airspeed and blows away from the goal")
    return float(positive.min())


@dataclass(frozen=True)
class ShearSolution:
    """The Pontryagin extremal of Zermelo's problem in the shear u = s·y.

    Attributes:
        time_s: flight time T.
        tan_theta0: tan θ₀ of the initial heading (θ from east, counter-clockwise).
        cos_sign: sign of cos θ (constant along the flight).
        points_m: (n, 2) the trajectory sampled at ``times_s``.
        times_s: (n,) sample times.
        miss_m: distance from the trajectory's end to the goal.
    """

    time_s: float
    tan_theta0: float
    cos_sign: float
    points_m: np.ndarray
    times_s: np.ndarray
    miss_m: float


def _shear_rhs(shear_per_s, airspeed_mps, tan_theta0, cos_sign):
    def rhs(t, state):
        q = tan_theta0 - shear_per_s * t
        norm = math.sqrt(1.0 + q * q)
        return [airspeed_mps * cos_sign / norm + shear_per_s * state[1], airspeed_mps * cos_sign * q / norm]

    return rhs


def _fly(start, shear_per_s, airspeed_mps, tan_theta0, cos_sign, time_s, n_samples=None):
    return solve_ivp(
        _shear_rhs(shear_per_s, airspeed_mps, tan_theta0, cos_sign),
        (0.0, time_s),
        list(start),
        rtol=1e-11,
        atol=1e-8,
        t_eval=None if n_samples is None else np.linspace(0.0, time_s, n_samples),
    )


def zermelo_shear(start_m, goal_m, shear_per_s: float, airspeed_mps: float) -> ShearSolution:
    """Solve Zermelo's problem in u = s·y, v = 0 by shooting on (tan θ₀, T) (module docstring)."""
    start, goal = np.asarray(start_m, float), np.asarray(goal_m, float)
    mean_u = shear_per_s * 0.5 * (start[1] + goal[1])
    t_guess = zermelo_uniform_time_s(start, goal, (mean_u, 0.0), airspeed_mps)
    air = (goal - start) / t_guess - np.array([mean_u, 0.0])
    if abs(air[0]) < 1e-6 * airspeed_mps:
        raise InvalidParameterError("the shear case needs a goal off the north-south line through the start")
    cos_sign = float(np.sign(air[0]))

    def miss(unknowns):
        tan0, time_s = unknowns
        if time_s <= 0:
            return [1e9, 1e9]
        end = _fly(start, shear_per_s, airspeed_mps, tan0, cos_sign, time_s).y[:, -1]
        return list((end - goal) / airspeed_mps)

    result = root(miss, [air[1] / air[0], t_guess], method="hybr", options={"xtol": 1e-12})
    tan0, time_s = (float(v) for v in result.x)
    samples = _fly(start, shear_per_s, airspeed_mps, tan0, cos_sign, time_s, n_samples=201)
    miss_m = float(np.hypot(*(samples.y[:, -1] - goal)))
    if not result.success or miss_m > 1e-3:
        raise UnreachableGoalError(f"shooting did not reach the goal (miss {miss_m:.3g} m): {result.message}")
    return ShearSolution(time_s, tan0, cos_sign, samples.y.T.copy(), samples.t.copy(), miss_m)


def shear_polyline_time_s(points_m, shear_per_s: float, airspeed_mps: float) -> float:
    """Flight time (s) along a polyline in the *continuous* shear u = s·y (holding each leg's track).

    Each leg is integrated exactly (scipy ``quad`` of ds / ground speed), so a path from the grid
    can be timed in the true wind rather than in its cell-by-cell sampling.  ``inf`` where a leg
    cannot be flown.
    """
    points = np.asarray(points_m, float).reshape(-1, 2)
    total = 0.0
    for p0, p1 in zip(points[:-1], points[1:]):
        length = float(np.hypot(*(p1 - p0)))
        if length == 0:
            continue
        te, tn = (p1 - p0) / length

        def pace(dist, y0=p0[1], te=te, tn=tn):
            u = shear_per_s * (y0 + dist * tn)
            cross = u * tn
            if abs(cross) >= airspeed_mps:
                return math.inf
            g = u * te + math.sqrt(airspeed_mps**2 - cross**2)
            return 1.0 / g if g > 0 else math.inf

        value, _ = quad(pace, 0.0, length, epsabs=1e-10, epsrel=1e-12, limit=200)
        if not math.isfinite(value):
            return math.inf
        total += value
    return total


def shear_wind(shape: tuple[int, int], cell_size_m: float, shear_per_s: float) -> WindField:
    """u = s·y at every cell centre (y from the grid's origin), v = 0, no uncertainty."""
    rows, cols = shape
    y = np.arange(rows) * cell_size_m
    u = np.broadcast_to((shear_per_s * y)[:, None], shape)
    return WindField(u, np.zeros(shape), cell_size_m=cell_size_m)


@dataclass(frozen=True)
class ConvergenceRow:
    """One line of the validation table.

    Attributes:
        case: a label of the problem.
        cell_size_m: grid resolution.
        analytic_s: Zermelo's least time.
        planner_s: time of the planner's smoothed path (shortcut, then relaxed).
        shortcut_s: time of the shortcut path alone.
        grid_path_s: time of the planner's 8-connected grid path.
        true_wind_s: the smoothed path flown in the exact (continuous) wind rather than the
            grid's cell-by-cell sampling of it; never below the analytic optimum.
        error_pct: (planner − analytic) / analytic × 100.
    """

    case: str
    cell_size_m: float
    analytic_s: float
    planner_s: float
    shortcut_s: float
    grid_path_s: float
    true_wind_s: float

    @property
    def error_pct(self) -> float:
        return (self.planner_s - self.analytic_s) / self.analytic_s * 100.0


def planner_paths(
    wind: WindField, vehicle: Vehicle, start_cell, goal_cell, *, vertex_spacing_m: float = 1000.0
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(relaxed, shortcut, grid) paths, (n, 2) metres, of the deterministic ``time`` planner."""
    mdp = build_time_mdp(wind, vehicle, goal_cell, TimeObjective(action_model="track", sigma_source="wind"))
    require_reachable(mdp, start_cell)
    solution = value_iteration(mdp, tolerance=1e-9)
    path = most_likely_path(mdp, solution, start_cell)
    if not path.reached:
        raise UnreachableGoalError(f"the planner's path stopped: {path.reason}")
    shortcut = smooth_path(wind, vehicle, path.cells)
    relaxed = relax_path(wind, vehicle, shortcut, vertex_spacing_m=vertex_spacing_m)
    return relaxed, shortcut, wind.cell_centre_m(path.cells)


def _row(label, h, analytic, wind, vehicle, paths, true_time) -> ConvergenceRow:
    relaxed, shortcut, grid = (time_along_polyline(wind, vehicle, p).time_s for p in paths)
    return ConvergenceRow(label, float(h), analytic, relaxed, shortcut, grid, true_time(paths[0]))


def _cell(point_m, cell_size_m: float) -> tuple[int, int]:
    col, row = (float(v) / cell_size_m for v in point_m)
    if abs(col - round(col)) > 1e-9 or abs(row - round(row)) > 1e-9:
        raise InvalidParameterError(f"point {tuple(point_m)} is not a cell centre at {cell_size_m:g} m resolution")
    return int(round(row)), int(round(col))


#: finest resolution validate accepts (a 10 km domain is then 201 x 201 cells)
MIN_CELL_SIZE_M = 50.0

# (label, domain (x, y) metres, start, goal, wind (u, v)) — bearings chosen off the 8 grid directions
UNIFORM_CASES = (
    ("uniform, goal at 63 deg, crosswind", (10_000.0, 6_000.0), (1_000.0, 1_000.0), (9_000.0, 5_000.0), (-4.0, 7.0)),
    (
        "uniform, goal at 344 deg, quartering headwind",
        (6_000.0, 10_000.0),
        (4_000.0, 1_000.0),
        (2_000.0, 8_000.0),
        (3.0, -6.0),
    ),
)
# (label, domain, start, goal, shear s)
SHEAR_CASES = (
    ("shear u = s*y, goal downwind", (10_000.0, 8_000.0), (1_000.0, 1_000.0), (9_000.0, 4_000.0), 1.5e-3),
    ("shear u = s*y, goal upwind", (10_000.0, 8_000.0), (9_000.0, 2_000.0), (1_000.0, 5_000.0), 1.5e-3),
)


def uniform_convergence(
    cell_sizes_m, airspeed_mps: float = 20.0, cases=UNIFORM_CASES, *, vertex_spacing_m: float = 1000.0
) -> list[ConvergenceRow]:
    """Planner against the straight-line optimum of (a) at each resolution."""
    vehicle = Vehicle(airspeed_mps=airspeed_mps)
    rows_out = []
    for label, (width, height), start, goal, wind_uv in cases:
        analytic = zermelo_uniform_time_s(start, goal, wind_uv, airspeed_mps)
        for h in cell_sizes_m:
            shape = (int(round(height / h)) + 1, int(round(width / h)) + 1)
            wind = WindField(np.full(shape, wind_uv[0]), np.full(shape, wind_uv[1]), cell_size_m=h)
            paths = planner_paths(wind, vehicle, _cell(start, h), _cell(goal, h), vertex_spacing_m=vertex_spacing_m)
            # a uniform field is sampled exactly by the grid: the true-wind time is the grid time
            rows_out.append(
                _row(
                    label,
                    h,
                    analytic,
                    wind,
                    vehicle,
                    paths,
                    lambda p, w=wind: time_along_polyline(w, vehicle, p).time_s,
                )
            )
    return rows_out


def shear_convergence(
    cell_sizes_m, airspeed_mps: float = 20.0, cases=SHEAR_CASES, *, vertex_spacing_m: float = 1000.0
) -> list[ConvergenceRow]:
    """Planner against the Pontryagin extremal of (b) at each resolution."""
    vehicle = Vehicle(airspeed_mps=airspeed_mps)
    rows_out = []
    for label, (width, height), start, goal, shear in cases:
        analytic = zermelo_shear(start, goal, shear, airspeed_mps).time_s
        for h in cell_sizes_m:
            shape = (int(round(height / h)) + 1, int(round(width / h)) + 1)
            wind = shear_wind(shape, h, shear)
            paths = planner_paths(wind, vehicle, _cell(start, h), _cell(goal, h), vertex_spacing_m=vertex_spacing_m)
            rows_out.append(
                _row(
                    label,
                    h,
                    analytic,
                    wind,
                    vehicle,
                    paths,
                    lambda p, s=shear: shear_polyline_time_s(p, s, airspeed_mps),
                )
            )
    return rows_out


def validation_table(
    cell_sizes_m=(1000.0, 500.0, 250.0),
    airspeed_mps: float = 20.0,
    *,
    uniform_cases=UNIFORM_CASES,
    shear_cases=SHEAR_CASES,
    vertex_spacing_m: float = 1000.0,
) -> list[ConvergenceRow]:
    """Both Zermelo problems at every resolution (coarsest first)."""
    sizes = sorted((float(h) for h in cell_sizes_m), reverse=True)
    for h in sizes:
        if not (math.isfinite(h) and h > 0):
            raise InvalidParameterError(f"cell sizes must be positive, got {h}")
        if h < MIN_CELL_SIZE_M:
            raise InvalidParameterError(
                f"cell sizes below {MIN_CELL_SIZE_M:g} m make grids too large for a quick check, got {h:g}"
            )
        if abs(1000.0 / h - round(1000.0 / h)) > 1e-9:
            raise InvalidParameterError(
                f"cell sizes must divide 1000 m (start and goal lie on a 1 km lattice), got {h:g}"
            )
    return uniform_convergence(
        sizes, airspeed_mps, uniform_cases, vertex_spacing_m=vertex_spacing_m
    ) + shear_convergence(sizes, airspeed_mps, shear_cases, vertex_spacing_m=vertex_spacing_m)
