import numpy as np
import pytest
from scipy.integrate import quad
from scipy.stats import norm

from windpath.angles import DIRECTION_BEARINGS_RAD
from windpath.errors import InvalidParameterError
from windpath.mdp.transitions import (
    heading_ground_bearings,
    heading_transitions,
    sector_masses,
)


def _wrapped_normal_sector_mass(mean, sigma, centre):
    """Direct numerical integration of the wrapped normal density over one 45° sector."""
    def density(x):
        return sum(norm.pdf(x + 2 * np.pi * m, loc=mean, scale=sigma) for m in range(-6, 7))
    return quad(density, centre - np.pi / 8, centre + np.pi / 8, epsabs=1e-12)[0]


@pytest.mark.parametrize("mean_deg", [0.0, 10.0, 44.9, 137.0, 350.0])
@pytest.mark.parametrize("sigma_deg", [5.0, 20.0, 60.0, 150.0])
def test_sector_masses_match_numerical_integration(mean_deg, sigma_deg):
    mean, sigma = np.radians(mean_deg), np.radians(sigma_deg)
    masses = sector_masses(np.array(mean), sigma)
    expected = [_wrapped_normal_sector_mass(mean, sigma, c) for c in DIRECTION_BEARINGS_RAD]
    np.testing.assert_allclose(masses, expected, atol=1e-9)


def test_sector_masses_sum_to_one_for_every_cell_and_heading():
    rng = np.random.default_rng(3)
    u, v = rng.uniform(-15, 15, (2, 6, 7))
    p = heading_transitions(u, v, 20.0, np.radians(25.0))
    assert p.shape == (6, 8, 8, 7) and p.dtype == np.float32
    np.testing.assert_allclose(p.sum(axis=2), 1.0, atol=1e-6)
    assert p.min() >= 0


def test_still_air_mass_is_centred_on_the_heading_and_symmetric():
    p = heading_transitions(np.zeros((2, 2)), np.zeros((2, 2)), 20.0, np.radians(20.0))
    for a in range(8):
        masses = p[0, a, :, 0]
        assert np.argmax(masses) == a
        assert masses[(a + 1) % 8] == pytest.approx(masses[(a - 1) % 8], abs=1e-7)


def test_crosswind_drifts_the_track_downwind():
    # heading north in a wind blowing toward the east: the ground track bears east of north
    omega, speed = heading_ground_bearings(np.array(10.0), np.array(0.0), 20.0)
    assert omega[0] == pytest.approx(np.arctan2(10.0, 20.0))
    assert speed[0] == pytest.approx(np.hypot(10.0, 20.0))
    p = heading_transitions(np.full((2, 2), 10.0), np.zeros((2, 2)), 20.0, np.radians(20.0))
    assert p[0, 0, 1, 0] > p[0, 0, 7, 0]  # NE more likely than NW


def test_unwrapped_paper_integral_agrees_for_moderate_sigma():
    mean, sigma = np.radians(30.0), np.radians(20.0)
    unwrapped = [norm.cdf(c + np.pi / 8, mean, sigma) - norm.cdf(c - np.pi / 8, mean, sigma) for c in DIRECTION_BEARINGS_RAD[:4]]
    np.testing.assert_allclose(sector_masses(np.array(mean), sigma)[:4], unwrapped, atol=1e-6)


@pytest.mark.parametrize("sigma", [0.0, -1.0, np.nan])
def test_non_positive_sigma_is_rejected(sigma):
    with pytest.raises(InvalidParameterError, match="sigma_omega"):
        sector_masses(np.array(0.0), sigma)
