"""Solving an MDP over levels with the two-dimensional solvers.

The stacked GridMDP of :mod:`windpath.mdp.levels` holds the level-change action's reward fixed.
:func:`solve_levels` solves it by the method :func:`windpath.solvers.solve` chooses, with the
level changes first unavailable (each level on its own), then again and again with the
level-change rewards refreshed from the last values, each solve starting from them:

* the first solve's values are below the optimum (fewer options), and each refresh can only raise
  the level-change rewards, so the values rise monotonically to the optimum (a value iteration
  over the level changes whose inner steps are exact two-dimensional solves);
* it stops when a solve, started from the last values with the rewards they imply, stops after
  its first full sweep: one Bellman sweep of the three-dimensional problem changed no value by
  more than the tolerance — the same stopping rule as value iteration.

Before each refresh the values are raised by the level changes alone to their fixed point
(:meth:`~windpath.mdp.levels.LevelMDP.vertical_closure`, cheap array operations), so a climb of
several levels over one cell costs one refresh, not one per level.  The solves after the first
need not converge: from values below the optimum, modified policy
iteration's sweeps only raise them and never past it, so each refresh runs at most
``refresh_sweeps`` full sweeps (with their evaluation sweeps) before the level-change rewards are
refreshed again — modified policy iteration over the whole three-dimensional problem, whose
level-change action is brought up to date every few sweeps.  The stopping rule is unchanged.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from windpath.errors import InvalidParameterError
from windpath.mdp.levels import LevelMDP
from windpath.solvers import Solution, solve

__all__ = ["LevelSolution", "solve_levels"]


@dataclass(frozen=True)
class LevelSolution:
    """Values and policy over levels.

    Attributes:
        values: (L, R, C) V*(level, row, col).
        policy: (L, R, C) action per state; the level-change action is ``A − 1``; −1 where none.
        vertical_choice: (L, R, C) what the level-change action does there (``CLIMB``, ``DESCEND``,
            ``ARRIVE``; :mod:`windpath.mdp.levels`).
        solution: the last two-dimensional Solution of the stack.
        solves: how many stacked solves ran; sweeps: full sweeps over all of them.
        held_values: (L, R, C) the first solve's values: each level on its own, no level change.
        converged: whether a three-dimensional sweep changed nothing beyond the tolerance.
        solve_s: wall-clock seconds.
        stacked_values, stacked_policy: (rows, C) the same on the stack.
    """

    values: np.ndarray
    policy: np.ndarray
    vertical_choice: np.ndarray
    solution: Solution
    solves: int
    sweeps: int
    converged: bool
    solve_s: float
    held_values: np.ndarray = field(repr=False, default=None)  # type: ignore[assignment]
    stacked_values: np.ndarray = field(repr=False, default=None)  # type: ignore[assignment]
    stacked_policy: np.ndarray = field(repr=False, default=None)  # type: ignore[assignment]


def solve_levels(
    level_mdp: LevelMDP,
    method: str = "auto",
    backend: str = "auto",
    *,
    tolerance: float = 1e-6,
    max_iter: int = 10_000,
    max_solves: int | None = None,
    refresh_sweeps: int = 2,
) -> LevelSolution:
    """Solve ``level_mdp`` (module docstring); ``max_solves`` defaults to ``max_iter``."""
    started = time.perf_counter()
    max_solves = int(max_iter) if max_solves is None else int(max_solves)
    if int(refresh_sweeps) != refresh_sweeps or refresh_sweeps < 1:
        raise InvalidParameterError(f"refresh_sweeps must be a positive integer, got {refresh_sweeps}")
    if max_solves < 1:
        raise InvalidParameterError(f"max_solves must be a positive integer, got {max_solves}")
    values = None
    solves = sweeps = 0
    converged = False
    initial = level_mdp.initial
    held = None
    mdp = None  # the stacked MDP, its level-change rewards refreshed in place
    while solves < max_solves and sweeps < max_iter:
        if values is not None:
            values = level_mdp.vertical_closure(values)
        mdp, choice = level_mdp.with_vertical(values, into=None if mdp is None else mdp.rewards)
        kwargs = {"tolerance": tolerance, "max_iter": max_iter if values is None else int(refresh_sweeps)}
        start = values if values is not None else initial
        if start is not None:
            kwargs["initial"] = start
        solution = solve(mdp, method, backend, **kwargs)
        solves += 1
        sweeps += solution.iterations
        if values is not None and solution.converged and solution.iterations == 1:
            converged = True
        values = solution.values
        if held is None:
            held = level_mdp.level_values(values).copy()
        if converged or level_mdp.n_levels == 1:
            converged = converged or solution.converged
            break
    _, choice = level_mdp.vertical_rewards(values)
    return LevelSolution(
        values=level_mdp.level_values(values).copy(),
        policy=level_mdp.level_values(solution.policy).copy(),
        vertical_choice=choice,
        solution=solution,
        solves=solves,
        sweeps=sweeps,
        converged=converged,
        solve_s=time.perf_counter() - started,
        held_values=held,
        stacked_values=values,
        stacked_policy=solution.policy,
    )
