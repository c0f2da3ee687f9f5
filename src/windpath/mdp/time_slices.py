"""One time slice of the time-expanded MDP: where each action goes and how long each leg takes.

Action a (0..7) flies the track toward neighbour a (the autopilot crabs into the wind, as
:mod:`windpath.mdp.legs`).  With ``spread`` > 0 it enters neighbour a with probability 1 − spread and
each of the two neighbours beside it with spread / 2 — a small-noise model around the intended
leg.  Mass on a neighbour whose leg cannot be flown in that wind is dropped and the rest
renormalised; an action without flyable mass is not offered.  The clock advances by the leg time
of the neighbour actually entered.
"""

from __future__ import annotations

import numpy as np

from windpath.angles import N_DIRECTIONS
from windpath.errors import InvalidParameterError
from windpath.mdp.grid import GridMDP, arrival_mask
from windpath.mdp.kernels import leg_times
from windpath.wind.field import WindField

__all__ = ["track_slice", "check_spread", "expected_leg_rewards", "slice_mdp"]


def check_spread(spread: float) -> float:
    spread = float(spread)
    if not (0.0 <= spread < 1.0):
        raise InvalidParameterError(f"spread must lie in [0, 1), got {spread}")
    return spread


def _action_neighbours(a: int, spread: float) -> tuple[tuple[int, float], ...]:
    """(neighbour, probability before renormalisation) of action a: the intended one and its two sides."""
    if spread == 0.0:
        return ((a, 1.0),)
    return ((a, 1.0 - spread), ((a + 1) % N_DIRECTIONS, spread / 2), ((a - 1) % N_DIRECTIONS, spread / 2))


def track_slice(wind: WindField, airspeed_mps: float, spread: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """(transitions (rows, 8, 8, cols) float32, leg_times_s (rows, 8, cols) float64) in ``wind``.

    ``leg_times_s`` is inf where a leg cannot be flown; transitions of an action not offered are 0.
    Built action by action straight into the solver's layout (no float64 copy of the masses).
    """
    spread = check_spread(spread)
    times = leg_times(wind, airspeed_mps)  # (rows, 8, cols), as costs.neighbour_leg_times
    flyable = np.isfinite(times)
    rows, _, cols = times.shape
    out = np.zeros((rows, N_DIRECTIONS, N_DIRECTIONS, cols), dtype=np.float32)
    for a in range(N_DIRECTIONS):
        pairs = _action_neighbours(a, spread)
        total = np.zeros((rows, cols))
        for k, p in pairs:
            total += np.where(flyable[:, k, :], p, 0.0)
        # the intended leg must be flyable, otherwise the action is not offered
        scale = np.where(flyable[:, a, :], 1.0 / np.where(total > 0, total, 1.0), 0.0)
        for k, p in pairs:
            out[:, a, k, :] = np.where(flyable[:, k, :], p * scale, 0.0)
    return out, times


def expected_leg_rewards(transitions: np.ndarray, leg_times_s: np.ndarray) -> np.ndarray:
    """(rows, A, cols) −Σ_k P_k τ_k, the expected leg time as a reward; −inf where an action is not offered."""
    rows, n_actions, n_nb, cols = transitions.shape
    finite_times = np.where(np.isfinite(leg_times_s), leg_times_s, 0.0)
    rewards = np.zeros((rows, n_actions, cols))
    offered = np.zeros((rows, cols), bool)
    for a in range(n_actions):
        offered[:] = False
        for k in range(n_nb):
            p = transitions[:, a, k, :]
            if np.any(p):
                rewards[:, a, :] -= p * finite_times[:, k, :]
                offered |= p > 0
        rewards[:, a, :][~offered] = -np.inf
    return rewards


def slice_mdp(transitions: np.ndarray, leg_times_s: np.ndarray, goal, fail_value: float, blocked=None,
              arrival=None) -> GridMDP:
    """The steady time MDP of one slice: rewards = −expected leg time, γ = 1, goal (and the other
    ``arrival`` cells) worth 0."""
    rows, cols = transitions.shape[0], transitions.shape[3]
    return GridMDP(
        transitions=transitions,
        rewards=expected_leg_rewards(transitions, leg_times_s),
        discount=1.0,
        goal=tuple(goal),
        goal_value=0.0,
        fail_value=float(fail_value),
        blocked=blocked,
        objective="time",
        arrival=None if arrival is None else arrival_mask((rows, cols), goal, arrival, blocked),
    )
