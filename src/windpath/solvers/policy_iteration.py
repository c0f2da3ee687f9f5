"""Modified policy iteration: greedy improvement, then cheap evaluation sweeps of that policy.

A full Bellman sweep reads every action's masses (A · 8 per cell).  Once the greedy policy is
known, evaluating it needs one action's masses per cell, swept up to ``evaluation_sweeps`` times
in place, in the four alternating orders of :mod:`~windpath.solvers.gauss_seidel` — each such
sweep reads 1/A of the data.  On a grid whose policy stencil is small (at most
:data:`GATHER_MAX_BYTES`), the improvement sweep copies it into a (rows, 1, 8, cols) array on
the way, which then stays in cache; on a larger grid the evaluation reads each cell's masses
from the full stencil instead (:func:`~windpath.solvers.kernels.indexed_evaluation_sweep`), the
same values to the bit without the copy (512 MB on a 4096² grid), whose upkeep there costs
about the time that it saves.  The loop stops when a full (improvement) sweep changes no value
by more than the tolerance, so the answer satisfies the same stopping rule as value iteration.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from windpath.errors import InvalidParameterError
from windpath.mdp.grid import GridMDP
from windpath.solvers import shortest_path
from windpath.solvers.gauss_seidel import SWEEP_ORDERS
from windpath.solvers.kernels import (
    bellman_sweep,
    evaluation_sweep,
    gauss_seidel_sweep,
    indexed_evaluation_sweep,
    load_kernels,
    policy_stencil,
)
from windpath.solvers.result import Solution, greedy_solution
from windpath.solvers.start import padded_start, resolve_start
from windpath.solvers.threads import check_threads, numba_threads
from windpath.solvers.value_iteration import check_stopping

__all__ = ["GATHER_MAX_BYTES", "policy_iteration"]

#: largest policy stencil (rows · 8 · cols float32) gathered for the evaluation sweeps.  Measured
#: on a 2-core machine: at 1024² (32 MB, in cache) the gathered and the indexed solve tie; at 4096²
#: the gathered evaluation sweep takes 75 ms against 198 ms, and keeping the copy adds about as
#: much to each improvement sweep
GATHER_MAX_BYTES = 64 * 2**20


def policy_iteration(
    mdp: GridMDP,
    *,
    tolerance: float = 1e-6,
    max_iter: int = 10_000,
    initial: np.ndarray | None = None,
    start: str = "auto",
    evaluation_sweeps: int = 8,
    improvement: str = "gauss_seidel",
    threads: int | None = None,
    on_sweep: Callable[[int, float], None] | None = None,
) -> Solution:
    """Solve ``mdp`` by modified policy iteration.

    Args:
        tolerance: stop when an improvement sweep changes no value by more than this.
        max_iter: most improvement sweeps.
        initial, start: start values (see :func:`~windpath.solvers.start.start_values`).
        evaluation_sweeps: in-place evaluation sweeps of each greedy policy (0 = no evaluation).
        improvement: "gauss_seidel" (in place, alternating orders; default) or "jacobi"
            (synchronous, multi-threaded) improvement sweeps.
        threads: threads of the parallel kernels (None: the free cores, see
            :mod:`~windpath.solvers.threads`); the answer does not depend on it.
        on_sweep: called as ``on_sweep(improvement_sweeps, residual)`` after every improvement
            sweep (for progress).
    """
    check_stopping(tolerance, max_iter)
    if int(evaluation_sweeps) != evaluation_sweeps or evaluation_sweeps < 0:
        raise InvalidParameterError(f"evaluation_sweeps must be a non-negative integer, got {evaluation_sweeps}")
    if improvement not in ("gauss_seidel", "jacobi"):
        raise InvalidParameterError(f"improvement must be 'gauss_seidel' or 'jacobi', got {improvement!r}")
    threads = check_threads(threads, mdp.n_states)
    start_name = resolve_start(mdp, initial, start)
    load_kernels(mdp.rewards.dtype.type)  # compile (or load from the cache) outside the solver's timing
    shortest_path.load_kernels(mdp.rewards.dtype.type)
    with numba_threads(threads):
        return _policy_iteration(
            mdp, tolerance, max_iter, initial, start, int(evaluation_sweeps), improvement, threads, start_name,
            on_sweep,
        )


def _policy_iteration(
    mdp, tolerance, max_iter, initial, start, evaluation_sweeps, improvement, threads, start_name, on_sweep
) -> Solution:
    started = time.perf_counter()
    vpad = padded_start(mdp, initial, start)
    vpad_next = vpad.copy() if improvement == "jacobi" else None  # in-place sweeps need no second frame
    fixed = mdp.terminal_mask()
    rewards = np.ascontiguousarray(mdp.rewards)
    rows, _, n_nb, cols = mdp.transitions.shape
    if rows * n_nb * cols * 4 <= GATHER_MAX_BYTES:
        # held cells are skipped by the gathering sweep: zero masses, no action
        p_policy = np.zeros((rows, 1, n_nb, cols), np.float32)
        r_policy = np.full((rows, 1, cols), -np.inf)
    else:
        p_policy = r_policy = None
    policy = np.full(mdp.shape, -1, dtype=np.int64)
    residual = np.inf
    iterations = 0
    n_eval = 0
    while iterations < max_iter:
        if improvement == "jacobi":
            residual = bellman_sweep(
                mdp.transitions, rewards, vpad, mdp.discount, fixed, mdp.fail_value, vpad_next, policy,
                floor=mdp.value_floor,
            )
            vpad, vpad_next = vpad_next, vpad
        else:
            row_step, col_step = SWEEP_ORDERS[iterations % len(SWEEP_ORDERS)]
            residual = gauss_seidel_sweep(
                mdp.transitions, rewards, vpad, mdp.discount, fixed, mdp.fail_value, row_step, col_step, policy,
                p_policy, r_policy, floor=mdp.value_floor,
            )
        iterations += 1
        if on_sweep is not None:
            on_sweep(iterations, residual)
        if residual <= tolerance:
            break
        if improvement == "jacobi" and p_policy is not None:
            policy_stencil(mdp.transitions, rewards, policy, p_policy, r_policy)
        for i in range(evaluation_sweeps):
            # start each evaluation where the improvement sweep left off in the cycle of orders
            row_step, col_step = SWEEP_ORDERS[(iterations + i) % len(SWEEP_ORDERS)]
            n_eval += 1
            if p_policy is None:
                change = indexed_evaluation_sweep(
                    mdp.transitions, rewards, policy, vpad, mdp.discount, fixed, mdp.fail_value, row_step, col_step,
                    mdp.value_floor,
                )
            else:
                change = evaluation_sweep(
                    p_policy, r_policy, vpad, mdp.discount, fixed, mdp.fail_value, row_step, col_step, mdp.value_floor
                )
            if change <= tolerance:
                break
    del p_policy, r_policy, vpad_next  # before the greedy sweep's copy of the values: a lower peak
    return greedy_solution(
        mdp, rewards, vpad, policy, iterations=iterations, residual=residual, tolerance=tolerance,
        started=started, method="policy_iteration", evaluation_sweeps=n_eval, threads=threads, start=start_name,
    )
