"""Can the start reach the goal?  A clear error instead of a silent wrong path."""

from __future__ import annotations

import numpy as np

from ..errors import UnreachableGoalError
from ..mdp import GridMDP
from .cost_mdp import goal_reachable

__all__ = ["reachable_mask", "require_reachable"]


def reachable_mask(mdp: GridMDP) -> np.ndarray:
    """(rows, cols) bool: cells from which some sequence of available actions reaches the goal."""
    mask = goal_reachable(mdp.transitions, mdp.rewards, mdp.goal, mdp.blocked)
    mask[mdp.goal] = True
    return mask


def require_reachable(mdp: GridMDP, start) -> tuple[int, int]:
    """Validate ``start`` and raise :class:`UnreachableGoalError` when it cannot reach the goal.

    The message names the start, the goal and the cells next to the start that the aircraft
    cannot leave toward the goal (its reachable region's border), so the user can see where the
    wind is too strong.
    """
    start = mdp.check_cell("start", start)
    mask = reachable_mask(mdp)
    if mask[start]:
        return start
    speeds = np.unique(mdp.action_speeds_mps[np.isfinite(mdp.action_speeds_mps)])
    speed_text = f" at airspeed(s) {np.round(speeds, 2).tolist()} m/s" if speeds.size else ""
    stuck = np.argwhere(~mask & ~mdp.blocked)
    near = stuck[np.argsort(np.abs(stuck - np.array(start)).max(axis=1), kind="stable")][:6].tolist()
    raise UnreachableGoalError(
        f"the goal {list(mdp.goal)} cannot be reached from the start {list(start)}{speed_text}: "
        f"no flyable leg sequence leads there from cells such as {near} "
        f"({len(stuck)} cells in all); the wind is too strong for the aircraft there — fly faster, "
        f"move the start or goal, or use a weaker wind"
    )
