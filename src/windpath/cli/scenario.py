"""The options a researcher varies on a paper scenario (``run``, ``export-mdp``)."""

from __future__ import annotations

import functools

import click

from windpath.cli.options import GAMMA, GOAL_REWARD, REWARD_WEIGHT, SIGMA_OMEGA_DEG, SPEED_MPS, CellType, GridType
from windpath.wind.scenarios import get_scenario
from windpath.workflows.paper import configure

__all__ = ["scenario_options"]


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
        click.option("--gamma", type=GAMMA, help="Discount factor γ, in (0, 1). [default: 0.95]"),
        click.option("--sigma-omega-deg", type=SIGMA_OMEGA_DEG, help="σ_ω of the ground-track bearing, degrees, in (0, 180]. [default: 20]"),
        click.option("--goal-reward", type=GOAL_REWARD, help="Value of reaching the goal, in (0, 1e9]. [default: 1000]"),
        click.option("--reward-weight", "reward_weight", type=REWARD_WEIGHT, help="C of Eq. 13, in (0, 1e9]. [default: 30]"),
        click.option("--max-wind", "max_wind_mps", type=SPEED_MPS, help="W_max of Eq. 13, m/s, in (0, 343]. [default: 15]"),
        click.option("--airspeed", "airspeed_mps", type=SPEED_MPS, help="Airspeed V_min, m/s, in (0, 343]. [default: 20]"),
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
