"""Every file of a planned mission, written all or nothing (:func:`write_plan_outputs`).

:func:`write_plan_files` writes them into a folder as it is (a command's stage from
:func:`windpath.outputs.outdir.output_folder`); :func:`write_plan_outputs` stages them itself.
"""

from __future__ import annotations

import json
from pathlib import Path

from windpath.outputs.figures.maps import MapLayers, map_html, map_png_bytes
from windpath.outputs.geojson import write_geojson
from windpath.outputs.gpx import write_gpx
from windpath.outputs.kml import write_kml
from windpath.outputs.outdir import (
    staged_output_dir,
    write_bytes_atomic,
    write_text_atomic,
)
from windpath.outputs.qgc_plan import write_qgc_plan
from windpath.outputs.qgc_wpl import write_qgc_wpl
from windpath.outputs.report import (
    DEFAULT_ALTITUDE_M,
    format_value,
    plan_report,
    report_markdown,
)
from windpath.outputs.route import Route, reference_lon, route_lonlat, unwrap_geometry
from windpath.progress import NullProgress

__all__ = ["write_plan_outputs", "write_plan_files", "OUTPUT_FILES"]

#: every file :func:`write_plan_outputs` writes (the lon/lat ones only when the grid has lon/lat)
OUTPUT_FILES = (
    "report.json", "report.md", "map.png", "map.html",
    "mission.plan", "mission.waypoints", "path.geojson", "path.kml", "path.gpx",
)
_LONLAT_FILES = ("map.html", "mission.plan", "mission.waypoints", "path.geojson", "path.kml", "path.gpx")


def write_plan_outputs(plan, mission, out_dir, *, progress=None) -> list[Path]:
    """Write every output file of ``plan`` into ``out_dir``; returns their paths.

    All files are written into a stage beside ``out_dir`` and moved in only when every one
    succeeded (:func:`windpath.outputs.outdir.staged_output_dir`); an existing ``out_dir`` is
    fine (files of the same names are replaced, others kept).  Formats that need longitude /
    latitude are skipped, with the reason in the reports, when the mission's grid has none.

    Raises:
        OutputError: the output folder cannot be created or written.
    """
    with staged_output_dir(out_dir) as stage:
        names = write_plan_files(plan, mission, stage, progress=progress)
    return [Path(out_dir) / name for name in names]


def write_plan_files(plan, mission, folder, *, progress=None) -> list[str]:
    """Write every output file of ``plan`` straight into the existing ``folder``; returns their names.

    No staging: ``folder`` is meant to be a stage (:func:`windpath.outputs.outdir.output_folder`).
    """
    progress = progress or NullProgress()
    folder = Path(folder)
    lonlat, lonlat_note = route_lonlat(mission.grid, plan.route_m)
    report = plan_report(plan, mission, lonlat, lonlat_note, altitude_m=DEFAULT_ALTITUDE_M)
    geo = lonlat is not None
    skipped = {} if geo else {name: lonlat_note for name in _LONLAT_FILES}
    files = [name for name in OUTPUT_FILES if name not in skipped]
    report["files"] = files
    report["skipped"] = skipped
    title = (
        f"{plan.objective} objective: {format_value(plan.time_s, 's', 0)} vs straight line "
        f"{format_value(plan.straight_line_timing.time_s, 's', 0)} ({format_value(plan.efficiency_pct, '%')})"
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
    )
    writers = {
        "report.json": lambda p: write_text_atomic(p, json.dumps(report, indent=2, allow_nan=False) + "\n"),
        "report.md": lambda p: write_text_atomic(p, report_markdown(report, files, skipped)),
        "map.png": lambda p: write_bytes_atomic(p, map_png_bytes(layers)),
    }
    if geo:
        route = Route.from_lonlat(
            lonlat,
            altitude_m=DEFAULT_ALTITUDE_M,
            cruise_speed_mps=mission.vehicle.airspeed_mps,
            # a fixed wing cannot pass a corner tighter than its turn radius
            acceptance_radius_m=round(float(mission.vehicle.min_turn_radius_m), 1),
            leg_airspeeds_mps=plan.route.leg_airspeeds_mps,
            name=mission.name or Path(mission.path).stem,
            no_fly=tuple(mission.no_fly),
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
        for name in files:
            writers[name](folder / name)
            bar.advance()
    return list(files)
