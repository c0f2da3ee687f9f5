"""A wind forecast with a time axis: a sequence of :class:`~windpath.wind.field.WindField` at given times.

Between two forecast steps the mean wind (u, v) and its σ are interpolated linearly in time;
before the first step and after the last one the nearest step holds.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from windpath.errors import InvalidParameterError
from windpath.wind.field import WindField

__all__ = ["WindForecast"]


@dataclass(frozen=True)
class WindForecast:
    """Wind fields on one grid at increasing times.

    Attributes:
        fields: the T ≥ 1 fields, all on the same grid (shape, cell size, origin).
        times_s: (T,) strictly increasing valid times, seconds (any epoch; plans use the same).
    """

    fields: tuple[WindField, ...]
    times_s: np.ndarray

    def __post_init__(self) -> None:
        fields = tuple(self.fields)
        if not fields or not all(isinstance(f, WindField) for f in fields):
            raise InvalidParameterError("a forecast needs at least one WindField")
        times = np.asarray(self.times_s, dtype=np.float64).ravel()
        if times.shape != (len(fields),):
            raise InvalidParameterError(f"times_s must give one time per field: {len(fields)} fields, {times.size} times")
        if not np.all(np.isfinite(times)) or np.any(np.diff(times) <= 0):
            raise InvalidParameterError("forecast times_s must be finite and strictly increasing")
        first = fields[0]
        for i, f in enumerate(fields[1:], start=1):
            if (f.shape, f.cell_size_m, f.origin_x_m, f.origin_y_m) != (
                first.shape, first.cell_size_m, first.origin_x_m, first.origin_y_m
            ):
                raise InvalidParameterError(f"forecast field {i} is not on the grid of field 0")
        times = times.copy()
        times.flags.writeable = False
        object.__setattr__(self, "fields", fields)
        object.__setattr__(self, "times_s", times)

    @classmethod
    def from_arrays(
        cls,
        u_mps,
        v_mps,
        times_s,
        *,
        sigma_speed_mps=0.0,
        sigma_direction_deg=0.0,
        cell_size_m: float = 1000.0,
        origin_x_m: float = 0.0,
        origin_y_m: float = 0.0,
    ) -> "WindForecast":
        """From (T, rows, cols) arrays of u and v (m/s); σ scalars or (rows, cols), held in time."""
        u = np.asarray(u_mps, dtype=np.float64)
        v = np.asarray(v_mps, dtype=np.float64)
        if u.ndim != 3 or u.shape != v.shape:
            raise InvalidParameterError(f"u_mps and v_mps must both be (T, rows, cols), got {u.shape} and {v.shape}")
        shape = u.shape[1:]
        s_speed = np.broadcast_to(np.asarray(sigma_speed_mps, dtype=np.float64), shape)
        s_dir = np.broadcast_to(np.asarray(sigma_direction_deg, dtype=np.float64), shape)
        fields = tuple(
            WindField(u[i], v[i], s_speed, s_dir, cell_size_m=cell_size_m, origin_x_m=origin_x_m, origin_y_m=origin_y_m)
            for i in range(u.shape[0])
        )
        return cls(fields, times_s)

    @classmethod
    def steady(cls, wind: WindField, time_s: float = 0.0) -> "WindForecast":
        """A forecast that never changes."""
        return cls((wind,), np.array([time_s]))

    @property
    def shape(self) -> tuple[int, int]:
        return self.fields[0].shape

    @property
    def cell_size_m(self) -> float:
        return self.fields[0].cell_size_m

    @property
    def start_s(self) -> float:
        return float(self.times_s[0])

    @property
    def end_s(self) -> float:
        return float(self.times_s[-1])

    @property
    def max_speed_mps(self) -> float:
        return max(f.max_speed_mps for f in self.fields)

    def bracket(self, time_s: float) -> tuple[int, int, float]:
        """(i, j, w): the wind at ``time_s`` is (1 − w)·step i + w·step j — the nearest step before
        the first and after the last (also for an infinite time)."""
        times = self.times_s
        if time_s <= times[0]:
            return 0, 0, 0.0
        if time_s >= times[-1]:
            last = len(times) - 1
            return last, last, 0.0
        i = int(np.searchsorted(times, time_s, side="right")) - 1
        return i, i + 1, float((time_s - times[i]) / (times[i + 1] - times[i]))

    def at(self, time_s: float) -> WindField:
        """The field at ``time_s``: linear in time between steps, the nearest step outside them."""
        if not np.isfinite(time_s):
            raise InvalidParameterError(f"time_s must be finite, got {time_s}")
        i, j, w = self.bracket(time_s)
        if w == 0.0:
            return self.fields[i]
        a, b = self.fields[i], self.fields[j]
        return WindField(
            (1 - w) * a.u_mps + w * b.u_mps,
            (1 - w) * a.v_mps + w * b.v_mps,
            (1 - w) * a.sigma_speed_mps + w * b.sigma_speed_mps,
            (1 - w) * a.sigma_direction_deg + w * b.sigma_direction_deg,
            cell_size_m=a.cell_size_m,
            origin_x_m=a.origin_x_m,
            origin_y_m=a.origin_y_m,
        )

    @staticmethod
    def of(winds: "WindForecast | Sequence[WindField]", times_s=None) -> "WindForecast":
        """Accept a forecast, or a sequence of fields with their times."""
        if isinstance(winds, WindForecast):
            return winds
        if times_s is None:
            raise InvalidParameterError("give times_s (seconds) for a sequence of wind fields")
        return WindForecast(tuple(winds), times_s)
