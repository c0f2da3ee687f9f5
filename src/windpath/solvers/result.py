"""What every solver returns."""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from windpath.solvers.kernels import greedy_policy

__all__ = ["Solution", "greedy_solution"]


@dataclass(frozen=True)
class Solution:
    """Optimal values and the greedy policy of a grid MDP.

    Attributes:
        values: (rows, cols) float64, V*(s); the goal holds the goal value, obstacles the fail value.
        policy: (rows, cols) int64, the action maximising Eq. 16; −1 at terminal cells and where no
            action is available.
        iterations: number of full Bellman sweeps (over all actions) performed.
        residual: max |V_k − V_{k−1}| over cells after the last full sweep.
        converged: whether ``residual <= tolerance`` was reached within ``max_iter`` sweeps.
        tolerance: the stopping tolerance used.
        solve_s: wall-clock seconds spent in the solver (compilation excluded).
        method: the algorithm's name.
        evaluation_sweeps: policy-evaluation sweeps (one action per cell, ≈ 1/A of a full sweep's
            reads) done besides the full sweeps — modified policy iteration only.
        backend: the array backend that ran the sweeps ("numba", "numpy", "jax").
        threads: threads the parallel numba kernels ran on (1 for the numpy backend; for JAX,
            the count numba had, JAX managing its own).  The values do not depend on it.
        start: the start values: "zero", "fail", "shortest_path" or "initial" (given).
    """

    values: np.ndarray
    policy: np.ndarray
    iterations: int
    residual: float
    converged: bool
    tolerance: float
    solve_s: float
    method: str = "value_iteration"
    evaluation_sweeps: int = 0
    backend: str = "numba"
    threads: int = 1
    start: str = "zero"


def _interior_in_place(vpad: np.ndarray) -> np.ndarray:
    """The (rows, cols) interior of the C-contiguous padded frame ``vpad``, moved row by row to the
    front of the frame's own buffer and returned as a contiguous view of it: the solution's values
    without a second grid of float64 (128 MB at 4096²) beside the frame.  ``vpad`` is overwritten.

    Row r moves from offset (r + 1)(cols + 2) + 1 to r·cols, never past a row not yet moved.
    """
    rows, cols = vpad.shape[0] - 2, vpad.shape[1] - 2
    flat = vpad.reshape(-1)  # a view: the frame is C-contiguous
    for r in range(rows):
        src = (r + 1) * (cols + 2) + 1
        flat[r * cols : (r + 1) * cols] = flat[src : src + cols]  # numpy copies overlapping slices safely
    return flat[: rows * cols].reshape(rows, cols)


def greedy_solution(
    mdp, rewards: np.ndarray, vpad: np.ndarray, policy: np.ndarray, *, iterations: int, residual: float,
    tolerance: float, started: float, method: str, evaluation_sweeps: int = 0, threads: int = 1,
    start: str = "zero",
) -> Solution:
    """The :class:`Solution` of padded values ``vpad``, its ``policy`` made greedy for them (Eq. 16).

    ``started`` is the ``time.perf_counter()`` reading when the solve began.  ``vpad`` is used up:
    the values are moved to the front of its own buffer (:func:`_interior_in_place`).
    """
    greedy_policy(mdp.transitions, rewards, vpad, mdp.discount, mdp.terminal_mask(), policy)
    return Solution(
        values=_interior_in_place(vpad),
        policy=policy,
        iterations=iterations,
        residual=float(residual),
        converged=bool(residual <= tolerance),
        tolerance=float(tolerance),
        solve_s=time.perf_counter() - started,
        method=method,
        evaluation_sweeps=evaluation_sweeps,
        backend="numba",
        threads=threads,
        start=start,
    )
