"""Paths out of a solved MDP.

The *most-likely path* starts at the start cell, takes the policy's action, and moves to the
neighbour that action most likely enters — where the wind most likely takes the aircraft — until it
reaches the goal.  It fails, and says why, when it leaves the grid, enters an obstacle, finds no
available action, or revisits a cell (the policy cycles).  A failed walk is never returned as a
path to the goal.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from windpath.angles import NEIGHBOUR_OFFSETS
from windpath.mdp.grid import GridMDP
from windpath.solvers.result import Solution

__all__ = ["GridPath", "most_likely_path", "path_is_connected"]


@dataclass(frozen=True)
class GridPath:
    """A sequence of cells.

    Attributes:
        cells: (n, 2) int64 array of [row, col], start first.
        reached: True when the last cell is the goal.
        reason: why the walk stopped: "goal", "left the grid", "entered an obstacle",
            "no available action", or "policy cycles".
        actions: (n − 1,) the action taken in each cell but the last (−1 where not from a policy).
    """

    cells: np.ndarray
    reached: bool
    reason: str
    actions: np.ndarray

    def __len__(self) -> int:
        return len(self.cells)

    def as_list(self) -> list[list[int]]:
        return self.cells.tolist()


def most_likely_path(mdp: GridMDP, solution: Solution, start, *, max_steps: int | None = None) -> GridPath:
    """Follow the policy from ``start``, each step to the most probable neighbour, until it enters an
    arrival cell (``reached``) or cannot go on (``reason`` says why)."""
    start = mdp.check_cell("start", start)
    rows, cols = mdp.shape
    max_steps = rows * cols if max_steps is None else int(max_steps)
    cells = [start]
    actions: list[int] = []
    seen = {start}
    reason = "goal" if mdp.arrived(start) else ""
    cell = start
    while not reason:
        a = int(solution.policy[cell])
        if a < 0:
            reason = "no available action"
            break
        k = int(np.argmax(mdp.transitions[cell[0], a, :, cell[1]]))
        nxt = (cell[0] + int(NEIGHBOUR_OFFSETS[k, 0]), cell[1] + int(NEIGHBOUR_OFFSETS[k, 1]))
        actions.append(a)
        if not (0 <= nxt[0] < rows and 0 <= nxt[1] < cols):
            reason = "left the grid"
            break
        if mdp.blocked[nxt]:
            reason = "entered an obstacle"
            break
        if nxt in seen or len(cells) > max_steps:
            reason = "policy cycles"
            break
        cells.append(nxt)
        seen.add(nxt)
        cell = nxt
        if mdp.arrived(cell):
            reason = "goal"
    return GridPath(
        cells=np.array(cells, dtype=np.int64).reshape(-1, 2),
        reached=reason == "goal",
        reason=reason,
        actions=np.array(actions, dtype=np.int64),
    )


def path_is_connected(cells: np.ndarray) -> bool:
    """True when consecutive cells are 8-neighbours (and never the same cell)."""
    steps = np.abs(np.diff(np.asarray(cells), axis=0))
    return bool(len(cells) > 0 and np.all(steps.max(axis=1) == 1))
