"""Heading in the state over levels: states (level, cell, heading), turns limited, altitude chosen.

The two pieces are those of two dimensions, put together on the stacked level MDP of
:mod:`windpath.objectives.levels` (states (level, row, col), the level-change action last):

* **legs** at a level are the level MDP's legs (that level's wind, transitions and leg costs) from
  a (cell, heading) state, allowed only within the turn limit of :mod:`windpath.objectives.heading`
  (the same at every level: it depends on the cell size and the turn radius), with its turn cost —
  for the energy objective the induced power of the banked turn at that level's air density;
* **a level change** climbs or descends over the cell and keeps the heading, at the level MDP's
  cost (``LevelMDP.up_cost`` / ``down_cost``); the goal cell is reached at any level.

The state space is the stack's rows × 8 headings × columns.  Value iteration
(:func:`windpath.objectives.heading.iterate_heading_values`) takes the legs' Q from
:func:`~windpath.objectives.heading.heading_q_values` and the level change's from the values of
the same heading at the levels above and below
(:meth:`~windpath.mdp.levels.LevelMDP.vertical_rewards` with a heading axis), every sweep.

With turns unlimited and free, every heading's value is the level MDP's; with the same wind at
every level, the values at a level are the two-dimensional heading MDP's (tests/test_heading_levels.py).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from windpath.angles import N_DIRECTIONS
from windpath.errors import InvalidParameterError
from windpath.mdp.levels import LevelMDP
from windpath.objectives.heading import (
    HeadingMDP,
    HeadingSolution,
    check_heading_objective,
    heading_q_values,
    heading_reachable,
    heading_state_index,
    iterate_heading_values,
    max_turn_steps,
    turn_table,
)
from windpath.objectives.levels import level_vehicle
from windpath.solvers.levels import LevelSolution
from windpath.solvers.result import Solution
from windpath.vehicle.model import Vehicle

__all__ = [
    "HeadingInState",
    "HeadingLevelMDP",
    "HeadingLevelSolution",
    "build_heading_level_mdp",
    "heading_level_q_values",
    "heading_level_value_iteration",
]


@dataclass(frozen=True)
class HeadingInState:
    """How a plan over levels keeps the heading in the state.

    Attributes:
        max_turn_deg: the largest turn per cell, degrees in [45, 180] (capped by the turn radius;
            None: any turn).
        turn_cost_per_rad: the cost of turning in the objective's units per radian (s or Wh);
            None: the energy objective's banked-turn energy, nothing for time.
        start_heading: the heading the flight starts on, a direction index 0..7 (N..NW); None:
            the best one.
    """

    max_turn_deg: float | None = 90.0
    turn_cost_per_rad: float | None = None
    start_heading: int | None = None

    def __post_init__(self) -> None:
        if self.max_turn_deg is not None and not (45.0 <= float(self.max_turn_deg) <= 180.0):
            raise InvalidParameterError(f"max_turn_deg must lie in [45, 180] degrees or be None, got {self.max_turn_deg}")
        cost = self.turn_cost_per_rad
        if cost is not None and not (np.isfinite(cost) and cost >= 0):
            raise InvalidParameterError(f"turn_cost_per_rad must be a non-negative number or None, got {cost}")
        start = self.start_heading
        if start is not None and (isinstance(start, bool) or int(start) != start or not 0 <= start < N_DIRECTIONS):
            raise InvalidParameterError(f"start_heading must be a direction index 0..7 (N..NW) or None, got {start}")


@dataclass(frozen=True)
class HeadingLevelMDP:
    """The level stack with the heading in the state (module docstring).

    Attributes:
        levels: the stacked level MDP.
        heading: the heading MDP on ``levels.mdp``: its legs' turn limit and (rows, 8, A) turn
            costs; the level-change action is no leg (not allowed there; its Q comes from the values).
    """

    levels: LevelMDP
    heading: HeadingMDP

    def __post_init__(self) -> None:
        if self.heading.base is not self.levels.mdp:
            raise InvalidParameterError("the heading MDP must be built on the level stack's own GridMDP")
        if self.heading.allowed[:, self.levels.vertical_action].any():
            raise InvalidParameterError("the level-change action is not a leg: it must not be allowed in the turn table")

    @property
    def shape(self) -> tuple[int, int, int, int]:
        """(L, R, 8, C) of the state space."""
        rows, cols = self.levels.level_shape
        return self.levels.n_levels, rows, N_DIRECTIONS, cols

    def goal_cells(self) -> list[tuple[int, int]]:
        """The goal cell of every level, as stacked (row, col)."""
        gr, gc = self.levels.goal_cell
        return [(self.levels.stacked_row(lev, gr), gc) for lev in range(self.levels.n_levels)]


@dataclass(frozen=True)
class HeadingLevelSolution:
    """Values and policy over (level, row, heading, col) states.

    Attributes:
        values, policy: (L, R, 8, C); the policy's level-change action is ``A − 1``; −1 where none.
        vertical_choice: (L, R, 8, C) what the level change does there (``CLIMB``, ``DESCEND``, ...).
        stacked: the solution on the stack, (rows, 8, C).
        level_changes: whether level changes were offered (False: each level on its own).
    """

    values: np.ndarray
    policy: np.ndarray
    vertical_choice: np.ndarray
    stacked: HeadingSolution
    level_changes: bool = True

    @property
    def converged(self) -> bool:
        return self.stacked.converged

    def free_heading_values(self) -> np.ndarray:
        """(L, R, C) the value of each state with the best heading (a free heading there)."""
        return self.values.max(axis=2)

    def as_level_solution(self, level_mdp: LevelMDP, tolerance: float) -> LevelSolution:
        """The :class:`~windpath.solvers.levels.LevelSolution` of the best heading in every state
        (values, policy and level changes), for what reads a plan over levels."""
        best = np.argmax(self.values, axis=2)[:, :, None, :]

        def at_best(a: np.ndarray) -> np.ndarray:
            return np.take_along_axis(a, best, axis=2)[:, :, 0, :]

        values, policy = at_best(self.values), at_best(self.policy)
        stacked_values, stacked_policy = level_mdp.stacked(values, level_mdp.mdp.fail_value), level_mdp.stacked(policy, -1)
        s = self.stacked
        solution = Solution(
            values=stacked_values, policy=stacked_policy, iterations=s.iterations, residual=s.residual,
            converged=s.converged, tolerance=float(tolerance), solve_s=s.solve_s, method=s.method, backend="numpy",
        )
        return LevelSolution(
            values=values, policy=policy, vertical_choice=at_best(self.vertical_choice), solution=solution, solves=1,
            sweeps=s.iterations, converged=s.converged, solve_s=s.solve_s, stacked_values=stacked_values,
            stacked_policy=stacked_policy,
        )


def build_heading_level_mdp(
    level_mdp: LevelMDP,
    vehicle: Vehicle,
    cell_size_m: float,
    *,
    max_turn_deg: float | None = 90.0,
    turn_cost_per_rad: float | None = None,
) -> HeadingLevelMDP:
    """Add the heading to a time or energy ``level_mdp`` built for ``vehicle`` on cells of
    ``cell_size_m`` metres (module docstring; the turn limit and cost as in
    :func:`~windpath.objectives.heading.build_heading_mdp`, the cost at each level's altitude)."""
    base = level_mdp.mdp
    check_heading_objective(base)
    steps = max_turn_steps(cell_size_m, vehicle.min_turn_radius_m, max_turn_deg)
    legs = level_mdp.vertical_action
    tables = [turn_table(base, level_vehicle(vehicle, alt), steps, turn_cost_per_rad, legs) for alt in level_mdp.altitudes_m]
    rows = level_mdp.level_shape[0]
    per_level = np.stack([np.broadcast_to(costs, (rows, *costs.shape)) for _, costs in tables])  # (L, R, 8, A)
    heading = HeadingMDP(base=base, allowed=tables[0][0], turn_costs=level_mdp.stacked(per_level, 0.0), max_turn_steps=steps)
    return HeadingLevelMDP(levels=level_mdp, heading=heading)


def heading_level_q_values(mdp: HeadingLevelMDP, values: np.ndarray, level_changes: bool = True) -> np.ndarray:
    """Q (rows, 8, A, C) of the stacked (rows, 8, C) ``values``: the legs' within the turn limit,
    the level change's keeping the heading (−inf without ``level_changes``)."""
    q = heading_q_values(mdp.heading, values)
    if level_changes:
        best, _ = mdp.levels.vertical_rewards(values)
        q[:, :, mdp.levels.vertical_action, :] = mdp.levels.stacked(best, -np.inf)
    return q


def _level_change_edges(mdp: HeadingLevelMDP) -> tuple[np.ndarray, np.ndarray]:
    """(from, to) flat stacked state indices of every possible climb and descent, in every heading."""
    lm = mdp.levels
    free = ~lm.level_values(lm.mdp.blocked)
    src, dst = [], []
    for step, cost in ((1, lm.up_cost), (-1, lm.down_cost)):
        for lev in range(lm.n_levels):
            if not 0 <= lev + step < lm.n_levels:
                continue
            r, c = np.nonzero(np.isfinite(cost[lev]) & free[lev] & free[lev + step])
            h = np.arange(N_DIRECTIONS)[:, None]
            src.append(heading_state_index(mdp.heading, lm.stacked_row(lev, 0) + r, h, c).ravel())
            dst.append(heading_state_index(mdp.heading, lm.stacked_row(lev + step, 0) + r, h, c).ravel())
    return np.concatenate(src), np.concatenate(dst)


def heading_level_value_iteration(
    mdp: HeadingLevelMDP, *, level_changes: bool = True, tolerance: float = 1e-6, max_iter: int = 10_000
) -> HeadingLevelSolution:
    """Value iteration over (level, cell, heading) states (module docstring); ``level_changes``
    False solves each level on its own (the plan that holds its level).

    Raises:
        UnreachableGoalError: no state but the goal's can reach the goal.
    """
    goals = mdp.goal_cells()
    edges = _level_change_edges(mdp) if level_changes else None
    reach = heading_reachable(mdp.heading, goals, edges)
    stacked = iterate_heading_values(
        mdp.heading, lambda values: heading_level_q_values(mdp, values, level_changes), reach, goals,
        tolerance=tolerance, max_iter=max_iter, method="heading_level_value_iteration",
    )
    lm = mdp.levels
    _, choice = lm.vertical_rewards(stacked.values)
    return HeadingLevelSolution(
        values=lm.level_values(stacked.values).copy(),
        policy=lm.level_values(stacked.policy).copy(),
        vertical_choice=choice,
        stacked=stacked,
        level_changes=level_changes,
    )
