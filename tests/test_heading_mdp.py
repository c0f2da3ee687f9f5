"""Heading in the state against exact answers: Dijkstra over (cell, heading), a linear solve, physics."""

import dataclasses
import math

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.sparse.csgraph import dijkstra

from windpath.angles import N_DIRECTIONS, NEIGHBOUR_OFFSETS
from windpath.errors import InvalidParameterError
from windpath.objectives import (
    EnergyObjective,
    TimeObjective,
    build_energy_mdp,
    build_time_mdp,
)
from windpath.objectives.heading import (
    build_heading_mdp,
    heading_most_likely_path,
    heading_value_iteration,
    max_turn_steps,
    turn_energy_wh,
)
from windpath.solvers import value_iteration
from windpath.vehicle.model import Vehicle
from windpath.vehicle.presets import get_preset
from windpath.wind.field import WindField
from windpath.wind.scenarios import paper_case1_wind


def test_turn_limit_follows_the_turn_radius_and_cell_size():
    assert max_turn_steps(1000.0, 70.0) == 2  # capped at 90°
    assert max_turn_steps(1000.0, 70.0, max_turn_deg=180.0) == 3  # 2 atan(1000/140) = 164°
    assert max_turn_steps(100.0, 100.0, max_turn_deg=180.0) == 1  # 2 atan(0.5) = 53°
    assert max_turn_steps(1000.0, 1.0, max_turn_deg=180.0) == 3  # a reversal never fits a fillet
    assert max_turn_steps(1000.0, 1.0, max_turn_deg=None) == 4
    with pytest.raises(InvalidParameterError, match="too small for a turn radius"):
        max_turn_steps(100.0, 400.0)  # 2 atan(1/8) = 14° < 45°


def test_free_turns_give_the_cell_mdp_values_in_every_heading():
    wind = paper_case1_wind((6, 7), 1000.0)
    base = build_time_mdp(wind, Vehicle(), (4, 5))
    hmdp = build_heading_mdp(base, Vehicle(min_turn_radius_m=10.0), 1000.0, max_turn_deg=None)
    assert hmdp.max_turn_steps == 4 and hmdp.allowed.all()
    cell = value_iteration(base, tolerance=1e-10).values
    heading = heading_value_iteration(hmdp, tolerance=1e-10).values
    np.testing.assert_allclose(heading, np.broadcast_to(cell[:, None, :], heading.shape), rtol=1e-9)


def _state(r, h, c, cols):
    return (r * N_DIRECTIONS + h) * cols + c


def test_deterministic_heading_values_equal_dijkstra_over_cell_heading_states():
    wind = paper_case1_wind((7, 8), 1000.0).with_sigma(0.0, 0.0)
    base = build_time_mdp(wind, Vehicle(), (5, 6))
    hmdp = build_heading_mdp(base, Vehicle(min_turn_radius_m=400.0), 1000.0, max_turn_deg=45.0, turn_cost_per_rad=30.0)
    assert hmdp.max_turn_steps == 1
    sol = heading_value_iteration(hmdp, tolerance=1e-10)
    rows, cols = base.shape
    src, dst, w = [], [], []
    for r in range(rows):
        for h in range(N_DIRECTIONS):
            for c in range(cols):
                if (r, c) == base.goal:
                    continue
                for a in range(N_DIRECTIONS):
                    turn = min((a - h) % 8, (h - a) % 8)
                    if turn > 1 or not np.isfinite(base.rewards[r, a, c]):
                        continue
                    nr, nc = r + NEIGHBOUR_OFFSETS[a, 0], c + NEIGHBOUR_OFFSETS[a, 1]
                    if 0 <= nr < rows and 0 <= nc < cols:
                        src.append(_state(nr, a, nc, cols))  # reversed: distances to the goal
                        dst.append(_state(r, h, c, cols))
                        w.append(-float(base.rewards[r, a, c]) + 30.0 * turn * math.pi / 4)
    n = rows * N_DIRECTIONS * cols
    graph = sp.csr_matrix((w, (src, dst)), shape=(n, n))
    goals = [_state(base.goal[0], h, base.goal[1], cols) for h in range(N_DIRECTIONS)]
    dist = dijkstra(graph, indices=goals).min(axis=0).reshape(rows, N_DIRECTIONS, cols)
    reach = np.isfinite(dist)
    assert reach.sum() > 300
    np.testing.assert_allclose(-sol.values[reach], dist[reach], rtol=1e-9)


def test_stochastic_heading_values_match_a_linear_solve_of_the_policy():
    wind = paper_case1_wind((5, 6), 1000.0).with_sigma(2.0, 15.0)
    base = build_time_mdp(wind, Vehicle(), (3, 4), TimeObjective())
    hmdp = build_heading_mdp(base, Vehicle(), 1000.0, max_turn_deg=90.0, turn_cost_per_rad=20.0)
    sol = heading_value_iteration(hmdp, tolerance=1e-10, max_iter=100_000)
    assert sol.converged
    rows, _, cols = hmdp.shape
    free = sol.policy >= 0
    idx = -np.ones(hmdp.shape, int)
    idx[free] = np.arange(free.sum())
    a_mat, b = np.eye(free.sum()), np.zeros(free.sum())
    for r, h, c in np.argwhere(free):
        i, a = idx[r, h, c], sol.policy[r, h, c]
        b[i] = base.rewards[r, a, c] - hmdp.turn_costs[h, a]
        for k in range(N_DIRECTIONS):
            p = float(base.transitions[r, a, k, c])
            nr, nc = r + NEIGHBOUR_OFFSETS[k, 0], c + NEIGHBOUR_OFFSETS[k, 1]
            if not (0 <= nr < rows and 0 <= nc < cols) or base.blocked[nr, nc]:
                b[i] += p * base.fail_value
            elif (nr, nc) == base.goal:
                b[i] += p * base.goal_value
            elif idx[nr, k, nc] >= 0:
                a_mat[i, idx[nr, k, nc]] -= p
            else:
                b[i] += p * sol.values[nr, k, nc]  # a state without action, held at the fail value
    v = np.linalg.solve(a_mat, b)
    np.testing.assert_allclose(sol.values[free], v, rtol=1e-7)


def test_path_never_turns_more_than_the_limit():
    wind = WindField.uniform((10, 10), 5.0, 90.0)
    base = build_time_mdp(wind, Vehicle(), (8, 5))
    hmdp = build_heading_mdp(base, Vehicle(min_turn_radius_m=400.0), 1000.0, max_turn_deg=45.0)
    sol = heading_value_iteration(hmdp)
    path = heading_most_likely_path(hmdp, sol, (2, 5), start_heading=4)  # pointing away from the goal
    assert path.reached
    turns = np.abs((np.diff(path.headings) + 4) % 8 - 4)
    assert turns.max() <= 1
    free = heading_value_iteration(build_heading_mdp(base, Vehicle(), 1000.0, max_turn_deg=None))
    # turning around costs time: flying away first is slower than the free-heading value
    assert -sol.values[2, 4, 5] > -free.values[2, 4, 5] + 1.0


def test_turn_energy_is_the_extra_induced_power_of_the_banked_turn():
    x8 = get_preset("skywalker-x8")
    v, turn = 18.0, math.pi / 2
    tan_bank = v**2 / (9.80665 * x8.min_turn_radius_m)
    n = math.sqrt(1 + tan_bank**2)
    heavier = dataclasses.replace(x8.power_model, mass_kg=x8.power_model.mass_kg * n)  # lift = n W
    expected = (heavier.power_w(v) - x8.power_model.power_w(v)) * (x8.min_turn_radius_m * turn / v) / 3600.0
    assert turn_energy_wh(x8, v, turn) == pytest.approx(expected, rel=1e-12)
    assert turn_energy_wh(Vehicle(), 20.0, turn) == 0.0
    base = build_energy_mdp(WindField.uniform((5, 5), 2.0, 0.0), x8, (3, 3), EnergyObjective(n_airspeeds=2))
    hmdp = build_heading_mdp(base, x8, 1000.0)
    assert np.all(hmdp.turn_costs[:, :8].diagonal() == 0) and hmdp.turn_costs[0, 2] > hmdp.turn_costs[0, 1] > 0


def test_paper_objective_cannot_take_a_heading_state():
    from windpath.objectives import build_paper_mdp

    base = build_paper_mdp(WindField.uniform((4, 4), 2.0, 0.0), Vehicle(), (3, 3))
    with pytest.raises(InvalidParameterError, match="time or energy"):
        build_heading_mdp(base, Vehicle(), 1000.0)
