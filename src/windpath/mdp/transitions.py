"""Transition masses of the paper's heading model (Eq. 9–12).

An aircraft holding heading ψ_a at airspeed V in wind W moves over the ground along
F = V·(sin ψ_a, cos ψ_a) + W (Eq. 9–11, written in our x-east / y-north frame).  The bearing ω of
F is the mean of a Gaussian of standard deviation σ_ω; the probability of entering neighbour k is
the Gaussian's mass over the sector [θ_k − π/8, θ_k + π/8] (Eq. 12).

The paper integrates an unwrapped normal, whose eight sector masses do not sum to one once the
tails pass ±π.  We integrate the *wrapped* normal (the same Gaussian folded onto the circle), so
the eight masses are exactly a probability distribution; for σ_ω ≲ 60° the two agree to better
than 1e-3 on every sector.
"""

from __future__ import annotations

import numpy as np
from scipy.special import ndtr

from windpath.angles import DIRECTION_BEARINGS_RAD, N_DIRECTIONS, bearing_rad, wrap_pi
from windpath.errors import InvalidParameterError
from windpath.mdp.kernels import heading_rows

__all__ = ["sector_masses", "heading_ground_bearings", "heading_transitions", "heading_transitions_reference"]

HALF_SECTOR_RAD = np.pi / N_DIRECTIONS


def sector_masses(mean_bearing_rad, sigma_rad) -> np.ndarray:
    """Wrapped-normal mass of each of the 8 compass sectors.

    Args:
        mean_bearing_rad: array of mean bearings ω, any shape ``B``.
        sigma_rad: standard deviation σ_ω (> 0), scalar or broadcastable to ``B``.

    Returns:
        Array of shape ``B + (8,)``: mass of the sector centred on bearing 45°·k; sums to 1.
    """
    omega = np.asarray(mean_bearing_rad, dtype=np.float64)[..., None]
    sigma = np.asarray(sigma_rad, dtype=np.float64)
    if np.any(~np.isfinite(sigma)) or np.any(sigma <= 0):
        raise InvalidParameterError("sigma_omega must be a positive, finite angle")
    sigma = sigma[..., None] if sigma.ndim else sigma
    offset = wrap_pi(DIRECTION_BEARINGS_RAD - omega)  # sector centre relative to the mean
    # images of the sector at ±2πm: |offset| ≤ π, so image m lies at least 2π|m| − π − π/8 from the
    # mean; past 8.5σ a Gaussian tail holds < 1e-16, which bounds the images worth summing
    n_images = int(np.floor((8.5 * float(np.max(sigma)) + np.pi + HALF_SECTOR_RAD) / (2 * np.pi)))
    mass = np.zeros(np.broadcast_shapes(offset.shape, np.shape(sigma)))
    for m in range(-n_images, n_images + 1):
        centre = offset + 2 * np.pi * m
        mass += ndtr((centre + HALF_SECTOR_RAD) / sigma) - ndtr((centre - HALF_SECTOR_RAD) / sigma)
    return mass / mass.sum(axis=-1, keepdims=True)  # removes the last ~1e-16 of truncation


def heading_ground_bearings(u_mps, v_mps, airspeed_mps: float) -> tuple[np.ndarray, np.ndarray]:
    """Ground-track bearing ω and ground speed |F| for each of the 8 headings (Eq. 9–11).

    Args:
        u_mps, v_mps: wind components, any shape ``G``.
        airspeed_mps: V.

    Returns:
        (bearing_rad, ground_speed_mps), each of shape ``G + (8,)`` (heading last).
    """
    u = np.asarray(u_mps, dtype=np.float64)[..., None]
    v = np.asarray(v_mps, dtype=np.float64)[..., None]
    fx = airspeed_mps * np.sin(DIRECTION_BEARINGS_RAD) + u
    fy = airspeed_mps * np.cos(DIRECTION_BEARINGS_RAD) + v
    return bearing_rad(fx, fy), np.hypot(fx, fy)


def heading_transitions(u_mps: np.ndarray, v_mps: np.ndarray, airspeed_mps: float, sigma_omega_rad: float) -> np.ndarray:
    """Stencil of the paper's transitions, P[row, action, neighbour, col] (float32).

    Computed cell by cell by a compiled kernel straight into the solver's layout (no temporaries);
    :func:`heading_transitions_reference` is the same in numpy.
    """
    sigma = float(sigma_omega_rad)
    if not (np.isfinite(sigma) and sigma > 0):
        raise InvalidParameterError("sigma_omega must be a positive, finite angle")
    u = np.ascontiguousarray(u_mps, dtype=np.float64)
    v = np.ascontiguousarray(v_mps, dtype=np.float64)
    rows, cols = u.shape
    out = np.empty((rows, N_DIRECTIONS, N_DIRECTIONS, cols), dtype=np.float32)
    heading_rows(u, v, float(airspeed_mps), sigma, np.sin(DIRECTION_BEARINGS_RAD), np.cos(DIRECTION_BEARINGS_RAD),
                 DIRECTION_BEARINGS_RAD, out)
    return out


def heading_transitions_reference(
    u_mps: np.ndarray, v_mps: np.ndarray, airspeed_mps: float, sigma_omega_rad: float
) -> np.ndarray:
    """:func:`heading_transitions` in numpy, one grid row at a time (the reference it is tested against)."""
    rows, cols = np.shape(u_mps)
    out = np.empty((rows, N_DIRECTIONS, N_DIRECTIONS, cols), dtype=np.float32)
    for r in range(rows):
        omega, _ = heading_ground_bearings(u_mps[r], v_mps[r], airspeed_mps)  # (cols, A)
        masses = sector_masses(omega, sigma_omega_rad)  # (cols, A, K)
        out[r] = masses.transpose(1, 2, 0)
    return out
