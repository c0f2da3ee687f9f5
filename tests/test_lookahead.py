import numpy as np
import pytest

from windpath.evaluation.simulation import PolicyPilot, simulate_flights
from windpath.evaluation.simulation.lookahead import value_aim_points, walk_aim_points
from windpath.objectives.time import TimeObjective, build_time_mdp
from windpath.solvers import value_iteration
from windpath.vehicle.model import Vehicle
from windpath.wind.field import WindField

STILL = WindField.uniform((12, 12), 0.0, 0.0)
VEHICLE = Vehicle(airspeed_mps=20.0)


def _solve(wind, goal, blocked=None):
    mdp = build_time_mdp(wind, VEHICLE, goal, TimeObjective(sigma_source="fixed", sigma_omega_deg=1.0), blocked=blocked)
    return mdp, value_iteration(mdp)


def test_value_aim_in_still_air_is_the_goal_when_in_sight():
    mdp, sol = _solve(STILL, (10, 9))
    aims = value_aim_points(mdp, sol, STILL, 20.0)
    np.testing.assert_allclose(aims[1 * 12 + 2], STILL.cell_centre_m((10, 9)))


def test_aims_never_cross_an_obstacle():
    blocked = np.zeros((12, 12), bool)
    blocked[2:10, 6] = True  # a wall between west and east
    mdp, sol = _solve(STILL, (5, 10), blocked)
    for aims in (value_aim_points(mdp, sol, STILL, 20.0), walk_aim_points(mdp, sol, STILL, 20.0)):
        for cell in [(5, 2), (4, 3), (8, 1)]:
            start = STILL.cell_centre_m(cell)
            end = aims[cell[0] * 12 + cell[1]]
            samples = start + np.linspace(0, 1, 200)[:, None] * (end - start)
            r, c = STILL.cell_of(samples[:, 0], samples[:, 1])
            assert not blocked[r, c].any(), cell


def test_walk_aim_pulls_the_string_up_to_max_cells_along_a_straight_walk():
    mdp, sol = _solve(STILL, (2, 11))
    aims = walk_aim_points(mdp, sol, STILL, 20.0, max_cells=4)
    np.testing.assert_allclose(aims[2 * 12 + 1], STILL.cell_centre_m((2, 5)))  # 4 cells east


def test_an_aim_pilot_flies_the_straight_line_in_still_air():
    mdp, sol = _solve(STILL, (10, 9))
    pilot = PolicyPilot.with_value_lookahead(mdp, sol, STILL, VEHICLE)
    flights = simulate_flights(STILL, VEHICLE, pilot, (1, 2), (10, 9), n_flights=4, rng=np.random.default_rng(0))
    assert flights.arrival_probability == 1.0
    assert flights.mean_time_s == pytest.approx(np.hypot(7000, 9000) / 20.0, rel=2e-3)


def test_aim_pilot_needs_aim_points():
    from windpath.errors import InvalidParameterError

    mdp, sol = _solve(STILL, (10, 9))
    with pytest.raises(InvalidParameterError, match="aim_points_m"):
        PolicyPilot(mdp, sol, "aim")
