"""Options shared by the commands that run a scenario (``run``, ``export-mdp``)."""

from __future__ import annotations

import functools

import click

from windpath.wind.scenarios import get_scenario
from windpath.workflows.paper import configure


class CellType(click.ParamType):
    """A grid cell written ROW,COL."""

    name = "ROW,COL"

    def convert(self, value, param, ctx):
        if isinstance(value, tuple):
            return value
        try:
            row, col = (int(v) for v in str(value).split(","))
        except ValueError:
            self.fail(f"{value!r} is not a cell: write ROW,COL with two integers, e.g. 2,3", param, ctx)
        return row, col


class GridType(click.ParamType):
    """A grid size written ROWSxCOLS."""

    name = "ROWSxCOLS"

    def convert(self, value, param, ctx):
        if isinstance(value, tuple):
            return value
        try:
            rows, cols = (int(v) for v in str(value).lower().split("x"))
        except ValueError:
            self.fail(f"{value!r} is not a grid size: write ROWSxCOLS, e.g. 40x40", param, ctx)
        return rows, cols


def scenario_options(func=None, *, resolve=None):
    """Add the options a researcher varies; the command receives one ``case`` argument instead.

    ``resolve(scenario, **options)`` turns the arguments into that case (default: a scenario name
    through :func:`windpath.workflows.paper.configure`).
    """
    if func is None:
        return functools.partial(scenario_options, resolve=resolve)
    options = [
        click.option("--start", type=CellType(), help="Start cell (default: the scenario's)."),
        click.option("--goal", type=CellType(), help="Goal cell (default: the scenario's)."),
        click.option("--grid", type=GridType(), help="Rebuild the scenario's field on this grid; start and goal scale with it."),
        click.option("--gamma", type=float, help="Discount factor γ, in (0, 1). [default: 0.95]"),
        click.option("--sigma-omega-deg", type=float, help="σ_ω of the ground-track bearing, degrees. [default: 20]"),
        click.option("--goal-reward", type=float, help="Value of reaching the goal. [default: 1000]"),
        click.option("--reward-weight", "reward_weight", type=float, help="C of Eq. 13. [default: 30]"),
        click.option("--max-wind", "max_wind_mps", type=float, help="W_max of Eq. 13, m/s. [default: 15]"),
        click.option("--airspeed", "airspeed_mps", type=float, help="Airspeed V_min, m/s. [default: 20]"),
    ]

    @functools.wraps(func)
    def wrapper(scenario, start, goal, grid, gamma, sigma_omega_deg, goal_reward, reward_weight, max_wind_mps, airspeed_mps, **kwargs):
        case = (resolve or _configure_scenario)(
            scenario,
            start=start,
            goal=goal,
            grid=grid,
            airspeed_mps=airspeed_mps,
            discount=gamma,
            sigma_omega_deg=sigma_omega_deg,
            goal_reward=goal_reward,
            reward_weight=reward_weight,
            max_wind_mps=max_wind_mps,
        )
        return func(case=case, **kwargs)

    for option in reversed(options):
        wrapper = option(wrapper)
    return click.argument("scenario")(wrapper)


def _configure_scenario(scenario: str, **options):
    return configure(get_scenario(scenario), **options)
