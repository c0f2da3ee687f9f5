"""Plan a loaded mission: its problem and settings, through the one plan step.

:func:`mission_problem` and :func:`mission_settings` turn a :class:`~windpath.inputs.mission.Mission`
into the :class:`~windpath.workflows.plan.Problem` and :class:`~windpath.workflows.plan.PlanSettings`
of :func:`~windpath.workflows.plan.plan`; :func:`plan_mission` runs it and insists on a route
that can be flown (a mission that cannot be flown is never written).  :func:`plan_as_asked` is
what ``windpath plan`` runs: over levels, on a depth-averaged current, member by member or
through the plan step, as the mission file asks.
"""

from __future__ import annotations

import dataclasses

import shapely

from windpath.errors import InvalidParameterError
from windpath.inputs.mission import Mission
from windpath.progress import NullProgress
from windpath.workflows.ensemble import EnsemblePlan, plan_ensemble
from windpath.workflows.levels import LevelPlan, depth_averaged_mission, plan_level_mission
from windpath.workflows.plan import Plan, PlanSettings, Problem
from windpath.workflows.time_axis import plan_through_time

__all__ = ["MissionPlan", "mission_problem", "mission_settings", "plan_as_asked", "plan_mission", "plan_mission_ensemble"]


def mission_problem(mission: Mission) -> Problem:
    """The mission's wind, vehicle, exact start and goal, blocked cells and no-fly polygons."""
    return Problem(
        wind=mission.wind,
        vehicle=mission.vehicle,
        start_m=mission.start_xy_m,
        goal_m=mission.goal_xy_m,
        blocked=mission.blocked,
        no_fly=shapely.union_all(mission.no_fly_m()) if mission.no_fly else None,
        arrival_radius_m=mission.arrival_radius_m,
    )


def mission_settings(mission: Mission, **overrides) -> PlanSettings:
    """The plan settings of the mission's [planner] table; ``overrides`` (method, backend, smooth,
    refine — from the command line) win over it."""
    p = mission.planner
    settings = PlanSettings(
        objective=p.objective_settings(),
        method=p.method,
        backend=p.backend,
        tolerance=p.tolerance,
        max_iter=p.max_iter,
    )
    given = {k: v for k, v in overrides.items() if v is not None}
    return dataclasses.replace(settings, **given) if given else settings


def plan_mission(mission: Mission, settings: PlanSettings | None = None, *, progress=None) -> Plan:
    """Plan ``mission`` (with its own settings unless ``settings`` is given); a route that flies.

    A wind with several time steps is planned through them when the flight spans more than one
    (:mod:`windpath.workflows.time_axis`); ``Plan.time_axis`` says how.

    Raises:
        InvalidParameterError: bad settings.
        UnreachableGoalError: no route reaches the goal, or the battery cannot hold it.
    """
    settings = settings or mission_settings(mission)
    return plan_through_time(mission, mission_problem(mission), settings, progress=progress or NullProgress())



def plan_mission_ensemble(
    mission: Mission, settings: PlanSettings | None = None, *, scheduler="serial", n_workers: int | None = None,
    progress=None,
) -> EnsemblePlan:
    """Plan ``mission`` member by member (``[wind] ensemble = "members"``): the mean, every member,
    the robust route and the risk of each candidate; the route chosen by ``[planner]
    ensemble_choice`` is ``.plan`` (see :func:`windpath.workflows.ensemble.plan_ensemble`).

    Raises:
        InvalidParameterError: the mission holds no members, or bad settings.
        UnreachableGoalError: no route reaches the goal, or the chosen route cannot be flown or
            carried by the battery in the mean wind.
    """
    if not mission.member_winds:
        raise InvalidParameterError('the mission has no ensemble members to plan: set [wind] ensemble = "members"')
    result = plan_ensemble(
        mission_problem(mission), mission.member_winds, settings or mission_settings(mission),
        choice=mission.planner.ensemble_choice, scheduler=scheduler, n_workers=n_workers, progress=progress,
    )
    result.plan.require_reached()
    return result


@dataclasses.dataclass(frozen=True)
class MissionPlan:
    """What :func:`plan_as_asked` planned.

    Attributes:
        mission: the mission as planned (on the depth-averaged current where ``dive_depth_m`` asks).
        plan: the route written: a :class:`~windpath.workflows.plan.Plan`, or a
            :class:`~windpath.workflows.levels.LevelPlan` over the forecast's levels.
        ensemble: the member-by-member result whose chosen route is ``plan``, or None.
    """

    mission: Mission
    plan: Plan | LevelPlan
    ensemble: EnsemblePlan | None = None

    @property
    def over_levels(self) -> bool:
        return isinstance(self.plan, LevelPlan)


def plan_as_asked(
    mission: Mission, settings: PlanSettings | None = None, *, scheduler=None, n_workers: int | None = None,
    progress=None,
) -> MissionPlan:
    """Plan ``mission`` the way its file asks: over levels (``altitude_min_m`` / ``altitude_max_m``),
    on the current averaged over ``dive_depth_m``, member by member (``ensemble = "members"``; on
    Dask when ``scheduler`` is "local" or an address) or through the plan step.

    Raises:
        InvalidParameterError: a ``scheduler`` for a mission without members, or bad settings.
        UnreachableGoalError: no route reaches the goal, or the battery cannot hold it.
    """
    settings = settings or mission_settings(mission)
    levels = mission.levels
    if levels.over_levels:
        return MissionPlan(mission, plan_level_mission(mission, settings, progress=progress))
    if levels.dive_depth_m is not None:
        mission = depth_averaged_mission(mission, levels.dive_depth_m)
    if mission.member_winds:
        where = "serial" if scheduler is None else (None if scheduler == "local" else scheduler)
        ensemble = plan_mission_ensemble(mission, settings, scheduler=where, n_workers=n_workers, progress=progress)
        return MissionPlan(mission, ensemble.plan, ensemble)
    if scheduler is not None:
        raise InvalidParameterError(
            '--scheduler plans the members of an ensemble, but this mission has none: set [wind] ensemble = "members"'
        )
    return MissionPlan(mission, plan_mission(mission, settings, progress=progress))
