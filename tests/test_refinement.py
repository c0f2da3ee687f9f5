"""Continuous route refinement: the bilinear-wind flight time, its gradient, and refine_route."""

import math

import numpy as np
import pytest
import shapely
from scipy.integrate import quad
from scipy.interpolate import RegularGridInterpolator

from windpath.evaluation import interpolated
from windpath.evaluation.interpolated import route_time_and_gradient, route_time_s
from windpath.evaluation.zermelo import (
    shear_polyline_time_s,
    shear_wind,
    zermelo_shear,
    zermelo_uniform_time_s,
)
from windpath.objectives.time import TimeObjective, build_time_mdp
from windpath.paths import refine as refinement
from windpath.paths.refine import (
    blocked_geometry,
    obstacle_geometry,
    refine_route,
    route_clear,
)
from windpath.paths.smoothing import smooth_path
from windpath.paths.walk import most_likely_path
from windpath.solvers import policy_iteration, value_iteration
from windpath.vehicle.model import Vehicle
from windpath.wind.field import WindField
from windpath.wind.triangle import heading_for_track

AIRSPEED = 20.0


def smooth_random_wind(rng, shape=(14, 17), cell_size_m=250.0, amplitude_mps=5.0, origin=(300.0, -200.0)):
    """A few random long-wave sinusoids sampled at the cell centres."""
    rows, cols = shape
    y, x = np.mgrid[0:rows, 0:cols].astype(float)
    u = np.zeros(shape)
    v = np.zeros(shape)
    for _ in range(3):
        kx, ky, phase = rng.uniform(0.1, 0.6), rng.uniform(0.1, 0.6), rng.uniform(0, 2 * np.pi, 2)
        u += amplitude_mps / 3 * np.sin(kx * x + ky * y + phase[0])
        v += amplitude_mps / 3 * np.cos(ky * x - kx * y + phase[1])
    return WindField(u, v, cell_size_m=cell_size_m, origin_x_m=origin[0], origin_y_m=origin[1])


def random_route(rng, wind, n, *, inside=True):
    rows, cols = wind.shape
    h = wind.cell_size_m
    pad = 0.0 if inside else 2 * h
    x = rng.uniform(wind.origin_x_m - pad, wind.origin_x_m + (cols - 1) * h + pad, n)
    y = rng.uniform(wind.origin_y_m - pad, wind.origin_y_m + (rows - 1) * h + pad, n)
    return np.column_stack([x, y])


def central_differences(wind, points, step_m=1e-3):
    grad = np.zeros_like(points)
    for i in range(len(points)):
        for k in range(2):
            up, down = points.copy(), points.copy()
            up[i, k] += step_m
            down[i, k] -= step_m
            grad[i, k] = (
                route_time_and_gradient(wind, AIRSPEED, up)[0] - route_time_and_gradient(wind, AIRSPEED, down)[0]
            ) / (2 * step_m)
    return grad


# ---- the flight time and its gradient -------------------------------------------------------------
@pytest.mark.parametrize("trial", range(4))
def test_gradient_matches_central_differences_on_random_smooth_fields(rng, trial):
    wind = smooth_random_wind(rng)
    points = random_route(rng, wind, 7, inside=trial % 2 == 0)  # odd trials leave the centres' hull
    time_s, grad = route_time_and_gradient(wind, AIRSPEED, points)
    assert math.isfinite(time_s)
    numeric = central_differences(wind, points)
    assert np.max(np.abs(grad - numeric)) <= 1e-6 * np.max(np.abs(grad))


def test_gradient_of_time_plus_obstacle_penalty_matches_central_differences(rng):
    wind = smooth_random_wind(rng)
    # signed distance to a disc, at the cell centres, as refine_route builds it
    x, y = wind.cell_centres_m()
    clearance = np.hypot(x - x.mean(), y - y.mean()) - 600.0
    points = random_route(rng, wind, 6)
    margin, weight = 250.0, 1.0 / (AIRSPEED * 250.0**2)

    def total(p):
        time_s, penalty, grad, _ = interpolated.evaluate_route(wind, AIRSPEED, p, clearance, margin, weight)
        return time_s + penalty, grad

    value, grad = total(points)
    assert value > route_time_s(wind, AIRSPEED, points)  # the penalty is active somewhere
    numeric = np.zeros_like(points)
    for i in range(len(points)):
        for k in range(2):
            up, down = points.copy(), points.copy()
            up[i, k] += 1e-3
            down[i, k] -= 1e-3
            numeric[i, k] = (total(up)[0] - total(down)[0]) / 2e-3
    assert np.max(np.abs(grad - numeric)) <= 1e-6 * np.max(np.abs(grad))


def test_unflyable_leg_is_infinite_but_its_penalty_is_smooth():
    # a 25 m/s northward wind at 20 m/s airspeed: an eastward leg cannot be held
    shape = (6, 6)
    wind = WindField(np.zeros(shape), np.full(shape, 25.0), cell_size_m=100.0)
    points = np.array([[50.0, 100.0], [260.0, 130.0], [480.0, 120.0]])
    assert route_time_s(wind, AIRSPEED, points) == math.inf
    penalty, grad = route_time_and_gradient(wind, AIRSPEED, points)
    assert math.isfinite(penalty) and penalty > 1e3 * 430 / AIRSPEED  # far above any flyable time
    numeric = central_differences(wind, points)
    assert np.max(np.abs(grad - numeric)) <= 1e-6 * np.max(np.abs(grad))


def test_straight_leg_in_uniform_wind_is_distance_over_ground_speed():
    u, v = -4.0, 7.0
    wind = WindField(np.full((30, 40), u), np.full((30, 40), v), cell_size_m=250.0)
    start, goal = np.array([1000.0, 1000.0]), np.array([9000.0, 5000.0])
    d = goal - start
    track = math.atan2(d[0], d[1])  # compass bearing
    heading = float(heading_for_track(u, v, track, AIRSPEED))
    ground = np.array([AIRSPEED * math.sin(heading) + u, AIRSPEED * math.cos(heading) + v])
    expected = float(np.hypot(*d) / np.hypot(*ground))
    assert route_time_s(wind, AIRSPEED, np.array([start, goal])) == pytest.approx(expected, rel=1e-13)


def test_time_in_linear_shear_equals_the_integral_of_the_exact_field(rng):
    shear = 2e-4
    wind = shear_wind((61, 61), 1000.0, shear)
    for _ in range(3):
        points = random_route(rng, wind, 6)
        assert route_time_s(wind, AIRSPEED, points) == pytest.approx(
            shear_polyline_time_s(points, shear, AIRSPEED), rel=1e-10
        )


def test_time_in_a_random_field_equals_the_integral_of_its_bilinear_interpolant(rng):
    wind = smooth_random_wind(rng, amplitude_mps=8.0)
    rows, cols = wind.shape
    h = wind.cell_size_m
    xs = wind.origin_x_m + np.arange(cols) * h
    ys = wind.origin_y_m + np.arange(rows) * h
    u_at = RegularGridInterpolator((ys, xs), wind.u_mps)
    v_at = RegularGridInterpolator((ys, xs), wind.v_mps)
    points = random_route(rng, wind, 5)
    expected = 0.0
    for p0, p1 in zip(points[:-1], points[1:]):
        length = float(np.hypot(*(p1 - p0)))
        t = (p1 - p0) / length

        def pace(s, p0=p0, t=t):
            p = p0 + s * t
            w = np.array([u_at([p[1], p[0]])[0], v_at([p[1], p[0]])[0]])
            cross = w[0] * t[1] - w[1] * t[0]
            return 1.0 / (w @ t + math.sqrt(AIRSPEED**2 - cross**2))

        # integrate between the kinks of the interpolant (where the leg crosses a grid line)
        kinks = [(xs - p0[0]) / t[0] if t[0] else np.array([]), (ys - p0[1]) / t[1] if t[1] else np.array([])]
        breaks = np.unique(np.clip(np.concatenate([[0.0, length], *kinks]), 0.0, length))
        expected += sum(quad(pace, a, b, epsabs=0, epsrel=1e-13)[0] for a, b in zip(breaks[:-1], breaks[1:]))
    assert route_time_s(wind, AIRSPEED, points) == pytest.approx(expected, rel=1e-11)


# ---- refine_route ---------------------------------------------------------------------------------
def planner_route(wind, start_m, goal_m, solver=policy_iteration, shortcut=True):
    """The time MDP's most likely grid path (shortcut by default), with the exact start and goal as its ends."""
    h = wind.cell_size_m
    vehicle = Vehicle(airspeed_mps=AIRSPEED)
    start_cell = (int(round(start_m[1] / h)), int(round(start_m[0] / h)))
    goal_cell = (int(round(goal_m[1] / h)), int(round(goal_m[0] / h)))
    mdp = build_time_mdp(wind, vehicle, goal_cell, TimeObjective(action_model="track", sigma_source="wind"))
    path = most_likely_path(mdp, solver(mdp), start_cell)
    assert path.reached
    route = smooth_path(wind, vehicle, path.cells) if shortcut else wind.cell_centre_m(path.cells)
    route[0], route[-1] = start_m, goal_m
    return route


@pytest.mark.parametrize("spacing_m", [None, 2000.0])  # 2 km: fewer vertices than the grid path has
def test_refining_the_grid_path_in_uniform_wind_reaches_the_straight_line_optimum(spacing_m):
    wind_uv = (3.0, -6.0)
    start, goal = np.array([4000.0, 1000.0]), np.array([2000.0, 8000.0])  # bearing 344 deg
    wind = WindField(np.full((41, 25), wind_uv[0]), np.full((41, 25), wind_uv[1]), cell_size_m=250.0)
    # the 8-connected path itself: in uniform wind the shortcut would already be the straight line
    route = planner_route(wind, start, goal, solver=value_iteration, shortcut=False)
    optimum = zermelo_uniform_time_s(start, goal, wind_uv, AIRSPEED)
    assert route_time_s(wind, AIRSPEED, route) > optimum * (1 + 1e-3)  # the grid's bias is there to remove
    refined = refine_route(wind, AIRSPEED, route, vertex_spacing_m=spacing_m)
    assert refined.time_s == pytest.approx(optimum, rel=1e-4)
    assert refined.time_s >= optimum * (1 - 1e-12)


@pytest.mark.parametrize("cells", [121, 241])
def test_refined_planner_route_in_linear_shear_is_within_0_01_pct_of_zermelo(cells):
    shear = 2e-4
    start, goal = np.array([50_000.0, 5_000.0]), np.array([20_000.0, 50_000.0])
    wind = shear_wind((cells, cells), 60_000.0 / (cells - 1), shear)
    route = planner_route(wind, start, goal)
    optimum = zermelo_shear(start, goal, shear, AIRSPEED).time_s
    assert shear_polyline_time_s(route, shear, AIRSPEED) > optimum * 1.01  # the shortcut alone is off by > 1 %
    refined = refine_route(wind, AIRSPEED, route)
    assert shear_polyline_time_s(refined.points_m, shear, AIRSPEED) == pytest.approx(optimum, rel=1e-4)
    np.testing.assert_array_equal(refined.points_m[[0, -1]], [start, goal])


def wall_case():
    h = 250.0
    rows, cols = 41, 81
    wind = WindField(np.full((rows, cols), 3.0), np.full((rows, cols), -2.0), cell_size_m=h)
    blocked = np.zeros((rows, cols), bool)
    blocked[:29, 40] = True  # a wall at x = 10 km from the south edge to y = 7.125 km
    start, goal = np.array([2000.0, 5000.0]), np.array([18000.0, 5000.0])
    route = np.array([start, [6000.0, 8500.0], [14000.0, 8500.0], goal])  # over the wall's end
    return wind, blocked, route


def naive_blocked_union(blocked, h):
    rows, cols = np.nonzero(blocked)
    return shapely.union_all(shapely.box((cols - 0.5) * h, (rows - 0.5) * h, (cols + 0.5) * h, (rows + 0.5) * h))


def test_wall_of_blocked_cells_is_never_crossed():
    wind, blocked, route = wall_case()
    wall = naive_blocked_union(blocked, wind.cell_size_m)
    assert not shapely.LineString(route).intersects(wall)
    # without the wall, refinement cuts straight through it
    free = refine_route(wind, AIRSPEED, route)
    assert shapely.LineString(free.points_m).intersects(wall)
    refined = refine_route(wind, AIRSPEED, route, blocked=blocked)
    assert refined.clear and refined.improved
    assert not shapely.LineString(refined.points_m).intersects(wall)
    assert refined.time_s < route_time_s(wind, AIRSPEED, route)
    np.testing.assert_array_equal(refined.points_m[[0, -1]], route[[0, -1]])


def test_no_fly_polygon_is_never_touched():
    wind, _, _ = wall_case()
    zone = shapely.Point(10_000.0, 5_000.0).buffer(2_000.0)
    start, goal = np.array([2000.0, 5000.0]), np.array([18000.0, 5000.0])
    route = np.array([start, [6000.0, 8000.0], [14000.0, 8000.0], goal])
    assert not shapely.LineString(route).intersects(zone)
    refined = refine_route(wind, AIRSPEED, route, obstacles=zone)
    assert refined.clear and refined.improved
    assert not shapely.LineString(refined.points_m).intersects(zone)
    assert refined.time_s < route_time_s(wind, AIRSPEED, route)


def test_blocked_geometry_is_the_union_of_the_cells_squares(rng):
    blocked = rng.random((40, 50)) < 0.35
    blocked[5:25, 10:30] = True  # a large block, merged across rows
    h = 100.0
    merged = blocked_geometry(blocked, h)
    naive = naive_blocked_union(blocked, h)
    assert merged.area == pytest.approx(blocked.sum() * h * h)
    assert merged.symmetric_difference(naive).area == pytest.approx(0.0, abs=1e-6)


def test_route_clear_counts_touching_an_obstacle():
    blocked = np.zeros((10, 10), bool)
    blocked[4, 4] = True
    geometry = obstacle_geometry(shear_wind((10, 10), 100.0, 0.0), blocked)
    assert route_clear([[0.0, 0.0], [900.0, 0.0]], geometry)
    assert not route_clear([[0.0, 350.0], [900.0, 350.0]], geometry)  # along the square's south side
    assert not route_clear([[0.0, 0.0], [900.0, 900.0]], geometry)  # through it
    assert route_clear([[0.0, 0.0], [900.0, 900.0]], None)


@pytest.mark.parametrize("trial", range(3))
def test_refined_route_is_never_slower_and_keeps_its_ends(rng, trial):
    wind = smooth_random_wind(rng, shape=(30, 30))
    route = random_route(rng, wind, 5)
    refined = refine_route(wind, AIRSPEED, route)
    before = route_time_s(wind, AIRSPEED, route)
    assert refined.initial_time_s == before
    assert refined.time_s <= before
    assert refined.time_s == route_time_s(wind, AIRSPEED, refined.points_m)
    np.testing.assert_array_equal(refined.points_m[[0, -1]], route[[0, -1]])
    again = refine_route(wind, AIRSPEED, route)
    np.testing.assert_array_equal(again.points_m, refined.points_m)  # deterministic


def test_an_optimal_route_is_returned_unchanged():
    wind = WindField(np.full((10, 10), 2.0), np.full((10, 10), 1.0), cell_size_m=500.0)
    route = np.array([[500.0, 500.0], [4000.0, 3000.0]])
    refined = refine_route(wind, AIRSPEED, route)
    assert not refined.improved
    np.testing.assert_array_equal(refined.points_m, route)


def test_a_route_the_penalty_fails_to_keep_clear_is_backed_off_toward_the_input(monkeypatch):
    # with no penalty at all the optimisation cuts through the wall; the exact check must catch it
    monkeypatch.setattr(refinement, "_PENALTY_STEPS", (0.0,))
    wind, blocked, route = wall_case()
    wall = naive_blocked_union(blocked, wind.cell_size_m)
    refined = refine_route(wind, AIRSPEED, route, blocked=blocked)
    assert refined.clear and refined.improved
    assert not shapely.LineString(refined.points_m).intersects(wall)
    assert refined.time_s < route_time_s(wind, AIRSPEED, route)


def test_input_that_touches_an_obstacle_is_never_made_slower():
    wind, blocked, _ = wall_case()
    # straight through the wall: not clear, and the refinement may not make it slower
    route = np.array([[2000.0, 5000.0], [10_000.0, 6_000.0], [18_000.0, 5000.0]])
    refined = refine_route(wind, AIRSPEED, route, blocked=blocked)
    assert refined.time_s <= route_time_s(wind, AIRSPEED, route)
    assert refined.clear == route_clear(refined.points_m, obstacle_geometry(wind, blocked))
