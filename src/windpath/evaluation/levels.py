"""Monte-Carlo flights of a policy over levels, in the MDP's own stochastic model.

Each flight starts in a state and follows a policy: a horizontal action enters a neighbour drawn
from its transition masses and costs its expected leg cost; a level change costs its climb or
descent.  A flight ends at the goal (any level), or fails — off the grid, into an obstacle, with
no action, or after ``max_steps`` — at the fail cost.  The mean over flights estimates the
policy's expected cost, whatever policy it is (the three-dimensional optimum, or a single-level
plan flown after climbing to its level), so policies can be compared on the same model.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from windpath.angles import NEIGHBOUR_OFFSETS
from windpath.errors import InvalidParameterError
from windpath.mdp.levels import ARRIVE, CLIMB, DESCEND, LevelMDP

__all__ = ["LevelFlights", "simulate_level_policy"]


@dataclass(frozen=True)
class LevelFlights:
    """Costs of simulated flights.

    Attributes:
        costs: (n,) cost of each flight (seconds or Wh; the fail cost for a failed one).
        reached: (n,) bool, whether each reached the goal.
    """

    costs: np.ndarray
    reached: np.ndarray

    @property
    def mean(self) -> float:
        return float(np.mean(self.costs))

    @property
    def standard_error(self) -> float:
        return float(np.std(self.costs, ddof=1) / np.sqrt(len(self.costs))) if len(self.costs) > 1 else 0.0


def simulate_level_policy(
    level_mdp: LevelMDP,
    policy: np.ndarray,
    vertical_choice: np.ndarray,
    start_level: int,
    start_cell,
    rng: np.random.Generator,
    n_flights: int = 1000,
    *,
    max_steps: int | None = None,
) -> LevelFlights:
    """Fly ``policy`` ((L, R, C) actions; ``A − 1`` changes level as ``vertical_choice`` says)
    ``n_flights`` times from (start_level, start_cell) (module docstring)."""
    if int(n_flights) != n_flights or n_flights < 1:
        raise InvalidParameterError(f"n_flights must be a positive integer, got {n_flights}")
    L = level_mdp.n_levels
    rows, cols = level_mdp.level_shape
    mdp = level_mdp.mdp
    vertical = level_mdp.vertical_action
    max_steps = 4 * L * rows * cols if max_steps is None else int(max_steps)
    n = int(n_flights)
    lev = np.full(n, int(start_level))
    row = np.full(n, int(start_cell[0]))
    col = np.full(n, int(start_cell[1]))
    cost = np.zeros(n)
    done = np.zeros(n, bool)
    reached = np.zeros(n, bool)
    fail = -mdp.fail_value
    goal = level_mdp.goal_cell
    for _ in range(max_steps):
        at_goal = ~done & (row == goal[0]) & (col == goal[1])
        reached |= at_goal
        done |= at_goal
        live = np.flatnonzero(~done)
        if live.size == 0:
            break
        lv, r, c = lev[live], row[live], col[live]
        a = policy[lv, r, c]
        srow = lv * (rows + 1) + r
        # level changes
        is_v = a == vertical
        move = np.where(is_v, vertical_choice[lv, r, c], 0)
        up = is_v & (move == CLIMB)
        down = is_v & (move == DESCEND)
        cost[live[up]] += level_mdp.up_cost[lv[up], r[up], c[up]]
        cost[live[down]] += level_mdp.down_cost[lv[down], r[down], c[down]]
        arrive = is_v & (move == ARRIVE)
        reached[live[arrive]] = True
        done[live[arrive]] = True
        lev[live[up]] += 1
        lev[live[down]] -= 1
        stuck = (a < 0) | (is_v & ~(up | down | arrive))
        # horizontal legs
        h = ~is_v & (a >= 0)
        if np.any(h):
            idx = np.flatnonzero(h)
            masses = mdp.transitions[srow[idx], a[idx], :, c[idx]].astype(np.float64)
            cum = np.cumsum(masses, axis=1)
            draw = rng.random(idx.size) * cum[:, -1]
            k = np.minimum((cum < draw[:, None]).sum(axis=1), 7)
            cost[live[idx]] += -mdp.rewards[srow[idx], a[idx], c[idx]]
            row[live[idx]] = r[idx] + NEIGHBOUR_OFFSETS[k, 0]
            col[live[idx]] = c[idx] + NEIGHBOUR_OFFSETS[k, 1]
        out = (row < 0) | (row >= rows) | (col < 0) | (col >= cols)
        inside = ~out
        blocked = np.zeros(n, bool)
        blocked[inside] = mdp.blocked[lev[inside] * (rows + 1) + row[inside], col[inside]]
        failed = np.zeros(n, bool)
        failed[live[stuck]] = True
        failed |= ~done & (out | blocked)
        cost[failed] += fail
        done |= failed
    cost[~done] += fail
    return LevelFlights(costs=cost, reached=reached)
