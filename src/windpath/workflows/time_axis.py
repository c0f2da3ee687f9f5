"""A mission planned through its forecast's time axis.

A wind file with several time steps is planned in one of two ways:

* **one step** — the flight fits between the departure and the next step (or the file has a
  single step): the plan step (:func:`~windpath.workflows.plan.plan`) in the wind of the step
  nearest the departure, as for any steady wind;
* **time-expanded** — the flight spans more than one step (judged by the one-step plan's
  flight time), the one-step plan finds no route, or a departure window is given: the
  time-expanded MDP (:func:`~windpath.solvers.time_expanded.solve_time_expanded`) is solved over
  the steps from the departure on, and its policy walked from the departure
  (:func:`~windpath.workflows.time_varying.timed_path`).  The walk's cells become the route
  flown as for any plan (shortcut and refined in the wind each cell has when the aircraft is
  near it, kept only when no slower through the forecast), and every flight of the plan (each
  route stage too) is timed through the forecast (:func:`~windpath.evaluation.forecast_timing.time_through_forecast`).

The time-expanded MDP minimises flight time at the cruise airspeed: it serves the time
objective; the paper and energy objectives plan in one step and say so when the flight spans
more.  A flight that outlasts the forecast flies the last step's wind and says so.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from windpath.errors import InvalidParameterError, UnreachableGoalError
from windpath.evaluation.forecast_timing import ForecastTiming, time_through_forecast
from windpath.inputs.forecast_steps import MissionForecast, epoch_s, iso_of_epoch
from windpath.inputs.mission import Mission
from windpath.mdp.reachability import cut_off_by_obstacles
from windpath.paths.route import ROUTE_STAGES, flown_route
from windpath.paths.smoothing import no_slower
from windpath.paths.walk import GridPath
from windpath.solvers import Solution
from windpath.solvers.time_expanded import min_leg_time_s, solve_time_expanded
from windpath.wind.field import WindField
from windpath.wind.forecast import WindForecast
from windpath.workflows.plan import Plan, PlanSettings, Problem, plan
from windpath.workflows.time_varying import best_departure, timed_path

__all__ = ["TimeAxisUse", "plan_through_time", "MAX_LEVEL_BYTES"]

#: most bytes the time-expanded values and policy may take (9 bytes a cell and level); a
#: longer horizon is cut there and the wind of its end held
MAX_LEVEL_BYTES = 2 << 30


@dataclass(frozen=True)
class TimeAxisUse:
    """How a mission's plan used the forecast's time axis.

    Attributes:
        planner: "time-expanded" (through the steps) or "one step".
        departure, arrival: ISO 8601 UTC times of leaving and arriving (None without times).
        times_used: ISO 8601 UTC time of every forecast step whose wind the plan used.
        departure_window: (earliest, latest) the departure was chosen from, or None.
        warnings: what the user should know about the plan's wind (empty when all is well).
    """

    planner: str
    departure: str | None
    arrival: str | None
    times_used: tuple[str, ...]
    departure_window: tuple[str, str] | None = None
    warnings: tuple[str, ...] = ()


def _duration(seconds: float) -> str:
    if seconds >= 3600:
        hours, minutes = divmod(round(seconds / 60), 60)
        return f"{hours} h {minutes:02d} min"
    return f"{round(seconds / 60)} min" if seconds >= 60 else f"{seconds:.0f} s"


def _held_warning(flight: ForecastTiming, times: tuple[str, ...]) -> list[str]:
    if flight.held_s <= 0:
        return []
    return [
        f"the flight ends at {iso_of_epoch(flight.arrival_s)}, after the forecast's last step {times[-1]}: "
        f"the wind of {times[-1]} is held for its last {_duration(flight.held_s)}"
    ]


def _as_flown_wind(forecast: WindForecast, points_m: np.ndarray, times_s: np.ndarray) -> WindField:
    """The wind each cell has when the aircraft is nearest it (the time of the nearest path vertex)."""
    first = forecast.fields[0]
    if len(forecast.fields) == 1:
        return first
    rows, cols = first.shape
    rr, cc = np.meshgrid(np.arange(rows), np.arange(cols), indexing="ij")
    centres = first.cell_centre_m(np.stack([rr.ravel(), cc.ravel()], axis=1))
    _, nearest = cKDTree(points_m).query(centres)
    t = np.asarray(times_s, float)[nearest].reshape(rows, cols)
    steps = forecast.times_s
    i = np.clip(np.searchsorted(steps, t, side="right") - 1, 0, len(steps) - 2)
    w = np.clip((t - steps[i]) / (steps[i + 1] - steps[i]), 0.0, 1.0)

    def mix(name: str) -> np.ndarray:
        stack = np.stack([getattr(f, name) for f in forecast.fields])
        a = np.take_along_axis(stack, i[None], axis=0)[0]
        b = np.take_along_axis(stack, (i + 1)[None], axis=0)[0]
        return (1.0 - w) * a + w * b

    return WindField(
        mix("u_mps"), mix("v_mps"), mix("sigma_speed_mps"), mix("sigma_direction_deg"),
        cell_size_m=first.cell_size_m, origin_x_m=first.origin_x_m, origin_y_m=first.origin_y_m,
    )


def _one_step(result: Plan, mission: Mission, departure_s: float | None, notes: list[str]) -> Plan:
    """The one-step plan with what it used of the time axis (the step nearest the departure)."""
    result = result.require_reached()
    used = () if mission.wind_time_used is None else (mission.wind_time_used,)
    warnings = list(notes)
    arrival = None
    if departure_s is not None:
        arrival = iso_of_epoch(departure_s + result.time_s)
        steps = mission.forecast
        last_s = None if steps is None else float(steps.times_s[-1])
        if last_s is not None and departure_s + result.time_s > last_s:
            flight = ForecastTiming(result.route_timing, departure_s, departure_s + result.time_s, (), 0.0)
            flight = dataclasses.replace(flight, held_s=departure_s + result.time_s - last_s)
            warnings += _held_warning(flight, steps.times)
    departure = None if departure_s is None else iso_of_epoch(departure_s)
    return dataclasses.replace(
        result, time_axis=TimeAxisUse("one step", departure, arrival, used, None, tuple(warnings))
    )


def _horizon_end(
    forecast: WindForecast, start_s: float, end_s: float, airspeed_mps: float, cells: int
) -> tuple[float, list[str]]:
    """The end of the time-expanded horizon: ``end_s``, or earlier where the levels would not fit
    :data:`MAX_LEVEL_BYTES`."""
    dt = min_leg_time_s(forecast, airspeed_mps)
    max_levels = max(2, MAX_LEVEL_BYTES // (9 * cells))
    end = min(end_s, start_s + dt * (max_levels - 1))
    if end < end_s:
        return end, [
            f"the plan looks ahead to {iso_of_epoch(end)} only (the levels of a longer horizon would not fit "
            f"in memory): the wind of that time is held after it; use larger cells to look further"
        ]
    return end, []


def _flight(steps: MissionForecast, vehicle, points_m, leave: float, expected_s: float, model: str) -> ForecastTiming:
    """The flight along ``points_m`` through every step it meets (read as far as it needs)."""
    reach = leave + 1.5 * expected_s
    while True:
        forecast, _ = steps.until(reach)
        flight = time_through_forecast(forecast, vehicle, points_m, leave, wind_model=model)
        if flight.arrival_s <= forecast.end_s or forecast.end_s >= steps.times_s[-1] or not flight.timing.feasible:
            return flight
        reach = leave + 2.0 * (flight.arrival_s - leave)


def _time_expanded(
    mission: Mission, problem: Problem, settings: PlanSettings, steps: MissionForecast,
    departure_s: float, first: Plan | None, progress,
) -> Plan:
    vehicle = problem.vehicle
    window_s = None if mission.departure_window is None else tuple(epoch_s(t) for t in mission.departure_window)
    start_s = window_s[0] if window_s is not None else departure_s
    # look ahead three times the first step's flight (and a step more): the wind of the
    # horizon's end is held after it, and every flight is timed through the whole forecast
    end_s = float(steps.times_s[-1])
    if first is not None and first.reached:
        gap = float(np.max(np.diff(steps.times_s)))
        end_s = min(end_s, (window_s[1] if window_s is not None else start_s) + 3.0 * first.time_s + gap)
    forecast, no_data = steps.until(end_s)
    blocked = np.zeros(forecast.shape, bool) if problem.blocked is None else problem.blocked
    blocked = blocked | no_data
    end_s, warnings = _horizon_end(forecast, start_s, min(end_s, forecast.end_s), vehicle.airspeed_mps, blocked.size)
    rows, cols = forecast.shape
    t0 = time.perf_counter()
    with progress.stage(f"Solving through {len(forecast.fields)} forecast steps ({rows} x {cols} cells)"):
        solution = solve_time_expanded(
            forecast, vehicle, problem.goal_cell, start_s=start_s, end_s=max(end_s, start_s),
            allow_wait=False, blocked=blocked, tolerance=settings.tolerance, arrival=problem.arrival,
        )
    solve_s = time.perf_counter() - t0
    leave = best_departure(solution, problem.start_cell, window_s) if window_s is not None else start_s
    t0 = time.perf_counter()
    walk = timed_path(solution, forecast, problem.start_cell, leave)
    if not walk.reached:
        raise UnreachableGoalError(
            f"the time objective's plan through the forecast from the start {list(problem.start_cell)} "
            f"leaving at {iso_of_epoch(leave)} does not reach the goal {list(problem.goal_cell)}: its path "
            f"{walk.reason} at cell {walk.cells[-1].tolist()}; move the start or goal, or choose another departure"
        )
    walk_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    wind0 = forecast.fields[0]
    centres = wind0.cell_centre_m(walk.cells)
    speeds = np.full(len(centres) - 1, vehicle.airspeed_mps)
    model = settings.wind_model
    with progress.stage("Refining the route" if settings.refine else "Evaluating the route"):
        route = flown_route(
            _as_flown_wind(forecast, centres, walk.times_s), vehicle, centres, speeds, problem.start_m, problem.goal_m,
            cells=walk.cells, blocked=blocked, no_fly=problem.no_fly,
            smooth=settings.smooth, refine=settings.refine, wind_model=model,
            arrival_radius_m=problem.arrival_radius_m,
        )
        expected = walk.arrival_s - leave
        # each stage timed again through the forecast; the stage flown must stay no slower than the grid's
        flights = {name: _flight(steps, vehicle, points, leave, expected, model) for name, points in route.stages.items()}
        flight = flights[route.stage]
        if not no_slower(flight.timing.time_s, flights["grid"].timing.time_s):
            # the latest stage before it that holds through the forecast (the grid's, at worst)
            held = next(
                name for name in reversed(ROUTE_STAGES[: ROUTE_STAGES.index(route.stage)])
                if name in flights and no_slower(flights[name].timing.time_s, flights["grid"].timing.time_s)
            )
            notes = (*route.notes, f"the {route.stage} route was slower through the forecast; the {held} route is flown")
            points = route.stages[held]
            route = dataclasses.replace(
                route, points_m=points, leg_airspeeds_mps=np.full(len(points) - 1, vehicle.airspeed_mps), stage=held,
                notes=notes,
            )
            flight = flights[held]
        route = dataclasses.replace(route, stage_times_s={name: f.timing.time_s for name, f in flights.items()})
        grid_flight = _flight(steps, vehicle, centres, leave, expected, model)
        straight = _flight(steps, vehicle, problem.straight_m, leave, expected, model)
    route_s = time.perf_counter() - t0
    j = min(int(round((leave - solution.level_times_s[0]) / solution.dt_s)), len(solution.level_times_s) - 1)
    if first is not None:
        mdp = first.mdp
    else:
        mdp = settings.objective.build(forecast.at(leave), vehicle, problem.goal_cell, blocked, problem.arrival)
    result = Plan(
        problem=problem,
        settings=settings,
        mdp=mdp,
        solution=Solution(
            values=solution.values[j].copy(), policy=solution.policy[j].astype(np.int64),
            iterations=len(solution.level_times_s), residual=0.0, converged=True,
            tolerance=settings.tolerance, solve_s=solution.solve_s, method="time_expanded", backend="numba",
        ),
        path=GridPath(walk.cells, True, "goal", walk.actions),
        route=route,
        route_timing=flight.timing,
        grid_timing=grid_flight.timing,
        straight_line_timing=straight.timing,
        timings_s={"build": 0.0, "solve": solve_s, "walk": walk_s, "route": route_s},
    )
    warnings += _held_warning(flight, steps.times)
    use = TimeAxisUse(
        planner="time-expanded",
        departure=iso_of_epoch(leave),
        arrival=iso_of_epoch(flight.arrival_s),
        times_used=tuple(steps.times[k] for k in flight.steps_used),
        departure_window=mission.departure_window,
        warnings=tuple(warnings),
    )
    return dataclasses.replace(result, time_axis=use).require_reached()


def plan_through_time(mission: Mission, problem: Problem, settings: PlanSettings, *, progress) -> Plan:
    """Plan ``problem`` (the mission's) through the mission's forecast steps (module docstring).

    Raises:
        InvalidParameterError: a departure window with an objective other than time.
        UnreachableGoalError: no route reaches the goal, or the battery cannot hold it.
    """
    steps = mission.forecast
    objective = settings.objective.name
    if mission.departure_window is not None and objective != "time":
        raise InvalidParameterError(
            f'[mission] departure_window chooses the departure with the least flight time: it needs objective = "time", '
            f"not {objective!r}"
        )
    departure = mission.departure or mission.wind_time_used
    departure_s = None if departure is None else epoch_s(departure)
    if steps is None or departure_s is None:
        return _one_step(plan(problem, settings, progress=progress), mission, departure_s, [])
    through = objective == "time"
    first: Plan | None = None
    failure: UnreachableGoalError | None = None
    try:  # the plan in the step nearest the departure (the earliest one of a window)
        first = plan(problem, settings, progress=progress)
    except UnreachableGoalError as err:
        if not through:
            raise
        failure = err
    if mission.departure_window is None and first is not None and first.reached:
        later = steps.times_s[steps.times_s > departure_s]
        spans = bool(later.size) and float(later[0]) < departure_s + first.time_s
        if not spans:
            return _one_step(first, mission, departure_s, [])
        if not through:
            note = (
                f"the {objective} objective plans in the wind of one forecast step ({mission.wind_time_used}) but the "
                f"flight spans the steps to {iso_of_epoch(departure_s + first.time_s)}: objective = \"time\" plans "
                "through them"
            )
            return _one_step(first, mission, departure_s, [note])
    elif not through:
        return _one_step(first, mission, departure_s, [])
    blocked = problem.blocked
    if failure is not None and blocked is not None and cut_off_by_obstacles(blocked, problem.start_cell, problem.arrival):
        raise failure  # walled off whatever the wind: no later step can open a way
    try:
        return _time_expanded(mission, problem, settings, steps, departure_s, first, progress)
    except UnreachableGoalError:
        if failure is not None:  # no way in the first step either: its reason is the clearer one
            raise failure from None
        raise
