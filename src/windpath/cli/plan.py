"""``windpath plan MISSION.toml --out DIR``: plan a mission and write its flyable files."""

from __future__ import annotations

from pathlib import Path

import click

from windpath.cli.options import Number, SchedulerType, method_options
from windpath.inputs.mission import load_mission
from windpath.outputs.figure_server import PLAN_FIGURE_MODULES, figure_server
from windpath.outputs.level_files import write_level_plan_files
from windpath.outputs.outdir import exit_on_signal, output_folder
from windpath.outputs.plan_files import write_plan_files
from windpath.outputs.report import plan_comparison_text
from windpath.progress import progress_for
from windpath.workflows.mission import mission_settings, plan_as_asked

#: most local Dask workers --workers starts
MAX_WORKERS = 256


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
@click.option("--scheduler", type=SchedulerType(), default=None,
              help='Plan the members of an ensemble mission ([wind] ensemble = "members") as Dask tasks: '
                   "'local' starts a LocalCluster, an address uses a running scheduler. [default: in this process]")
@click.option("--workers", type=Number("workers", low=1, high=MAX_WORKERS, integer=True), default=None,
              help="Workers of the LocalCluster of --scheduler local. [default: up to 4, one a core]")
@click.option("--force", is_flag=True, help="Replace files in --out that windpath did not write or that were changed since.")
@click.option("--quiet", is_flag=True, help="No progress bars and no summary line.")
@exit_on_signal
def plan(
    mission_file: Path, out_dir: str, smooth: bool, refine: bool, method, backend,
    scheduler: str | None, workers: int | None, force: bool, quiet: bool,
) -> None:
    """Plan MISSION.toml through its forecast wind and write mission files to --out.

    With [wind] ensemble = "members" every member is planned, the robust route flown and each
    candidate route's risk across the members reported; the route written is the one with the
    best [planner] ensemble_choice statistic.  All files are written, or none: a failure or a
    signal leaves the output folder as it was.
    """
    if workers is not None and scheduler != "local":
        raise click.UsageError("--workers sets the size of a local cluster: use it with --scheduler local")
    # the figure helper forks first, before any thread (a progress bar, numba's pool) starts, and
    # imports matplotlib while the mission loads and plans; --out is checked and locked before
    # the plan, and written only when the plan is done
    with (
        figure_server(PLAN_FIGURE_MODULES),
        progress_for(quiet=quiet) as progress,
        output_folder(out_dir, command="plan", force=force) as stage,
    ):
        with progress.stage(f"Loading {mission_file.name}"):
            mission = load_mission(mission_file)
        settings = mission_settings(mission, smooth=smooth, refine=refine, method=method, backend=backend)
        outcome = plan_as_asked(mission, settings, scheduler=scheduler, n_workers=workers, progress=progress)
        result, mission, ensemble, over_levels = outcome.plan, outcome.mission, outcome.ensemble, outcome.over_levels
        del outcome
        if over_levels:
            written = write_level_plan_files(result, mission, stage, progress=progress)
        else:
            # nothing holds the MDP now: freed before the figure workers fork
            result = result.released()
            ensemble = None if ensemble is None else ensemble.released()
            written = write_plan_files(result, mission, stage, progress=progress, ensemble=ensemble)
    for warning in (*mission.warnings, *(() if over_levels else result.warnings)):  # as in report.json, even with --quiet
        click.echo(f"windpath plan: warning: {warning}", err=True)
    if not quiet and over_levels:
        alts = result.route.altitudes_m
        click.echo(
            f"{result.objective} over {len(result.problem.levels.altitudes_m)} levels: {result.time_s:.0f} s, "
            f"{result.energy_wh:.1f} Wh, {result.route.level_changes} level changes ({alts.min():.0f} to "
            f"{alts.max():.0f} m); wrote {len(written)} files to {out_dir}"
        )
    elif not quiet:
        eff_text = plan_comparison_text(result, mission)
        click.echo(
            f"{result.objective}: {result.time_s:.0f} s, {eff_text}; {result.energy_wh:.1f} Wh, "
            f"{len(result.route_m)} waypoints ({result.route.stage} route, {result.solution.method}); "
            f"wrote {len(written)} files to {out_dir}"
        )
        if ensemble is not None:
            chosen = ensemble.candidate(ensemble.chosen)
            click.echo(
                f"ensemble: {chosen.label} written (best {ensemble.choice} of {len(ensemble.members)} members), "
                f"arrives in {int(chosen.spread.arrived.sum())} of them; see report.md"
            )
