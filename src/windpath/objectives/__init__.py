"""Objectives: each turns (wind, vehicle, goal, settings) into a :class:`~windpath.mdp.GridMDP`."""

from .energy import EnergyObjective, build_energy_mdp, energy_airspeeds_mps, require_battery
from .paper import PaperObjective, build_paper_mdp, paper_rewards
from .reachability import reachable_mask, require_reachable
from .time import TimeObjective, build_time_mdp
from .uncertainty import derived_heading_transitions, derived_sigma_omega, ground_bearing_spread

__all__ = [
    "EnergyObjective",
    "PaperObjective",
    "TimeObjective",
    "build_energy_mdp",
    "build_paper_mdp",
    "build_time_mdp",
    "derived_heading_transitions",
    "derived_sigma_omega",
    "energy_airspeeds_mps",
    "ground_bearing_spread",
    "paper_rewards",
    "reachable_mask",
    "require_battery",
    "require_reachable",
]
