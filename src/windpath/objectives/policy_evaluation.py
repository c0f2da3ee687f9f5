"""The exact value of a fixed policy: one sparse linear solve, (I − γ P_π) v = r_π.

Used to measure a plan under another objective than its own (the energy a time-optimal policy
spends, the time an energy-optimal one takes) on the same wind: build both MDPs with the same
action set, take one's policy, evaluate it in the other.
"""

from __future__ import annotations

import warnings

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import MatrixRankWarning, spsolve

from windpath.angles import N_DIRECTIONS, NEIGHBOUR_OFFSETS
from windpath.errors import InvalidParameterError
from windpath.mdp.grid import GridMDP

__all__ = ["evaluate_policy"]


def evaluate_policy(mdp: GridMDP, policy: np.ndarray) -> np.ndarray:
    """(rows, cols) value of following ``policy`` ((rows, cols) action indices) in ``mdp``.

    Terminal cells hold their fixed values.  A cell whose action is −1 or not available there is
    worth the fail value (the flight cannot go on).  A policy that never ends (a cycle with no way
    out under γ = 1) makes the system singular and raises :class:`InvalidParameterError`.
    """
    policy = np.asarray(policy)
    rows, cols = mdp.shape
    if policy.shape != (rows, cols):
        raise InvalidParameterError(f"policy must have shape {(rows, cols)}, got {policy.shape}")
    if np.any((policy < -1) | (policy >= mdp.n_actions)):
        raise InvalidParameterError(f"policy actions must lie in -1..{mdp.n_actions - 1}")
    values = np.full((rows, cols), mdp.fail_value)
    values[mdp.arrival] = mdp.goal_value
    a = np.where(policy >= 0, policy, 0)
    r_idx, c_idx = np.meshgrid(np.arange(rows), np.arange(cols), indexing="ij")
    reward = mdp.rewards[r_idx, a, c_idx]
    live = (policy >= 0) & np.isfinite(reward) & ~mdp.terminal_mask()
    index = -np.ones((rows, cols), np.int64)
    index[live] = np.arange(int(live.sum()))
    n = int(live.sum())
    if n == 0:
        return values
    b = reward[live].astype(np.float64)
    src, dst, mass = [], [], []
    for k in range(N_DIRECTIONS):
        p = mdp.transitions[r_idx, a, k, c_idx].astype(np.float64)[live]
        nr, nc = r_idx[live] + NEIGHBOUR_OFFSETS[k, 0], c_idx[live] + NEIGHBOUR_OFFSETS[k, 1]
        inside = (nr >= 0) & (nr < rows) & (nc >= 0) & (nc < cols)
        target = np.full(n, -1)
        target[inside] = index[nr[inside], nc[inside]]
        # mass to a terminal or dead cell adds its fixed value; mass to a live cell enters the system
        fixed_value = np.full(n, mdp.fail_value)
        fixed_value[inside] = values[nr[inside], nc[inside]]
        b += mdp.discount * np.where(target < 0, p * fixed_value, 0.0)
        keep = (target >= 0) & (p > 0)
        src.append(index[live][keep])
        dst.append(target[keep])
        mass.append(mdp.discount * p[keep])
    matrix = sp.identity(n, format="csr") - sp.csr_matrix(
        (np.concatenate(mass), (np.concatenate(src), np.concatenate(dst))), shape=(n, n)
    )
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", MatrixRankWarning)  # reported below as a user error
        solved = spsolve(matrix.tocsc(), b)
    if not np.all(np.isfinite(solved)):
        raise InvalidParameterError(
            "the policy never ends from some cells (a cycle with no way out); it has no finite value"
        )
    values[live] = solved
    return values
