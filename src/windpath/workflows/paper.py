"""The paper's experiments: plan, extract the path, evaluate it against the straight line.

Every solve goes through the one plan step (:func:`windpath.workflows.plan.plan`) with the
paper's objective and the paper's route: the most-likely grid path itself, timed cell by cell
(Eq. 17), neither shortcut nor refined.  Plain functions over immutable inputs; nothing here
reads or writes files.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, replace
from functools import partial

import numpy as np

from windpath.errors import InvalidParameterError
from windpath.evaluation.timing import (
    PathTiming,
    efficiency_pct,
    straight_line,
    time_along_cells,
)
from windpath.objectives.paper import PaperObjective
from windpath.paths.robust import RobustResult, plan_robust
from windpath.paths.walk import GridPath
from windpath.vehicle.model import PAPER_VEHICLE, Vehicle
from windpath.wind.field import WindField
from windpath.wind.scenarios import CASE3_ZETAS, Scenario
from windpath.workflows.compare import compare_planners
from windpath.workflows.plan import Plan, PlanSettings, Problem, plan

__all__ = ["CaseResult", "configure", "plan_paper", "run_case", "sensitivity"]

#: The paper's own Case 2 numbers (Section IV-D), shown beside ours, never used in computation.
PAPER_CASE2 = {"straight_line_time_s": 592.75, "mdp_time_s": 418.18, "efficiency_pct": 29.45}


@dataclass(frozen=True)
class CaseResult:
    """Everything one experiment produces.

    Attributes:
        scenario, vehicle, objective: the inputs.
        plan: the plan on the scenario's (mean) field: its MDP, solution and most-likely path.
        path_timing: flight along that path (None when the path does not reach the goal).
        straight: flight along the straight line from start to goal.
        efficiency_pct: Eq. 17 (NaN when the path does not reach the goal).
        robust: Case 3 only — the perturbed plans, visit counts and robust path.
        robust_timing: flight along the robust path (Case 3 only).
        planners: every planner on the same wind, evaluated and flown in Monte-Carlo flights
            (:func:`windpath.workflows.compare.compare_planners`); None when not asked for.
    """

    scenario: Scenario
    vehicle: Vehicle
    objective: PaperObjective
    plan: Plan
    path_timing: PathTiming | None
    straight: PathTiming
    efficiency_pct: float
    robust: RobustResult | None = None
    robust_timing: PathTiming | None = None
    planners: dict | None = None

    @property
    def reached(self) -> bool:
        return self.plan.path.reached


def configure(
    scenario: Scenario,
    *,
    start=None,
    goal=None,
    grid: tuple[int, int] | None = None,
    airspeed_mps: float | None = None,
    **objective_settings,
) -> tuple[Scenario, Vehicle, PaperObjective]:
    """A scenario, vehicle and objective with what a researcher varies changed (all validated).

    ``objective_settings`` are :class:`PaperObjective` fields; ``None`` values keep the defaults.
    """
    if grid is not None:
        scenario = scenario.with_grid(*grid)
    scenario = scenario.with_endpoints(start, goal)
    vehicle = PAPER_VEHICLE if airspeed_mps is None else replace(PAPER_VEHICLE, airspeed_mps=airspeed_mps)
    objective = PaperObjective(**{k: v for k, v in objective_settings.items() if v is not None})
    return scenario, vehicle, objective


def plan_paper(
    wind: WindField,
    vehicle: Vehicle,
    start,
    goal,
    objective: PaperObjective = PaperObjective(),
    *,
    method: str = "auto",
    backend: str = "auto",
    tolerance: float = 1e-6,
    max_iter: int = 10_000,
) -> Plan:
    """The paper's plan on ``wind`` from the ``start`` cell to the ``goal`` cell (grid path only)."""
    settings = PlanSettings(
        objective=objective, method=method, backend=backend, tolerance=tolerance, max_iter=max_iter,
        smooth=False, refine=False, wind_model="cells",
    )
    return plan(Problem.from_cells(wind, vehicle, start, goal), settings)


def _path_of(wind: WindField, vehicle: Vehicle, start, goal, objective: PaperObjective) -> GridPath:
    return plan_paper(wind, vehicle, start, goal, objective).path


def run_case(
    scenario: Scenario,
    vehicle: Vehicle = PAPER_VEHICLE,
    objective: PaperObjective = PaperObjective(),
    *,
    zetas=CASE3_ZETAS,
    map_fn=map,
    n_flights: int = 0,
    rng: np.random.Generator | None = None,
    method: str = "auto",
    backend: str = "auto",
) -> CaseResult:
    """Run one experiment: plan on the mean field; for a robust scenario also over the ζ fields.

    With ``n_flights`` > 0 every planner of :mod:`windpath.workflows.compare` is also run on the field and
    flown ``n_flights`` times (randomness from ``rng``).  ``method`` and ``backend`` choose the
    solver of the plan on the mean field (default: chosen by the MDP).
    """
    wind = scenario.wind
    plan = plan_paper(wind, vehicle, scenario.start, scenario.goal, objective, method=method, backend=backend)
    timing = plan.grid_timing
    straight = plan.straight_line_timing
    eff = efficiency_pct(straight.time_s, timing.time_s) if timing is not None else float("nan")
    robust = robust_timing = None
    if scenario.robust:
        plan_one = partial(_path_of, vehicle=vehicle, start=scenario.start, goal=scenario.goal, objective=objective)
        robust = plan_robust(wind, zetas, plan_one, scenario.start, scenario.goal, map_fn=map_fn)
        robust_timing = time_along_cells(wind, vehicle, robust.robust.cells)
    planners = None
    if n_flights > 0:
        if rng is None:
            raise InvalidParameterError("simulated flights need a random generator: pass rng")
        planners = compare_planners(
            wind, vehicle, scenario.start, scenario.goal, n_flights=n_flights, rng=rng,
            objectives={"paper_mdp": objective},
        )
    return CaseResult(scenario, vehicle, objective, plan, timing, straight, eff, robust, robust_timing, planners)


def sensitivity(
    scenario: Scenario,
    vehicle: Vehicle = PAPER_VEHICLE,
    objective: PaperObjective = PaperObjective(),
    *,
    goal_rewards=(300.0, 500.0, 1000.0, 2000.0, 3000.0),
    discounts=(0.9, 0.95, 0.98),
    sigmas_omega_deg=(10.0, 20.0, 30.0),
) -> list[dict]:
    """Eq. 17 efficiency over a grid of the parameters the paper leaves unstated.

    Returns one row per (goal reward, γ, σ_ω) with ``reached`` and ``efficiency_pct`` (NaN when the
    policy does not reach the goal).
    """
    straight = straight_line(scenario.wind, vehicle, scenario.start, scenario.goal)
    rows = []
    for goal_reward, gamma, sigma in itertools.product(goal_rewards, discounts, sigmas_omega_deg):
        obj = replace(objective, goal_reward=goal_reward, discount=gamma, sigma_omega_deg=sigma)
        path = _path_of(scenario.wind, vehicle, scenario.start, scenario.goal, obj)
        eff = float("nan")
        if path.reached:
            eff = efficiency_pct(straight.time_s, time_along_cells(scenario.wind, vehicle, path.cells).time_s)
        rows.append(
            {
                "goal_reward": goal_reward,
                "gamma": gamma,
                "sigma_omega_deg": sigma,
                "reached": path.reached,
                "reason": path.reason,
                "efficiency_pct": None if np.isnan(eff) else round(eff, 3),
            }
        )
    return rows
