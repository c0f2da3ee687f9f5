import numpy as np
import pytest
from scipy.integrate import solve_ivp

from windpath.evaluation.timing import (
    efficiency_pct,
    straight_line,
    time_along_cells,
    time_along_polyline,
)
from windpath.vehicle.model import Vehicle
from windpath.wind.field import WindField
from windpath.wind.triangle import heading_for_track, track_ground_speed


def test_still_air_time_is_distance_over_airspeed():
    wind = WindField.uniform((10, 10), 0.0, 0.0)
    t = straight_line(wind, Vehicle(airspeed_mps=20.0), (1, 1), (8, 5))
    assert t.time_s == pytest.approx(np.hypot(7000, 4000) / 20.0)


@pytest.mark.parametrize(
    "wind_dir, expected_speed",
    [(90.0, 30.0), (270.0, 10.0), (0.0, np.sqrt(20**2 - 10**2)), (180.0, np.sqrt(20**2 - 10**2))],
)
def test_wind_triangle_for_tail_head_and_crosswinds(wind_dir, expected_speed):
    wind = WindField.uniform((4, 12), 10.0, wind_dir)
    t = straight_line(wind, Vehicle(airspeed_mps=20.0), (1, 1), (1, 10))  # due east
    assert t.time_s == pytest.approx(9000.0 / expected_speed)


def test_heading_for_track_cancels_the_crosswind():
    u, v, V, track = 6.0, -3.0, 20.0, np.radians(30.0)
    psi = heading_for_track(u, v, track, V)
    ground = np.array([V * np.sin(psi) + u, V * np.cos(psi) + v])
    assert np.arctan2(ground[0], ground[1]) == pytest.approx(track)
    assert np.hypot(*ground) == pytest.approx(track_ground_speed(u, v, track, V))


def test_a_wind_stronger_than_the_aircraft_makes_the_leg_infeasible():
    wind = WindField.uniform((4, 8), 25.0, 270.0)
    t = straight_line(wind, Vehicle(airspeed_mps=20.0), (1, 1), (1, 6))
    assert not t.feasible and t.time_s == np.inf


def test_time_along_a_leg_matches_numerical_integration_through_varying_wind():
    rng = np.random.default_rng(11)
    wind = WindField.from_speed_direction(rng.uniform(5, 15, (8, 8)), rng.uniform(0, 360, (8, 8)))
    vehicle = Vehicle(airspeed_mps=20.0)
    a, b = np.array([400.0, 700.0]), np.array([6300.0, 5200.0])
    timing = time_along_polyline(wind, vehicle, [a, b])
    track = np.arctan2(*(b - a))
    length = np.hypot(*(b - a))

    def ds_dt(_, s):  # distance along the leg grows at the ground speed of the cell below
        x, y = a + (b - a) * min(s[0] / length, 1.0)
        r, c = wind.cell_of(x, y)
        return [track_ground_speed(wind.u_mps[r, c], wind.v_mps[r, c], track, 20.0)]

    def arrive(_, s):
        return s[0] - length

    arrive.terminal = True
    sol = solve_ivp(ds_dt, (0, 5000), [0.0], events=arrive, max_step=0.5, rtol=1e-9, atol=1e-9)
    assert timing.time_s == pytest.approx(sol.t_events[0][0], rel=1e-3)


def test_grid_path_time_adds_half_legs_cell_by_cell():
    wind = WindField.from_speed_direction(np.array([[5.0, 10.0], [15.0, 7.0]]), np.array([[0.0, 90.0], [45.0, 200.0]]))
    t = time_along_cells(wind, Vehicle(), [(0, 0), (0, 1)])
    g0 = track_ground_speed(wind.u_mps[0, 0], wind.v_mps[0, 0], np.pi / 2, 20.0)
    g1 = track_ground_speed(wind.u_mps[0, 1], wind.v_mps[0, 1], np.pi / 2, 20.0)
    assert t.time_s == pytest.approx(500.0 / g0 + 500.0 / g1)


def test_efficiency_is_eq_17():
    assert efficiency_pct(592.75, 418.18) == pytest.approx(29.45, abs=0.01)
    assert efficiency_pct(100.0, 120.0) == pytest.approx(-20.0)


def test_energy_at_constant_throttle_is_power_times_time():
    wind = WindField.uniform((4, 4), 0.0, 0.0)
    t = straight_line(wind, Vehicle(airspeed_mps=20.0, cruise_power_w=180.0), (0, 0), (0, 3))
    assert t.energy_wh == pytest.approx(180.0 * 150.0 / 3600.0)
