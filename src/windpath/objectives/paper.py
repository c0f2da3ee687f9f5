"""The paper's objective: tailwind toward the target (Eq. 13), discounted, with a goal reward.

R(s) = C · W·cos(θ − θ_T) / W_max, the component of the cell's mean wind along the bearing θ_T
from the cell to the target, scaled by C.  (The paper prints cos(θ + θ_T); its text — "the wind
component facing the target" — fixes the sign.)  R depends on the state only, so every action of a
cell has the same reward.  The paper gives no terminal reward; without one the optimal policy may
circle in a strong tailwind forever, so the goal is absorbing with a value ``goal_reward`` and
leaving the grid is worth ``-goal_reward`` (see :mod:`windpath.mdp.grid`).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from windpath.angles import N_DIRECTIONS
from windpath.errors import InvalidParameterError
from windpath.mdp.grid import GridMDP, arrival_mask
from windpath.mdp.transitions import heading_transitions
from windpath.mdp.uncertainty import derived_heading_transitions
from windpath.vehicle.model import Vehicle
from windpath.wind.field import WindField

__all__ = ["PaperObjective", "build_paper_mdp", "paper_mdp_with_wind_sigma", "paper_rewards"]


@dataclass(frozen=True)
class PaperObjective:
    """Settings of the paper's MDP.

    Attributes:
        reward_weight: C of Eq. 13 (the paper: 30).
        max_wind_mps: W_max of Eq. 13 (the paper: 15 m/s).
        discount: γ in (0, 1).
        goal_reward: value of reaching the goal (not in the paper; see module docstring).
        sigma_omega_deg: σ_ω of Eq. 12, the spread of the ground-track bearing, degrees.
    """

    #: the objective's name in reports and mission files
    name: ClassVar[str] = "paper"
    #: True for an expected cost to minimise (γ = 1 allowed), False for a discounted reward
    is_cost: ClassVar[bool] = False

    reward_weight: float = 30.0
    max_wind_mps: float = 15.0
    discount: float = 0.95
    goal_reward: float = 1000.0
    sigma_omega_deg: float = 20.0

    def build(self, wind: WindField, vehicle: Vehicle, goal, blocked=None, arrival=None) -> GridMDP:
        """The MDP of these settings (:func:`build_paper_mdp`)."""
        return build_paper_mdp(wind, vehicle, goal, self, blocked, arrival)

    def check_solution(self, mdp, solution, start, vehicle) -> None:
        """Raise :class:`~windpath.errors.UnreachableGoalError` when the solved MDP shows that no route from
        ``start`` fits the vehicle (the battery; nothing to check for this objective)."""
        return None

    def __post_init__(self) -> None:
        for name in ("reward_weight", "max_wind_mps", "goal_reward", "sigma_omega_deg"):
            value = float(getattr(self, name))
            if not (math.isfinite(value) and value > 0):
                raise InvalidParameterError(f"{name} must be a positive number, got {value}")
            object.__setattr__(self, name, value)
        gamma = float(self.discount)
        if not (0.0 < gamma < 1.0):
            raise InvalidParameterError(f"gamma (discount) must lie strictly between 0 and 1, got {gamma}")
        object.__setattr__(self, "discount", gamma)


def paper_rewards(wind: WindField, goal: tuple[int, int], objective: PaperObjective) -> np.ndarray:
    """(rows, cols) Eq. 13 reward of every cell: C·(W · unit vector to the goal)/W_max."""
    x, y = wind.cell_centres_m()
    gx, gy = wind.cell_centre_m(goal)
    dx, dy = gx - x, gy - y
    dist = np.hypot(dx, dy)
    with np.errstate(invalid="ignore", divide="ignore"):
        toward = np.where(dist > 0, (wind.u_mps * dx + wind.v_mps * dy) / dist, 0.0)
    return objective.reward_weight * toward / objective.max_wind_mps


def build_paper_mdp(
    wind: WindField,
    vehicle: Vehicle,
    goal: tuple[int, int],
    objective: PaperObjective = PaperObjective(),
    blocked: np.ndarray | None = None,
    arrival: np.ndarray | None = None,
) -> GridMDP:
    """The MDP of Section III: heading actions (Eq. 9–12) and the Eq. 13 reward; ``arrival``: cells
    that earn the goal reward besides the goal cell (an arrival radius; the paper has none)."""
    rows, cols = wind.shape
    if not (0 <= goal[0] < rows and 0 <= goal[1] < cols):
        raise InvalidParameterError(
            f"goal [row, col] = {list(goal)} is outside the {rows} x {cols} grid"
        )
    transitions = heading_transitions(
        wind.u_mps, wind.v_mps, vehicle.airspeed_mps, math.radians(objective.sigma_omega_deg)
    )
    reward = paper_rewards(wind, goal, objective)
    rewards = np.ascontiguousarray(np.broadcast_to(reward[:, None, :], (rows, N_DIRECTIONS, cols)))
    return GridMDP(
        transitions=transitions,
        rewards=rewards,
        discount=objective.discount,
        goal=tuple(goal),
        goal_value=objective.goal_reward,
        fail_value=-objective.goal_reward,
        blocked=blocked,
        objective="paper",
        action_speeds_mps=np.full(N_DIRECTIONS, vehicle.airspeed_mps),
        arrival=None if arrival is None else arrival_mask((rows, cols), goal, arrival, blocked),
    )


def paper_mdp_with_wind_sigma(wind: WindField, vehicle: Vehicle, goal, objective=None, blocked=None, arrival=None):
    """The paper's MDP (Eq. 13 reward, γ, goal reward) with σ_ω from the wind's σ instead of a constant.

    Everything but the transitions is :func:`~windpath.objectives.paper.build_paper_mdp`'s; the
    objective's ``sigma_omega_deg`` is not used.
    """
    mdp = build_paper_mdp(wind, vehicle, goal, PaperObjective() if objective is None else objective, blocked, arrival)
    return dataclasses.replace(mdp, transitions=derived_heading_transitions(wind, vehicle))
