"""The energy objective: speed to fly, still-air best range, and errors for batteries too small."""

import numpy as np
import pytest

from windpath.errors import InvalidParameterError, UnreachableGoalError
from windpath.objectives import (
    EnergyObjective,
    TimeObjective,
    build_energy_mdp,
    build_time_mdp,
    require_battery,
)
from windpath.solvers import value_iteration
from windpath.vehicle.model import Vehicle
from windpath.vehicle.presets import get_preset
from windpath.wind.field import WindField

X8 = get_preset("skywalker-x8")
START, GOAL = (1, 2), (8, 2)


def _chosen_speed(wind, vehicle, objective):
    mdp = build_energy_mdp(wind, vehicle, GOAL, objective)
    sol = value_iteration(mdp, tolerance=1e-10)
    action = sol.policy[START]
    return mdp, sol, float(mdp.action_speeds_mps[action]), int(action % 8)


def test_headwind_makes_the_planner_fly_faster_than_a_tailwind():
    objective = EnergyObjective(n_airspeeds=16, sigma_source="fixed", sigma_omega_deg=2.0)
    _, _, tail, tail_dir = _chosen_speed(WindField.uniform((10, 5), 6.0, 0.0), X8, objective)
    _, _, head, head_dir = _chosen_speed(WindField.uniform((10, 5), 6.0, 180.0), X8, objective)
    assert tail_dir == head_dir == 0  # straight north
    assert head > tail


@pytest.mark.parametrize("wind_toward_deg, along_mps", [(0.0, 6.0), (180.0, -6.0)])
def test_chosen_airspeed_minimises_energy_per_metre_of_ground(wind_toward_deg, along_mps):
    """With no spread, the straight track's speed is argmin P(V) / (V + w_along) over the offered set."""
    speeds = X8.airspeed_choices_mps(16)
    wind = WindField.uniform((10, 5), 6.0, wind_toward_deg)
    _, _, chosen, _ = _chosen_speed(wind, X8, EnergyObjective(n_airspeeds=16))
    expected = speeds[np.argmin(X8.power_w(speeds) / (speeds + along_mps))]
    assert chosen == pytest.approx(expected)


def test_still_air_choice_is_the_offered_speed_nearest_best_range():
    speeds = tuple(np.arange(9.0, 20.0, 0.25))
    vehicle = Vehicle(airspeed_mps=12.0, power_model=X8.power_model)
    _, _, chosen, _ = _chosen_speed(
        WindField.uniform((10, 5), 0.0, 0.0), vehicle, EnergyObjective(airspeeds_mps=speeds)
    )
    v_md = X8.power_model.min_drag_airspeed_mps
    assert abs(chosen - v_md) <= 0.125 + 1e-9


def test_constant_throttle_energy_is_time_times_power():
    wind = WindField.uniform((8, 6), 7.0, 30.0, 1.0, 10.0)
    paper = Vehicle()
    energy_mdp = build_energy_mdp(wind, paper, (6, 4))
    energy = value_iteration(energy_mdp, tolerance=1e-10).values
    time = value_iteration(build_time_mdp(wind, paper, (6, 4), TimeObjective()), tolerance=1e-10).values
    # the fail cost scales the same way, so every cell agrees
    assert energy_mdp.fail_value == pytest.approx(build_time_mdp(wind, paper, (6, 4)).fail_value * 200.0 / 3600.0)
    # each MDP stores its expected leg costs in float32: they agree to its rounding
    np.testing.assert_allclose(energy, time * paper.cruise_power_w / 3600.0, rtol=2.5e-7)


def test_action_speeds_list_eight_directions_per_airspeed():
    mdp = build_energy_mdp(WindField.uniform((5, 5), 3.0, 0.0), X8, (3, 3), EnergyObjective(n_airspeeds=3))
    assert mdp.n_actions == 24
    np.testing.assert_allclose(mdp.action_speeds_mps, np.repeat([13.0, 20.5, 28.0], 8))
    np.testing.assert_allclose(mdp.transitions.sum(axis=2), 1.0, atol=1e-6)


def test_battery_too_small_for_any_route_is_a_clear_error():
    wind = WindField.uniform((10, 5), 6.0, 180.0)
    small = Vehicle(
        airspeed_mps=X8.airspeed_mps,
        power_model=X8.power_model,
        battery_wh=1.0,
        min_airspeed_mps=X8.min_airspeed_mps,
        max_airspeed_mps=X8.max_airspeed_mps,
    )
    mdp, sol, _, _ = _chosen_speed(wind, small, EnergyObjective(n_airspeeds=4))
    with pytest.raises(UnreachableGoalError, match=r"battery of 1 Wh is too small.*least expected energy"):
        require_battery(mdp, sol, START, small)
    assert require_battery(mdp, sol, START, X8) == pytest.approx(-sol.values[START])


def test_bad_energy_settings_name_the_parameter():
    with pytest.raises(InvalidParameterError, match="n_airspeeds"):
        EnergyObjective(n_airspeeds=0)
    with pytest.raises(InvalidParameterError, match="fail_cost_wh"):
        EnergyObjective(fail_cost_wh=0.0)
