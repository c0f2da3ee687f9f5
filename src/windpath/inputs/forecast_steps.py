"""A mission's wind through the forecast's time axis: every step from the departure on, on the
planning grid, and the departure window of the mission file.

The first step read (the one nearest the departure) fixes the grid; each later step is read from
the same file, region, level and member and resampled onto the same cells, so the steps form one
:class:`~windpath.wind.forecast.WindForecast` whose times are seconds since 1970-01-01 UTC.
"""

from __future__ import annotations

import datetime as _dt
from dataclasses import dataclass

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


@dataclass(frozen=True)
class MissionForecast:
    """The forecast steps a mission may fly through.

    Attributes:
        forecast: the steps on the planning grid, times in seconds since 1970-01-01 UTC.
        times: ISO 8601 UTC time of each step.
        no_data: (rows, cols) cells without data in any step (land, missing values).
    """

    forecast: WindForecast
    times: tuple[str, ...]
    no_data: np.ndarray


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
    first, last = parse_time(data.times[0]), parse_time(data.times[-1])
    for key, value in zip(("earliest", "latest"), window):
        if not first <= parse_time(value) <= last:
            raise DataError(
                f"[mission] departure_window.{key} {value} is outside the file's times "
                f"{data.times[0]} .. {data.times[-1]} ({len(data.times)} steps)"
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
    """Every step of ``wind_file`` from the one read (``first``, resampled as ``first_wind``) on,
    on ``first_wind``'s cells; None when the file has a single step (or none).  ``first`` was read
    for ``departure`` (None: the first step).

    The step before ``first`` is read too when the departure falls between the two, so the wind
    at the departure is the one interpolated in time.  ``load_options`` and ``read_region`` are
    those ``first`` was read with; ``sigma_values`` the mission's own σ, applied to every step.
    """
    if first.n_times < 2 or first.time_used is None:
        return None
    all_times = [parse_time(t) for t in first.times]
    if any(b <= a for a, b in zip(all_times, all_times[1:])):
        raise DataError(f"the time axis of {first.path} does not increase: windpath plans through its steps in order")
    used = all_times.index(parse_time(first.time_used))
    if departure is not None and used > 0 and parse_time(departure) < all_times[used]:
        used -= 1
    fields, no_data = [], np.array(first_no_data, bool)
    for k in range(used, len(all_times)):
        if all_times[k] == parse_time(first.time_used):
            fields.append(first_wind)
            continue
        step = load_wind(wind_file, **load_options, **read_region, departure=all_times[k])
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
        fields.append(wind)
        no_data |= local.no_data
    times = [str(np.datetime_as_string(t, unit="s")) + "Z" for t in all_times[used:]]
    seconds = np.array([epoch_s(t) for t in times])
    no_data.flags.writeable = False
    return MissionForecast(WindForecast(tuple(fields), seconds), tuple(times), no_data)
