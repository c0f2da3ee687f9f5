"""The deterministic shortest-path baseline against known answers."""

import math

import numpy as np
import pytest

from windpath.angles import NEIGHBOUR_OFFSETS
from windpath.errors import InvalidParameterError, UnreachableGoalError
from windpath.evaluation.timing import time_along_cells
from windpath.paths.baselines import shortest_path, straight_line
from windpath.paths.walk import path_is_connected
from windpath.vehicle.model import Vehicle
from windpath.wind.field import WindField


def _bellman_ford(wind, vehicle, start, goal, blocked, edge_cost):
    """Independent truth: relax every edge (cost from the evaluation of a two-cell path) |S| times."""
    rows, cols = wind.shape
    dist = {(r, c): math.inf for r in range(rows) for c in range(cols)}
    dist[start] = 0.0
    edges = []
    for r in range(rows):
        for c in range(cols):
            for dr, dc in NEIGHBOUR_OFFSETS:
                n = (r + int(dr), c + int(dc))
                if not wind.contains(n) or blocked[r, c] or blocked[n]:
                    continue
                cost = edge_cost(time_along_cells(wind, vehicle, [(r, c), n]).time_s)
                if math.isfinite(cost):
                    edges.append(((r, c), n, cost))
    for _ in range(rows * cols):
        changed = False
        for a, b, w in edges:
            if dist[a] + w < dist[b] - 1e-12:
                dist[b] = dist[a] + w
                changed = True
        if not changed:
            break
    return dist[goal]


def test_zero_wind_cost_is_octile_distance_over_airspeed():
    wind = WindField.uniform((8, 10), 0.0, 0.0, cell_size_m=500.0)
    vehicle = Vehicle(airspeed_mps=17.0)
    result = shortest_path(wind, vehicle, (1, 2), (6, 9))
    d_row, d_col = 5, 7
    octile = 500.0 * (math.sqrt(2) * min(d_row, d_col) + abs(d_row - d_col))
    assert result.reached
    assert result.cost == pytest.approx(octile / 17.0, rel=1e-12)
    assert path_is_connected(result.cells)
    assert tuple(result.cells[0]) == (1, 2) and tuple(result.cells[-1]) == (6, 9)


@pytest.mark.parametrize("objective", ["time", "energy"])
def test_matches_bellman_ford_on_a_tiny_grid_with_wind_and_an_obstacle(objective):
    rng = np.random.default_rng(3)
    wind = WindField(rng.uniform(-12, 12, (5, 6)), rng.uniform(-12, 12, (5, 6)), cell_size_m=1000.0)
    vehicle = Vehicle(airspeed_mps=15.0, cruise_power_w=250.0)
    blocked = np.zeros((5, 6), bool)
    blocked[1:4, 3] = True
    scale = 1.0 if objective == "time" else 250.0 / 3600.0
    result = shortest_path(wind, vehicle, (0, 0), (4, 5), objective=objective, blocked=blocked)
    truth = _bellman_ford(wind, vehicle, (0, 0), (4, 5), blocked, lambda t: t * scale)
    assert result.cost == pytest.approx(truth, rel=1e-9)
    assert not blocked[result.cells[:, 0], result.cells[:, 1]].any()
    # the reported cost is what the evaluation gives along the returned cells
    along = time_along_cells(wind, vehicle, result.cells).time_s
    assert result.time_s == pytest.approx(along, rel=1e-9)


def test_energy_picks_the_cheaper_airspeed_per_leg():
    class SpeedPower(Vehicle):
        def power_w(self, airspeed_mps=None):  # cubic-like drag power: slow is cheap per second
            v = self.airspeed_mps if airspeed_mps is None else airspeed_mps
            return 50.0 + 0.05 * v**3

    wind = WindField.uniform((4, 4), 0.0, 0.0)
    vehicle = SpeedPower(airspeed_mps=20.0)
    speeds = [12.0, 20.0, 30.0]
    result = shortest_path(wind, vehicle, (0, 0), (0, 3), objective="energy", airspeeds_mps=speeds)
    per_metre = [(50.0 + 0.05 * v**3) / v / 3600.0 for v in speeds]
    assert result.cost == pytest.approx(3000.0 * min(per_metre), rel=1e-12)
    assert np.all(result.leg_airspeeds_mps == speeds[int(np.argmin(per_metre))])


def test_headwind_stronger_than_airspeed_makes_goal_unreachable():
    wind = WindField.uniform((4, 4), 25.0, 180.0)  # air flows south faster than the aircraft flies
    with pytest.raises(UnreachableGoalError, match="no flyable path"):
        shortest_path(wind, Vehicle(airspeed_mps=20.0), (0, 1), (3, 1))
    soft = shortest_path(wind, Vehicle(airspeed_mps=20.0), (0, 1), (3, 1), strict=False)
    assert not soft.reached and soft.cost == math.inf


def test_walled_off_goal_is_unreachable():
    wind = WindField.uniform((5, 5), 0.0, 0.0)
    blocked = np.zeros((5, 5), bool)
    blocked[2, :] = True
    with pytest.raises(UnreachableGoalError):
        shortest_path(wind, Vehicle(), (0, 0), (4, 4), blocked=blocked)


def test_bad_inputs_raise_our_errors():
    wind = WindField.uniform((4, 4), 0.0, 0.0)
    with pytest.raises(InvalidParameterError, match="objective"):
        shortest_path(wind, Vehicle(), (0, 0), (3, 3), objective="fuel")
    with pytest.raises(InvalidParameterError, match="outside"):
        shortest_path(wind, Vehicle(), (0, 0), (9, 3))
    with pytest.raises(InvalidParameterError, match="airspeeds_mps"):
        shortest_path(wind, Vehicle(), (0, 0), (3, 3), airspeeds_mps=[-1.0])


def test_straight_line_is_reused_from_evaluation():
    wind = WindField.uniform((4, 4), 0.0, 0.0)
    timing = straight_line(wind, Vehicle(airspeed_mps=20.0), (0, 0), (3, 3))
    assert timing.time_s == pytest.approx(3000.0 * math.sqrt(2) / 20.0)
