"""A mission's wind through the forecast's time axis: every step from the departure on, on the
planning grid, and the departure window of the mission file.

The first step read (the one nearest the departure) fixes the grid; each other step is read from
the same file, region, level and member when a plan first needs it and resampled onto the same
cells, so the steps form one :class:`~windpath.wind.forecast.WindForecast` whose times are
seconds since 1970-01-01 UTC.
"""

from __future__ import annotations

import datetime as _dt
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from windpath.errors import DataError
from windpath.inputs.geo import LocalGrid, resample_wind
from windpath.inputs.windfile.loader import load_wind, parse_time
from windpath.inputs.windfile.winddata import WindData
from windpath.wind.field import WindField
from windpath.wind.forecast import WindForecast

__all__ = ["MissionForecast", "check_window_covered", "departure_window", "epoch_s", "iso_of_epoch", "load_forecast_steps"]


def epoch_s(value) -> float:
    """Seconds since 1970-01-01 UTC of a time (ISO string, datetime or datetime64)."""
    return float(parse_time(value).astype("datetime64[s]").astype(np.int64))


def iso_of_epoch(seconds: float) -> str:
    """ISO 8601 UTC ("2026-12-14T06:00:00Z") of seconds since 1970-01-01 UTC, to the second."""
    return str(np.datetime_as_string(np.datetime64(int(round(seconds)), "s"), unit="s")) + "Z"


@dataclass(frozen=True, eq=False)
class MissionForecast:
    """The forecast steps a mission may fly through, each read from the file when first needed
    (a five-day hourly file holds 120 steps; a one-hour flight needs two).

    Attributes:
        times: ISO 8601 UTC time of each step, from the step at or before the departure on.
        times_s: (T,) the same times in seconds since 1970-01-01 UTC.
    """

    times: tuple[str, ...]
    times_s: np.ndarray
    _load: Callable[[int], tuple[WindField, np.ndarray]] = field(repr=False)
    _cache: dict = field(default_factory=dict, repr=False)

    def step(self, k: int) -> tuple[WindField, np.ndarray]:
        """(wind on the planning grid, (rows, cols) cells without data) of step ``k``."""
        if k not in self._cache:
            self._cache[k] = self._load(k)
        return self._cache[k]

    def until(self, end_s: float) -> tuple[WindForecast, np.ndarray]:
        """The steps up to the first at or after ``end_s`` (all of them past the last), and the
        cells without data in any of them."""
        last = min(int(np.searchsorted(self.times_s, end_s, side="left")), len(self.times) - 1)
        steps = [self.step(k) for k in range(last + 1)]
        no_data = np.logical_or.reduce([nd for _, nd in steps])
        return WindForecast(tuple(w for w, _ in steps), self.times_s[: last + 1]), no_data

    @property
    def forecast(self) -> WindForecast:
        """Every step (all read)."""
        return self.until(np.inf)[0]


def departure_window(mission_t: dict) -> tuple[str, str] | None:
    """[mission] departure_window = { earliest = …, latest = … } as ISO UTC times, or None."""
    window = mission_t.get("departure_window")
    if window is None:
        return None
    if not isinstance(window, dict) or set(window) != {"earliest", "latest"}:
        raise DataError(
            "[mission] departure_window must be a table { earliest = 2026-12-14T06:00:00Z, latest = 2026-12-14T12:00:00Z }"
        )
    if "departure" in mission_t:
        raise DataError("[mission] gives both departure and departure_window: keep one")
    ends = []
    for key in ("earliest", "latest"):
        value = window[key]
        if not isinstance(value, (str, _dt.datetime, _dt.date)):
            raise DataError(f"[mission] departure_window.{key} must be a date-time such as 2026-12-14T06:00:00Z")
        ends.append(str(np.datetime_as_string(parse_time(value), unit="s")) + "Z")
    if parse_time(ends[1]) < parse_time(ends[0]):
        raise DataError(f"[mission] departure_window runs backwards: latest {ends[1]} is before earliest {ends[0]}")
    return ends[0], ends[1]


def check_window_covered(data: WindData, window: tuple[str, str]) -> None:
    """DataError unless the file's times cover the whole departure window."""
    if not data.times:
        raise DataError("[mission] departure_window needs a wind file with a time axis; this one has none")
    first, last = min(data.times), max(data.times)  # ISO UTC strings sort as their times
    for key, value in zip(("earliest", "latest"), window):
        if not parse_time(first) <= parse_time(value) <= parse_time(last):
            raise DataError(
                f"[mission] departure_window.{key} {value} is outside the file's times "
                f"{first} .. {last} ({len(data.times)} steps)"
            )


def load_forecast_steps(
    first: WindData,
    first_wind: WindField,
    first_no_data: np.ndarray,
    wind_file,
    load_options: dict,
    read_region: dict,
    grid: LocalGrid,
    *,
    departure=None,
    sigma_values: dict,
) -> MissionForecast | None:
    """The steps of ``wind_file`` from the one read (``first``, resampled as ``first_wind``) on,
    on ``first_wind``'s cells, each read when first asked for; None when the file has a single
    step (or none).  ``first`` was read for ``departure`` (None: the first step).

    The step before ``first`` is read too when the departure falls between the two, so the wind
    at the departure is the one interpolated in time.  ``load_options`` and ``read_region`` are
    those ``first`` was read with; ``sigma_values`` the mission's own σ, applied to every step.
    """
    if first.n_times < 2 or first.time_used is None:
        return None
    all_times = sorted({parse_time(t) for t in first.times})  # each step is read by its time
    if len(all_times) < 2:
        return None
    used = all_times.index(parse_time(first.time_used))
    if departure is not None and used > 0 and parse_time(departure) < all_times[used]:
        used -= 1
    nearest = all_times.index(parse_time(first.time_used))

    def load(k: int) -> tuple[WindField, np.ndarray]:
        index = used + k
        if index == nearest:
            return first_wind, np.array(first_no_data, bool)
        step = load_wind(wind_file, **load_options, **read_region, departure=all_times[index])
        local = resample_wind(
            step, grid, origin_x_m=first_wind.origin_x_m, origin_y_m=first_wind.origin_y_m,
            shape=first_wind.shape, cell_size_m=first_wind.cell_size_m,
        )
        wind = local.wind
        if sigma_values:
            wind = wind.with_sigma(
                sigma_values.get("sigma_speed_mps", wind.sigma_speed_mps),
                sigma_values.get("sigma_direction_deg", wind.sigma_direction_deg),
            )
        return wind, np.array(local.no_data, bool)

    times = [str(np.datetime_as_string(t, unit="s")) + "Z" for t in all_times[used:]]
    seconds = np.array([epoch_s(t) for t in times])
    seconds.flags.writeable = False
    return MissionForecast(tuple(times), seconds, load)
