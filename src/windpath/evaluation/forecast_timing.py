"""Time and energy along a path flown through a forecast that changes in time.

The path is cut into the pieces of :func:`~windpath.evaluation.timing.time_along_polyline` (at
cell boundaries, the same for every step, the grid being one).  Each piece is flown in the wind
of the moment the aircraft is halfway along it (a midpoint rule in time, so a wind changing
steadily costs no first-order error): its ground speed is that of the two forecast steps around
that moment, interpolated linearly in time (the nearest step before the first and after the
last).  A piece is at most one cell long, so the clock moves little within it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from windpath.evaluation.timing import PathTiming, time_along_polyline
from windpath.vehicle.model import Vehicle
from windpath.wind.forecast import WindForecast

__all__ = ["ForecastTiming", "time_through_forecast"]


@dataclass(frozen=True)
class ForecastTiming:
    """A flight through a forecast.

    Attributes:
        timing: the flight, piece by piece (cumulative times from the departure).
        departure_s, arrival_s: clock times of leaving and of arriving (inf when it cannot be flown).
        steps_used: indices of the forecast steps whose wind the flight met, in order.
        held_s: seconds flown after the forecast's last step (its wind held), 0 when none.
    """

    timing: PathTiming
    departure_s: float
    arrival_s: float
    steps_used: tuple[int, ...]
    held_s: float


def time_through_forecast(
    forecast: WindForecast, vehicle: Vehicle, points_m, departure_s: float, *, wind_model: str = "interpolated"
) -> ForecastTiming:
    """Fly the polyline ``points_m`` ((n, 2) metres) at the vehicle's airspeed, leaving at ``departure_s``."""
    times = forecast.times_s
    speeds: dict[int, np.ndarray] = {}

    def ground_speeds(k: int) -> np.ndarray:
        if k not in speeds:
            speeds[k] = time_along_polyline(forecast.fields[k], vehicle, points_m, wind_model=wind_model).ground_speed_mps
        return speeds[k]

    base = time_along_polyline(forecast.fields[0], vehicle, points_m, wind_model=wind_model)
    speeds[0] = base.ground_speed_mps
    lengths = np.diff(base.cumulative_distance_m)
    clock = float(departure_s)
    used: set[int] = set()
    piece_times, piece_speeds = np.empty(lengths.size), np.empty(lengths.size)

    def speed_at(p: int, t: float) -> float:
        i, j, w = forecast.bracket(t)
        used.update(k for k, weight in ((i, 1.0 - w), (j, w)) if weight > 0)
        return float((1.0 - w) * ground_speeds(i)[p] + (w * ground_speeds(j)[p] if w > 0 else 0.0))

    for p, length in enumerate(lengths):
        g = speed_at(p, clock)
        if np.isfinite(g) and g > 0:
            g = speed_at(p, clock + 0.5 * length / g)  # the wind halfway along the piece
        if not (np.isfinite(g) and g > 0):
            piece_speeds[p:], piece_times[p:] = np.nan, np.inf
            break
        piece_speeds[p], piece_times[p] = g, length / g
        clock += length / g
    if lengths.size == 0:
        used.add(forecast.bracket(clock)[0])
    cumulative = np.concatenate([[0.0], np.cumsum(piece_times)])
    feasible = bool(np.all(np.isfinite(piece_times)))
    total = float(cumulative[-1]) if feasible else float("inf")
    timing = PathTiming(
        time_s=total,
        distance_m=base.distance_m,
        feasible=feasible,
        energy_wh=vehicle.energy_wh(total),
        points_m=base.points_m,
        cumulative_time_s=cumulative,
        cumulative_distance_m=base.cumulative_distance_m,
        cells=base.cells,
        ground_speed_mps=piece_speeds,
    )
    arrival = float(departure_s) + total
    held = max(0.0, arrival - float(times[-1])) if len(times) > 1 and feasible else 0.0
    return ForecastTiming(timing, float(departure_s), arrival, tuple(sorted(used)), held)
