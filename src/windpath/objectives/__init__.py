"""Objectives: each turns (wind, vehicle, goal, settings) into a :class:`~windpath.mdp.grid.GridMDP`.

:data:`OBJECTIVES` maps each objective's name to its settings class and builder; :func:`build_mdp`
builds the MDP of a settings object (or of a name, with default settings).
"""

from typing import ClassVar, Protocol

from windpath.errors import InvalidParameterError
from windpath.mdp.grid import GridMDP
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


class Objective(Protocol):
    """What every objective's settings offer (:class:`PaperObjective`, :class:`TimeObjective`,
    :class:`EnergyObjective`): a name, whether it is a cost, the MDP it builds, and the check of a
    solved MDP against the vehicle (the energy objective's battery)."""

    name: ClassVar[str]
    is_cost: ClassVar[bool]
    discount: float

    def build(self, wind, vehicle, goal, blocked=None, arrival=None) -> GridMDP: ...

    def check_solution(self, mdp, solution, start, vehicle) -> None: ...


#: name → settings class of every objective
OBJECTIVES: dict[str, type] = {cls.name: cls for cls in (PaperObjective, TimeObjective, EnergyObjective)}


def objective_settings_class(name: str) -> type:
    """The settings class of the objective called ``name``; a clear error listing the names otherwise."""
    try:
        return OBJECTIVES[name]
    except (KeyError, TypeError):
        raise InvalidParameterError(
            f"unknown objective {name!r}; choose one of: {', '.join(OBJECTIVES)}"
        ) from None


def as_objective(objective=None) -> Objective:
    """``objective`` as settings: a settings object as it is, a name as its default settings,
    None as the paper's."""
    if objective is None or isinstance(objective, str):
        return objective_settings_class(objective or "paper")()
    if not isinstance(objective, tuple(OBJECTIVES.values())):
        raise InvalidParameterError(
            f"no MDP builder for objective settings of type {type(objective).__name__}; "
            f"use one of {', '.join(cls.__name__ for cls in OBJECTIVES.values())}"
        )
    return objective


def build_mdp(wind, vehicle, goal, objective=None, blocked=None, arrival=None) -> GridMDP:
    """The MDP of ``objective`` (see :func:`as_objective`) on ``wind`` toward ``goal`` (and the
    ``arrival`` cells, a (rows, cols) bool mask, when given)."""
    return as_objective(objective).build(wind, vehicle, tuple(goal), blocked, arrival)


__all__ = [
    "OBJECTIVES",
    "Objective",
    "as_objective",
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
