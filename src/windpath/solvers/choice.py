"""Which solver a grid MDP gets by default, and why.

Every method reaches value iteration's fixed point and stops by value iteration's rule (a full
Bellman sweep that changes no value by more than the tolerance), so the choice is about speed
only; the tests check the chosen method against plain value iteration and pymdptoolbox.

* Cost objective (γ = 1, no positive reward: time, energy): modified policy iteration from the
  shortest-path start (the deterministic relaxation's values, as Dijkstra's method gives them).
  Jacobi value iteration carries the goal's value one cell per sweep (1,540 sweeps for a 1024²
  time MDP); the shortest-path start is already close everywhere and the in-place sweeps in
  alternating orders only add the effect of the spread (7 full + 44 evaluation sweeps at 1024²).
* Discounted objective (γ < 1: the paper's): modified policy iteration from the fail value.
  The pessimistic start lets each in-place sweep carry the goal's value as far as the sweep
  order allows, and the evaluation sweeps, reading one action's masses per cell, do most of the
  remaining contraction at ~1/A of a full sweep's cost (15 full + 110 evaluation sweeps at 512²,
  where value iteration takes 371).  The relaxation's values as a start save no sweep here.
* Anything else (γ = 1 with positive rewards, where no Dijkstra bound exists, or a backend other
  than numba): plain value iteration, the reference that needs no assumption.

The thread count of the parallel kernels comes from the cores free now
(:func:`~windpath.solvers.threads.choose_threads`); the answer does not depend on it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, Mapping

from windpath.errors import InvalidParameterError
from windpath.mdp.grid import GridMDP
from windpath.solvers.backends import BACKENDS
from windpath.solvers.shortest_path import supports_shortest_path
from windpath.solvers.threads import choose_threads

__all__ = ["BACKEND_CHOICES", "METHOD_CHOICES", "SolverChoice", "choose_method"]

#: names ``solve`` accepts for ``method`` and ``backend`` ("auto": :func:`choose_method`)
METHOD_CHOICES = ("auto", "value_iteration", "gauss_seidel", "policy_iteration")
BACKEND_CHOICES = ("auto", *BACKENDS)

#: evaluation sweeps per improvement sweep of the default policy iteration, by objective kind;
#: measured on the 512² paper and 1024² time MDPs (see benchmarks/sweeps_to_converge.py)
COST_EVALUATION_SWEEPS = 8
DISCOUNTED_EVALUATION_SWEEPS = 8


@dataclass(frozen=True)
class SolverChoice:
    """A solver and its settings for one MDP.

    Attributes:
        method: a key of :data:`windpath.solvers.METHODS`.
        backend: the array backend ("numba", "numpy", "jax"); only value iteration has others
            than numba.
        kwargs: keywords for the solver (start, evaluation_sweeps, threads, ...); read-only.
        reason: one sentence saying why, for logs and reports.
    """

    method: str
    backend: str
    kwargs: Mapping[str, Any] = field(default_factory=dict)
    reason: str = ""

    def __post_init__(self) -> None:
        if self.method not in METHOD_CHOICES[1:]:
            raise InvalidParameterError(
                f"unknown solver method {self.method!r}; choose one of: {', '.join(METHOD_CHOICES[1:])}"
            )
        if self.backend not in BACKENDS:
            raise InvalidParameterError(f"backend must be one of {', '.join(BACKENDS)}; got {self.backend!r}")
        if self.method != "value_iteration" and self.backend != "numba":
            raise InvalidParameterError(
                f"method {self.method!r} runs on the numba backend only; backend {self.backend!r} "
                "runs value_iteration"
            )
        object.__setattr__(self, "kwargs", MappingProxyType(dict(self.kwargs)))


def choose_method(mdp: GridMDP, backend: str = "auto", threads: int | None = None) -> SolverChoice:
    """The fastest method verified equal to value iteration on ``mdp`` (see the module docstring).

    ``backend`` other than "auto"/"numba" leaves value iteration as the only method; ``threads``
    (None: the cores free now) is passed on to the solver.
    """
    if backend not in BACKEND_CHOICES:
        raise InvalidParameterError(f"backend must be one of {', '.join(BACKEND_CHOICES)}; got {backend!r}")
    threads = choose_threads(mdp.n_states) if threads is None else threads
    if backend not in ("auto", "numba"):
        return SolverChoice("value_iteration", backend, {"backend": backend, "threads": threads},
                            f"backend {backend!r} runs value iteration only")
    if supports_shortest_path(mdp):
        return SolverChoice(
            "policy_iteration", "numba",
            {"start": "shortest_path", "evaluation_sweeps": COST_EVALUATION_SWEEPS, "threads": threads},
            "cost objective (γ = 1, no positive reward): modified policy iteration from the Dijkstra start",
        )
    if mdp.discount < 1.0:
        return SolverChoice(
            "policy_iteration", "numba",
            {"start": "fail", "evaluation_sweeps": DISCOUNTED_EVALUATION_SWEEPS, "threads": threads},
            f"discounted objective (γ = {mdp.discount:g}): modified policy iteration from the fail value",
        )
    return SolverChoice(
        "value_iteration", "numba", {"backend": "numba", "threads": threads},
        "γ = 1 with positive rewards: no Dijkstra bound, plain value iteration",
    )
