"""Solvers for :class:`~windpath.mdp.grid.GridMDP`: plain functions returning a :class:`Solution`.

:func:`solve` picks one by name; every method reaches the same fixed point to the tolerance.

* ``"value_iteration"`` — synchronous (Jacobi) sweeps, Eq. 15; any backend (numba, numpy, jax).
* ``"gauss_seidel"`` — in-place sweeps in four alternating orders, shortest-path start.
* ``"policy_iteration"`` — modified policy iteration: improvement sweeps + cheap evaluation sweeps.
"""

from __future__ import annotations

import inspect

from windpath.errors import InvalidParameterError
from windpath.mdp.grid import GridMDP
from windpath.solvers.gauss_seidel import gauss_seidel
from windpath.solvers.policy_iteration import policy_iteration
from windpath.solvers.result import Solution
from windpath.solvers.shortest_path import shortest_path_costs, shortest_path_values
from windpath.solvers.value_iteration import value_iteration

__all__ = [
    "METHODS",
    "Solution",
    "gauss_seidel",
    "policy_iteration",
    "shortest_path_costs",
    "shortest_path_values",
    "solve",
    "value_iteration",
]

METHODS = {
    "value_iteration": value_iteration,
    "gauss_seidel": gauss_seidel,
    "policy_iteration": policy_iteration,
}


def solve(mdp: GridMDP, method: str = "value_iteration", **kwargs) -> Solution:
    """Solve ``mdp`` with the algorithm called ``method``; ``kwargs`` go to that solver.

    Common keywords: ``tolerance``, ``max_iter``, ``initial``; ``backend`` (value iteration);
    ``start`` (gauss_seidel, policy_iteration); ``evaluation_sweeps`` (policy_iteration).
    """
    try:
        solver = METHODS[method]
    except KeyError:
        raise InvalidParameterError(f"unknown solver method {method!r}; choose one of: {', '.join(METHODS)}") from None
    try:
        inspect.signature(solver).bind(mdp, **kwargs)
    except TypeError as err:
        raise InvalidParameterError(f"solver {method!r}: {err}") from None
    return solver(mdp, **kwargs)
