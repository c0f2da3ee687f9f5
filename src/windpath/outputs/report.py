"""report.json and report.md of a planned mission.

:func:`plan_report` gathers every number of a :class:`~windpath.workflows.plan.Plan` and the
mission's settings into plain JSON values (inf and NaN become null); :func:`report_markdown`
renders the same for people.
"""

from __future__ import annotations

import dataclasses
import datetime as _dt
import json
import math
from typing import TYPE_CHECKING

import numpy as np
from shapely.geometry import LineString

from windpath._version import __version__
from windpath.outputs.kml import xml_text
from windpath.outputs.route import round_coordinates
from windpath.outputs.wording import comparison_text, format_speed, wording_for

if TYPE_CHECKING:  # the types of the arguments only: a report reads what the workflows produced
    from windpath.inputs.mission import Mission, WindSource
    from windpath.vehicle.model import Vehicle
    from windpath.workflows.plan import Plan

__all__ = [
    "DEFAULT_ALTITUDE_M", "DEFAULT_DEPTH_M", "plan_report", "report_markdown", "jsonable", "format_value",
    "applied_settings", "straight_line_crosses", "plan_comparison_text",
]

#: flight altitude above home when the mission gives none, metres
DEFAULT_ALTITUDE_M = 100.0
#: depth of an underwater vehicle when the mission gives none, metres (at the surface)
DEFAULT_DEPTH_M = 0.0


def jsonable(value):
    """Plain JSON values: inf / NaN become null, numpy scalars and arrays become numbers and lists."""
    if isinstance(value, dict):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return jsonable(value.tolist())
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
        return jsonable({f.name: getattr(value, f.name) for f in dataclasses.fields(value)})
    return str(value)


#: the [planner] keys that shape every plan; the objective's own settings come from the objective
_GRID_SETTINGS = ("cell_size_m", "margin_m", "tolerance", "max_iter", "method", "backend")


def applied_settings(plan: Plan, mission: Mission) -> dict:
    """The settings the plan used, without unset (None) values: the objective's own settings
    (a time plan shows no paper-objective keys) and the grid's and solver's."""
    objective = plan.settings.objective
    out = {"objective": objective.name}
    if dataclasses.is_dataclass(objective):
        out.update({f.name: getattr(objective, f.name) for f in dataclasses.fields(objective)})
    out.update({name: getattr(mission.planner, name) for name in _GRID_SETTINGS})
    return {k: v for k, v in jsonable(out).items() if v is not None}


def _vehicle_dict(vehicle: Vehicle) -> dict:
    out = {
        "name": vehicle.name, "kind": vehicle.kind, "medium": vehicle.medium, "airspeed_mps": vehicle.airspeed_mps,
        "min_turn_radius_m": vehicle.min_turn_radius_m, "cruise_power_w": vehicle.cruise_power_w,
        "battery_wh": vehicle.battery_wh,
    }
    if vehicle.medium == "water":  # the speed of a boat is through the water
        out["water_speed_mps"] = out.pop("airspeed_mps")
    return out


def _crosses_blocked(timing, blocked) -> bool:
    """True when a flight's pieces pass through a blocked cell (or off the grid)."""
    if blocked is None or len(timing.cells) == 0:
        return False
    blocked = np.asarray(blocked, bool)
    rows, cols = blocked.shape
    r, c = timing.cells[:, 0], timing.cells[:, 1]
    inside = (r >= 0) & (r < rows) & (c >= 0) & (c < cols)
    return bool((~inside).any() or blocked[r[inside], c[inside]].any())


def straight_line_crosses(plan: Plan, mission: Mission) -> str:
    """What the straight line crosses that the planner may not enter ("a no-fly zone", "land or
    cells without data", ...), or "" when it crosses none."""
    timing = plan.straight_line_timing
    if not _crosses_blocked(timing, mission.blocked):
        return ""
    found = [
        words for mask, words in (
            (mission.blocked_no_fly, _zones_crossed(timing, mission)),
            (mission.blocked_no_data, "land or cells without data"),
            (mission.blocked_outside, "the edge of the data"),
        )
        if _crosses_blocked(timing, mask)
    ]
    return " and ".join(found) or "obstacle cells"


def _zones_crossed(timing, mission: Mission) -> str:
    """``no-fly zone "name"`` (or ``a no-fly zone``) for the zones the straight line crosses."""
    names = mission.no_fly_names
    points = np.asarray(timing.points_m, dtype=float)
    if not names or len(points) < 2:
        return "a no-fly zone"
    line = LineString(points[[0, -1]])
    crossed = [name for name, zone in zip(names, mission.no_fly_m()) if line.intersects(zone)]
    return " and ".join(f"no-fly zone {name}" for name in crossed) or "a no-fly zone"


def plan_comparison_text(plan: Plan, mission: Mission) -> str:
    """"4.3 % slower than the straight line (which crosses a no-fly zone)" for ``plan``."""
    return comparison_text(plan.efficiency_pct, crosses=straight_line_crosses(plan, mission),
                           flyable=bool(plan.straight_line_timing.feasible))


def plan_report(plan: Plan, mission: Mission, lonlat=None, lonlat_note: str = "", altitude_m: float = DEFAULT_ALTITUDE_M,
                depth_m: float = DEFAULT_DEPTH_M) -> dict:
    """The content of report.json (without the list of files).

    ``plan`` is the :class:`~windpath.workflows.plan.Plan`, ``mission`` its
    :class:`~windpath.inputs.mission.Mission`; ``lonlat`` the (m, 2) route vertices in degrees
    (None, with ``lonlat_note`` saying why, on a grid without lon / lat).  Keys follow the
    vehicle: ``altitude_above_home_m`` and ``airspeed_to_next_mps`` for aircraft, ``depth_m`` and
    ``water_speed_to_next_mps`` for underwater vehicles.
    """
    battery = float(mission.vehicle.battery_wh)
    route, solution = plan.route, plan.solution
    words = wording_for(mission.vehicle.kind)
    water = words.medium == "water"
    speed_key = "water_speed_to_next_mps" if water else "airspeed_to_next_mps"
    waypoints = []
    for k, (x, y) in enumerate(route.points_m):
        wp = {"x_m": round(float(x), 3), "y_m": round(float(y), 3)}
        if lonlat is not None:
            lon_k, lat_k = round_coordinates(lonlat[k])
            wp = {"lat": float(lat_k), "lon": float(lon_k), **wp}
        if k < len(route.leg_airspeeds_mps):
            wp[speed_key] = float(route.leg_airspeeds_mps[k])
        waypoints.append(wp)
    axis = plan.time_axis
    crosses = straight_line_crosses(plan, mission)
    vertical = {"depth_m": depth_m} if water else {"altitude_above_home_m": altitude_m}
    report = jsonable({
        "windpath_version": __version__,
        "mission": mission.path,
        "mission_name": mission.name,
        "reached": plan.reached,
        "objective": plan.objective,
        "path_time_s": plan.time_s,
        "grid_path_time_s": plan.grid_timing.time_s,
        "route_stage": route.stage,
        "route_stage_times_s": route.stage_times_s,
        "route_notes": list(route.notes),
        "smoothed": route.stage != "grid",
        "straight_line_time_s": plan.straight_line_timing.time_s,
        "efficiency_pct": plan.efficiency_pct,
        "energy_wh": plan.energy_wh,
        "battery_wh": battery,
        "within_battery": plan.within_battery,
        "path_feasible": plan.route_timing.feasible,
        "straight_line_feasible": plan.straight_line_timing.feasible,
        "straight_line_crosses_blocked": bool(crosses),
        "straight_line_crosses": crosses or None,
        "comparison": comparison_text(plan.efficiency_pct, crosses=crosses,
                                      flyable=bool(plan.straight_line_timing.feasible)),
        "path_distance_m": plan.route_timing.distance_m,
        "straight_line_distance_m": plan.straight_line_timing.distance_m,
        "timings_s": plan.timings_s,
        "solver": {
            "method": solution.method,
            "backend": solution.backend,
            "iterations": solution.iterations,
            "evaluation_sweeps": solution.evaluation_sweeps,
            "converged": solution.converged,
            "residual": solution.residual,
            "tolerance": solution.tolerance,
        },
        "start_cell": list(plan.path.cells[0]),
        "goal_cell": list(plan.path.cells[-1]),
        "start_xy_m": list(mission.start_xy_m),
        "goal_xy_m": list(mission.goal_xy_m),
        "start_lonlat": _rounded(mission.start_lonlat),
        "goal_lonlat": _rounded(mission.goal_lonlat),
        # the route ends where it comes this close to the goal (0: at the goal itself)
        "arrival_radius_m": float(plan.problem.arrival_radius_m),
        "end_distance_to_goal_m": float(np.hypot(*(np.asarray(route.points_m[-1]) - mission.goal_xy_m))),
        "vehicle_kind": words.kind,
        "medium": words.medium,
        **vertical,
        "cruise_speed_mps": mission.vehicle.airspeed_mps,
        "waypoints": waypoints,
        "cells": plan.path.cells,
        "wind_time_used": mission.wind_time_used,
        "wind_source": mission.wind_source,
        "wind_source_text": _wind_source_text(mission.wind_source),
        "planner": applied_settings(plan, mission),
        "objective_settings": {k: v for k, v in jsonable(plan.settings.objective).items() if v is not None},
        "vehicle": _vehicle_dict(mission.vehicle),
        "lonlat_note": lonlat_note or None,
        **_time_axis_fields(axis, mission),
        "warnings": [*mission.warnings, *plan.warnings],
    })
    if axis is not None and axis.times_used:
        # the step read first may lie before the departure chosen in a window: name the first
        # step the flight meets instead (times_used lists them all)
        report["wind_time_used"] = axis.times_used[0]
    if isinstance(report["wind_source"], dict):
        report["wind_source"]["times_used"] = report["times_used"]
        if "time_used" in report["wind_source"]:
            report["wind_source"]["time_used"] = report["wind_time_used"]
    return report


def _time_axis_fields(axis, mission) -> dict:
    """The departure, arrival and forecast steps used of a plan (see
    :class:`~windpath.workflows.time_axis.TimeAxisUse`)."""
    if axis is None:
        used = [] if mission.wind_time_used is None else [mission.wind_time_used]
        return {"departure": mission.departure, "arrival": None, "time_planner": "one step",
                "departure_window": None, "times_used": used}
    window = None if axis.departure_window is None else dict(zip(("earliest", "latest"), axis.departure_window))
    return {"departure": axis.departure, "arrival": axis.arrival, "time_planner": axis.planner,
            "departure_window": window, "times_used": list(axis.times_used)}


def _rounded(lonlat):
    return None if lonlat is None else [float(v) for v in round_coordinates(lonlat)]


def _wind_source_text(source: WindSource | None) -> str:
    if source is None:
        return "an unknown source"
    text = str(source.file)
    if source.u_name and source.v_name:
        level = source.level_label
        text += f" ({source.u_name}/{source.v_name}" + (f" at {level}" if level else "") + ")"
    return text


def format_value(value, unit: str = "", digits: int = 1) -> str:
    """``value`` with ``digits`` decimals and its unit; "n/a" for None, inf and NaN."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        return "n/a"
    if not math.isfinite(number):
        return "n/a"
    return f"{number:.{digits}f}{(' ' + unit) if unit else ''}"


def _arrival_text(report: dict) -> str:
    """", within 100 m (ends 100.0 m from it)" when the route arrives within a radius, else ""."""
    radius = report.get("arrival_radius_m") or 0.0
    if not radius:
        return ""
    return f", within {radius:g} m (the route ends {format_value(report.get('end_distance_to_goal_m'), 'm')} from it)"


def _evaluation_text(solver: dict) -> str:
    n = solver.get("evaluation_sweeps") or 0
    return f" + {n} policy-evaluation sweeps" if n else ""


def _settings_lines(settings: dict) -> list[str]:
    return [f"- `{k}` = {json.dumps(v)}" for k, v in settings.items()]


def report_markdown(report: dict, files: list[str], skipped: dict[str, str]) -> str:
    """report.md: the plan's numbers in the vehicle's words (airspeed / water speed, wind /
    current, altitude / depth)."""
    words = wording_for(report.get("vehicle_kind") or "fixed-wing")
    water = words.medium == "water"
    travel = words.travel
    vertical_row = (
        f"| depth below the surface | {format_value(report.get('depth_m'), 'm', 1)} |" if water
        else f"| altitude above home | {format_value(report.get('altitude_above_home_m'), 'm', 0)} |"
    )
    lines = [
        f"# Mission plan: {report['mission_name'] or report['mission'] or 'mission'}",
        "",
        f"Objective **{report['objective']}** for the {words.vehicle} `{report['vehicle'].get('name', '')}`; "
        f"{words.flow} from {report['wind_source_text']} at {report['wind_time_used'] or 'an unknown time'}.",
        "",
        f"The route is {report['comparison']}.",
        "",
        "| quantity | value |",
        "| --- | --- |",
        f"| reached the goal | {'yes' if report['reached'] else 'no'}"
        f"{_arrival_text(report)} |",
        f"| {travel} time along the route ({report['route_stage']}) | {format_value(report['path_time_s'], 's')} |",
        *([f"| {travel} time along the grid path | {format_value(report['grid_path_time_s'], 's')} |"] if report["smoothed"] else []),
        f"| {travel} time along the straight line | {format_value(report['straight_line_time_s'], 's')} |",
        f"| efficiency vs straight line (Eq. 17; positive = faster) | {format_value(report['efficiency_pct'], '%', 2)} |",
        f"| battery energy | {format_value(report['energy_wh'], 'Wh')}"
        f" ({'battery not limiting' if report['battery_wh'] is None else 'of ' + format_value(report['battery_wh'], 'Wh')}) |",
        f"| path length | {format_value(report['path_distance_m'] / 1000 if report['path_distance_m'] is not None else None, 'km', 2)} |",
        vertical_row,
        f"| cruise {words.speed} | {format_speed(report['cruise_speed_mps'])} |",
        f"| solver | {report['solver']['method']} ({report['solver']['backend']}), {report['solver']['iterations']} "
        f"{'time levels' if report['solver']['method'] == 'time_expanded' else 'sweeps'}"
        # no wall-clock time: report.md is the same for the same inputs (they are in report.json's timings_s)
        f"{_evaluation_text(report['solver'])}, residual {report['solver']['residual']:.2g}, "
        f"{'converged' if report['solver']['converged'] else 'NOT converged'} |",
        "",
    ]
    if report.get("time_planner") == "time-expanded":
        chosen = " (chosen in the departure window)" if report.get("departure_window") else ""
        lines += [
            f"Planned through the forecast's time axis: leaving {report['departure']}{chosen}, arriving "
            f"{report['arrival']}, in the wind of {', '.join(report['times_used'])}.",
            "",
        ]
    for warning in report.get("warnings") or []:
        lines += [f"**Warning:** {warning}.", ""]
    for note in report.get("route_notes") or []:
        lines += [f"Route: {note}.", ""]
    if not report["within_battery"]:
        lines += [f"**Warning:** the {travel} needs more energy than the battery holds.", ""]
    if report["straight_line_feasible"] is False:
        lines += [f"The straight line cannot be travelled in this {words.flow}, so the efficiency is not defined.", ""]
    if report["straight_line_crosses_blocked"]:
        lines += [
            f"The straight line crosses {report.get('straight_line_crosses') or 'obstacle cells'}: it is not a legal "
            "route, and the efficiency compares the plan with a baseline that may not be taken.",
            "",
        ]
    lines += ["## Waypoints", ""]
    geo = "lat" in report["waypoints"][0]
    speed_key = "water_speed_to_next_mps" if water else "airspeed_to_next_mps"
    speed_head = f"{words.speed} to next (m/s)"
    lines += [f"| # | latitude | longitude | x (m) | y (m) | {speed_head} |" if geo
              else f"| # | x (m) | y (m) | {speed_head} |"]
    lines += ["| --- | --- | --- | --- | --- | --- |" if geo else "| --- | --- | --- | --- |"]
    for k, wp in enumerate(report["waypoints"]):
        speed = format_speed(wp.get(speed_key)).removesuffix(" m/s") if wp.get(speed_key) is not None else ""
        if geo:
            lines.append(
                f"| {k} | {format_value(wp['lat'], digits=7)} | {format_value(wp['lon'], digits=7)} | "
                f"{format_value(wp['x_m'], digits=0)} | {format_value(wp['y_m'], digits=0)} | {speed} |"
            )
        else:
            lines.append(f"| {k} | {format_value(wp['x_m'], digits=0)} | {format_value(wp['y_m'], digits=0)} | {speed} |")
    lines += ["", "## Files", ""] + [f"- `{name}`" for name in files]
    if skipped:
        lines += ["", "Not written:"] + [f"- `{name}`: {why}" for name, why in skipped.items()]
    lines += ["", "## Settings used", ""] + _settings_lines(report["planner"]) + [""]
    # names from the mission may hold control characters or undecodable bytes: keep them out
    return xml_text("\n".join(lines))
