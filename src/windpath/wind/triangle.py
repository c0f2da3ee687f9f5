"""The wind triangle: flying a given ground track through a wind.

To hold the track with unit vector t, the aircraft crabs into the wind so that the cross-track
component of its air velocity cancels the wind's.  The ground speed along the track is then

    g = w·t + sqrt(V² − (w × t)²),

defined only when |w × t| < V, and useful only when g > 0 (otherwise the wind pushes the
aircraft back faster than it can fly).  The paper's "drift neglected" is exactly this.
"""

from __future__ import annotations

import numpy as np

__all__ = ["track_ground_speed", "heading_for_track"]


def track_ground_speed(u_mps, v_mps, track_bearing_rad, airspeed_mps) -> np.ndarray:
    """Ground speed (m/s) along a track; NaN where the track cannot be held (see module doc)."""
    te, tn = np.sin(track_bearing_rad), np.cos(track_bearing_rad)
    along = np.asarray(u_mps) * te + np.asarray(v_mps) * tn
    cross = np.asarray(u_mps) * tn - np.asarray(v_mps) * te
    with np.errstate(invalid="ignore"):
        g = along + np.sqrt(np.asarray(airspeed_mps) ** 2 - cross**2)
    return np.where(np.isfinite(g) & (g > 0), g, np.nan)


def heading_for_track(u_mps, v_mps, track_bearing_rad, airspeed_mps) -> np.ndarray:
    """Heading bearing (radians) that holds the track; NaN where it cannot be held."""
    te, tn = np.sin(track_bearing_rad), np.cos(track_bearing_rad)
    cross = np.asarray(u_mps) * tn - np.asarray(v_mps) * te
    with np.errstate(invalid="ignore"):
        # the air velocity's cross-track part, V·sin(ψ − track), must cancel the wind's
        crab = -np.arcsin(cross / np.asarray(airspeed_mps))
    ok = np.isfinite(track_ground_speed(u_mps, v_mps, track_bearing_rad, airspeed_mps))
    return np.where(ok, (track_bearing_rad + crab) % (2 * np.pi), np.nan)
