"""Closed-loop flights: kinematics against closed forms, outcomes, reproducibility."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from windpath.errors import InvalidParameterError
from windpath.evaluation.simulation import (
    ENGINES,
    OUTCOMES,
    PathPilot,
    PolicyPilot,
    SimulationSettings,
    constant_turn_closed_form,
    crab_heading,
    simulate_flights,
    step_kinematics,
)
from windpath.evaluation.simulation.gusts import CellGusts
from windpath.evaluation.timing import time_along_polyline
from windpath.mdp.grid import GridMDP
from windpath.objectives.paper import build_paper_mdp
from windpath.paths.baselines import shortest_path
from windpath.paths.smoothing import smooth_path
from windpath.solvers import value_iteration
from windpath.vehicle.model import Vehicle
from windpath.wind.field import WindField
from windpath.wind.scenarios import get_scenario


def _eq1_3(U, V, R, wx, wy):
    return lambda t, s: [V * math.sin(s[2]) + wx, V * math.cos(s[2]) + wy, V / R * U]


def test_closed_form_eq7_8_matches_numerical_integration_of_eq1_3():
    V, R, U, wx, wy, psi0 = 20.0, 70.0, -0.6, 3.0, -4.0, 1.1
    t = np.linspace(0, 60, 13)
    ref = solve_ivp(_eq1_3(U, V, R, wx, wy), (0, 60), [10.0, -5.0, psi0], t_eval=t, rtol=1e-11, atol=1e-9).y
    x, y, psi = constant_turn_closed_form(10.0, -5.0, psi0, U, V, R, wx, wy, t)
    np.testing.assert_allclose(x, ref[0], atol=1e-6)
    np.testing.assert_allclose(y, ref[1], atol=1e-6)
    np.testing.assert_allclose(psi, ref[2], atol=1e-9)


@pytest.mark.parametrize("U", [1.0, 0.3, 1e-3, 0.0])
def test_fixed_steps_of_a_constant_turn_land_on_the_closed_form(U):
    V, R, wx, wy, psi0, dt = 20.0, 70.0, 5.0, 2.0, 0.4, 0.5
    x, y, psi = 0.0, 0.0, psi0
    for _ in range(240):
        x, y, psi = step_kinematics(x, y, psi, V, U, wx, wy, dt, R)
    if U == 0.0:  # straight flight: the limit of Eq. 7-8
        cx, cy = V * 120 * math.sin(psi0) + wx * 120, V * 120 * math.cos(psi0) + wy * 120
    else:
        cx, cy, _ = constant_turn_closed_form(0.0, 0.0, psi0, U, V, R, wx, wy, 120.0)
    assert x == pytest.approx(cx, abs=1e-6) and y == pytest.approx(cy, abs=1e-6)


def test_full_turn_in_still_air_closes_a_circle_of_the_minimum_radius():
    V, R = 20.0, 70.0
    period = 2 * math.pi * R / V
    n = 400
    x, y, psi, pts = 0.0, 0.0, 0.0, []
    for _ in range(n):
        x, y, psi = step_kinematics(x, y, psi, V, 1.0, 0.0, 0.0, period / n, R)
        pts.append((x, y))
    pts = np.array(pts)
    assert np.hypot(x, y) < 1e-6  # back at the start
    np.testing.assert_allclose(np.hypot(pts[:, 0] - R, pts[:, 1]), R, atol=1e-6)  # right turn: centre east


def test_crab_heading_makes_the_ground_velocity_lie_on_the_track():
    rng = np.random.default_rng(1)
    u, v, track = rng.uniform(-10, 10, 50), rng.uniform(-10, 10, 50), rng.uniform(0, 2 * np.pi, 50)
    psi = crab_heading(u, v, track, 20.0)
    gx, gy = 20 * np.sin(psi) + u, 20 * np.cos(psi) + v
    cross = gx * np.cos(track) - gy * np.sin(track)
    np.testing.assert_allclose(cross, 0.0, atol=1e-9)
    # a wind blowing east needs a heading west of north to hold a northward track
    assert math.degrees(crab_heading(5.0, 0.0, 0.0, 20.0)) == pytest.approx(-math.degrees(math.asin(0.25)))


def _still(shape=(6, 8)):
    return WindField.uniform(shape, 0.0, 0.0)


@pytest.mark.parametrize("engine", ENGINES)
def test_straight_path_in_still_air_takes_distance_over_airspeed(engine):
    wind, vehicle = _still(), Vehicle(airspeed_mps=20.0)
    points = wind.cell_centre_m(np.array([(0, 0), (4, 7)]))
    result = simulate_flights(
        wind, vehicle, PathPilot(points), (0, 0), (4, 7), n_flights=3, rng=np.random.default_rng(0), engine=engine
    )
    assert result.counts["arrived"] == 3
    distance = math.hypot(7000.0, 4000.0)
    np.testing.assert_allclose(result.time_s, distance / 20.0, atol=1e-6)
    np.testing.assert_allclose(result.energy_wh, vehicle.energy_wh(distance / 20.0), rtol=1e-9)
    traj = result.trajectories[0]
    np.testing.assert_allclose(traj[-1, 1:], points[-1], atol=1e-6)


@pytest.mark.parametrize("model", ["heading", "track"])
def test_policy_flight_in_still_air_flies_the_grid_path(model):
    wind, vehicle = _still(), Vehicle()
    mdp = build_paper_mdp(wind, vehicle, (4, 4))  # no reward in still air: fewest steps, the diagonal
    solution = value_iteration(mdp)
    result = simulate_flights(
        wind, vehicle, PolicyPilot(mdp, solution, model), (0, 0), n_flights=2, rng=np.random.default_rng(0)
    )
    assert result.counts["arrived"] == 2
    np.testing.assert_allclose(result.time_s, 4000.0 * math.sqrt(2) / vehicle.airspeed_mps, atol=1e-6)


def test_same_seed_same_flights_other_seed_other_flights():
    scenario = get_scenario("paper-case2")
    vehicle = Vehicle()
    pilot = PathPilot(
        smooth_path(scenario.wind, vehicle, shortest_path(scenario.wind, vehicle, scenario.start, scenario.goal).cells)
    )
    run = lambda seed: simulate_flights(  # noqa: E731
        scenario.wind, vehicle, pilot, scenario.start, scenario.goal, n_flights=20, rng=np.random.default_rng(seed)
    )
    a, b, c = run(5), run(5), run(6)
    np.testing.assert_array_equal(a.time_s, b.time_s)
    np.testing.assert_array_equal(a.trajectories[0], b.trajectories[0])
    assert not np.array_equal(a.time_s, c.time_s)


def test_halving_the_step_changes_the_flight_time_by_little():
    scenario = get_scenario("paper-case2")
    wind = scenario.wind.with_sigma(0.0, 0.0)  # no gusts: only the step differs
    vehicle = Vehicle()
    points = smooth_path(wind, vehicle, shortest_path(wind, vehicle, scenario.start, scenario.goal).cells)
    times = [
        simulate_flights(
            wind,
            vehicle,
            PathPilot(points),
            scenario.start,
            scenario.goal,
            n_flights=1,
            rng=np.random.default_rng(0),
            settings=SimulationSettings(dt_s=dt),
        ).time_s[0]
        for dt in (1.0, 0.5, 0.125)
    ]
    assert abs(times[1] - times[2]) < 0.5  # s, of ~750 s
    assert abs(times[1] - times[2]) <= abs(times[0] - times[2]) + 1e-9
    # the closed loop flies close to the planned time: corners and gusts-free cell changes only
    planned = time_along_polyline(wind, vehicle, points).time_s
    assert times[2] == pytest.approx(planned, rel=0.01)


@pytest.mark.parametrize("engine", ENGINES)
def test_flight_blown_off_the_grid_is_out_of_domain(engine):
    wind = WindField.uniform((5, 5), 30.0, 90.0)  # east at 30 m/s, faster than the aircraft flies
    points = wind.cell_centre_m(np.array([(0, 2), (4, 2)]))
    result = simulate_flights(
        wind, Vehicle(), PathPilot(points), (0, 2), (4, 2), n_flights=4, rng=np.random.default_rng(0), engine=engine
    )
    assert result.counts["out_of_domain"] == 4 and result.arrival_probability == 0.0
    assert math.isnan(result.mean_time_s)


@pytest.mark.parametrize("engine", ENGINES)
def test_too_small_battery_runs_out_at_the_right_time(engine):
    wind = _still()
    vehicle = Vehicle(airspeed_mps=20.0, cruise_power_w=200.0, battery_wh=5.0)  # 90 s of flight
    points = wind.cell_centre_m(np.array([(0, 0), (0, 7)]))  # 350 s
    result = simulate_flights(
        wind, vehicle, PathPilot(points), (0, 0), (0, 7), n_flights=2, rng=np.random.default_rng(0), engine=engine
    )
    assert result.counts["out_of_battery"] == 2
    np.testing.assert_allclose(result.time_s, 90.0, atol=1e-9)
    np.testing.assert_allclose(result.energy_wh, 5.0)
    np.testing.assert_allclose(result.trajectories[0][-1], [90.0, 1800.0, 0.0], atol=1e-6)  # where it ran out


@pytest.mark.parametrize("engine", ENGINES)
def test_obstacle_on_the_path_and_time_limit_are_counted_separately(engine):
    wind = _still()
    blocked = np.zeros(wind.shape, bool)
    blocked[0, 4] = True
    points = wind.cell_centre_m(np.array([(0, 0), (0, 7)]))
    hit = simulate_flights(
        wind, Vehicle(), PathPilot(points), (0, 0), (0, 7), n_flights=2, rng=np.random.default_rng(0), engine=engine,
        blocked=blocked,
    )
    assert hit.counts["hit_obstacle"] == 2
    slow = simulate_flights(
        wind,
        Vehicle(),
        PathPilot(points),
        (0, 0),
        (0, 7),
        n_flights=2,
        rng=np.random.default_rng(0), engine=engine,
        settings=SimulationSettings(max_time_s=100.0),
    )
    assert slow.counts["timeout"] == 2
    assert sum(slow.counts.values()) == 2 and set(slow.counts) == set(OUTCOMES)


def test_tailwind_flight_is_faster_than_headwind_flight():
    vehicle = Vehicle()
    points = np.array([[0.0, 0.0], [7000.0, 0.0]])
    times = {}
    for name, direction in (("tail", 90.0), ("head", 270.0)):
        wind = WindField.uniform((3, 8), 8.0, direction, sigma_speed_mps=1.0, sigma_direction_deg=5.0)
        r = simulate_flights(
            wind, vehicle, PathPilot(points), (0, 0), (0, 7), n_flights=50, rng=np.random.default_rng(2)
        )
        times[name] = r.mean_time_s
    assert times["tail"] < 7000.0 / 20.0 < times["head"]
    assert times["tail"] == pytest.approx(7000.0 / 28.0, rel=0.02)
    assert times["head"] == pytest.approx(7000.0 / 12.0, rel=0.03)


def test_gusts_have_the_cells_sigma_and_the_stated_correlation():
    wind = WindField.uniform((2, 2), 10.0, 0.0, sigma_speed_mps=2.0, sigma_direction_deg=1e-9)
    n, tau = 20000, 100.0
    gusts = CellGusts(wind, n, tau, np.random.default_rng(4))
    flights, cell = np.arange(n), np.zeros(n, np.int64)
    _, v0 = gusts.sample(flights, cell, np.zeros(n))
    _, v1 = gusts.sample(flights, cell, np.full(n, tau))
    assert v0.mean() == pytest.approx(10.0, abs=0.05) and v0.std() == pytest.approx(2.0, rel=0.03)
    assert np.corrcoef(v0, v1)[0, 1] == pytest.approx(math.exp(-1.0), abs=0.02)
    frozen = CellGusts(wind, 100, math.inf, np.random.default_rng(4))
    a = frozen.sample(np.arange(100), np.zeros(100, np.int64), np.zeros(100))
    b = frozen.sample(np.arange(100), np.zeros(100, np.int64), np.full(100, 1e6))
    np.testing.assert_allclose(a, b)


def test_bad_inputs_raise_our_errors():
    wind = _still()
    pilot = PathPilot(np.array([[0.0, 0.0], [1000.0, 0.0]]))
    with pytest.raises(InvalidParameterError, match="rng"):
        simulate_flights(wind, Vehicle(), pilot, (0, 0), (0, 1), n_flights=2, rng=0)
    with pytest.raises(InvalidParameterError, match="goal"):
        simulate_flights(wind, Vehicle(), pilot, (0, 0), n_flights=2, rng=np.random.default_rng(0))
    with pytest.raises(InvalidParameterError, match="dt_s"):
        SimulationSettings(dt_s=0.0)
    with pytest.raises(InvalidParameterError, match="action_model"):
        mdp = build_paper_mdp(wind, Vehicle(), (0, 1))
        PolicyPilot(mdp, value_iteration(mdp), "crab")
    assert isinstance(build_paper_mdp(wind, Vehicle(), (0, 1)), GridMDP)


def test_flights_split_into_batches_keep_every_flight_and_trajectory():
    wind = WindField.uniform((4, 6), 4.0, 30.0, sigma_speed_mps=1.0, sigma_direction_deg=10.0)
    points = wind.cell_centre_m(np.array([(0, 0), (3, 5)]))
    # 24 cells x 24 bytes: 0.002 MB holds three flights per batch
    settings = SimulationSettings(max_state_mb=0.002, keep_trajectories=5)
    result = simulate_flights(
        wind, Vehicle(), PathPilot(points), (0, 0), (3, 5), n_flights=7, rng=np.random.default_rng(0), settings=settings
    )
    assert result.n_flights == 7 and result.counts["arrived"] == 7
    assert len(result.trajectories) == 5
    for traj, t_end in zip(result.trajectories, result.time_s):
        assert traj[0, 0] == 0.0 and traj[-1, 0] == pytest.approx(t_end)
        assert np.all(np.diff(traj[:, 0]) > 0)


@pytest.mark.parametrize("engine", ENGINES)
def test_energy_integrates_the_power_of_each_legs_airspeed(engine):
    class SpeedPower(Vehicle):
        def power_w(self, airspeed_mps=None):
            v = self.airspeed_mps if airspeed_mps is None else airspeed_mps
            return 40.0 + 0.03 * v**3

    wind, vehicle = _still(), SpeedPower(airspeed_mps=20.0)
    points = wind.cell_centre_m(np.array([(0, 0), (0, 3), (0, 7)]))  # collinear: no turn at the waypoint
    pilot = PathPilot(points, airspeeds_mps=[12.0, 25.0])
    result = simulate_flights(
        wind, vehicle, pilot, (0, 0), (0, 7), n_flights=1, rng=np.random.default_rng(0), engine=engine
    )
    t1, t2 = 3000.0 / 12.0, 4000.0 / 25.0
    energy = (vehicle.power_w(12.0) * t1 + vehicle.power_w(25.0) * t2) / 3600.0
    # the speed changes on the first step after the waypoint is passed: at most one step off
    assert result.time_s[0] == pytest.approx(t1 + t2, abs=0.5)
    assert result.energy_wh[0] == pytest.approx(energy, rel=2e-3)


@pytest.mark.parametrize("engine", ENGINES)
def test_heading_model_drifts_with_the_crosswind_and_track_model_holds_the_track(engine):
    rows, cols = 6, 4
    wind = WindField.uniform((rows, cols), 5.0, 90.0)  # 5 m/s toward the east
    transitions = np.zeros((rows, 8, 8, cols), np.float32)
    transitions[:, np.arange(8), np.arange(8), :] = 1.0
    rewards = np.full((rows, 8, cols), -np.inf)
    rewards[:, 0, :] = -1.0  # only "north" is available: the policy is north everywhere
    mdp = GridMDP(transitions, rewards, 1.0, (4, 1), 0.0, -100.0, None, "time", np.full(8, 20.0))
    solution = value_iteration(mdp)
    fly = lambda model: simulate_flights(  # noqa: E731
        wind, Vehicle(), PolicyPilot(mdp, solution, model), (0, 1), n_flights=1,
        rng=np.random.default_rng(0), engine=engine,
    )
    track = fly("track")
    assert track.counts["arrived"] == 1
    assert track.time_s[0] == pytest.approx(4000.0 / math.sqrt(20.0**2 - 5.0**2), abs=1e-6)
    heading = fly("heading")  # heading north drifts 1 km east per 4 km north: it misses the goal column
    assert heading.counts["out_of_domain"] == 1
    traj = heading.trajectories[0]
    slope = np.polyfit(traj[:, 2], traj[:, 1], 1)[0]
    assert slope == pytest.approx(5.0 / 20.0, rel=1e-9)
