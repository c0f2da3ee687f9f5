"""Objectives: each turns (wind, vehicle, goal, settings) into a :class:`~windpath.mdp.GridMDP`."""

from .paper import PaperObjective, build_paper_mdp, paper_rewards

__all__ = ["PaperObjective", "build_paper_mdp", "paper_rewards"]
