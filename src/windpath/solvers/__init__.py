"""Solvers for :class:`~windpath.mdp.GridMDP`: plain functions returning a :class:`Solution`."""

from .result import Solution
from .value_iteration import value_iteration

__all__ = ["Solution", "value_iteration"]
