"""Read wind and current fields from NetCDF (and GRIB) files through xarray.

The loader finds the vector components, picks one time, level and member (or reduces an
ensemble to its mean and spread), converts units to m/s, turns latitudes south-to-north and
longitudes into one continuous increasing range, and returns a :class:`WindData`.
"""

from __future__ import annotations

import datetime as _dt
import math
from pathlib import Path

import numpy as np

from ..errors import DataError
from . import names as N
from .ensemble import ensemble_mean_and_spread
from .units import speed_factor_to_mps
from .winddata import WindData

__all__ = ["load_wind", "open_wind_dataset", "parse_time"]

GRIB_SUFFIXES = (".grib", ".grb", ".grib2", ".grb2", ".grib1", ".grb1")


# ---- opening ------------------------------------------------------------------------------
def open_wind_dataset(path):
    """Open a NetCDF or GRIB file as an xarray Dataset; DataError naming the path on failure."""
    import xarray as xr

    path = Path(path)
    if not path.exists():
        raise DataError(f"wind file not found: {path}")
    if not path.is_file():
        raise DataError(f"wind file is not a file: {path}")
    if path.suffix.lower() in GRIB_SUFFIXES:
        try:
            import cfgrib  # noqa: F401  (an optional extra; only GRIB files need it)
        except ImportError as exc:
            raise DataError(
                f"{path} is a GRIB file; reading GRIB needs the optional extra: pip install 'windpath[grib]'"
            ) from exc
        engines = ["cfgrib"]
    else:
        engines = [None, "h5netcdf", "netcdf4", "scipy"]
    errors = []
    for engine in engines:
        try:
            kwargs = {"engine": engine} if engine else {}
            if engine == "cfgrib":
                kwargs["backend_kwargs"] = {"indexpath": ""}
            return xr.open_dataset(path, decode_timedelta=True, **kwargs)
        except Exception as exc:  # each backend fails in its own way on a file it cannot read
            errors.append(f"{engine or 'auto'}: {exc}")
    raise DataError(f"cannot read wind file {path}: " + "; ".join(errors[:2]).replace("\n", " "))


# ---- times --------------------------------------------------------------------------------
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


def _iso(t: np.datetime64) -> str:
    return str(np.datetime_as_string(t.astype("datetime64[s]"), unit="s")) + "Z"


# ---- finding variables ---------------------------------------------------------------------
def _data_vars(ds):
    return {str(name): ds[name] for name in ds.data_vars if ds[name].ndim >= 2}


def _find_pairs(ds) -> list[tuple[str, str]]:
    variables = _data_vars(ds)
    pairs: list[tuple[str, str]] = []
    by_std = {}
    for name, var in variables.items():
        std = str(var.attrs.get("standard_name", "")).strip().lower()
        if std:
            by_std.setdefault(std, name)
    for east, north in N.STANDARD_NAME_PAIRS:
        if east in by_std and north in by_std:
            pairs.append((by_std[east], by_std[north]))
    lower = {name.lower(): name for name in variables}
    for east, north in N.NAME_PAIRS:
        if east in lower and north in lower:
            pair = (lower[east], lower[north])
            if pair not in pairs:
                pairs.append(pair)
    return pairs


def _partner_of(ds, u_name: str) -> str | None:
    variables = _data_vars(ds)
    std = str(ds[u_name].attrs.get("standard_name", "")).lower()
    for east, north in N.STANDARD_NAME_PAIRS:
        if std == east:
            for name, var in variables.items():
                if str(var.attrs.get("standard_name", "")).lower() == north:
                    return name
    lowered = u_name.lower()
    for east, north in N.NAME_PAIRS:
        if lowered == east:
            for name in variables:
                if name.lower() == north:
                    return name
    for i in [lowered.find("u"), lowered.rfind("u")]:
        if i >= 0:
            guess = u_name[:i] + ("V" if u_name[i] == "U" else "v") + u_name[i + 1 :]
            if guess in variables:
                return guess
    return None


def _pick_components(ds, u_name, v_name):
    variables = _data_vars(ds)
    listing = ", ".join(sorted(variables)) or "none"
    if u_name is not None:
        if u_name not in ds.variables:
            raise DataError(f"variable {u_name!r} (u) is not in the file; its variables are: {listing}")
        if v_name is None:
            v_name = _partner_of(ds, u_name)
            if v_name is None:
                raise DataError(f"found {u_name!r} but no matching northward variable; name it with v = \"...\"")
        elif v_name not in ds.variables:
            raise DataError(f"variable {v_name!r} (v) is not in the file; its variables are: {listing}")
        others = [p for p in _find_pairs(ds) if p != (u_name, v_name)]
        return u_name, v_name, others
    if v_name is not None:
        raise DataError("v is named but u is not; name both components (u = \"...\", v = \"...\")")
    pairs = _find_pairs(ds)
    if not pairs:
        raise DataError(
            "no wind or current variables found: expected standard_name eastward_wind/northward_wind or "
            "eastward_sea_water_velocity/northward_sea_water_velocity, or names such as u/v, u10/v10, uo/vo, "
            f"water_u/water_v; the file has: {listing}. Name them with u = \"...\" and v = \"...\""
        )
    return pairs[0][0], pairs[0][1], pairs[1:]


# ---- classifying dimensions ----------------------------------------------------------------
def _attr(var, key) -> str:
    return str(var.attrs.get(key, "")).strip().lower()


def _coord(ds, var, dim):
    if dim in var.coords:
        return var.coords[dim]
    if dim in ds.variables:
        return ds[dim]
    return None


def _axis_kind(ds, var, dim) -> str:
    """One of 'lat', 'lon', 'y', 'x', 'time', 'level', 'member' or 'other' for a dimension."""
    name = dim.lower()
    coord = _coord(ds, var, dim)
    std = _attr(coord, "standard_name") if coord is not None else ""
    units = _attr(coord, "units") if coord is not None else ""
    axis = _attr(coord, "axis") if coord is not None else ""
    if std == "latitude" or units in N.LATITUDE_UNITS or name in N.LATITUDE_NAMES:
        return "lat"
    if std == "longitude" or units in N.LONGITUDE_UNITS or name in N.LONGITUDE_NAMES:
        return "lon"
    if std in ("projection_y_coordinate", "grid_latitude") or name in N.PROJECTED_Y_NAMES:
        return "y"
    if std in ("projection_x_coordinate", "grid_longitude") or name in N.PROJECTED_X_NAMES:
        return "x"
    if name in N.ENSEMBLE_NAMES or std == "realization":
        return "member"
    if std in ("time", "forecast_period") or axis == "t" or name in N.TIME_NAMES:
        return "time"
    if axis == "z" or (coord is not None and _attr(coord, "positive") in ("up", "down")):
        return "level"
    if name in N.LEVEL_NAMES or std in ("air_pressure", "depth", "height", "altitude"):
        return "level"
    if coord is not None and np.issubdtype(coord.dtype, np.datetime64):
        return "time"
    return "other"


def _classify(ds, var):
    kinds: dict[str, str] = {}
    for dim in var.dims:
        kind = _axis_kind(ds, var, dim)
        if kind != "other" and kind in kinds.values():
            raise DataError(f"variable {var.name!r} has two {kind} dimensions: {list(var.dims)}")
        kinds[dim] = kind
    by_kind = {kind: dim for dim, kind in kinds.items()}
    geographic = "lat" in by_kind and "lon" in by_kind
    projected = "y" in by_kind and "x" in by_kind
    if not (geographic or projected):
        raise DataError(
            f"variable {var.name!r} has dimensions {list(var.dims)}; windpath needs a latitude/longitude grid "
            "(1-D lat and lon coordinates) or a projected grid with x/y in metres"
        )
    for dim, kind in kinds.items():
        if kind == "other" and var.sizes[dim] > 1:
            raise DataError(f"variable {var.name!r} has a dimension {dim!r} of size {var.sizes[dim]} that windpath does not know")
    return by_kind, geographic


# ---- selections -----------------------------------------------------------------------------
def _times_along(ds, var, dim) -> np.ndarray:
    coord = _coord(ds, var, dim)
    candidates = []
    if "valid_time" in var.coords and var.coords["valid_time"].dims == (dim,):
        candidates.append(var.coords["valid_time"].values)
    if coord is not None:
        candidates.append(coord.values)
    for values in candidates:
        values = np.asarray(values)
        if np.issubdtype(values.dtype, np.datetime64):
            return values.astype("datetime64[s]")
        if np.issubdtype(values.dtype, np.timedelta64) and "time" in ds.coords and ds["time"].ndim == 0:
            return (np.asarray(ds["time"].values).astype("datetime64[s]") + values).astype("datetime64[s]")
    raise DataError(f"the time axis {dim!r} does not hold dates (check its units attribute, e.g. 'hours since 1970-01-01')")


def _select_time(ds, var, dim, departure):
    """(index or None, time used as datetime64 or None, every time step as datetime64)."""
    if dim is None:
        for name in ("valid_time", "time"):
            if name in var.coords and var.coords[name].ndim == 0:
                value = np.asarray(var.coords[name].values)
                if np.issubdtype(value.dtype, np.datetime64):
                    t = value.astype("datetime64[s]")
                    if departure is not None and parse_time(departure) != t:
                        raise DataError(
                            f"departure {_iso(parse_time(departure))} is not covered: the file holds one time, {_iso(t)}"
                        )
                    return None, t, np.array([t])
        return None, None, np.array([], dtype="datetime64[s]")
    times = _times_along(ds, var, dim)
    if departure is None:
        return 0, times[0], times
    t = parse_time(departure)
    first, last = times.min(), times.max()
    if t < first or t > last:
        raise DataError(
            f"departure {_iso(t)} is outside the file's times {_iso(first)} .. {_iso(last)} ({times.size} steps)"
        )
    index = int(np.argmin(np.abs((times - t).astype(np.int64))))
    return index, times[index], times


def _select_level(ds, var, dim, level):
    """(index or None, level value or None, every level value)."""
    if dim is None:
        if level is not None:
            raise DataError(f"level = {level} was asked for but variable {var.name!r} has no vertical level axis")
        return None, None, np.array([])
    coord = _coord(ds, var, dim)
    values = np.asarray(coord.values if coord is not None else np.arange(var.sizes[dim]), dtype=np.float64)
    if level is None:
        return 0, float(values[0]), values
    matches = np.flatnonzero(np.isclose(values, float(level), rtol=1e-6, atol=1e-6))
    if matches.size == 0:
        listing = ", ".join(f"{x:g}" for x in values[:20])
        raise DataError(f"level {level} is not in the file's {dim!r} axis; it has: {listing}")
    return int(matches[0]), float(values[matches[0]]), values


# ---- orientation ----------------------------------------------------------------------------
def _arrange_longitude(lon: np.ndarray, centre_lon: float | None):
    """Order and values of a longitude axis made increasing and continuous.

    Returns (index, values, is_global): ``data[..., index]`` is the data in the new order and
    ``values`` strictly increasing degrees.  A regional grid is cut at its largest gap (so a
    region across the antimeridian stays in one piece, e.g. 170 .. 190); a global grid is cut
    half a turn away from ``centre_lon`` (default: at 180°) and gets the first column repeated
    one turn on, so that interpolation works across the seam.
    """
    wrapped = np.mod(np.asarray(lon, dtype=np.float64), 360.0)
    wrapped = np.where(np.isclose(wrapped, 360.0), 0.0, wrapped)
    uniq, first = np.unique(wrapped, return_index=True)
    if uniq.size < 2:
        raise DataError("the longitude axis needs at least two distinct values")
    gaps = np.append(np.diff(uniq), uniq[0] + 360.0 - uniq[-1])
    spacing = float(np.median(gaps[:-1])) if uniq.size > 2 else float(gaps[0])
    is_global = gaps.max() <= 1.5 * spacing + 1e-9
    if is_global:
        centre = 0.0 if centre_lon is None else float(centre_lon)
        start_lon = np.mod(centre - 180.0, 360.0)
        start = int(np.searchsorted(uniq, start_lon - 1e-9) % uniq.size)
    else:
        start = int((np.argmax(gaps) + 1) % uniq.size)
    order = np.roll(np.arange(uniq.size), -start)
    values = uniq[order].copy()
    values[1:] += 360.0 * np.cumsum(np.diff(values) < 0)
    shift = (np.mod(values[0] + 180.0, 360.0) - 180.0) - values[0]
    values = values + shift
    index = first[order]
    if is_global:
        index = np.append(index, index[0])
        values = np.append(values, values[0] + 360.0)
    return index, values, is_global


# ---- the loader -----------------------------------------------------------------------------
def _extract(ds, var, by_kind, time_index, level_index, member):
    """The variable at one time and level as (ny, nx), or (members, ny, nx) when members are kept."""
    sel = {}
    if time_index is not None:
        sel[by_kind["time"]] = time_index
    if level_index is not None:
        sel[by_kind["level"]] = level_index
    keep_members = "member" in by_kind and member is None
    if "member" in by_kind and member is not None:
        sel[by_kind["member"]] = member
    out = var.isel(sel)
    ykey = by_kind.get("lat", by_kind.get("y"))
    xkey = by_kind.get("lon", by_kind.get("x"))
    lead = [by_kind["member"]] if keep_members else []
    squeeze = [d for d in out.dims if d not in (ykey, xkey, *lead)]
    if squeeze:
        out = out.squeeze(squeeze, drop=True)
    return np.asarray(out.transpose(*lead, ykey, xkey).values, dtype=np.float64)


def _speed_values(ds, var, by_kind, t, lev, member, units_override):
    values = _extract(ds, var, by_kind, t, lev, member)
    units = units_override if units_override is not None else var.attrs.get("units")
    return values * speed_factor_to_mps(units, str(var.name)), units


def _direction_values(ds, var, by_kind, t, lev, member):
    values = _extract(ds, var, by_kind, t, lev, member)
    units = _attr(var, "units")
    if units in N.DEGREE_UNITS or units == "":
        return values
    if units in ("radian", "radians", "rad"):
        return np.degrees(values)
    raise DataError(f"direction spread variable {var.name!r} has units {units!r}; expected degrees or radians")


def _metre_axis(ds, var, dim) -> np.ndarray:
    coord = _coord(ds, var, dim)
    if coord is None:
        raise DataError(f"the projected axis {dim!r} has no coordinate values")
    units = _attr(coord, "units") or "m"
    if units not in N.METRE_UNITS:
        raise DataError(f"the projected axis {dim!r} has units {units!r}; expected m or km")
    return np.asarray(coord.values, dtype=np.float64) * N.METRE_UNITS[units]


def _crs_wkt(ds, var) -> str | None:
    mapping = var.attrs.get("grid_mapping")
    if not mapping or str(mapping) not in ds.variables:
        return None
    attrs = dict(ds[str(mapping)].attrs)
    for key in ("crs_wkt", "spatial_ref"):
        if key in attrs:
            return str(attrs[key])
    try:
        import pyproj

        return pyproj.CRS.from_cf(attrs).to_wkt()
    except Exception as exc:  # pyproj rejects incomplete grid_mapping attributes in several ways
        raise DataError(f"cannot read the grid mapping {mapping!r}: {exc}") from exc


def load_wind(
    path,
    *,
    u: str | None = None,
    v: str | None = None,
    sigma_speed: str | None = None,
    sigma_direction: str | None = None,
    level: float | None = None,
    departure=None,
    ensemble: str | int = "spread",
    units: str | None = None,
    centre_lon: float | None = None,
) -> WindData:
    """Read one wind (or current) field from a NetCDF or GRIB file.

    Args:
        path: the file.
        u, v: names of the eastward / northward variables (default: found by standard_name or
            common names; naming u alone finds its partner).
        sigma_speed, sigma_direction: variables holding the standard deviation of speed (a
            speed unit) and of direction (degrees or radians), used instead of ensemble spread.
        level: value of the vertical level to use (default: the first).
        departure: a time (ISO string or datetime); the nearest time step is used; one outside
            the file's times is a DataError.  Default: the first step.
        ensemble: "spread" (mean vector, σ from the members), "mean" (mean vector, no σ) or a
            member index.
        units: units of u and v when the file's attribute is missing or wrong.
        centre_lon: longitude the mission is near, so a global grid is cut far from it.
    """
    if not (ensemble in ("spread", "mean") or (isinstance(ensemble, int) and not isinstance(ensemble, bool))):
        raise DataError(f"ensemble must be \"spread\", \"mean\" or a member number, got {ensemble!r}")
    ds = open_wind_dataset(path)
    with ds:
        u_name, v_name, others = _pick_components(ds, u, v)
        u_var, v_var = ds[u_name], ds[v_name]
        if u_var.dims != v_var.dims or u_var.shape != v_var.shape:
            raise DataError(
                f"u ({u_name!r}, dims {list(u_var.dims)} shape {u_var.shape}) and v ({v_name!r}, dims "
                f"{list(v_var.dims)} shape {v_var.shape}) do not have the same grid"
            )
        by_kind, geographic = _classify(ds, u_var)
        t_index, t_used, all_times = _select_time(ds, u_var, by_kind.get("time"), departure)
        lev_index, lev_value, all_levels = _select_level(ds, u_var, by_kind.get("level"), level)
        n_members = int(u_var.sizes[by_kind["member"]]) if "member" in by_kind else 1
        if isinstance(ensemble, int):
            if "member" not in by_kind:
                if ensemble != 0:
                    raise DataError(f"member {ensemble} was asked for but the file has no ensemble dimension")
                ensemble = "mean"
            elif not 0 <= ensemble < n_members:
                raise DataError(f"member {ensemble} is out of range: the file has {n_members} members (0 .. {n_members - 1})")
        member = ensemble if isinstance(ensemble, int) else None

        u_vals, u_units = _speed_values(ds, u_var, by_kind, t_index, lev_index, member, units)
        v_vals, _ = _speed_values(ds, v_var, by_kind, t_index, lev_index, member, units)
        sigma = {"speed": None, "direction": None}
        sources = {"speed": None, "direction": None}
        if u_vals.ndim == 3:
            u_vals, v_vals, s_s, s_d = ensemble_mean_and_spread(u_vals, v_vals)
            if ensemble == "spread" and n_members > 1:
                sigma = {"speed": s_s, "direction": s_d}
                sources = {"speed": "ensemble", "direction": "ensemble"}
        for name, kind in ((sigma_speed, "speed"), (sigma_direction, "direction")):
            if name is None:
                continue
            if name not in ds.variables:
                raise DataError(f"sigma variable {name!r} ({kind}) is not in the file")
            var = ds[name]
            if var.dims != u_var.dims:
                raise DataError(f"sigma variable {name!r} has dims {list(var.dims)}, not those of u {list(u_var.dims)}")
            if kind == "speed":
                values, _ = _speed_values(ds, var, by_kind, t_index, lev_index, member, None)
            else:
                values = _direction_values(ds, var, by_kind, t_index, lev_index, member)
            sigma[kind] = values.mean(axis=0) if values.ndim == 3 else values
            sources[kind] = name

        ykey = by_kind.get("lat", by_kind.get("y"))
        xkey = by_kind.get("lon", by_kind.get("x"))
        crs = None
        is_global = False
        if geographic:
            y = np.asarray(_coord(ds, u_var, ykey).values, dtype=np.float64)
            x_raw = np.asarray(_coord(ds, u_var, xkey).values, dtype=np.float64)
            x_index, x, is_global = _arrange_longitude(x_raw, centre_lon)
        else:
            y = _metre_axis(ds, u_var, ykey)
            x = _metre_axis(ds, u_var, xkey)
            x_index = np.argsort(x)
            x = x[x_index]
            crs = _crs_wkt(ds, u_var)
        y_index = np.argsort(y)
        y = y[y_index]

        def arrange(a):
            return None if a is None else a[np.ix_(y_index, x_index)]

        return WindData(
            u_mps=arrange(u_vals),
            v_mps=arrange(v_vals),
            sigma_speed_mps=arrange(sigma["speed"]),
            sigma_direction_deg=arrange(sigma["direction"]),
            y=y,
            x=x,
            is_geographic=geographic,
            path=str(path),
            u_name=u_name,
            v_name=v_name,
            units=str(u_units),
            time_used=None if t_used is None else _iso(t_used),
            n_times=int(all_times.size),
            times=tuple(_iso(t) for t in all_times),
            levels=tuple(float(x) for x in all_levels),
            members=n_members,
            member_used=member,
            level=lev_value,
            level_name=by_kind.get("level"),
            sigma_speed_source=sources["speed"],
            sigma_direction_source=sources["direction"],
            crs_wkt=crs,
            alternatives=tuple(others),
            global_longitude=is_global,
        )
