"""numba kernels of the Bellman update over the stencil.

Values live in a padded array ``vpad`` of shape (rows + 2, cols + 2): the border holds the fail
value, so a neighbour off the grid needs no branch.  One sweep reads each transition mass once,
never builds a Q array, and takes the max over actions on the fly.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from ..angles import NEIGHBOUR_OFFSETS

_D_ROW = NEIGHBOUR_OFFSETS[:, 0].copy()
_D_COL = NEIGHBOUR_OFFSETS[:, 1].copy()


@njit(parallel=True, cache=True, fastmath=False)
def bellman_sweep(transitions, rewards, vpad, discount, fixed, fail_value, vpad_out, policy):
    """One Jacobi sweep: vpad_out ← max_a [r + γ Σ_k P_k V(neighbour k)]; returns max |ΔV|.

    transitions (rows, A, 8, cols) float32; rewards (rows, A, cols) float64; vpad, vpad_out
    (rows+2, cols+2) float64; fixed (rows, cols) bool — cells whose value is held (goal,
    obstacles); policy (rows, cols) int64 is written.
    """
    rows, n_actions, n_nb, cols = transitions.shape
    row_residual = np.zeros(rows)
    for r in prange(rows):
        acc = np.empty(cols)
        best = np.empty(cols)
        best_a = np.empty(cols, np.int64)
        for c in range(cols):
            best[c] = -np.inf
            best_a[c] = -1
        for a in range(n_actions):
            for c in range(cols):
                acc[c] = 0.0
            for k in range(n_nb):
                rr = r + 1 + _D_ROW[k]
                c0 = 1 + _D_COL[k]
                t = transitions[r, a, k]
                for c in range(cols):
                    acc[c] += t[c] * vpad[rr, c0 + c]
            for c in range(cols):
                q = rewards[r, a, c] + discount * acc[c]
                if q > best[c]:
                    best[c] = q
                    best_a[c] = a
        res = 0.0
        for c in range(cols):
            old = vpad[r + 1, c + 1]
            if fixed[r, c]:
                new = old
                policy[r, c] = -1
            elif best_a[c] < 0:  # no action available: the flight cannot continue from here
                new = fail_value
                policy[r, c] = -1
            else:
                new = best[c]
                policy[r, c] = best_a[c]
            vpad_out[r + 1, c + 1] = new
            d = abs(new - old)
            if d > res:
                res = d
        row_residual[r] = res
    return row_residual.max()


@njit(parallel=True, cache=True)
def q_values(transitions, rewards, vpad, discount):
    """Q[row, a, col] = r + γ Σ_k P_k V(neighbour k), for reports and policy checks."""
    rows, n_actions, n_nb, cols = transitions.shape
    q = np.empty((rows, n_actions, cols))
    for r in prange(rows):
        for a in range(n_actions):
            for c in range(cols):
                acc = 0.0
                for k in range(n_nb):
                    acc += transitions[r, a, k, c] * vpad[r + 1 + _D_ROW[k], c + 1 + _D_COL[k]]
                q[r, a, c] = rewards[r, a, c] + discount * acc
    return q
