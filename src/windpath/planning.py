"""Plan a mission end to end: MDP → solution → most-likely path → evaluation → waypoints.

:func:`plan_mission` takes a loaded mission (``windpath.mission.Mission``; any object with the
same attribute names works) and returns a :class:`MissionPlan`.  :func:`write_plan_outputs`
writes every file of the plan — report.json, report.md, mission.plan, mission.waypoints,
path.geojson, path.kml, path.gpx, map.png, map.html — all or nothing.

What the pipeline reads from the mission:
    wind, blocked, start_cell, goal_cell, vehicle, grid (``to_lonlat``), no_fly, path,
    wind_time_used, wind_source, and the planner settings — ``mission.planner`` when it exists,
    else the mission itself: objective, gamma, goal_reward, sigma_omega_deg, tolerance, max_iter
    (and any other field of the objective's settings class, under the same name).  An optional
    ``altitude_m`` (above home) sets the flight altitude, default :data:`DEFAULT_ALTITUDE_M`.

The objective ``NAME`` is found at run time: module ``windpath.objectives.NAME`` with a
``build_NAME_mdp(wind, vehicle, goal, objective, blocked)`` function and, when present, a settings
dataclass ``NAMEObjective`` (``PaperObjective``, ``TimeObjective``, ...) filled from the planner
settings (``gamma`` fills its ``discount``).
"""

from __future__ import annotations

import dataclasses
import datetime as _dt
import importlib
import json
import math
import pkgutil
import time
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np

from .errors import InvalidParameterError, UnreachableGoalError, WindpathError
from .evaluation import PathTiming, efficiency_pct, straight_line, time_along_polyline
from .mdp import GridMDP
from .paths import GridPath, most_likely_path
from .progress import NullProgress
from .solvers import Solution, value_iteration
from .waypoints import simplify_path

__all__ = [
    "MissionPlan",
    "plan_mission",
    "write_plan_outputs",
    "objective_builder",
    "available_objectives",
    "DEFAULT_ALTITUDE_M",
    "OUTPUT_FILES",
]

#: flight altitude above home when the mission gives none, metres
DEFAULT_ALTITUDE_M = 100.0
#: every file :func:`write_plan_outputs` writes (the lon/lat ones only when the grid has lon/lat)
OUTPUT_FILES = (
    "report.json", "report.md", "map.png", "map.html",
    "mission.plan", "mission.waypoints", "path.geojson", "path.kml", "path.gpx",
)
_LONLAT_FILES = ("map.html", "mission.plan", "mission.waypoints", "path.geojson", "path.kml", "path.gpx")
_PLANNER_NAMES = ("objective", "cell_size_m", "gamma", "goal_reward", "sigma_omega_deg", "tolerance", "max_iter")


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
        smoothed: whether the grid path was shortcut (:func:`windpath.smoothing.smooth_path`).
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
def available_objectives() -> list[str]:
    """Names of the objective modules installed under ``windpath.objectives``."""
    import windpath.objectives as pkg

    names = []
    for info in pkgutil.iter_modules(pkg.__path__):
        module = importlib.import_module(f"windpath.objectives.{info.name}")
        if callable(getattr(module, f"build_{info.name}_mdp", None)):
            names.append(info.name)
    return sorted(names)


def objective_builder(name: str):
    """(build_NAME_mdp, NAMEObjective or None) of the objective called ``name``."""
    if not isinstance(name, str) or not name.isidentifier() or name.startswith("_"):
        raise InvalidParameterError(f"objective must be a name such as 'paper', got {name!r}")
    module_name = f"windpath.objectives.{name}"
    try:
        module = importlib.import_module(module_name)
    except ModuleNotFoundError as err:
        if err.name != module_name:
            raise
        raise InvalidParameterError(
            f"objective {name!r} is not available in this windpath; choose one of: {', '.join(available_objectives())}"
        ) from None
    build = getattr(module, f"build_{name}_mdp", None)
    if not callable(build):
        raise InvalidParameterError(f"objective {name!r} has no build_{name}_mdp function; it cannot be planned for")
    settings_cls = getattr(module, f"{name.capitalize()}Objective", None)
    return build, settings_cls if dataclasses.is_dataclass(settings_cls) else None


def _planner(mission):
    return getattr(mission, "planner", None) or mission


def _objective_settings(settings_cls, planner):
    given = getattr(planner, "objective_settings", None)
    if given is not None or settings_cls is None:
        return given
    kwargs = {}
    for f in dataclasses.fields(settings_cls):
        source = "gamma" if f.name == "discount" and not hasattr(planner, "discount") else f.name
        value = getattr(planner, source, None)
        if f.name == "action_model" and value == "paper":
            # the cost objectives call the paper's action model (hold the heading, drift) "heading"
            value = "heading"
        if value is not None:
            kwargs[f.name] = value
    return settings_cls(**kwargs)



def _build_mdp(mission, planner) -> tuple[GridMDP, str, Any]:
    name = getattr(planner, "objective", None) or "paper"
    build, settings_cls = objective_builder(name)
    settings = _objective_settings(settings_cls, planner)
    goal = tuple(int(v) for v in mission.goal_cell)
    if settings is None:
        mdp = build(mission.wind, mission.vehicle, goal, blocked=mission.blocked)
    else:
        mdp = build(mission.wind, mission.vehicle, goal, settings, mission.blocked)
    return mdp, name, settings


# ---- the pipeline ----------------------------------------------------------------------------
def _lonlat_of(mission, points_m: np.ndarray) -> tuple[np.ndarray | None, str]:
    from .outputs.route import project_to_lonlat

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


def _altitude(mission) -> float:
    value = getattr(mission, "altitude_m", None)
    altitude = DEFAULT_ALTITUDE_M if value is None else float(value)
    if not (math.isfinite(altitude) and altitude > 0):
        raise InvalidParameterError(f"altitude_m must be a positive number of metres above home, got {value}")
    return altitude


def plan_mission(mission, *, smooth: bool = False, progress=None) -> MissionPlan:
    """Plan ``mission``: the optimal policy of its objective, its most-likely path, and timings.

    With ``smooth``, runs of grid legs are replaced by straight legs wherever that crosses no
    obstacle and is no slower in the mean wind (:func:`windpath.smoothing.smooth_path`, applied
    within each run of legs flown at one airspeed): fewer waypoints, never a slower route.

    Raises:
        InvalidParameterError: bad settings, an unknown objective, a start in an obstacle, a
            start and goal in one cell.
        UnreachableGoalError: the most-likely path of the optimal policy does not reach the goal.
    """
    progress = progress or NullProgress()
    planner = _planner(mission)
    altitude_m = _altitude(mission)
    if tuple(int(v) for v in mission.start_cell) == tuple(int(v) for v in mission.goal_cell):
        raise InvalidParameterError(
            f"the start and the goal fall in the same cell {list(mission.start_cell)}; "
            "move them apart or use a smaller cell_size_m"
        )
    with progress.stage("Building the MDP"):
        t0 = time.perf_counter()
        mdp, name, settings = _build_mdp(mission, planner)
        build_s = time.perf_counter() - t0
    start = mdp.check_cell("start", mission.start_cell)
    tolerance = getattr(planner, "tolerance", None)
    max_iter = getattr(planner, "max_iter", None)
    with progress.stage(f"Solving ({name} objective, {mdp.shape[0]} x {mdp.shape[1]} cells)"):
        solution = value_iteration(
            mdp,
            tolerance=1e-6 if tolerance is None else tolerance,
            max_iter=10_000 if max_iter is None else max_iter,
        )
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
        shortcut = None
        if smooth:
            from .smoothing import smooth_path

            def shortcut(i0, i1, speed):
                flyer = vehicle if speed == vehicle.airspeed_mps else dataclasses.replace(vehicle, airspeed_mps=speed)
                return smooth_path(wind, flyer, path.cells[i0 : i1 + 1], mdp.blocked)

        waypoints_m, waypoint_speeds = _waypoints(path_m, leg_speeds, shortcut)
        path_timing = _timing_at_airspeeds(wind, vehicle, waypoints_m, waypoint_speeds) if smooth else grid_timing
        lonlat, note = _lonlat_of(mission, waypoints_m)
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


# ---- outputs ---------------------------------------------------------------------------------
def _jsonable(value):
    """Plain JSON values: inf / NaN become null, numpy scalars and arrays become numbers and lists."""
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return float(value) if math.isfinite(value) else None
    if isinstance(value, (_dt.datetime, _dt.date)):
        return value.isoformat()
    if value is None or isinstance(value, str):
        return value
    if isinstance(value, np.datetime64):
        return str(value)
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return _jsonable({f.name: getattr(value, f.name) for f in dataclasses.fields(value)})
    return str(value)


def _planner_settings(mission) -> dict:
    planner = _planner(mission)
    if planner is not mission and dataclasses.is_dataclass(planner):
        return {f.name: getattr(planner, f.name) for f in dataclasses.fields(planner)}
    return {name: getattr(planner, name) for name in _PLANNER_NAMES if hasattr(planner, name)}


def _vehicle_dict(vehicle) -> dict:
    names = ("name", "airspeed_mps", "min_turn_radius_m", "cruise_power_w", "battery_wh")
    return {n: getattr(vehicle, n) for n in names if hasattr(vehicle, n)}


def _version() -> str:
    try:
        return metadata.version("windpath")
    except metadata.PackageNotFoundError:  # running from a source tree that is not installed
        return "unknown"


def _crosses_blocked(timing: PathTiming, blocked) -> bool:
    """True when a flight's pieces pass through a blocked cell (or off the grid)."""
    if blocked is None or len(timing.cells) == 0:
        return False
    blocked = np.asarray(blocked, bool)
    rows, cols = blocked.shape
    r, c = timing.cells[:, 0], timing.cells[:, 1]
    inside = (r >= 0) & (r < rows) & (c >= 0) & (c < cols)
    return bool((~inside).any() or blocked[r[inside], c[inside]].any())


def plan_report(plan: MissionPlan, mission) -> dict:
    """The content of report.json (without the list of files)."""
    battery = float(getattr(mission.vehicle, "battery_wh", math.inf))
    waypoints = []
    for k, (x, y) in enumerate(plan.waypoints_m):
        wp = {"x_m": float(x), "y_m": float(y)}
        if plan.waypoints_lonlat is not None:
            wp = {"lat": float(plan.waypoints_lonlat[k, 1]), "lon": float(plan.waypoints_lonlat[k, 0]), **wp}
        if k < len(plan.leg_airspeeds_mps):
            wp["airspeed_to_next_mps"] = float(plan.leg_airspeeds_mps[k])
        waypoints.append(wp)
    return _jsonable({
        "windpath_version": _version(),
        "mission": str(getattr(mission, "path", "")),
        "mission_name": getattr(mission, "name", None),
        "reached": plan.reached,
        "objective": plan.objective,
        "path_time_s": plan.path_time_s,
        "grid_path_time_s": plan.grid_path_timing.time_s,
        "smoothed": plan.smoothed,
        "straight_line_time_s": plan.straight_line_time_s,
        "efficiency_pct": plan.efficiency_pct,
        "energy_wh": plan.energy_wh,
        "battery_wh": battery,
        "within_battery": bool(plan.energy_wh <= battery),
        "path_feasible": plan.path_timing.feasible,
        "straight_line_feasible": plan.straight_line_timing.feasible,
        "straight_line_crosses_blocked": _crosses_blocked(plan.straight_line_timing, getattr(mission, "blocked", None)),
        "path_distance_m": plan.path_timing.distance_m,
        "straight_line_distance_m": plan.straight_line_timing.distance_m,
        "build_s": plan.build_s,
        "solve_s": plan.solve_s,
        "solver": {
            "method": plan.solution.method,
            "iterations": plan.solution.iterations,
            "converged": plan.solution.converged,
            "residual": plan.solution.residual,
            "tolerance": plan.solution.tolerance,
        },
        "start_cell": list(plan.path.cells[0]),
        "goal_cell": list(plan.path.cells[-1]),
        "start_lonlat": getattr(mission, "start_lonlat", None),
        "goal_lonlat": getattr(mission, "goal_lonlat", None),
        "altitude_above_home_m": plan.altitude_m,
        "cruise_speed_mps": mission.vehicle.airspeed_mps,
        "waypoints": waypoints,
        "cells": plan.path.cells,
        "wind_time_used": getattr(mission, "wind_time_used", None),
        "wind_source": getattr(mission, "wind_source", None),
        "wind_source_text": _wind_source_text(getattr(mission, "wind_source", None)),
        "planner": _planner_settings(mission),
        "objective_settings": plan.objective_settings,
        "vehicle": _vehicle_dict(mission.vehicle),
        "lonlat_note": plan.lonlat_note or None,
    })


def _wind_source_text(source) -> str:
    if source is None:
        return "an unknown source"
    return str(getattr(source, "file", source))


def _zones_m(mission) -> tuple:
    """No-fly zones in local metres on a grid without lon / lat (there they are in file x / y)."""
    import shapely

    zones = tuple(getattr(mission, "no_fly", ()) or ())
    convert = getattr(getattr(mission, "grid", None), "from_source", None)
    if not callable(convert):
        return zones

    def to_local(xy: np.ndarray) -> np.ndarray:
        x, y = convert(xy[:, 0], xy[:, 1])
        return np.stack([np.asarray(x, float), np.asarray(y, float)], axis=1)

    return tuple(shapely.transform(zone, to_local) for zone in zones)


def _fmt(value, unit: str = "", digits: int = 1) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "n/a"
    return f"{value:.{digits}f}{(' ' + unit) if unit else ''}"


def _report_md(report: dict, files: list[str], skipped: dict[str, str]) -> str:
    lines = [
        f"# Mission plan: {report['mission_name'] or report['mission'] or 'mission'}",
        "",
        f"Objective **{report['objective']}**; wind from {report['wind_source_text']}"
        f" at {report['wind_time_used'] or 'an unknown time'}.",
        "",
        "| quantity | value |",
        "| --- | --- |",
        f"| reached the goal | {'yes' if report['reached'] else 'no'} |",
        f"| flight time along the route{' (smoothed)' if report['smoothed'] else ''} | {_fmt(report['path_time_s'], 's')} |",
        *([f"| flight time along the grid path | {_fmt(report['grid_path_time_s'], 's')} |"] if report["smoothed"] else []),
        f"| flight time along the straight line | {_fmt(report['straight_line_time_s'], 's')} |",
        f"| efficiency vs straight line (Eq. 17) | {_fmt(report['efficiency_pct'], '%', 2)} |",
        f"| battery energy | {_fmt(report['energy_wh'], 'Wh')}"
        f" ({'battery not limiting' if report['battery_wh'] is None else 'of ' + _fmt(report['battery_wh'], 'Wh')}) |",
        f"| path length | {_fmt(report['path_distance_m'] / 1000 if report['path_distance_m'] is not None else None, 'km', 2)} |",
        f"| altitude above home | {_fmt(report['altitude_above_home_m'], 'm', 0)} |",
        f"| cruise airspeed | {_fmt(report['cruise_speed_mps'], 'm/s')} |",
        f"| solver | {report['solver']['method']}, {report['solver']['iterations']} sweeps, "
        f"{'converged' if report['solver']['converged'] else 'NOT converged'}, {_fmt(report['solve_s'], 's', 3)} |",
        "",
    ]
    if not report["within_battery"]:
        lines += ["**Warning:** the flight needs more energy than the battery holds.", ""]
    if report["straight_line_feasible"] is False:
        lines += ["The straight line cannot be flown in this wind, so the efficiency is not defined.", ""]
    if report["straight_line_crosses_blocked"]:
        lines += [
            "The straight line crosses obstacle or no-fly cells: it is not a legal route, and the "
            "efficiency compares the plan with a baseline that may not be flown.",
            "",
        ]
    lines += ["## Waypoints", ""]
    geo = "lat" in report["waypoints"][0]
    lines += ["| # | latitude | longitude | x (m) | y (m) | airspeed to next (m/s) |" if geo
              else "| # | x (m) | y (m) | airspeed to next (m/s) |"]
    lines += ["| --- | --- | --- | --- | --- | --- |" if geo else "| --- | --- | --- | --- |"]
    for k, wp in enumerate(report["waypoints"]):
        speed = _fmt(wp.get("airspeed_to_next_mps"))
        if geo:
            lines.append(f"| {k} | {wp['lat']:.6f} | {wp['lon']:.6f} | {wp['x_m']:.0f} | {wp['y_m']:.0f} | {speed} |")
        else:
            lines.append(f"| {k} | {wp['x_m']:.0f} | {wp['y_m']:.0f} | {speed} |")
    lines += ["", "## Files", ""] + [f"- `{name}`" for name in files]
    if skipped:
        lines += ["", "Not written:"] + [f"- `{name}`: {why}" for name, why in skipped.items()]
    lines += ["", "Planner settings: `" + json.dumps(report["planner"], sort_keys=True) + "`", ""]
    return "\n".join(lines)


def write_plan_outputs(plan: MissionPlan, mission, out_dir, *, progress=None) -> list[Path]:
    """Write every output file of ``plan`` into ``out_dir``; returns their paths.

    All files are written into a temporary folder and moved into ``out_dir`` only when every one
    succeeded; an existing ``out_dir`` is fine (files of the same names are replaced).  Formats
    that need longitude / latitude are skipped, with the reason in the reports, when the
    mission's grid has none.

    Raises:
        DataError: the output folder cannot be created or written.
    """
    from .outputs import (
        Route,
        staged_folder,
        write_bytes_atomic,
        write_geojson,
        write_gpx,
        write_kml,
        write_qgc_plan,
        write_qgc_wpl,
        write_text_atomic,
    )
    from .plots.maps import MapLayers, map_html, map_png_bytes

    progress = progress or NullProgress()
    out_dir = Path(out_dir)
    report = plan_report(plan, mission)
    geo = plan.waypoints_lonlat is not None
    skipped = {} if geo else {name: plan.lonlat_note for name in _LONLAT_FILES}
    files = [name for name in OUTPUT_FILES if name not in skipped]
    report["files"] = files
    report["skipped"] = skipped
    title = (
        f"{plan.objective} objective: {_fmt(plan.path_time_s, 's', 0)} vs straight line "
        f"{_fmt(plan.straight_line_time_s, 's', 0)} ({_fmt(plan.efficiency_pct, '%')})"
    )
    layers = MapLayers(
        wind=mission.wind,
        path_m=plan.path_m,
        waypoints_m=plan.waypoints_m,
        blocked=mission.blocked,
        no_fly=tuple(getattr(mission, "no_fly", ()) or ()) if geo else (),
        no_fly_m=() if geo else _zones_m(mission),
        grid=mission.grid if geo else None,
        title=title,
    )
    writers = {
        "report.json": lambda p: write_text_atomic(p, json.dumps(report, indent=2, allow_nan=False) + "\n"),
        "report.md": lambda p: write_text_atomic(p, _report_md(report, files, skipped)),
        "map.png": lambda p: write_bytes_atomic(p, map_png_bytes(layers)),
    }
    if geo:
        route = Route.from_lonlat(
            plan.waypoints_lonlat,
            altitude_m=plan.altitude_m,
            cruise_speed_mps=mission.vehicle.airspeed_mps,
            # a fixed wing cannot pass a corner tighter than its turn radius
            acceptance_radius_m=round(float(getattr(mission.vehicle, "min_turn_radius_m", 0.0)), 1),
            leg_airspeeds_mps=plan.leg_airspeeds_mps,
            name=getattr(mission, "name", None) or Path(str(getattr(mission, "path", "") or "mission")).stem,
            no_fly=layers.no_fly,
            properties={
                k: report[k]
                for k in ("objective", "reached", "path_time_s", "straight_line_time_s", "efficiency_pct",
                          "energy_wh", "wind_time_used", "wind_source")
            },
        )
        writers.update({
            "map.html": lambda p: write_text_atomic(p, map_html(layers)),
            "mission.plan": lambda p: write_qgc_plan(route, p),
            "mission.waypoints": lambda p: write_qgc_wpl(route, p),
            "path.geojson": lambda p: write_geojson(route, p),
            "path.kml": lambda p: write_kml(route, p),
            "path.gpx": lambda p: write_gpx(route, p),
        })
    with progress.stage(f"Writing {len(files)} files", total=len(files)) as bar:
        with staged_folder(out_dir) as stage:
            for name in files:
                writers[name](stage / name)
                bar.advance()
    return [out_dir / name for name in files]
