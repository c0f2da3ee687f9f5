"""Deterministic shortest paths on expected costs: Dijkstra, or sweeps, over the stencil.

The relaxation: every action goes to its most likely neighbour and costs its expected cost
(−reward).  Dijkstra from the goal, backwards along those edges, gives each cell the cost of the
cheapest such path; in-place sweeps of the same relaxation in four alternating orders reach the
same values in a handful of sweeps (5 on the 1024² time MDP, identical to Dijkstra's), at a
fraction of the heap's cost, so the solvers' start uses them.  For a cost objective (γ = 1, rewards ≤ 0) ``goal_value − cost`` is the value
of flying the wind "as forecast", a close start for value iteration or Gauss-Seidel on the
stochastic MDP: the iterations then only have to add the effect of the spread.  It is also the
deterministic shortest-path baseline that reports compare against.
"""

from __future__ import annotations

import functools

import numpy as np
from numba import njit, prange

from windpath.angles import NEIGHBOUR_OFFSETS
from windpath.errors import InvalidParameterError
from windpath.mdp.grid import GridMDP

__all__ = [
    "load_kernels",
    "likely_neighbours",
    "relaxation_values",
    "shortest_path_costs",
    "shortest_path_values",
    "supports_shortest_path",
]

_D_ROW = NEIGHBOUR_OFFSETS[:, 0].copy()
_D_COL = NEIGHBOUR_OFFSETS[:, 1].copy()


@njit(parallel=True, cache=True)
def _likely_neighbours(transitions, rewards):
    rows, n_actions, n_nb, cols = transitions.shape
    out = np.full((rows, n_actions, cols), -1, np.int8)
    for r in prange(rows):
        for a in range(n_actions):
            for c in range(cols):
                if not np.isfinite(rewards[r, a, c]):
                    continue
                k_best = 0
                p_best = transitions[r, a, 0, c]
                for k in range(1, n_nb):
                    if transitions[r, a, k, c] > p_best:
                        p_best = transitions[r, a, k, c]
                        k_best = k
                out[r, a, c] = k_best
    return out


def likely_neighbours(mdp: GridMDP) -> np.ndarray:
    """(rows, A, cols) int8: the most likely neighbour (0..7) of each action; −1 where it is unavailable.

    One byte per action where a table of the cheapest cost per neighbour would take eight bytes
    per neighbour (1 GB on a 4096² grid): the relaxation reads each action's reward beside it.
    """
    return _likely_neighbours(mdp.transitions, np.ascontiguousarray(mdp.rewards))


@njit(cache=True)
def _heap_push(keys, items, size, key, item):
    """Push onto the binary min-heap held in keys[:size], items[:size]; returns the new size."""
    i = size
    keys[i] = key
    items[i] = item
    while i > 0:
        parent = (i - 1) >> 1
        if keys[parent] <= keys[i]:
            break
        keys[parent], keys[i] = keys[i], keys[parent]
        items[parent], items[i] = items[i], items[parent]
        i = parent
    return size + 1


@njit(cache=True)
def _heap_pop(keys, items, size):
    """Pop the smallest key: returns (key, item, new size)."""
    key, item = keys[0], items[0]
    size -= 1
    keys[0] = keys[size]
    items[0] = items[size]
    i = 0
    while True:
        left = 2 * i + 1
        if left >= size:
            break
        child = left
        if left + 1 < size and keys[left + 1] < keys[left]:
            child = left + 1
        if keys[i] <= keys[child]:
            break
        keys[child], keys[i] = keys[i], keys[child]
        items[child], items[i] = items[i], items[child]
        i = child
    return key, item, size


@njit(cache=True)
def _dijkstra_to_goal(likely, rewards, blocked, arrival):
    rows, n_actions, cols = likely.shape
    n_nb = _D_ROW.size
    dist = np.full((rows, cols), np.inf)
    done = np.zeros((rows, cols), np.bool_)
    # lazy deletion: a cell may sit in the heap once per improvement of its distance; the heap
    # holds about the frontier, so it starts small and doubles when full
    capacity = 4 * (rows + cols) + 1024 + 2 * int(arrival.sum())
    keys = np.empty(capacity)
    items = np.empty(capacity, np.int64)
    size = 0
    for r in range(rows):  # every arrival cell is a source at distance 0
        for c in range(cols):
            if arrival[r, c]:
                dist[r, c] = 0.0
                size = _heap_push(keys, items, size, 0.0, r * cols + c)
    while size > 0:
        d, s, size = _heap_pop(keys, items, size)
        r = s // cols
        c = s - r * cols
        if done[r, c]:
            continue
        done[r, c] = True
        # predecessors: cells p whose neighbour k is (r, c), i.e. p = (r, c) − offset_k
        for k in range(n_nb):
            pr = r - _D_ROW[k]
            pc = c - _D_COL[k]
            if pr < 0 or pr >= rows or pc < 0 or pc >= cols or blocked[pr, pc] or done[pr, pc]:
                continue
            cost = np.inf  # the cheapest action of p whose most likely neighbour is (r, c)
            for a in range(n_actions):
                if likely[pr, a, pc] == k and -rewards[pr, a, pc] < cost:
                    cost = -rewards[pr, a, pc]
            nd = d + cost
            if nd < dist[pr, pc]:
                dist[pr, pc] = nd
                if size == keys.size:
                    grown_keys = np.empty(2 * size)
                    grown_items = np.empty(2 * size, np.int64)
                    grown_keys[:size] = keys
                    grown_items[:size] = items
                    keys, items = grown_keys, grown_items
                size = _heap_push(keys, items, size, nd, pr * cols + pc)
    return dist


def supports_shortest_path(mdp: GridMDP) -> bool:
    """True for cost objectives: γ = 1 and no positive reward (so Dijkstra's costs are ≥ 0)."""
    if mdp.discount != 1.0:
        return False
    for a in range(mdp.n_actions):  # one action at a time: temporaries of one value per cell
        r = mdp.rewards[:, a, :]
        if np.any((r > 0.0) & (r < np.inf)):  # a finite positive reward (−inf: no action)
            return False
    return True


def shortest_path_costs(mdp: GridMDP) -> np.ndarray:
    """(rows, cols) cost of the cheapest most-likely-neighbour path to the goal (inf: none)."""
    if not supports_shortest_path(mdp):
        raise InvalidParameterError(
            "a shortest-path solve needs a cost objective (discount 1 and rewards <= 0, e.g. the time "
            f"objective); this MDP ({mdp.objective!r}) has discount {mdp.discount} or positive rewards"
        )
    rewards = np.ascontiguousarray(mdp.rewards)
    return _dijkstra_to_goal(likely_neighbours(mdp), rewards, mdp.blocked, mdp.arrival)


def shortest_path_values(mdp: GridMDP, *, max_sweeps: int = 200) -> np.ndarray:
    """(rows, cols) start values: ``goal_value − cost`` where the goal is reachable, else ``fail_value``.

    Computed by :func:`relaxation_values` (sweeps until no value changes, far cheaper than the heap
    of Dijkstra's method on a large grid); where ``max_sweeps`` are not enough for that, by
    Dijkstra's method (:func:`shortest_path_costs`).  Both give the same values.
    """
    if not supports_shortest_path(mdp):
        shortest_path_costs(mdp)  # the clear error
    values, converged = relaxation_values(mdp, max_sweeps=max_sweeps, tolerance=0.0)
    if converged:
        return values
    cost = shortest_path_costs(mdp)
    values = np.where(np.isfinite(cost), mdp.goal_value - cost, mdp.fail_value)
    values = np.maximum(values, mdp.fail_value)  # never start below the value of giving up
    values[mdp.blocked] = mdp.fail_value
    values[mdp.arrival] = mdp.goal_value
    return values


@njit(cache=True, fastmath={"reassoc", "contract", "nsz", "arcp"})
def _relaxation_sweep(likely, rewards, vpad, discount, fixed, fail_value, row_step, col_step):
    """One in-place sweep of V(s) = max(fail, max_a r(s, a) + γ V(likely neighbour of a)); returns max |ΔV|."""
    rows, n_actions, cols = likely.shape
    residual = 0.0
    for i in range(rows):
        r = i if row_step > 0 else rows - 1 - i
        for j in range(cols):
            c = j if col_step > 0 else cols - 1 - j
            if fixed[r, c]:
                continue
            best = fail_value
            for a in range(n_actions):
                k = likely[r, a, c]
                if k < 0:
                    continue
                q = rewards[r, a, c] + discount * vpad[r + 1 + _D_ROW[k], c + 1 + _D_COL[k]]
                best = q if q > best else best
            old = vpad[r + 1, c + 1]
            vpad[r + 1, c + 1] = best
            change = abs(best - old)
            residual = change if change > residual else residual
    return residual


def relaxation_values(mdp: GridMDP, *, max_sweeps: int = 200, tolerance: float = 0.0) -> tuple[np.ndarray, bool]:
    """Values of the deterministic relaxation by in-place sweeps in four alternating orders.

    Every action goes to its most likely neighbour and earns its expected reward: V(s) =
    max(fail, max_a r(s, a) + γ V(most likely neighbour)), off the grid and in obstacles the fail
    value, at the goal the goal value.  Started from the fail value (below the answer), each
    sweep carries the goal's value along every path that runs with the sweep order, so a few
    sweeps settle the grid (the fast-sweeping idea); for a cost objective the fixed point is
    ``goal_value −`` Dijkstra's cost, clipped at the fail value.  Stops after the first sweep
    that changes no value by more than ``tolerance`` (0: none changes) or after ``max_sweeps``.
    Returns ((rows, cols) values, whether it stopped by the tolerance).  Works for any γ.
    """
    likely = likely_neighbours(mdp)
    rewards = np.ascontiguousarray(mdp.rewards)
    rows, cols = mdp.shape
    vpad = np.full((rows + 2, cols + 2), mdp.fail_value)
    vpad[1:-1, 1:-1][mdp.arrival] = mdp.goal_value
    fixed = mdp.terminal_mask()
    orders = ((1, 1), (-1, -1), (1, -1), (-1, 1))  # as windpath.solvers.gauss_seidel.SWEEP_ORDERS
    converged = False
    for sweep in range(int(max_sweeps)):
        row_step, col_step = orders[sweep % len(orders)]
        if _relaxation_sweep(likely, rewards, vpad, mdp.discount, fixed, mdp.fail_value, row_step, col_step) <= tolerance:
            converged = True
            break
    return vpad[1:-1, 1:-1], converged  # a view: no second copy of a large grid's values


@functools.cache
def load_kernels(rewards_dtype=np.float64) -> None:
    """Compile the Dijkstra kernels (or load them from numba's cache) once per process and rewards dtype."""
    rewards = np.zeros((1, 1, 1), rewards_dtype)
    likely = _likely_neighbours(np.zeros((1, 1, 8, 1), np.float32), rewards)
    _dijkstra_to_goal(likely, rewards, np.zeros((1, 1), np.bool_), np.ones((1, 1), np.bool_))
    _relaxation_sweep(likely, rewards, np.zeros((3, 3)), 1.0, np.zeros((1, 1), np.bool_), 0.0, 1, 1)
