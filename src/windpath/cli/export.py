"""``windpath export-mdp``: write a scenario's or a mission's MDP in the generic sparse form."""

from __future__ import annotations

from pathlib import Path

import click

from windpath.cli.options import OutputFileType
from windpath.cli.scenario import scenario_options
from windpath.errors import InvalidParameterError
from windpath.inputs.mission import load_mission
from windpath.outputs.mdp_export import write_mdp_npz
from windpath.outputs.outdir import exit_on_signal, output_files
from windpath.wind.scenarios import get_scenario
from windpath.workflows.mission import mission_problem, mission_settings
from windpath.workflows.paper import configure, plan_paper
from windpath.workflows.plan import plan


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
    mission = load_mission(mission_file)
    result = plan(mission_problem(mission), mission_settings(mission, smooth=False, refine=False))
    mdp, solution = result.mdp, result.solution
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
@exit_on_signal
def export_mdp(case, out_npz: Path) -> None:
    """Write the MDP of SCENARIO (a scenario name or a MISSION.toml) to OUT_NPZ and OUT.transitions.npz.

    The scenario options apply to scenario names only; a mission file carries its own settings.
    """
    with output_files(out_npz, command="export-mdp") as stage:  # checked and locked before the plan
        mdp, solution, wind, start, scalars = case() if callable(case) else _scenario_export(case)
        main, transitions = write_mdp_npz(stage / Path(out_npz).name, mdp, solution, wind, start, scalars=scalars)
    folder = Path(out_npz).parent
    click.echo(f"wrote {folder / main.name} and {folder / transitions.name}")

