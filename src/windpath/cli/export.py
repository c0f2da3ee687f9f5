"""``windpath export-mdp``: write a scenario's MDP in the generic sparse form."""

from __future__ import annotations

from pathlib import Path

import click

from ..experiments import plan_paper
from ..export import write_mdp_npz
from .options import scenario_options


@click.command("export-mdp")
@scenario_options
@click.argument("out_npz", type=click.Path(path_type=Path))
def export_mdp(case, out_npz: Path) -> None:
    """Write SCENARIO's MDP to OUT_NPZ and OUT.transitions.npz (format in the README)."""
    scenario, vehicle, objective = case
    plan = plan_paper(scenario.wind, vehicle, scenario.start, scenario.goal, objective)
    main, transitions = write_mdp_npz(
        out_npz, plan.mdp, plan.solution, scenario.wind, scenario.start,
        scalars={
            "sigma_omega_deg": objective.sigma_omega_deg,
            "airspeed_mps": vehicle.airspeed_mps,
            "max_wind_mps": objective.max_wind_mps,
            "reward_weight": objective.reward_weight,
            "goal_reward": objective.goal_reward,
        },
    )
    click.echo(f"wrote {main} and {transitions}")
