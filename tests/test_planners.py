"""Comparing planners on one problem, and the overlay figure."""

import math

import numpy as np
import pytest

from windpath.errors import InvalidParameterError
from windpath.evaluation.simulation import SimulationSettings
from windpath.outputs.figures.planners import save_planners_figure
from windpath.paths.baselines import shortest_path
from windpath.vehicle.model import Vehicle
from windpath.wind.field import WindField
from windpath.workflows import compare
from windpath.workflows.compare import compare_planners

FAST = SimulationSettings(dt_s=1.0, keep_trajectories=1)


def _problem():
    rng = np.random.default_rng(8)
    speed = rng.uniform(3, 9, (8, 8))
    direction = rng.uniform(0, 360, (8, 8))
    return WindField.from_speed_direction(speed, direction, 0.5, 5.0), Vehicle(), (1, 1), (6, 6)


def test_time_mdp_in_a_wind_without_spread_finds_the_shortest_path_cost():
    wind, vehicle, start, goal = _problem()
    wind = wind.with_sigma(0.0, 0.0)  # the track model is then deterministic
    results = compare_planners(
        wind,
        vehicle,
        start,
        goal,
        planners=("time_mdp", "shortest_path"),
        n_flights=20,
        rng=np.random.default_rng(0),
        settings=FAST,
    )
    truth = shortest_path(wind, vehicle, start, goal).cost
    assert results["time_mdp"].reached
    assert results["time_mdp"].path_time_s == pytest.approx(truth, rel=1e-9)
    assert results["shortest_path"].path_time_s == pytest.approx(truth, rel=1e-9)
    # smoothing never loses time; the flights arrive in about the planned time
    for r in results.values():
        assert r.smoothed_time_s <= r.path_time_s * (1 + 1e-9)
        assert r.mc_arrival_probability == 1.0
        assert r.mc_mean_time_s == pytest.approx(r.path_time_s, rel=0.1)
        assert r.mc_mean_energy_wh == pytest.approx(vehicle.energy_wh(r.mc_mean_time_s), rel=1e-9)


def test_in_still_air_every_path_is_at_least_the_straight_line():
    wind = WindField.uniform((6, 9), 0.0, 0.0)
    results = compare_planners(
        wind,
        Vehicle(),
        (0, 0),
        (5, 8),
        planners=("straight_line", "shortest_path", "paper_mdp"),
        n_flights=3,
        rng=np.random.default_rng(1),
        settings=FAST,
    )
    straight = math.hypot(8000, 5000) / 20.0
    assert results["straight_line"].path_time_s == pytest.approx(straight)
    assert results["shortest_path"].smoothed_time_s == pytest.approx(straight)
    for r in results.values():
        assert r.path_time_s >= straight * (1 - 1e-12)


@pytest.mark.parametrize("threads", [1, 2])
def test_flights_flown_in_threads_are_the_flights_flown_in_the_caller(monkeypatch, threads):
    wind, vehicle, start, goal = _problem()
    planners = ("straight_line", "time_mdp", "shortest_path", "paper_mdp")

    def run(workers):
        monkeypatch.setattr(compare, "choose_threads", lambda cells=None: workers)
        return compare_planners(wind, vehicle, start, goal, planners=planners, n_flights=30,
                                rng=np.random.default_rng(5), settings=FAST)

    serial, threaded = run(1), run(threads + 1)
    assert list(threaded) == list(planners)
    for name in planners:
        a, b = serial[name].mc, threaded[name].mc
        assert a is not None and b is not None
        np.testing.assert_array_equal(b.outcome, a.outcome)
        np.testing.assert_array_equal(b.time_s, a.time_s)
        np.testing.assert_array_equal(b.energy_wh, a.energy_wh)


def test_unknown_planner_is_refused():
    wind, vehicle, start, goal = _problem()
    with pytest.raises(InvalidParameterError, match="unknown planner"):
        compare_planners(wind, vehicle, start, goal, planners=("a_star",), n_flights=1, rng=np.random.default_rng(0))


def test_figure_is_written_as_a_non_empty_png(tmp_path):
    wind, vehicle, start, goal = _problem()
    blocked = np.zeros(wind.shape, bool)
    blocked[3, 3] = True
    results = compare_planners(
        wind, vehicle, start, goal, n_flights=3, rng=np.random.default_rng(0), blocked=blocked, settings=FAST
    )
    out = save_planners_figure(tmp_path / "planners.png", wind, results, start, goal, blocked=blocked, title="test")
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000
    with pytest.raises(InvalidParameterError, match="png"):
        save_planners_figure(tmp_path / "planners.svg", wind, results, start, goal)


@pytest.mark.parametrize("scenario", ["paper-case1", "paper-case2"])
def test_time_and_energy_planners_fly_no_worse_than_straight_line_and_paper(scenario):
    from windpath.vehicle.model import PAPER_VEHICLE
    from windpath.wind.scenarios import get_scenario

    sc = get_scenario(scenario)
    results = compare_planners(sc.wind, PAPER_VEHICLE, sc.start, sc.goal, n_flights=200, rng=np.random.default_rng(7))
    for ours in ("time_mdp", "energy_mdp"):
        for other in ("straight_line", "paper_mdp"):
            assert results[ours].mc_arrival_probability >= results[other].mc_arrival_probability
            assert results[ours].mc_mean_time_s <= results[other].mc_mean_time_s, (ours, other)
            assert results[ours].mc_mean_energy_wh <= results[other].mc_mean_energy_wh, (ours, other)
