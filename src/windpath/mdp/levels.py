"""Levels as states: a three-dimensional MDP written as one stacked :class:`~windpath.mdp.grid.GridMDP`.

A state is (level, row, col).  The levels' grids are stacked along the row axis, level ``l``
occupying rows ``l·(R + 1) … l·(R + 1) + R − 1``, with one blocked row between neighbouring levels,
so a horizontal leg off a level's edge ends the flight exactly as a leg off the grid does, and the
stencil kernels, the shortest-path start and every solver run on the stack unchanged.

Changing level is one more action, the last (``A − 1``), with no transition mass: its value is its
reward alone, ``max(−c_up + V(l + 1), −c_down + V(l − 1))`` for the values ``V`` of the levels
above and below (:meth:`LevelMDP.with_vertical`).  The solvers hold it fixed;
:func:`windpath.solvers.levels.solve_levels` refreshes it from the values and solves again until
a full Bellman sweep of the three-dimensional problem changes nothing.  The goal is reached at any
level: on every level but one (the stack's goal) the goal cell's only action is "arrive",
worth the goal value.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from windpath.errors import InvalidParameterError
from windpath.mdp.grid import GridMDP

__all__ = ["ARRIVE", "CLIMB", "DESCEND", "LevelMDP", "stack_levels"]

#: what the level-change action does in a cell (:attr:`LevelMDP.vertical_choice`)
CLIMB, DESCEND, ARRIVE, NONE = 1, -1, 0, 2


@dataclass(frozen=True)
class LevelMDP:
    """A grid MDP over levels (module docstring).

    Attributes:
        mdp: the stacked GridMDP, shape (L·(R + 1) − 1, A, 8, C); action A − 1 changes level.
        n_levels: L; level_shape: (R, C).
        altitudes_m: (L,) altitude of each level, increasing (a depth is a negative altitude).
        up_cost, down_cost: (L, R, C) cost of climbing to the level above / descending to the one
            below, in the objective's units (inf where not possible, e.g. at the top level).
        up_time_s, down_time_s: (L, R, C) seconds of the same moves.
        goal_cell: (row, col) of the goal within a level.
        goal_level: the level whose goal cell is the stack's goal (the others arrive).
        initial: (rows, C) start values for the first solve (each level's own shortest paths).
    """

    mdp: GridMDP
    n_levels: int
    level_shape: tuple[int, int]
    altitudes_m: np.ndarray
    up_cost: np.ndarray
    down_cost: np.ndarray
    up_time_s: np.ndarray
    down_time_s: np.ndarray
    goal_cell: tuple[int, int]
    initial: np.ndarray | None = None
    goal_level: int = 0

    def __post_init__(self) -> None:
        rows, cols = self.level_shape
        expected = (self.n_levels * (rows + 1) - 1, cols)
        if self.mdp.shape != expected:
            raise InvalidParameterError(f"a stack of {self.n_levels} levels of {rows} x {cols} needs {expected}, got {self.mdp.shape}")
        for name in ("up_cost", "down_cost", "up_time_s", "down_time_s"):
            if getattr(self, name).shape != (self.n_levels, rows, cols):
                raise InvalidParameterError(f"{name} must have shape {(self.n_levels, rows, cols)}")
        alt = np.asarray(self.altitudes_m, float)
        if alt.shape != (self.n_levels,) or np.any(np.diff(alt) <= 0):
            raise InvalidParameterError("altitudes_m must be one increasing altitude per level")
        object.__setattr__(self, "altitudes_m", alt)

    @property
    def vertical_action(self) -> int:
        return self.mdp.n_actions - 1

    def stacked_row(self, level: int, row: int) -> int:
        return int(level) * (self.level_shape[0] + 1) + int(row)

    def level_of_row(self, stacked_row: int) -> tuple[int, int]:
        """(level, row) of a row of the stack (the separator rows are not states)."""
        level, row = divmod(int(stacked_row), self.level_shape[0] + 1)
        return level, row

    def level_values(self, stacked: np.ndarray) -> np.ndarray:
        """(L, R, …) view of a (rows, …) stacked array, separator rows dropped (… : C, or 8, C with
        the heading in the state)."""
        rows = self.level_shape[0]
        padded = np.concatenate([stacked, np.zeros((1, *stacked.shape[1:]), stacked.dtype)])
        return padded.reshape(self.n_levels, rows + 1, *stacked.shape[1:])[:, :rows]

    def stacked(self, per_level: np.ndarray, fill) -> np.ndarray:
        """(rows, …) stack of an (L, R, …) array, ``fill`` on the separator rows."""
        per_level = np.asarray(per_level)
        rows = self.level_shape[0]
        out = np.full((self.n_levels, rows + 1, *per_level.shape[2:]), fill, dtype=per_level.dtype)
        out[:, :rows] = per_level
        return out.reshape(-1, *per_level.shape[2:])[:-1]

    def vertical_rewards(self, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The level-change action's reward in every state for stacked ``values`` (None: no level
        change yet), and what it does: (L, R, C) rewards and :data:`CLIMB` / :data:`DESCEND` /
        :data:`ARRIVE` / ``NONE`` choices.  Stacked (rows, 8, C) values, with the heading in the
        state, give (L, R, 8, C): a level change keeps the heading."""
        L = self.n_levels
        rows, cols = self.level_shape
        heading_axis = values is not None and np.ndim(values) == 3

        def per_state(a: np.ndarray) -> np.ndarray:
            return a[:, :, None, :] if heading_axis else a

        shape = (L, rows, *np.shape(values)[1:]) if heading_axis else (L, rows, cols)
        up = np.full(shape, -np.inf)
        down = np.full(shape, -np.inf)
        if values is not None:
            v = self.level_values(values)
            blocked = per_state(self.level_values(self.mdp.blocked))
            up_cost, down_cost = per_state(self.up_cost), per_state(self.down_cost)
            with np.errstate(invalid="ignore"):
                up[:-1] = np.where(blocked[1:], -np.inf, v[1:] - up_cost[:-1])
                down[1:] = np.where(blocked[:-1], -np.inf, v[:-1] - down_cost[1:])
        best = np.maximum(up, down)
        choice = np.where(up >= down, CLIMB, DESCEND).astype(np.int8)
        choice[~np.isfinite(best)] = NONE
        gr, gc = self.goal_cell
        others = np.arange(L) != self.goal_level
        best[others, gr, ..., gc] = self.mdp.goal_value
        choice[others, gr, ..., gc] = ARRIVE
        return best, choice

    def vertical_closure(self, values: np.ndarray) -> np.ndarray:
        """Stacked ``values`` raised by level changes alone, to their fixed point: each state worth at
        least a climb or descent (of any number of levels, over its cell) to a state's value.

        From values below the optimum whose Bellman update does not lower them (the solves' values),
        the result is again such values, so the solves' monotone rise is kept; it carries a climb of
        several levels over one cell at once, where each refresh of the level changes carries one.
        """
        v = self.level_values(values).copy()
        free = ~self.level_values(self.mdp.blocked)
        for _ in range(self.n_levels):
            before = v.copy()
            for lev in range(1, self.n_levels):  # arrive from below: descend from lev to lev − 1
                v[lev] = np.where(free[lev], np.maximum(v[lev], v[lev - 1] - self.down_cost[lev]), v[lev])
            for lev in range(self.n_levels - 2, -1, -1):  # climb from lev to lev + 1
                v[lev] = np.where(free[lev], np.maximum(v[lev], v[lev + 1] - self.up_cost[lev]), v[lev])
            if np.array_equal(v, before):
                break
        return self.stacked(v, self.mdp.fail_value)

    def with_vertical(self, values: np.ndarray | None, into: np.ndarray | None = None) -> tuple[GridMDP, np.ndarray]:
        """The stacked GridMDP whose level-change rewards come from ``values`` (module docstring),
        and the (L, R, C) choices; the transition masses are shared, not copied.  ``into``: the
        rewards of an MDP an earlier call returned, to be overwritten (that MDP is then this
        one: a solve refreshing the level changes needs no copy of every reward each time)."""
        best, choice = self.vertical_rewards(values)
        rewards = self.mdp.rewards.copy() if into is None else into
        rewards[:, self.vertical_action, :] = self.stacked(best, -np.inf)
        return dataclasses.replace(self.mdp, rewards=rewards), choice


def stack_levels(levels, n_levels: int, goal_cell, goal_level: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray, list]:
    """(transitions, rewards, blocked, fail values) of the stack of one GridMDP per level (same
    shape and actions; ``levels`` may be a generator, so that one level at a time is held besides
    the stack), with the level-change action appended (no mass, reward −inf) and the goal cell of
    every level but ``goal_level`` left with no horizontal action (it only arrives)."""
    transitions = rewards = blocked = None
    fails = []
    for level, mdp in enumerate(levels):
        rows, n_actions, n_nb, cols = mdp.transitions.shape
        if transitions is None:
            total = n_levels * (rows + 1) - 1
            transitions = np.zeros((total, n_actions + 1, n_nb, cols), np.float32)
            rewards = np.full((total, n_actions + 1, cols), -np.inf)
            blocked = np.ones((total, cols), bool)
            shape = mdp.transitions.shape
        elif mdp.transitions.shape != shape:
            raise InvalidParameterError("every level's MDP must have the same shape and actions")
        r0 = level * (rows + 1)
        transitions[r0:r0 + rows, :n_actions] = mdp.transitions
        rewards[r0:r0 + rows, :n_actions] = mdp.rewards
        blocked[r0:r0 + rows] = mdp.blocked
        fails.append(mdp.fail_value)
        if level != goal_level:
            rewards[r0 + goal_cell[0], :n_actions, goal_cell[1]] = -np.inf
    if len(fails) != n_levels:
        raise InvalidParameterError(f"expected {n_levels} levels, got {len(fails)}")
    return transitions, rewards, blocked, fails
