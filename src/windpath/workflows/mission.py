"""Plan a loaded mission: its problem and settings, through the one plan step.

:func:`mission_problem` and :func:`mission_settings` turn a :class:`~windpath.inputs.mission.Mission`
into the :class:`~windpath.workflows.plan.Problem` and :class:`~windpath.workflows.plan.PlanSettings`
of :func:`~windpath.workflows.plan.plan`; :func:`plan_mission` runs it and insists on a route
that can be flown (a mission that cannot be flown is never written).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import shapely

from windpath.inputs.mission import Mission
from windpath.inputs.nofly import zones_in_local
from windpath.objectives import EnergyObjective, TimeObjective
from windpath.workflows.plan import Plan, PlanSettings, Problem, plan

__all__ = ["mission_problem", "mission_settings", "plan_mission"]


def no_fly_local(mission: Mission):
    """The mission's no-fly zones as one shapely geometry in local metres (None without zones)."""
    if not mission.no_fly:
        return None
    grid = mission.grid
    if grid.is_geographic or grid.has_lonlat:
        zones = zones_in_local(mission.no_fly, grid)
    else:  # a projected grid without a CRS: the zones are in the file's own x / y

        def to_local(xy: np.ndarray) -> np.ndarray:
            x, y = grid.from_source(xy[:, 0], xy[:, 1])
            return np.stack([np.asarray(x, float), np.asarray(y, float)], axis=1)

        zones = tuple(shapely.transform(zone, to_local) for zone in mission.no_fly)
    return shapely.union_all(zones)


def mission_problem(mission: Mission) -> Problem:
    """The mission's wind, vehicle, exact start and goal, blocked cells and no-fly polygons."""
    return Problem(
        wind=mission.wind,
        vehicle=mission.vehicle,
        start_m=mission.start_xy_m,
        goal_m=mission.goal_xy_m,
        blocked=mission.blocked,
        no_fly=no_fly_local(mission),
    )


def mission_settings(mission: Mission, **overrides) -> PlanSettings:
    """The plan settings of the mission's [planner] table; ``overrides`` (method, backend, smooth,
    refine — from the command line) win over it."""
    p = mission.planner
    if p.objective == "paper":
        objective = p.paper_objective()
    else:
        cls = TimeObjective if p.objective == "time" else EnergyObjective
        objective = cls(
            **({} if p.action_model is None else {"action_model": p.action_model}), discount=p.discount
        )
    settings = PlanSettings(
        objective=objective,
        method=p.method,
        backend=p.backend,
        tolerance=p.tolerance,
        max_iter=p.max_iter,
    )
    given = {k: v for k, v in overrides.items() if v is not None}
    return dataclasses.replace(settings, **given) if given else settings


def plan_mission(mission: Mission, settings: PlanSettings | None = None, *, progress=None) -> Plan:
    """Plan ``mission`` (with its own settings unless ``settings`` is given); a route that flies.

    Raises:
        InvalidParameterError: bad settings.
        UnreachableGoalError: no route reaches the goal, or the battery cannot hold it.
    """
    return plan(mission_problem(mission), settings or mission_settings(mission), progress=progress).require_reached()

