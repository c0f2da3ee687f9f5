"""Can the start reach the goal?  A clear error instead of a silent wrong path."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import breadth_first_order

from windpath.angles import N_DIRECTIONS, NEIGHBOUR_OFFSETS
from windpath.errors import UnreachableGoalError
from windpath.mdp import kernels
from windpath.mdp.grid import GridMDP

__all__ = ["goal_reachable", "reachable_mask", "require_reachable"]


def goal_reachable(transitions: np.ndarray, rewards: np.ndarray, goal, blocked: np.ndarray) -> np.ndarray:
    """(rows, cols) bool: cells from which some sequence of available actions can reach the goal."""
    rows, n_actions, _, cols = transitions.shape
    can_enter = np.any((transitions > 0) & np.isfinite(rewards)[:, :, None, :], axis=1)  # (rows, k, cols)
    r_idx, c_idx = np.meshgrid(np.arange(rows), np.arange(cols), indexing="ij")
    src, dst = [], []
    for k in range(N_DIRECTIONS):
        nr, nc = r_idx + NEIGHBOUR_OFFSETS[k, 0], c_idx + NEIGHBOUR_OFFSETS[k, 1]
        inside = (nr >= 0) & (nr < rows) & (nc >= 0) & (nc < cols)
        ok = can_enter[:, k, :] & inside & ~blocked
        ok[inside] &= ~blocked[nr[inside], nc[inside]]
        # reversed edge: neighbour -> cell, so a search from the goal finds cells that reach it
        src.append((nr * cols + nc)[ok])
        dst.append((r_idx * cols + c_idx)[ok])
    n = rows * cols
    src_all, dst_all = np.concatenate(src), np.concatenate(dst)
    graph = sp.csr_matrix((np.ones(src_all.size), (src_all, dst_all)), shape=(n, n))
    order = breadth_first_order(graph, goal[0] * cols + goal[1], directed=True, return_predecessors=False)
    mask = np.zeros(n, bool)
    mask[order] = True
    return mask.reshape(rows, cols)


def reachable_mask(mdp: GridMDP) -> np.ndarray:
    """(rows, cols) bool: cells from which some sequence of available actions reaches the goal.

    A compiled breadth-first search over the stencil (:func:`windpath.mdp.kernels.reachable_from_goal`);
    :func:`goal_reachable` is the same search by scipy's sparse graphs, the reference the tests
    compare it with.
    """
    mask = kernels.reachable_from_goal(
        mdp.transitions,
        np.ascontiguousarray(mdp.rewards),
        int(mdp.goal[0]),
        int(mdp.goal[1]),
        np.ascontiguousarray(mdp.blocked),
        np.ascontiguousarray(NEIGHBOUR_OFFSETS[:, 0]),
        np.ascontiguousarray(NEIGHBOUR_OFFSETS[:, 1]),
    )
    mask[mdp.goal] = True
    return mask


def require_reachable(mdp: GridMDP, start) -> tuple[int, int]:
    """Validate ``start`` and raise :class:`UnreachableGoalError` when it cannot reach the goal.

    The message names the start, the goal and the cells next to the start that the aircraft
    cannot leave toward the goal (its reachable region's border), so the user can see where the
    wind is too strong.
    """
    start = mdp.check_cell("start", start)
    mask = reachable_mask(mdp)
    if mask[start]:
        return start
    speeds = np.unique(mdp.action_speeds_mps[np.isfinite(mdp.action_speeds_mps)])
    speed_text = f" at airspeed(s) {np.round(speeds, 2).tolist()} m/s" if speeds.size else ""
    stuck = np.argwhere(~mask & ~mdp.blocked)
    near = stuck[np.argsort(np.abs(stuck - np.array(start)).max(axis=1), kind="stable")][:6].tolist()
    raise UnreachableGoalError(
        f"the goal {list(mdp.goal)} cannot be reached from the start {list(start)}{speed_text}: "
        f"no flyable leg sequence leads there from cells such as {near} "
        f"({len(stuck)} cells in all); the wind is too strong for the aircraft there — fly faster, "
        f"move the start or goal, or use a weaker wind"
    )
