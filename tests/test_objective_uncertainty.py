"""σ_ω derived from the wind's own σ: reproducible, monotone, and equal to a Monte-Carlo estimate."""

import numpy as np
import pytest

from windpath.angles import bearing_rad, wrap_pi
from windpath.mdp.uncertainty import track_sigma_omega
from windpath.objectives import (
    derived_heading_transitions,
    derived_sigma_omega,
    ground_bearing_spread,
)
from windpath.vehicle.model import Vehicle
from windpath.wind.field import WindField
from windpath.wind.scenarios import paper_case1_wind


def test_derived_sigma_is_reproducible():
    wind = paper_case1_wind((6, 6), 1000.0)
    a = derived_sigma_omega(wind, Vehicle())
    b = derived_sigma_omega(wind, Vehicle())
    assert a.shape == (6, 8, 6)
    assert np.array_equal(a, b)


def test_derived_sigma_grows_with_wind_sigma_and_shrinks_with_airspeed():
    base = WindField.uniform((3, 3), 8.0, 60.0)
    sig = [derived_sigma_omega(base.with_sigma(s, 3 * s), Vehicle())[1, :, 1] for s in (0.5, 1.5, 3.0)]
    assert np.all(sig[0] < sig[1]) and np.all(sig[1] < sig[2])
    wind = base.with_sigma(1.5, 10.0)
    slow, fast = (derived_sigma_omega(wind, Vehicle(airspeed_mps=v))[1, :, 1] for v in (15.0, 30.0))
    assert np.all(fast < slow)
    assert np.all(derived_sigma_omega(base, Vehicle()) == 0.0)


def test_quadrature_matches_monte_carlo():
    rng = np.random.default_rng(12)
    speed, direction, s_speed, s_dir, heading, airspeed = 9.0, np.radians(70.0), 2.0, np.radians(15.0), 1.1, 18.0
    sigma = ground_bearing_spread(speed, direction, s_speed, s_dir, heading, airspeed)
    n = 400_000
    sp = speed + s_speed * rng.standard_normal(n)
    sd = direction + s_dir * rng.standard_normal(n)
    fx = airspeed * np.sin(heading) + sp * np.sin(sd)
    fy = airspeed * np.cos(heading) + sp * np.cos(sd)
    mean = bearing_rad(
        airspeed * np.sin(heading) + speed * np.sin(direction), airspeed * np.cos(heading) + speed * np.cos(direction)
    )
    mc = np.sqrt(np.mean(wrap_pi(bearing_rad(fx, fy) - mean) ** 2))
    assert sigma == pytest.approx(mc, rel=0.01)


def test_track_sigma_is_nan_where_the_track_cannot_be_held():
    wind = WindField.uniform((3, 3), 25.0, 180.0, 1.0, 5.0)
    sigma = track_sigma_omega(wind, 20.0)
    assert np.all(np.isnan(sigma[:, 0, :]))
    assert np.all(np.isfinite(sigma[:, 4, :]))


def test_derived_heading_transitions_sum_to_one_and_spread_with_sigma():
    wind = paper_case1_wind((5, 5), 1000.0)
    calm = derived_heading_transitions(wind.with_sigma(0.1, 1.0), Vehicle())
    gusty = derived_heading_transitions(wind.with_sigma(3.0, 25.0), Vehicle())
    for p in (calm, gusty):
        assert p.shape == (5, 8, 8, 5) and p.dtype == np.float32
        np.testing.assert_allclose(p.sum(axis=2), 1.0, atol=1e-6)
    assert gusty.max(axis=2).mean() < calm.max(axis=2).mean()


def test_paper_mdp_with_wind_sigma_keeps_rewards_and_changes_only_transitions():
    from windpath.objectives import build_paper_mdp, paper_mdp_with_wind_sigma

    wind = paper_case1_wind((6, 6), 1000.0)
    plain = build_paper_mdp(wind, Vehicle(), (4, 4))
    derived = paper_mdp_with_wind_sigma(wind, Vehicle(), (4, 4))
    np.testing.assert_array_equal(derived.rewards, plain.rewards)
    assert derived.goal_value == plain.goal_value and derived.discount == plain.discount
    np.testing.assert_allclose(derived.transitions, derived_heading_transitions(wind, Vehicle()))
    assert not np.allclose(derived.transitions, plain.transitions, atol=1e-3)
