"""Zermelo's problem: the analytic optima are right, and the time planner converges to them."""

import math

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from windpath.errors import UnreachableGoalError
from windpath.evaluation.zermelo import (
    SHEAR_CASES,
    UNIFORM_CASES,
    shear_polyline_time_s,
    validation_table,
    zermelo_shear,
    zermelo_uniform_time_s,
)
from windpath.wind.triangle import track_ground_speed


@pytest.mark.parametrize("wind", [(0.0, 0.0), (-4.0, 7.0), (3.0, -6.0), (12.0, 12.0)])
def test_uniform_root_equals_distance_over_wind_triangle_ground_speed(wind):
    start, goal = np.array([1000.0, 1000.0]), np.array([9000.0, 5000.0])
    d = goal - start
    g = track_ground_speed(wind[0], wind[1], math.atan2(d[0], d[1]), 20.0)
    assert zermelo_uniform_time_s(start, goal, wind, 20.0) == pytest.approx(np.hypot(*d) / g, rel=1e-12)


def test_uniform_wind_stronger_than_airspeed_away_from_the_goal_is_unreachable():
    with pytest.raises(UnreachableGoalError):
        zermelo_uniform_time_s((0, 0), (0, 1000), (0.0, -25.0), 20.0)
    # a tailwind stronger than the airspeed still gets there
    assert zermelo_uniform_time_s((0, 0), (0, 1000), (0.0, 25.0), 20.0) == pytest.approx(1000 / 45)


def test_shear_extremal_reaches_the_goal_and_its_time_integrates_back():
    _, _, start, goal, shear = SHEAR_CASES[0]
    sol = zermelo_shear(start, goal, shear, 20.0)
    assert sol.miss_m < 1e-3
    np.testing.assert_allclose(sol.points_m[-1], goal, atol=1e-3)
    # the trajectory as a fine polyline, timed in the continuous wind by quadrature: no faster
    assert shear_polyline_time_s(sol.points_m, shear, 20.0) == pytest.approx(sol.time_s, rel=1e-4)
    # tan θ(t) = tan θ0 − s t along the flight: the path's slope at the end agrees
    end_slope = np.diff(sol.points_m[-2:], axis=0)[0]
    q_end = sol.tan_theta0 - shear * sol.time_s
    heading = sol.cos_sign * np.array([1.0, q_end]) / math.hypot(1.0, q_end)
    ground = 20.0 * heading + np.array([shear * goal[1], 0.0])
    cos_angle = ground @ end_slope / (np.hypot(*ground) * np.hypot(*end_slope))
    assert cos_angle == pytest.approx(1.0, abs=1e-5)


@pytest.mark.parametrize("case", SHEAR_CASES, ids=["downwind", "upwind"])
def test_shear_extremal_beats_the_straight_line_and_bent_paths(case):
    _, _, start, goal, shear = case
    sol = zermelo_shear(start, goal, shear, 20.0)
    straight = shear_polyline_time_s([start, goal], shear, 20.0)
    assert sol.time_s < straight

    def bent(offset):  # one intermediate vertex moved off the line
        mid = 0.5 * (np.array(start) + np.array(goal)) + np.array([0.0, offset])
        return shear_polyline_time_s([start, mid, goal], shear, 20.0)

    best = minimize_scalar(bent, bounds=(-3000, 3000), method="bounded")
    assert sol.time_s <= best.fun


def test_small_shear_tends_to_still_air():
    t = zermelo_shear((1000.0, 1000.0), (9000.0, 4000.0), 1e-9, 20.0).time_s
    assert t == pytest.approx(math.hypot(8000.0, 3000.0) / 20.0, rel=1e-6)


def test_time_planner_converges_to_zermelo_within_one_percent():
    rows = validation_table(
        (1000.0, 500.0), uniform_cases=UNIFORM_CASES[:1], shear_cases=SHEAR_CASES[1:], vertex_spacing_m=2000.0
    )
    by_case = {}
    for row in rows:
        by_case.setdefault(row.case, []).append(row)
        assert row.planner_s <= row.shortcut_s + 1e-9 <= row.grid_path_s + 2e-9
        assert row.true_wind_s >= row.analytic_s * (1 - 1e-9)  # nothing beats the optimum in the true wind
    for case_rows in by_case.values():
        coarse, fine = case_rows
        assert abs(fine.error_pct) < 1.0
        assert abs(fine.true_wind_s - fine.analytic_s) <= abs(coarse.true_wind_s - coarse.analytic_s) + 1e-9
    uniform = by_case[UNIFORM_CASES[0][0]]
    assert uniform[0].grid_path_s > 1.05 * uniform[0].analytic_s  # the 8-connected path alone is far off
