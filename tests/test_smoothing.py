"""Any-angle smoothing: shorter in still air, never through obstacles, never slower."""

import math

import numpy as np
import pytest

from windpath.evaluation.timing import time_along_cells, time_along_polyline
from windpath.paths.baselines import shortest_path
from windpath.paths.smoothing import smooth_path
from windpath.vehicle.model import Vehicle
from windpath.wind.field import WindField
from windpath.wind.scenarios import get_scenario


def _staircase(n_up, n_right):
    """N, E, N, E, … then the rest in one direction: a valid 8-connected path."""
    cells, r, c = [(0, 0)], 0, 0
    while r < n_up or c < n_right:
        if r < n_up and (r <= c or c == n_right):
            r += 1
        else:
            c += 1
        cells.append((r, c))
    return np.array(cells)


def test_staircase_in_still_air_becomes_the_straight_segment():
    wind = WindField.uniform((6, 8), 0.0, 0.0, cell_size_m=1000.0)
    vehicle = Vehicle(airspeed_mps=20.0)
    cells = _staircase(3, 7)
    points = smooth_path(wind, vehicle, cells)
    assert len(points) == 2
    np.testing.assert_allclose(points, [[0.0, 0.0], [7000.0, 3000.0]])
    assert time_along_polyline(wind, vehicle, points).time_s == pytest.approx(math.hypot(7000, 3000) / 20.0)


def test_smoothed_path_never_crosses_an_obstacle():
    wind = WindField.uniform((7, 7), 0.0, 0.0)
    blocked = np.zeros((7, 7), bool)
    blocked[1:6, 3] = True  # a wall with gaps at rows 0 and 6
    cells = shortest_path(wind, Vehicle(), (3, 0), (3, 6), blocked=blocked).cells
    points = smooth_path(wind, Vehicle(), cells, blocked)
    timing = time_along_polyline(wind, Vehicle(), points)
    assert timing.feasible
    assert not blocked[timing.cells[:, 0], timing.cells[:, 1]].any()
    assert len(points) < len(cells)  # it did shortcut something
    # densely sampled, no point of the smoothed path lies inside an obstacle cell
    t = np.linspace(0, 1, 400)[:, None]
    dense = np.concatenate([a + t * (b - a) for a, b in zip(points[:-1], points[1:])])
    r, c = wind.cell_of(dense[:, 0], dense[:, 1])
    inside_wall = blocked[r, c] & (np.abs(dense[:, 0] - 3000.0) < 499.0)
    assert not inside_wall.any()


@pytest.mark.parametrize("name", ["paper-case1", "paper-case2"])
def test_smoothing_never_makes_a_path_slower(name):
    scenario = get_scenario(name)
    vehicle = Vehicle()
    cells = shortest_path(scenario.wind, vehicle, scenario.start, scenario.goal).cells
    grid_time = time_along_cells(scenario.wind, vehicle, cells).time_s
    smooth_time = time_along_polyline(scenario.wind, vehicle, smooth_path(scenario.wind, vehicle, cells)).time_s
    assert smooth_time <= grid_time * (1 + 1e-9)


def test_random_walk_paths_in_random_wind_never_get_slower():
    rng = np.random.default_rng(11)
    wind = WindField(rng.uniform(-8, 8, (10, 10)), rng.uniform(-8, 8, (10, 10)))
    vehicle = Vehicle(airspeed_mps=20.0)
    for _ in range(5):
        cells = [(0, 0)]
        while len(cells) < 15:
            r, c = cells[-1]
            nxt = (min(r + int(rng.integers(0, 2)), 9), min(c + int(rng.integers(0, 2)), 9))
            if nxt != cells[-1]:
                cells.append(nxt)
        before = time_along_cells(wind, vehicle, cells).time_s
        after = time_along_polyline(wind, vehicle, smooth_path(wind, vehicle, cells)).time_s
        assert after <= before * (1 + 1e-9)


def test_ends_are_kept():
    wind = WindField.uniform((4, 4), 5.0, 45.0)
    points = smooth_path(wind, Vehicle(), [(0, 0), (1, 1)])
    np.testing.assert_allclose(points, [[0, 0], [1000, 1000]])


def test_compiled_leg_time_equals_the_cell_by_cell_evaluation_on_random_legs():
    from windpath.paths.smoothing import _leg_ok

    rng = np.random.default_rng(7)
    wind = WindField(rng.normal(0, 8, (15, 20)), rng.normal(0, 8, (15, 20)), cell_size_m=500.0)
    blocked = np.zeros(wind.shape, bool)
    blocked[5:8, 9] = True
    vehicle = Vehicle(airspeed_mps=15.0)
    seen_inf = seen_finite = 0
    for _ in range(300):
        p0, p1 = rng.uniform([-300, -300], [10_000, 7_300], (2, 2))
        timing = time_along_polyline(wind, vehicle, np.array([p0, p1]))
        expected = timing.time_s if timing.feasible else np.inf
        if timing.feasible and blocked[timing.cells[:, 0], timing.cells[:, 1]].any():
            expected = np.inf
        got = _leg_ok(wind, vehicle, blocked, p0, p1)
        assert got == pytest.approx(expected, rel=1e-12) if np.isfinite(expected) else got == np.inf
        seen_inf += not np.isfinite(expected)
        seen_finite += bool(np.isfinite(expected))
    assert seen_inf > 20 and seen_finite > 20  # both kinds of leg were tried
