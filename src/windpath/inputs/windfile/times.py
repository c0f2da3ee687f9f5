"""Times: parsing a departure, reading a file's time axis, picking the nearest step."""

from __future__ import annotations

import datetime as _dt

import numpy as np

from windpath.errors import DataError
from windpath.inputs.windfile.axes import coord_of

__all__ = ["DepartureOutsideTimes", "iso", "parse_time", "select_time", "times_along"]


class DepartureOutsideTimes(DataError):
    """A departure before the file's first time step or after its last; ``span`` names them."""

    def __init__(self, departure: np.datetime64, times: np.ndarray) -> None:
        self.span = f"{iso(times.min())} .. {iso(times.max())} ({times.size} steps)"
        super().__init__(f"departure {iso(departure)} is outside the file's times {self.span}")


def parse_time(value) -> np.datetime64:
    """A departure time (datetime, date or ISO 8601 string; naive means UTC) as datetime64[s] UTC."""
    if isinstance(value, np.datetime64):
        return value.astype("datetime64[s]")
    if isinstance(value, str):
        text = value.strip()
        if text.endswith(("Z", "z")):
            text = text[:-1] + "+00:00"
        try:
            value = _dt.datetime.fromisoformat(text)
        except ValueError as exc:
            raise DataError(f"departure time {value!r} is not an ISO 8601 time such as 2026-12-14T06:00:00Z") from exc
    if isinstance(value, _dt.datetime):
        if value.tzinfo is not None:
            value = value.astimezone(_dt.timezone.utc).replace(tzinfo=None)
        return np.datetime64(value.replace(microsecond=0), "s")
    if isinstance(value, _dt.date):
        return np.datetime64(value, "s")
    raise DataError(f"departure time {value!r} is not a date and time")


def iso(t: np.datetime64) -> str:
    return str(np.datetime_as_string(t.astype("datetime64[s]"), unit="s")) + "Z"


def times_along(ds, var, dim) -> np.ndarray:
    """The dates of ``var``'s time axis ``dim`` as datetime64[s]; DataError when it holds no
    dates or one date twice (which of the two fields is the forecast could not be told)."""
    times = _dates_along(ds, var, dim)
    unique, counts = np.unique(times, return_counts=True)
    if np.any(counts > 1):
        raise DataError(
            f"the time axis {dim!r} holds {iso(unique[np.argmax(counts > 1)])} {int(counts.max())} times: "
            "which of them is the forecast cannot be told; keep one field per time"
        )
    return times


def _dates_along(ds, var, dim) -> np.ndarray:
    coord = coord_of(ds, var, dim)
    candidates = []
    if "valid_time" in var.coords and var.coords["valid_time"].dims == (dim,):
        candidates.append(var.coords["valid_time"].values)
    if coord is not None:
        candidates.append(coord.values)
    for values in candidates:
        values = np.asarray(values)
        if values.dtype == object and values.size and all(hasattr(v, "calendar") for v in values.reshape(-1)):
            return _calendar_dates(values.reshape(-1), dim)
        if np.issubdtype(values.dtype, np.datetime64):
            return values.astype("datetime64[s]")
        if np.issubdtype(values.dtype, np.timedelta64) and "time" in ds.coords and ds["time"].ndim == 0:
            return (np.asarray(ds["time"].values).astype("datetime64[s]") + values).astype("datetime64[s]")
    raise DataError(
        f"the time axis {dim!r} does not hold dates (check its units attribute, e.g. 'hours since 1970-01-01')"
    )


def _calendar_dates(values, dim) -> np.ndarray:
    """cftime dates (what xarray decodes a ``noleap``, ``360_day``, ``julian``... axis into) as
    datetime64[s], by their calendar fields: the date and time a model's clock shows, which is
    what a departure names (two steps that straddle a 29 February the model's calendar lacks
    come out a day further apart)."""
    out = []
    for t in values:
        try:
            out.append(np.datetime64(_dt.datetime(t.year, t.month, t.day, t.hour, t.minute, t.second), "s"))
        except ValueError:
            raise DataError(
                f"the time axis {dim!r} is on the {t.calendar!r} calendar, whose date {t.year:04d}-{t.month:02d}-"
                f"{t.day:02d} the standard calendar lacks; plan within dates both calendars hold"
            ) from None
    return np.array(out, dtype="datetime64[s]")


def select_time(ds, var, dim, departure):
    """(index or None, time used as datetime64 or None, every time step as datetime64)."""
    if dim is None:
        for name in ("valid_time", "time"):
            if name in var.coords and var.coords[name].ndim == 0:
                value = np.asarray(var.coords[name].values)
                if value.dtype == object and hasattr(value.item(), "calendar"):
                    value = _calendar_dates(value.reshape(-1), name)[0]
                if np.issubdtype(value.dtype, np.datetime64):
                    t = value.astype("datetime64[s]")
                    if departure is not None and parse_time(departure) != t:
                        raise DataError(
                            f"departure {iso(parse_time(departure))} is not covered: the file holds one time, {iso(t)}"
                        )
                    return None, t, np.array([t])
        return None, None, np.array([], dtype="datetime64[s]")
    times = times_along(ds, var, dim)
    if departure is None:
        return 0, times[0], times
    t = parse_time(departure)
    if t < times.min() or t > times.max():
        raise DepartureOutsideTimes(t, times)
    index = int(np.argmin(np.abs((times - t).astype(np.int64))))
    return index, times[index], times
