"""``windpath validate``: the time planner against Zermelo's analytic optimum, grid by grid."""

from __future__ import annotations

import math

import click

from windpath.cli.options import SPEED_MPS
from windpath.errors import InvalidParameterError
from windpath.workflows.validate import MIN_CELL_SIZE_M, SHEAR_CASES, UNIFORM_CASES, ConvergenceRow, validation_table

#: the route must come within this of the analytic optimum at the finest resolution
TOLERANCE_PCT = 0.05
#: the validation domains are laid out on a 1 km lattice: no cell may be coarser
MAX_CELL_SIZE_M = 1000.0
#: most resolutions in one run (each is a full set of solves)
MAX_CELL_SIZES = 8


def _parse_sizes(text: str) -> tuple[float, ...]:
    """The cell sizes of ``--cell-sizes``, metres: each finite, in [50, 1000] and dividing 1000."""
    try:
        sizes = tuple(float(part) for part in text.split(",") if part.strip())
    except ValueError:
        raise InvalidParameterError(
            f"--cell-sizes must be comma-separated metres, e.g. 1000,500,250; got {text!r}"
        ) from None
    if len(sizes) < 1:
        raise InvalidParameterError("--cell-sizes needs at least one cell size in metres, e.g. 1000,500,250")
    if len(sizes) > MAX_CELL_SIZES:
        raise InvalidParameterError(f"--cell-sizes takes at most {MAX_CELL_SIZES} cell sizes, got {len(sizes)}")
    for h in sizes:
        if not (math.isfinite(h) and MIN_CELL_SIZE_M <= h <= MAX_CELL_SIZE_M):
            raise InvalidParameterError(
                f"--cell-sizes: each cell size must lie in [{MIN_CELL_SIZE_M:g}, {MAX_CELL_SIZE_M:g}] m, got {h:g} m"
            )
        if abs(MAX_CELL_SIZE_M / h - round(MAX_CELL_SIZE_M / h)) > 1e-9:
            raise InvalidParameterError(
                f"--cell-sizes: each cell size must divide 1000 m (500, 250, 200, 125, 100, ...), got {h:g} m"
            )
    return sizes


def format_table(rows: list[ConvergenceRow]) -> str:
    """The validation table as plain text."""
    header = (
        f"{'case':<46} {'resolution m':>12} {'analytic s':>11} {'planner s':>10} {'error %':>8} "
        f"{'true wind s':>11} {'shortcut s':>10} {'grid path s':>11}"
    )
    lines = [header, "-" * len(header)]
    for r in rows:
        error = r.error_pct if abs(r.error_pct) >= 5e-4 else 0.0  # no "-0.000"
        lines.append(
            f"{r.case:<46} {r.cell_size_m:>12.0f} {r.analytic_s:>11.2f} {r.planner_s:>10.2f} {error:>8.3f} "
            f"{r.true_wind_s:>11.2f} {r.shortcut_s:>10.2f} {r.grid_path_s:>11.2f}"
        )
    return "\n".join(lines)


@click.command("validate")
@click.option(
    "--cell-sizes", default="1000,500,250", show_default=True, help="Grid resolutions in metres (each divides 1000)."
)
@click.option("--airspeed", "airspeed_mps", default=20.0, show_default=True, type=SPEED_MPS,
              help="Airspeed, m/s, in (0, 343].")
@click.option("--quick", is_flag=True,
              help="One uniform and one shear case, at 1000 m and 500 m unless --cell-sizes is given (a fast smoke check).")
@click.pass_context
def validate(ctx: click.Context, cell_sizes: str, airspeed_mps: float, quick: bool) -> None:
    """Compare the route `windpath plan` flies with Zermelo's least time (uniform wind, linear shear).

    Exit status 0 when every case is within 0.05 % of the analytic optimum at the finest resolution,
    1 otherwise.
    """
    sizes = _parse_sizes(cell_sizes)
    if quick:
        given = ctx.get_parameter_source("cell_sizes") is not click.core.ParameterSource.DEFAULT
        rows = validation_table(
            sizes if given else (1000.0, 500.0),
            airspeed_mps,
            uniform_cases=UNIFORM_CASES[:1],
            shear_cases=SHEAR_CASES[1:2],
        )
    else:
        rows = validation_table(sizes, airspeed_mps)
    click.echo(format_table(rows))
    finest = min(r.cell_size_m for r in rows)
    worst = max(abs(r.error_pct) for r in rows if r.cell_size_m == finest)
    verdict = "PASS" if worst <= TOLERANCE_PCT else "FAIL"
    click.echo(f"\n{verdict}: largest |error| at {finest:g} m is {worst:.3f} % (limit {TOLERANCE_PCT:g} %)")
    if verdict == "FAIL":
        ctx.exit(1)
