"""An arrival radius: the goal is every cell within a distance of the goal point, and the route
ends where it first comes that close (a ground station's acceptance radius)."""

from __future__ import annotations

import dataclasses
import json
import math
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cf_files import geographic, write
from exact_mdp import exact_optimum
from windpath.cli.main import main
from windpath.errors import InvalidParameterError
from windpath.mdp.grid import arrival_mask, to_sparse
from windpath.objectives import PaperObjective, TimeObjective, build_paper_mdp, build_time_mdp
from windpath.objectives.heading import build_heading_mdp, heading_most_likely_path, heading_value_iteration
from windpath.paths.arrival import clip_at_arrival, straight_to_arrival
from windpath.paths.walk import most_likely_path
from windpath.solvers import value_iteration
from windpath.solvers.shortest_path import shortest_path_costs
from windpath.vehicle.model import DEFAULT_ARRIVAL_RADIUS_M, Vehicle
from windpath.wind.field import WindField
from windpath.workflows.plan import PlanSettings, Problem, plan

AIRSPEED = 20.0


def _random_wind(shape=(6, 7), seed=7) -> WindField:
    rng = np.random.default_rng(seed)
    return WindField.from_speed_direction(rng.uniform(5, 15, shape), rng.uniform(0, 360, shape))


def _disc(shape, goal, radius_cells) -> np.ndarray:
    r, c = np.mgrid[: shape[0], : shape[1]]
    return np.hypot(r - goal[0], c - goal[1]) <= radius_cells


# ---- the MDP ---------------------------------------------------------------------------------


def test_arrival_cells_are_worth_the_goal_value_in_the_exact_optimum_and_in_pymdptoolbox():
    mdptoolbox = pytest.importorskip("mdptoolbox.mdp")
    wind, goal = _random_wind(), (3, 4)
    arrival = _disc(wind.shape, goal, 1.0)  # the goal and its four side neighbours
    mdp = build_paper_mdp(wind, Vehicle(), goal, PaperObjective(goal_reward=200.0, discount=0.9), arrival=arrival)
    assert mdp.arrival.sum() == 5 and mdp.arrival[goal]
    solution = value_iteration(mdp, tolerance=1e-11)
    free = ~mdp.terminal_mask()
    np.testing.assert_allclose(solution.values[free], exact_optimum(mdp)[0].reshape(mdp.shape)[free], atol=1e-8)
    assert np.all(solution.values[mdp.arrival] == mdp.goal_value)
    # the single-goal MDP's values are lower: the other four cells no longer arrive
    single = value_iteration(dataclasses.replace(mdp, arrival=None), tolerance=1e-11)
    assert np.all(solution.values[free] >= single.values[free] - 1e-9)
    assert np.any(solution.values[free] > single.values[free] + 1.0)

    matrix, rewards = to_sparse(mdp)
    n = mdp.n_states
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ref = mdptoolbox.PolicyIteration([matrix[a * n:(a + 1) * n] for a in range(mdp.n_actions)], rewards.T, mdp.discount)
        ref.run()
    np.testing.assert_allclose(np.array(ref.V)[free.ravel()], solution.values[free], rtol=1e-6, atol=1e-4)


def test_the_shortest_path_to_several_arrival_cells_is_the_least_over_each_of_them():
    wind, goal = _random_wind((9, 10), seed=3), (4, 6)
    arrival = _disc(wind.shape, goal, 1.5)
    mdp = build_time_mdp(wind, Vehicle(airspeed_mps=AIRSPEED), goal, TimeObjective(), arrival=arrival)
    each = [shortest_path_costs(dataclasses.replace(mdp, goal=tuple(cell), arrival=None)) for cell in np.argwhere(arrival)]
    np.testing.assert_allclose(shortest_path_costs(mdp), np.min(each, axis=0), rtol=1e-12)


def test_the_walk_stops_at_the_first_arrival_cell():
    wind = WindField(np.zeros((5, 12)), np.zeros((5, 12)), cell_size_m=100.0)
    goal = (2, 10)
    arrival = _disc(wind.shape, goal, 2.0)
    mdp = build_time_mdp(wind, Vehicle(airspeed_mps=AIRSPEED), goal, arrival=arrival)
    path = most_likely_path(mdp, value_iteration(mdp), (2, 1))
    assert path.reached and tuple(path.cells[-1]) == (2, 8)  # two cells short of the goal
    assert not mdp.arrival[tuple(path.cells[:-1].T)].any()


def test_with_free_turns_the_heading_mdp_arrives_where_the_cell_mdp_does():
    wind = WindField(np.full((7, 12), 3.0), np.full((7, 12), -1.0), cell_size_m=1000.0)
    goal = (3, 10)
    base = build_time_mdp(wind, Vehicle(airspeed_mps=AIRSPEED), goal, arrival=_disc(wind.shape, goal, 2.0))
    hmdp = build_heading_mdp(base, Vehicle(airspeed_mps=AIRSPEED, min_turn_radius_m=10.0), 1000.0, max_turn_deg=None)
    cell = value_iteration(base, tolerance=1e-10)
    heading = heading_value_iteration(hmdp, tolerance=1e-10)
    np.testing.assert_allclose(heading.values, np.broadcast_to(cell.values[:, None, :], heading.values.shape), rtol=1e-9)
    path = heading_most_likely_path(hmdp, heading, (3, 1))
    assert path.reached and base.arrival[tuple(path.cells[-1])] and tuple(path.cells[-1]) != goal


def test_an_arrival_mask_that_misses_the_goal_or_covers_an_obstacle_is_refused():
    wind = _random_wind()
    mdp = build_paper_mdp(wind, Vehicle(), (3, 4))
    off_goal = np.zeros(wind.shape, bool)
    off_goal[0, 0] = True
    with pytest.raises(InvalidParameterError, match="must include the goal cell"):
        dataclasses.replace(mdp, arrival=off_goal)
    blocked = np.zeros(wind.shape, bool)
    blocked[3, 5] = True
    assert not arrival_mask(wind.shape, (3, 4), _disc(wind.shape, (3, 4), 1.0), blocked)[3, 5]


# ---- where the route ends --------------------------------------------------------------------


def test_a_straight_line_ends_the_radius_short_of_the_goal():
    line = straight_to_arrival((0.0, 0.0), (3000.0, 4000.0), 500.0)
    np.testing.assert_allclose(line, [[0.0, 0.0], [2700.0, 3600.0]])
    np.testing.assert_array_equal(straight_to_arrival((0.0, 0.0), (3000.0, 4000.0), 0.0), [[0, 0], [3000, 4000]])


def test_a_route_that_passes_the_circle_early_is_clipped_at_its_first_entry():
    points = np.array([[0.0, 0.0], [1000.0, 0.0], [1000.0, 1000.0], [0.0, 1000.0]])
    clipped, legs = clip_at_arrival(points, (500.0, 100.0), 200.0)
    assert legs == 1  # the first leg passes 100 m from the goal
    np.testing.assert_allclose(clipped, [[0.0, 0.0], [500.0 - math.sqrt(200.0**2 - 100.0**2), 0.0]])


@settings(max_examples=200, deadline=None, derandomize=True)
@given(
    st.lists(st.tuples(st.floats(-5e3, 5e3), st.floats(-5e3, 5e3)), min_size=2, max_size=8),
    st.tuples(st.floats(-5e3, 5e3), st.floats(-5e3, 5e3)),
    st.floats(1.0, 3e3),
)
def test_a_clipped_route_is_a_prefix_that_ends_on_the_circle_or_never_comes_close(points, goal, radius):
    points = np.array(points)
    clipped, legs = clip_at_arrival(points, goal, radius)
    assert len(clipped) == legs + 1
    distance = np.hypot(*(clipped - np.asarray(goal)).T)
    if np.hypot(*(points[0] - np.asarray(goal))) <= radius:
        assert legs == 0
        return
    np.testing.assert_array_equal(clipped[:-1], points[: len(clipped) - 1])
    # no vertex before the end comes within the radius
    assert np.all(distance[:-1] > radius * (1 - 1e-12))
    if legs < len(points) - 1 or distance[-1] <= radius * (1 + 1e-9):
        assert distance[-1] == pytest.approx(radius, rel=1e-9, abs=1e-6)


def _uniform_problem(radius_m: float, wind_uv=(4.0, -3.0)) -> Problem:
    shape = (41, 61)
    wind = WindField(np.full(shape, wind_uv[0]), np.full(shape, wind_uv[1]), cell_size_m=250.0)
    return Problem(wind, Vehicle(airspeed_mps=AIRSPEED), (1_100.0, 2_300.0), (13_600.0, 8_900.0),
                   arrival_radius_m=radius_m)


def _time_to_circle_s(start, goal, wind_uv, airspeed, radius) -> float:
    """Least time from ``start`` to the circle of ``radius`` about ``goal`` in a uniform wind: the
    reachable disc (centre start + w·t, radius V·t) first touches it when |g − s − w·t| = V·t + R."""
    d, w = np.subtract(goal, start), np.asarray(wind_uv)
    # |d − w t|² = (V t + R)²  →  (w·w − V²) t² − 2 (d·w + V R) t + (d·d − R²) = 0
    a, b, c = w @ w - airspeed**2, -2.0 * (d @ w + airspeed * radius), d @ d - radius**2
    return float((-b - math.sqrt(b * b - 4 * a * c)) / (2 * a))


def test_a_plan_to_an_arrival_circle_in_uniform_wind_is_within_0_1_pct_of_the_analytic_optimum():
    radius = 1_500.0
    problem = _uniform_problem(radius)
    result = plan(problem, PlanSettings("time")).require_reached()
    end = result.route_m[-1]
    assert math.dist(end, problem.goal_m) == pytest.approx(radius, rel=1e-9)
    optimum = _time_to_circle_s(problem.start_m, problem.goal_m, (4.0, -3.0), AIRSPEED, radius)
    # the route ends where the grid path enters the circle, not slid along it to the best point
    assert optimum * (1 - 1e-9) <= result.time_s <= optimum * (1 + 1e-3)
    to_point = plan(dataclasses.replace(problem, arrival_radius_m=0.0), PlanSettings("time"))
    assert result.time_s < to_point.time_s - 0.9 * radius / (AIRSPEED + 5.0)
    # the straight line it is compared with stops at the circle too
    assert math.dist(result.straight_line_timing.points_m[-1], problem.goal_m) == pytest.approx(radius)


def test_a_start_within_the_arrival_radius_is_refused():
    with pytest.raises(InvalidParameterError, match="within the arrival radius"):
        _uniform_problem(15_000.0)
    with pytest.raises(InvalidParameterError, match="arrival_radius_m"):
        _uniform_problem(-1.0)


def test_a_glider_weaker_than_the_current_plans_to_its_arrival_circle_in_few_sweeps():
    # a band of 0.45 m/s southward current over the goal and a 0.35 m/s glider, which can cross
    # it only downstream: a single 50 m goal cell is often swept past (the policy's expected time
    # is dominated by the misses), a 150 m circle much less so
    shape = (60, 80)
    x = np.arange(shape[1]) * 50.0
    v = np.broadcast_to(np.where((x > 2000) & (x < 4000), -0.45, -0.1), shape)
    wind = WindField(np.zeros(shape), v, cell_size_m=50.0,
                     sigma_speed_mps=np.full(shape, 0.1), sigma_direction_deg=np.full(shape, 15.0))
    glider = Vehicle(airspeed_mps=0.35, kind="glider", name="glider")
    start, goal = (1_000.0, 2_500.0), (3_000.0, 600.0)
    to_cell = plan(Problem(wind, glider, start, goal), PlanSettings("time")).require_reached()
    to_circle = plan(Problem(wind, glider, start, goal, arrival_radius_m=150.0), PlanSettings("time")).require_reached()
    assert to_circle.solution.converged
    expected_s = [-p.solution.values[p.problem.start_cell] for p in (to_cell, to_circle)]
    assert expected_s[1] < 1.3 * to_circle.time_s  # the expected time is near the route's
    assert expected_s[0] > 3.0 * to_cell.time_s  # ... where a single cell's is not
    assert to_circle.solution.iterations < to_cell.solution.iterations
    assert to_circle.time_s < to_cell.time_s


# ---- missions --------------------------------------------------------------------------------

GLIDER_MISSION = """\
[wind]
file = "current.nc"
[vehicle]
preset = "slocum-glider"
[mission]
start = {{ lat = -27.50, lon = 153.30 }}
goal = {{ lat = -27.56, lon = 153.36 }}
{extra}
[planner]
objective = "time"
cell_size_m = 400.0
"""


def write_glider_mission(folder, extra: str = ""):
    """A glider mission in a gentle uniform current (0.1 m/s east, 0.1 m/s south)."""
    const = lambda value: lambda la, lo: np.full(la.shape, value)  # noqa: E731
    write(geographic(lat=np.arange(-28.0, -27.0, 0.1), lon=np.arange(153.0, 153.8, 0.1),
                     u_func=const(0.1), v_func=const(-0.1)), folder / "current.nc")
    path = folder / "glider.toml"
    path.write_text(GLIDER_MISSION.format(extra=extra))
    return path



def test_a_glider_mission_arrives_within_its_kinds_default_radius_and_says_so(tmp_path, run_cli):
    mission = write_glider_mission(tmp_path)
    code, _, err = run_cli("plan", mission, "--out", tmp_path / "out")
    assert code == 0, err
    report = json.loads((tmp_path / "out" / "report.json").read_text())
    assert report["arrival_radius_m"] == DEFAULT_ARRIVAL_RADIUS_M["glider"] == 100.0
    assert report["end_distance_to_goal_m"] == pytest.approx(100.0, abs=1e-6)
    assert "within 100 m" in (tmp_path / "out" / "report.md").read_text()
    html = (tmp_path / "out" / "map.html").read_text()
    assert "windpath-arrival" in html and "within 100 m of the goal" in html  # the circle is drawn


def test_a_missions_arrival_radius_is_read_and_checked(tmp_path, run_cli):
    mission = write_glider_mission(tmp_path, extra="arrival_radius_m = 400.0")
    code, _, err = run_cli("plan", mission, "--out", tmp_path / "out")
    assert code == 0, err
    report = json.loads((tmp_path / "out" / "report.json").read_text())
    assert report["end_distance_to_goal_m"] == pytest.approx(400.0, abs=1e-6)
    for bad in ("arrival_radius_m = -5.0", "arrival_radius_m = nan", 'arrival_radius_m = "far"',
                "arrival_radius_m = 20000.0"):  # the start lies about 9 km from the goal
        code, out, err = run_cli("plan", write_glider_mission(tmp_path, extra=bad), "--out", tmp_path / "bad")
        assert code == 2 and len(err.strip().splitlines()) == 1 and "arrival_radius_m" in err
        assert not (tmp_path / "bad").exists()


@settings(max_examples=15, deadline=None, derandomize=True, database=None)
@given(radius=st.one_of(st.just(0.0), st.floats(1.0, 9_000.0), st.floats(9_000.0, 1e6)))
def test_any_arrival_radius_plans_to_its_circle_or_is_one_line_refused(tmp_path_factory, radius):
    folder = tmp_path_factory.mktemp("radius")
    mission = write_glider_mission(folder, extra=f"arrival_radius_m = {radius!r}")
    code = main(["plan", str(mission), "--out", str(folder / "out")])
    if code == 2:  # the circle reaches the start
        assert not (folder / "out").exists()
        return
    assert code == 0
    report = json.loads((folder / "out" / "report.json").read_text())
    assert report["end_distance_to_goal_m"] == pytest.approx(radius, rel=1e-9, abs=1e-6)
    assert report["path_time_s"] <= report["grid_path_time_s"] * (1 + 1e-12)
