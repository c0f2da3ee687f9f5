"""Time-expanded planning: known answers in uniform winds that change with time."""

import numpy as np
import pytest

from windpath.errors import InvalidParameterError, UnreachableGoalError
from windpath.mdp.legs import neighbour_leg_times
from windpath.mdp.time_slices import slice_mdp, track_slice
from windpath.solvers import gauss_seidel
from windpath.solvers.time_expanded import (
    WAIT_ACTION,
    min_leg_time_s,
    solve_time_expanded,
)
from windpath.vehicle.model import Vehicle
from windpath.wind.field import WindField
from windpath.wind.forecast import WindForecast
from windpath.workflows.time_varying import plan_time_varying

SHAPE = (3, 10)
START, GOAL = (1, 0), (1, 9)
VEHICLE = Vehicle(airspeed_mps=20.0)
LEG_M = 1000.0


def _head_then_tail(change_s=600.0, ramp_s=60.0):
    """19 m/s headwind for eastward flight (ground speed 1 m/s) turning into a 15 m/s tailwind."""
    head = WindField.uniform(SHAPE, 19.0, 270.0)
    tail = WindField.uniform(SHAPE, 15.0, 90.0)
    return WindForecast((head, head, tail), [0.0, change_s, change_s + ramp_s])


def test_forecast_interpolates_linearly_between_steps_and_holds_outside():
    fc = WindForecast.from_arrays(np.stack([np.zeros((2, 3)), np.full((2, 3), 10.0)]), np.zeros((2, 2, 3)), [0.0, 100.0])
    assert fc.at(25.0).u_mps[0, 0] == pytest.approx(2.5)
    assert fc.at(-50.0).u_mps[0, 0] == 0.0 and fc.at(500.0).u_mps[0, 0] == 10.0


def test_forecast_rejects_times_that_do_not_increase():
    w = WindField.uniform(SHAPE, 5.0, 0.0)
    with pytest.raises(InvalidParameterError, match="strictly increasing"):
        WindForecast((w, w), [10.0, 10.0])
    with pytest.raises(InvalidParameterError, match="one time per field"):
        WindForecast((w, w), [0.0])


def test_steady_forecast_gives_the_steady_mdp_values():
    wind = WindField.uniform((6, 7), 8.0, 45.0)
    fc = WindForecast((wind, wind), [0.0, 3000.0])
    sol = solve_time_expanded(fc, VEHICLE, (4, 5), fail_cost_s=1e5)
    steady = gauss_seidel(slice_mdp(*track_slice(wind, 20.0), (4, 5), fail_value=-1e5), tolerance=1e-9).values
    # the wind never changes, so at every level the time to go equals the steady one
    np.testing.assert_allclose(sol.values[0], steady, atol=1e-6)
    np.testing.assert_allclose(sol.values[len(sol.values) // 2], steady, atol=1e-6)


def test_waiting_for_the_tailwind_arrives_earlier_than_leaving_into_the_headwind():
    fc = _head_then_tail()
    path, _ = plan_time_varying(fc, VEHICLE, START, GOAL)
    assert path.reached
    # leaving at once straight east: the first leg at 1 m/s takes 1000 s, then 8 legs at 35 m/s
    straight_now = LEG_M / 1.0 + 8 * LEG_M / 35.0
    # any eastward leg begun in the headwind ends after 1000 s; so arriving before 1000 s means all
    # nine eastward legs are flown after the change, and the earliest such arrival is 600 + 9 legs at 35 m/s
    assert 600.0 + 9 * LEG_M / 35.0 - 1e-6 <= path.arrival_s < 1000.0 < straight_now
    east = np.flatnonzero(path.actions == 2)
    assert len(east) == 9 and np.all(path.times_s[east] >= 600.0 - 1e-9)
    # the planner's own estimate agrees with the walk to within a time step
    assert path.expected_flight_time_s == pytest.approx(path.flight_time_s, abs=2 * min_leg_time_s(fc, 20.0))


def test_loitering_is_used_when_moving_sideways_is_not_possible():
    # a 1-row-wide strip where north/south legs leave the grid: the only way to wait is to loiter
    fc = _head_then_tail()
    blocked = np.zeros(SHAPE, bool)
    blocked[0, :] = blocked[2, :] = True
    path, _ = plan_time_varying(fc, VEHICLE, START, GOAL, blocked=blocked)
    assert path.reached and np.any(path.actions == WAIT_ACTION) and path.wait_s > 0
    assert path.arrival_s < 1000.0
    no_wait, _ = plan_time_varying(fc, VEHICLE, START, GOAL, blocked=blocked, allow_wait=False)
    assert no_wait.wait_s == 0 and no_wait.arrival_s == pytest.approx(LEG_M / 1.0 + 8 * LEG_M / 35.0, rel=1e-9)
    assert path.arrival_s < no_wait.arrival_s


def test_best_departure_in_a_window_is_after_the_change_and_takes_the_tailwind_time():
    fc = _head_then_tail()
    path, _ = plan_time_varying(fc, VEHICLE, START, GOAL, allow_wait=False, departure_window_s=(0.0, 1200.0))
    assert path.departure_s >= 660.0 - min_leg_time_s(fc, 20.0)
    # nine legs of 1 km at 20 + 15 m/s, each leg's time from the leg-time model
    legs = neighbour_leg_times(WindField.uniform(SHAPE, 15.0, 90.0), 20.0)[1, 2, :9]
    assert path.flight_time_s == pytest.approx(float(legs.sum()), rel=1e-9)
    assert path.flight_time_s == pytest.approx(9 * LEG_M / 35.0, rel=1e-9)


def test_a_time_step_longer_than_the_shortest_leg_is_refused():
    fc = _head_then_tail()
    with pytest.raises(InvalidParameterError, match="dt_s must be positive and at most"):
        solve_time_expanded(fc, VEHICLE, GOAL, dt_s=10 * min_leg_time_s(fc, 20.0))


def test_a_goal_no_wind_lets_anyone_reach_is_reported():
    # 30 m/s blowing west everywhere, always: nothing can fly east at 20 m/s, and a block seals the rest
    wind = WindField.uniform(SHAPE, 30.0, 270.0)
    fc = WindForecast((wind, wind), [0.0, 600.0])
    with pytest.raises(UnreachableGoalError):
        plan_time_varying(fc, VEHICLE, START, GOAL, allow_wait=False)


def test_slice_leg_times_are_the_costs_module_leg_times():
    from windpath.wind.scenarios import paper_case2_wind

    wind = paper_case2_wind((23, 17))
    p, tau = track_slice(wind, 20.0, 0.1)
    ref = neighbour_leg_times(wind, 20.0)
    np.testing.assert_array_equal(np.isinf(tau), np.isinf(ref))
    np.testing.assert_allclose(tau[np.isfinite(ref)], ref[np.isfinite(ref)], rtol=1e-12)
    rewards = slice_mdp(p, tau, (20, 14), -1e5).rewards
    np.testing.assert_allclose(p.sum(axis=2)[np.isfinite(rewards)], 1.0, rtol=1e-6)


def test_every_leg_of_a_timed_path_takes_its_time_in_the_wind_of_its_moment():
    fc = _head_then_tail(change_s=300.0, ramp_s=400.0)  # the wind turns slowly: legs see many winds
    path, sol = plan_time_varying(fc, VEHICLE, START, GOAL)
    from windpath.angles import NEIGHBOUR_OFFSETS

    for i, a in enumerate(path.actions):
        step = path.times_s[i + 1] - path.times_s[i]
        if a == WAIT_ACTION:
            assert step == pytest.approx(sol.dt_s)
            continue
        d = tuple(path.cells[i + 1] - path.cells[i])
        k = [tuple(o) for o in NEIGHBOUR_OFFSETS.tolist()].index(d)
        legs = neighbour_leg_times(fc.at(path.times_s[i]), 20.0)
        assert step == pytest.approx(legs[path.cells[i][0], k, path.cells[i][1]], rel=1e-12)
