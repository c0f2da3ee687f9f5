"""Spread of the ground-track bearing derived from the wind's own uncertainty.

The paper chooses σ_ω, the standard deviation of the ground-track bearing, by hand and keeps it
constant.  Here it follows from the cell's wind Gaussian instead.  The wind in a cell is
``(speed + δs) · unit(direction + δφ)`` with δs ~ N(0, σ_speed) and δφ ~ N(0, σ_direction),
independent.  The aircraft holds a heading ψ chosen for the *mean* wind (for the track model: the
crab angle that holds track θ in the mean wind; for the paper's heading model: the action's
heading), so a sampled wind moves it along F = V·unit(ψ) + W_sample.  σ_ω is the root mean square
of the wrapped angle between bearing(F) and the mean-wind bearing ω̄, computed by a tensor
Gauss–Hermite quadrature over (δs, δφ) — deterministic, identical run to run.

A wind with zero σ gives σ_ω = 0; callers add a small floor before :func:`sector_masses`, which
then puts all the mass on one sector.  σ_ω grows with the wind's σ and shrinks as the airspeed
grows (the wind's share of F falls).
"""

from __future__ import annotations

import numpy as np
from numpy.polynomial.hermite_e import hermegauss

from windpath.angles import DIRECTION_BEARINGS_RAD, N_DIRECTIONS, bearing_rad, wrap_pi
from windpath.errors import InvalidParameterError
from windpath.mdp.transitions import heading_ground_bearings, sector_masses
from windpath.vehicle.model import Vehicle
from windpath.wind.field import WindField
from windpath.wind.triangle import heading_for_track

__all__ = [
    "QUADRATURE_POINTS",
    "QUADRATURE_NODES",
    "QUADRATURE_WEIGHTS",
    "SIGMA_FLOOR_RAD",
    "ground_bearing_spread",
    "derived_sigma_omega",
    "track_sigma_omega",
    "derived_heading_transitions",
]

#: Gauss–Hermite points per dimension (exact for polynomials of degree ≤ 13 in (δs, δφ))
QUADRATURE_POINTS = 7
#: smallest σ_ω handed to :func:`sector_masses` (it needs σ > 0); 0.01° keeps a zero-σ wind deterministic
SIGMA_FLOOR_RAD = np.radians(0.01)

_NODES, _WEIGHTS = hermegauss(QUADRATURE_POINTS)
_WEIGHTS = _WEIGHTS / _WEIGHTS.sum()  # probabilists' Hermite weights normalised to a N(0, 1) expectation
#: (QUADRATURE_POINTS,) the quadrature's nodes (in σ) and weights (summing to 1), for the compiled builder
QUADRATURE_NODES, QUADRATURE_WEIGHTS = _NODES, _WEIGHTS


def ground_bearing_spread(
    speed_mps, direction_rad, sigma_speed_mps, sigma_direction_rad, heading_rad, airspeed_mps
) -> np.ndarray:
    """RMS wrapped deviation (radians) of the ground-track bearing about its mean-wind value.

    All arguments broadcast together (shape ``B``); ``direction_rad`` is the bearing the air moves
    toward, ``heading_rad`` the heading the aircraft holds.  Returns σ_ω of shape ``B``, in [0, π].
    """
    speed = np.asarray(speed_mps, dtype=np.float64)[..., None, None]
    direction = np.asarray(direction_rad, dtype=np.float64)[..., None, None]
    s_speed = np.asarray(sigma_speed_mps, dtype=np.float64)[..., None, None]
    s_dir = np.asarray(sigma_direction_rad, dtype=np.float64)[..., None, None]
    heading = np.asarray(heading_rad, dtype=np.float64)[..., None, None]
    ax, ay = airspeed_mps * np.sin(heading), airspeed_mps * np.cos(heading)
    mean_bearing = bearing_rad(ax + speed * np.sin(direction), ay + speed * np.cos(direction))
    sample_speed = speed + s_speed * _NODES[:, None]  # (…, n, 1): speed nodes
    sample_dir = direction + s_dir * _NODES[None, :]  # (…, 1, n): direction nodes
    fx = ax + sample_speed * np.sin(sample_dir)
    fy = ay + sample_speed * np.cos(sample_dir)
    deviation = wrap_pi(bearing_rad(fx, fy) - mean_bearing)
    weights = _WEIGHTS[:, None] * _WEIGHTS[None, :]
    return np.sqrt(np.sum(weights * deviation**2, axis=(-2, -1)))


def derived_sigma_omega(
    wind: WindField, vehicle: Vehicle, headings_rad=DIRECTION_BEARINGS_RAD, *, airspeed_mps: float | None = None
) -> np.ndarray:
    """(rows, H, cols) σ_ω (radians) of the paper's heading model for each held heading.

    ``headings_rad`` (H,) defaults to the 8 compass headings, so the result lines up with the
    action axis of :func:`windpath.mdp.transitions.heading_transitions`.  The aircraft flies at
    ``airspeed_mps`` (default: the vehicle's airspeed).
    """
    airspeed_mps = vehicle.airspeed_mps if airspeed_mps is None else airspeed_mps
    _check_airspeed(airspeed_mps)
    headings = np.asarray(headings_rad, dtype=np.float64)
    speed, direction = wind.speed_mps, np.radians(wind.direction_deg)
    out = ground_bearing_spread(
        speed[:, None, :],
        direction[:, None, :],
        wind.sigma_speed_mps[:, None, :],
        np.radians(wind.sigma_direction_deg)[:, None, :],
        headings[None, :, None],
        airspeed_mps,
    )
    return out


def track_sigma_omega(wind: WindField, airspeed_mps: float) -> np.ndarray:
    """(rows, 8, cols) σ_ω (radians) for holding each compass track; NaN where it cannot be held.

    The heading is the crab angle that holds track θ_k in the cell's mean wind.
    """
    _check_airspeed(airspeed_mps)
    speed, direction = wind.speed_mps, np.radians(wind.direction_deg)
    out = np.full((wind.shape[0], N_DIRECTIONS, wind.shape[1]), np.nan)
    for k, theta in enumerate(DIRECTION_BEARINGS_RAD):
        heading = heading_for_track(wind.u_mps, wind.v_mps, theta, airspeed_mps)
        ok = np.isfinite(heading)
        sigma = ground_bearing_spread(
            speed,
            direction,
            wind.sigma_speed_mps,
            np.radians(wind.sigma_direction_deg),
            np.where(ok, heading, 0.0),
            airspeed_mps,
        )
        out[:, k, :] = np.where(ok, sigma, np.nan)
    return out


def derived_heading_transitions(
    wind: WindField,
    vehicle: Vehicle,
    *,
    airspeed_mps: float | None = None,
    floor_rad: float = SIGMA_FLOOR_RAD,
) -> np.ndarray:
    """The paper's heading transitions (Eq. 9–12) with σ_ω per cell and heading from the wind's σ.

    Returns the (rows, 8, 8, cols) float32 stencil P[row, action, neighbour, col], ready for a
    :class:`~windpath.mdp.grid.GridMDP` (e.g. in place of the constant-σ_ω transitions of the paper).
    """
    if not (np.isfinite(floor_rad) and floor_rad > 0):
        raise InvalidParameterError(f"the σ_ω floor must be a positive angle, got {floor_rad}")
    airspeed_mps = vehicle.airspeed_mps if airspeed_mps is None else airspeed_mps
    sigma = np.maximum(derived_sigma_omega(wind, vehicle, airspeed_mps=airspeed_mps), floor_rad)  # (rows, A, cols)
    rows, cols = wind.shape
    out = np.empty((rows, N_DIRECTIONS, N_DIRECTIONS, cols), dtype=np.float32)
    for r in range(rows):
        omega, _ = heading_ground_bearings(wind.u_mps[r], wind.v_mps[r], airspeed_mps)  # (cols, A)
        masses = sector_masses(omega, sigma[r].T)  # (cols, A, K)
        out[r] = masses.transpose(1, 2, 0)
    return out


def _check_airspeed(airspeed_mps: float) -> None:
    if not (np.isfinite(airspeed_mps) and airspeed_mps > 0):
        raise InvalidParameterError(f"airspeed_mps must be a positive number, got {airspeed_mps}")
