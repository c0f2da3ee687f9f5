"""The one plan step: build the objective's MDP, solve it, walk it, fly it, evaluate it.

Every entry point — ``windpath plan``, ``run``, ``paper`` (its three cases and the planner
comparison), ``validate``, ``export-mdp``, the Dask batches and the benchmarks — calls
:func:`plan`, so what is measured is what users run:

1. **build** the objective's :class:`~windpath.mdp.grid.GridMDP` (:meth:`Objective.build`);
2. **solve** it with the method the MDP calls for (:func:`windpath.solvers.solve` with
   ``method="auto"``: the fastest method the tests show equal to plain value iteration), unless
   the settings name one;
3. **walk** the most-likely path of the greedy policy from the start cell;
4. **fly**: turn the grid path into the route that is flown — from the exact start to the exact
   goal, shortcut, then refined continuously in the wind, never slower and never through an
   obstacle (:func:`windpath.paths.route.flown_route`);
5. **evaluate** the route, the grid path and the straight line, time and energy, against the
   battery, all in one model of the wind between cell centres (``wind_model``: interpolated for
   missions, cell by cell for the paper's Eq. 17).

A policy that does not reach the goal is a result, not an error (the paper's sensitivity study
counts them); :meth:`Plan.require_reached` turns it into an error that says why, for the
commands that must write a route.
"""

from __future__ import annotations

import functools
import math
import time
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING

import numpy as np

from windpath.errors import InvalidParameterError, UnreachableGoalError
from windpath.evaluation.timing import WIND_MODELS, PathTiming, efficiency_pct, time_along_polyline
from windpath.mdp.grid import GridMDP, arrival_mask
from windpath.mdp.reachability import require_reachable, start_wind_reason, unreachable_reason
from windpath.objectives import Objective, TimeObjective, as_objective
from windpath.paths.arrival import straight_to_arrival
from windpath.paths.route import FlownRoute, flown_route, timing_at_airspeeds
from windpath.paths.walk import GridPath, most_likely_path
from windpath.progress import NullProgress
from windpath.solvers import Solution, solve
from windpath.vehicle.model import Vehicle
from windpath.wind.field import WindField

if TYPE_CHECKING:  # time_axis plans through this module
    from windpath.workflows.time_axis import TimeAxisUse

__all__ = ["EndpointCells", "Problem", "PlanSettings", "Plan", "plan"]


def _point(name: str, value) -> tuple[float, float]:
    arr = np.asarray(value, dtype=np.float64).reshape(-1)
    if arr.shape != (2,) or not np.all(np.isfinite(arr)):
        raise InvalidParameterError(f"{name} must be a finite (x, y) point in metres, got {value!r}")
    return float(arr[0]), float(arr[1])


class EndpointCells:
    """The grid cells of a problem's exact start and goal (``wind``, ``start_m``, ``goal_m``)."""

    #: the route ends where it first comes this close to the goal, metres (0: at the goal)
    arrival_radius_m: float = 0.0

    def cell(self, name: str) -> tuple[int, int]:
        row, col = self.wind.cell_of(*getattr(self, f"{name}_m"))
        return int(row), int(col)

    @property
    def start_cell(self) -> tuple[int, int]:
        return self.cell("start")

    @property
    def goal_cell(self) -> tuple[int, int]:
        return self.cell("goal")

    @property
    def straight_m(self) -> np.ndarray:
        """(2, 2) the straight line every route is compared with: from the exact start to the
        goal, or to where it first comes within the arrival radius."""
        return straight_to_arrival(self.start_m, self.goal_m, self.arrival_radius_m)


@dataclass(frozen=True)
class Problem(EndpointCells):
    """What to plan: a wind, a vehicle, the exact start and goal, and what may not be crossed.

    Attributes:
        wind: the (mean and σ) wind on the planning grid.
        vehicle: the vehicle flown.
        start_m, goal_m: exact (x, y) positions, metres, in the wind's frame; each must lie in a
            free cell of the grid.
        blocked: (rows, cols) bool obstacle cells (land, no data, no-fly zones), or None.
        no_fly: a shapely geometry of no-fly polygons in the same metres (the exact shapes the
            route must not touch, beyond their cells), or None.
        arrival_radius_m: the flight has arrived once within this distance of the goal, metres
            (a ground station's acceptance radius): the MDP's arrival cells are the free cells
            whose centres lie within it, besides the goal's own cell, and the route ends where
            it first comes this close.  0: at the goal point itself.
    """

    wind: WindField
    vehicle: Vehicle
    start_m: tuple[float, float]
    goal_m: tuple[float, float]
    blocked: np.ndarray | None = None
    no_fly: object = None
    arrival_radius_m: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "start_m", _point("start", self.start_m))
        object.__setattr__(self, "goal_m", _point("goal", self.goal_m))
        if self.blocked is not None:
            blocked = np.asarray(self.blocked, bool)
            if blocked.shape != self.wind.shape:
                raise InvalidParameterError(f"blocked must have the wind's shape {self.wind.shape}, got {blocked.shape}")
            object.__setattr__(self, "blocked", blocked)
        for name in ("start", "goal"):
            row, col = self.cell(name)
            rows, cols = self.wind.shape
            if not (0 <= row < rows and 0 <= col < cols):
                raise InvalidParameterError(
                    f"the {name} {getattr(self, name + '_m')} m lies outside the {rows} x {cols} planning grid"
                )
        if self.start_cell == self.goal_cell:
            raise InvalidParameterError(
                f"the start and the goal fall in the same cell {list(self.start_cell)}; "
                "move them apart or use a smaller cell size"
            )
        radius = float(self.arrival_radius_m)
        if not (math.isfinite(radius) and radius >= 0):
            raise InvalidParameterError(f"arrival_radius_m must be a distance of 0 m or more, got {self.arrival_radius_m}")
        object.__setattr__(self, "arrival_radius_m", radius)
        distance = math.dist(self.start_m, self.goal_m)
        if radius > 0 and (distance <= radius or self.arrival[self.start_cell]):
            raise InvalidParameterError(
                f"the start lies {distance:.4g} m from the goal, within the arrival radius of {radius:.4g} m "
                "(or in a cell that counts as arrived): there is nothing to plan; use a smaller arrival_radius_m"
            )

    @functools.cached_property
    def arrival(self) -> np.ndarray:
        """(rows, cols) bool arrival cells (:attr:`arrival_radius_m`): the goal cell alone without a radius."""
        if self.arrival_radius_m <= 0:
            return arrival_mask(self.wind.shape, self.goal_cell)
        wind, (rows, cols) = self.wind, self.wind.shape
        reach = int(math.ceil(self.arrival_radius_m / wind.cell_size_m)) + 1  # cells each way
        (r0, r1), (c0, c1) = ((max(0, g - reach), min(n, g + reach + 1)) for g, n in zip(self.goal_cell, (rows, cols)))
        y = wind.origin_y_m + np.arange(r0, r1)[:, None] * wind.cell_size_m
        x = wind.origin_x_m + np.arange(c0, c1)[None, :] * wind.cell_size_m
        near = np.zeros((rows, cols), bool)
        near[r0:r1, c0:c1] = np.hypot(x - self.goal_m[0], y - self.goal_m[1]) <= self.arrival_radius_m
        return arrival_mask(wind.shape, self.goal_cell, near, self.blocked)

    @property
    def start_wind_mps(self) -> float:
        """The mean wind speed in the start cell, m/s."""
        row, col = self.start_cell
        return float(np.hypot(self.wind.u_mps[row, col], self.wind.v_mps[row, col]))

    @classmethod
    def from_cells(cls, wind: WindField, vehicle: Vehicle, start, goal, blocked=None) -> "Problem":
        """A problem from the start to the goal cell's centre (the paper's experiments)."""
        return cls(wind, vehicle, tuple(wind.cell_centre_m(start)), tuple(wind.cell_centre_m(goal)), blocked)



@dataclass(frozen=True)
class PlanSettings:
    """How to plan.

    Attributes:
        objective: the objective's settings (:class:`~windpath.objectives.PaperObjective`,
            :class:`~windpath.objectives.TimeObjective`, :class:`~windpath.objectives.EnergyObjective`)
            or its name (default settings).
        method: solver method ("auto": chosen by the MDP; see :func:`windpath.solvers.solve`).
        backend: array backend ("auto", "numba", "numpy", "jax").
        tolerance: stop when a full Bellman sweep changes no value by more than this.
        max_iter: most full sweeps.
        smooth: shortcut the grid path (the "shortcut" stage of :mod:`windpath.paths.route`).
        refine: refine the route continuously in the wind (the "refined" stage).
        wind_model: the wind between cell centres in which every flight of the plan is timed:
            "interpolated" (bilinear between the forecast's points; missions) or "cells" (each
            cell's wind across the cell: the paper's Eq. 17).  See :mod:`windpath.evaluation.timing`.
    """

    objective: Objective = field(default_factory=TimeObjective)
    method: str = "auto"
    backend: str = "auto"
    tolerance: float = 1e-6
    max_iter: int = 10_000
    smooth: bool = True
    refine: bool = True
    wind_model: str = "interpolated"

    def __post_init__(self) -> None:
        object.__setattr__(self, "objective", as_objective(self.objective))
        if self.wind_model not in WIND_MODELS:
            raise InvalidParameterError(f"wind_model must be one of {', '.join(WIND_MODELS)}, got {self.wind_model!r}")
        tolerance = float(self.tolerance)
        if not (math.isfinite(tolerance) and tolerance > 0):
            raise InvalidParameterError(f"tolerance must be a positive number, got {self.tolerance}")
        object.__setattr__(self, "tolerance", tolerance)
        if isinstance(self.max_iter, bool) or int(self.max_iter) != self.max_iter or self.max_iter < 1:
            raise InvalidParameterError(f"max_iter must be a positive whole number of sweeps, got {self.max_iter}")
        object.__setattr__(self, "max_iter", int(self.max_iter))


@dataclass(frozen=True)
class Plan:
    """The result of :func:`plan`: the one result type every report reads.

    Attributes:
        problem, settings: the inputs.
        mdp: the objective's MDP (None in a plan :meth:`released` for writing); solution: its
            values, policy and what solved it.
        path: the most-likely grid path from the start cell (``path.reached`` says whether it
            reaches the goal, ``path.reason`` why not).
        route: the route flown (None when the path does not reach the goal).
        route_timing: the flight along the route, each leg at its airspeed (None likewise).
        grid_timing: the flight along the grid path's cell centres (None likewise).
        straight_line_timing: the flight along the straight line from the exact start to the
            exact goal at the vehicle's airspeed.
        timings_s: wall-clock seconds of each step ("build", "solve", "walk", "route").
        time_axis: how a mission's plan used the forecast's time axis
            (:class:`~windpath.workflows.time_axis.TimeAxisUse`), or None outside missions.
    """

    problem: Problem
    settings: PlanSettings
    mdp: GridMDP | None
    solution: Solution
    path: GridPath
    route: FlownRoute | None
    route_timing: PathTiming | None
    grid_timing: PathTiming | None
    straight_line_timing: PathTiming
    timings_s: dict
    time_axis: TimeAxisUse | None = None

    @property
    def objective(self) -> str:
        return self.settings.objective.name

    @property
    def reached(self) -> bool:
        return self.path.reached

    @property
    def route_m(self) -> np.ndarray | None:
        return None if self.route is None else self.route.points_m

    @property
    def path_m(self) -> np.ndarray:
        """(n, 2) the grid path's cell centres, metres."""
        return self.problem.wind.cell_centre_m(self.path.cells)

    @property
    def time_s(self) -> float:
        """Flight time along the route (inf when there is none)."""
        return self.route_timing.time_s if self.route_timing is not None else math.inf

    @property
    def energy_wh(self) -> float:
        return self.route_timing.energy_wh if self.route_timing is not None else math.inf

    @property
    def efficiency_pct(self) -> float:
        """Eq. 17 of the route against the straight line; NaN when either cannot be flown."""
        return efficiency_pct(self.straight_line_timing.time_s, self.time_s)

    @property
    def within_battery(self) -> bool:
        return self.energy_wh <= self.problem.vehicle.battery_wh

    @property
    def warnings(self) -> tuple[str, ...]:
        """What whoever flies the plan should know, one sentence each: the time axis's warnings
        (a flight that outlasts the forecast), and a solver stopped short of its tolerance."""
        out = list(self.time_axis.warnings) if self.time_axis is not None else []
        s = self.solution
        if not s.converged:
            out.append(
                f"the solver ({s.method}) stopped after {s.iterations} sweeps with a residual of {s.residual:.3g}, "
                f"above its tolerance {s.tolerance:g}: the route may not be the best one; raise [planner] max_iter"
            )
        return tuple(out)

    def failure(self) -> str:
        """Why the policy gives no route, in the objective's own terms ("" when it reaches)."""
        if self.reached:
            return ""
        start, wind = self.problem.start_cell, self.problem.start_wind_mps
        reason = start_wind_reason(self.mdp, start, wind) or unreachable_reason(self.mdp, start, wind)
        if reason:  # no flyable way at all: the objective's settings would not change that
            return reason
        last = self.path.cells[-1].tolist()
        text = (
            f"the {self.objective} policy does not reach the goal {list(self.mdp.goal)} from the start "
            f"{list(self.problem.start_cell)}: its most-likely path {self.path.reason} at cell {last} "
            f"after {len(self.path)} cells"
        )
        if not self.solution.converged:
            text += f" ({self.solution.method} stopped unconverged after {self.solution.iterations} sweeps)"
        if self.settings.objective.is_cost:
            return text + "; check the no-fly zones and the wind, or move the start or goal"
        return text + "; try a larger goal_reward, another gamma, or the time objective"

    def released(self) -> "Plan":
        """This plan without its MDP (``mdp`` None), which no report or route writer reads.

        The MDP's stencil is nearly all of a plan's memory (4.6 GB on a 4096² grid, against the
        route's kilobytes): ``windpath plan`` writes from a released plan, so that the stencil is
        freed before the figure workers fork.  Call it on a plan that reached its goal
        (:meth:`require_reached`): :meth:`failure` reads the MDP.
        """
        return replace(self, mdp=None)

    def require_reached(self) -> "Plan":
        """This plan, or :class:`UnreachableGoalError` saying why it has no route or battery."""
        if not self.reached:
            raise UnreachableGoalError(self.failure())
        if not self.route_timing.feasible:
            raise UnreachableGoalError(f"the {self.objective} route cannot be flown in the mean wind")
        if not self.within_battery and self.objective != "energy":
            raise UnreachableGoalError(_battery_text(self))
        if not self.within_battery:
            raise UnreachableGoalError(
                f"the {self.objective} route needs {self.energy_wh:.4g} Wh but the battery holds "
                f"{self.problem.vehicle.battery_wh:.4g} Wh; plan with objective = \"energy\", a larger "
                "battery_wh or a nearer goal"
            )
        return self


def _duration(seconds: float) -> str:
    """"2 h 05 min", "12 min" or "40 s"."""
    if seconds >= 3600:
        hours, minutes = divmod(round(seconds / 60), 60)
        return f"{hours} h {minutes:02d} min"
    return f"{round(seconds / 60)} min" if seconds >= 60 else f"{seconds:.0f} s"


def _battery_text(plan: "Plan") -> str:
    """A route longer than the battery, in time: what the time and paper objectives minimise."""
    vehicle = plan.problem.vehicle
    endurance_s = vehicle.battery_wh / vehicle.power_w() * 3600.0
    best = "fastest" if plan.objective == "time" else "planned"
    return (
        f"the {best} route takes {_duration(plan.time_s)}, longer than the battery lasts at cruise "
        f"({_duration(endurance_s)}: {vehicle.battery_wh:.4g} Wh at {vehicle.power_w():.4g} W); "
        "use a larger battery_wh, a nearer goal or a kinder wind"
    )


def _leg_airspeeds(mdp: GridMDP, path: GridPath, vehicle: Vehicle) -> np.ndarray:
    """(n − 1,) airspeed the policy flies on each leg of the path (the vehicle's where unknown)."""
    speeds = np.asarray(mdp.action_speeds_mps, dtype=np.float64)[path.actions]
    return np.where(np.isfinite(speeds), speeds, vehicle.airspeed_mps)


#: seconds per cell and per 8 actions of building and of solving a grid MDP with the default
#: method, measured on the 2-core development machine at 1024² (benchmarks/plan_process.py);
#: a rough guide shown beside large plans' progress, never used to decide anything
BUILD_S_PER_CELL = 2.0e-6
SOLVE_S_PER_CELL = 0.7e-6
#: grids from this many cells on show their expected duration in the progress bar
ESTIMATE_MIN_CELLS = 1 << 20


#: how often a large plan's bar shows its solver's sweeps
SWEEP_NOTE_EVERY_S = 0.5
_UNITS = {"time": "s", "energy": "Wh"}


def _sweep_note(bar, unit: str, tolerance: float):
    """An ``on_sweep`` that shows on ``bar`` (at most every SWEEP_NOTE_EVERY_S) the sweeps so far,
    the largest change of the last one against the stopping rule, and the time left if the
    changes keep shrinking at their mean rate since the first note (single sweeps' changes jump
    with the sweep order; the long-run rate does not): how far a long solve is from done."""
    first: list = []  # time, sweeps and residual at the first note
    shown = [-math.inf]
    unit = f" {unit}" if unit else ""

    def on_sweep(sweeps: int, residual: float) -> None:
        now = time.perf_counter()
        if now - shown[0] < SWEEP_NOTE_EVERY_S:
            return
        shown[0] = now
        text = f"sweep {sweeps}, largest change {residual:.3g}{unit} (stops at {tolerance:g}{unit})"
        if not first:
            first.extend((now, sweeps, residual))
        elif residual > tolerance and sweeps > first[1]:
            t0, n0, r0 = first
            shrink = (residual / r0) ** (1.0 / (sweeps - n0)) if r0 > 0 else 0.0
            if shrink < 1.0:
                left_s = math.log(residual / tolerance) / -math.log(max(shrink, 1e-300)) * (now - t0) / (sweeps - n0)
                text += f", about {left_s:.0f} s left" if left_s >= 1 else ""
            else:
                text += ", not converging yet"
        bar.note(text)

    return on_sweep


def _about(cells: int, n_actions: int, per_cell_s: float) -> str:
    """"; about N s …" for a large grid, "" for a small one."""
    if cells < ESTIMATE_MIN_CELLS:
        return ""
    return f"; about {max(1, round(cells * n_actions / 8 * per_cell_s))} s on a 2-core machine"


def plan(problem: Problem, settings: PlanSettings = PlanSettings(), *, progress=None) -> Plan:
    """Plan ``problem`` with ``settings`` (module docstring).

    Raises:
        InvalidParameterError: bad settings, a start or goal in an obstacle.
        UnreachableGoalError: for a cost objective, no sequence of flyable legs leads from the
            start to the goal, or no route at all fits the battery (the energy objective).
    """
    progress = progress or NullProgress()
    objective, wind, vehicle = settings.objective, problem.wind, problem.vehicle
    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    cells = wind.shape[0] * wind.shape[1]
    with progress.stage(
        f"Building the {objective.name} MDP ({wind.shape[0]} x {wind.shape[1]} cells"
        f"{_about(cells, 8, BUILD_S_PER_CELL)})"  # per airspeed: the energy objective builds several
    ):
        mdp = objective.build(wind, vehicle, problem.goal_cell, problem.blocked, problem.arrival)
    start = mdp.check_cell("start", problem.start_cell)
    if objective.is_cost:
        require_reachable(mdp, start, problem.start_wind_mps)
    timings["build"] = time.perf_counter() - t0
    with progress.stage(
        f"Solving ({objective.name} objective, {mdp.shape[0]} x {mdp.shape[1]} cells"
        f"{_about(cells, mdp.transitions.shape[1], SOLVE_S_PER_CELL)})"
    ) as bar:
        # a large grid's bar shows the sweeps: a slow solve is seen to progress
        watch = _sweep_note(bar, _UNITS.get(objective.name, ""), settings.tolerance) if cells >= ESTIMATE_MIN_CELLS else None
        solution = solve(
            mdp, settings.method, settings.backend, tolerance=settings.tolerance, max_iter=settings.max_iter,
            on_sweep=watch,
        )
    timings["solve"] = solution.solve_s
    t0 = time.perf_counter()
    if solution.values[start] <= mdp.value_floor:
        raise UnreachableGoalError(
            f"from the start {list(start)} no route to the goal {list(mdp.goal)} is worth flying: its expected "
            f"{objective.name} is at least the cost of failing ({-mdp.fail_value:.3g}); the wind or current is "
            "stronger than the vehicle on every way there — move the start or goal, or fly faster"
        )
    objective.check_solution(mdp, solution, start, vehicle)  # e.g. no route at all fits the battery
    path = most_likely_path(mdp, solution, start)
    timings["walk"] = time.perf_counter() - t0
    model = settings.wind_model
    straight = time_along_polyline(wind, vehicle, problem.straight_m, wind_model=model)
    route = route_timing = grid_timing = None
    if path.reached:
        t0 = time.perf_counter()
        with progress.stage("Refining the route" if settings.refine else "Evaluating the route"):
            centres = wind.cell_centre_m(path.cells)
            speeds = _leg_airspeeds(mdp, path, vehicle)
            grid_timing = timing_at_airspeeds(wind, vehicle, centres, speeds, wind_model=model)
            route = flown_route(
                wind, vehicle, centres, speeds, problem.start_m, problem.goal_m,
                cells=path.cells, blocked=mdp.blocked, no_fly=problem.no_fly,
                smooth=settings.smooth, refine=settings.refine, wind_model=model,
                arrival_radius_m=problem.arrival_radius_m,
            )
            route_timing = timing_at_airspeeds(wind, vehicle, route.points_m, route.leg_airspeeds_mps, wind_model=model)
        timings["route"] = time.perf_counter() - t0
    return Plan(problem, settings, mdp, solution, path, route, route_timing, grid_timing, straight, timings)

