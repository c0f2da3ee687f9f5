"""Every file of a mission planned over levels, written all or nothing.

The same files as a plan at one altitude (:mod:`windpath.outputs.plan_files`), with each
waypoint's altitude (``.plan`` / ``.waypoints`` frame and KML altitude mode by what the levels
measure: above mean sea level for pressure levels and depths, above the ground for heights),
the altitude profile in ``report.json``, and ``profile.png``: altitude against distance, coloured
by the wind along the track.
"""

from __future__ import annotations

import functools
import json
import math
from pathlib import Path

import numpy as np

from windpath._version import __version__
from windpath.outputs.figures.maps import MapLayers, write_map_html, write_map_png
from windpath.outputs.figures.profile import profile_png_bytes
from windpath.outputs.forked import write_files
from windpath.outputs.geojson import write_geojson
from windpath.outputs.gpx import write_gpx
from windpath.outputs.kml import write_kml
from windpath.outputs.outdir import write_bytes_atomic, write_text_atomic
from windpath.outputs.qgc_plan import write_qgc_plan
from windpath.outputs.qgc_wpl import write_qgc_wpl
from windpath.outputs.report import format_value, jsonable
from windpath.outputs.route import Route, route_lonlat
from windpath.progress import NullProgress

__all__ = ["LEVEL_OUTPUT_FILES", "level_plan_report", "level_report_markdown", "write_level_plan_files"]

LEVEL_OUTPUT_FILES = (
    "report.json", "report.md", "map.png", "profile.png", "map.html",
    "mission.plan", "mission.waypoints", "path.geojson", "path.kml", "path.gpx",
)
_LONLAT_FILES = ("map.html", "mission.plan", "mission.waypoints", "path.geojson", "path.kml", "path.gpx")


def _finite(x: float):
    return float(x) if math.isfinite(x) else None


def level_plan_report(plan, mission, lonlat=None, lonlat_note: str = "") -> dict:
    """The content of report.json of a :class:`~windpath.workflows.levels.LevelPlan`."""
    route, levels, sol = plan.route, plan.problem.levels, plan.solution
    profile = route.profile()
    for k, entry in enumerate(profile):
        x, y = route.points_m[k]
        entry.update({"x_m": float(x), "y_m": float(y)})
        if lonlat is not None:
            entry.update({"lat": float(lonlat[k, 1]), "lon": float(lonlat[k, 0])})
        if k < len(route.leg_kinds):
            entry["leg_to_next"] = route.leg_kinds[k]
            entry["airspeed_to_next_mps"] = float(route.leg_airspeeds_mps[k])
    single = {str(k): _finite(v) for k, v in plan.single_level.items()}
    best_single = min(plan.single_level.values()) if plan.single_level else math.inf
    unit = "s" if plan.objective == "time" else "Wh"
    return jsonable({
        "windpath_version": __version__,
        "mission": mission.path,
        "mission_name": mission.name,
        "reached": plan.reached,
        "objective": plan.objective,
        "over_levels": True,
        "path_time_s": plan.time_s,
        "energy_wh": plan.energy_wh,
        "battery_wh": float(mission.vehicle.battery_wh),
        "within_battery": plan.energy_wh <= mission.vehicle.battery_wh,
        "path_distance_m": route.distance_m,
        "straight_line_time_s": plan.straight_line_timing.time_s,
        "level_changes": route.level_changes,
        "expected_cost": plan.expected_cost,
        "expected_cost_unit": unit,
        "single_level_expected_cost": single,
        "best_single_level_expected_cost": _finite(best_single),
        "levels": {
            "name": levels.level_name,
            "units": levels.level_units,
            "kind": levels.kind,
            "values": levels.level_values,
            "altitudes_m": levels.altitudes_m,
            "altitude_source": levels.altitude_source,
            "altitude_reference": "mean sea level" if levels.altitude_reference == "msl" else "the ground (home)",
            "start_level": plan.problem.start_level,
            "vertical_air": levels.vertical_source if plan.problem.use_vertical_air else None,
        },
        "altitude_profile": profile,
        "heading_in_state": _heading_report(plan),
        "timings_s": plan.timings_s,
        "solver": {
            "method": sol.solution.method,
            "solves": sol.solves,
            "sweeps": sol.sweeps,
            "converged": sol.converged,
            "tolerance": sol.solution.tolerance,
        },
        "start_xy_m": list(mission.start_xy_m),
        "goal_xy_m": list(mission.goal_xy_m),
        "start_lonlat": mission.start_lonlat,
        "goal_lonlat": mission.goal_lonlat,
        "cruise_speed_mps": mission.vehicle.airspeed_mps,
        "vehicle": {"name": mission.vehicle.name, "airspeed_mps": mission.vehicle.airspeed_mps,
                    "climb_rate_mps": mission.vehicle.climb_rate_mps, "sink_rate_mps": mission.vehicle.sink_rate_mps,
                    "mass_kg": mission.vehicle.flying_mass_kg},
        "wind_time_used": mission.wind_time_used,
        "wind_source": mission.wind_source,
        "lonlat_note": lonlat_note or None,
    })


def _heading_report(plan) -> dict | None:
    """The heading in the state of ``plan`` (None without): the turn limit and the headings flown."""
    if plan.heading_mdp is None:
        return None
    steps = plan.heading_mdp.heading.max_turn_steps
    return {"max_turn_deg": 45.0 * steps, "start_heading_deg": 45.0 * int(plan.path.headings[0]),
            "headings_deg": [45.0 * int(h) for h in plan.path.headings]}


def level_report_markdown(report: dict, files: list[str], skipped: dict[str, str]) -> str:
    lv = report["levels"]
    unit = report["expected_cost_unit"]
    lines = [
        f"# Mission plan over levels: {report['mission_name'] or report['mission']}",
        "",
        f"Objective **{report['objective']}** over {len(lv['altitudes_m'])} levels of `{lv['name']}` "
        f"({lv['kind']}; altitudes by {lv['altitude_source']}, above {lv['altitude_reference']}).",
        "",
        "| quantity | value |",
        "| --- | --- |",
        f"| reached the goal | {'yes' if report['reached'] else 'no'} |",
        f"| flight time along the route | {format_value(report['path_time_s'], 's')} |",
        f"| battery energy | {format_value(report['energy_wh'], 'Wh')} |",
        f"| level changes | {report['level_changes']} |",
        f"| expected {report['objective']} over levels | {format_value(report['expected_cost'], unit, 2)} |",
        f"| best single level | {format_value(report['best_single_level_expected_cost'], unit, 2)} |",
        f"| solver | {report['solver']['method']}, {report['solver']['solves']} solves, {report['solver']['sweeps']} "
        f"sweeps, {'converged' if report['solver']['converged'] else 'NOT converged'} |",
    ]
    heading = report.get("heading_in_state")
    if heading is not None:
        lines.append(f"| heading in the state | turns of at most {heading['max_turn_deg']:g}° per cell, "
                     f"starting on {heading['start_heading_deg']:g}° |")
    lines += [
        "",
        "## Levels", "",
        "| level | file value | altitude (m) | expected cost holding it |",
        "| --- | --- | --- | --- |",
    ]
    for k, (value, alt) in enumerate(zip(lv["values"], lv["altitudes_m"])):
        cost = report["single_level_expected_cost"].get(str(k))
        lines.append(f"| {k} | {format_value(value, digits=1)} | {format_value(alt, digits=0)} | {format_value(cost, unit, 2)} |")
    lines += ["", "## Altitude profile", "", "| # | distance (km) | altitude (m) | next leg | wind along track (m/s) |",
              "| --- | --- | --- | --- | --- |"]
    for k, p in enumerate(report["altitude_profile"]):
        lines.append(
            f"| {k} | {format_value(p['distance_m'] / 1000, digits=2)} | {format_value(p['altitude_m'], digits=0)} | "
            f"{p.get('leg_to_next', '')} | {format_value(p['along_track_wind_mps'])} |"
        )
    lines += ["", "## Files", ""] + [f"- `{name}`" for name in files]
    if skipped:
        lines += ["", "Not written:"] + [f"- `{name}`: {why}" for name, why in skipped.items()]
    return "\n".join(lines) + "\n"


def _level_change_marks(route) -> tuple:
    """((x, y, "↑ 1457 m"), ...) at each level change of ``route``."""
    marks = []
    for k, kind in enumerate(route.leg_kinds):
        if kind != "level":
            x, y = route.points_m[k + 1]
            marks.append((float(x), float(y), f"{'↑' if kind == 'climb' else '↓'} {route.altitudes_m[k + 1]:.0f} m"))
    return tuple(marks)


def write_level_plan_files(plan, mission, folder, *, progress=None) -> list[str]:
    """Write every file of the plan over levels into ``folder`` (a stage); returns their names."""
    progress = progress or NullProgress()
    folder = Path(folder)
    route = plan.route
    lonlat, lonlat_note = route_lonlat(mission.grid, route.points_m)
    report = level_plan_report(plan, mission, lonlat, lonlat_note)
    geo = lonlat is not None
    skipped = {} if geo else {name: lonlat_note for name in _LONLAT_FILES}
    files = [name for name in LEVEL_OUTPUT_FILES if name not in skipped]
    report["files"] = files
    report["skipped"] = skipped
    title = (f"{plan.objective} over levels: {format_value(plan.time_s, 's', 0)}, "
             f"{route.level_changes} level changes")
    # the arrows show the level the route flies farthest at
    flown = np.zeros(len(plan.problem.levels.winds))
    np.add.at(flown, route.levels[:-1], route.leg_distance_m)
    main_level = int(np.argmax(flown))
    main_wind = plan.problem.levels.winds[main_level]
    layers = MapLayers(
        wind=main_wind,
        path_m=main_wind.cell_centre_m(plan.path.cells),
        waypoints_m=route.points_m,
        blocked=mission.blocked,
        no_fly=tuple(mission.no_fly) if geo else (),
        no_fly_m=() if geo else mission.no_fly_m(),
        grid=mission.grid if geo else None,
        title=title + f" (arrows: wind at {plan.problem.levels.altitudes_m[main_level]:.0f} m)",
        level_changes=_level_change_marks(route),
        kind=mission.vehicle.kind,
    )
    dist = np.concatenate([[0.0], np.cumsum(route.leg_distance_m)])
    writers = {
        "report.json": lambda p: write_text_atomic(p, json.dumps(report, indent=2, allow_nan=False) + "\n"),
        "report.md": lambda p: write_text_atomic(p, level_report_markdown(report, files, skipped)),
        "map.png": functools.partial(write_map_png, layers),  # pickles: the figure helper can draw it
        "profile.png": lambda p: write_bytes_atomic(p, profile_png_bytes(
            dist, route.altitudes_m, route.leg_along_track_wind_mps, plan.problem.levels.altitudes_m, title=title)),
    }
    if geo:
        base_alt = float(np.min(route.altitudes_m))
        waypoint_route = Route.from_lonlat(
            lonlat,
            altitude_m=max(abs(base_alt), 1.0),
            altitudes_m=route.altitudes_m,
            altitude_reference=plan.problem.levels.altitude_reference,
            cruise_speed_mps=mission.vehicle.airspeed_mps,
            kind=mission.vehicle.kind,
            acceptance_radius_m=round(float(mission.vehicle.min_turn_radius_m), 1),
            leg_airspeeds_mps=route.leg_airspeeds_mps,
            name=mission.name or Path(mission.path).stem,
            no_fly=layers.no_fly,
            properties={k: report[k] for k in ("objective", "reached", "path_time_s", "energy_wh", "level_changes",
                                               "wind_time_used")},
        )
        writers.update({
            "map.html": functools.partial(write_map_html, layers),
            "mission.plan": lambda p: write_qgc_plan(waypoint_route, p),
            "mission.waypoints": lambda p: write_qgc_wpl(waypoint_route, p),
            "path.geojson": lambda p: write_geojson(waypoint_route, p),
            "path.kml": lambda p: write_kml(waypoint_route, p),
            "path.gpx": lambda p: write_gpx(waypoint_route, p),
        })
    with progress.stage(f"Writing {len(files)} files", total=len(files)) as bar:
        write_files(writers, folder, files, forked=("map.png", "profile.png", "map.html"), bar=bar)
    return list(files)
