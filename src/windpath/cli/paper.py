"""``windpath paper``: the paper's three experiments, with report and figures."""

from __future__ import annotations

from pathlib import Path

import click
import numpy as np

from windpath.cli.options import Number, SchedulerType
from windpath.outputs.figure_server import figure_server
from windpath.outputs.forked import background_writes
from windpath.outputs.outdir import exit_on_signal, output_folder
from windpath.outputs.paper_report import (
    PAPER_FIGURE_MODULES,
    case_to_dict,
    paper_markdown,
    write_case_figures,
    write_json,
)
from windpath.progress import progress_for
from windpath.wind.scenarios import get_scenario
from windpath.workflows.distributed import map_tasks
from windpath.workflows.paper import run_case, sensitivity

#: most Monte-Carlo flights per planner and case (each is a full closed-loop simulation)
MAX_FLIGHTS = 100_000

CASES = (("case1", "paper-case1"), ("case2", "paper-case2"), ("case3", "paper-case3"))


@click.command("paper")
@click.option("--out", type=click.Path(), default="results", show_default=True,
              help="Folder for report.json, report.md and the figures.")
@click.option("--flights", type=Number("flights", low=0, high=MAX_FLIGHTS, integer=True), default=500, show_default=True,
              help="Monte-Carlo flights per planner and case (0: no planner comparison).")
@click.option("--seed", type=Number(low=0, high=2**63 - 1, integer=True), default=2012, show_default=True,
              help="Seed of the simulated wind gusts, a non-negative integer.")
@click.option("--scheduler", type=SchedulerType(), default=None,
              help="Plan Case 3's 21 perturbed fields as Dask tasks: 'local' starts a LocalCluster, "
                   "an address uses a running scheduler. [default: in this process]")
@click.option("--force", is_flag=True, help="Replace files in --out that windpath did not write or that were changed since.")
@click.option("--quiet", is_flag=True, help="No progress bars; print nothing on success.")
@exit_on_signal
def paper(out: str, flights: int, seed: int, scheduler: str | None, force: bool, quiet: bool) -> None:
    """Run Cases 1-3 of the paper and write DIR/report.json, DIR/report.md and figures."""
    map_fn = map
    if scheduler is not None:

        def map_fn(fn, items):
            return map_tasks(fn, items, scheduler=None if scheduler == "local" else scheduler)

    records, figures = {}, {}
    # a case's figures are drawn (by the figure helper, forked before any thread starts, which
    # imports matplotlib while the first case plans) while the next case plans; all are written
    # before the stage is published
    with (
        figure_server(PAPER_FIGURE_MODULES),
        progress_for(quiet=quiet) as progress,
        output_folder(out, command="paper", force=force) as stage,
        background_writes() as drawing,
    ):
        for key, name in CASES:
            with progress.stage(f"{name}: plan, evaluate, fly {flights} flights per planner"):
                result = run_case(
                    get_scenario(name), n_flights=flights, rng=np.random.default_rng(seed), map_fn=map_fn
                )
                records[key] = case_to_dict(result)
                figures[key] = write_case_figures(result, stage, key, drawing)
        with progress.stage("Case 2 sensitivity to goal reward, γ and σ_ω"):
            rows = sensitivity(get_scenario("paper-case2"))
        write_json({"cases": records, "sensitivity_case2": rows}, stage / "report.json")
        (stage / "report.md").write_text(paper_markdown(records, figures, rows), encoding="utf-8")
    if not quiet:
        for key, rec in records.items():
            eff = rec["efficiency_pct"]
            click.echo(
                f"{key}: reached={rec['reached']} path {rec['path_time_s']} s, straight line "
                f"{rec['straight_line_time_s']} s, efficiency {eff if eff is None else f'{eff:.2f}'} %"
            )
        click.echo(f"wrote {Path(out) / 'report.md'}")
