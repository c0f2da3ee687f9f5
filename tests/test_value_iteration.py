import warnings

import numpy as np
import pytest

from exact_mdp import exact_optimum
from windpath.errors import InvalidParameterError
from windpath.mdp.grid import to_sparse
from windpath.objectives import PaperObjective, build_paper_mdp
from windpath.solvers import value_iteration
from windpath.vehicle.model import Vehicle
from windpath.wind.field import WindField


def _small_mdp(goal_reward=200.0, gamma=0.9):
    rng = np.random.default_rng(7)
    wind = WindField.from_speed_direction(rng.uniform(5, 15, (5, 6)), rng.uniform(0, 360, (5, 6)))
    return build_paper_mdp(wind, Vehicle(), (3, 4), PaperObjective(goal_reward=goal_reward, discount=gamma))


def test_value_iteration_equals_the_exact_optimum_of_a_small_mdp():
    mdp = _small_mdp()
    sol = value_iteration(mdp, tolerance=1e-11)
    exact_v, exact_pi = exact_optimum(mdp)
    free = ~mdp.terminal_mask().ravel()
    assert sol.converged
    np.testing.assert_allclose(sol.values.ravel()[free], exact_v[free], atol=1e-8)
    assert np.array_equal(sol.policy.ravel()[free], exact_pi[free])


def test_value_iteration_agrees_with_pymdptoolbox_on_the_exported_mdp():
    mdptoolbox = pytest.importorskip("mdptoolbox.mdp")
    mdp = _small_mdp()
    sol = value_iteration(mdp, tolerance=1e-10)
    matrix, rewards = to_sparse(mdp)
    n = mdp.n_states
    blocks = [matrix[a * n:(a + 1) * n] for a in range(mdp.n_actions)]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ref = mdptoolbox.PolicyIteration(blocks, rewards.T, mdp.discount)
        ref.run()
    free = ~mdp.terminal_mask().ravel()
    # the export renormalises float32 masses to sum to exactly 1: values agree to ~1e-7 relative
    np.testing.assert_allclose(np.array(ref.V)[free], sol.values.ravel()[free], rtol=1e-6, atol=1e-4)
    assert np.array_equal(np.array(ref.policy)[free], sol.policy.ravel()[free])


def test_max_iter_is_honoured_and_reported_as_not_converged():
    mdp = _small_mdp()
    sol = value_iteration(mdp, tolerance=1e-12, max_iter=3)
    assert sol.iterations == 3 and not sol.converged and sol.residual > 1e-12


def test_tolerance_is_honoured_exactly():
    mdp = _small_mdp()
    sol = value_iteration(mdp, tolerance=1e-3)
    assert sol.converged and sol.residual <= 1e-3
    before = value_iteration(mdp, tolerance=1e-3, max_iter=sol.iterations - 1)
    assert before.residual > 1e-3  # it stopped at the first sweep within tolerance, not later


def test_greedy_policy_is_greedy_for_the_returned_values():
    from windpath.solvers.kernels import q_values
    from windpath.solvers.value_iteration import padded_values

    mdp = _small_mdp()
    sol = value_iteration(mdp, tolerance=1e-9)
    q = q_values(mdp.transitions, mdp.rewards, padded_values(mdp, sol.values), mdp.discount)
    free = ~mdp.terminal_mask()
    np.testing.assert_array_equal(q.argmax(axis=1)[free], sol.policy[free])


@pytest.mark.parametrize("kwargs", [dict(tolerance=0.0), dict(tolerance=np.nan), dict(max_iter=0), dict(max_iter=2.5)])
def test_bad_solver_settings_are_rejected(kwargs):
    with pytest.raises(InvalidParameterError):
        value_iteration(_small_mdp(), **kwargs)
