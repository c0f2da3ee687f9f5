"""The time objective against independent answers: geometry, Dijkstra, and a direct linear solve."""

import math

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.sparse.csgraph import dijkstra

from windpath.angles import N_DIRECTIONS, NEIGHBOUR_OFFSETS
from windpath.errors import InvalidParameterError, UnreachableGoalError
from windpath.mdp.legs import neighbour_leg_times
from windpath.mdp.transitions import heading_transitions
from windpath.objectives import TimeObjective, build_time_mdp, require_reachable
from windpath.objectives.cost_mdp import FAIL_COST_FACTOR
from windpath.paths.walk import most_likely_path
from windpath.solvers import value_iteration
from windpath.vehicle.model import Vehicle
from windpath.wind.field import WindField
from windpath.wind.scenarios import paper_case1_wind

H = 1000.0
V = 20.0


def test_zero_wind_time_is_octile_distance_over_airspeed():
    wind = WindField.uniform((7, 9), 0.0, 0.0, cell_size_m=H)
    goal = (5, 2)
    mdp = build_time_mdp(wind, Vehicle(airspeed_mps=V), goal)
    values = value_iteration(mdp, tolerance=1e-9).values
    r, c = np.mgrid[0:7, 0:9]
    dr, dc = np.abs(r - goal[0]), np.abs(c - goal[1])
    n_straight, n_diagonal = np.maximum(dr, dc) - np.minimum(dr, dc), np.minimum(dr, dc)
    octile = (n_straight * H + n_diagonal * H * math.sqrt(2)) / V
    # exactly the legs' sum, each leg's time as the MDP stores it (float32, 7 digits)
    legs = n_straight * float(np.float32(H / V)) + n_diagonal * float(np.float32(H * math.sqrt(2) / V))
    np.testing.assert_allclose(-values, legs, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(-values, octile, rtol=1e-7)


@pytest.mark.parametrize("action_model", ["track", "heading"])
def test_tailwind_beats_headwind(action_model):
    objective = TimeObjective(action_model=action_model, sigma_source="fixed", sigma_omega_deg=5.0)
    start, goal = (1, 3), (8, 3)
    times = {}
    for name, direction in (("tail", 0.0), ("head", 180.0)):
        wind = WindField.uniform((10, 7), 6.0, direction)
        mdp = build_time_mdp(wind, Vehicle(airspeed_mps=V), goal, objective)
        times[name] = -value_iteration(mdp).values[start]
    assert times["tail"] < times["head"]
    if action_model == "track":
        # straight north, 7 legs: the spread is symmetric, so the best policy holds the track
        assert times["tail"] == pytest.approx(7 * H / (V + 6.0), rel=0.02)


def test_zero_sigma_track_plan_equals_dijkstra_in_a_varying_wind():
    wind = paper_case1_wind((9, 11), 1000.0).with_sigma(0.0, 0.0)
    vehicle = Vehicle(airspeed_mps=16.0)  # slower than the strongest wind: some legs are unflyable
    goal = (7, 8)
    mdp = build_time_mdp(wind, vehicle, goal)
    assert set(np.unique(mdp.transitions)) <= {0.0, 1.0}  # deterministic
    values = value_iteration(mdp, tolerance=1e-9).values
    rows, cols = wind.shape
    legs = neighbour_leg_times(wind, vehicle.airspeed_mps)
    src, dst, w = [], [], []
    for r in range(rows):
        for c in range(cols):
            for k in range(N_DIRECTIONS):
                nr, nc = r + NEIGHBOUR_OFFSETS[k, 0], c + NEIGHBOUR_OFFSETS[k, 1]
                if 0 <= nr < rows and 0 <= nc < cols and np.isfinite(legs[r, k, c]):
                    src.append(nr * cols + nc)  # reversed graph: distances *to* the goal
                    dst.append(r * cols + c)
                    w.append(float(np.float32(legs[r, k, c])))  # as the MDP stores it
    graph = sp.csr_matrix((w, (src, dst)), shape=(rows * cols, rows * cols))
    dist = dijkstra(graph, indices=goal[0] * cols + goal[1]).reshape(rows, cols)
    reach = np.isfinite(dist)
    np.testing.assert_allclose(-values[reach], dist[reach], rtol=1e-10)
    assert np.all(values[~reach] == mdp.fail_value)


def _policy_linear_solve(mdp, policy):
    """Solve (I − P_π) v = c_π over the non-terminal cells, straight from the stencil."""
    rows, cols = mdp.shape
    idx = -np.ones((rows, cols), int)
    free = ~mdp.terminal_mask() & (policy >= 0)
    idx[free] = np.arange(free.sum())
    n = free.sum()
    a_mat, b = np.eye(n), np.zeros(n)
    for r, c in np.argwhere(free):
        i, a = idx[r, c], policy[r, c]
        b[i] = mdp.rewards[r, a, c]
        for k in range(N_DIRECTIONS):
            p = float(mdp.transitions[r, a, k, c])
            nr, nc = r + NEIGHBOUR_OFFSETS[k, 0], c + NEIGHBOUR_OFFSETS[k, 1]
            if not (0 <= nr < rows and 0 <= nc < cols) or mdp.blocked[nr, nc]:
                b[i] += mdp.discount * p * mdp.fail_value
            elif (nr, nc) == mdp.goal:
                b[i] += mdp.discount * p * mdp.goal_value
            elif idx[nr, nc] >= 0:
                a_mat[i, idx[nr, nc]] -= mdp.discount * p
            else:  # a cell without any action: worth the fail value
                b[i] += mdp.discount * p * mdp.fail_value
    v = np.full((rows, cols), np.nan)
    v[free] = np.linalg.solve(a_mat, b)
    return v


@pytest.mark.parametrize("action_model", ["track", "heading"])
def test_value_iteration_matches_linear_solve_of_its_policy(action_model):
    wind = paper_case1_wind((6, 7), 1000.0).with_sigma(2.0, 15.0)
    blocked = np.zeros(wind.shape, bool)
    blocked[2, 3] = True
    mdp = build_time_mdp(wind, Vehicle(airspeed_mps=V), (4, 5), TimeObjective(action_model=action_model), blocked)
    sol = value_iteration(mdp, tolerance=1e-10, max_iter=100_000)
    assert sol.converged
    v = _policy_linear_solve(mdp, sol.policy)
    free = np.isfinite(v)
    assert free.sum() > 30
    np.testing.assert_allclose(sol.values[free], v[free], rtol=1e-7)


@pytest.mark.parametrize("action_model", ["track", "heading"])
@pytest.mark.parametrize("airspeeds", [None, (14.0, 20.0, 26.0)])
def test_transitions_sum_to_one(action_model, airspeeds):
    wind = paper_case1_wind((8, 8), 1000.0)
    objective = TimeObjective(action_model=action_model, airspeeds_mps=airspeeds)
    mdp = build_time_mdp(wind, Vehicle(), (6, 6), objective)
    np.testing.assert_allclose(mdp.transitions.sum(axis=2), 1.0, atol=1e-6)
    assert mdp.n_actions == 8 * (1 if airspeeds is None else 3)
    assert np.all(mdp.rewards[np.isfinite(mdp.rewards)] < 0)


def test_heading_model_with_fixed_sigma_uses_the_papers_transitions():
    wind = WindField.uniform((6, 6), 5.0, 45.0)
    objective = TimeObjective(action_model="heading", sigma_source="fixed", sigma_omega_deg=20.0)
    mdp = build_time_mdp(wind, Vehicle(), (5, 5), objective)
    paper = heading_transitions(wind.u_mps, wind.v_mps, 20.0, math.radians(20.0))
    # every leg is flyable in a 5 m/s wind at 20 m/s, so no mass is dropped
    np.testing.assert_allclose(mdp.transitions, paper, atol=1e-6)


def test_unflyable_intended_leg_is_not_offered():
    wind = WindField.uniform((5, 5), 25.0, 180.0)  # 25 m/s toward the south, airspeed 20
    mdp = build_time_mdp(wind, Vehicle(airspeed_mps=V), (0, 2))
    assert np.all(np.isinf(mdp.rewards[:, 0, :]))  # north is never offered
    assert np.all(np.isfinite(mdp.rewards[1:, 4, 1:4]))  # south is
    # (1, 0) cannot reach (0, 2): east is unflyable, and south-east lands on (0, 1), a dead end
    assert np.all(np.isinf(mdp.rewards[1, :, 0]))


def test_goal_upwind_of_everything_raises_naming_cells():
    wind = WindField.uniform((5, 5), 25.0, 180.0)
    with pytest.raises(UnreachableGoalError, match=r"no cell can reach the goal \[4, 2\].*cells \[\["):
        build_time_mdp(wind, Vehicle(airspeed_mps=V), (4, 2))


def test_start_that_cannot_reach_the_goal_raises_naming_cells():
    wind = WindField.uniform((6, 5), 25.0, 180.0)
    mdp = build_time_mdp(wind, Vehicle(airspeed_mps=V), (3, 2))  # reachable only from the north
    assert require_reachable(mdp, (5, 2)) == (5, 2)
    with pytest.raises(UnreachableGoalError, match=r"start \[0, 2\].*cells such as \[\["):
        require_reachable(mdp, (0, 2))
    sol = value_iteration(mdp)
    assert sol.values[0, 2] == mdp.fail_value  # no silent path: the cell has no action
    assert not most_likely_path(mdp, sol, (0, 2)).reached


@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"action_model": "drift"}, "action_model"),
        ({"sigma_source": "guess"}, "sigma_source"),
        ({"sigma_omega_deg": 0.0}, "sigma_omega_deg"),
        ({"fail_cost_s": -1.0}, "fail_cost_s"),
        ({"discount": 0.0}, "discount"),
        ({"airspeeds_mps": (20.0, -3.0)}, "airspeeds_mps"),
    ],
)
def test_bad_settings_name_the_parameter(kwargs, name):
    with pytest.raises(InvalidParameterError, match=name):
        TimeObjective(**kwargs)


@pytest.mark.parametrize("action_model", ["track", "heading"])
def test_evaluate_policy_gives_the_optimal_values_for_the_optimal_policy(action_model):
    from windpath.objectives import evaluate_policy

    wind = paper_case1_wind((7, 8), 1000.0)
    blocked = np.zeros(wind.shape, bool)
    blocked[3, 4] = True
    mdp = build_time_mdp(wind, Vehicle(), (5, 6), TimeObjective(action_model=action_model), blocked)
    sol = value_iteration(mdp, tolerance=1e-10, max_iter=100_000)
    np.testing.assert_allclose(evaluate_policy(mdp, sol.policy), sol.values, rtol=1e-7)
    np.testing.assert_allclose(
        evaluate_policy(mdp, sol.policy)[~np.isnan(_policy_linear_solve(mdp, sol.policy))],
        _policy_linear_solve(mdp, sol.policy)[~np.isnan(_policy_linear_solve(mdp, sol.policy))],
        rtol=1e-9,
    )
    # any other policy is no better anywhere
    worse = sol.policy.copy()
    worse[worse >= 0] = (worse[worse >= 0] + 1) % 8
    assert np.all(evaluate_policy(mdp, worse) <= sol.values + 1e-6)


def test_a_policy_that_circles_forever_is_refused():
    from windpath.objectives import evaluate_policy

    wind = WindField.uniform((4, 4), 0.0, 0.0)
    mdp = build_time_mdp(wind, Vehicle(), (3, 3))
    policy = np.full((4, 4), -1)
    policy[0, 0], policy[0, 1] = 2, 6  # east then west: a loop with no way out
    with pytest.raises(InvalidParameterError, match="never ends"):
        evaluate_policy(mdp, policy)


def test_default_fail_cost_follows_the_still_air_leg_not_the_slowest_leg_in_the_wind():
    # a current that almost outruns the vehicle makes some legs last for days; the fail cost must
    # not grow with them (it bounds every value: see GridMDP.value_floor)
    calm = WindField.uniform((9, 11), 0.0, 90.0, sigma_speed_mps=0.1, sigma_direction_deg=5.0)
    strong = WindField.uniform((9, 11), 19.99, 90.0, sigma_speed_mps=0.1, sigma_direction_deg=5.0)
    vehicle = Vehicle(airspeed_mps=20.0)
    fails = [build_time_mdp(w, vehicle, (4, 5)).fail_value for w in (calm, strong)]
    expected = -FAIL_COST_FACTOR * 9 * 11 * math.sqrt(2.0) * calm.cell_size_m / 20.0
    assert fails == [pytest.approx(expected), pytest.approx(expected)]
    assert build_time_mdp(strong, vehicle, (4, 5)).value_floor == pytest.approx(expected)
