import numpy as np
import pytest

from windpath.errors import UnreachableGoalError
from windpath.paths.robust import robust_path, visit_counts
from windpath.paths.walk import GridPath, path_is_connected
from windpath.wind.scenarios import CASE3_ZETAS, get_scenario
from windpath.workflows.paper import run_case


def _path(cells):
    cells = np.array(cells)
    return GridPath(cells=cells, reached=True, reason="goal", actions=np.zeros(len(cells) - 1, int))


def test_visit_counts_count_each_reaching_path_once_per_cell():
    a = _path([(0, 0), (1, 1), (2, 2)])
    b = _path([(0, 0), (1, 0), (2, 1), (2, 2)])
    failed = GridPath(cells=np.array([(0, 0), (0, 1)]), reached=False, reason="left the grid", actions=np.zeros(1, int))
    counts = visit_counts((3, 3), [a, b, failed])
    assert counts[0, 0] == 2 and counts[1, 1] == 1 and counts[1, 0] == 1 and counts[0, 1] == 0


def test_robust_path_follows_the_most_visited_cells():
    paths = [_path([(0, 0), (1, 1), (2, 2), (3, 3)])] * 3 + [_path([(0, 0), (1, 0), (2, 1), (3, 2), (3, 3)])]
    robust = robust_path(visit_counts((4, 4), paths), (0, 0), (3, 3))
    np.testing.assert_array_equal(robust.cells, [(0, 0), (1, 1), (2, 2), (3, 3)])


def test_robust_path_is_connected_even_where_greedy_most_visited_walks_dead_end():
    # two disjoint popular branches: a greedy walk to the most visited neighbour would jump between them
    rng = np.random.default_rng(5)
    paths = []
    for _ in range(12):
        cells = [(0, 0)]
        while cells[-1] != (7, 7):
            r, c = cells[-1]
            step = [(1, 1), (1, 0), (0, 1)][rng.integers(3)]
            cells.append((min(r + step[0], 7), min(c + step[1], 7)))
            if cells[-1] == cells[-2]:
                cells.pop()
        paths.append(_path(cells))
    robust = robust_path(visit_counts((8, 8), paths), (0, 0), (7, 7))
    assert path_is_connected(robust.cells)
    assert tuple(robust.cells[0]) == (0, 0) and tuple(robust.cells[-1]) == (7, 7)
    counts = visit_counts((8, 8), paths)
    assert np.all(counts[robust.cells[:, 0], robust.cells[:, 1]] > 0)


def test_no_reaching_plan_means_no_robust_path():
    with pytest.raises(UnreachableGoalError):
        robust_path(np.zeros((3, 3), int), (0, 0), (2, 2))


def test_case3_plans_21_fields_and_builds_a_connected_robust_path():
    result = run_case(get_scenario("paper-case3"))
    assert len(result.robust.paths) == len(CASE3_ZETAS) == 21
    np.testing.assert_allclose(result.robust.zetas, np.arange(-10, 11) / 10)
    robust = result.robust.robust.cells
    assert path_is_connected(robust)
    assert tuple(robust[0]) == result.scenario.start and tuple(robust[-1]) == result.scenario.goal
    assert result.robust.visit_counts.max() <= result.robust.n_reached


def test_robust_path_ends_at_the_visited_arrival_cell_when_no_plan_reached_the_goal_cell():
    # three members arrive within the radius, each at another cell of the circle, none at its centre
    goal = (2, 8)
    paths = [_path([(2, c) for c in range(0, 7)]), _path([(2, c) for c in range(0, 6)] + [(1, 6)]),
             _path([(2, c) for c in range(0, 6)] + [(3, 6)])]
    counts = visit_counts((5, 10), paths)
    arrival = np.zeros((5, 10), bool)
    arrival[[1, 2, 3], 6] = True
    arrival[goal] = True
    with pytest.raises(UnreachableGoalError):
        robust_path(counts, (2, 0), goal)  # the centre alone: no plan went there
    robust = robust_path(counts, (2, 0), goal, arrival)
    assert tuple(robust.cells[-1]) == (2, 6)  # the arrival cell every member's path passes nearest
    assert path_is_connected(robust.cells) and robust.cells[0].tolist() == [2, 0]
