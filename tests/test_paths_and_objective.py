import numpy as np
import pytest

from windpath.objectives import PaperObjective, build_paper_mdp, paper_rewards
from windpath.paths.walk import most_likely_path, path_is_connected
from windpath.solvers import value_iteration
from windpath.vehicle.model import Vehicle
from windpath.wind.field import WindField
from windpath.workflows.paper import plan_paper


@pytest.mark.parametrize(
    "start, goal",
    [((2, 2), (2, 12)), ((2, 2), (12, 2)), ((2, 2), (12, 12)), ((12, 12), (2, 2)), ((2, 12), (12, 2))],
)
def test_still_air_gives_the_straight_path(start, goal):
    wind = WindField.uniform((15, 15), 0.0, 0.0)
    plan = plan_paper(wind, Vehicle(), start, goal)
    assert plan.path.reached
    n = max(abs(goal[0] - start[0]), abs(goal[1] - start[1]))
    expected = np.round(np.linspace(start, goal, n + 1)).astype(int)
    np.testing.assert_array_equal(plan.path.cells, expected)


def test_tailwind_start_has_higher_value_than_headwind_start():
    goal = (10, 10)
    tail = WindField.uniform((12, 12), 12.0, 45.0)  # blowing toward the goal from (2, 2)
    head = WindField.uniform((12, 12), 12.0, 225.0)
    v_tail = value_iteration(build_paper_mdp(tail, Vehicle(), goal)).values[2, 2]
    v_head = value_iteration(build_paper_mdp(head, Vehicle(), goal)).values[2, 2]
    assert v_tail > v_head


def test_reward_is_the_wind_component_toward_the_target_scaled_by_c_over_wmax():
    wind = WindField.uniform((5, 5), 10.0, 90.0)  # toward the east
    r = paper_rewards(wind, (2, 4), PaperObjective(reward_weight=30.0, max_wind_mps=15.0))
    assert r[2, 0] == pytest.approx(30 * 10 / 15)  # target due east: full tailwind
    assert r[4, 4] == pytest.approx(0.0, abs=1e-12)  # target due south: pure crosswind
    assert r[0, 2] == pytest.approx(30 * 10 / 15 * np.cos(np.radians(45)))


def test_a_policy_that_circles_is_reported_not_returned_as_a_path():
    # a tiny goal reward makes circling in the tailwind worth more than arriving (docs/paper.md)
    from windpath.wind.scenarios import get_scenario

    sc = get_scenario("paper-case1")
    plan = plan_paper(sc.wind, Vehicle(), sc.start, sc.goal, PaperObjective(goal_reward=50.0, discount=0.98))
    assert not plan.path.reached
    assert plan.path.reason == "policy cycles"


def test_most_likely_path_is_connected_and_ends_at_the_goal():
    from windpath.wind.scenarios import get_scenario

    sc = get_scenario("paper-case2")
    plan = plan_paper(sc.wind, Vehicle(), sc.start, sc.goal)
    assert plan.path.reached and path_is_connected(plan.path.cells)
    assert tuple(plan.path.cells[0]) == sc.start and tuple(plan.path.cells[-1]) == sc.goal


def test_a_path_blown_off_the_grid_is_a_failure():
    # a strong wind toward the west edge and a policy forced to follow it
    wind = WindField.uniform((6, 6), 0.0, 0.0)
    mdp = build_paper_mdp(wind, Vehicle(), (5, 5))
    sol = value_iteration(mdp)
    forced = type(sol)(**{**sol.__dict__, "policy": np.full((6, 6), 6)})  # always fly west
    path = most_likely_path(mdp, forced, (3, 2))
    assert not path.reached and path.reason == "left the grid"
