"""The default backend: the fused multi-threaded numba sweep (:func:`~windpath.solvers.kernels.bellman_sweep`)."""

from __future__ import annotations

import numpy as np

from windpath.mdp.grid import GridMDP
from windpath.solvers.kernels import bellman_sweep, load_kernels
from windpath.solvers.start import padded_values

__all__ = ["load_kernels", "value_iteration_loop"]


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
        residual = bellman_sweep(
            mdp.transitions, rewards, vpad, mdp.discount, fixed, mdp.fail_value, vpad_next, policy, floor=mdp.value_floor
        )
        vpad, vpad_next = vpad_next, vpad
        iterations += 1
        if residual <= tolerance:
            break
    # one more evaluation of Eq. 16 makes the policy greedy with respect to the values returned
    bellman_sweep(
        mdp.transitions, rewards, vpad, mdp.discount, fixed, mdp.fail_value, vpad_next, policy, floor=mdp.value_floor
    )
    return vpad[1:-1, 1:-1].copy(), policy, iterations, float(residual)
