"""Time and energy over levels: the costs of flying a leg at a level and of changing level.

Each level is the time or energy objective's MDP on that level's wind (the same action models,
spreads and airspeeds as in two dimensions), built without the rule that drops cells unable to
reach the goal on their own level (they may reach it through another).  The levels are stacked
into one GridMDP with a level-change action (:mod:`windpath.mdp.levels`).

Changing level is a climb or descent of Δh between neighbouring levels, flown circling over the
cell at the cruise airspeed V (no horizontal progress; the circle's drift is not modelled):

* **time**: Δh / (c + w) climbing at the vehicle's climb rate c, Δh / (s − w) descending at its
  sink rate s, in an updraught w (m/s, up; the mean of the two levels' w at the cell; zero
  without vertical air).  A move whose vertical ground speed is not positive is not offered.
* **energy**: climbing draws level-flight power P(V) plus m·g·c / η (the potential energy
  m·g·Δh / η over the climb); descending draws P(V) − m·g·s / η, never below the floor
  :func:`power_floor_w` (the motor does not charge the battery: no free energy).  An up-and-down
  cycle therefore always costs at least its level-flight energy.  Without a mass (a neutrally
  buoyant underwater vehicle) a level change costs its time at the vehicle's power.
* **vertical air on level legs** (energy): holding altitude in an updraught w needs m·g·w / η
  less power, P(V) − m·g·w / η (floored likewise), in the cell the leg leaves; a downdraught
  costs more.  Time on level legs does not change.

Each level's power model flies at that level's altitude (ISA density, :mod:`windpath.vehicle.power`).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from windpath.errors import InvalidParameterError
from windpath.mdp.grid import GridMDP
from windpath.mdp.levels import LevelMDP, stack_levels
from windpath.objectives.cost_mdp import build_cost_mdp, check_airspeeds
from windpath.objectives.energy import EnergyObjective, energy_airspeeds_mps
from windpath.objectives.time import TimeObjective
from windpath.solvers.shortest_path import shortest_path_values
from windpath.vehicle.model import Vehicle
from windpath.vehicle.power import STANDARD_GRAVITY_MPS2
from windpath.wind.field import WindField

__all__ = ["MIN_POWER_FRACTION", "build_level_mdp", "level_vehicle", "power_floor_w", "vertical_costs"]

#: the least power the vehicle draws in lift or in a descent, as a fraction of level-flight power
#: at the same airspeed (idle motor and avionics), when the power model gives no avionics load
MIN_POWER_FRACTION = 0.05
#: the highest altitude whose air density the power model is given (the ISA troposphere)
_MAX_POWER_ALTITUDE_M = 11_000.0


def level_vehicle(vehicle: Vehicle, altitude_m: float) -> Vehicle:
    """``vehicle`` flying at ``altitude_m``: its power model at that altitude's ISA density (a vehicle
    without one, or an underwater altitude, unchanged)."""
    model = vehicle.power_model
    if model is None or altitude_m < 0:
        return vehicle
    altitude = min(float(altitude_m), _MAX_POWER_ALTITUDE_M)
    return dataclasses.replace(vehicle, power_model=dataclasses.replace(model, altitude_m=altitude))


def power_floor_w(vehicle: Vehicle, airspeed_mps: float) -> float:
    """The least electrical power (W) at ``airspeed_mps``: the avionics, at least
    :data:`MIN_POWER_FRACTION` of level-flight power."""
    level = float(vehicle.power_w(airspeed_mps))
    avionics = 0.0 if vehicle.power_model is None else float(vehicle.power_model.avionics_power_w)
    return max(avionics, MIN_POWER_FRACTION * level)


def _weight_per_eta(vehicle: Vehicle) -> float:
    """m·g / η, watts per (m/s) of climb (0 without a mass)."""
    mass = vehicle.flying_mass_kg
    return 0.0 if mass is None else mass * STANDARD_GRAVITY_MPS2 / vehicle.efficiency


def vertical_costs(
    vehicles: list[Vehicle], altitudes_m: np.ndarray, vertical_mps: np.ndarray, objective: str
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(up_cost, down_cost, up_time_s, down_time_s), each (L, R, C), of the module docstring's
    level changes; the cost in seconds (time) or Wh (energy); inf where not possible."""
    L = len(altitudes_m)
    shape = vertical_mps.shape
    up_t = np.full(shape, np.inf)
    down_t = np.full(shape, np.inf)
    up_c = np.full(shape, np.inf)
    down_c = np.full(shape, np.inf)
    base = vehicles[0]
    climb, sink = base.climb_rate_mps, base.sink_rate_mps
    for lev in range(L - 1):
        dh = float(altitudes_m[lev + 1] - altitudes_m[lev])
        w = 0.5 * (vertical_mps[lev] + vertical_mps[lev + 1])
        with np.errstate(divide="ignore", invalid="ignore"):
            if climb is not None:
                rate = climb + w
                up_t[lev] = np.where(rate > 0, dh / rate, np.inf)
            if sink is not None:
                rate = sink - w
                down_t[lev + 1] = np.where(rate > 0, dh / rate, np.inf)
        if objective == "time":
            up_c[lev], down_c[lev + 1] = up_t[lev], down_t[lev + 1]
            continue
        for target, times, vehicle, rate in ((up_c, up_t, vehicles[lev], climb), (down_c, down_t, vehicles[lev + 1], sink)):
            index = lev if target is up_c else lev + 1
            if rate is None:
                continue
            speed = vehicle.airspeed_mps
            level_power = float(vehicle.power_w(speed))
            extra = _weight_per_eta(vehicle) * rate
            power = level_power + extra if target is up_c else max(level_power - extra, power_floor_w(vehicle, speed))
            target[index] = power * times[index] / 3600.0
    return up_c, down_c, up_t, down_t


def _check_levels(winds, altitudes_m, vertical_mps):
    if len(winds) < 1:
        raise InvalidParameterError("a plan over levels needs at least one level")
    altitudes = np.asarray(altitudes_m, dtype=np.float64).reshape(-1)
    if altitudes.size != len(winds) or not np.all(np.isfinite(altitudes)) or np.any(np.diff(altitudes) <= 0):
        raise InvalidParameterError("give one finite altitude per level, strictly increasing")
    first = winds[0]
    for wind in winds[1:]:
        if (wind.shape != first.shape or wind.cell_size_m != first.cell_size_m
                or (wind.origin_x_m, wind.origin_y_m) != (first.origin_x_m, first.origin_y_m)):
            raise InvalidParameterError("every level's wind must lie on the same grid")
    shape = (len(winds), *first.shape)
    w = np.zeros(shape) if vertical_mps is None else np.asarray(vertical_mps, dtype=np.float64)
    if w.shape != shape or not np.all(np.isfinite(w)):
        raise InvalidParameterError(f"vertical_mps must be finite with shape {shape}")
    return altitudes, w


def build_level_mdp(
    winds: list[WindField],
    altitudes_m,
    vehicle: Vehicle,
    goal,
    objective: TimeObjective | EnergyObjective = TimeObjective(),
    blocked: np.ndarray | None = None,
    vertical_mps: np.ndarray | None = None,
) -> LevelMDP:
    """The MDP over (level, row, col) of ``objective`` (module docstring).

    Args:
        winds: one WindField per level, all on the same grid, lowest level first.
        altitudes_m: (L,) altitude of each level, increasing, metres.
        vehicle: the vehicle (its climb and sink rates allow level changes; without them none).
        goal: (row, col), reached at any level.
        objective: time or energy settings (the heading-in-state and paper objectives are
            two-dimensional).
        blocked: (L, R, C) or (R, C) obstacle cells.
        vertical_mps: (L, R, C) vertical air speed w, m/s up, or None (still).
    """
    if not isinstance(objective, (TimeObjective, EnergyObjective)):
        raise InvalidParameterError(
            f"planning over levels takes the time or energy objective, not {getattr(objective, 'name', objective)!r}"
        )
    altitudes, w = _check_levels(winds, altitudes_m, vertical_mps)
    L = len(winds)
    rows, cols = winds[0].shape
    if blocked is None:
        blocked3 = np.zeros((L, rows, cols), bool)
    else:
        blocked3 = np.broadcast_to(np.asarray(blocked, bool), (L, rows, cols))
    goal = (int(goal[0]), int(goal[1]))
    if not (0 <= goal[0] < rows and 0 <= goal[1] < cols):
        raise InvalidParameterError(f"goal [row, col] = {list(goal)} is outside the {rows} x {cols} grid")
    free = np.flatnonzero(~blocked3[:, goal[0], goal[1]])
    if free.size == 0:
        raise InvalidParameterError(f"the goal {list(goal)} lies in an obstacle cell at every level")
    goal_level = int(free[0])
    vehicles = [level_vehicle(vehicle, a) for a in altitudes]
    name = objective.name
    if name == "time":
        speeds = check_airspeeds(objective.airspeeds_mps, vehicle)
    else:
        speeds = energy_airspeeds_mps(vehicle, objective)
    mg_eta = _weight_per_eta(vehicle)
    initial_levels = []

    def one_level(lev: int) -> GridMDP:
        level_vehicle_ = vehicles[lev]

        def leg_cost(speed: float, leg_times_s: np.ndarray) -> np.ndarray:
            if name == "time":
                return leg_times_s
            return float(level_vehicle_.power_w(speed)) * leg_times_s / 3600.0

        level_blocked = blocked3[lev].copy()
        level_blocked[goal] = False  # the goal cell of a level is never an obstacle: it arrives
        mdp = build_cost_mdp(
            winds[lev], level_vehicle_, goal,
            airspeeds_mps=speeds, action_model=objective.action_model, sigma_source=objective.sigma_source,
            sigma_omega_deg=objective.sigma_omega_deg, leg_cost=leg_cost,
            fail_cost=getattr(objective, "fail_cost_s" if name == "time" else "fail_cost_wh"),
            discount=1.0, blocked=level_blocked, objective=name, mask_unreachable=False,
        )
        if name == "energy" and np.any(w[lev] != 0) and mg_eta > 0:
            # power in the cell a leg leaves: P(V) − m g w / η, floored (module docstring)
            for i, speed in enumerate(speeds):
                level_power = float(level_vehicle_.power_w(speed))
                power = np.maximum(level_power - mg_eta * w[lev], power_floor_w(level_vehicle_, speed))
                for a in range(i * 8, (i + 1) * 8):
                    mdp.rewards[:, a, :] *= power / level_power
        initial_levels.append(shortest_path_values(mdp))
        return mdp

    if objective.discount != 1.0:
        raise InvalidParameterError("planning over levels takes an undiscounted cost (discount = 1)")
    transitions, rewards, stacked_blocked, fails = stack_levels((one_level(lev) for lev in range(L)), L, goal, goal_level)
    # the fail cost of a level, times the levels: more than any route that visits every state once
    fail_value = float(min(fails)) * L
    for lev in range(L):
        if blocked3[lev][goal]:
            stacked_blocked[lev * (rows + 1) + goal[0], goal[1]] = True
    initial = np.full(stacked_blocked.shape, fail_value)
    for lev, values in enumerate(initial_levels):
        r0 = lev * (rows + 1)
        initial[r0:r0 + rows] = np.where(values <= fails[lev], fail_value, values)
    up_c, down_c, up_t, down_t = vertical_costs(vehicles, altitudes, w, name)
    mdp = GridMDP(
        transitions=transitions,
        rewards=rewards,
        discount=1.0,
        goal=(goal_level * (rows + 1) + goal[0], goal[1]),
        goal_value=0.0,
        fail_value=fail_value,
        blocked=stacked_blocked,
        objective=name,
        action_speeds_mps=np.append(np.repeat(np.asarray(speeds, float), 8), np.nan),
        value_floor=fail_value,
    )
    return LevelMDP(
        mdp=mdp, n_levels=L, level_shape=(rows, cols), altitudes_m=altitudes,
        up_cost=up_c, down_cost=down_c, up_time_s=up_t, down_time_s=down_t, goal_cell=goal, initial=initial,
        goal_level=goal_level,
    )
