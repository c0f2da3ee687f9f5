"""One route flown in every member of an ensemble: how often it arrives, and its spread of time and energy.

A route *arrives* in a member when every piece of it can be flown in that member's field and the
energy it needs there fits the battery.  Where it does not arrive its time counts as infinite, so
a statistic over the members is infinite as soon as it reaches a member that fails (the mean at
once, the 95th percentile once more than 5 % fail, the worst at the first): a route that may not
arrive is never better than one that always does.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from windpath.errors import InvalidParameterError

__all__ = ["STATISTICS", "FlightSpread", "spread_of_flights", "percentile"]

#: the statistics of a :class:`FlightSpread` (each a dict key of ``time_s`` and ``energy_wh``)
STATISTICS = ("mean", "p5", "p50", "p95", "worst")


def percentile(values, q: float) -> float:
    """The ``q``-th percentile (0..100) of ``values``, linear between order statistics (numpy's
    default), with +inf values allowed: a percentile that falls on or beyond an infinite value
    is infinite, one below every infinite value is finite (numpy gives NaN there)."""
    v = np.sort(np.asarray(values, dtype=np.float64).ravel())
    if v.size == 0 or np.isnan(v).any():
        raise InvalidParameterError("a percentile needs at least one value and no NaN")
    pos = (v.size - 1) * float(q) / 100.0
    lo, hi = math.floor(pos), math.ceil(pos)
    frac = pos - lo
    if frac == 0.0 or v[lo] == v[hi]:
        return float(v[lo])
    if not math.isfinite(v[hi]):
        return math.inf
    return float(v[lo] + (v[hi] - v[lo]) * frac)


def _stats(values: np.ndarray) -> dict[str, float]:
    # the mean is kept within the values' range (rounding could put the mean of equal values below them)
    mean = float(np.clip(values.mean(), values.min(), values.max())) if np.isfinite(values).all() else math.inf
    return {
        "mean": mean,
        "p5": percentile(values, 5.0),
        "p50": percentile(values, 50.0),
        "p95": percentile(values, 95.0),
        "worst": float(values.max()),
    }


@dataclass(frozen=True)
class FlightSpread:
    """One route across the members.

    Attributes:
        arrived: (members,) bool, the route arrives in each member (module docstring).
        time_s, energy_wh: statistic → value across the members (:data:`STATISTICS`); inf when
            a member counted fails.  Energy is the energy flown even where it exceeds the battery
            (inf only where the route cannot be flown).
        worst_battery_margin_wh: the battery's capacity less the most energy any member needs
            (negative when some member needs more than it holds; inf with no battery limit,
            −inf when some member cannot fly the route at all).
    """

    arrived: np.ndarray
    time_s: dict
    energy_wh: dict
    worst_battery_margin_wh: float

    @property
    def arrival_share(self) -> float:
        """Share of the members in which the route arrives, 0..1."""
        return float(self.arrived.mean())

    @property
    def time_spread_s(self) -> float:
        """95th less 5th percentile of the time (0 when every member flies it alike)."""
        return self.time_s["p95"] - self.time_s["p5"]


def spread_of_flights(times_s, energies_wh, battery_wh: float) -> FlightSpread:
    """The :class:`FlightSpread` of a route flown in each member: ``times_s``, ``energies_wh``
    (members,) of those flights (inf where a piece cannot be flown), against ``battery_wh``."""
    times = np.asarray(times_s, dtype=np.float64).ravel()
    energies = np.asarray(energies_wh, dtype=np.float64).ravel()
    if times.shape != energies.shape or times.size == 0:
        raise InvalidParameterError(f"need one time and one energy per member, got {times.size} and {energies.size}")
    flyable = np.isfinite(times) & np.isfinite(energies)
    arrived = flyable & (energies <= battery_wh)
    energy = np.where(flyable, energies, math.inf)
    return FlightSpread(
        arrived=arrived,
        time_s=_stats(np.where(arrived, times, math.inf)),
        energy_wh=_stats(energy),
        worst_battery_margin_wh=float(battery_wh - energy.max()) if math.isfinite(battery_wh) else math.inf,
    )
