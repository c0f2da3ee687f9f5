"""Run several planners on one problem and compare them on the same wind and the same evaluation.

Planners:
    * ``straight_line``: the straight leg from start to goal (flown as a path);
    * ``paper_mdp``: the paper's MDP (Eq. 13 reward), its policy flown with the heading model;
    * ``time_mdp`` / ``energy_mdp``: the expected-time / expected-energy MDPs
      (:mod:`windpath.objectives.time`, :mod:`windpath.objectives.energy`), policies flown by an
      aim pilot: re-decided in every cell, toward an any-angle aim point, by the rule that flies
      the plan cheaper in the mean wind (:mod:`windpath.evaluation.simulation.rehearsal`);
    * ``shortest_path``: the deterministic cheapest path on the mean wind
      (:func:`windpath.paths.baselines.shortest_path`; time cost unless asked for energy), smoothed,
      flown as a path.

Every MDP planner runs through the one plan step (:func:`windpath.workflows.plan.plan`): its
*path* is the most-likely grid path of the policy and its route the plan step's flown route (exact
ends, shortcut, refined); the baselines' routes are their grid paths shortcut
(:func:`windpath.paths.smoothing.smooth_path`).  ``path_time_s`` and ``energy_wh`` are the
evaluation (:mod:`windpath.evaluation.timing`) along the grid path, ``smoothed_time_s`` along the
route.  The Monte-Carlo flights fly what the planner really hands the aircraft: the policy for an MDP
(re-decided in every cell), the smoothed polyline for a path planner.

A planner that cannot run (no route for the shortest path) is skipped with a note (the result has
``skipped=True``), so a comparison runs with whatever planners exist.
"""

from __future__ import annotations

import contextlib
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass, replace

import numpy as np

from windpath.errors import InvalidParameterError, UnreachableGoalError
from windpath.evaluation.simulation import (
    FlightResults,
    PathPilot,
    PolicyPilot,
    SimulationSettings,
    rehearsed_aim_pilot,
    simulate_flights,
)
from windpath.evaluation.timing import PathTiming, time_along_polyline
from windpath.paths.baselines import shortest_path
from windpath.paths.route import timing_at_airspeeds
from windpath.paths.smoothing import smooth_path
from windpath.solvers.threads import choose_threads
from windpath.vehicle.model import Vehicle
from windpath.wind.field import WindField
from windpath.workflows.plan import PlanSettings, Problem, plan

__all__ = ["PLANNERS", "PlannerResult", "compare_planners"]

PLANNERS = ("straight_line", "paper_mdp", "time_mdp", "energy_mdp", "shortest_path")

# planner name -> (module, builder) of its MDP
#: the MDP planners and their objectives (in windpath.objectives.OBJECTIVES)
_MDP_OBJECTIVES = {"paper_mdp": "paper", "time_mdp": "time", "energy_mdp": "energy"}


@dataclass(frozen=True)
class PlannerResult:
    """One planner's path, its evaluation, and its Monte-Carlo flights.

    Attributes:
        name: the planner's name (one of :data:`PLANNERS`).
        cells: (n, 2) grid path [row, col] (the straight line: start and goal only).
        points_m: (m, 2) the smoothed path's vertices, x, y metres.
        reached: whether the grid path reaches the goal.
        path_time_s: time along the grid path on the mean wind, s (inf when not reached).
        energy_wh: energy along the grid path, Wh.
        smoothed_time_s: time along the smoothed path, s.
        mc: the Monte-Carlo flights (None when skipped or nothing could be flown).
        skipped: True when the planner could not run (see ``note``).
        note: why it was skipped, or what else a reader should know ("" otherwise).
    """

    name: str
    cells: np.ndarray
    points_m: np.ndarray
    reached: bool
    path_time_s: float
    energy_wh: float
    smoothed_time_s: float
    mc: FlightResults | None = None
    skipped: bool = False
    note: str = ""

    @property
    def mc_arrival_probability(self) -> float:
        return self.mc.arrival_probability if self.mc is not None else float("nan")

    @property
    def mc_mean_time_s(self) -> float:
        return self.mc.mean_time_s if self.mc is not None else float("nan")

    @property
    def mc_mean_energy_wh(self) -> float:
        return self.mc.mean_energy_wh if self.mc is not None else float("nan")

    def summary(self) -> dict:
        """Plain numbers for reports (JSON-ready)."""
        return {
            "name": self.name,
            "skipped": self.skipped,
            "note": self.note,
            "reached": self.reached,
            "cells": self.cells.tolist(),
            "path_time_s": self.path_time_s,
            "energy_wh": self.energy_wh,
            "smoothed_time_s": self.smoothed_time_s,
            "mc": None if self.mc is None else self.mc.summary(),
        }


def _skipped(name: str, start, note: str) -> PlannerResult:
    cells = np.array([start], np.int64)
    return PlannerResult(
        name, cells, np.zeros((0, 2)), False, float("nan"), float("nan"), float("nan"), None, True, note
    )


def _result(name, cells, grid: PathTiming | None, points, route_time_s: float, note="") -> PlannerResult:
    """The planner's result, before its flights, from the flight along its grid path (None: it
    does not reach the goal) and its route's ``points`` and time."""
    reached = grid is not None
    path_t, energy = (grid.time_s, grid.energy_wh) if reached else (float("inf"), float("inf"))
    return PlannerResult(name, cells, points, reached, path_t, energy, route_time_s if reached else float("inf"),
                         note=note)


def compare_planners(
    wind: WindField,
    vehicle: Vehicle,
    start,
    goal,
    *,
    planners=PLANNERS,
    n_flights: int = 1000,
    rng: np.random.Generator,
    blocked: np.ndarray | None = None,
    settings: SimulationSettings = SimulationSettings(),
    objectives: dict | None = None,
    shortest_path_objective: str = "time",
    airspeeds_mps=None,
    solver_tolerance: float = 1e-6,
    refine: bool = True,
) -> dict[str, PlannerResult]:
    """Plan with each of ``planners``, evaluate the paths, and fly ``n_flights`` Monte-Carlo flights each.

    Args:
        wind, vehicle: the problem; ``wind``'s σ drives the flights' gusts.
        start, goal: (row, col) cells.
        planners: names from :data:`PLANNERS`, in the order wanted.
        n_flights: Monte-Carlo flights per planner.
        rng: source of randomness.  Every planner's flights use the same child seed (common random
            numbers: the same gust processes wherever their flights visit the same cells), which
            keeps the differences between planners free of most sampling noise; adding a planner
            does not change the others' flights.
        blocked: (rows, cols) obstacle cells.
        settings: simulation settings.
        objectives: optional settings object per MDP planner name, e.g. ``{"paper_mdp":
            PaperObjective(goal_reward=3000)}``, passed to its builder as ``objective``.
        shortest_path_objective: the baseline's leg cost, "time" or "energy".
        airspeeds_mps: airspeeds the baseline may choose per leg (default: the vehicle's).
        solver_tolerance: the solver's stopping tolerance.
        refine: whether the MDP planners' routes are refined continuously (as ``windpath plan``
            flies them) or only shortcut.

    Returns:
        planner name → :class:`PlannerResult`, in the order of ``planners``.
    """
    unknown = [p for p in planners if p not in PLANNERS]
    if unknown:
        raise InvalidParameterError(f"unknown planner(s) {unknown}; choose from: {', '.join(PLANNERS)}")
    if not isinstance(rng, np.random.Generator):
        raise InvalidParameterError("rng must be a numpy.random.Generator, e.g. numpy.random.default_rng(seed)")
    objectives = {} if objectives is None else dict(objectives)
    start = tuple(int(v) for v in start)
    goal = tuple(int(v) for v in goal)
    seed = int(rng.integers(2**63))
    children = {name: np.random.default_rng(seed) for name in planners}

    # each planner's flights have their own generator and the flight kernel releases the GIL, so
    # on free cores they fly in threads while the next planner plans: the same flights, sooner
    workers = choose_threads()
    with ThreadPoolExecutor(workers, "windpath-flights") if workers > 1 else contextlib.nullcontext() as pool:

        def fly(pilot, child):
            args = (wind, vehicle, pilot, start, goal)
            kwargs = {"n_flights": n_flights, "rng": child, "blocked": blocked, "settings": settings}
            return simulate_flights(*args, **kwargs) if pool is None else pool.submit(simulate_flights, *args, **kwargs)

        results: dict[str, PlannerResult] = {}
        flights: dict[str, FlightResults | Future] = {}  # a Future while the flights fly in the pool
        for name in planners:
            child = children[name]
            if name == "straight_line":
                cells = np.array([start, goal], np.int64)
                points = wind.cell_centre_m(cells)
                timing = time_along_polyline(wind, vehicle, points)
                results[name] = PlannerResult(
                    name, cells, points, timing.feasible, timing.time_s, timing.energy_wh, timing.time_s,
                    note="it ignores obstacles" if blocked is not None and np.any(blocked) else "",
                )
                flights[name] = fly(PathPilot(points), child)
            elif name == "shortest_path":
                try:
                    best = shortest_path(
                        wind,
                        vehicle,
                        start,
                        goal,
                        objective=shortest_path_objective,
                        blocked=blocked,
                        airspeeds_mps=airspeeds_mps,
                    )
                except UnreachableGoalError as error:
                    results[name] = _skipped(name, start, str(error))
                    continue
                centres = wind.cell_centre_m(best.cells)
                speeds = np.full(len(centres) - 1, vehicle.airspeed_mps) if best.leg_airspeeds_mps is None \
                    else np.asarray(best.leg_airspeeds_mps, float)
                points = smooth_path(wind, vehicle, best.cells, blocked)
                results[name] = _result(
                    name, best.cells, timing_at_airspeeds(wind, vehicle, centres, speeds), points,
                    time_along_polyline(wind, vehicle, points).time_s,
                )
                flights[name] = fly(PathPilot(points), child)
            else:
                # the comparison's evaluation (and the simulated flights' gusts) takes the wind cell by cell
                plan_settings = PlanSettings(
                    objective=objectives.get(name, _MDP_OBJECTIVES[name]), tolerance=solver_tolerance, refine=refine,
                    wind_model="cells",
                )
                try:
                    result = plan(Problem.from_cells(wind, vehicle, start, goal, blocked), plan_settings)
                except UnreachableGoalError as error:
                    results[name] = _skipped(name, start, str(error))
                    continue
                mdp, solution, path = result.mdp, result.solution, result.path
                note = "" if solution.converged else f"{solution.method} did not converge (residual {solution.residual:.3g})"
                if not path.reached:
                    note = f"most-likely path: {path.reason}" + (f"; {note}" if note else "")
                if int(solution.policy[start]) >= 0 or start == goal:
                    if name == "paper_mdp":  # the paper's planner is flown as published: hold the heading
                        pilot = PolicyPilot(mdp, solution)
                    else:
                        pilot, rule = rehearsed_aim_pilot(
                            mdp, solution, wind, vehicle, start, blocked=blocked, settings=settings
                        )
                        note = f"aim rule: {rule}" + (f"; {note}" if note else "")
                    flights[name] = fly(pilot, child)
                else:
                    note = "the policy has no action at the start; no flights" + (f"; {note}" if note else "")
                points = result.route_m if path.reached else wind.cell_centre_m(path.cells)
                results[name] = _result(name, path.cells, result.grid_timing, points, result.time_s, note)
    # every flight is done once the pool has closed
    done = {name: f.result() if isinstance(f, Future) else f for name, f in flights.items()}
    return {name: replace(r, mc=done[name]) if name in done else r for name, r in results.items()}
