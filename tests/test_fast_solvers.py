"""The fast solvers against plain value iteration, exact solutions and an independent Dijkstra."""

import dataclasses
import importlib

import numba
import numpy as np
import pytest
import scipy.sparse as sp
from scipy.sparse.csgraph import dijkstra

from windpath.angles import NEIGHBOUR_OFFSETS
from windpath.errors import InvalidParameterError
from windpath.mdp.grid import GridMDP, to_sparse
from windpath.mdp.time_slices import slice_mdp, track_slice
from windpath.objectives import PaperObjective, build_paper_mdp
from windpath.solvers import (
    METHODS,
    gauss_seidel,
    policy_iteration,
    shortest_path_costs,
    shortest_path_values,
    solve,
    value_iteration,
)
from windpath.solvers.backends import jax_available
from windpath.solvers.backends.numpy_backend import q_values as numpy_q_values
from windpath.solvers.kernels import (
    PARALLEL_MIN_CELLS,
    SWEEP_BLOCKS,
    _bellman_sweep_parallel,
    _bellman_sweep_serial,
    bellman_sweep,
    evaluation_sweep,
    gauss_seidel_sweep,
    greedy_policy,
    indexed_evaluation_sweep,
    policy_stencil,
    q_values,
    stream_sum,
    sweep_blocks,
)
from windpath.solvers.result import _interior_in_place
from windpath.solvers.shortest_path import relaxation_values
from windpath.solvers.start import initial_values, padded_values
from windpath.vehicle.model import Vehicle
from windpath.wind.scenarios import paper_case1_wind, paper_case2_wind


def _time_mdp(shape=(24, 30), spread=0.1, goal=(18, 25), case=2):
    """A γ = 1 expected-time MDP (values = −seconds) on the Case-1/2 field, track model with spread."""
    wind = (paper_case2_wind if case == 2 else paper_case1_wind)(shape)
    return slice_mdp(*track_slice(wind, 20.0, spread), goal, fail_value=-1e5)


def _random_mdp(rng, rows=7, cols=9, n_actions=5):
    from windpath.mdp.grid import GridMDP

    t = rng.random((rows, n_actions, 8, cols)).astype(np.float32)
    t /= t.sum(axis=2, keepdims=True)
    r = -rng.random((rows, n_actions, cols))
    r[rng.random(r.shape) < 0.2] = -np.inf  # some actions not available
    return GridMDP(t, r, 0.9, (3, 4), 5.0, -20.0)


@pytest.mark.parametrize("shape", [(7, 9), (130, 131)])  # one thread, and the parallel kernel
def test_fused_sweep_matches_the_numpy_q_array_reference(rng, shape):
    assert (shape[0] * shape[1] >= PARALLEL_MIN_CELLS) == (shape == (130, 131))
    mdp = _random_mdp(rng, *shape)
    vpad = padded_values(mdp, rng.normal(size=mdp.shape) * 10)
    q = numpy_q_values(mdp.transitions, mdp.rewards, vpad, mdp.discount)
    np.testing.assert_allclose(q_values(mdp.transitions, mdp.rewards, vpad, mdp.discount), q, rtol=1e-12, atol=1e-12)
    out = vpad.copy()
    policy = np.zeros(mdp.shape, np.int64)
    fixed = mdp.terminal_mask()
    bellman_sweep(mdp.transitions, mdp.rewards, vpad, mdp.discount, fixed, mdp.fail_value, out, policy)
    best = np.where(np.isfinite(q.max(axis=1)), q.max(axis=1), mdp.fail_value)
    free = ~fixed
    np.testing.assert_allclose(out[1:-1, 1:-1][free], best[free], rtol=1e-12)
    expected_policy = np.where(np.isfinite(q.max(axis=1)), q.argmax(axis=1), -1)
    assert np.array_equal(policy[free], expected_policy[free])


@pytest.mark.parametrize("shape", [(7, 9), (130, 131)])  # one thread, and the parallel kernel
def test_greedy_policy_is_the_policy_of_a_bellman_sweep(rng, shape):
    mdp = _random_mdp(rng, *shape)
    vpad = padded_values(mdp, rng.normal(size=mdp.shape))
    fixed = mdp.terminal_mask()
    want = np.zeros(mdp.shape, np.int64)
    bellman_sweep(mdp.transitions, mdp.rewards, vpad, mdp.discount, fixed, mdp.fail_value, vpad.copy(), want)
    got = np.zeros(mdp.shape, np.int64)
    greedy_policy(mdp.transitions, mdp.rewards, vpad, mdp.discount, fixed, got)
    assert np.array_equal(got, want) and (got == -1).any() and (got >= 0).any()


@pytest.mark.parametrize("shape", [(1, 1), (2, 3), (5, 1), (300, 2), (64, 65)])
def test_solution_values_moved_to_the_front_of_the_padded_frame_are_its_interior(rng, shape):
    vpad = rng.normal(size=(shape[0] + 2, shape[1] + 2))
    want = vpad[1:-1, 1:-1].copy()
    got = _interior_in_place(vpad)
    assert got.flags.c_contiguous and np.shares_memory(got, vpad) and np.array_equal(got, want)


def _corridor(cols=12):
    """Two rows; every cell moves east deterministically at cost 1; the goal at the east end of row 0."""
    from windpath.mdp.grid import GridMDP

    t = np.zeros((2, 1, 8, cols), np.float32)
    t[:, 0, 2, :] = 1.0
    return GridMDP(t, -np.ones((2, 1, cols)), 1.0, (0, cols - 1), 0.0, -1000.0)


def test_parallel_and_single_thread_sweeps_agree_bit_for_bit(rng):
    mdp = _random_mdp(rng, 40, 50)
    vpad = padded_values(mdp, rng.normal(size=mdp.shape))
    outs = []
    for kernel in (_bellman_sweep_parallel, _bellman_sweep_serial):
        out, policy = vpad.copy(), np.zeros(mdp.shape, np.int64)
        res = kernel(mdp.transitions, mdp.rewards, vpad, mdp.discount, mdp.terminal_mask(), mdp.fail_value, mdp.value_floor, out, policy)
        outs.append((out, policy, res))
    assert np.array_equal(outs[0][0], outs[1][0]) and np.array_equal(outs[0][1], outs[1][1])
    assert outs[0][2] == outs[1][2]


def test_one_in_place_sweep_against_the_flow_carries_the_goal_value_across_the_grid():
    mdp = _corridor()
    vpad = padded_values(mdp, initial_values(mdp, np.full(mdp.shape, -1000.0)))
    policy = np.zeros(mdp.shape, np.int64)
    gauss_seidel_sweep(mdp.transitions, mdp.rewards, vpad, 1.0, mdp.terminal_mask(), mdp.fail_value, 1, -1, policy)
    # east to west: one sweep gives the exact distances on the goal's row
    np.testing.assert_array_equal(vpad[1, 1:-1], -(mdp.shape[1] - 1 - np.arange(mdp.shape[1])))
    # west to east (with the flow, against the information): one cell per sweep, as in Jacobi sweeps
    vpad = padded_values(mdp, initial_values(mdp, np.full(mdp.shape, -1000.0)))
    gauss_seidel_sweep(mdp.transitions, mdp.rewards, vpad, 1.0, mdp.terminal_mask(), mdp.fail_value, 1, 1, policy)
    assert vpad[1, -3] == -1.0 and vpad[1, -4] < -100


@pytest.mark.parametrize("method", ["gauss_seidel", "policy_iteration"])
def test_fast_methods_reach_value_iterations_answer_on_the_paper_objective(method):
    mdp = build_paper_mdp(paper_case2_wind((30, 30)), Vehicle(), (25, 24), PaperObjective())
    ref = value_iteration(mdp, tolerance=1e-10)
    sol = solve(mdp, method, tolerance=1e-10)
    assert sol.converged and sol.method == method
    np.testing.assert_allclose(sol.values, ref.values, atol=1e-7)
    assert np.array_equal(sol.policy, ref.policy)


@pytest.mark.parametrize("method", ["gauss_seidel", "policy_iteration"])
def test_fast_methods_reach_value_iterations_answer_on_expected_time(method):
    mdp = _time_mdp()
    ref = value_iteration(mdp, tolerance=1e-9, max_iter=100_000)
    sol = solve(mdp, method, tolerance=1e-9)
    assert ref.converged and sol.converged
    # γ = 1: both stop within the tolerance of a sweep, far closer than a millisecond of flight time
    np.testing.assert_allclose(sol.values, ref.values, atol=1e-5)
    free = ~mdp.terminal_mask() & (ref.policy >= 0)
    assert np.mean(sol.policy[free] == ref.policy[free]) > 0.99  # ties may break differently


def _exact_policy_iteration(mdp, policy):
    """Exact policy iteration on the sparse export (linear solves), started from a proper policy."""
    p, r = to_sparse(mdp)
    n_actions, n = r.shape
    free = ~mdp.terminal_mask().ravel()
    pol = np.where(policy.ravel() >= 0, policy.ravel(), 0)
    p_blocks = [p[a * n : (a + 1) * n] for a in range(n_actions)]
    for _ in range(50):
        p_pi = sp.vstack([p_blocks[pol[s]][s] for s in range(n)]).tocsr()
        r_pi = r[pol, np.arange(n)]
        a_mat = (sp.eye(n) - mdp.discount * p_pi)[free][:, free]
        v = np.zeros(n)
        v[free] = sp.linalg.spsolve(a_mat.tocsc(), r_pi[free])
        q = np.stack([r[a] + mdp.discount * (p_blocks[a] @ v) for a in range(n_actions)])
        new = np.where(free, q.argmax(axis=0), pol)
        if np.array_equal(new, pol):
            return v.reshape(mdp.shape)
        pol = new
    raise AssertionError("exact policy iteration did not stabilise")


def test_gauss_seidel_equals_exact_policy_iteration_on_a_stochastic_time_mdp():
    mdp = _time_mdp(shape=(10, 12), goal=(7, 9), spread=0.2)
    sol = gauss_seidel(mdp, tolerance=1e-11)
    exact = _exact_policy_iteration(mdp, sol.policy)
    free = ~mdp.terminal_mask()
    np.testing.assert_allclose(sol.values[free], exact[free], atol=1e-6)


def test_alternating_sweeps_need_far_fewer_sweeps_than_the_grid_is_wide():
    mdp = _time_mdp(shape=(80, 80), goal=(68, 68))
    vi = value_iteration(mdp, tolerance=1e-6, max_iter=100_000)
    gs_optimistic = gauss_seidel(mdp, tolerance=1e-6, start="zero")
    gs = gauss_seidel(mdp, tolerance=1e-6, start="fail")
    gs_sp = gauss_seidel(mdp, tolerance=1e-6)
    mpi = policy_iteration(mdp, tolerance=1e-6)
    assert vi.iterations > 80  # plain value iteration: more sweeps than the grid is wide
    # an optimistic start (0 for a cost) is worn down one leg per sweep, as in Jacobi sweeps
    assert gs.iterations < gs_optimistic.iterations / 2
    assert gs.iterations < vi.iterations / 2 and gs_sp.iterations <= gs.iterations
    assert mpi.iterations < vi.iterations / 5
    for sol in (gs, gs_sp, mpi):
        np.testing.assert_allclose(sol.values, vi.values, atol=1e-4)


def _deterministic_time_mdp():
    return _time_mdp(shape=(15, 17), goal=(11, 12), spread=0.0)


def test_dijkstra_start_equals_scipy_on_the_deterministic_relaxation():
    mdp = _deterministic_time_mdp()
    rows, cols = mdp.shape
    # independent graph: edge s -> neighbour a with cost −r(s, a) (deterministic: mass 1 on neighbour a)
    src, dst, w = [], [], []
    for r in range(rows):
        for c in range(cols):
            for a in range(8):
                cost = -mdp.rewards[r, a, c]
                nr, nc = r + NEIGHBOUR_OFFSETS[a, 0], c + NEIGHBOUR_OFFSETS[a, 1]
                if np.isfinite(cost) and 0 <= nr < rows and 0 <= nc < cols:
                    src.append(r * cols + c)
                    dst.append(nr * cols + nc)
                    w.append(cost)
    graph = sp.csr_matrix((w, (src, dst)), shape=(rows * cols, rows * cols))
    goal = mdp.goal[0] * cols + mdp.goal[1]
    expected = dijkstra(graph.T.tocsr(), indices=goal).reshape(rows, cols)
    np.testing.assert_allclose(shortest_path_costs(mdp), expected, rtol=1e-12)


def test_on_deterministic_transitions_the_shortest_path_start_is_already_optimal():
    mdp = _deterministic_time_mdp()
    sol = gauss_seidel(mdp, tolerance=1e-9)
    assert sol.iterations == 1  # the first sweep changes nothing: Dijkstra solved the MDP
    np.testing.assert_allclose(sol.values, shortest_path_values(mdp), atol=1e-9)


def test_shortest_path_start_refuses_a_discounted_reward_objective():
    mdp = build_paper_mdp(paper_case1_wind(), Vehicle(), (17, 16))
    with pytest.raises(InvalidParameterError, match="cost objective"):
        gauss_seidel(mdp, start="shortest_path")
    assert gauss_seidel(mdp).converged  # "auto" falls back to a zero start


def test_policy_iteration_counts_its_cheap_evaluation_sweeps():
    mdp = _time_mdp(shape=(20, 20), goal=(15, 15))
    sol = policy_iteration(mdp, tolerance=1e-8, start="zero", evaluation_sweeps=6)
    assert sol.evaluation_sweeps > 0
    assert sol.evaluation_sweeps <= 6 * sol.iterations
    vi_like = policy_iteration(mdp, tolerance=1e-8, start="zero", evaluation_sweeps=0, max_iter=100_000)
    assert vi_like.evaluation_sweeps == 0 and vi_like.iterations > sol.iterations


def test_solve_names_the_methods_and_rejects_unknown_ones():
    mdp = _time_mdp(shape=(8, 8), goal=(5, 5))
    assert set(METHODS) >= {"value_iteration", "gauss_seidel", "policy_iteration"}
    with pytest.raises(InvalidParameterError, match="unknown solver method 'sor'.*gauss_seidel"):
        solve(mdp, "sor")
    with pytest.raises(InvalidParameterError, match="gauss_seidel"):
        solve(mdp, "gauss_seidel", backend="jax")  # not a keyword of that solver
    with pytest.raises(InvalidParameterError, match="start must be one of"):
        solve(mdp, "gauss_seidel", start="random")
    with pytest.raises(InvalidParameterError, match="backend must be one of"):
        solve(mdp, backend="cuda")


def test_numpy_backend_gives_the_numba_answer():
    mdp = _time_mdp(shape=(12, 14), goal=(8, 9))
    a = value_iteration(mdp, tolerance=1e-9, max_iter=50_000)
    b = value_iteration(mdp, tolerance=1e-9, max_iter=50_000, backend="numpy")
    assert a.iterations == b.iterations and b.backend == "numpy"
    np.testing.assert_allclose(a.values, b.values, rtol=1e-12, atol=1e-9)
    assert np.array_equal(a.policy, b.policy)


@pytest.mark.skipif(not jax_available(), reason="JAX is not installed (optional extra windpath[jax])")
def test_jax_backend_gives_the_numba_answer():
    mdp = build_paper_mdp(paper_case2_wind((16, 18)), Vehicle(), (12, 14))
    a = value_iteration(mdp, tolerance=1e-9)
    b = value_iteration(mdp, tolerance=1e-9, backend="jax")
    assert a.iterations == b.iterations and b.backend == "jax"
    np.testing.assert_allclose(a.values, b.values, rtol=1e-12, atol=1e-9)
    assert np.array_equal(a.policy, b.policy)


def test_stream_sum_reads_the_whole_array(rng):
    x = rng.random(100_003).astype(np.float32)
    assert stream_sum(x) == pytest.approx(float(x.astype(np.float64).sum()), rel=1e-5)


@pytest.mark.parametrize("method", ["gauss_seidel", "policy_iteration"])
def test_fast_methods_reach_value_iterations_answer_on_the_time_objective(method):
    from windpath.objectives.time import build_time_mdp

    mdp = build_time_mdp(paper_case2_wind((20, 26)), Vehicle(), (16, 21))
    ref = value_iteration(mdp, tolerance=1e-9, max_iter=100_000)
    sol = solve(mdp, method, tolerance=1e-9)
    assert ref.converged and sol.converged and sol.iterations < ref.iterations
    np.testing.assert_allclose(sol.values, ref.values, atol=1e-5)


@pytest.mark.parametrize("row_step, col_step", [(1, 1), (-1, -1), (1, -1), (-1, 1)])
def test_evaluation_sweep_is_the_in_place_sweep_of_the_one_action_stencil(rng, row_step, col_step):
    mdp = _random_mdp(rng, 9, 11, n_actions=1)  # some cells have no action (reward −inf)
    start = padded_values(mdp, rng.normal(size=mdp.shape) * 10)
    fixed = mdp.terminal_mask()
    ref = start.copy()
    res_ref = gauss_seidel_sweep(mdp.transitions, mdp.rewards, ref, mdp.discount, fixed, mdp.fail_value,
                                 row_step, col_step, np.zeros(mdp.shape, np.int64))
    out = start.copy()
    res = evaluation_sweep(mdp.transitions, mdp.rewards, out, mdp.discount, fixed, mdp.fail_value, row_step, col_step)
    np.testing.assert_allclose(out, ref, rtol=1e-13, atol=1e-12)
    assert res == pytest.approx(res_ref, rel=1e-12)
    assert np.all(out[1:-1, 1:-1][~np.isfinite(mdp.rewards[:, 0]) & ~fixed] == mdp.fail_value)


@pytest.mark.parametrize("row_step, col_step", [(1, 1), (-1, -1), (1, -1), (-1, 1)])
def test_indexed_evaluation_sweep_equals_the_sweep_of_the_gathered_stencil_bit_for_bit(rng, row_step, col_step):
    mdp = _random_mdp(rng, 140, 130, n_actions=5)  # large enough for the two row blocks
    policy = rng.integers(-1, mdp.n_actions, size=mdp.shape)
    policy[:, 40:90] = 2  # long runs of one action, as a greedy policy has, and short ones
    rows, _, _, cols = mdp.transitions.shape
    p_policy, r_policy = np.empty((rows, 1, 8, cols), np.float32), np.empty((rows, 1, cols))
    policy_stencil(mdp.transitions, mdp.rewards, policy, p_policy, r_policy)
    start = padded_values(mdp, rng.normal(size=mdp.shape) * 10)
    fixed = mdp.terminal_mask()
    gathered, indexed = start.copy(), start.copy()
    for _ in range(3):
        want = evaluation_sweep(p_policy, r_policy, gathered, mdp.discount, fixed, mdp.fail_value, row_step, col_step)
        got = indexed_evaluation_sweep(mdp.transitions, mdp.rewards, policy, indexed, mdp.discount, fixed,
                                       mdp.fail_value, row_step, col_step)
        assert got == want
    assert np.array_equal(indexed, gathered) and not np.array_equal(indexed, start)


def test_policy_iteration_without_the_gathered_stencil_gives_the_same_answer(monkeypatch):
    pi = importlib.import_module("windpath.solvers.policy_iteration")  # the package exports the function by that name
    mdp = _time_mdp(shape=(130, 140), goal=(100, 120), spread=0.15)
    gathered = policy_iteration(mdp, tolerance=1e-8)
    monkeypatch.setattr(pi, "GATHER_MAX_BYTES", 0)  # as on a grid too large to copy the stencil
    for improvement in ("gauss_seidel", "jacobi"):
        indexed = policy_iteration(mdp, tolerance=1e-8, improvement=improvement)
        assert indexed.converged
        if improvement == "gauss_seidel":
            assert np.array_equal(indexed.values, gathered.values) and np.array_equal(indexed.policy, gathered.policy)
            assert (indexed.iterations, indexed.evaluation_sweeps) == (gathered.iterations, gathered.evaluation_sweeps)
        np.testing.assert_allclose(indexed.values, gathered.values, atol=1e-5)


def _dijkstra_values(mdp):
    cost = shortest_path_costs(mdp)
    values = np.maximum(np.where(np.isfinite(cost), mdp.goal_value - cost, mdp.fail_value), mdp.fail_value)
    values[mdp.blocked] = mdp.fail_value
    return values


@pytest.mark.parametrize("spread", [0.0, 0.2])
def test_relaxation_sweeps_reach_dijkstras_values_around_obstacles(spread):
    mdp = _time_mdp(shape=(30, 34), goal=(24, 27), spread=spread)
    blocked = np.zeros(mdp.shape, bool)
    blocked[5:25, 14:17] = True  # a wall between most of the grid and the goal
    blocked[10, 20] = True
    mdp = dataclasses.replace(mdp, blocked=blocked)
    values, converged = relaxation_values(mdp)
    assert converged
    np.testing.assert_allclose(values, _dijkstra_values(mdp), rtol=1e-12, atol=1e-9)
    # the start the solvers use is the same, and so is its fallback when the sweeps run out
    np.testing.assert_allclose(shortest_path_values(mdp), values, rtol=0, atol=0)
    np.testing.assert_allclose(shortest_path_values(mdp, max_sweeps=1), values, rtol=1e-12, atol=1e-9)
    assert not relaxation_values(mdp, max_sweeps=1)[1]


def test_relaxation_values_of_a_discounted_objective_satisfy_their_own_bellman_equation():
    mdp = build_paper_mdp(paper_case2_wind((20, 22)), Vehicle(), (15, 17), PaperObjective())
    values, converged = relaxation_values(mdp, max_sweeps=2000, tolerance=1e-10)
    assert converged
    # V(s) = max(fail, max over actions of r + γ V(most likely neighbour)), checked cell by cell
    vpad = padded_values(mdp, values)
    free = ~mdp.terminal_mask()
    for r, c in zip(*np.nonzero(free)):
        best = mdp.fail_value
        for a in range(mdp.n_actions):
            k = int(np.argmax(mdp.transitions[r, a, :, c]))
            dr, dc = NEIGHBOUR_OFFSETS[k]
            best = max(best, mdp.rewards[r, a, c] + mdp.discount * vpad[r + 1 + dr, c + 1 + dc])
        assert values[r, c] == pytest.approx(best, abs=1e-8)


def test_block_sweeps_give_the_same_answer_on_any_number_of_threads_and_value_iterations_fixed_point():
    mdp = _time_mdp(shape=(130, 140), goal=(100, 120), spread=0.15)
    assert len(sweep_blocks(*mdp.shape)) - 1 == SWEEP_BLOCKS > 1
    ref = value_iteration(mdp, tolerance=1e-8, max_iter=100_000)
    one = policy_iteration(mdp, tolerance=1e-8, threads=1)
    both = policy_iteration(mdp, tolerance=1e-8, threads=min(2, numba.config.NUMBA_NUM_THREADS))
    assert np.array_equal(one.values, both.values) and np.array_equal(one.policy, both.policy)
    assert (one.iterations, one.evaluation_sweeps) == (both.iterations, both.evaluation_sweeps)
    gs = gauss_seidel(mdp, tolerance=1e-8, start="fail", threads=1)
    for sol in (one, gs):
        assert sol.converged
        np.testing.assert_allclose(sol.values, ref.values, atol=1e-4)


def _bouncing_mdp(escape: float, floor: float) -> GridMDP:
    """1 x 3 cells: the goal in the east, two cells bouncing between each other (cost 1 s a leg)
    and reaching the goal with probability ``escape`` per leg from the middle one."""
    t = np.zeros((1, 8, 8, 3), np.float32)
    r = np.full((1, 8, 3), -np.inf)
    t[0, 2, 2, 0], r[0, 2, 0] = 1.0, -1.0  # west cell: east, into the middle
    t[0, 6, 2, 1], t[0, 6, 6, 1], r[0, 6, 1] = escape, 1.0 - escape, -1.0  # middle: mostly back west
    for a in range(8):
        if not np.isfinite(r[0, a, 0]):
            t[0, a, a, 0] = 1.0
        if not np.isfinite(r[0, a, 1]):
            t[0, a, a, 1] = 1.0
        t[0, a, a, 2] = 1.0
    return GridMDP(t, r, 1.0, (0, 2), 0.0, floor, objective="time", value_floor=floor if np.isfinite(floor) else -np.inf)


def test_value_floor_bounds_a_cost_that_only_a_rare_escape_ends():
    # the exact expected cost from the middle is 1 + (1 − ε)(1 + V) → V = (2 − ε)/ε ≈ 2e6 s: more than
    # failing (1000 s) is worth, so both cells are worth the floor; without it no stopping rule is met
    escape = float(np.float32(1e-6))
    unbounded = dataclasses.replace(_bouncing_mdp(escape, -1000.0), value_floor=-np.inf)
    assert not solve(unbounded, "value_iteration", tolerance=1e-6, max_iter=5000).converged
    mdp = _bouncing_mdp(escape, -1000.0)
    for method in ("value_iteration", "gauss_seidel", "policy_iteration"):
        solution = solve(mdp, method, tolerance=1e-6, max_iter=5000)
        assert solution.converged and solution.values[0, :2].tolist() == [-1000.0, -1000.0]
    # with a high floor the exact answer comes back: the floor only bounds, it never moves a cost above it
    easy = _bouncing_mdp(0.5, -1e6)
    exact = (2 - 0.5) / 0.5
    assert solve(easy, "value_iteration", tolerance=1e-9).values[0, 1] == pytest.approx(-exact, abs=1e-6)


@pytest.mark.parametrize("method", ["gauss_seidel", "policy_iteration"])
def test_on_sweep_sees_every_improvement_sweep_and_changes_nothing(method):
    mdp = _time_mdp()
    calls = []
    watched = solve(mdp, method, on_sweep=lambda sweeps, residual: calls.append((sweeps, residual)))
    plain = solve(mdp, method)
    assert [n for n, _ in calls] == list(range(1, watched.iterations + 1))
    assert calls[-1][1] == watched.residual <= watched.tolerance
    assert all(r > watched.tolerance for _, r in calls[:-1])  # it stopped at the first sweep that met the rule
    np.testing.assert_array_equal(watched.values, plain.values)
