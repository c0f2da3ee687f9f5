"""``windpath run SCENARIO``: one scenario, with what a researcher varies on the command line."""

from __future__ import annotations

from pathlib import Path

import click

from windpath.cli.options import method_options
from windpath.cli.scenario import scenario_options
from windpath.outputs.outdir import exit_on_signal, output_folder
from windpath.outputs.paper_report import (
    case_markdown,
    case_to_dict,
    write_case_figures,
    write_json,
)
from windpath.workflows.paper import run_case


@click.command("run")
@scenario_options
@click.option("--out", type=click.Path(), required=True, help="Folder for the report and figures.")
@method_options
@click.option("--force", is_flag=True, help="Replace files in --out that windpath did not write or that were changed since.")
@click.option("--quiet", is_flag=True, help="Print nothing on success.")
@exit_on_signal
def run(case, out: str, method, backend, force: bool, quiet: bool) -> None:
    """Run one SCENARIO (paper-case1, paper-case2, paper-case3) and write its report and figures.

    Exit status 1 (with the report written) when the policy does not reach the goal.
    """
    scenario, vehicle, objective = case
    with output_folder(out, command="run", force=force) as stage:  # checked and locked before the run
        result = run_case(scenario, vehicle, objective, method=method or "auto", backend=backend or "auto")
        record = case_to_dict(result)
        figures = write_case_figures(result, stage, "case")
        write_json({"cases": {"case": record}}, stage / "report.json")
        (stage / "report.md").write_text(f"# windpath run {scenario.name}\n\n" + case_markdown(record, figures), encoding="utf-8")
    if not record["reached"]:
        click.echo(f"windpath: warning: the policy does not reach the goal ({record['reason']}); see {out}", err=True)
        raise click.exceptions.Exit(1)
    if not quiet:
        def seconds(value):  # None: not flyable at this airspeed in this wind
            return "not flyable" if value is None else f"{value} s"

        eff = record["efficiency_pct"]
        click.echo(
            f"{scenario.name}: path {seconds(record['path_time_s'])}, straight line "
            f"{seconds(record['straight_line_time_s'])}, efficiency {'n/a' if eff is None else f'{eff:.2f} %'}"
            f"{' (' + record['comparison'] + ')' if record.get('comparison') else ''}; "
            f"wrote {Path(out) / 'report.md'}"
        )
