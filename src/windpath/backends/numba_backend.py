"""The default backend: the fused multi-threaded numba sweep (:func:`~windpath.solvers.kernels.bellman_sweep`)."""

from __future__ import annotations

import functools

import numpy as np

from ..mdp import GridMDP
from ..solvers.kernels import _bellman_sweep_parallel, _bellman_sweep_serial, bellman_sweep
from ..solvers.start import padded_values

__all__ = ["load_kernels", "value_iteration_loop"]


@functools.cache
def load_kernels() -> None:
    """Compile the sweep (or load it from numba's cache) once per process, outside any timing."""
    t = np.zeros((1, 1, 8, 1), np.float32)
    v = np.zeros((3, 3))
    args = (t, np.zeros((1, 1, 1)), v, 0.5, np.zeros((1, 1), bool), 0.0, v.copy(), np.zeros((1, 1), np.int64))
    _bellman_sweep_parallel(*args)
    _bellman_sweep_serial(*args)


def value_iteration_loop(
    mdp: GridMDP, values: np.ndarray, tolerance: float, max_iter: int
) -> tuple[np.ndarray, np.ndarray, int, float]:
    """Jacobi sweeps until max |ΔV| ≤ tolerance or ``max_iter``; the policy is greedy in the values returned."""
    fixed = mdp.terminal_mask()
    vpad = padded_values(mdp, values)
    vpad_next = vpad.copy()
    policy = np.full(mdp.shape, -1, dtype=np.int64)
    rewards = np.ascontiguousarray(mdp.rewards)
    residual = np.inf
    iterations = 0
    while iterations < max_iter:
        residual = bellman_sweep(mdp.transitions, rewards, vpad, mdp.discount, fixed, mdp.fail_value, vpad_next, policy)
        vpad, vpad_next = vpad_next, vpad
        iterations += 1
        if residual <= tolerance:
            break
    # one more evaluation of Eq. 16 makes the policy greedy with respect to the values returned
    bellman_sweep(mdp.transitions, rewards, vpad, mdp.discount, fixed, mdp.fail_value, vpad_next, policy)
    return vpad[1:-1, 1:-1].copy(), policy, iterations, float(residual)
