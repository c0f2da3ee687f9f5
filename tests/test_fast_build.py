"""The compiled block-by-block cost-MDP builder against the whole-grid numpy reference."""

import dataclasses
import math

import numpy as np
import pytest

from windpath.angles import DIRECTION_BEARINGS_RAD, NEIGHBOUR_OFFSETS
from windpath.errors import InvalidParameterError, UnreachableGoalError
from windpath.mdp import kernels
from windpath.mdp.grid import arrival_mask
from windpath.mdp.legs import leg_lengths_m, neighbour_leg_times
from windpath.mdp.reachability import reachable_mask
from windpath.mdp.transitions import sector_masses
from windpath.objectives.cost_mdp import (
    build_cost_mdp,
    build_cost_mdp_reference,
    goal_reachable,
)
from windpath.objectives.energy import EnergyObjective, build_energy_mdp
from windpath.objectives.time import TimeObjective, build_time_mdp
from windpath.vehicle.model import Vehicle
from windpath.wind.field import WindField

VEHICLE = Vehicle()
GOAL = (6, 7)


def _random_wind(seed: int, shape=(11, 14), strength_mps=9.0) -> WindField:
    """Random wind whose strongest cells beat the slow airspeeds below, with random σ."""
    rng = np.random.default_rng(seed)
    return WindField(
        rng.normal(0.0, strength_mps, shape),
        rng.normal(0.0, strength_mps, shape),
        sigma_speed_mps=rng.uniform(0.0, 3.0, shape),
        sigma_direction_deg=rng.uniform(0.0, 45.0, shape),
        cell_size_m=500.0,
    )


def _blocked(seed: int, shape=(11, 14)) -> np.ndarray:
    blocked = np.random.default_rng(seed + 100).random(shape) < 0.12
    blocked[GOAL] = False
    return blocked


def _energy_like(speed, legs):
    return legs * (1.0 + (speed / 12.0) ** 3) / 3600.0  # a cost that depends on the airspeed


def _assert_same_mdp(fast, ref):
    np.testing.assert_array_equal(np.isfinite(fast.rewards), np.isfinite(ref.rewards))
    finite = np.isfinite(ref.rewards)
    np.testing.assert_allclose(fast.rewards[finite], ref.rewards[finite], rtol=1e-6)
    np.testing.assert_allclose(fast.transitions, ref.transitions, rtol=0, atol=1e-6)
    assert fast.transitions.dtype == np.float32 and fast.transitions.flags.c_contiguous
    assert fast.fail_value == pytest.approx(ref.fail_value, rel=1e-12)
    np.testing.assert_array_equal(fast.blocked, ref.blocked)
    np.testing.assert_array_equal(fast.action_speeds_mps, ref.action_speeds_mps)


@pytest.mark.parametrize("action_model", ["track", "heading"])
@pytest.mark.parametrize("sigma_source", ["wind", "fixed"])
@pytest.mark.parametrize("seed", [0, 1])
def test_compiled_builder_matches_numpy_reference(action_model, sigma_source, seed):
    wind = _random_wind(seed)
    # 6 m/s is slower than the wind in many cells, so some legs and actions are not flyable
    assert (wind.speed_mps > 6.0).any()
    kwargs = dict(
        airspeeds_mps=np.array([6.0, 13.0, 25.0]),
        action_model=action_model,
        sigma_source=sigma_source,
        sigma_omega_deg=35.0 if seed else 8.0,
        leg_cost=_energy_like,
        fail_cost=None,
        discount=1.0,
        blocked=_blocked(seed),
        objective="energy",
    )
    ref = build_cost_mdp_reference(wind, VEHICLE, GOAL, **kwargs)
    fast = build_cost_mdp(wind, VEHICLE, GOAL, block_cells=3 * 14 + 5, **kwargs)  # blocks of 3 rows
    assert not np.isfinite(ref.rewards).all()  # the test covers unavailable actions
    _assert_same_mdp(fast, ref)


@pytest.mark.parametrize("block_cells", [1, 14, 10_000])
def test_block_size_does_not_change_the_mdp(block_cells):
    wind = _random_wind(3)
    kwargs = dict(airspeeds_mps=np.array([15.0]), action_model="track", sigma_source="wind", sigma_omega_deg=20.0,
                  leg_cost=lambda speed, legs: legs, fail_cost=None, discount=1.0, blocked=None, objective="time")
    whole = build_cost_mdp(wind, VEHICLE, GOAL, block_cells=10**9, **kwargs)
    part = build_cost_mdp(wind, VEHICLE, GOAL, block_cells=block_cells, **kwargs)
    np.testing.assert_array_equal(part.transitions, whole.transitions)
    np.testing.assert_array_equal(part.rewards, whole.rewards)


@pytest.mark.parametrize("action_model", ["track", "heading"])
def test_one_sigma_for_every_cell_builds_the_mdp_of_the_same_sigma_given_cell_by_cell(action_model):
    # a mission's σ is one number, kept as a broadcast view that the builder passes as (1, 1)
    wind = _random_wind(4)
    one = wind.with_sigma(1.5, 12.0)
    per_cell = wind.with_sigma(np.full(wind.shape, 1.5), np.full(wind.shape, 12.0))
    assert not any(one.sigma_speed_mps.strides) and all(per_cell.sigma_speed_mps.strides)
    kwargs = dict(airspeeds_mps=np.array([12.0, 20.0]), action_model=action_model, sigma_source="wind",
                  sigma_omega_deg=20.0, leg_cost=lambda speed, legs: legs, fail_cost=None, discount=1.0,
                  blocked=None, objective="time")
    broadcast = build_cost_mdp(one, VEHICLE, GOAL, **kwargs)
    full = build_cost_mdp(per_cell, VEHICLE, GOAL, **kwargs)
    np.testing.assert_array_equal(broadcast.transitions, full.transitions)
    np.testing.assert_array_equal(broadcast.rewards, full.rewards)
    _assert_same_mdp(broadcast, build_cost_mdp_reference(one, VEHICLE, GOAL, **kwargs))


def test_zero_sigma_wind_is_deterministic_in_both_builders():
    wind = WindField.uniform((6, 6), 8.0, 45.0)
    kwargs = dict(airspeeds_mps=np.array([20.0]), action_model="track", sigma_source="wind", sigma_omega_deg=20.0,
                  leg_cost=lambda speed, legs: legs, fail_cost=None, discount=1.0, blocked=None, objective="time")
    fast = build_cost_mdp(wind, VEHICLE, (3, 3), **kwargs)
    _assert_same_mdp(fast, build_cost_mdp_reference(wind, VEHICLE, (3, 3), **kwargs))
    offered = np.isfinite(fast.rewards)
    a = np.arange(8)
    assert np.all(fast.transitions[:, a, a, :][np.broadcast_to(offered[:, :, :], offered.shape)] == 1.0)


def test_public_builders_use_the_compiled_path_and_agree_with_reference():
    wind = _random_wind(4)
    blocked = _blocked(4)
    time_mdp = build_time_mdp(wind, VEHICLE, GOAL, TimeObjective(airspeeds_mps=(8.0, 20.0)), blocked)
    ref = build_cost_mdp_reference(
        wind, VEHICLE, GOAL, airspeeds_mps=np.array([8.0, 20.0]), action_model="track", sigma_source="wind",
        sigma_omega_deg=20.0, leg_cost=lambda speed, legs: legs, fail_cost=None, discount=1.0, blocked=blocked,
        objective="time",
    )
    _assert_same_mdp(time_mdp, ref)
    objective = EnergyObjective(action_model="heading", airspeeds_mps=(10.0, 18.0))
    energy = build_energy_mdp(wind, VEHICLE, GOAL, objective, blocked)
    ref = build_cost_mdp_reference(
        wind, VEHICLE, GOAL, airspeeds_mps=np.array([10.0, 18.0]), action_model="heading", sigma_source="wind",
        sigma_omega_deg=20.0, leg_cost=lambda speed, legs: float(VEHICLE.power_w(speed)) * legs / 3600.0,
        fail_cost=None, discount=1.0, blocked=blocked, objective="energy",
    )
    _assert_same_mdp(energy, ref)


def test_compiled_builder_raises_like_reference_when_the_goal_is_unreachable():
    wind = WindField.uniform((5, 5), 5.0, 90.0)
    blocked = np.zeros((5, 5), bool)
    blocked[1:4, 1:4] = True
    blocked[2, 2] = False  # the goal, walled in by obstacles
    kwargs = dict(airspeeds_mps=np.array([20.0]), action_model="track", sigma_source="fixed", sigma_omega_deg=20.0,
                  leg_cost=lambda speed, legs: legs, fail_cost=None, discount=1.0, blocked=blocked, objective="time")
    for build in (build_cost_mdp, build_cost_mdp_reference):
        with pytest.raises(UnreachableGoalError, match="no cell can reach the goal"):
            build(wind, VEHICLE, (2, 2), **kwargs)
    with pytest.raises(InvalidParameterError, match="block_cells"):
        build_cost_mdp(wind, VEHICLE, (2, 2), **{**kwargs, "blocked": None}, block_cells=0)


def test_leg_time_kernel_matches_costs_module():
    wind = _random_wind(5)
    out = np.empty((wind.shape[0], 8, wind.shape[1]))
    kernels.leg_times_rows(
        wind.u_mps, wind.v_mps, 0, wind.shape[0], 12.0, np.sin(DIRECTION_BEARINGS_RAD), np.cos(DIRECTION_BEARINGS_RAD),
        np.ascontiguousarray(NEIGHBOUR_OFFSETS[:, 0]), np.ascontiguousarray(NEIGHBOUR_OFFSETS[:, 1]),
        leg_lengths_m(wind.cell_size_m), out,
    )
    ref = neighbour_leg_times(wind, 12.0)
    np.testing.assert_array_equal(np.isinf(out), np.isinf(ref))
    np.testing.assert_allclose(out[np.isfinite(ref)], ref[np.isfinite(ref)], rtol=1e-12)


def test_float32_polynomial_atan2_matches_the_library_to_float32_rounding_on_every_octant():
    rng = np.random.default_rng(6)
    ys = np.concatenate([rng.normal(size=20000), [0.0, 0.0, 1.0, -1.0, 1.0, -1.0, 3.0, 1e-30]]).astype(np.float32)
    xs = np.concatenate([rng.normal(size=20000), [1.0, -1.0, 0.0, 0.0, 1.0, -1.0, 3.0 / math.tan(math.pi / 8), 1.0]])
    xs = xs.astype(np.float32)
    got = np.array([kernels.atan2_poly32(y, x) for y, x in zip(ys, xs)])
    want = np.arctan2(ys.astype(np.float64), xs.astype(np.float64))
    diff = np.abs(np.angle(np.exp(1j * (got - want))))  # ±π are the same angle
    assert np.all(diff <= 2.5e-7 * np.abs(want))  # about two float32 units in the last place
    assert kernels.atan2_poly32(np.float32(0.0), np.float32(0.0)) == 0.0


@pytest.mark.parametrize("sigma_deg", [0.01, 3.0, 20.0, 60.0, 150.0])
def test_sector_mass_kernel_matches_numpy_sector_masses(sigma_deg):
    means = np.concatenate([np.random.default_rng(7).uniform(0, 2 * np.pi, 200), DIRECTION_BEARINGS_RAD])
    sigma = math.radians(sigma_deg)
    ref = sector_masses(means, sigma)
    out = np.empty(8)
    for mean, want in zip(means, ref):
        kernels.sector_masses_one(mean, sigma, DIRECTION_BEARINGS_RAD, out)
        np.testing.assert_allclose(out, want, rtol=0, atol=1e-13)
        assert out.sum() == pytest.approx(1.0, abs=1e-14)


@pytest.mark.parametrize("sigma_deg", [0.01, 2.0, 2.3, 20.0, 60.0, 150.0, 1000.0])
def test_centred_sector_masses_match_numpy_sector_masses_about_each_sector_centre(sigma_deg):
    sigma = math.radians(sigma_deg)
    out = np.empty(5)
    kernels.centred_sector_masses(sigma, out)
    for a, mean in enumerate(DIRECTION_BEARINGS_RAD):
        offset = (np.arange(8) - a) % 8
        got = out[np.minimum(offset, 8 - offset)]
        np.testing.assert_allclose(got, sector_masses(mean, sigma), rtol=0, atol=1e-14)
    assert out[0] + out[4] + 2 * out[1:4].sum() == pytest.approx(1.0, abs=1e-14)


def test_built_mdp_keeps_its_reachable_cells_and_a_replaced_one_searches_afresh():
    wind = _random_wind(9)
    mdp = build_time_mdp(wind, VEHICLE, GOAL, TimeObjective(airspeeds_mps=(8.0,)), _blocked(9))
    fresh = goal_reachable(mdp.transitions, mdp.rewards, mdp.arrival, mdp.blocked) | mdp.arrival
    assert mdp.reachable_cells is not None and 0 < fresh.sum() < fresh.size
    np.testing.assert_array_equal(reachable_mask(mdp), fresh)
    rewards = mdp.rewards.copy()
    rewards[:] = -np.inf  # no action anywhere: only the arrival cells reach themselves
    bare = dataclasses.replace(mdp, rewards=rewards)
    assert bare.reachable_cells is None
    np.testing.assert_array_equal(reachable_mask(bare), mdp.arrival)


@pytest.mark.parametrize("radius_cells", [0, 2])
def test_compiled_reachability_matches_graph_search(radius_cells):
    wind = _random_wind(8)
    blocked = _blocked(8)
    mdp = build_cost_mdp_reference(
        wind, VEHICLE, GOAL, airspeeds_mps=np.array([20.0]), action_model="track", sigma_source="wind",
        sigma_omega_deg=20.0, leg_cost=lambda speed, legs: legs, fail_cost=None, discount=1.0, blocked=blocked,
        objective="time",
    )
    rows, cols = wind.shape
    r, c = np.mgrid[:rows, :cols]
    arrival = arrival_mask(wind.shape, GOAL, np.hypot(r - GOAL[0], c - GOAL[1]) <= radius_cells, blocked)
    rewards = mdp.rewards.copy()
    ref = goal_reachable(mdp.transitions, rewards, arrival, blocked)
    got = kernels.reachable_from_goal(
        mdp.transitions, rewards, arrival, blocked,
        np.ascontiguousarray(NEIGHBOUR_OFFSETS[:, 0]), np.ascontiguousarray(NEIGHBOUR_OFFSETS[:, 1]),
    )
    np.testing.assert_array_equal(got, ref)
    assert np.all(got[arrival])  # every arrival cell reaches itself
    assert arrival.sum() < got.sum() < got.size  # some cells reach the arrival cells, some do not


@pytest.mark.parametrize("sigma_deg", [0.5, 20.0, 90.0])
def test_compiled_heading_transitions_match_numpy_reference(sigma_deg):
    from windpath.mdp.transitions import (
        heading_transitions,
        heading_transitions_reference,
    )

    wind = _random_wind(9, strength_mps=15.0)  # some cells stronger than the 12 m/s aircraft
    fast = heading_transitions(wind.u_mps, wind.v_mps, 12.0, math.radians(sigma_deg))
    ref = heading_transitions_reference(wind.u_mps, wind.v_mps, 12.0, math.radians(sigma_deg))
    assert fast.dtype == np.float32 and fast.shape == ref.shape
    np.testing.assert_allclose(fast, ref, rtol=0, atol=1e-6)
    with pytest.raises(InvalidParameterError, match="sigma_omega"):
        heading_transitions(wind.u_mps, wind.v_mps, 12.0, 0.0)
