"""Plans through a time-varying wind: the path, its clock, and the best departure time.

The walk starts at (start, departure time), takes the policy of the level at or just before the
current clock time, moves to the neighbour the action most likely enters and advances the clock by
that leg's time in the wind of that moment (or by Δt for a loiter step), until the goal.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from windpath.angles import NEIGHBOUR_OFFSETS
from windpath.errors import InvalidParameterError, UnreachableGoalError
from windpath.mdp.time_slices import track_slice
from windpath.solvers.time_expanded import (
    WAIT_ACTION,
    TimeExpandedSolution,
    solve_time_expanded,
)
from windpath.vehicle.model import Vehicle
from windpath.wind.forecast import WindForecast

__all__ = ["TimedPath", "plan_time_varying", "timed_path", "best_departure"]


@dataclass(frozen=True)
class TimedPath:
    """A path with its clock.

    Attributes:
        cells: (n, 2) [row, col]; a loiter step repeats the cell.
        times_s: (n,) clock time on reaching each entry (times_s[0] = departure).
        actions: (n − 1,) heading action 0..7 or ``WAIT_ACTION`` (8).
        reached: whether the walk reached the goal; reason: why it stopped.
        departure_s, arrival_s: first and last clock times; flight_time_s their difference.
        expected_flight_time_s: the planner's expected time from the start at departure (−V).
        wait_s: time spent loitering.
    """

    cells: np.ndarray
    times_s: np.ndarray
    actions: np.ndarray
    reached: bool
    reason: str
    departure_s: float
    arrival_s: float
    flight_time_s: float
    expected_flight_time_s: float
    wait_s: float


def _cell_slice(forecast: WindForecast, time_s: float, cell, airspeed_mps: float, spread: float):
    """Masses (8 actions, 8 neighbours) and leg times (8,) of one cell at ``time_s``.

    Computed on the 3 x 3 window around the cell (clipped to the grid), which holds every
    neighbour the cell's legs reach, so the numbers equal those of the full slice.
    """
    rows, cols = forecast.shape
    r0, r1 = max(cell[0] - 1, 0), min(cell[0] + 2, rows)
    c0, c1 = max(cell[1] - 1, 0), min(cell[1] + 2, cols)
    wind = forecast.at(time_s)
    window = type(wind)(
        wind.u_mps[r0:r1, c0:c1], wind.v_mps[r0:r1, c0:c1], cell_size_m=wind.cell_size_m
    )
    p, tau = track_slice(window, airspeed_mps, spread)
    r, c = cell[0] - r0, cell[1] - c0
    return p[r, :, :, c], tau[r, :, c]


def timed_path(
    solution: TimeExpandedSolution, forecast: WindForecast, start, departure_s: float, *, max_steps: int | None = None
) -> TimedPath:
    """Walk the time-expanded policy from ``start`` leaving at ``departure_s``."""
    rows, cols = forecast.shape
    start = (int(start[0]), int(start[1]))
    if not (0 <= start[0] < rows and 0 <= start[1] < cols) or solution.blocked[start]:
        raise InvalidParameterError(f"start [row, col] = {list(start)} is off the {rows} x {cols} grid or blocked")
    t0 = float(solution.level_times_s[0])
    if departure_s < t0:
        raise InvalidParameterError(f"departure {departure_s} s is before the planning horizon starts ({t0} s)")
    n_levels = len(solution.level_times_s)
    max_steps = 4 * rows * cols + n_levels if max_steps is None else int(max_steps)
    cell, clock = start, float(departure_s)
    cells, times, actions = [cell], [clock], []
    reason = "goal" if solution.arrived(cell) else ""
    wait = 0.0
    while not reason:
        if len(actions) >= max_steps:
            reason = "policy cycles"
            break
        j = min(int(math.floor((clock - t0) / solution.dt_s + 1e-9)), n_levels - 1)
        a = int(solution.policy[j, cell[0], cell[1]])
        if a < 0:
            reason = "no available action"
            break
        if a == WAIT_ACTION:
            clock += solution.dt_s
            wait += solution.dt_s
            nxt = cell
        else:
            p, tau = _cell_slice(forecast, clock, cell, solution.airspeed_mps, solution.spread)
            k = int(np.argmax(p[a]))
            clock += float(tau[k])
            nxt = (cell[0] + int(NEIGHBOUR_OFFSETS[k, 0]), cell[1] + int(NEIGHBOUR_OFFSETS[k, 1]))
            if not (0 <= nxt[0] < rows and 0 <= nxt[1] < cols):
                actions.append(a)
                reason = "left the grid"
                break
            if solution.blocked[nxt]:
                actions.append(a)
                reason = "entered an obstacle"
                break
        actions.append(a)
        cells.append(nxt)
        times.append(clock)
        cell = nxt
        if solution.arrived(cell):
            reason = "goal"
    return TimedPath(
        cells=np.array(cells, dtype=np.int64).reshape(-1, 2),
        times_s=np.array(times),
        actions=np.array(actions, dtype=np.int64),
        reached=reason == "goal",
        reason=reason,
        departure_s=float(departure_s),
        arrival_s=float(times[-1]),
        flight_time_s=float(times[-1] - departure_s),
        expected_flight_time_s=-solution.value_at(start, departure_s),
        wait_s=wait,
    )


def best_departure(solution: TimeExpandedSolution, start, window_s: tuple[float, float]) -> float:
    """The level time in ``window_s`` = (earliest, latest) with the shortest expected flight time.

    Waiting on the ground costs nothing, so this minimises time in the air (energy), not arrival.
    """
    lo, hi = (float(w) for w in window_s)
    times = solution.level_times_s
    in_window = (times >= lo - 1e-9) & (times <= hi + 1e-9)
    if hi < lo or not np.any(in_window):
        raise InvalidParameterError(
            f"departure window [{lo}, {hi}] s holds no planning level (levels {times[0]:.0f}..{times[-1]:.0f} s)"
        )
    v = solution.values[:, start[0], start[1]]
    candidates = np.flatnonzero(in_window)
    return float(times[candidates[np.argmax(v[candidates])]])


def plan_time_varying(
    winds,
    vehicle: Vehicle,
    start,
    goal,
    *,
    times_s=None,
    departure_s: float | None = None,
    departure_window_s: tuple[float, float] | None = None,
    allow_wait: bool = True,
    spread: float = 0.0,
    dt_s: float | None = None,
    end_s: float | None = None,
    fail_cost_s: float | None = None,
    blocked: np.ndarray | None = None,
) -> tuple[TimedPath, TimeExpandedSolution]:
    """Plan from ``start`` to ``goal`` through a time-varying wind.

    Args:
        winds: a :class:`WindForecast`, or a sequence of WindFields with ``times_s``.
        departure_s: leave at this time (default: the forecast's first time).
        departure_window_s: (earliest, latest): choose the departure with the shortest expected
            flight time instead (see :func:`best_departure`).
        allow_wait, spread, dt_s, end_s, fail_cost_s, blocked: see :func:`solve_time_expanded`.

    Raises:
        UnreachableGoalError: the walk from the chosen departure does not reach the goal.
    """
    forecast = WindForecast.of(winds, times_s)
    if departure_s is not None and departure_window_s is not None:
        raise InvalidParameterError("give departure_s or departure_window_s, not both")
    first = forecast.start_s
    if departure_window_s is not None:
        first = min(first, float(departure_window_s[0]))
    elif departure_s is not None:
        first = min(first, float(departure_s))
    horizon_end = forecast.end_s if end_s is None else float(end_s)
    solution = solve_time_expanded(
        forecast, vehicle, goal, start_s=first, end_s=horizon_end, dt_s=dt_s, spread=spread,
        allow_wait=allow_wait, fail_cost_s=fail_cost_s, blocked=blocked,
    )
    if departure_window_s is not None:
        leave = best_departure(solution, start, departure_window_s)
    else:
        leave = first if departure_s is None else float(departure_s)
    path = timed_path(solution, forecast, start, leave)
    if not path.reached:
        raise UnreachableGoalError(
            f"the plan from {list(start)} leaving at {leave:.0f} s does not reach the goal {list(goal)}: {path.reason}"
        )
    return path, solution
