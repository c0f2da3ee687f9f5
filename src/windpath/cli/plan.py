"""``windpath plan MISSION.toml --out DIR``: plan a mission and write its flyable files."""

from __future__ import annotations

from pathlib import Path

import click

from windpath.cli.options import method_options
from windpath.inputs.mission import load_mission
from windpath.outputs.outdir import exit_on_signal, output_folder
from windpath.outputs.plan_files import write_plan_files
from windpath.progress import progress_for
from windpath.workflows.mission import mission_settings, plan_mission


@click.command("plan")
@click.argument("mission_file", metavar="MISSION.toml", type=click.Path(exists=True, dir_okay=False, path_type=Path))
@click.option(
    "--out", "out_dir", required=True, type=click.Path(),
    help="Folder for report.json, report.md, mission.plan, mission.waypoints, path.geojson/.kml/.gpx, map.png/.html.",
)
@click.option(
    "--smooth/--no-smooth", default=True, show_default=True,
    help="Shortcut the grid path where a straight leg crosses no obstacle and is no slower (fewer waypoints).",
)
@click.option(
    "--refine/--no-refine", default=True, show_default=True,
    help="Refine the route continuously in the wind (removes the grid's metric bias; never slower).",
)
@method_options
@click.option("--force", is_flag=True, help="Replace files in --out that windpath did not write or that were changed since.")
@click.option("--quiet", is_flag=True, help="No progress bars and no summary line.")
@exit_on_signal
def plan(mission_file: Path, out_dir: str, smooth: bool, refine: bool, method, backend, force: bool, quiet: bool) -> None:
    """Plan MISSION.toml through its forecast wind and write mission files to --out.

    All files are written, or none: a failure or a signal leaves the output folder as it was.
    """
    # --out is checked and locked before the plan, and written only when the plan is done
    with progress_for(quiet=quiet) as progress, output_folder(out_dir, command="plan", force=force) as stage:
        with progress.stage(f"Loading {mission_file.name}"):
            mission = load_mission(mission_file)
        settings = mission_settings(mission, smooth=smooth, refine=refine, method=method, backend=backend)
        result = plan_mission(mission, settings, progress=progress)
        written = write_plan_files(result, mission, stage, progress=progress)
    for warning in getattr(result.time_axis, "warnings", ()):  # as in report.json, even with --quiet
        click.echo(f"windpath plan: warning: {warning}", err=True)
    if not quiet:
        eff = result.efficiency_pct
        eff_text = f"{eff:+.1f} % vs straight line" if eff == eff else "straight line not flyable"
        click.echo(
            f"{result.objective}: {result.time_s:.0f} s ({eff_text}), {result.energy_wh:.1f} Wh, "
            f"{len(result.route_m)} waypoints ({result.route.stage} route, {result.solution.method}); "
            f"wrote {len(written)} files to {out_dir}"
        )
