"""The solver ``solve`` picks by itself: what it picks, that it equals value iteration and
pymdptoolbox, that the paper's paths do not move, and the thread count of the parallel kernels."""

import dataclasses
import warnings

import numba
import numpy as np
import pytest
import scipy.sparse as sp

from windpath.errors import InvalidParameterError
from windpath.mdp.grid import GridMDP, to_sparse
from windpath.objectives import (
    EnergyObjective,
    PaperObjective,
    TimeObjective,
    build_mdp,
    evaluate_policy,
)
from windpath.paths.walk import most_likely_path
from windpath.solvers import (
    BACKEND_CHOICES,
    METHOD_CHOICES,
    SolverChoice,
    choose_method,
    choose_threads,
    solve,
    value_iteration,
)
from windpath.solvers import threads as solver_threads
from windpath.solvers.kernels import q_values
from windpath.solvers.start import padded_values
from windpath.vehicle.model import PAPER_VEHICLE, Vehicle
from windpath.wind.field import WindField
from windpath.wind.scenarios import get_scenario
from windpath.workflows.paper import configure

TOL = 1e-7


def _random_wind(rng, shape=(22, 26)):
    return WindField.from_speed_direction(rng.uniform(2.0, 12.0, shape), rng.uniform(0.0, 360.0, shape))


def _mdp(kind, rng, shape=(22, 26), goal=(17, 20)):
    settings = {"paper": PaperObjective(), "time": TimeObjective(), "energy": EnergyObjective(n_airspeeds=3)}[kind]
    return build_mdp(_random_wind(rng, shape), Vehicle(), goal, settings)


def _expected_steps(mdp, policy):
    """(rows, cols) expected number of moves until the flight ends under ``policy`` (sparse solve)."""
    steps = dataclasses.replace(
        mdp, rewards=np.where(np.isfinite(mdp.rewards), -1.0, -np.inf), discount=1.0, goal_value=0.0, fail_value=0.0
    )
    return -evaluate_policy(steps, policy)


def _value_error_bound(mdp, solution):
    """How far values that stopped by the rule "no change above tolerance" may lie from the fixed point.

    γ < 1: the last sweep is a γ-contraction, so ‖V − V*‖ ≤ tol·γ/(1 − γ).  γ = 1: each of the
    expected moves until the flight ends can still be off by the last change, so ≤ tol·E[moves].
    """
    if mdp.discount < 1.0:
        return solution.tolerance * mdp.discount / (1.0 - mdp.discount)
    free = ~mdp.terminal_mask() & (solution.policy >= 0)
    return solution.tolerance * float(_expected_steps(mdp, solution.policy)[free].max())


def _same_values(mdp, a, b):
    bound = _value_error_bound(mdp, a) + _value_error_bound(mdp, b)
    np.testing.assert_allclose(a.values, b.values, rtol=0, atol=bound + 1e-9 * np.abs(b.values).max())


def _untied_cells(mdp, solution, margin):
    """Free cells whose best action beats the second best by more than ``margin`` (Q from the stencil)."""
    q = q_values(mdp.transitions, np.ascontiguousarray(mdp.rewards), padded_values(mdp, solution.values), mdp.discount)
    top2 = np.sort(q, axis=1)[:, -2:, :]
    gap = top2[:, 1, :] - top2[:, 0, :]
    return ~mdp.terminal_mask() & (solution.policy >= 0) & (gap > margin)


def _path_cells(mdp, solution, start):
    return np.asarray(most_likely_path(mdp, solution, start).cells).tolist()


@pytest.mark.parametrize("kind", ["paper", "time", "energy"])
def test_auto_equals_value_iteration_within_the_stopping_rule(rng, kind):
    mdp = _mdp(kind, rng)
    ref = value_iteration(mdp, tolerance=TOL, max_iter=200_000)
    auto = solve(mdp, tolerance=TOL)
    assert ref.converged and auto.converged and auto.residual <= TOL
    assert auto.method == choose_method(mdp).method
    _same_values(mdp, auto, ref)
    # where the best action wins clearly, both pick it
    clear = _untied_cells(mdp, ref, margin=1e-3)
    assert clear.sum() > 0.5 * (~mdp.terminal_mask()).sum()
    assert np.array_equal(auto.policy[clear], ref.policy[clear])


@pytest.mark.parametrize("kind", ["paper", "time", "energy"])
def test_auto_flies_value_iterations_most_likely_path(kind):
    sc = get_scenario("paper-case2").with_grid(40, 40)
    settings = {"paper": PaperObjective(), "time": TimeObjective(), "energy": EnergyObjective(n_airspeeds=3)}[kind]
    mdp = build_mdp(sc.wind, PAPER_VEHICLE, sc.goal, settings)
    ref = value_iteration(mdp, tolerance=TOL, max_iter=200_000)
    auto = solve(mdp, tolerance=TOL)
    path = most_likely_path(mdp, auto, sc.start)
    assert path.reached
    assert np.asarray(path.cells).tolist() == _path_cells(mdp, ref, sc.start)


@pytest.mark.parametrize("case", ["paper-case1", "paper-case2", "paper-case3"])
def test_paper_scenarios_keep_their_path_under_the_auto_solver(case):
    sc, vehicle, objective = configure(get_scenario(case))
    mdp = build_mdp(sc.wind, vehicle, sc.goal, objective)
    ref = value_iteration(mdp)  # what the paper reproduction solves with (default tolerance)
    auto = solve(mdp)
    assert auto.method == "policy_iteration" and auto.converged
    _same_values(mdp, auto, ref)
    assert _path_cells(mdp, auto, sc.start) == _path_cells(mdp, ref, sc.start)
    assert most_likely_path(mdp, auto, sc.start).reached


def test_auto_matches_pymdptoolbox_on_the_exported_paper_mdp(rng):
    mdptoolbox = pytest.importorskip("mdptoolbox.mdp")
    mdp = _mdp("paper", rng, shape=(12, 14), goal=(9, 10))
    auto = solve(mdp, tolerance=1e-9)
    matrix, rewards = to_sparse(mdp)
    n = mdp.n_states
    blocks = [sp.csr_matrix(matrix[a * n:(a + 1) * n]) for a in range(mdp.n_actions)]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ref = mdptoolbox.PolicyIteration(blocks, rewards.T, mdp.discount)
        ref.run()
        # its value iteration stopped by a span rule matching ours (threshold = tolerance)
        vi = mdptoolbox.ValueIteration(blocks, rewards.T, mdp.discount,
                                       epsilon=1e-9 * mdp.discount / (1 - mdp.discount), max_iter=100_000)
        vi.run()
    free = ~mdp.terminal_mask().ravel()
    # the export renormalises the float32 masses to sum to exactly 1: ~1e-7 relative
    np.testing.assert_allclose(auto.values.ravel()[free], np.array(ref.V)[free], rtol=1e-6, atol=1e-4)
    np.testing.assert_allclose(auto.values.ravel()[free], np.array(vi.V)[free], rtol=1e-6, atol=1e-4)
    assert np.array_equal(auto.policy.ravel()[free], np.array(ref.policy)[free])


@pytest.mark.parametrize("kind, start", [("time", "shortest_path"), ("energy", "shortest_path"), ("paper", "fail")])
def test_choose_method_picks_policy_iteration_with_the_documented_start(rng, kind, start):
    mdp = _mdp(kind, rng, shape=(8, 9), goal=(5, 6))
    choice = choose_method(mdp)
    assert isinstance(choice, SolverChoice)
    assert (choice.method, choice.backend, choice.kwargs["start"]) == ("policy_iteration", "numba", start)
    assert choice.kwargs["evaluation_sweeps"] > 0 and choice.kwargs["threads"] >= 1
    assert ("γ = 1" in choice.reason) == (mdp.discount == 1.0)
    sol = solve(mdp)
    assert (sol.method, sol.start, sol.backend) == ("policy_iteration", start, "numba")
    assert sol.converged and sol.threads >= 1


def test_choose_method_falls_back_to_value_iteration_without_a_dijkstra_bound(rng):
    t = rng.random((6, 3, 8, 7)).astype(np.float32)
    t /= t.sum(axis=2, keepdims=True)
    # γ = 1 with positive rewards: no shortest-path bound; the goal is worth enough to be reached
    mdp = GridMDP(t, rng.uniform(-1.0, 0.2, (6, 3, 7)), 1.0, (3, 3), 0.0, -50.0)
    choice = choose_method(mdp)
    assert choice.method == "value_iteration" and "positive" in choice.reason
    assert solve(mdp, max_iter=50).method == "value_iteration"


@pytest.mark.parametrize("backend", ["numpy", "jax"])
def test_a_backend_other_than_numba_runs_value_iteration(rng, backend):
    choice = choose_method(_mdp("time", rng, shape=(6, 7), goal=(3, 4)), backend)
    assert (choice.method, choice.backend, choice.kwargs["backend"]) == ("value_iteration", backend, backend)
    if backend == "numpy":
        sol = solve(_mdp("time", rng, shape=(6, 7), goal=(3, 4)), backend="numpy")
        assert (sol.method, sol.backend, sol.threads) == ("value_iteration", "numpy", 1)


def test_explicit_method_and_backend_override_the_choice(rng):
    mdp = _mdp("paper", rng, shape=(10, 11), goal=(6, 7))
    vi = solve(mdp, "value_iteration", "numpy")
    assert (vi.method, vi.backend) == ("value_iteration", "numpy")
    gs = solve(mdp, "gauss_seidel", start="zero", threads=1)
    assert (gs.method, gs.start, gs.threads) == ("gauss_seidel", "zero", 1)
    pi = solve(mdp, evaluation_sweeps=3, start="zero")  # auto, with the caller's keywords on top
    assert (pi.method, pi.start) == ("policy_iteration", "zero")
    assert pi.evaluation_sweeps <= 3 * pi.iterations


@pytest.mark.parametrize(
    "call, match",
    [
        (dict(method="sor"), r"unknown solver method 'sor'; choose one of: auto, value_iteration, gauss_seidel"),
        (dict(backend="cuda"), r"backend must be one of auto, numba, numpy, jax; got 'cuda'"),
        (dict(method="policy_iteration", backend="numpy"), r"numba backend only"),
        (dict(method="auto", evaluation_sweeps=2, backend="numpy"), r"value_iteration.*evaluation_sweeps"),
        (dict(threads=0), r"threads must be a positive integer"),
    ],
)
def test_bad_solver_names_and_settings_are_refused(rng, call, match):
    mdp = _mdp("time", rng, shape=(6, 7), goal=(3, 4))
    with pytest.raises(InvalidParameterError, match=match):
        solve(mdp, **call)


def test_the_choice_names_are_the_ones_solve_accepts():
    assert METHOD_CHOICES[0] == "auto" and BACKEND_CHOICES[0] == "auto"
    with pytest.raises(InvalidParameterError, match="unknown solver method"):
        SolverChoice("newton", "numba")
    with pytest.raises(InvalidParameterError, match="numba backend only"):
        SolverChoice("gauss_seidel", "jax")
    choice = SolverChoice("gauss_seidel", "numba", {"start": "zero"})
    with pytest.raises(TypeError):
        choice.kwargs["start"] = "fail"  # read-only


def test_threads_leave_out_the_cores_other_processes_keep_busy(monkeypatch):
    pool = numba.config.NUMBA_NUM_THREADS
    monkeypatch.setattr(solver_threads, "REUSE_S", 0.0)  # measure on every call
    monkeypatch.setattr(solver_threads, "available_cores", lambda: 8)
    for busy, expected in [(0.0, 8), (1.0, 7), (2.6, 5), (7.0, 1), (30.0, 1)]:
        monkeypatch.setattr(solver_threads, "busy_cores", lambda busy=busy: busy)
        assert choose_threads() == max(1, min(expected, pool))


def test_a_thread_count_is_reused_briefly_and_small_grids_get_one_thread(monkeypatch):
    monkeypatch.setattr(solver_threads, "_last", [])
    monkeypatch.setattr(solver_threads, "available_cores", lambda: 2)
    monkeypatch.setattr(solver_threads, "busy_cores", lambda: 0.0)
    first = choose_threads()
    monkeypatch.setattr(solver_threads, "busy_cores", lambda: 5.0)
    assert choose_threads() == first  # within REUSE_S of the measurement
    assert choose_threads(cells=solver_threads.PARALLEL_MIN_CELLS - 1) == 1


def test_busy_cores_count_other_processes_only(monkeypatch):
    # 3 runnable threads system-wide, 1 of them ours: 2 cores busy elsewhere
    monkeypatch.setattr(solver_threads, "_procs_running", lambda: 3)
    monkeypatch.setattr(solver_threads, "_own_running_threads", lambda: 1)
    assert solver_threads.busy_cores() == 2.0
    # without /proc the load average stands in
    monkeypatch.setattr(solver_threads, "_procs_running", lambda: None)
    monkeypatch.setattr(solver_threads.os, "getloadavg", lambda: (1.5, 0.0, 0.0))
    assert solver_threads.busy_cores() == 1.5
    assert 1 <= solver_threads.available_cores()


def test_the_solution_names_the_threads_it_ran_on_and_restores_numbas(rng):
    mdp = _mdp("paper", rng, shape=(8, 9), goal=(5, 6))
    before = numba.get_num_threads()
    sol = solve(mdp, "value_iteration", threads=1)
    assert sol.threads == 1 and numba.get_num_threads() == before
    with pytest.raises(InvalidParameterError, match="exceeds numba's thread pool"):
        solve(mdp, threads=numba.config.NUMBA_NUM_THREADS + 1)
