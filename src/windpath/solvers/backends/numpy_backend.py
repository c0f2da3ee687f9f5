"""A plain-numpy backend: the Bellman update as array expressions (a Q array per sweep).

Slower and hungrier than the numba kernel (it materialises Q, (rows, A, cols) float64); it exists
as an independent reference that the fast kernels are tested against.
"""

from __future__ import annotations

import numpy as np

from windpath.angles import NEIGHBOUR_OFFSETS
from windpath.mdp.grid import GridMDP
from windpath.solvers.start import padded_values

__all__ = ["load_kernels", "q_values", "jacobi_sweep", "value_iteration_loop"]


def q_values(transitions: np.ndarray, rewards: np.ndarray, vpad: np.ndarray, discount: float) -> np.ndarray:
    """Q (rows, A, cols) = r + γ Σ_k P_k V(neighbour k), with ``vpad`` the (rows+2, cols+2) padded values."""
    rows, _, n_nb, cols = transitions.shape
    expected = np.zeros(rewards.shape)
    for k in range(n_nb):
        d_row, d_col = NEIGHBOUR_OFFSETS[k]
        shifted = vpad[1 + d_row : 1 + d_row + rows, 1 + d_col : 1 + d_col + cols]
        expected += transitions[:, :, k, :] * shifted[:, None, :]
    with np.errstate(invalid="ignore"):
        return rewards + discount * expected


def jacobi_sweep(mdp: GridMDP, vpad: np.ndarray, fixed: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """One synchronous sweep: (new padded values, greedy policy, max |ΔV|)."""
    q = q_values(mdp.transitions, mdp.rewards, vpad, mdp.discount)
    best = q.max(axis=1)
    policy = np.argmax(q, axis=1).astype(np.int64)
    none_available = ~np.isfinite(best)
    new = np.where(none_available, mdp.fail_value, np.maximum(best, mdp.value_floor))
    old = vpad[1:-1, 1:-1]
    new = np.where(fixed, old, new)
    policy[fixed | none_available] = -1
    out = vpad.copy()
    out[1:-1, 1:-1] = new
    return out, policy, float(np.abs(new - old).max())


def load_kernels(rewards_dtype=None) -> None:
    """Nothing to prepare: this backend compiles on its first call."""


def value_iteration_loop(
    mdp: GridMDP, values: np.ndarray, tolerance: float, max_iter: int
) -> tuple[np.ndarray, np.ndarray, int, float]:
    """Jacobi sweeps until max |ΔV| ≤ tolerance or ``max_iter``; the policy is greedy in the values returned."""
    fixed = mdp.terminal_mask()
    vpad = padded_values(mdp, values)
    residual = np.inf
    iterations = 0
    while iterations < max_iter:
        vpad, _, residual = jacobi_sweep(mdp, vpad, fixed)
        iterations += 1
        if residual <= tolerance:
            break
    _, policy, _ = jacobi_sweep(mdp, vpad, fixed)
    return vpad[1:-1, 1:-1].copy(), policy, iterations, float(residual)
