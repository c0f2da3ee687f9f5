"""Value iteration (Eq. 15) with greedy policy extraction (Eq. 16)."""

from __future__ import annotations

import time

import numpy as np

from windpath.errors import InvalidParameterError
from windpath.mdp.grid import GridMDP
from windpath.solvers.backends import get_backend
from windpath.solvers.result import Solution
from windpath.solvers.start import initial_values, padded_values
from windpath.solvers.threads import check_threads, numba_threads

__all__ = ["value_iteration", "padded_values", "initial_values", "check_stopping"]


def check_stopping(tolerance: float, max_iter: int) -> None:
    """Raise a clear error for a stopping rule that cannot work."""
    if not (np.isfinite(tolerance) and tolerance > 0):
        raise InvalidParameterError(f"tolerance must be a positive number, got {tolerance}")
    if int(max_iter) != max_iter or max_iter < 1:
        raise InvalidParameterError(f"max_iter must be a positive integer, got {max_iter}")


def value_iteration(
    mdp: GridMDP,
    *,
    tolerance: float = 1e-6,
    max_iter: int = 10_000,
    initial: np.ndarray | None = None,
    backend: str = "numba",
    threads: int | None = None,
) -> Solution:
    """Solve ``mdp`` by synchronous (Jacobi) value iteration.

    Stops after the first sweep whose largest value change is ≤ ``tolerance``, or after exactly
    ``max_iter`` sweeps (then ``converged`` is False).  The returned policy is greedy with respect
    to the returned values.  ``backend`` chooses the array library that runs the sweeps
    ("numba", "numpy" or "jax", see :mod:`windpath.solvers.backends`); all give the same answer.
    ``threads`` sets the numba kernel's threads (None: the free cores, see
    :mod:`~windpath.solvers.threads`); the numpy backend runs on one.
    """
    check_stopping(tolerance, max_iter)
    threads = 1 if backend == "numpy" else check_threads(threads, mdp.n_states)
    module = get_backend(backend)
    module.load_kernels(mdp.rewards.dtype.type)  # compile (or load from the cache) outside the solver's timing
    values = initial_values(mdp, initial)
    with numba_threads(threads):
        start = time.perf_counter()
        values, policy, iterations, residual = module.value_iteration_loop(
            mdp, values, float(tolerance), int(max_iter)
        )
        elapsed = time.perf_counter() - start
    return Solution(
        values=values,
        policy=policy,
        iterations=iterations,
        residual=residual,
        converged=bool(residual <= tolerance),
        tolerance=float(tolerance),
        solve_s=elapsed,
        method="value_iteration",
        backend=backend,
        threads=threads,
        start="zero" if initial is None else "initial",
    )
