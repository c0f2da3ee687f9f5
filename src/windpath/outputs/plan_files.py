"""Every file of a planned mission, written all or nothing (:func:`write_plan_outputs`).

:func:`write_plan_files` writes them into a folder as it is (a command's stage from
:func:`windpath.outputs.outdir.output_folder`); :func:`write_plan_outputs` stages them itself.
"""

from __future__ import annotations

import dataclasses
import functools
import json
from pathlib import Path

from windpath.outputs.ensemble_report import ENSEMBLE_FIGURES, ensemble_figures, ensemble_markdown, ensemble_report
from windpath.outputs.figures.maps import MapLayers, write_map_html, write_map_png
from windpath.outputs.forked import write_files
from windpath.outputs.geojson import write_geojson
from windpath.outputs.gpx import write_gpx
from windpath.outputs.kml import write_kml
from windpath.outputs.legs import route_legs
from windpath.outputs.outdir import (
    staged_output_dir,
    write_bytes_atomic,
    write_text_atomic,
)
from windpath.outputs.qgc_plan import write_qgc_plan
from windpath.outputs.qgc_wpl import write_qgc_wpl
from windpath.outputs.report import (
    DEFAULT_ALTITUDE_M,
    DEFAULT_DEPTH_M,
    format_value,
    plan_report,
    report_markdown,
)
from windpath.outputs.route import Route, reference_lon, route_lonlat, unwrap_geometry
from windpath.outputs.slocum import DEFAULT_WAYPOINT_RADIUS_M, goto_list_name, write_goto_list
from windpath.outputs.wording import comparison_text
from windpath.progress import NullProgress

__all__ = ["write_plan_outputs", "write_plan_files", "OUTPUT_FILES", "output_files_for"]

#: every file :func:`write_plan_outputs` writes for an aircraft or an AUV (the lon/lat ones only
#: when the grid has lon/lat); a glider gets ``goto_l10.ma`` instead of the two MAVLink missions
OUTPUT_FILES = (
    "report.json", "report.md", "map.png", "map.html",
    "mission.plan", "mission.waypoints", "path.geojson", "path.kml", "path.gpx",
)
_LONLAT_FILES = ("map.html", "mission.plan", "mission.waypoints", "path.geojson", "path.kml", "path.gpx",
                 goto_list_name())
_MAVLINK_FILES = ("mission.plan", "mission.waypoints")
#: the files drawn (most of the writing time), each in a child process beside the rest
FIGURE_FILES = ("map.png", "map.html")


def output_files_for(kind: str) -> tuple[str, ...]:
    """The files written for a vehicle kind: MAVLink missions (ArduPlane / ArduSub) for an
    aircraft or an AUV, the Slocum goto list for a glider."""
    if kind == "glider":
        files = [name for name in OUTPUT_FILES if name not in _MAVLINK_FILES]
        return tuple(files[:4] + [goto_list_name()] + files[4:])
    return OUTPUT_FILES


def write_plan_outputs(plan, mission, out_dir, *, progress=None, ensemble=None) -> list[Path]:
    """Write every output file of ``plan`` into ``out_dir``; returns their paths.

    All files are written into a stage beside ``out_dir`` and moved in only when every one
    succeeded (:func:`windpath.outputs.outdir.staged_output_dir`); an existing ``out_dir`` is
    fine (files of the same names are replaced, others kept).  Formats that need longitude /
    latitude are skipped, with the reason in the reports, when the mission's grid has none.

    Raises:
        OutputError: the output folder cannot be created or written.
    """
    with staged_output_dir(out_dir) as stage:
        names = write_plan_files(plan, mission, stage, progress=progress, ensemble=ensemble)
    return [Path(out_dir) / name for name in names]


def write_plan_files(plan, mission, folder, *, progress=None, ensemble=None) -> list[str]:
    """Write every output file of ``plan`` straight into the existing ``folder``; returns their names.

    No staging: ``folder`` is meant to be a stage (:func:`windpath.outputs.outdir.output_folder`).
    With ``ensemble`` (a :class:`~windpath.workflows.ensemble.EnsemblePlan` whose ``plan`` is
    ``plan``) the reports gain the members and the risk summary, the maps the members' routes,
    and the ensemble's figures are written too.
    """
    progress = progress or NullProgress()
    folder = Path(folder)
    vehicle = mission.vehicle
    kind = getattr(vehicle, "kind", "fixed-wing")
    altitude_m = getattr(mission, "altitude_m", None) or DEFAULT_ALTITUDE_M
    depth_m = getattr(mission, "depth_m", None)
    depth_m = DEFAULT_DEPTH_M if depth_m is None else depth_m
    lonlat, lonlat_note = route_lonlat(mission.grid, plan.route_m)
    report = plan_report(plan, mission, lonlat, lonlat_note, altitude_m=altitude_m, depth_m=depth_m)
    geo = lonlat is not None
    all_files = output_files_for(kind)
    skipped = {} if geo else {name: lonlat_note for name in all_files if name in _LONLAT_FILES}
    files = [name for name in all_files if name not in skipped]
    if ensemble is not None:
        report.update(ensemble_report(ensemble, float(mission.vehicle.battery_wh)))
        files += list(ENSEMBLE_FIGURES)
    report["files"] = files
    report["skipped"] = skipped
    # one short line: what the straight line crosses is on the map itself (and in report.md)
    title = (
        f"{plan.objective} objective: {format_value(plan.time_s, 's', 0)}, "
        f"{comparison_text(plan.efficiency_pct, flyable=bool(plan.straight_line_timing.feasible))} "
        f"({format_value(plan.straight_line_timing.time_s, 's', 0)})"
    )
    layers = MapLayers(
        wind=mission.wind,
        path_m=plan.path_m,
        waypoints_m=plan.route_m,
        blocked=mission.blocked,
        # the zones are cut at ±180°; on the map they join again about the region's longitude
        no_fly=tuple(unwrap_geometry(z, reference_lon(mission.grid, lonlat[:, 0])) for z in mission.no_fly) if geo else (),
        no_fly_m=() if geo else mission.no_fly_m(),
        grid=mission.grid if geo else None,
        title=title,
        no_fly_names=tuple(getattr(mission, "no_fly_names", ()) or ()),
        # the line the plan is compared with (plan.straight_line_timing): the exact start to the goal
        # (or to its arrival circle)
        straight_m=plan.problem.straight_m,
        goal_m=plan.problem.goal_m,
        arrival_radius_m=plan.problem.arrival_radius_m,
        legs=route_legs(plan.route_m, plan.route_timing, plan.route.leg_airspeeds_mps, mission.wind, vehicle),
        kind=kind,
    )
    if ensemble is not None:
        layers = _ensemble_layers(layers, ensemble)
    writers = {
        "report.json": lambda p: write_text_atomic(p, json.dumps(report, indent=2, allow_nan=False) + "\n"),
        "report.md": lambda p: write_text_atomic(
            p, report_markdown(report, files, skipped) + (ensemble_markdown(report) if ensemble is not None else "")
        ),
        "map.png": functools.partial(write_map_png, layers),  # pickles: the figure helper can draw it
    }
    if geo:
        # a fixed wing cannot pass a corner tighter than its turn radius; a glider fixes its
        # position only when it surfaces, so its waypoints are reached within a wider circle
        radius = float(vehicle.min_turn_radius_m)
        if kind == "glider":
            radius = max(radius, DEFAULT_WAYPOINT_RADIUS_M)
        route = Route.from_lonlat(
            lonlat,
            altitude_m=altitude_m,
            cruise_speed_mps=vehicle.airspeed_mps,
            acceptance_radius_m=round(radius, 1),
            kind=kind,
            depth_m=depth_m,
            no_fly_names=layers.no_fly_names if len(layers.no_fly_names) == len(layers.no_fly) else (),
            leg_airspeeds_mps=plan.route.leg_airspeeds_mps,
            name=mission.name or Path(mission.path).stem,
            no_fly=tuple(mission.no_fly),
            properties={
                k: report[k]
                for k in ("objective", "reached", "path_time_s", "straight_line_time_s", "comparison",
                          "efficiency_pct", "energy_wh", "wind_time_used", "wind_source")
            },
        )
        writers.update({
            "map.html": functools.partial(write_map_html, layers),
            "mission.plan": lambda p: write_qgc_plan(route, p),
            "mission.waypoints": lambda p: write_qgc_wpl(route, p),
            "path.geojson": lambda p: write_geojson(route, p),
            "path.kml": lambda p: write_kml(route, p),
            "path.gpx": lambda p: write_gpx(route, p),
            goto_list_name(): lambda p: write_goto_list(route, p),
        })
    if ensemble is not None:
        for name, png in ensemble_figures(ensemble).items():
            writers[name] = lambda p, png=png: write_bytes_atomic(p, png())
    with progress.stage(f"Writing {len(files)} files", total=len(files)) as bar:
        write_files(writers, folder, files, forked=FIGURE_FILES + tuple(ENSEMBLE_FIGURES), bar=bar)
    return list(files)


def _ensemble_layers(layers: MapLayers, ensemble) -> MapLayers:
    """The map's layers with the members' own routes, the robust route (unless it is the route
    flown) and a title naming the route written."""
    robust = ensemble.candidate("robust")
    chosen = ensemble.candidate(ensemble.chosen)
    members = tuple((f"member {k}'s route", m.route.points_m) for k, m in enumerate(ensemble.members) if m.reached)
    return dataclasses.replace(
        layers,
        member_routes_m=members,
        robust_route_m=None if robust.same_as == chosen.same_as else robust.route.points_m,
        title=f"{layers.title}; {chosen.label} of {len(ensemble.members)} members (best {ensemble.choice})",
    )
