"""Any-angle aim points for a pilot that follows a grid policy.

A grid policy moves between cell centres in 8 directions, so flying it leg by leg zigzags (up to
8 % longer than the straight line at some bearings).  An aim pilot still re-decides in every cell
it enters, but flies toward the cell's *aim point*, computed once for the whole policy:

* :func:`value_aim_points` (the default of the planners' comparison) — the cell within a few cells
  that minimises straight-leg cost + the MDP's cost-to-go, or the goal itself when in sight and
  cheaper: a greedy any-angle step on the planner's own values;
* :func:`walk_aim_points` — string pulling along the policy's most-likely walk: the farthest cell
  at most ``max_cells`` steps ahead whose straight leg is no slower than the walk to it.

Either way a leg must stay on the grid, cross no obstacle and be flyable on the mean wind.  A
straight leg's time is estimated by the midpoint rule with ``samples_per_cell`` points per cell
length: it steers the pilot; evaluations use the exact cut in :mod:`windpath.evaluation.timing`.
``benchmarks/pilots.py`` compares the pilots on the paper's cases.
"""

from __future__ import annotations

import numpy as np

from windpath.angles import NEIGHBOUR_OFFSETS
from windpath.mdp.grid import GridMDP
from windpath.mdp.legs import neighbour_leg_times
from windpath.solvers.result import Solution
from windpath.wind.field import WindField
from windpath.wind.triangle import track_ground_speed

__all__ = ["walk_aim_points", "value_aim_points"]

#: relative slack on "no slower": below the midpoint rule's error on a leg along the walk itself
TIE_SLACK = 1e-3


def _successors(mdp: GridMDP, solution: Solution) -> tuple[np.ndarray, np.ndarray]:
    """Most likely next cell under the policy, flat (S,) (−1: off grid, obstacle or no action), and its direction k."""
    rows, cols = mdp.shape
    r, c = np.mgrid[0:rows, 0:cols]
    has_action = solution.policy >= 0
    k = np.argmax(mdp.transitions[r, np.maximum(solution.policy, 0), :, c], axis=-1)
    nr, nc = r + NEIGHBOUR_OFFSETS[k, 0], c + NEIGHBOUR_OFFSETS[k, 1]
    usable = has_action & (nr >= 0) & (nr < rows) & (nc >= 0) & (nc < cols)
    usable[usable] = ~mdp.blocked[nr[usable], nc[usable]]
    succ = np.where(usable, nr * cols + nc, -1).ravel()
    goal = mdp.goal[0] * cols + mdp.goal[1]
    succ[goal] = goal
    return succ, k.ravel()


def _straight_time(wind: WindField, airspeed_mps: float, blocked: np.ndarray, p0, p1, samples_per_cell: int):
    """(n,) estimated time of the straight legs p0→p1 ((n, 2) each); inf where off grid or blocked."""
    rows, cols = wind.shape
    d = p1 - p0
    length = np.hypot(d[:, 0], d[:, 1])
    n_samples = max(1, int(np.ceil(length.max() / wind.cell_size_m * samples_per_cell)))
    frac = (np.arange(n_samples) + 0.5) / n_samples
    x = p0[:, :1] + d[:, :1] * frac
    y = p0[:, 1:] + d[:, 1:] * frac
    row, col = wind.cell_of(x, y)
    inside = (row >= 0) & (row < rows) & (col >= 0) & (col < cols)
    rr, cc = np.clip(row, 0, rows - 1), np.clip(col, 0, cols - 1)
    track = np.arctan2(d[:, 0], d[:, 1])[:, None]
    g = track_ground_speed(wind.u_mps[rr, cc], wind.v_mps[rr, cc], track, airspeed_mps)
    ok = inside & ~blocked[rr, cc] & np.isfinite(g)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(ok, (length[:, None] / n_samples) / g, np.inf).sum(axis=1)
    return np.where(ok.all(axis=1), t, np.inf)


def walk_aim_points(
    mdp: GridMDP,
    solution: Solution,
    wind: WindField,
    airspeed_mps: float,
    *,
    max_cells: int = 6,
    samples_per_cell: int = 8,
) -> np.ndarray:
    """(S, 2) x, y (metres) the look-ahead pilot aims at from each cell (module doc).

    Cells without a usable policy aim at the centre of their most likely neighbour, like a plain
    track pilot.
    """
    rows, cols = mdp.shape
    succ, k = _successors(mdp, solution)
    cx, cy = wind.cell_centres_m()
    centres = np.stack([cx.ravel(), cy.ravel()], axis=1)
    leg_t = neighbour_leg_times(wind, airspeed_mps).transpose(0, 2, 1).reshape(rows * cols, 8)
    step_t = leg_t[np.arange(rows * cols), k]
    goal = mdp.goal[0] * cols + mdp.goal[1]
    # first aim: the centre of the most likely neighbour, as a plain track pilot
    aim = centres + np.stack([NEIGHBOUR_OFFSETS[k, 1], NEIGHBOUR_OFFSETS[k, 0]], axis=1) * wind.cell_size_m
    first = np.where(succ >= 0, succ, np.arange(rows * cols))
    cur, walk_t = first.copy(), np.where(succ >= 0, step_t, np.inf)
    alive = (succ >= 0) & (first != goal)
    for _ in range(max_cells - 1):
        nxt = np.where(alive, succ[cur], -1)
        alive &= nxt >= 0
        walk_t = np.where(alive, walk_t + step_t[np.maximum(cur, 0)], walk_t)
        idx = np.flatnonzero(alive)
        if len(idx) == 0:
            break
        straight = _straight_time(wind, airspeed_mps, mdp.blocked, centres[idx], centres[nxt[idx]], samples_per_cell)
        # a small slack keeps legs that coincide with the walk (where the midpoint estimate and the
        # exact walk time tie); string pulling stops at the first cell not worth a straight leg
        better = straight <= walk_t[idx] * (1 + TIE_SLACK)
        aim[idx[better]] = centres[nxt[idx[better]]]
        alive[idx[~better]] = False
        cur = np.where(alive, nxt, cur)
        alive &= cur != goal
    return aim



def value_aim_points(
    mdp: GridMDP,
    solution: Solution,
    wind: WindField,
    airspeed_mps: float,
    *,
    cost_per_second: float = 1.0,
    radius_cells: float = 4.0,
    goal_sight_cells: int = 64,
    samples_per_cell: int = 8,
) -> np.ndarray:
    """(S, 2) aim points chosen on the value function: an any-angle one-step look-ahead.

    From each cell the pilot aims at the cell ``n`` within ``radius_cells`` that minimises
    ``cost of the straight leg to n + cost-to-go of n`` (cost-to-go = −V, the MDP's values;
    ``cost_per_second`` converts seconds to the objective's unit), or straight at the goal when the
    goal is within ``goal_sight_cells`` and its straight leg costs less — the grid's values
    overstate the cost-to-go off the 8 grid directions (by up to 8 %), and the line of sight to
    the goal removes that bias where it matters most.  Legs that leave the grid, cross an obstacle
    or cannot be flown on the mean wind are not candidates.
    """
    rows, cols = mdp.shape
    n_states = rows * cols
    cx, cy = wind.cell_centres_m()
    centres = np.stack([cx.ravel(), cy.ravel()], axis=1)
    cost_to_go = -solution.values.ravel()
    usable = ~mdp.blocked.ravel() & (solution.values.ravel() > mdp.fail_value)
    best = np.full(n_states, np.inf)
    aim = walk_aim_points(mdp, solution, wind, airspeed_mps, max_cells=1)
    r, c = np.divmod(np.arange(n_states), cols)

    def offer(idx, target):
        leg = _straight_time(wind, airspeed_mps, mdp.blocked, centres[idx], centres[target], samples_per_cell)
        total = leg * cost_per_second + cost_to_go[target]
        win = total < best[idx]
        best[idx[win]] = total[win]
        aim[idx[win]] = centres[target[win]]

    reach = int(np.floor(radius_cells))
    for dr in range(-reach, reach + 1):
        for dc in range(-reach, reach + 1):
            if (dr == 0 and dc == 0) or dr * dr + dc * dc > radius_cells**2:
                continue
            tr, tc = r + dr, c + dc
            idx = np.flatnonzero((tr >= 0) & (tr < rows) & (tc >= 0) & (tc < cols))
            target = tr[idx] * cols + tc[idx]
            keep = usable[target]
            if keep.any():
                offer(idx[keep], target[keep])
    goal = mdp.goal[0] * cols + mdp.goal[1]
    near = np.flatnonzero(np.maximum(abs(r - mdp.goal[0]), abs(c - mdp.goal[1])) <= goal_sight_cells)
    near = near[near != goal]
    for chunk in np.array_split(near, max(1, len(near) // 4096)):
        offer(chunk, np.full(len(chunk), goal))
    return aim
