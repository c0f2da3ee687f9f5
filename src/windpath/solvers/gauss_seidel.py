"""Gauss-Seidel value iteration in alternating sweep orders (fast sweeping).

Each sweep updates the values in place, so a cell already sees the new values of the cells
visited before it.  The sweeps cycle through four orders — rows south→north and north→south,
each with columns west→east and east→west — so information travels from the goal across the
grid in a handful of sweeps whatever the direction, where Jacobi value iteration moves it one
cell per sweep (it needs more sweeps than the grid is wide when γ = 1).  The fixed point is the
same as value iteration's.  By default, cost objectives start from the deterministic
shortest-path values (:mod:`~windpath.solvers.shortest_path`).
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from windpath.mdp.grid import GridMDP
from windpath.solvers import shortest_path
from windpath.solvers.kernels import gauss_seidel_sweep, load_kernels
from windpath.solvers.result import Solution, greedy_solution
from windpath.solvers.start import padded_start, resolve_start
from windpath.solvers.threads import check_threads, numba_threads
from windpath.solvers.value_iteration import check_stopping

__all__ = ["gauss_seidel", "SWEEP_ORDERS"]

#: (row step, column step) of the four sweep orders, used in turn
SWEEP_ORDERS = ((1, 1), (-1, -1), (1, -1), (-1, 1))


def gauss_seidel(
    mdp: GridMDP,
    *,
    tolerance: float = 1e-6,
    max_iter: int = 10_000,
    initial: np.ndarray | None = None,
    start: str = "auto",
    threads: int | None = None,
    on_sweep: Callable[[int, float], None] | None = None,
) -> Solution:
    """Solve ``mdp`` by in-place sweeps in alternating orders.

    Stops after the first sweep whose largest value change is ≤ ``tolerance`` (or after
    ``max_iter`` sweeps).  ``start`` ("auto", "zero", "fail", "shortest_path") picks the start
    values when ``initial`` is not given.  The policy is greedy with respect to the values
    returned.  ``threads`` (None: the free cores, see :mod:`~windpath.solvers.threads`) run the
    sweeps' row blocks side by side and the parallel start and greedy step; the answer does not
    depend on it.  ``on_sweep(sweeps, residual)`` is called after every sweep (for progress).
    """
    check_stopping(tolerance, max_iter)
    threads = check_threads(threads, mdp.n_states)
    start_name = resolve_start(mdp, initial, start)
    load_kernels(mdp.rewards.dtype.type)  # compile (or load from the cache) outside the solver's timing
    shortest_path.load_kernels(mdp.rewards.dtype.type)
    with numba_threads(threads):
        return _gauss_seidel(mdp, tolerance, max_iter, initial, start, threads, start_name, on_sweep)


def _gauss_seidel(mdp, tolerance, max_iter, initial, start, threads, start_name, on_sweep) -> Solution:
    started = time.perf_counter()
    vpad = padded_start(mdp, initial, start)
    fixed = mdp.terminal_mask()
    rewards = np.ascontiguousarray(mdp.rewards)
    policy = np.full(mdp.shape, -1, dtype=np.int64)
    residual = np.inf
    iterations = 0
    while iterations < max_iter:
        row_step, col_step = SWEEP_ORDERS[iterations % len(SWEEP_ORDERS)]
        residual = gauss_seidel_sweep(
            mdp.transitions, rewards, vpad, mdp.discount, fixed, mdp.fail_value, row_step, col_step, policy,
            floor=mdp.value_floor,
        )
        iterations += 1
        if on_sweep is not None:
            on_sweep(iterations, residual)
        if residual <= tolerance:
            break
    return greedy_solution(
        mdp, rewards, vpad, policy, iterations=iterations, residual=residual, tolerance=tolerance,
        started=started, method="gauss_seidel", threads=threads, start=start_name,
    )
