"""The most-likely path of a policy over levels: (level, row, col) states from the start to the goal.

As :func:`windpath.paths.walk.most_likely_path`, one state at a time: a horizontal action moves
to its most likely neighbour on the same level; the level-change action climbs or descends one
level in place, or, on the goal cell of any level, arrives.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from windpath.angles import NEIGHBOUR_OFFSETS
from windpath.errors import InvalidParameterError
from windpath.mdp.levels import ARRIVE, CLIMB, DESCEND, LevelMDP
from windpath.objectives.heading import walk_heading_policy
from windpath.objectives.heading_levels import HeadingLevelMDP, HeadingLevelSolution
from windpath.solvers.levels import LevelSolution

__all__ = ["LevelPath", "check_level_start", "most_likely_heading_level_path", "most_likely_level_path"]


@dataclass(frozen=True)
class LevelPath:
    """States of a walk over levels.

    Attributes:
        states: (n, 3) int64 [level, row, col], start first.
        reached: True when the walk ends on the goal cell (of any level).
        reason: "goal", "left the grid", "entered an obstacle", "no available action" or "policy cycles".
        actions: (n − 1,) the action taken in each state but the last (``A − 1``: level change).
        headings: (n,) the heading (0..7, N..NW) of each state, with the heading in the state
            (:mod:`windpath.objectives.heading_levels`); None otherwise.
    """

    states: np.ndarray
    reached: bool
    reason: str
    actions: np.ndarray
    headings: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.states)

    @property
    def levels(self) -> np.ndarray:
        return self.states[:, 0]

    @property
    def cells(self) -> np.ndarray:
        return self.states[:, 1:]

    @property
    def level_changes(self) -> int:
        return int(np.count_nonzero(np.diff(self.levels)))


def check_level_start(level_mdp: LevelMDP, start_level: int, start_cell) -> tuple[int, tuple[int, int]]:
    """(level, (row, col)) of a start, checked: a level of the stack, a cell of the grid, no obstacle."""
    L = level_mdp.n_levels
    rows, cols = level_mdp.level_shape
    if not (0 <= int(start_level) < L):
        raise InvalidParameterError(f"start level {start_level} is not one of the {L} levels 0..{L - 1}")
    level, (row, col) = int(start_level), (int(start_cell[0]), int(start_cell[1]))
    if not (0 <= row < rows and 0 <= col < cols):
        raise InvalidParameterError(f"start [row, col] = [{row}, {col}] is outside the {rows} x {cols} grid")
    if level_mdp.mdp.blocked[level_mdp.stacked_row(level, row), col]:
        raise InvalidParameterError(f"the start [{row}, {col}] lies in an obstacle cell of level {level}")
    return level, (row, col)


def most_likely_level_path(level_mdp: LevelMDP, solution: LevelSolution, start_level: int, start_cell) -> LevelPath:
    """Follow ``solution``'s policy from (start_level, start_cell) (module docstring)."""
    L = level_mdp.n_levels
    rows, cols = level_mdp.level_shape
    level, (row, col) = check_level_start(level_mdp, start_level, start_cell)
    vertical = level_mdp.vertical_action
    goal = level_mdp.goal_cell
    states = [(level, row, col)]
    actions: list[int] = []
    seen = {states[0]}
    reason = "goal" if (row, col) == goal else ""
    while not reason:
        a = int(solution.policy[level, row, col])
        if a < 0:
            reason = "no available action"
            break
        actions.append(a)
        if a == vertical:
            move = int(solution.vertical_choice[level, row, col])
            if move == ARRIVE:
                reason = "goal"
                actions.pop()
                break
            if move not in (CLIMB, DESCEND):
                reason = "no available action"
                break
            nxt = (level + move, row, col)
        else:
            srow = level_mdp.stacked_row(level, row)
            k = int(np.argmax(level_mdp.mdp.transitions[srow, a, :, col]))
            nxt = (level, row + int(NEIGHBOUR_OFFSETS[k, 0]), col + int(NEIGHBOUR_OFFSETS[k, 1]))
            if not (0 <= nxt[1] < rows and 0 <= nxt[2] < cols):
                reason = "left the grid"
                break
        if level_mdp.mdp.blocked[level_mdp.stacked_row(nxt[0], nxt[1]), nxt[2]]:
            reason = "entered an obstacle"
            break
        if nxt in seen or len(states) > L * rows * cols:
            reason = "policy cycles"
            break
        states.append(nxt)
        seen.add(nxt)
        level, row, col = nxt
        if (row, col) == goal:
            reason = "goal"
    return LevelPath(
        states=np.array(states, dtype=np.int64).reshape(-1, 3),
        reached=reason == "goal",
        reason=reason,
        actions=np.array(actions, dtype=np.int64),
    )


def most_likely_heading_level_path(
    mdp: HeadingLevelMDP, solution: HeadingLevelSolution, start_level: int, start_cell, start_heading: int | None = None
) -> LevelPath:
    """Follow ``solution``'s policy from (start_level, start_cell, start_heading; None: the best
    heading there), each leg to its most likely neighbour, each level change over the cell; the
    :class:`~windpath.paths.levels.LevelPath` with the heading of every state."""
    lm = mdp.levels
    level, (row, col) = check_level_start(lm, start_level, start_cell)
    rows = lm.level_shape[0]
    vertical = lm.vertical_action
    choice = lm.stacked(solution.vertical_choice, 0)

    def level_change(cell, heading, action):
        if action != vertical or choice[cell[0], heading, cell[1]] not in (CLIMB, DESCEND):
            return None
        return cell[0] + int(choice[cell[0], heading, cell[1]]) * (rows + 1), cell[1]

    walk = walk_heading_policy(mdp.heading, solution.stacked, (lm.stacked_row(level, row), col), start_heading,
                               mdp.goal_cells(), level_change)
    levels, cell_rows = np.divmod(walk.cells[:, 0], rows + 1)
    return LevelPath(
        states=np.column_stack([levels, cell_rows, walk.cells[:, 1]]).astype(np.int64),
        reached=walk.reached,
        reason=walk.reason,
        actions=walk.actions,
        headings=walk.headings,
    )
