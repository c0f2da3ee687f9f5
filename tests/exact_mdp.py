"""The exact optimum of a small grid MDP, from a dense matrix and linear solves: an answer the
solvers are tested against that shares none of their code."""

from __future__ import annotations

import numpy as np

from windpath.angles import NEIGHBOUR_OFFSETS


def dense(mdp):
    """Dense P (A, S, S + 1) and R (A, S) read straight off the stencil; state S is 'off the grid'."""
    rows, n_actions, _, cols = mdp.transitions.shape
    n = rows * cols
    p = np.zeros((n_actions, n, n + 1))
    for r in range(rows):
        for c in range(cols):
            for a in range(n_actions):
                for k, (dr, dc) in enumerate(NEIGHBOUR_OFFSETS):
                    rr, cc = r + dr, c + dc
                    inside = 0 <= rr < rows and 0 <= cc < cols
                    p[a, r * cols + c, rr * cols + cc if inside else n] += mdp.transitions[r, a, k, c]
    return p, mdp.rewards.transpose(1, 0, 2).reshape(n_actions, n)


def exact_optimum(mdp) -> tuple[np.ndarray, np.ndarray]:
    """Policy iteration with exact linear solves: the optimal values (S,) to machine precision and
    the policy (S,), every arrival cell fixed at the goal value and every obstacle at the fail value."""
    p, r = dense(mdp)
    n = r.shape[1]
    terminal = mdp.terminal_mask().ravel()
    free = ~terminal
    fixed_v = np.append(np.where(mdp.arrival.ravel(), mdp.goal_value, mdp.fail_value), mdp.fail_value)
    policy = np.zeros(n, dtype=int)
    for _ in range(100):
        p_pi = p[policy, np.arange(n)]  # (S, S + 1)
        r_pi = r[policy, np.arange(n)]
        a_mat = np.eye(n)[free][:, free] - mdp.discount * p_pi[free][:, np.r_[free, False]]
        b = r_pi[free] + mdp.discount * p_pi[free][:, np.r_[terminal, True]] @ fixed_v[np.r_[terminal, True]]
        v = fixed_v.copy()
        v[:n][free] = np.linalg.solve(a_mat, b)
        new = (r + mdp.discount * p @ v).argmax(axis=0)
        if np.array_equal(new[free], policy[free]):
            return v[:n], policy
        policy = new
    raise AssertionError("policy iteration did not stabilise")
