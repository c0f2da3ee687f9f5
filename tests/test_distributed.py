"""Dask batches give the serial answers, in input order."""

import numpy as np
import pytest

distributed = pytest.importorskip("distributed")

from windpath.errors import InvalidParameterError  # noqa: E402
from windpath.objectives.time import TimeObjective  # noqa: E402
from windpath.paths.walk import path_is_connected  # noqa: E402
from windpath.vehicle.model import Vehicle  # noqa: E402
from windpath.wind.scenarios import CASE3_ZETAS, get_scenario  # noqa: E402
from windpath.workflows.distributed import (  # noqa: E402
    PlanningProblem,
    ensemble_visit_counts,
    monte_carlo,
    perturbed_winds,
    plan_many,
    plan_problem,
)


@pytest.fixture(scope="module")
def client():
    """Two in-process workers: quick to start, the same task graph as a real cluster."""
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=False, dashboard_address=":0"
    ) as cluster, distributed.Client(cluster) as c:
        yield c


def _case3():
    scenario = get_scenario("paper-case3")
    return scenario, perturbed_winds(scenario.wind, CASE3_ZETAS[::4])


def test_ensemble_on_two_workers_equals_the_serial_loop(client):
    scenario, winds = _case3()
    serial_counts, serial_paths = ensemble_visit_counts(
        winds, Vehicle(), scenario.start, scenario.goal, scheduler="serial"
    )
    counts, paths = ensemble_visit_counts(winds, Vehicle(), scenario.start, scenario.goal, scheduler=client)
    assert np.array_equal(counts, serial_counts)
    assert all(np.array_equal(a.cells, b.cells) for a, b in zip(paths, serial_paths))


def test_time_objective_ensemble_on_two_workers_equals_the_serial_loop(client):
    scenario, winds = _case3()
    kwargs = dict(objective=TimeObjective(), method="policy_iteration")
    serial, _ = ensemble_visit_counts(winds, Vehicle(), scenario.start, scenario.goal, scheduler="serial", **kwargs)
    dask_counts, paths = ensemble_visit_counts(winds, Vehicle(), scenario.start, scenario.goal, scheduler=client, **kwargs)
    assert np.array_equal(serial, dask_counts) and all(p.reached for p in paths)


def test_visit_counts_count_each_member_once_per_cell():
    scenario, winds = _case3()
    counts, paths = ensemble_visit_counts(winds, Vehicle(), scenario.start, scenario.goal, scheduler="serial")
    assert counts[scenario.start] == len(winds) and counts[scenario.goal] == sum(p.reached for p in paths)
    assert counts.sum() == sum(len(np.unique(p.cells, axis=0)) for p in paths)
    assert all(path_is_connected(p.cells) for p in paths)


def test_plan_many_keeps_the_order_of_the_missions(client):
    scenario = get_scenario("paper-case1")
    goals = [(17, 16), (10, 18), (15, 5)]
    problems = [PlanningProblem(scenario.wind, Vehicle(), scenario.start, g, method="gauss_seidel") for g in goals]
    results = plan_many(problems, scheduler=client)
    assert [tuple(r.path.cells[-1]) for r in results] == goals
    for problem, result in zip(problems, results):
        assert result.start_value == plan_problem(problem).start_value


def test_plan_many_on_its_own_local_cluster_with_one_worker():
    scenario = get_scenario("paper-case1")
    problems = [PlanningProblem(scenario.wind, Vehicle(), scenario.start, scenario.goal)]
    (result,) = plan_many(problems, n_workers=1)
    assert np.array_equal(result.path.cells, plan_problem(problems[0]).path.cells)


def test_monte_carlo_runs_see_the_same_random_numbers_on_any_number_of_workers(client):
    draws_serial = monte_carlo(_draw, 5, seed=42, scheduler="serial")
    draws_dask = monte_carlo(_draw, 5, seed=42, scheduler=client)
    assert draws_serial == draws_dask
    assert len(set(draws_serial)) == 5  # independent streams


def _draw(rng):
    return float(rng.normal())


def test_bad_batches_are_reported():
    with pytest.raises(InvalidParameterError, match="not a PlanningProblem"):
        plan_many([object()], scheduler="serial")
    with pytest.raises(InvalidParameterError, match="ensemble is empty"):
        ensemble_visit_counts([], Vehicle(), (0, 0), (1, 1), scheduler="serial")
    with pytest.raises(InvalidParameterError, match="scheduler must be"):
        plan_many([], scheduler=3.5)
    scenario = get_scenario("paper-case1")
    with pytest.raises(InvalidParameterError, match="unknown objective 'warp'"):
        plan_problem(PlanningProblem(scenario.wind, Vehicle(), scenario.start, scenario.goal, objective="warp"))
    with pytest.raises(InvalidParameterError, match="no MDP builder"):
        plan_problem(PlanningProblem(scenario.wind, Vehicle(), scenario.start, scenario.goal, objective=3.5))
