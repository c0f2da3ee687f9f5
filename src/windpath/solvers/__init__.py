"""Solvers for :class:`~windpath.mdp.GridMDP`: plain functions returning a :class:`Solution`.

:func:`solve` runs the method :func:`choose_method` picks for the MDP, or one by name; every
method reaches the same fixed point and stops by the same rule (a full Bellman sweep that changes
no value by more than ``tolerance``).

* ``"value_iteration"`` — synchronous (Jacobi) sweeps, Eq. 15; any backend (numba, numpy, jax).
* ``"gauss_seidel"`` — in-place sweeps in four alternating orders, shortest-path start.
* ``"policy_iteration"`` — modified policy iteration: improvement sweeps + cheap evaluation sweeps.
"""

from __future__ import annotations

import inspect

from windpath.errors import InvalidParameterError
from windpath.mdp.grid import GridMDP
from windpath.solvers.choice import (
    BACKEND_CHOICES,
    METHOD_CHOICES,
    SolverChoice,
    choose_method,
)
from windpath.solvers.gauss_seidel import gauss_seidel
from windpath.solvers.policy_iteration import policy_iteration
from windpath.solvers.result import Solution
from windpath.solvers.shortest_path import shortest_path_costs, shortest_path_values
from windpath.solvers.threads import choose_threads
from windpath.solvers.value_iteration import value_iteration

__all__ = [
    "BACKEND_CHOICES",
    "METHODS",
    "METHOD_CHOICES",
    "Solution",
    "SolverChoice",
    "choose_method",
    "choose_threads",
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


def resolve_choice(mdp: GridMDP, method: str = "auto", backend: str = "auto", **kwargs) -> SolverChoice:
    """The :class:`SolverChoice` that ``solve(mdp, method, backend, **kwargs)`` runs.

    "auto" method: :func:`choose_method`, its keywords under the caller's.  An explicit method
    keeps the solver's own defaults; ``backend`` must then be "auto"/"numba" unless the method is
    value iteration.  Unknown names, and keywords the solver does not take, are refused.
    """
    if method not in METHOD_CHOICES:
        raise InvalidParameterError(f"unknown solver method {method!r}; choose one of: {', '.join(METHOD_CHOICES)}")
    if backend not in BACKEND_CHOICES:
        raise InvalidParameterError(f"backend must be one of {', '.join(BACKEND_CHOICES)}; got {backend!r}")
    if method == "auto":
        chosen = choose_method(mdp, backend, kwargs.get("threads"))
        merged = {**chosen.kwargs, **kwargs}
        choice = SolverChoice(chosen.method, chosen.backend, merged, chosen.reason)
    else:
        resolved = "numba" if backend == "auto" else backend
        if method == "value_iteration":
            kwargs = {"backend": resolved, **kwargs}
        elif resolved != "numba":
            raise InvalidParameterError(
                f"method {method!r} runs on the numba backend only; backend {backend!r} runs value_iteration"
            )
        choice = SolverChoice(method, resolved, kwargs, f"method {method!r} asked for")
    try:
        inspect.signature(METHODS[choice.method]).bind(mdp, **choice.kwargs)
    except TypeError as err:
        raise InvalidParameterError(f"solver {choice.method!r}: {err}") from None
    return choice


#: methods that call an ``on_sweep(sweeps, residual)`` after every (improvement) sweep
SWEEP_REPORTING = ("gauss_seidel", "policy_iteration")


def solve(mdp: GridMDP, method: str = "auto", backend: str = "auto", *, on_sweep=None, **kwargs) -> Solution:
    """Solve ``mdp``: by the method :func:`choose_method` picks ("auto"), or the one named.

    ``method``: "auto", "value_iteration", "gauss_seidel", "policy_iteration"; ``backend``:
    "auto", "numba", "numpy", "jax" (other than numba: value iteration only).  ``kwargs`` go to
    the solver: ``tolerance`` (stop after the first full sweep that changes no value by more),
    ``max_iter``, ``initial``, ``threads``; ``start`` (gauss_seidel, policy_iteration);
    ``evaluation_sweeps`` (policy_iteration).  ``on_sweep``: for progress, given to the method
    run if it is one of :data:`SWEEP_REPORTING` (value iteration's loop runs in its backend and
    reports nothing).  The :class:`Solution` names what ran.
    """
    choice = resolve_choice(mdp, method, backend, **kwargs)
    report = {"on_sweep": on_sweep} if on_sweep is not None and choice.method in SWEEP_REPORTING else {}
    return METHODS[choice.method](mdp, **choice.kwargs, **report)
