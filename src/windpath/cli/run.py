"""``windpath run SCENARIO``: one scenario, with what a researcher varies on the command line."""

from __future__ import annotations

from pathlib import Path

import click

from ..experiments import run_case
from ..outdir import staged_output_dir
from ..report import case_markdown, case_to_dict, write_case_figures, write_json
from .options import scenario_options


@click.command("run")
@scenario_options
@click.option("--out", type=click.Path(path_type=Path), required=True, help="Folder for the report and figures.")
@click.option("--quiet", is_flag=True, help="Print nothing on success.")
def run(case, out: Path, quiet: bool) -> None:
    """Run one SCENARIO (paper-case1, paper-case2, paper-case3) and write its report and figures.

    Exit status 1 (with the report written) when the policy does not reach the goal.
    """
    scenario, vehicle, objective = case
    result = run_case(scenario, vehicle, objective)
    record = case_to_dict(result)
    with staged_output_dir(out) as stage:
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
            f"{seconds(record['straight_line_time_s'])}, efficiency {'n/a' if eff is None else f'{eff:.2f} %'}; "
            f"wrote {Path(out) / 'report.md'}"
        )
