"""One time slice of the time-expanded MDP: where each action goes and how long each leg takes.

Action a (0..7) flies the track toward neighbour a (the autopilot crabs into the wind, as
:mod:`windpath.costs`).  With ``spread`` > 0 it enters neighbour a with probability 1 − spread and
each of the two neighbours beside it with spread / 2 — a small-noise model around the intended
leg.  Mass on a neighbour whose leg cannot be flown in that wind is dropped and the rest
renormalised; an action without flyable mass is not offered.  The clock advances by the leg time
of the neighbour actually entered.
"""

from __future__ import annotations

import numpy as np

from ..angles import N_DIRECTIONS
from ..costs import neighbour_leg_times
from ..errors import InvalidParameterError
from ..wind import WindField

__all__ = ["track_slice", "check_spread"]


def check_spread(spread: float) -> float:
    spread = float(spread)
    if not (0.0 <= spread < 1.0):
        raise InvalidParameterError(f"spread must lie in [0, 1), got {spread}")
    return spread


def track_slice(wind: WindField, airspeed_mps: float, spread: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """(transitions (rows, 8, 8, cols) float32, leg_times_s (rows, 8, cols) float64) in ``wind``.

    ``leg_times_s`` is inf where a leg cannot be flown; transitions of an action not offered are 0.
    """
    spread = check_spread(spread)
    times = neighbour_leg_times(wind, airspeed_mps)  # (rows, 8, cols)
    flyable = np.isfinite(times)
    rows, _, cols = times.shape
    masses = np.zeros((rows, N_DIRECTIONS, N_DIRECTIONS, cols))
    for a in range(N_DIRECTIONS):
        for k, p in ((a, 1.0 - spread), ((a + 1) % N_DIRECTIONS, spread / 2), ((a - 1) % N_DIRECTIONS, spread / 2)):
            if p > 0:
                masses[:, a, k, :] += np.where(flyable[:, k, :], p, 0.0)
    total = masses.sum(axis=2, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        masses = np.where(total > 0, masses / total, 0.0)
    # the intended leg itself must be flyable, otherwise the action is not offered
    intended = flyable[:, :, :]  # (rows, a, cols): neighbour a's leg is the action's own
    masses *= intended[:, :, None, :]
    return masses.astype(np.float32), times
