"""Compass bearings and the eight grid directions.

Inside windpath a bearing is measured clockwise from north (x east, y north): a unit vector
with bearing b is ``(sin b, cos b)``.  Actions and neighbours share one numbering:
0..7 = N, NE, E, SE, S, SW, W, NW, i.e. bearing ``45° · k``.
"""

from __future__ import annotations

import numpy as np

N_DIRECTIONS = 8
DIRECTION_NAMES = ("N", "NE", "E", "SE", "S", "SW", "W", "NW")
#: bearing of direction k, radians, shape (8,)
DIRECTION_BEARINGS_RAD = np.arange(N_DIRECTIONS) * (np.pi / 4)
#: grid offset of neighbour k as (d_row, d_col); rows grow northward, columns eastward
NEIGHBOUR_OFFSETS = np.array(
    [(1, 0), (1, 1), (0, 1), (-1, 1), (-1, 0), (-1, -1), (0, -1), (1, -1)], dtype=np.int64
)


def wrap_pi(angle_rad):
    """Wrap angles to [-π, π)."""
    return (np.asarray(angle_rad) + np.pi) % (2 * np.pi) - np.pi


def bearing_rad(dx, dy):
    """Bearing (radians in [0, 2π)) of the vector (dx east, dy north)."""
    return np.arctan2(dx, dy) % (2 * np.pi)


def bearing_deg(dx, dy):
    """Compass bearing in degrees [0, 360) of the vector (dx east, dy north)."""
    return np.degrees(bearing_rad(dx, dy))


def unit_vector(bearing):
    """(east, north) components of the unit vector with the given bearing in radians."""
    return np.sin(bearing), np.cos(bearing)
