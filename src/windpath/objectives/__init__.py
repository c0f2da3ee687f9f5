"""Objectives: each turns (wind, vehicle, goal, settings) into a :class:`~windpath.mdp.grid.GridMDP`.

:data:`OBJECTIVES` maps each objective's name to its settings class and builder; :func:`build_mdp`
builds the MDP of a settings object (or of a name, with default settings).
"""

from typing import Callable

from windpath.errors import InvalidParameterError
from windpath.mdp.reachability import reachable_mask, require_reachable
from windpath.mdp.uncertainty import (
    derived_heading_transitions,
    derived_sigma_omega,
    ground_bearing_spread,
)
from windpath.objectives.energy import (
    EnergyObjective,
    build_energy_mdp,
    energy_airspeeds_mps,
    require_battery,
)
from windpath.objectives.paper import (
    PaperObjective,
    build_paper_mdp,
    paper_mdp_with_wind_sigma,
    paper_rewards,
)
from windpath.objectives.policy_evaluation import evaluate_policy
from windpath.objectives.time import TimeObjective, build_time_mdp

#: name → (settings class, builder(wind, vehicle, goal, settings, blocked) -> GridMDP)
OBJECTIVES: dict[str, tuple[type, Callable]] = {
    "paper": (PaperObjective, build_paper_mdp),
    "time": (TimeObjective, build_time_mdp),
    "energy": (EnergyObjective, build_energy_mdp),
}


def objective_settings_class(name: str) -> type:
    """The settings class of the objective called ``name``; a clear error listing the names otherwise."""
    try:
        return OBJECTIVES[name][0]
    except (KeyError, TypeError):
        raise InvalidParameterError(
            f"unknown objective {name!r}; choose one of: {', '.join(OBJECTIVES)}"
        ) from None


def build_mdp(wind, vehicle, goal, objective=None, blocked=None):
    """The MDP of ``objective``: a settings object (PaperObjective — the default —, TimeObjective or
    EnergyObjective) or an objective's name (its default settings)."""
    if objective is None or isinstance(objective, str):
        objective = objective_settings_class(objective or "paper")()
    for settings_cls, builder in OBJECTIVES.values():
        if isinstance(objective, settings_cls):
            return builder(wind, vehicle, tuple(goal), objective, blocked)
    raise InvalidParameterError(
        f"no MDP builder for objective settings of type {type(objective).__name__}; "
        f"use one of {', '.join(cls.__name__ for cls, _ in OBJECTIVES.values())}"
    )


__all__ = [
    "OBJECTIVES",
    "EnergyObjective",
    "PaperObjective",
    "TimeObjective",
    "build_energy_mdp",
    "build_mdp",
    "build_paper_mdp",
    "build_time_mdp",
    "derived_heading_transitions",
    "derived_sigma_omega",
    "energy_airspeeds_mps",
    "evaluate_policy",
    "ground_bearing_spread",
    "objective_settings_class",
    "paper_mdp_with_wind_sigma",
    "paper_rewards",
    "reachable_mask",
    "require_battery",
    "require_reachable",
]
