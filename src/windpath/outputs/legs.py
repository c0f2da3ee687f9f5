"""Leg by leg: what the vehicle does between two waypoints of a planned route (for tooltips and
tables): track and heading, speed through the air or water, ground speed, time and energy.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from windpath.angles import bearing_deg
from windpath.wind.triangle import track_ground_speed

__all__ = ["Leg", "route_legs"]


@dataclass(frozen=True)
class Leg:
    """One leg of a route.

    Attributes:
        index: 0-based leg number (from waypoint ``index`` to ``index + 1``).
        track_deg: compass bearing of the leg over the ground, degrees clockwise from north.
        heading_deg: heading the vehicle holds to make good the track in the wind (or current)
            of the cell at the leg's middle, degrees; NaN where the track cannot be held there.
        speed_mps: speed through the air (or water), m/s.
        ground_speed_mps: mean ground speed (leg length / leg time), m/s.
        time_s: time along the leg, seconds; distance_m: its length, metres.
        energy_wh: battery energy of the leg at ``speed_mps``, Wh.
    """

    index: int
    track_deg: float
    heading_deg: float
    speed_mps: float
    ground_speed_mps: float
    time_s: float
    distance_m: float
    energy_wh: float


def route_legs(points_m, timing, leg_speeds_mps, wind, vehicle) -> tuple[Leg, ...]:
    """The legs of the route through ``points_m`` ((n, 2) x, y metres) flown as ``timing``.

    ``timing`` is the route's :class:`~windpath.evaluation.timing.PathTiming` (its piece
    boundaries include every waypoint); ``leg_speeds_mps`` the (n − 1,) speed of each leg.
    Returns () when the route has no timing (not flyable).
    """
    points = np.asarray(points_m, dtype=float).reshape(-1, 2)
    if timing is None or len(points) < 2:
        return ()
    bounds = np.asarray(timing.points_m, dtype=float)
    cum_t = np.asarray(timing.cumulative_time_s, dtype=float)
    # the boundary index of each waypoint, found in order (the pieces run start to goal)
    at, j = [], 0
    for p in points:
        hits = np.flatnonzero(np.all(np.abs(bounds[j:] - p) <= 1e-6 * max(1.0, float(np.abs(p).max())), axis=1))
        j = j + int(hits[0]) if hits.size else j
        at.append(j)
    speeds = np.broadcast_to(np.asarray(leg_speeds_mps, dtype=float), (len(points) - 1,))
    legs = []
    for k, (p0, p1) in enumerate(zip(points[:-1], points[1:])):
        d = p1 - p0
        length = float(np.hypot(*d))
        time = float(cum_t[at[k + 1]] - cum_t[at[k]]) if at[k + 1] > at[k] else 0.0
        track = float(bearing_deg(d[0], d[1]))
        row, col = wind.cell_of(*(0.5 * (p0 + p1)))
        rows, cols = wind.shape
        heading = float("nan")
        if 0 <= row < rows and 0 <= col < cols and length > 0:
            u, v = float(wind.u_mps[row, col]), float(wind.v_mps[row, col])
            g = float(track_ground_speed(u, v, np.radians(track), speeds[k]))
            if np.isfinite(g):
                heading = float(bearing_deg(g * d[0] / length - u, g * d[1] / length - v))
        legs.append(Leg(
            index=k,
            track_deg=track,
            heading_deg=heading,
            speed_mps=float(speeds[k]),
            ground_speed_mps=length / time if time > 0 else float("nan"),
            time_s=time,
            distance_m=length,
            energy_wh=float(vehicle.energy_wh(time, float(speeds[k]))),
        ))
    return tuple(legs)
