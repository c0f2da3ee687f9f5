"""Plan a mission end to end: MDP → solution → most-likely path → evaluation → waypoints.

:func:`plan_mission` takes a loaded mission (``windpath.inputs.mission.Mission``; any object with the
same attribute names works) and returns a :class:`MissionPlan`.  :func:`write_plan_outputs`
writes every file of the plan — report.json, report.md, mission.plan, mission.waypoints,
path.geojson, path.kml, path.gpx, map.png, map.html — all or nothing.

What the pipeline reads from the mission:
    wind, blocked, start_cell, goal_cell, vehicle, grid (``to_lonlat``), no_fly, path,
    wind_time_used, wind_source, and the planner settings — ``mission.planner`` when it exists,
    else the mission itself: objective, gamma, goal_reward, sigma_omega_deg, tolerance, max_iter
    (and any other field of the objective's settings class, under the same name).  An optional
    ``altitude_m`` (above home) sets the flight altitude, default :data:`DEFAULT_ALTITUDE_M`.

The objective is looked up by name in :data:`windpath.objectives.OBJECTIVES`; its settings class
(``PaperObjective``, ``TimeObjective``, ``EnergyObjective``) is filled field by field from the
planner settings of the same names; its ``discount`` comes from the planner's ``discount`` (else
``gamma``).
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from windpath.errors import InvalidParameterError, UnreachableGoalError, WindpathError
from windpath.evaluation.timing import (
    PathTiming,
    efficiency_pct,
    straight_line,
    time_along_polyline,
)
from windpath.mdp.grid import GridMDP
from windpath.objectives import build_mdp, objective_settings_class
from windpath.objectives.energy import require_battery
from windpath.outputs.plan_files import (  # the second step, with the formats
    OUTPUT_FILES,
    write_plan_outputs,
)
from windpath.paths.walk import GridPath, most_likely_path
from windpath.paths.waypoints import simplify_path
from windpath.progress import NullProgress
from windpath.solvers import Solution, value_iteration

__all__ = [
    "MissionPlan",
    "plan_mission",
    "write_plan_outputs",
    "DEFAULT_ALTITUDE_M",
    "OUTPUT_FILES",
]

#: flight altitude above home when the mission gives none, metres
DEFAULT_ALTITUDE_M = 100.0


@dataclass(frozen=True)
class MissionPlan:
    """The result of planning one mission.

    Attributes:
        objective: name of the objective planned for ("paper", "time", "energy").
        objective_settings: the settings object passed to the MDP builder (None: its defaults).
        solution: values and policy of the solved MDP.
        path: the most-likely grid path, start to goal (always reached: see plan_mission).
        path_m: (n, 2) its cell centres (x, y), metres.
        waypoints_m: (m, 2) the turning points of the path (x, y), metres, start and goal
            included, and the points where the chosen airspeed changes.
        leg_airspeeds_mps: (m − 1,) the airspeed of each leg between waypoints (the energy
            objective may choose one per move; the others fly the vehicle's airspeed).
        waypoints_lonlat: (m, 2) their (lon, lat) degrees, or None when the grid has no lon/lat.
        lonlat_note: why there is no lon/lat ("" when there is).
        path_timing: the flight along the route flown — the waypoints — holding the track, each
            leg at its airspeed, energy at that airspeed.  Without smoothing the route is the grid
            path itself, so this is also the time cell by cell.
        grid_path_timing: the same flight along the grid path's cell centres.
        smoothed: whether the grid path was shortcut (:func:`windpath.paths.smoothing.smooth_path`).
        straight_line_timing: the flight along the straight start–goal line at the vehicle's
            airspeed.
        build_s: seconds spent building the MDP.
        altitude_m: flight altitude above home, metres.
    """

    objective: str
    objective_settings: Any
    solution: Solution
    path: GridPath
    path_m: np.ndarray
    waypoints_m: np.ndarray
    leg_airspeeds_mps: np.ndarray
    waypoints_lonlat: np.ndarray | None
    lonlat_note: str
    path_timing: PathTiming
    grid_path_timing: PathTiming
    smoothed: bool
    straight_line_timing: PathTiming
    build_s: float
    altitude_m: float

    @property
    def reached(self) -> bool:
        return self.path.reached

    @property
    def path_time_s(self) -> float:
        return self.path_timing.time_s

    @property
    def straight_line_time_s(self) -> float:
        return self.straight_line_timing.time_s

    @property
    def efficiency_pct(self) -> float:
        """Eq. 17 against the straight line; NaN when the straight line cannot be flown."""
        return efficiency_pct(self.straight_line_timing.time_s, self.path_timing.time_s)

    @property
    def energy_wh(self) -> float:
        return self.path_timing.energy_wh

    @property
    def solve_s(self) -> float:
        return self.solution.solve_s


# ---- objectives ------------------------------------------------------------------------------
def _planner(mission):
    return getattr(mission, "planner", None) or mission


def _objective_settings(settings_cls, planner):
    """The objective's settings, filled field by field from the planner settings of the same names."""
    given = getattr(planner, "objective_settings", None)
    if given is not None:
        return given
    kwargs = {}
    for f in dataclasses.fields(settings_cls):
        source = "gamma" if f.name == "discount" and not hasattr(planner, "discount") else f.name
        value = getattr(planner, source, None)
        if value is not None:
            kwargs[f.name] = value
    return settings_cls(**kwargs)



def _build_mdp(mission, planner) -> tuple[GridMDP, str, Any]:
    name = getattr(planner, "objective", None) or "paper"
    settings = _objective_settings(objective_settings_class(name), planner)
    goal = tuple(int(v) for v in mission.goal_cell)
    return build_mdp(mission.wind, mission.vehicle, goal, settings, mission.blocked), name, settings


# ---- the pipeline ----------------------------------------------------------------------------
def _lonlat_of(mission, points_m: np.ndarray) -> tuple[np.ndarray | None, str]:
    from windpath.outputs.route import project_to_lonlat

    grid = getattr(mission, "grid", None)
    if not callable(getattr(grid, "to_lonlat", None)) or getattr(grid, "has_lonlat", True) is False:
        return None, "the mission's grid has no projection to longitude / latitude"
    try:
        lon, lat = project_to_lonlat(grid, points_m[:, 0], points_m[:, 1])
    except (WindpathError, NotImplementedError) as err:
        return None, f"the mission's grid gives no longitude / latitude ({err})"
    if not (np.all(np.isfinite(lon)) and np.all(np.isfinite(lat))):
        return None, "the mission's projection gave non-finite longitude / latitude for the waypoints"
    return np.stack([lon, lat], axis=1), ""


def _leg_airspeeds(mdp: GridMDP, path: GridPath, vehicle) -> np.ndarray:
    """(n − 1,) airspeed the policy flies on each leg of the path (the vehicle's where unknown)."""
    speeds = np.asarray(mdp.action_speeds_mps, dtype=np.float64)[path.actions]
    return np.where(np.isfinite(speeds), speeds, vehicle.airspeed_mps)


def _speed_runs(leg_speeds: np.ndarray) -> list[tuple[int, int, float]]:
    """(first point, last point, airspeed) of each run of legs flown at one airspeed."""
    runs, start = [], 0
    for k in range(1, len(leg_speeds) + 1):
        if k == len(leg_speeds) or leg_speeds[k] != leg_speeds[start]:
            runs.append((start, k, float(leg_speeds[start])))
            start = k
    return runs


def _timing_at_airspeeds(wind, vehicle, points_m: np.ndarray, leg_speeds: np.ndarray) -> PathTiming:
    """The flight along ``points_m`` with each leg at its own airspeed (energy at that airspeed)."""
    parts = []
    for i0, i1, speed in _speed_runs(leg_speeds):
        flyer = vehicle if speed == vehicle.airspeed_mps else dataclasses.replace(vehicle, airspeed_mps=speed)
        timing = time_along_polyline(wind, flyer, points_m[i0 : i1 + 1])
        parts.append((timing, vehicle.energy_wh(timing.time_s, speed)))
    if len(parts) == 1 and leg_speeds[0] == vehicle.airspeed_mps:
        return parts[0][0]
    t_off, d_off = 0.0, 0.0
    cum_t, cum_d, pts = [np.zeros(1)], [np.zeros(1)], [points_m[:1]]
    for timing, _ in parts:
        cum_t.append(timing.cumulative_time_s[1:] + t_off)
        cum_d.append(timing.cumulative_distance_m[1:] + d_off)
        pts.append(timing.points_m[1:])
        t_off += timing.time_s
        d_off += timing.distance_m
    feasible = all(t.feasible for t, _ in parts)
    return PathTiming(
        time_s=float(t_off) if feasible else float("inf"),
        distance_m=float(d_off),
        feasible=feasible,
        energy_wh=float(sum(e for _, e in parts)) if feasible else float("inf"),
        points_m=np.concatenate(pts),
        cumulative_time_s=np.concatenate(cum_t),
        cumulative_distance_m=np.concatenate(cum_d),
        cells=np.concatenate([t.cells for t, _ in parts]),
        ground_speed_mps=np.concatenate([t.ground_speed_mps for t, _ in parts]),
    )


def _waypoints(points_m: np.ndarray, leg_speeds: np.ndarray, smooth=None) -> tuple[np.ndarray, np.ndarray]:
    """Turning points, and the points where the airspeed changes; (m, 2) and their (m − 1,) speeds.

    ``smooth(i0, i1, speed)``, when given, returns the shortcut polyline of points i0..i1.
    """
    kept, speeds = [points_m[:1]], []
    for i0, i1, speed in _speed_runs(leg_speeds):
        run = simplify_path(points_m[i0 : i1 + 1] if smooth is None else smooth(i0, i1, speed))
        kept.append(run[1:])
        speeds.extend([speed] * (len(run) - 1))
    return np.concatenate(kept), np.asarray(speeds, dtype=np.float64)


def _shortcut(mission, path: GridPath, mdp: GridMDP):
    """smooth(i0, i1, speed): the smoothed polyline of path cells i0..i1 flown at ``speed``."""
    from windpath.paths.smoothing import smooth_path

    wind, vehicle = mission.wind, mission.vehicle

    def smooth(i0: int, i1: int, speed: float) -> np.ndarray:
        flyer = vehicle if speed == vehicle.airspeed_mps else dataclasses.replace(vehicle, airspeed_mps=speed)
        return smooth_path(wind, flyer, path.cells[i0 : i1 + 1], mdp.blocked)

    return smooth


def _altitude(mission) -> float:
    value = getattr(mission, "altitude_m", None)
    altitude = DEFAULT_ALTITUDE_M if value is None else float(value)
    if not (math.isfinite(altitude) and altitude > 0):
        raise InvalidParameterError(f"altitude_m must be a positive number of metres above home, got {value}")
    return altitude


def _build_and_solve(mission, planner, progress):
    with progress.stage("Building the MDP"):
        t0 = time.perf_counter()
        mdp, name, settings = _build_mdp(mission, planner)
        build_s = time.perf_counter() - t0
    mdp.check_cell("start", mission.start_cell)
    tolerance = getattr(planner, "tolerance", None)
    max_iter = getattr(planner, "max_iter", None)
    with progress.stage(f"Solving ({name} objective, {mdp.shape[0]} x {mdp.shape[1]} cells)"):
        solution = value_iteration(
            mdp,
            tolerance=1e-6 if tolerance is None else tolerance,
            max_iter=10_000 if max_iter is None else max_iter,
        )
    return mdp, name, settings, solution, build_s


def solve_mission_mdp(mission, *, progress=None) -> tuple[GridMDP, Solution]:
    """The MDP of ``mission``'s objective on its grid, and its solution (for export to other toolkits)."""
    mdp, _, _, solution, _ = _build_and_solve(mission, _planner(mission), progress or NullProgress())
    return mdp, solution


def plan_mission(mission, *, smooth: bool = True, progress=None) -> MissionPlan:
    """Plan ``mission``: the optimal policy of its objective, its most-likely path, and timings.

    With ``smooth``, runs of grid legs are replaced by straight legs wherever that crosses no
    obstacle and is no slower in the mean wind (:func:`windpath.paths.smoothing.smooth_path`, applied
    within each run of legs flown at one airspeed): fewer waypoints, never a slower route.

    Raises:
        InvalidParameterError: bad settings, an unknown objective, a start in an obstacle, a
            start and goal in one cell.
        UnreachableGoalError: the most-likely path of the optimal policy does not reach the goal,
            or the battery cannot hold the energy the route needs (a mission that cannot be flown
            is never written).
    """
    progress = progress or NullProgress()
    planner = _planner(mission)
    altitude_m = _altitude(mission)
    if tuple(int(v) for v in mission.start_cell) == tuple(int(v) for v in mission.goal_cell):
        raise InvalidParameterError(
            f"the start and the goal fall in the same cell {list(mission.start_cell)}; "
            "move them apart or use a smaller cell_size_m"
        )
    mdp, name, settings, solution, build_s = _build_and_solve(mission, planner, progress)
    start = mdp.check_cell("start", mission.start_cell)
    path = most_likely_path(mdp, solution, start)
    if not path.reached:
        last = path.cells[-1].tolist()
        hint = "" if solution.converged else f" (value iteration stopped unconverged after {solution.iterations} sweeps)"
        raise UnreachableGoalError(
            f"the {name} policy does not reach the goal {list(mdp.goal)} from the start {list(start)}: "
            f"its most-likely path {path.reason} at cell {last} after {len(path)} cells{hint}; "
            "try another objective, a larger goal_reward, or check the no-fly zones and the wind"
        )
    with progress.stage("Evaluating the path"):
        wind, vehicle = mission.wind, mission.vehicle
        path_m = wind.cell_centre_m(path.cells)
        leg_speeds = _leg_airspeeds(mdp, path, vehicle)
        grid_timing = _timing_at_airspeeds(wind, vehicle, path_m, leg_speeds)
        straight = straight_line(wind, vehicle, start, mdp.goal)
        waypoints_m, waypoint_speeds = _waypoints(path_m, leg_speeds, _shortcut(mission, path, mdp) if smooth else None)
        path_timing = _timing_at_airspeeds(wind, vehicle, waypoints_m, waypoint_speeds) if smooth else grid_timing
        lonlat, note = _lonlat_of(mission, waypoints_m)
    if mdp.objective == "energy":
        require_battery(mdp, solution, start, mission.vehicle)  # no route at all fits the battery
    if path_timing.energy_wh > mission.vehicle.battery_wh:
        raise UnreachableGoalError(
            f"the {name} route needs {path_timing.energy_wh:.4g} Wh but the battery holds "
            f"{mission.vehicle.battery_wh:.4g} Wh; plan with objective = \"energy\", a larger battery_wh or a nearer goal"
        )
    return MissionPlan(
        objective=name,
        objective_settings=settings,
        solution=solution,
        path=path,
        path_m=path_m,
        waypoints_m=waypoints_m,
        leg_airspeeds_mps=waypoint_speeds,
        waypoints_lonlat=lonlat,
        lonlat_note=note,
        path_timing=path_timing,
        grid_path_timing=grid_timing,
        smoothed=bool(smooth),
        straight_line_timing=straight,
        build_s=build_s,
        altitude_m=altitude_m,
    )
