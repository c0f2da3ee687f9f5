"""An ensemble of wind vectors reduced to one mean vector and the spread around it."""

from __future__ import annotations

import numpy as np

__all__ = ["ensemble_mean_and_spread"]


def ensemble_mean_and_spread(u_members, v_members):
    """Mean vector and spread of an ensemble, member axis first.

    Args:
        u_members, v_members: (members, ...) eastward / northward components, m/s.

    Returns:
        (u_mean, v_mean, sigma_speed_mps, sigma_direction_deg), each of shape (...):
        the component-wise mean vector; the sample standard deviation (ddof = 1) of the members'
        speeds; and the circular standard deviation sqrt(-2 ln R) of the members' directions,
        in degrees, where R is the mean resultant length of their unit vectors.  A member of
        zero speed has no direction and is left out of R.  NaN in any member gives NaN.
    """
    u = np.asarray(u_members, dtype=np.float64)
    v = np.asarray(v_members, dtype=np.float64)
    n = u.shape[0]
    u_mean = u.mean(axis=0)
    v_mean = v.mean(axis=0)
    speed = np.hypot(u, v)
    if n < 2:
        zeros = np.where(np.isfinite(u_mean + v_mean), 0.0, np.nan)
        return u_mean, v_mean, zeros, zeros.copy()
    sigma_speed = speed.std(axis=0, ddof=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        moving = speed > 0
        east = np.where(moving, u / np.where(moving, speed, 1.0), 0.0)
        north = np.where(moving, v / np.where(moving, speed, 1.0), 0.0)
        count = moving.sum(axis=0)
        resultant = np.hypot(east.sum(axis=0), north.sum(axis=0)) / np.maximum(count, 1)
        # R → 0 (directions all round the compass) gives an unbounded σ; cap R so σ stays finite.
        resultant = np.clip(resultant, 1e-12, 1.0)
        sigma_dir = np.degrees(np.sqrt(-2.0 * np.log(resultant)))
    sigma_dir = np.where(count > 0, sigma_dir, 0.0)
    sigma_dir = np.where(np.isfinite(sigma_speed), sigma_dir, np.nan)
    return u_mean, v_mean, sigma_speed, sigma_dir
