"""``validate``: the time planner's route against Zermelo's analytic optimum, grid by grid.

Each row runs the one plan step (:func:`windpath.workflows.plan.plan`) exactly as ``windpath plan``
does — time objective, track model, exact start and goal, shortcut and continuous refinement — and
keeps the time of every route stage: the 8-connected grid path, the shortcut, and the route flown
(the "planner" column), which is also timed in the exact continuous wind.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from windpath.errors import InvalidParameterError
from windpath.evaluation.timing import time_along_polyline
from windpath.evaluation.zermelo import (
    shear_polyline_time_s,
    shear_wind,
    zermelo_shear,
    zermelo_uniform_time_s,
)
from windpath.objectives.time import TimeObjective
from windpath.vehicle.model import Vehicle
from windpath.wind.field import WindField
from windpath.workflows.plan import Plan, PlanSettings, Problem, plan

__all__ = [
    "ConvergenceRow",
    "MIN_CELL_SIZE_M",
    "SHEAR_CASES",
    "UNIFORM_CASES",
    "planner_route",
    "shear_convergence",
    "uniform_convergence",
    "validation_table",
]

#: the deterministic time planner that ``validate`` checks (no uncertainty in these winds)
VALIDATION_OBJECTIVE = TimeObjective(action_model="track", sigma_source="wind")


@dataclass(frozen=True)
class ConvergenceRow:
    """One line of the validation table.

    Attributes:
        case: a label of the problem.
        cell_size_m: grid resolution.
        analytic_s: Zermelo's least time.
        planner_s: time of the route the plan step flies (exact ends, shortcut, refined), in the
            plan's wind model (interpolated between cell centres).
        shortcut_s: time of the shortcut path alone; grid_path_s: of the 8-connected grid path
            (both in the plan's wind model).
        true_wind_s: that route flown in the exact (continuous) wind rather than the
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


def planner_route(wind: WindField, vehicle: Vehicle, start_m, goal_m) -> Plan:
    """The plan step's plan from ``start_m`` to ``goal_m`` (metres) with the validation objective."""
    return plan(Problem(wind, vehicle, start_m, goal_m), PlanSettings(VALIDATION_OBJECTIVE)).require_reached()


def _uniform_time_s(wind: WindField, vehicle: Vehicle, points) -> float:
    # a uniform field is the same in every wind model: the true-wind time is the grid's
    return time_along_polyline(wind, vehicle, points).time_s


def _row(label, h, analytic, wind, vehicle, result: Plan, true_time) -> ConvergenceRow:
    stages = result.route.stages
    shortcut = stages.get("shortcut", stages["grid"])
    return ConvergenceRow(
        label,
        float(h),
        analytic,
        result.time_s,
        time_along_polyline(wind, vehicle, shortcut, wind_model=result.settings.wind_model).time_s,
        result.grid_timing.time_s,
        true_time(result.route_m),
    )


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
    # the benchmark's problem (benchmarks/vs_hj_reachability.py): a long flight across a gentle shear
    ("shear u = s*y, 60 km, across the shear", (60_000.0, 60_000.0), (50_000.0, 5_000.0), (20_000.0, 50_000.0), 2e-4),
)


def uniform_convergence(
    cell_sizes_m, airspeed_mps: float = 20.0, cases=UNIFORM_CASES
) -> list[ConvergenceRow]:
    """Planner against the straight-line optimum of (a) at each resolution."""
    vehicle = Vehicle(airspeed_mps=airspeed_mps)
    rows_out = []
    for label, (width, height), start, goal, wind_uv in cases:
        analytic = zermelo_uniform_time_s(start, goal, wind_uv, airspeed_mps)
        for h in cell_sizes_m:
            shape = (int(round(height / h)) + 1, int(round(width / h)) + 1)
            wind = WindField(np.full(shape, wind_uv[0]), np.full(shape, wind_uv[1]), cell_size_m=h)
            for point in (start, goal):  # the cases put both on cell centres
                _cell(point, h)
            result = planner_route(wind, vehicle, start, goal)
            rows_out.append(_row(label, h, analytic, wind, vehicle, result, lambda p, w=wind: _uniform_time_s(w, vehicle, p)))
    return rows_out


def shear_convergence(
    cell_sizes_m, airspeed_mps: float = 20.0, cases=SHEAR_CASES
) -> list[ConvergenceRow]:
    """Planner against the Pontryagin extremal of (b) at each resolution."""
    vehicle = Vehicle(airspeed_mps=airspeed_mps)
    rows_out = []
    for label, (width, height), start, goal, shear in cases:
        analytic = zermelo_shear(start, goal, shear, airspeed_mps).time_s
        for h in cell_sizes_m:
            shape = (int(round(height / h)) + 1, int(round(width / h)) + 1)
            wind = shear_wind(shape, h, shear)
            for point in (start, goal):
                _cell(point, h)
            result = planner_route(wind, vehicle, start, goal)
            rows_out.append(
                _row(label, h, analytic, wind, vehicle, result, lambda p, s=shear: shear_polyline_time_s(p, s, airspeed_mps))
            )
    return rows_out


def validation_table(
    cell_sizes_m=(1000.0, 500.0, 250.0),
    airspeed_mps: float = 20.0,
    *,
    uniform_cases=UNIFORM_CASES,
    shear_cases=SHEAR_CASES,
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
        sizes, airspeed_mps, uniform_cases
    ) + shear_convergence(sizes, airspeed_mps, shear_cases)
