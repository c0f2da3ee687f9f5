"""The time objective: expected flight time to the goal (a stochastic shortest path).

Rewards are −(expected seconds of each transition): the time to cross into the neighbour entered,
at the ground speed the wind triangle gives, half the leg in each cell
(:func:`windpath.mdp.legs.neighbour_leg_times`).  Reaching the goal is worth 0; leaving the grid or
entering an obstacle is worth ``−fail_cost_s``.  With the default γ = 1 the value of a cell is
minus the expected time to the goal.  The action models and the rule for unflyable legs are
described in :mod:`windpath.objectives.cost_mdp`.

Default ``fail_cost_s``: ``FAIL_COST_FACTOR (2) × rows × cols × the time of a diagonal leg in
still air`` — more than a route that visits every cell once at its still-air time, so any sensible
route to the goal beats failing, and a cell whose expected time exceeds it (only a rare escape
ends the flight there) is worth no more than failing (the MDP's value floor).  Like the paper's
goal reward it is a modelling choice (see :data:`~windpath.objectives.cost_mdp.FAIL_COST_FACTOR`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from windpath.errors import InvalidParameterError
from windpath.mdp.grid import GridMDP
from windpath.objectives.cost_mdp import (
    build_cost_mdp,
    check_action_model,
    check_airspeeds,
)
from windpath.vehicle.model import Vehicle
from windpath.wind.field import WindField

__all__ = ["TimeObjective", "build_time_mdp"]


@dataclass(frozen=True)
class TimeObjective:
    """Settings of the time objective.

    Attributes:
        action_model: "track" (the autopilot holds the track to the neighbour; default) or
            "heading" (the paper's model: hold the heading and drift).
        sigma_source: "wind" — σ_ω of the ground-track bearing derived from the wind's own σ in
            each cell (default); "fixed" — the constant ``sigma_omega_deg``.
        sigma_omega_deg: σ_ω used when ``sigma_source`` is "fixed", degrees.
        fail_cost_s: cost of leaving the grid or entering an obstacle, seconds; None → the
            default in the module docstring.
        discount: γ in (0, 1]; 1 (default) is the undiscounted expected time.
        airspeeds_mps: the airspeeds offered as decisions (A = 8 × n); None → the vehicle's.
    """

    #: the objective's name in reports and mission files
    name: ClassVar[str] = "time"
    #: True for an expected cost to minimise (γ = 1 allowed), False for a discounted reward
    is_cost: ClassVar[bool] = True

    action_model: str = "track"
    sigma_source: str = "wind"
    sigma_omega_deg: float = 20.0
    fail_cost_s: float | None = None
    discount: float = 1.0
    airspeeds_mps: tuple[float, ...] | None = None

    def build(self, wind: WindField, vehicle: Vehicle, goal, blocked=None, arrival=None) -> GridMDP:
        """The MDP of these settings (:func:`build_time_mdp`)."""
        return build_time_mdp(wind, vehicle, goal, self, blocked, arrival)

    def check_solution(self, mdp, solution, start, vehicle) -> None:
        """Raise :class:`~windpath.errors.UnreachableGoalError` when the solved MDP shows that no route from
        ``start`` fits the vehicle (the battery; nothing to check for this objective)."""
        return None

    def __post_init__(self) -> None:
        object.__setattr__(self, "sigma_omega_deg", float(self.sigma_omega_deg))
        check_action_model(self.action_model, self.sigma_source, self.sigma_omega_deg)
        if self.fail_cost_s is not None:
            fail = float(self.fail_cost_s)
            if not (math.isfinite(fail) and fail > 0):
                raise InvalidParameterError(f"fail_cost_s must be a positive number of seconds, got {self.fail_cost_s}")
            object.__setattr__(self, "fail_cost_s", fail)
        gamma = float(self.discount)
        if not (0.0 < gamma <= 1.0):
            raise InvalidParameterError(f"discount must lie in (0, 1], got {self.discount}")
        object.__setattr__(self, "discount", gamma)
        if self.airspeeds_mps is not None:
            speeds = check_airspeeds(self.airspeeds_mps)
            object.__setattr__(self, "airspeeds_mps", tuple(float(s) for s in speeds))


def build_time_mdp(
    wind: WindField,
    vehicle: Vehicle,
    goal,
    objective: TimeObjective = TimeObjective(),
    blocked: np.ndarray | None = None,
    arrival: np.ndarray | None = None,
) -> GridMDP:
    """The stochastic-shortest-path MDP of expected flight time (seconds) to ``goal``.

    Raises:
        UnreachableGoalError: no cell can reach the goal at the offered airspeeds.
    """
    return build_cost_mdp(
        wind,
        vehicle,
        goal,
        airspeeds_mps=check_airspeeds(objective.airspeeds_mps, vehicle),
        action_model=objective.action_model,
        sigma_source=objective.sigma_source,
        sigma_omega_deg=objective.sigma_omega_deg,
        leg_cost=lambda speed, leg_times_s: leg_times_s,
        fail_cost=objective.fail_cost_s,
        discount=objective.discount,
        blocked=blocked,
        arrival=arrival,
        objective="time",
    )
