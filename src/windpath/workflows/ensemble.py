"""Plan an ensemble forecast member by member: the robust route, and the risk of every candidate.

1. **mean**: the ensemble mean (its spread as σ) through the one plan step — the mean-field route;
2. **members**: every member's own field through the same step, each a task (in this process,
   or on Dask: :func:`windpath.workflows.distributed.submitted`, started before the mean's plan
   so that the workers plan while this process plans the mean) — each member's own route;
3. **robust**: count how many members' grid paths visit each cell and take the cheapest path
   through the most visited cells (the paper's Case 3 construction,
   :func:`windpath.paths.robust.robust_path`), flown and refined in the mean field like every
   route (:func:`windpath.paths.route.flown_route`), at the vehicle's airspeed;
4. **risk**: fly every candidate — robust, mean-field, each member's own — in every member's
   field, in this process (each distinct route once; the interpolated wind's compiled route
   time, :func:`windpath.evaluation.interpolated.route_time_s`) and summarise it across the
   members (:func:`windpath.evaluation.ensemble.spread_of_flights`);
5. **choice**: the candidate that arrives in the most members, then has the least chosen
   statistic ("mean", "p95" or "worst") of the objective's quantity (energy for the energy
   objective, time otherwise), then comes first in the order robust, mean-field, members — so
   the choice changes only where the statistics differ.

The solvers are deterministic, so the result is the same however the members are run.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from windpath.errors import InvalidParameterError, UnreachableGoalError
from windpath.evaluation.ensemble import FlightSpread, spread_of_flights
from windpath.evaluation.interpolated import route_time_s
from windpath.evaluation.timing import PathTiming
from windpath.inputs.schema import ENSEMBLE_CHOICES  # the statistics of [planner] ensemble_choice
from windpath.paths.robust import robust_path, visit_counts
from windpath.paths.route import FlownRoute, flown_route, timing_at_airspeeds
from windpath.paths.walk import GridPath
from windpath.progress import NullProgress
from windpath.vehicle.model import Vehicle
from windpath.wind.field import WindField
from windpath.workflows.distributed import submitted
from windpath.workflows.plan import Plan, PlanSettings, Problem, plan

__all__ = [
    "ENSEMBLE_CHOICES",
    "MemberPlan",
    "Candidate",
    "EnsemblePlan",
    "plan_member",
    "plan_ensemble",
    "choose",
]

_CHOICE_TEXT = {"mean": "mean", "p95": "95th-percentile", "worst": "worst-member"}


@dataclass(frozen=True)
class MemberTask:
    """One member's plan: the problem with the member's wind, and the settings."""

    problem: Problem
    settings: PlanSettings


@dataclass(frozen=True)
class MemberPlan:
    """What a member's task sends back (no MDP: its arrays stay on the worker).

    Attributes:
        path: the most-likely grid path (None when the plan step refused the member).
        grid_speeds_mps: (n − 1,) the airspeed of each leg of the path.
        route: the member's own route (None when it does not reach the goal).
        timing: that route flown in the member's own field (None likewise).
        failure: why the member has no route ("" when it has one).
        method, iterations, converged: of the member's solve.
    """

    path: GridPath | None
    grid_speeds_mps: np.ndarray | None
    route: FlownRoute | None
    timing: PathTiming | None
    failure: str = ""
    method: str = ""
    iterations: int = 0
    converged: bool = True

    @property
    def reached(self) -> bool:
        return self.route is not None


def plan_member(task: MemberTask) -> MemberPlan:
    """Plan one member through the one plan step (what each task runs); a member without a
    route is a result, not an error."""
    try:
        result = plan(task.problem, task.settings)
    except UnreachableGoalError as err:
        return MemberPlan(None, None, None, None, failure=str(err))
    summary = dict(method=result.solution.method, iterations=result.solution.iterations,
                   converged=result.solution.converged)
    if not result.reached:
        return MemberPlan(result.path, None, None, None, failure=result.failure(), **summary)
    speeds = np.asarray(result.mdp.action_speeds_mps, dtype=np.float64)[result.path.actions]
    speeds = np.where(np.isfinite(speeds), speeds, task.problem.vehicle.airspeed_mps)
    return MemberPlan(result.path, speeds, result.route, result.route_timing, **summary)


@dataclass(frozen=True)
class FlightTask:
    """Routes to fly in one member's field."""

    wind: WindField
    vehicle: Vehicle
    routes: tuple[tuple[np.ndarray, np.ndarray], ...]
    wind_model: str


def _flight(wind: WindField, vehicle: Vehicle, points: np.ndarray, speeds: np.ndarray, wind_model: str):
    """(time s, energy Wh) of one route, each leg at its airspeed; (inf, inf) where a piece cannot be flown.

    In the interpolated wind the route's time is the compiled kernel's
    (:func:`~windpath.evaluation.interpolated.route_time_s`, the same integral as
    :func:`~windpath.paths.route.timing_at_airspeeds` to rounding, without its per-piece record):
    a 50-member ensemble flies thousands of routes.
    """
    if wind_model != "interpolated":
        timing = timing_at_airspeeds(wind, vehicle, points, speeds, wind_model=wind_model)
        return (timing.time_s, timing.energy_wh) if timing.feasible else (math.inf, math.inf)
    total_t = total_e = 0.0
    changes = np.flatnonzero(np.diff(speeds)) + 1
    for i0, i1 in zip(np.r_[0, changes], np.r_[changes, len(speeds)]):
        speed = float(speeds[i0])
        t = route_time_s(wind, speed, points[i0 : i1 + 1])
        if not math.isfinite(t):
            return math.inf, math.inf
        total_t += t
        total_e += float(vehicle.energy_wh(t, speed))
    return total_t, total_e


def fly_routes(task: FlightTask) -> np.ndarray:
    """(routes, 2) time (s) and energy (Wh) of each route in the member's field (inf where a
    piece cannot be flown)."""
    out = np.empty((len(task.routes), 2))
    for k, (points, speeds) in enumerate(task.routes):
        out[k] = _flight(task.wind, task.vehicle, np.asarray(points, float), np.asarray(speeds, float), task.wind_model)
    return out


def _advanced(value, bar):
    bar.advance()
    return value


@dataclass(frozen=True)
class Candidate:
    """A route that could be written, flown in every member.

    Attributes:
        name: "robust", "mean_field" or "member_K"; label: the same in words.
        path: its grid path; route: the route.
        times_s, energies_wh: (members,) the route flown in each member (inf where it cannot be).
        spread: those flights summarised (:class:`~windpath.evaluation.ensemble.FlightSpread`).
        same_as: the name of the first candidate with the very same route (its own name when none
            comes before it).
    """

    name: str
    label: str
    path: GridPath
    route: FlownRoute
    times_s: np.ndarray
    energies_wh: np.ndarray
    spread: FlightSpread
    same_as: str


@dataclass(frozen=True)
class EnsemblePlan:
    """The result of :func:`plan_ensemble`.

    Attributes:
        mean_plan: the plan on the ensemble mean (its MDP, solution and route).
        members: each member's own plan, in member order.
        visit_counts: (rows, cols) how many members' reaching paths pass through each cell.
        robust_path: the grid path through the most visited cells.
        candidates: robust, mean-field (when it reaches), then each reaching member's route.
        choice: the statistic chosen by ("mean", "p95", "worst"); quantity: "time_s" or "energy_wh".
        chosen: the name of the candidate written; why: one sentence saying why.
        plan: the chosen route as a :class:`~windpath.workflows.plan.Plan` on the mean field
            (the mean plan with its path, route and timings replaced): what the files are written from.
        timings_s: wall-clock seconds of each step ("mean", "members", "robust", "risk"; on a
            cluster "members" runs from the tasks' start, so it overlaps "mean").
    """

    mean_plan: Plan
    members: tuple[MemberPlan, ...]
    visit_counts: np.ndarray
    robust_path: GridPath
    candidates: tuple[Candidate, ...]
    choice: str
    quantity: str
    chosen: str
    why: str
    plan: Plan
    timings_s: dict

    def released(self) -> "EnsemblePlan":
        """This result with its mean and chosen plans released of their MDP (:meth:`Plan.released
        <windpath.workflows.plan.Plan.released>`), which no writer reads: ``windpath plan``
        writes an ensemble's files from it, as a single plan's."""
        return dataclasses.replace(self, mean_plan=self.mean_plan.released(), plan=self.plan.released())

    def candidate(self, name: str) -> Candidate:
        for c in self.candidates:
            if c.name == name:
                return c
        raise KeyError(name)

    @property
    def n_distinct_routes(self) -> int:
        return len({c.same_as for c in self.candidates})


#: waypoints closer than this (metres) are the same point: routes refined in different winds
#: that settle on one line differ by rounding
SAME_POINT_M = 1e-3


def _same_route(a: FlownRoute, b: FlownRoute) -> bool:
    return (
        a.points_m.shape == b.points_m.shape
        and np.allclose(a.points_m, b.points_m, rtol=0.0, atol=SAME_POINT_M)
        and np.array_equal(a.leg_airspeeds_mps, b.leg_airspeeds_mps)
    )


def _check_members(problem: Problem, members: Sequence[WindField]) -> list[WindField]:
    members = list(members)
    if not members:
        raise InvalidParameterError("the ensemble is empty: give at least one member's wind field")
    for k, wind in enumerate(members):
        if not isinstance(wind, WindField):
            raise InvalidParameterError(f"ensemble member {k} is a {type(wind).__name__}, not a WindField")
        same_grid = (
            wind.shape == problem.wind.shape
            and wind.cell_size_m == problem.wind.cell_size_m
            and (wind.origin_x_m, wind.origin_y_m) == (problem.wind.origin_x_m, problem.wind.origin_y_m)
        )
        if not same_grid:
            raise InvalidParameterError(f"ensemble member {k} is not on the mean field's grid")
    return members


def _the(label: str) -> str:
    """A candidate's label in a sentence: "the robust route", but "member 3's route"."""
    return label if label.startswith("member") else f"the {label}"


def _why(chosen: Candidate, candidates: Sequence[Candidate], choice: str, quantity: str, n_members: int) -> str:
    unit = "Wh" if quantity == "energy_wh" else "s"
    what = "energy" if quantity == "energy_wh" else "flight time"

    def value(c: Candidate) -> str:
        v = getattr(c.spread, quantity)[choice]
        return f"{v:.6g} {unit}" if math.isfinite(v) else "unbounded (it fails in too many members)"

    others = {c.name: c for c in candidates if c.same_as != chosen.same_as}
    beside = [f"{_the(c.label)}'s {value(c)}" for name, c in others.items() if name in ("robust", "mean_field")]
    n_arrive = int(chosen.spread.arrived.sum())
    text = (
        f"{_the(chosen.label)} has the best {_CHOICE_TEXT[choice]} {what} across the {n_members} members, "
        f"{value(chosen)}, of {len({c.same_as for c in candidates})} distinct candidate routes"
        f"{' (against ' + ' and '.join(beside) + ')' if beside else ''}; it arrives in {n_arrive} of {n_members} members"
    )
    return text


#: relative difference below which two candidates' statistics count as equal
TIE_REL = 1e-6


def choose(candidates: Sequence[Candidate], choice: str, quantity: str = "time_s") -> Candidate:
    """The candidate that arrives in the most members, then has the least ``choice`` statistic
    ("mean", "p95", "worst") of ``quantity`` ("time_s" or "energy_wh") to within ``TIE_REL``,
    then comes first."""
    if choice not in ENSEMBLE_CHOICES:
        raise InvalidParameterError(f"ensemble_choice must be one of {', '.join(ENSEMBLE_CHOICES)}, got {choice!r}")
    if quantity not in ("time_s", "energy_wh"):
        raise InvalidParameterError(f'the quantity chosen by must be "time_s" or "energy_wh", got {quantity!r}')
    if not candidates:
        raise InvalidParameterError("there is no candidate route to choose from")
    share = max(c.spread.arrival_share for c in candidates)
    arriving = [c for c in candidates if c.spread.arrival_share == share]
    best = min(getattr(c.spread, quantity)[choice] for c in arriving)
    # statistics within TIE_REL of the best are a tie (routes that differ by rounding, say): the
    # first candidate among them is chosen, so the choice changes only when the statistics differ
    return next(c for c in arriving if getattr(c.spread, quantity)[choice] <= best + TIE_REL * abs(best))


def plan_ensemble(
    problem: Problem,
    members: Sequence[WindField],
    settings: PlanSettings = PlanSettings(),
    *,
    choice: str = "p95",
    scheduler="serial",
    n_workers: int | None = None,
    progress=None,
) -> EnsemblePlan:
    """Plan ``problem`` (its wind: the ensemble mean) and each of ``members`` (module docstring).

    ``scheduler`` and ``n_workers`` say where the members' tasks run, as in
    :mod:`windpath.workflows.distributed` (default "serial": in this process).

    Raises:
        InvalidParameterError: bad settings, a member on another grid, an unknown choice.
        UnreachableGoalError: the mean plan cannot be made, or no member's plan reaches the goal.
    """
    if choice not in ENSEMBLE_CHOICES:
        raise InvalidParameterError(f"ensemble_choice must be one of {', '.join(ENSEMBLE_CHOICES)}, got {choice!r}")
    members = _check_members(problem, members)
    progress = progress or NullProgress()
    vehicle, model, n = problem.vehicle, settings.wind_model, len(members)
    timings: dict[str, float] = {}

    tasks = [MemberTask(dataclasses.replace(problem, wind=wind), settings) for wind in members]
    # the members' tasks start first, so that a cluster's workers start and plan while this
    # process plans the mean (in this process the members run in wait(), after the mean)
    t_members = time.perf_counter()
    with submitted(plan_member, tasks, scheduler=scheduler, n_workers=n_workers) as wait:
        t0 = time.perf_counter()
        mean_plan = plan(problem, settings, progress=progress)
        timings["mean"] = time.perf_counter() - t0
        with progress.stage(f"Planning {n} ensemble members", total=n) as bar:
            plans = tuple(wait(bar.advance))
    timings["members"] = time.perf_counter() - t_members - timings["mean"] * (scheduler == "serial")
    reaching = [p for p in plans if p.reached]
    if not reaching:
        raise UnreachableGoalError(f"no ensemble member's plan reaches the goal; member 0: {plans[0].failure}")

    t0 = time.perf_counter()
    with progress.stage("Flying the robust route through the most visited cells"):
        counts = visit_counts(problem.wind.shape, [p.path for p in reaching])
        robust = robust_path(counts, problem.start_cell, problem.goal_cell, problem.arrival)
        centres = problem.wind.cell_centre_m(robust.cells)
        speeds = np.full(len(centres) - 1, vehicle.airspeed_mps)
        robust_route = flown_route(
            problem.wind, vehicle, centres, speeds, problem.start_m, problem.goal_m,
            cells=robust.cells, blocked=mean_plan.mdp.blocked, no_fly=problem.no_fly,
            smooth=settings.smooth, refine=settings.refine, wind_model=model,
            arrival_radius_m=problem.arrival_radius_m,
        )
    timings["robust"] = time.perf_counter() - t0

    named = [("robust", "robust route", robust, robust_route, speeds)]
    if mean_plan.reached:
        mean_speeds = np.asarray(mean_plan.mdp.action_speeds_mps, dtype=np.float64)[mean_plan.path.actions]
        mean_speeds = np.where(np.isfinite(mean_speeds), mean_speeds, vehicle.airspeed_mps)
        named.append(("mean_field", "mean-field route", mean_plan.path, mean_plan.route, mean_speeds))
    named += [(f"member_{k}", f"member {k}'s route", p.path, p.route, p.grid_speeds_mps)
              for k, p in enumerate(plans) if p.reached]
    # each distinct route is flown once per member
    same_as, distinct = [], []
    for name, _, _, route, _ in named:
        first = next((named[j][0] for j in distinct if _same_route(named[j][3], route)), None)
        if first is None:
            distinct.append(len(same_as))
            first = name
        same_as.append(first)
    routes = tuple((named[j][3].points_m, named[j][3].leg_airspeeds_mps) for j in distinct)

    t0 = time.perf_counter()
    flight_tasks = [FlightTask(wind, vehicle, routes, model) for wind in members]
    with progress.stage(f"Flying {len(routes)} candidate routes in {n} members", total=n) as bar:
        # in this process whatever the scheduler: a route flies in about a millisecond, less than
        # a task's round trip, and a fresh worker would first load the compiled kernels
        flights = np.stack([_advanced(fly_routes(task), bar) for task in flight_tasks])  # (members, routes, 2)
    timings["risk"] = time.perf_counter() - t0
    column = {named[j][0]: i for i, j in enumerate(distinct)}
    battery = float(vehicle.battery_wh)
    candidates = []
    for (name, label, path, route, _), first in zip(named, same_as):
        times, energies = flights[:, column[first], 0], flights[:, column[first], 1]
        candidates.append(Candidate(name, label, path, route, times, energies,
                                    spread_of_flights(times, energies, battery), first))

    quantity = "energy_wh" if settings.objective.name == "energy" else "time_s"
    best = choose(candidates, choice, quantity)
    if not best.spread.arrived.any():
        raise UnreachableGoalError(
            "no candidate route (robust, mean-field or any member's own) arrives in any member within the battery"
        )
    k = next(i for i, entry in enumerate(named) if entry[0] == best.name)
    grid_speeds = named[k][4]
    chosen_plan = dataclasses.replace(
        mean_plan,
        path=best.path,
        route=best.route,
        route_timing=timing_at_airspeeds(problem.wind, vehicle, best.route.points_m, best.route.leg_airspeeds_mps,
                                         wind_model=model),
        grid_timing=timing_at_airspeeds(problem.wind, vehicle, problem.wind.cell_centre_m(best.path.cells),
                                        grid_speeds, wind_model=model),
        timings_s={**mean_plan.timings_s, **{f"ensemble_{key}": v for key, v in timings.items()}},
    )
    return EnsemblePlan(
        mean_plan=mean_plan,
        members=plans,
        visit_counts=counts,
        robust_path=robust,
        candidates=tuple(candidates),
        choice=choice,
        quantity=quantity,
        chosen=best.name,
        why=_why(best, candidates, choice, quantity, n),
        plan=chosen_plan,
        timings_s=timings,
    )
