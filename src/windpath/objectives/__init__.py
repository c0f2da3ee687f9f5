"""Objectives: each turns (wind, vehicle, goal, settings) into a :class:`~windpath.mdp.GridMDP`."""

from .paper import PaperObjective, build_paper_mdp, paper_rewards
from .reachability import reachable_mask, require_reachable
from .time import TimeObjective, build_time_mdp
from .uncertainty import derived_heading_transitions, derived_sigma_omega, ground_bearing_spread

__all__ = [
    "PaperObjective",
    "TimeObjective",
    "build_paper_mdp",
    "build_time_mdp",
    "derived_heading_transitions",
    "derived_sigma_omega",
    "ground_bearing_spread",
    "paper_rewards",
    "reachable_mask",
    "require_reachable",
]
