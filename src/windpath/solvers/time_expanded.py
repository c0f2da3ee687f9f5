"""The time-expanded MDP, solved by backward induction over the horizon.

State = (cell, time level t_j = t_0 + j·Δt).  Taking action a in cell s at t_j enters neighbour k
with probability P_k(s, a; W(t_j)) and moves the clock to t_j + τ_k(s; W(t_j)), the leg time in
the wind of the time the aircraft is there.  The value at a clock time between two levels is
interpolated linearly between them:

    V(s, t_j) = max_a Σ_k P_k · [ −τ_k + V(n_k, t_j + τ_k) ],     (optionally) −Δt + V(s, t_{j+1})

the second term being "loiter for Δt" (wait in the air for the wind to change).  V is minus the
time still to fly, so the arrival time from (s, t) is t − V(s, t).  Every leg takes at least
h / (V_air + W_max) seconds, so with Δt no larger than that, t_j + τ_k lies beyond t_{j+1} and the
update of level j reads only levels already computed: one pass from the last level backwards
solves it exactly (no iteration).  After the last forecast step the wind holds, and the values
are those of the steady MDP in the last field (solved by Gauss-Seidel).

Memory: the transition masses of one slice only are held at a time (they are rebuilt from the
interpolated wind at each level); values (float64) and policy (int8) are kept for every level,
L × rows × cols × 9 bytes.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from windpath.angles import NEIGHBOUR_OFFSETS
from windpath.errors import InvalidParameterError, UnreachableGoalError
from windpath.mdp.time_slices import check_spread, slice_mdp, track_slice
from windpath.solvers.gauss_seidel import gauss_seidel
from windpath.vehicle.model import Vehicle
from windpath.wind.forecast import WindForecast

__all__ = ["TimeExpandedSolution", "solve_time_expanded", "WAIT_ACTION", "min_leg_time_s"]

_D_ROW = NEIGHBOUR_OFFSETS[:, 0].copy()
_D_COL = NEIGHBOUR_OFFSETS[:, 1].copy()
#: policy code of "loiter one time step in this cell"
WAIT_ACTION = 8


@dataclass(frozen=True)
class TimeExpandedSolution:
    """Values and policy of every (time level, cell).

    Attributes:
        level_times_s: (L,) clock time of each level, seconds.
        values: (L, rows, cols) float64, minus the expected time still to fly (loiter included).
        policy: (L, rows, cols) int8: heading action 0..7, ``WAIT_ACTION`` (8), or −1 (terminal / none).
        steady_values: (rows, cols) values after the last level (last forecast field held).
        dt_s: Δt between levels.
        goal, blocked, fail_value, arrival: as the slice MDPs (``arrival``: (rows, cols) bool cells
            that count as arrived, the goal's among them).
        airspeed_mps, spread, allow_wait: the model's settings.
        solve_s: wall-clock seconds of the backward pass.
    """

    level_times_s: np.ndarray
    values: np.ndarray
    policy: np.ndarray
    steady_values: np.ndarray
    dt_s: float
    goal: tuple[int, int]
    blocked: np.ndarray
    fail_value: float
    airspeed_mps: float
    spread: float
    allow_wait: bool
    solve_s: float
    arrival: np.ndarray

    def arrived(self, cell) -> bool:
        """True when ``cell`` (row, col) counts as arrived."""
        return bool(self.arrival[int(cell[0]), int(cell[1])])

    def value_at(self, cell, time_s: float) -> float:
        """V(cell, time_s), linear in time between levels (the steady value past the last)."""
        x = (time_s - self.level_times_s[0]) / self.dt_s
        n_levels = len(self.level_times_s)
        if x < 0:
            raise InvalidParameterError(f"time {time_s} s is before the first level {self.level_times_s[0]} s")
        j = int(math.floor(x))
        if j >= n_levels - 1:
            return float(self.steady_values[cell[0], cell[1]])
        f = x - j
        return float((1 - f) * self.values[j, cell[0], cell[1]] + f * self.values[j + 1, cell[0], cell[1]])


def min_leg_time_s(forecast: WindForecast, airspeed_mps: float) -> float:
    """A lower bound on every leg time: the shortest leg h at the fastest ground speed V + W_max."""
    return forecast.cell_size_m / (airspeed_mps + forecast.max_speed_mps)


@njit(parallel=True, cache=True)
def _backward_level(j, transitions, leg_times, values, steady, dt, fixed, blocked, arrival,
                    goal_value, fail_value, allow_wait, policy):
    """Fill values[j] and policy[j] from the later levels (and ``steady`` past the last)."""
    n_levels, rows, cols = values.shape
    n_actions = transitions.shape[1]
    for r in prange(rows):
        for c in range(cols):
            if fixed[r, c]:
                values[j, r, c] = goal_value if arrival[r, c] else fail_value
                policy[j, r, c] = -1
                continue
            best = -np.inf
            best_a = -1
            for a in range(n_actions):
                q = 0.0
                mass = 0.0
                for k in range(8):
                    p = transitions[r, a, k, c]
                    if p <= 0.0:
                        continue
                    mass += p
                    tau = leg_times[r, k, c]
                    nr = r + _D_ROW[k]
                    nc = c + _D_COL[k]
                    if nr < 0 or nr >= rows or nc < 0 or nc >= cols or blocked[nr, nc]:
                        v = fail_value
                    elif arrival[nr, nc]:
                        v = goal_value
                    else:
                        x = j + tau / dt
                        jj = int(math.floor(x))
                        if jj >= n_levels - 1:
                            v = steady[nr, nc]
                        else:
                            f = x - jj
                            v = (1.0 - f) * values[jj, nr, nc] + f * values[jj + 1, nr, nc]
                    q += p * (v - tau)
                if mass > 0.0 and q > best:
                    best = q
                    best_a = a
            if allow_wait:
                q = values[j + 1, r, c] - dt
                if q > best:
                    best = q
                    best_a = 8
            if best_a < 0:
                values[j, r, c] = fail_value
            else:
                values[j, r, c] = best
            policy[j, r, c] = best_a


def solve_time_expanded(
    forecast: WindForecast,
    vehicle: Vehicle,
    goal,
    *,
    start_s: float | None = None,
    end_s: float | None = None,
    dt_s: float | None = None,
    spread: float = 0.0,
    allow_wait: bool = True,
    fail_cost_s: float | None = None,
    blocked: np.ndarray | None = None,
    tolerance: float = 1e-6,
    arrival: np.ndarray | None = None,
) -> TimeExpandedSolution:
    """Backward induction over levels t_0 = ``start_s`` … ``end_s`` (default: the forecast's span).

    Args:
        forecast: the time-varying wind.
        vehicle: its airspeed is flown on every leg.
        goal: (row, col).
        dt_s: level spacing; default and maximum :func:`min_leg_time_s` (so the pass is explicit).
        spread: probability of entering one of the two neighbours beside the intended one.
        allow_wait: offer "loiter Δt in this cell" as an action.
        fail_cost_s: seconds charged for leaving the grid / entering an obstacle; default
            2 × cells × the slowest flyable leg of the forecast steps.
        tolerance: for the steady solve after the last level.
        arrival: (rows, cols) bool cells that count as arrived besides the goal's, or None.
    """
    spread = check_spread(spread)
    rows, cols = forecast.shape
    t0 = forecast.start_s if start_s is None else float(start_s)
    t1 = forecast.end_s if end_s is None else float(end_s)
    if not (math.isfinite(t0) and math.isfinite(t1)) or t1 < t0:
        raise InvalidParameterError(f"the horizon must run forward: start_s {t0} s, end_s {t1} s")
    bound = min_leg_time_s(forecast, vehicle.airspeed_mps)
    dt = bound if dt_s is None else float(dt_s)
    if not (math.isfinite(dt) and 0 < dt <= bound * (1 + 1e-12)):
        raise InvalidParameterError(
            f"dt_s must be positive and at most the shortest possible leg, {bound:.3f} s "
            f"(cell {forecast.cell_size_m} m at airspeed + max wind), got {dt_s}"
        )
    n_levels = int(math.ceil((t1 - t0) / dt - 1e-9)) + 1
    n_levels = max(n_levels, 2)
    level_times = t0 + dt * np.arange(n_levels)
    blocked_arr = np.zeros((rows, cols), bool) if blocked is None else np.asarray(blocked, bool)
    goal = (int(goal[0]), int(goal[1]))

    last_p, last_tau = track_slice(forecast.at(level_times[-1]), vehicle.airspeed_mps, spread)
    if fail_cost_s is None:
        slowest = max(
            float(np.max(t[np.isfinite(t)], initial=0.0))
            for t in (track_slice(f, vehicle.airspeed_mps, 0.0)[1] for f in forecast.fields)
        )
        fail_cost_s = 2.0 * rows * cols * max(slowest, dt)
    fail_value = -float(fail_cost_s)
    steady_mdp = slice_mdp(last_p, last_tau, goal, fail_value, blocked_arr, arrival)  # validates goal, blocked
    started = time.perf_counter()
    steady_solution = gauss_seidel(steady_mdp, tolerance=tolerance)
    steady = steady_solution.values
    values = np.empty((n_levels, rows, cols))
    policy = np.full((n_levels, rows, cols), -1, dtype=np.int8)
    values[-1] = steady
    fixed = steady_mdp.terminal_mask()
    for j in range(n_levels - 2, -1, -1):
        p, tau = track_slice(forecast.at(level_times[j]), vehicle.airspeed_mps, spread)
        _backward_level(j, p, tau, values, steady, dt, fixed, blocked_arr, steady_mdp.arrival, 0.0,
                        fail_value, bool(allow_wait), policy)
    policy[-1] = steady_solution.policy.astype(np.int8)  # the last level acts as in the steady MDP
    if not np.any(values[:, ~fixed] > fail_value):
        raise UnreachableGoalError(
            f"no cell reaches the goal {list(goal)} at airspeed {vehicle.airspeed_mps} m/s in any forecast step"
        )
    return TimeExpandedSolution(
        level_times_s=level_times,
        values=values,
        policy=policy,
        steady_values=steady,
        dt_s=dt,
        goal=goal,
        blocked=blocked_arr,
        fail_value=fail_value,
        airspeed_mps=vehicle.airspeed_mps,
        spread=spread,
        allow_wait=bool(allow_wait),
        solve_s=time.perf_counter() - started,
        arrival=steady_mdp.arrival,
    )
