"""The compiled flight engine against the numpy reference: the same flights on the same random numbers."""

import math

import numpy as np
import pytest

from windpath.errors import InvalidParameterError
from windpath.evaluation.simulation import (
    OUTCOMES,
    PathPilot,
    PolicyPilot,
    SimulationSettings,
    simulate_flights,
)
from windpath.evaluation.simulation import flights as flights_module
from windpath.objectives.paper import build_paper_mdp
from windpath.solvers import value_iteration
from windpath.vehicle.model import Vehicle
from windpath.wind.field import WindField

SHAPE, START, GOAL = (6, 8), (1, 0), (4, 7)
PILOTS = ("heading", "track", "aim", "path")
#: the engines differ only where numpy's vectorised exp/arcsin/arctan2 round in the last place
TOL = 1e-9


def _gusty(speed=4.0, direction=60.0, sigma_speed=1.5, sigma_direction=15.0):
    return WindField.uniform(SHAPE, speed, direction, sigma_speed_mps=sigma_speed, sigma_direction_deg=sigma_direction)


@pytest.fixture(scope="module")
def plans():
    """Pilots of every kind from START to GOAL, planned on a mild gusty field."""
    wind, vehicle = _gusty(), Vehicle()
    mdp = build_paper_mdp(wind, vehicle, GOAL)
    solution = value_iteration(mdp)
    path = wind.cell_centre_m(np.array([START, (2, 3), (3, 5), GOAL]))
    return {
        "heading": PolicyPilot(mdp, solution, "heading"),
        "track": PolicyPilot(mdp, solution, "track"),
        "aim": PolicyPilot.with_walk_lookahead(mdp, solution, wind, vehicle.airspeed_mps),
        "path": PathPilot(path, airspeeds_mps=[16.0, 20.0, 24.0]),
    }


def _fly_both(wind, vehicle, pilot, *, n=24, seed=7, **kwargs):
    """The same flights by both engines, and the next draw of each engine's generator afterwards."""
    out = {}
    for engine in ("numpy", "compiled"):
        rng = np.random.default_rng(seed)
        result = simulate_flights(wind, vehicle, pilot, START, GOAL, n_flights=n, rng=rng, engine=engine, **kwargs)
        out[engine] = (result, rng.standard_normal(3))
    return out


def _assert_same_flights(out):
    (ref, ref_next), (got, got_next) = out["numpy"], out["compiled"]
    np.testing.assert_array_equal(got.outcome, ref.outcome)
    np.testing.assert_allclose(got.time_s, ref.time_s, rtol=0, atol=TOL)
    np.testing.assert_allclose(got.energy_wh, ref.energy_wh, rtol=0, atol=TOL)
    assert len(got.trajectories) == len(ref.trajectories)
    for a, b in zip(got.trajectories, ref.trajectories):
        assert a.shape == b.shape
        np.testing.assert_allclose(a, b, rtol=0, atol=TOL)
    # both leave the generator in the same state: what is drawn next is the same
    np.testing.assert_array_equal(got_next, ref_next)


@pytest.mark.parametrize("kind", PILOTS)
def test_compiled_engine_flies_the_reference_flights_for_every_pilot(plans, kind):
    out = _fly_both(_gusty(), Vehicle(), plans[kind], settings=SimulationSettings(keep_trajectories=4))
    _assert_same_flights(out)
    assert out["numpy"][0].counts["arrived"] > 0


def _outcome_case(outcome):
    """(wind, vehicle, blocked, settings) under which flights from START to GOAL end in ``outcome``."""
    wind, vehicle, blocked, settings = _gusty(), Vehicle(), None, SimulationSettings(keep_trajectories=3)
    if outcome == "out_of_battery":
        vehicle = Vehicle(battery_wh=4.0)  # about 70 s of flight, of some 400 s
    elif outcome == "out_of_domain":
        wind = _gusty(speed=30.0, direction=270.0, sigma_speed=2.0, sigma_direction=10.0)  # off the west edge
    elif outcome == "hit_obstacle":
        blocked = np.zeros(SHAPE, bool)
        blocked[:, 3] = True  # a wall across the grid
    elif outcome == "timeout":
        settings = SimulationSettings(max_time_s=90.0, keep_trajectories=3)
    return wind, vehicle, blocked, settings


@pytest.mark.parametrize("kind", PILOTS)
@pytest.mark.parametrize("outcome", OUTCOMES)
def test_compiled_engine_matches_the_reference_in_each_outcome(plans, outcome, kind):
    wind, vehicle, blocked, settings = _outcome_case(outcome)
    out = _fly_both(wind, vehicle, plans[kind], blocked=blocked, settings=settings)
    assert out["numpy"][0].counts[outcome] > 0  # the case does what it is meant to
    _assert_same_flights(out)


@pytest.mark.parametrize("tau", [math.inf, 2.0, 300.0])
def test_compiled_engine_matches_the_reference_for_any_gust_correlation(plans, tau):
    settings = SimulationSettings(correlation_time_s=tau, keep_trajectories=2)
    _assert_same_flights(_fly_both(_gusty(), Vehicle(), plans["track"], settings=settings))


def test_compiled_engine_matches_the_reference_across_batches(plans):
    # 48 cells x 24 bytes per flight: 0.005 MB holds four flights per batch; trajectories span batches
    settings = SimulationSettings(max_state_mb=0.005, keep_trajectories=6)
    out = _fly_both(_gusty(), Vehicle(), plans["aim"], n=11, settings=settings)
    _assert_same_flights(out)
    assert len(out["compiled"][0].trajectories) == 6


def test_compiled_flights_do_not_depend_on_the_block_of_random_numbers_drawn(plans, monkeypatch):
    def fly():
        rng = np.random.default_rng(11)
        result = simulate_flights(_gusty(), Vehicle(), plans["path"], START, GOAL, n_flights=30, rng=rng)
        return result, rng.random()

    big, big_next = fly()
    # tiny blocks: many kernel calls, flights ending mid-block, normals drawn and given back
    monkeypatch.setattr(flights_module, "_NOISE_BLOCK", 50)
    monkeypatch.setattr(flights_module, "_MIN_STEPS", 1)
    small, small_next = fly()
    np.testing.assert_array_equal(small.outcome, big.outcome)
    np.testing.assert_array_equal(small.time_s, big.time_s)
    np.testing.assert_array_equal(small.energy_wh, big.energy_wh)
    for a, b in zip(small.trajectories, big.trajectories):
        np.testing.assert_array_equal(a, b)
    assert small_next == big_next


def test_both_engines_count_a_flight_that_starts_in_the_goal_as_arrived_at_once(plans):
    wind, vehicle = _gusty(), Vehicle()
    for engine in ("numpy", "compiled"):
        result = simulate_flights(
            wind, vehicle, PathPilot(wind.cell_centre_m(np.array([GOAL]))), GOAL, GOAL, n_flights=3,
            rng=np.random.default_rng(0), engine=engine,
        )
        assert result.counts["arrived"] == 3
        np.testing.assert_array_equal(result.time_s, 0.0)
        assert [len(t) for t in result.trajectories] == [1, 1, 1]


def test_unknown_engine_is_rejected(plans):
    with pytest.raises(InvalidParameterError, match="engine"):
        simulate_flights(
            _gusty(), Vehicle(), plans["path"], START, GOAL, n_flights=1, rng=np.random.default_rng(0), engine="gpu"
        )
