"""Can the start reach the goal?  A clear error instead of a silent wrong path."""

from __future__ import annotations

import numpy as np
import scipy  # scipy.ndimage, needed only to explain a failure, loads on first use (0.1 s of every start-up)
import scipy.sparse as sp
from scipy.sparse.csgraph import breadth_first_order

from windpath.angles import N_DIRECTIONS, NEIGHBOUR_OFFSETS
from windpath.errors import UnreachableGoalError
from windpath.mdp import kernels
from windpath.mdp.grid import GridMDP

__all__ = ["goal_reachable", "reachable_mask", "require_reachable", "unreachable_reason", "start_wind_reason", "cut_off_by_obstacles"]


def goal_reachable(transitions: np.ndarray, rewards: np.ndarray, arrival: np.ndarray, blocked: np.ndarray) -> np.ndarray:
    """(rows, cols) bool: cells from which some sequence of available actions can reach one of the
    ``arrival`` cells ((rows, cols) bool; :func:`~windpath.mdp.grid.arrival_mask`)."""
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
    # one extra node, n, leads to every arrival cell: a search from it starts at all of them
    n = rows * cols
    src.append(np.full(int(np.count_nonzero(arrival)), n))
    dst.append(np.flatnonzero(np.asarray(arrival, bool)))
    src_all, dst_all = np.concatenate(src), np.concatenate(dst)
    graph = sp.csr_matrix((np.ones(src_all.size), (src_all, dst_all)), shape=(n + 1, n + 1))
    order = breadth_first_order(graph, n, directed=True, return_predecessors=False)
    mask = np.zeros(n + 1, bool)
    mask[order] = True
    return mask[:n].reshape(rows, cols)


def reachable_mask(mdp: GridMDP) -> np.ndarray:
    """(rows, cols) bool: cells from which some sequence of available actions reaches an arrival cell.

    A compiled breadth-first search over the stencil (:func:`windpath.mdp.kernels.reachable_from_goal`);
    :func:`goal_reachable` is the same search by scipy's sparse graphs, the reference the tests
    compare it with.  The builder's own search, when it kept one (:func:`~windpath.mdp.grid.remember_reachable`).
    """
    if mdp.reachable_cells is not None:
        return mdp.reachable_cells
    mask = kernels.reachable_from_goal(
        mdp.transitions,
        np.ascontiguousarray(mdp.rewards),
        np.ascontiguousarray(mdp.arrival),
        np.ascontiguousarray(mdp.blocked),
        np.ascontiguousarray(NEIGHBOUR_OFFSETS[:, 0]),
        np.ascontiguousarray(NEIGHBOUR_OFFSETS[:, 1]),
    )
    return mask | mdp.arrival


def cut_off_by_obstacles(blocked: np.ndarray, start, arrival: np.ndarray) -> bool:
    """True when no chain of free 8-neighbours joins ``start`` to any of the ``arrival`` cells
    ((rows, cols) bool), whatever the wind: land, missing data or no-fly zones wall the goal off."""
    labels, _ = scipy.ndimage.label(~np.asarray(blocked, bool), structure=np.ones((3, 3), bool))
    here = labels[tuple(start)]
    return here == 0 or not np.any(labels[np.asarray(arrival, bool)] == here)


def _offered_at(mdp: GridMDP, cell) -> np.ndarray:
    """(A,) bool: the actions available in ``cell`` (some transition mass and a finite reward)."""
    r, c = cell
    return np.any(mdp.transitions[r, :, :, c] > 0, axis=1) & np.isfinite(mdp.rewards[r, :, c])


def start_wind_reason(mdp: GridMDP, start, wind_speed_mps: float | None) -> str:
    """"at the start the wind is … faster than the airspeed …" when the mean wind speed in the start
    cell (``wind_speed_mps``) beats every airspeed the MDP offers; "" otherwise."""
    speeds = np.unique(mdp.action_speeds_mps[np.isfinite(mdp.action_speeds_mps)])
    if wind_speed_mps is None or not speeds.size or not wind_speed_mps > speeds.max():
        return ""
    which = "airspeed" if speeds.size == 1 else "highest airspeed"
    legs = "no leg can be flown" if not _offered_at(mdp, start).any() else (
        "the aircraft is carried downwind and cannot make its way to the goal"
    )
    return (
        f"at the start the wind is {wind_speed_mps:.3g} m/s, faster than the {which} of {speeds.max():.3g} m/s: "
        f"{legs}; fly faster, pick another level or time, or move the start"
    )


def unreachable_reason(mdp: GridMDP, start, wind_speed_mps: float | None = None) -> str:
    """Why no sequence of flyable legs leads from ``start`` to the goal, in one line ("" when one does).

    In order: the wind at the start is faster than every airspeed the MDP offers
    (:func:`start_wind_reason`; ``wind_speed_mps`` is the mean wind speed in the start cell);
    obstacles wall the goal off whatever the wind; the wind is too strong on every way there
    (naming the cells at the border of the region that can reach the goal).  Nothing here
    depends on the objective's rewards, so the reason holds for every objective.
    """
    start = mdp.check_cell("start", start)
    mask = reachable_mask(mdp)
    if mask[start]:
        return ""
    reason = start_wind_reason(mdp, start, wind_speed_mps)
    if reason:
        return reason
    speeds = np.unique(mdp.action_speeds_mps[np.isfinite(mdp.action_speeds_mps)])
    if cut_off_by_obstacles(mdp.blocked, start, mdp.arrival):
        return (
            f"the goal {list(mdp.goal)} is cut off from the start {list(start)} by obstacles (land, cells "
            "without data or no-fly zones) on the planning grid: no way around them; move the start or "
            "goal, edit the no-fly zones, or widen [planner] margin_m"
        )
    speed_text = f" at airspeed(s) {np.round(speeds, 2).tolist()} m/s" if speeds.size else ""
    stuck = np.argwhere(~mask & ~mdp.blocked)
    near = stuck[np.argsort(np.abs(stuck - np.array(start)).max(axis=1), kind="stable")][:6].tolist()
    return (
        f"the goal {list(mdp.goal)} cannot be reached from the start {list(start)}{speed_text}: "
        f"no flyable leg sequence leads there from cells such as {near} "
        f"({len(stuck)} cells in all); the wind is too strong for the aircraft there — fly faster, "
        f"move the start or goal, or use a weaker wind"
    )


def require_reachable(mdp: GridMDP, start, wind_speed_mps: float | None = None) -> tuple[int, int]:
    """Validate ``start`` and raise :class:`UnreachableGoalError` when it cannot reach the goal,
    saying why (:func:`unreachable_reason`)."""
    start = mdp.check_cell("start", start)
    reason = unreachable_reason(mdp, start, wind_speed_mps)
    if reason:
        raise UnreachableGoalError(reason)
    return start
