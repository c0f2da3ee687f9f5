"""Planning over levels: known answers of the stacked three-dimensional MDP.

Two layers of still air and a tailwind aloft: climbing costs t_c = Δh / c (time) or
P·t_c + m·g·Δh / η (energy) and saves D·(1/V − 1/(V + U)) of time (× P for energy) over the
remaining distance D, so the planner climbs exactly when D exceeds the break-even distance
D* = cost / saving per metre, computed here by hand.
"""

import math

import numpy as np
import pytest

from windpath.errors import InvalidParameterError
from windpath.evaluation.levels import simulate_level_policy
from windpath.inputs.levels import LevelWinds
from windpath.mdp.levels import CLIMB
from windpath.objectives import EnergyObjective, TimeObjective, build_time_mdp
from windpath.objectives.levels import build_level_mdp, vertical_costs
from windpath.paths.levels import most_likely_level_path
from windpath.solvers import solve
from windpath.solvers.levels import solve_levels
from windpath.vehicle.model import Vehicle
from windpath.vehicle.power import STANDARD_GRAVITY_MPS2
from windpath.wind.field import WindField
from windpath.workflows.levels import LevelProblem, plan_levels
from windpath.workflows.plan import PlanSettings

CELL_M = 100.0
ROWS, COLS = 3, 50
AIRSPEED, TAILWIND = 10.0, 5.0
CLIMB_MPS, DH_M = 2.0, 200.0
POWER_W, MASS_KG, ETA = 200.0, 2.0, 0.5
#: almost no spread: the most-likely path is the path flown
SHARP = dict(sigma_source="fixed", sigma_omega_deg=1e-3)


def _wind(u, v=0.0, rows=ROWS, cols=COLS):
    return WindField(np.full((rows, cols), float(u)), np.full((rows, cols), float(v)), cell_size_m=CELL_M)


def _vehicle(**kw):
    return Vehicle(airspeed_mps=AIRSPEED, cruise_power_w=POWER_W, mass_kg=MASS_KG, propulsive_efficiency=ETA,
                   climb_rate_mps=CLIMB_MPS, sink_rate_mps=CLIMB_MPS, **kw)


def _solve(winds, objective, altitudes=(100.0, 100.0 + DH_M), vehicle=None, vertical=None):
    lm = build_level_mdp(winds, altitudes, vehicle or _vehicle(), (1, COLS - 1), objective, vertical_mps=vertical)
    return lm, solve_levels(lm)


def _climbs_from(lm, sol, col):
    return most_likely_level_path(lm, sol, 0, (1, col)).level_changes > 0


def test_time_plan_climbs_exactly_beyond_the_hand_computed_break_even_distance():
    climb_s = DH_M / CLIMB_MPS  # 100 s
    break_even_m = climb_s / (1 / AIRSPEED - 1 / (AIRSPEED + TAILWIND))  # 3000 m = 30 cells
    lm, sol = _solve([_wind(0.0), _wind(TAILWIND)], TimeObjective(**SHARP))
    assert sol.converged
    for col in (0, 10, 18, 19, 21, 30, 45):
        distance = (COLS - 1 - col) * CELL_M
        expected = min(distance / AIRSPEED, climb_s + distance / (AIRSPEED + TAILWIND))
        assert -sol.values[0, 1, col] == pytest.approx(expected, rel=1e-6)
        assert _climbs_from(lm, sol, col) == (distance > break_even_m)
    assert _climbs_from(lm, sol, 18) and not _climbs_from(lm, sol, 20)  # 3100 m climbs, 2900 m does not


def test_energy_plan_climbs_beyond_the_break_even_distance_of_power_time_plus_potential_energy():
    climb_s = DH_M / CLIMB_MPS
    climb_wh = (POWER_W * climb_s + MASS_KG * STANDARD_GRAVITY_MPS2 * DH_M / ETA) / 3600.0
    saving_wh_per_m = POWER_W / 3600.0 * (1 / AIRSPEED - 1 / (AIRSPEED + TAILWIND))
    break_even_m = climb_wh / saving_wh_per_m  # 4176.8 m: between 41 and 42 cells
    assert 4100 < break_even_m < 4200
    lm, sol = _solve([_wind(0.0), _wind(TAILWIND)], EnergyObjective(**SHARP))
    for col in (5, 7, 8, 20):
        distance = (COLS - 1 - col) * CELL_M
        assert _climbs_from(lm, sol, col) == (distance > break_even_m)
        level_wh = POWER_W * distance / AIRSPEED / 3600.0
        climbed_wh = climb_wh + POWER_W * distance / (AIRSPEED + TAILWIND) / 3600.0
        assert -sol.values[0, 1, col] == pytest.approx(min(level_wh, climbed_wh), rel=1e-6)
    assert _climbs_from(lm, sol, 7) and not _climbs_from(lm, sol, 8)


def test_same_wind_at_every_level_never_changes_level():
    winds = [_wind(3.0, 1.0)] * 3
    lm, sol = _solve(winds, TimeObjective(**SHARP), altitudes=(100.0, 300.0, 500.0))
    for level in range(3):
        for col in range(0, COLS - 1, 7):
            assert most_likely_level_path(lm, sol, level, (0, col)).level_changes == 0


def test_a_level_whose_wind_outruns_the_airspeed_is_never_flown():
    # a cross wind of 12 m/s > 10 m/s airspeed at the middle level; a 10 m/s tailwind on top
    # (two climbs, 200 s, against 4900 m × (1/10 − 1/20) s/m = 245 s saved)
    winds = [_wind(0.0), _wind(0.0, 12.0), _wind(10.0)]
    lm, sol = _solve(winds, TimeObjective(**SHARP), altitudes=(100.0, 300.0, 500.0))
    path = most_likely_level_path(lm, sol, 0, (1, 0))
    assert path.reached and path.levels.max() == 2  # it climbs through the middle level to the top
    horizontal = np.diff(path.cells, axis=0).any(axis=1)
    assert not np.any(path.levels[:-1][horizontal] == 1)  # no leg flown at the middle level
    # with the middle level as the only one above, the plan stays low
    lm2, sol2 = _solve([_wind(0.0), _wind(0.0, 12.0)], TimeObjective(**SHARP))
    assert not np.any(most_likely_level_path(lm2, sol2, 0, (1, 0)).levels == 1)


def test_descending_saves_no_more_energy_than_the_climb_cost_and_never_below_the_power_floor():
    vehicle = _vehicle()
    w = np.zeros((2, ROWS, COLS))
    up, down, up_t, down_t = vertical_costs([vehicle, vehicle], np.array([0.0, DH_M]), w, "energy")
    level_wh = POWER_W * up_t[0, 0, 0] / 3600.0
    assert up[0, 0, 0] == pytest.approx(level_wh + MASS_KG * STANDARD_GRAVITY_MPS2 * DH_M / ETA / 3600.0)
    # descending at 2 m/s: P − m g s / η = 200 − 78.5 W over 100 s; a climb and a descent together
    # cost no less than flying level as long (the potential energy comes back once, never more)
    assert down[1, 0, 0] == pytest.approx((POWER_W - MASS_KG * STANDARD_GRAVITY_MPS2 * CLIMB_MPS / ETA) * 100.0 / 3600.0)
    assert up[0, 0, 0] + down[1, 0, 0] >= 2 * level_wh * (1 - 1e-12)
    heavy = _vehicle().__class__(**{**_vehicle().__dict__, "mass_kg": 50.0})
    _, down_heavy, _, _ = vertical_costs([heavy, heavy], np.array([0.0, DH_M]), w, "energy")
    assert down_heavy[1, 0, 0] == pytest.approx(0.05 * POWER_W * 100.0 / 3600.0)  # floored, never negative


def test_an_updraught_shortens_the_climb_and_lowers_level_flight_energy():
    w = np.full((2, ROWS, COLS), 1.0)
    _, _, up_t, down_t = vertical_costs([_vehicle()] * 2, np.array([0.0, DH_M]), w, "time")
    assert up_t[0, 0, 0] == pytest.approx(DH_M / (CLIMB_MPS + 1.0))
    assert down_t[1, 0, 0] == pytest.approx(DH_M / (CLIMB_MPS - 1.0))
    still = build_level_mdp([_wind(0.0)] * 2, (0.0, DH_M), _vehicle(), (1, COLS - 1), EnergyObjective(**SHARP))
    lift = build_level_mdp([_wind(0.0)] * 2, (0.0, DH_M), _vehicle(), (1, COLS - 1), EnergyObjective(**SHARP),
                           vertical_mps=w)
    ratio = lift.mdp.rewards[1, 2, 5] / still.mdp.rewards[1, 2, 5]  # level 0, action east
    assert ratio == pytest.approx((POWER_W - MASS_KG * STANDARD_GRAVITY_MPS2 * 1.0 / ETA) / POWER_W)


def test_three_dimensional_policy_is_no_worse_than_the_best_single_level_plan_in_simulated_flights():
    rng = np.random.default_rng(7)
    rows, cols = 6, 12
    yy = np.linspace(0, 1, rows)[:, None] * np.ones((1, cols))
    winds = [
        WindField(np.full((rows, cols), -2.0) + 3 * yy, np.zeros((rows, cols)), 1.0, 20.0, cell_size_m=CELL_M),
        WindField(np.full((rows, cols), 4.0) - 6 * yy, np.ones((rows, cols)), 1.0, 20.0, cell_size_m=CELL_M),
        WindField(np.full((rows, cols), 1.0) * (1 - 2 * yy), np.full((rows, cols), -1.0), 1.0, 20.0, cell_size_m=CELL_M),
    ]
    objective = TimeObjective()
    goal, start = (rows // 2, cols - 1), (rows // 2, 0)
    lm = build_level_mdp(winds, (100.0, 300.0, 500.0), _vehicle(), goal, objective)
    sol = solve_levels(lm)
    best = simulate_level_policy(lm, sol.policy, sol.vertical_choice, 0, start, rng, 3000)
    assert best.mean == pytest.approx(-sol.values[0][start], abs=4 * best.standard_error + 1e-9)
    for level in range(3):
        single = solve(build_time_mdp(winds[level], _vehicle(), goal, objective))
        policy = np.full((3,) + (rows, cols), lm.vertical_action)
        policy[level] = single.policy
        choice = np.full((3, rows, cols), CLIMB, np.int8)  # climb from the start to the plan's level, then fly it
        flights = simulate_level_policy(lm, policy, choice, 0, start, rng, 3000)
        margin = 3 * math.hypot(flights.standard_error, best.standard_error)
        assert best.mean <= flights.mean + margin


def test_levels_need_increasing_altitudes_and_one_grid():
    with pytest.raises(InvalidParameterError, match="increasing"):
        build_level_mdp([_wind(0.0)] * 2, (300.0, 100.0), _vehicle(), (1, 5))
    with pytest.raises(InvalidParameterError, match="same grid"):
        build_level_mdp([_wind(0.0), _wind(0.0, cols=20)], (100.0, 300.0), _vehicle(), (1, 5))


def test_a_goal_blocked_at_the_start_level_is_reached_at_another_level():
    blocked = np.zeros((2, ROWS, COLS), bool)
    blocked[0, 1, COLS - 1] = True  # e.g. the sea floor above the goal at the deepest level
    lm = build_level_mdp([_wind(0.0)] * 2, (100.0, 100.0 + DH_M), _vehicle(), (1, COLS - 1),
                         TimeObjective(**SHARP), blocked=blocked)
    sol = solve_levels(lm)
    path = most_likely_level_path(lm, sol, 0, (1, 10))
    assert path.reached and path.levels[-1] == 1 and path.level_changes == 1
    distance = (COLS - 1 - 10) * CELL_M
    assert -sol.values[0, 1, 10] == pytest.approx(distance / AIRSPEED + DH_M / CLIMB_MPS, rel=1e-6)


def _level_problem(winds, vertical=None, start_col=0):
    L = len(winds)
    levels = LevelWinds(
        winds=tuple(winds), altitudes_m=np.array([100.0, 100.0 + DH_M][:L]), level_values=np.arange(L, dtype=float),
        level_name="height", level_units="m", kind="height", altitude_source="height",
        no_data=np.zeros((L, ROWS, COLS), bool), vertical_mps=vertical,
    )
    start = tuple(winds[0].cell_centre_m((1, start_col)))
    goal = tuple(winds[0].cell_centre_m((1, COLS - 1)))
    return LevelProblem(levels=levels, vehicle=_vehicle(), start_m=start, goal_m=goal)


def test_the_route_over_levels_climbs_once_and_is_timed_leg_by_leg_as_computed_by_hand():
    plan = plan_levels(_level_problem([_wind(0.0), _wind(TAILWIND)]), PlanSettings(objective=TimeObjective(**SHARP)))
    route = plan.route
    distance = (COLS - 1) * CELL_M
    assert route.leg_kinds == ("climb", "level")
    assert route.altitudes_m.tolist() == [100.0, 100.0 + DH_M, 100.0 + DH_M]
    assert route.time_s == pytest.approx(DH_M / CLIMB_MPS + distance / (AIRSPEED + TAILWIND), rel=1e-9)
    assert route.leg_along_track_wind_mps[1] == pytest.approx(TAILWIND)
    # the plan beats holding the lower level, which is its own single-level cost
    assert plan.expected_cost < plan.single_level[0] == pytest.approx(distance / AIRSPEED, rel=1e-6)


def test_an_updraught_lowers_the_route_energy_by_m_g_w_over_eta():
    w = np.full((1, ROWS, COLS), 1.0)
    settings = PlanSettings(objective=EnergyObjective(**SHARP))
    still = plan_levels(_level_problem([_wind(0.0)]), settings).route
    lift = plan_levels(_level_problem([_wind(0.0)], vertical=w), settings).route
    ratio = (POWER_W - MASS_KG * STANDARD_GRAVITY_MPS2 * 1.0 / ETA) / POWER_W
    assert lift.energy_wh == pytest.approx(still.energy_wh * ratio, rel=1e-9)
    assert lift.time_s == pytest.approx(still.time_s)
