"""Time to fly from a cell to each of its 8 neighbours, holding the track (wind triangle).

The leg from the centre of cell s to the centre of neighbour k has length h (or h√2 on a diagonal)
and bearing 45°·k.  Its first half lies in s and its second half in the neighbour, so

    t(s → k) = (d_k / 2) / g(s, θ_k) + (d_k / 2) / g(n_k, θ_k),

where g is the ground speed along the track (:func:`~windpath.wind.triangle.track_ground_speed`).
This is exactly the time :func:`~windpath.evaluation.timing.time_along_cells` gives for a grid path, so a
planner minimising these times and the evaluation agree.  The second half of a leg that leaves
the grid is flown in the cell's own wind (such legs are failures in the MDP anyway).
"""

from __future__ import annotations

import numpy as np

from windpath.angles import DIRECTION_BEARINGS_RAD, N_DIRECTIONS, NEIGHBOUR_OFFSETS
from windpath.wind.field import WindField
from windpath.wind.triangle import track_ground_speed

__all__ = ["leg_lengths_m", "neighbour_leg_times"]


def leg_lengths_m(cell_size_m: float) -> np.ndarray:
    """(8,) length of the leg to each neighbour, metres."""
    return cell_size_m * np.hypot(NEIGHBOUR_OFFSETS[:, 0], NEIGHBOUR_OFFSETS[:, 1])


def _shift(field: np.ndarray, d_row: int, d_col: int) -> np.ndarray:
    """field[r + d_row, c + d_col], with the cell's own value where that lies off the grid."""
    rows, cols = field.shape
    r = np.clip(np.arange(rows) + d_row, 0, rows - 1)
    c = np.clip(np.arange(cols) + d_col, 0, cols - 1)
    out = field[np.ix_(r, c)]
    off = np.zeros((rows, cols), bool)
    off[(np.arange(rows) + d_row < 0) | (np.arange(rows) + d_row >= rows), :] = True
    off[:, (np.arange(cols) + d_col < 0) | (np.arange(cols) + d_col >= cols)] = True
    return np.where(off, field, out)


def neighbour_leg_times(wind: WindField, airspeed_mps: float) -> np.ndarray:
    """(rows, 8, cols) seconds to fly each leg on the mean wind; ``inf`` where it cannot be flown."""
    rows, cols = wind.shape
    lengths = leg_lengths_m(wind.cell_size_m)
    out = np.empty((rows, N_DIRECTIONS, cols))
    for k in range(N_DIRECTIONS):
        d_row, d_col = NEIGHBOUR_OFFSETS[k]
        theta = DIRECTION_BEARINGS_RAD[k]
        g_here = track_ground_speed(wind.u_mps, wind.v_mps, theta, airspeed_mps)
        g_there = track_ground_speed(
            _shift(wind.u_mps, d_row, d_col), _shift(wind.v_mps, d_row, d_col), theta, airspeed_mps
        )
        t = 0.5 * lengths[k] / g_here + 0.5 * lengths[k] / g_there
        out[:, k, :] = np.where(np.isfinite(t), t, np.inf)
    return out
