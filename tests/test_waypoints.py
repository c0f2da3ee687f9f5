import numpy as np
import pytest

from windpath.errors import InvalidParameterError
from windpath.evaluation.timing import time_along_cells, time_along_polyline
from windpath.paths.waypoints import simplify_path, turning_point_indices
from windpath.vehicle.model import Vehicle
from windpath.wind.scenarios import get_scenario


def test_straight_diagonal_then_east_keeps_only_the_corner():
    cells = [(0, 0), (1, 1), (2, 2), (2, 3), (2, 4), (3, 5)]
    assert simplify_path(cells).tolist() == [[0, 0], [2, 2], [2, 4], [3, 5]]


def test_alternating_staircase_keeps_every_step():
    # N, E, N, E: each cell is a turn
    cells = [(0, 0), (1, 0), (1, 1), (2, 1), (2, 2)]
    assert simplify_path(cells).tolist() == [[0, 0], [1, 0], [1, 1], [2, 1], [2, 2]]


def test_long_straight_leg_becomes_one_leg():
    cells = [(5, c) for c in range(12)]
    assert simplify_path(cells).tolist() == [[5, 0], [5, 11]]


def test_l_shaped_staircase_of_two_legs():
    cells = [(r, 0) for r in range(4)] + [(3, c) for c in range(1, 6)]
    assert turning_point_indices(cells).tolist() == [0, 3, 8]


def test_reversal_is_a_turning_point():
    pts = [(0.0, 0.0), (10.0, 0.0), (5.0, 0.0)]
    assert simplify_path(pts).tolist() == [[0, 0], [10, 0], [5, 0]]


def test_repeated_points_are_dropped_and_single_point_survives():
    assert simplify_path([(0, 0), (0, 0), (1, 0), (2, 0), (2, 0)]).tolist() == [[0, 0], [2, 0]]
    assert simplify_path([(3.0, 4.0)]).tolist() == [[3.0, 4.0]]


def test_smoothed_polyline_with_nearly_collinear_points_collapses():
    t = np.linspace(0.0, 1.0, 9)
    line = np.stack([100.0 * t, 50.0 * t], axis=1)
    line[3] += (1e-9, -1e-9)  # rounding noise of a smoother does not make a turn
    bend = np.array([[100.0, 150.0]])
    assert simplify_path(np.vstack([line, bend])).tolist() == [[0, 0], [100, 50], [100, 150]]


def test_douglas_peucker_tolerance_drops_small_wiggles():
    pts = np.array([(0.0, 0.0), (50.0, 2.0), (100.0, 0.0), (100.0, 100.0)])
    assert len(simplify_path(pts)) == 4
    assert simplify_path(pts, tolerance_m=5.0).tolist() == [[0, 0], [100, 0], [100, 100]]


def test_simplified_path_flies_in_the_same_time_as_the_cells():
    # the waypoints cover the same ground, so the exact evaluation agrees to rounding
    wind = get_scenario("paper-case1").wind
    cells = np.array([(2, 3), (3, 4), (4, 5), (5, 6), (6, 6), (7, 6), (8, 7), (8, 8), (8, 9)])
    vehicle = Vehicle()
    points = simplify_path(wind.cell_centre_m(cells))
    assert len(points) < len(cells)
    assert time_along_polyline(wind, vehicle, points).time_s == pytest.approx(
        time_along_cells(wind, vehicle, cells).time_s, rel=1e-12
    )


@pytest.mark.parametrize("bad", [np.zeros((0, 2)), np.zeros((3, 3)), [(0.0, np.nan)]])
def test_bad_paths_raise_our_error(bad):
    with pytest.raises(InvalidParameterError):
        simplify_path(bad)


def test_negative_tolerance_raises():
    with pytest.raises(InvalidParameterError, match="tolerance_m"):
        simplify_path([(0, 0), (1, 1)], tolerance_m=-1)
