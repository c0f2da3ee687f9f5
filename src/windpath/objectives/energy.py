"""The energy objective: expected battery energy to the goal, with the airspeed as a decision.

Each transition costs P(V)·t / 3600 Wh: the vehicle's electrical power at the flown airspeed V
(:meth:`windpath.vehicle.model.Vehicle.power_w`) times the leg time at V in the wind (half of the leg in
each cell, :func:`windpath.mdp.legs.neighbour_leg_times`).  With a set of n airspeeds the MDP has
A = 8·n actions (action a = compass direction a % 8 at speed index a // 8), so the planner can fly
faster into a headwind and slower with a tailwind (speed to fly): per metre of ground the energy
is P(V) / g(V), which a headwind pushes toward higher V.

For the paper's constant-throttle vehicle P does not depend on V and the energy objective is the
time objective scaled by P / 3600.  The action models, the rule for unflyable legs and the default
fail cost (``FAIL_COST_FACTOR × rows × cols × the dearest still-air diagonal leg``, here in Wh) are those of
:mod:`windpath.objectives.cost_mdp`.  Turning costs need the heading in the state
(:mod:`windpath.objectives.heading`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from windpath.errors import InvalidParameterError, UnreachableGoalError
from windpath.mdp.grid import GridMDP
from windpath.mdp.reachability import require_reachable
from windpath.objectives.cost_mdp import (
    build_cost_mdp,
    check_action_model,
    check_airspeeds,
)
from windpath.solvers.result import Solution
from windpath.vehicle.model import Vehicle
from windpath.wind.field import WindField

__all__ = ["EnergyObjective", "build_energy_mdp", "energy_airspeeds_mps", "require_battery"]


@dataclass(frozen=True)
class EnergyObjective:
    """Settings of the energy objective.

    Attributes:
        action_model, sigma_source, sigma_omega_deg, discount: as :class:`TimeObjective`.
        fail_cost_wh: cost of leaving the grid or entering an obstacle, Wh; None → default.
        airspeeds_mps: the airspeeds offered; None → ``n_airspeeds`` spread over the vehicle's
            [min_airspeed_mps, max_airspeed_mps] (just its airspeed when it has no bounds).
        n_airspeeds: how many airspeeds when ``airspeeds_mps`` is None.
    """

    #: the objective's name in reports and mission files
    name: ClassVar[str] = "energy"
    #: True for an expected cost to minimise (γ = 1 allowed), False for a discounted reward
    is_cost: ClassVar[bool] = True

    action_model: str = "track"
    sigma_source: str = "wind"
    sigma_omega_deg: float = 20.0
    fail_cost_wh: float | None = None
    discount: float = 1.0
    airspeeds_mps: tuple[float, ...] | None = None
    n_airspeeds: int = 5

    def build(self, wind: WindField, vehicle: Vehicle, goal, blocked=None, arrival=None) -> GridMDP:
        """The MDP of these settings (:func:`build_energy_mdp`)."""
        return build_energy_mdp(wind, vehicle, goal, self, blocked, arrival)

    def check_solution(self, mdp, solution, start, vehicle) -> None:
        """Raise :class:`~windpath.errors.UnreachableGoalError` when no route from ``start`` fits the
        battery: the least expected energy is more than it holds (:func:`require_battery`)."""
        require_battery(mdp, solution, start, vehicle)

    def __post_init__(self) -> None:
        object.__setattr__(self, "sigma_omega_deg", float(self.sigma_omega_deg))
        check_action_model(self.action_model, self.sigma_source, self.sigma_omega_deg)
        if self.fail_cost_wh is not None:
            fail = float(self.fail_cost_wh)
            if not (math.isfinite(fail) and fail > 0):
                raise InvalidParameterError(f"fail_cost_wh must be a positive energy in Wh, got {self.fail_cost_wh}")
            object.__setattr__(self, "fail_cost_wh", fail)
        gamma = float(self.discount)
        if not (0.0 < gamma <= 1.0):
            raise InvalidParameterError(f"discount must lie in (0, 1], got {self.discount}")
        object.__setattr__(self, "discount", gamma)
        if int(self.n_airspeeds) != self.n_airspeeds or self.n_airspeeds < 1:
            raise InvalidParameterError(f"n_airspeeds must be a positive integer, got {self.n_airspeeds}")
        if self.airspeeds_mps is not None:
            speeds = check_airspeeds(self.airspeeds_mps)
            object.__setattr__(self, "airspeeds_mps", tuple(float(s) for s in speeds))


def energy_airspeeds_mps(vehicle: Vehicle, objective: EnergyObjective) -> np.ndarray:
    """(n,) the airspeeds the energy MDP offers."""
    if objective.airspeeds_mps is not None:
        return check_airspeeds(objective.airspeeds_mps, vehicle)
    return vehicle.airspeed_choices_mps(objective.n_airspeeds)


def build_energy_mdp(
    wind: WindField,
    vehicle: Vehicle,
    goal,
    objective: EnergyObjective = EnergyObjective(),
    blocked: np.ndarray | None = None,
    arrival: np.ndarray | None = None,
) -> GridMDP:
    """The stochastic-shortest-path MDP of expected battery energy (Wh) to ``goal``.

    Raises:
        UnreachableGoalError: no cell can reach the goal at the offered airspeeds.
    """
    speeds = energy_airspeeds_mps(vehicle, objective)

    def leg_energy_wh(speed: float, leg_times_s: np.ndarray) -> np.ndarray:
        return float(vehicle.power_w(speed)) * leg_times_s / 3600.0

    return build_cost_mdp(
        wind,
        vehicle,
        goal,
        airspeeds_mps=speeds,
        action_model=objective.action_model,
        sigma_source=objective.sigma_source,
        sigma_omega_deg=objective.sigma_omega_deg,
        leg_cost=leg_energy_wh,
        fail_cost=objective.fail_cost_wh,
        discount=objective.discount,
        blocked=blocked,
        arrival=arrival,
        objective="energy",
    )


def require_battery(mdp: GridMDP, solution: Solution, start, vehicle: Vehicle) -> float:
    """The least expected energy (Wh) from ``start``; an error when the battery cannot hold it.

    Raises:
        UnreachableGoalError: the start cannot reach the goal, or the battery is smaller than the
            least expected energy of any plan (no route fits the battery).
    """

    if mdp.objective != "energy":
        raise InvalidParameterError(f"require_battery needs an energy MDP, got objective {mdp.objective!r}")
    start = require_reachable(mdp, start)
    needed = -float(solution.values[start])
    if needed > vehicle.battery_wh:
        raise UnreachableGoalError(
            f"the battery of {vehicle.battery_wh:.4g} Wh is too small: the least expected energy from "
            f"{list(start)} to the goal {list(mdp.goal)} is {needed:.4g} Wh; use a larger battery_wh or a nearer goal"
        )
    return needed
