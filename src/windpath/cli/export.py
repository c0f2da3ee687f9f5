"""``windpath export-mdp``: write a scenario's or a mission's MDP in the generic sparse form."""

from __future__ import annotations

from pathlib import Path

import click

from ..errors import InvalidParameterError
from ..experiments import configure, plan_paper
from ..export import write_mdp_npz
from ..scenarios import get_scenario
from .options import OutputFileType, scenario_options


def _scenario_export(case):
    scenario, vehicle, objective = case
    plan = plan_paper(scenario.wind, vehicle, scenario.start, scenario.goal, objective)
    scalars = {
        "sigma_omega_deg": objective.sigma_omega_deg,
        "airspeed_mps": vehicle.airspeed_mps,
        "max_wind_mps": objective.max_wind_mps,
        "reward_weight": objective.reward_weight,
        "goal_reward": objective.goal_reward,
    }
    return plan.mdp, plan.solution, scenario.wind, scenario.start, scalars


def _mission_export(mission_file: Path):
    from ..mission import load_mission
    from ..planning import solve_mission_mdp

    mission = load_mission(mission_file)
    mdp, solution = solve_mission_mdp(mission)
    p = mission.planner
    scalars = {
        "sigma_omega_deg": p.sigma_omega_deg,
        "airspeed_mps": mission.vehicle.airspeed_mps,
        "max_wind_mps": p.max_wind_mps,
        "reward_weight": p.reward_weight,
        "goal_reward": p.goal_reward,
    }
    return mdp, solution, mission.wind, mission.start_cell, scalars


def mission_or_scenario(scenario: str, **options):
    """A scenario case, or — for a .toml file — a deferred mission export (options must be unset)."""
    path = Path(scenario)
    if path.suffix.lower() == ".toml":
        if any(value is not None for value in options.values()):
            raise InvalidParameterError(
                f"options such as --gamma or --start apply to scenario names; set them in the mission file {path.name}"
            )
        return lambda: _mission_export(path)
    return configure(get_scenario(scenario), **options)


@click.command("export-mdp")
@scenario_options(resolve=mission_or_scenario)
@click.argument("out_npz", type=OutputFileType())
def export_mdp(case, out_npz: Path) -> None:
    """Write the MDP of SCENARIO (a scenario name or a MISSION.toml) to OUT_NPZ and OUT.transitions.npz.

    The scenario options apply to scenario names only; a mission file carries its own settings.
    """
    mdp, solution, wind, start, scalars = case() if callable(case) else _scenario_export(case)
    main, transitions = write_mdp_npz(out_npz, mdp, solution, wind, start, scalars=scalars)
    click.echo(f"wrote {main} and {transitions}")

