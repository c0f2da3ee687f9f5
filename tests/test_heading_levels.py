"""Heading in the state over levels against known answers: the two-dimensional heading MDP, the
level MDP, a hand-computed break-even distance for climbing into a tailwind, the turn limit."""

import dataclasses
import math

import numpy as np
import pytest

from windpath.errors import InvalidParameterError
from windpath.inputs.levels import LevelWinds
from windpath.objectives import EnergyObjective, TimeObjective, build_time_mdp
from windpath.objectives.heading import (
    build_heading_mdp,
    heading_most_likely_path,
    heading_value_iteration,
    turn_energy_wh,
)
from windpath.objectives.heading_levels import (
    HeadingInState,
    build_heading_level_mdp,
    heading_level_value_iteration,
)
from windpath.objectives.levels import build_level_mdp, level_vehicle
from windpath.paths.levels import most_likely_heading_level_path
from windpath.solvers.levels import solve_levels
from windpath.vehicle.model import Vehicle
from windpath.vehicle.presets import get_preset
from windpath.wind.field import WindField
from windpath.wind.scenarios import paper_case1_wind
from windpath.workflows.levels import LevelProblem, plan_levels
from windpath.workflows.plan import PlanSettings

CELL_M = 100.0
AIRSPEED, TAILWIND = 10.0, 5.0
CLIMB_MPS, DH_M = 2.0, 200.0
#: almost no spread: the most-likely path is the path flown
SHARP = dict(sigma_source="fixed", sigma_omega_deg=1e-3)
EAST, SOUTH = 2, 4


def _wind(u, v=0.0, rows=3, cols=50, cell_m=CELL_M):
    return WindField(np.full((rows, cols), float(u)), np.full((rows, cols), float(v)), cell_size_m=cell_m)


def _vehicle(**kw):
    kw.setdefault("min_turn_radius_m", 10.0)
    return Vehicle(airspeed_mps=AIRSPEED, cruise_power_w=200.0, mass_kg=2.0, propulsive_efficiency=0.5,
                   climb_rate_mps=CLIMB_MPS, sink_rate_mps=CLIMB_MPS, **kw)


def _turns(headings):
    return np.abs((np.diff(headings) + 4) % 8 - 4)


def test_same_wind_at_every_level_gives_the_two_dimensional_heading_values_and_path():
    wind = paper_case1_wind((6, 7), 1000.0).with_sigma(0.0, 0.0)
    vehicle = Vehicle(min_turn_radius_m=400.0, climb_rate_mps=2.0, sink_rate_mps=2.0)
    goal, limits = (4, 5), dict(max_turn_deg=45.0, turn_cost_per_rad=30.0)
    flat = build_heading_mdp(build_time_mdp(wind, vehicle, goal), vehicle, 1000.0, **limits)
    flat_sol = heading_value_iteration(flat, tolerance=1e-10)
    lm = build_level_mdp([wind] * 3, (100.0, 300.0, 500.0), vehicle, goal, TimeObjective())
    hl = build_heading_level_mdp(lm, vehicle, 1000.0, **limits)
    sol = heading_level_value_iteration(hl, tolerance=1e-10)
    assert sol.converged and hl.heading.max_turn_steps == 1
    reach = flat_sol.values > flat.base.fail_value
    assert reach.sum() > 200
    for level in range(3):
        np.testing.assert_allclose(sol.values[level][reach], flat_sol.values[reach], rtol=1e-9)
    path = most_likely_heading_level_path(hl, sol, 1, (2, 1), start_heading=SOUTH)
    flat_path = heading_most_likely_path(flat, flat_sol, (2, 1), start_heading=SOUTH)
    assert path.reached and path.level_changes == 0 and np.all(path.levels == 1)
    np.testing.assert_array_equal(path.cells, flat_path.cells)
    np.testing.assert_array_equal(path.headings, flat_path.headings)
    assert _turns(path.headings).sum() >= 4  # it turns back toward the goal


@pytest.mark.parametrize("objective", [TimeObjective(sigma_source="fixed", sigma_omega_deg=15.0),
                                       EnergyObjective(sigma_source="fixed", sigma_omega_deg=15.0)])
def test_unlimited_free_turns_give_the_level_mdp_values_in_every_heading(objective):
    winds = [_wind(0.0, 1.0, rows=5, cols=16), _wind(TAILWIND, -1.0, rows=5, cols=16)]
    vehicle = _vehicle()
    lm = build_level_mdp(winds, (100.0, 150.0), vehicle, (2, 15), objective)  # a climb pays off beyond 750 m
    level_sol = solve_levels(lm, tolerance=1e-11)
    assert np.any(level_sol.policy[0] == lm.vertical_action)  # some states climb
    hl = build_heading_level_mdp(lm, vehicle, CELL_M, max_turn_deg=None, turn_cost_per_rad=0.0)
    assert hl.heading.allowed[:, :-1].all() and not np.any(hl.heading.turn_costs)
    sol = heading_level_value_iteration(hl, tolerance=1e-11, max_iter=100_000)
    assert sol.converged
    live = level_sol.values > lm.mdp.fail_value * 0.5  # clear of the fail value and its floor
    assert live.sum() > 100
    for h in range(8):
        np.testing.assert_allclose(sol.values[:, :, h, :][live], level_sol.values[live], rtol=1e-8)


def test_climbs_to_the_tailwind_aloft_exactly_beyond_the_hand_computed_break_even_distance():
    climb_s = DH_M / CLIMB_MPS  # 100 s
    break_even_m = climb_s / (1 / AIRSPEED - 1 / (AIRSPEED + TAILWIND))  # 3000 m = 30 cells
    vehicle = _vehicle()
    lm = build_level_mdp([_wind(0.0), _wind(TAILWIND)], (100.0, 100.0 + DH_M), vehicle, (1, 49), TimeObjective(**SHARP))
    hl = build_heading_level_mdp(lm, vehicle, CELL_M, turn_cost_per_rad=10.0)
    sol = heading_level_value_iteration(hl, tolerance=1e-9)
    for col in (0, 10, 18, 20, 30, 45):
        distance = (49 - col) * CELL_M
        expected = min(distance / AIRSPEED, climb_s + distance / (AIRSPEED + TAILWIND))
        assert -sol.values[0, 1, EAST, col] == pytest.approx(expected, rel=1e-6)
        path = most_likely_heading_level_path(hl, sol, 0, (1, col), start_heading=EAST)
        assert path.reached and (path.level_changes > 0) == (distance > break_even_m)
        assert np.all(path.headings == EAST)  # the climb keeps the heading: no turn on the way


def test_a_turn_limit_makes_a_route_that_must_turn_back_longer():
    vehicle = _vehicle(min_turn_radius_m=400.0)
    winds = [_wind(0.0, rows=12, cols=12, cell_m=1000.0), _wind(3.0, 3.0, rows=12, cols=12, cell_m=1000.0)]
    lm = build_level_mdp(winds, (100.0, 400.0), vehicle, (10, 6), TimeObjective(**SHARP))
    start = (3, 6)  # the goal lies north; the flight starts heading south
    free_mdp = build_heading_level_mdp(lm, vehicle, 1000.0, max_turn_deg=None)
    free = heading_level_value_iteration(free_mdp)
    hl = build_heading_level_mdp(lm, vehicle, 1000.0, max_turn_deg=45.0)
    sol = heading_level_value_iteration(hl)
    path = most_likely_heading_level_path(hl, sol, 0, start, start_heading=SOUTH)
    assert path.reached and _turns(path.headings).max() <= 1
    free_path = most_likely_heading_level_path(free_mdp, free, 0, start, start_heading=SOUTH)
    assert _turns(free_path.headings).max() == 4  # unlimited, it reverses at once
    assert len(path) > len(free_path)
    assert -sol.values[0, start[0], SOUTH, start[1]] > -free.values[0, start[0], SOUTH, start[1]] + 60.0
    # heading north from the start no turn is needed: the limit costs nothing
    assert sol.values[0, start[0], 0, start[1]] == pytest.approx(free.values[0, start[0], 0, start[1]], rel=1e-9)


def test_energy_turn_cost_is_the_banked_turn_at_each_levels_air_density():
    x8 = dataclasses.replace(get_preset("skywalker-x8"), climb_rate_mps=2.0, sink_rate_mps=2.0)
    altitudes = (100.0, 3000.0)
    lm = build_level_mdp([_wind(2.0, rows=4, cols=5, cell_m=1000.0)] * 2, altitudes, x8, (2, 3),
                         EnergyObjective(n_airspeeds=2))
    hl = build_heading_level_mdp(lm, x8, 1000.0)
    costs = lm.level_values(hl.heading.turn_costs)  # (L, R, 8, A)
    speed = float(lm.mdp.action_speeds_mps[1])
    for level, altitude in enumerate(altitudes):
        want = turn_energy_wh(level_vehicle(x8, altitude), speed, math.pi / 4)
        assert costs[level, 0, 0, 1] == pytest.approx(want, rel=1e-12)
    assert costs[1, 0, 0, 1] > costs[0, 0, 0, 1] > 0  # thinner air aloft: more induced power
    assert not hl.heading.allowed[:, -1].any() and not np.any(costs[..., -1])  # the level change is no leg


def test_bad_heading_settings_name_what_to_fix():
    with pytest.raises(InvalidParameterError, match="max_turn_deg"):
        HeadingInState(max_turn_deg=30.0)
    with pytest.raises(InvalidParameterError, match="turn_cost_per_rad"):
        HeadingInState(turn_cost_per_rad=-1.0)
    with pytest.raises(InvalidParameterError, match="start_heading"):
        HeadingInState(start_heading=8)
    lm = build_level_mdp([_wind(0.0)] * 2, (0.0, 100.0), _vehicle(), (1, 49))
    with pytest.raises(InvalidParameterError, match="too small for a turn radius"):
        build_heading_level_mdp(lm, _vehicle(min_turn_radius_m=400.0), CELL_M)


def test_plan_over_levels_with_the_heading_in_the_state_adds_the_turn_to_the_hand_computed_climb():
    rows, cols = 3, 50
    winds = (_wind(0.0), _wind(TAILWIND))
    levels = LevelWinds(
        winds=winds, altitudes_m=np.array([100.0, 100.0 + DH_M]), level_values=np.arange(2.0), level_name="height",
        level_units="m", kind="height", altitude_source="height", no_data=np.zeros((2, rows, cols), bool),
    )
    problem = LevelProblem(levels=levels, vehicle=_vehicle(), start_m=tuple(winds[0].cell_centre_m((1, 0))),
                           goal_m=tuple(winds[0].cell_centre_m((1, cols - 1))))
    settings = PlanSettings(objective=TimeObjective(**SHARP))
    north = HeadingInState(turn_cost_per_rad=10.0, start_heading=0)  # the goal lies east: one 90° turn
    plan = plan_levels(problem, settings, heading=north)
    distance = (cols - 1) * CELL_M
    flown_s = DH_M / CLIMB_MPS + distance / (AIRSPEED + TAILWIND)
    assert plan.heading_solution is not None and plan.path.headings[0] == 0 and plan.path.headings[-1] == EAST
    assert plan.expected_cost == pytest.approx(flown_s + 10.0 * math.pi / 2, rel=1e-6)
    assert plan.route.leg_kinds == ("climb", "level") and plan.route.time_s == pytest.approx(flown_s, rel=1e-9)
    # held at the lower level the same turn is flown: its single-level cost, by hand
    assert plan.single_level[0] == pytest.approx(distance / AIRSPEED + 10.0 * math.pi / 2, rel=1e-6)
    # a free start heading needs no turn: the plan over levels without the heading in the state
    free = plan_levels(problem, settings, heading=HeadingInState(turn_cost_per_rad=10.0))
    assert free.path.headings[0] == EAST
    assert free.expected_cost == pytest.approx(plan_levels(problem, settings).expected_cost, rel=1e-9)
