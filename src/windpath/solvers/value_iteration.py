"""Value iteration (Eq. 15) with greedy policy extraction (Eq. 16)."""

from __future__ import annotations

import functools
import time

import numpy as np

from ..errors import InvalidParameterError
from ..mdp import GridMDP
from .kernels import bellman_sweep
from .result import Solution

__all__ = ["value_iteration", "padded_values", "initial_values"]


def initial_values(mdp: GridMDP, initial: np.ndarray | None = None) -> np.ndarray:
    """(rows, cols) start values with the terminal cells set to their fixed values."""
    values = np.zeros(mdp.shape) if initial is None else np.array(initial, dtype=np.float64)
    if values.shape != mdp.shape:
        raise InvalidParameterError(f"initial values must have shape {mdp.shape}, got {values.shape}")
    values[mdp.blocked] = mdp.fail_value
    values[mdp.goal] = mdp.goal_value
    return values


def padded_values(mdp: GridMDP, values: np.ndarray) -> np.ndarray:
    """``values`` framed by a one-cell border at the fail value (what lies off the grid)."""
    rows, cols = mdp.shape
    vpad = np.full((rows + 2, cols + 2), mdp.fail_value)
    vpad[1:-1, 1:-1] = values
    return vpad


@functools.cache
def _load_kernel() -> None:
    """Compile the sweep (or load it from numba's cache) once per process, outside any timing."""
    t = np.zeros((1, 1, 8, 1), np.float32)
    v = np.zeros((3, 3))
    bellman_sweep(t, np.zeros((1, 1, 1)), v, 0.5, np.zeros((1, 1), bool), 0.0, v.copy(), np.zeros((1, 1), np.int64))


def value_iteration(
    mdp: GridMDP,
    *,
    tolerance: float = 1e-6,
    max_iter: int = 10_000,
    initial: np.ndarray | None = None,
) -> Solution:
    """Solve ``mdp`` by synchronous (Jacobi) value iteration.

    Stops after the first sweep whose largest value change is ≤ ``tolerance``, or after exactly
    ``max_iter`` sweeps (then ``converged`` is False).  The returned policy is greedy with respect
    to the returned values.
    """
    if not (np.isfinite(tolerance) and tolerance > 0):
        raise InvalidParameterError(f"tolerance must be a positive number, got {tolerance}")
    if int(max_iter) != max_iter or max_iter < 1:
        raise InvalidParameterError(f"max_iter must be a positive integer, got {max_iter}")
    fixed = mdp.terminal_mask()
    vpad = padded_values(mdp, initial_values(mdp, initial))
    vpad_next = vpad.copy()
    policy = np.full(mdp.shape, -1, dtype=np.int64)
    rewards = np.ascontiguousarray(mdp.rewards)
    _load_kernel()
    start = time.perf_counter()
    residual = np.inf
    iterations = 0
    while iterations < max_iter:
        residual = bellman_sweep(
            mdp.transitions, rewards, vpad, mdp.discount, fixed, mdp.fail_value, vpad_next, policy
        )
        vpad, vpad_next = vpad_next, vpad
        iterations += 1
        if residual <= tolerance:
            break
    # make the policy greedy with respect to the values returned (one more evaluation of Eq. 16)
    bellman_sweep(mdp.transitions, rewards, vpad, mdp.discount, fixed, mdp.fail_value, vpad_next, policy)
    elapsed = time.perf_counter() - start
    return Solution(
        values=vpad[1:-1, 1:-1].copy(),
        policy=policy,
        iterations=iterations,
        residual=float(residual),
        converged=bool(residual <= tolerance),
        tolerance=float(tolerance),
        solve_s=elapsed,
    )
