"""Read wind and current fields from NetCDF (and GRIB) files through xarray.

The loader finds the vector components, picks one time, level and member (or reduces an
ensemble to its mean and spread), converts units to m/s, turns latitudes south-to-north and
longitudes into one continuous increasing range, and returns a :class:`WindData`.
"""

from __future__ import annotations

import contextlib
import inspect
import logging
import warnings
from pathlib import Path

import numpy as np
import xarray as xr

from windpath.errors import DataError
from windpath.inputs.windfile import names as N
from windpath.inputs.windfile.axes import (
    arrange_longitude,
    attr,
    classify,
    coord_of,
    crs_wkt,
    metre_axis,
    select_level,
)
from windpath.inputs.windfile.components import pick_components
from windpath.inputs.windfile.ensemble import ensemble_mean_and_spread
from windpath.inputs.windfile.memory import check_fits
from windpath.inputs.windfile.times import iso, parse_time, select_time
from windpath.inputs.windfile.units import speed_factor_to_mps
from windpath.inputs.windfile.winddata import WindData

__all__ = ["ENSEMBLE_MODES", "load_wind", "load_wind_members", "open_wind_dataset", "parse_time", "read_memory_bytes", "wind_from_dataset"]

GRIB_SUFFIXES = (".grib", ".grb", ".grib2", ".grb2", ".grib1", ".grb1")

#: Faster than any wind near the ground or the jet stream's record (~120 m/s): a value above it is
#: an undeclared fill value or wrong units, not weather.
MAX_PLAUSIBLE_SPEED_MPS = 150.0

#: Loggers of the GRIB stack: their records (a skipped corrupt message logs a whole traceback)
#: are kept off stderr and turned into the one-line error.
GRIB_LOGGERS = ("cfgrib", "gribapi", "eccodes")
#: Bytes per output point besides the components: the speed check's temporaries and the
#: field's frozen copies (u, v, two σ, float64) and the mask a summary makes.
READ_BYTES_PER_POINT = 6 * 8


class _Records(logging.Handler):
    def __init__(self) -> None:
        super().__init__(logging.WARNING)
        self.messages: list[str] = []

    def emit(self, record: logging.LogRecord) -> None:
        message = record.getMessage().strip().splitlines()
        text = message[0] if message else record.levelname
        if record.exc_info and record.exc_info[1] is not None:
            text += f" ({record.exc_info[1]})"
        self.messages.append(text)


@contextlib.contextmanager
def _captured_grib_logs():
    """Collects the GRIB stack's log records and every warning instead of printing them."""
    handler = _Records()
    loggers = [logging.getLogger(name) for name in GRIB_LOGGERS]
    saved = [(lg.propagate, lg.level) for lg in loggers]
    for lg in loggers:
        lg.addHandler(handler)
        lg.propagate = False
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            yield handler.messages
    finally:
        for lg, (propagate, level) in zip(loggers, saved):
            lg.removeHandler(handler)
            lg.propagate = propagate
            lg.setLevel(level)


def _check_path(path: Path) -> None:
    """DataError for a missing path, a folder, or one the system refuses (a name too long)."""
    try:
        exists, is_file = path.exists(), path.is_file()
    except OSError as exc:  # ENAMETOOLONG and the like are raised, not answered False
        raise DataError(f"cannot read wind file {path}: {exc.strerror or exc}") from None
    if not exists:
        raise DataError(f"wind file not found: {path}")
    if not is_file:
        raise DataError(f"wind file is not a file: {path}")


# ---- opening ------------------------------------------------------------------------------
def open_wind_dataset(path):
    """Open a NetCDF or GRIB file as an xarray Dataset; DataError naming the path on failure."""
    path = Path(path)
    _check_path(path)
    if path.suffix.lower() in GRIB_SUFFIXES:
        try:
            import cfgrib  # noqa: F401  (an optional extra; only GRIB files need it)
        except (ImportError, RuntimeError, OSError) as exc:  # cfgrib raises RuntimeError without ecCodes
            raise DataError(
                f"{path} is a GRIB file; reading GRIB needs the optional extra: pip install 'windpath[grib]'"
            ) from exc
        engines = ["cfgrib"]
    else:
        # Naming the engine skips xarray's guessing, which imports every installed backend
        # (cfgrib and its ecCodes bindings among them: a quarter of a second) to ask each one;
        # netCDF4 reads NetCDF 3 and 4 alike, the others are fallbacks, xarray's guess last.
        engines = ["netcdf4", "h5netcdf", "scipy", None]
    # Without default (pandas) indexes on the coordinates, which the loader never uses, xarray
    # does not import dask to ask whether each coordinate is a dask array: 0.1 s of the first
    # load.  (The option is newer than the oldest xarray supported.)
    can_skip_indexes = "create_default_indexes" in inspect.signature(xr.open_dataset).parameters
    errors = []
    for engine in engines:
        try:
            kwargs = {"create_default_indexes": False} if can_skip_indexes else {}
            if engine:
                kwargs["engine"] = engine
            if engine == "cfgrib":
                kwargs["backend_kwargs"] = {"indexpath": ""}
            with _captured_grib_logs() as logged:
                ds = xr.open_dataset(path, decode_timedelta=True, **kwargs)
            if logged:
                ds.close()
                raise DataError(f"the GRIB file {path} is truncated or corrupt: {logged[0]}")
            return ds
        except DataError:
            raise
        except Exception as exc:  # each backend fails in its own way on a file it cannot read
            errors.append(f"{engine or 'auto'}: {str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__}")
    raise DataError(f"cannot read wind file {path}: " + "; ".join(errors[:2]).replace("\n", " "))


# ---- the loader -----------------------------------------------------------------------------
def _region_indices(x, y, region, geographic):
    """Indices of the x and y points inside ``region`` = (x_min, x_max, y_min, y_max), plus one
    point beyond each side so that bilinear interpolation reaches the region's edge."""
    x_min, x_max, y_min, y_max = (float(r) for r in region)
    if not (x_min <= x_max and y_min <= y_max):
        raise DataError(f"region {region} must be (x_min, x_max, y_min, y_max) with min <= max")
    if geographic and x_max - x_min < 360.0:
        # Move the region by whole turns to lie nearest the axis (its longitudes may be -180..180,
        # 0..360 or run past 180 across the antimeridian).
        turns = np.round(((x[0] + x[-1]) / 2.0 - (x_min + x_max) / 2.0) / 360.0)
        x_min, x_max = x_min + 360.0 * turns, x_max + 360.0 * turns
    elif geographic:
        x_min, x_max = -np.inf, np.inf

    def inside(axis, lo, hi):
        if hi < axis[0] or lo > axis[-1]:
            return None
        first = int(np.searchsorted(axis, lo, side="left"))  # first point >= lo
        last = int(np.searchsorted(axis, hi, side="right")) - 1  # last point <= hi
        return np.arange(max(first - 1, 0), min(last + 1, axis.size - 1) + 1)

    keep_x = inside(x, x_min, x_max)
    keep_y = inside(y, y_min, y_max)
    if keep_x is None or keep_y is None:
        raise DataError(
            f"the region {tuple(region)} does not overlap the data (x {x[0]:g} .. {x[-1]:g}, y {y[0]:g} .. {y[-1]:g})"
        )
    return keep_x, keep_y


def _as_slice(index: np.ndarray) -> tuple[slice | np.ndarray, bool]:
    """(indexer, reversed): an evenly spaced index array as the ascending slice over the same
    points, and whether they must then be reversed; any other array as itself.

    xarray reads a slice by basic indexing; an integer array takes outer indexing, which
    imports dask (a tenth of a second) to ask whether the indexer is a dask array, and reads
    the file point by point rather than in blocks.  Only ascending slices are used: some
    xarray releases read negative-step slices of a file wrongly.
    """
    index = np.asarray(index)
    if index.size == 0:
        return index, False
    step = int(index[1] - index[0]) if index.size > 1 else 1
    if step == 0 or not np.all(np.diff(index) == step):
        return index, False
    first, last = int(index.min()), int(index.max())
    return slice(first, last + 1, abs(step)), step < 0


def _extract(ds, var, by_kind, time_index, level_index, member, where):
    """The variable at one time and level as (ny, nx), or (members, ny, nx) when members are kept;
    ``where`` maps the y and x dimensions to the indices to read, in output order."""
    sel, flip = {}, []
    for dim, index in where.items():
        sel[dim], backwards = _as_slice(index)
        if backwards:
            flip.append(dim)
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
    order = [*lead, ykey, xkey]
    try:
        with _captured_grib_logs() as logged:
            values = np.asarray(out.transpose(*order).values, dtype=np.float64)
    except MemoryError:
        raise DataError(f"reading {var.name!r} ran out of memory; select a region or a coarser file") from None
    except Exception as exc:  # the backends raise many types for a file that is cut short or damaged
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise DataError(f"cannot read the values of {var.name!r}: {first}") from None
    if logged:
        raise DataError(f"the values of {var.name!r} are truncated or corrupt: {logged[0]}")
    if flip:
        values = np.ascontiguousarray(np.flip(values, axis=[order.index(d) for d in flip]))
    return values


def _speed_values(ds, var, by_kind, t, lev, member, units_override, where):
    values = _extract(ds, var, by_kind, t, lev, member, where)
    units = units_override if units_override is not None else var.attrs.get("units")
    return values * speed_factor_to_mps(units, str(var.name)), units


def _direction_values(ds, var, by_kind, t, lev, member, where):
    values = _extract(ds, var, by_kind, t, lev, member, where)
    units = attr(var, "units")
    if units in N.DEGREE_UNITS or units == "":
        return values
    if units in ("radian", "radians", "rad"):
        return np.degrees(values)
    raise DataError(f"direction spread variable {var.name!r} has units {units!r}; expected degrees or radians")


def load_wind(path, **options) -> WindData:
    """Read one wind (or current) field from a NetCDF or GRIB file.

    ``options`` are those of :func:`wind_from_dataset` (u, v, sigma_speed, sigma_direction,
    level, departure, ensemble, units, centre_lon, region_lonlat, region_xy).
    """
    ds = open_wind_dataset(path)
    with ds:
        return wind_from_dataset(ds, source=str(path), **options)


#: what ``ensemble`` may name besides a member number
ENSEMBLE_MODES = ("spread", "mean", "members")


def load_wind_members(path, **options) -> tuple[WindData, tuple[WindData, ...]]:
    """The ensemble's mean and spread, and every member on its own, from one open file.

    ``options`` are those of :func:`load_wind` without ``ensemble``.  Raises DataError when the
    file has no ensemble dimension or a single member (there is nothing to plan member by member).
    """
    ds = open_wind_dataset(path)
    with ds:
        mean = wind_from_dataset(ds, source=str(path), ensemble="members", **options)
        if mean.members < 2:
            raise DataError(
                f'[wind] ensemble = "members" plans each member, but {path} has '
                + ("no ensemble dimension" if mean.members == 1 and not _has_member_axis(ds, mean) else "one member")
                + '; use ensemble = "spread" or a file with members'
            )
        members = tuple(wind_from_dataset(ds, source=str(path), ensemble=k, **options) for k in range(mean.members))
    return mean, members


def _has_member_axis(ds, data: WindData) -> bool:
    by_kind, _ = classify(ds, ds[data.u_name])
    return "member" in by_kind


def read_memory_bytes(points: int, members: int, itemsize: int, n_sigma_vars: int = 0) -> int:
    """Estimated peak bytes of reading u and v (and named σ variables) at ``points`` grid points.

    Each component is read in the file's dtype (``itemsize`` bytes), converted to float64 and
    scaled (``members`` values a point when an ensemble is kept); an ensemble's reduction keeps
    about six float64 temporaries a member; then READ_BYTES_PER_POINT for the checks and copies.
    """
    per_member = (2 + n_sigma_vars) * (int(itemsize) + 16)
    reduce = 6 * 8 * members if members > 1 else 0
    return int(points) * (members * per_member + reduce + READ_BYTES_PER_POINT)


def _check_axes(y, x, geographic, ykey, xkey) -> None:
    """DataError for a horizontal axis too short, with non-finite values or latitudes past a pole."""
    for key, axis in ((ykey, y), (xkey, x)):
        if axis.size < 2:
            raise DataError(f"the {key!r} axis has {axis.size} point(s); windpath needs at least 2 to interpolate")
        if not np.all(np.isfinite(axis)):
            raise DataError(f"the {key!r} axis holds non-finite coordinates (NaN or inf); fix the file's coordinates")
    if geographic and not (-90.0 <= float(np.min(y)) and float(np.max(y)) <= 90.0):
        raise DataError(f"the latitude axis {ykey!r} runs {float(np.min(y)):g} .. {float(np.max(y)):g}, beyond -90 .. 90")


def wind_from_dataset(
    ds,
    *,
    source: str = "<dataset>",
    u: str | None = None,
    v: str | None = None,
    sigma_speed: str | None = None,
    sigma_direction: str | None = None,
    level: float | None = None,
    departure=None,
    ensemble: str | int = "spread",
    units: str | None = None,
    centre_lon: float | None = None,
    region_lonlat: tuple[float, float, float, float] | None = None,
    region_xy: tuple[float, float, float, float] | None = None,
) -> WindData:
    """One wind (or current) field from an open xarray Dataset.

    Args:
        ds: the dataset (as opened by :func:`open_wind_dataset`, or built in memory).
        source: a label for reports (the file's path).
        u, v: names of the eastward / northward variables (default: found by standard_name or
            common names; naming u alone finds its partner).
        sigma_speed, sigma_direction: variables holding the standard deviation of speed (a
            speed unit) and of direction (degrees or radians), used instead of ensemble spread.
        level: value of the vertical level to use (default: the first).
        departure: a time (ISO string or datetime); the nearest time step is used; one outside
            the file's times is a DataError.  Default: the first step.
        ensemble: "spread" (mean vector, σ from the members), "mean" (mean vector, no σ) or a
            member index; "members" reads as "spread" here (:func:`load_wind_members` reads
            each member too).
        units: units of u and v when the file's attribute is missing or wrong.
        centre_lon: longitude the mission is near, so a global grid is cut far from it.
        region_lonlat, region_xy: (x_min, x_max, y_min, y_max) to read, in degrees (lon, lat)
            on a geographic grid or in metres on a projected grid (the one that does not match
            the file is ignored), so that only the part a mission needs leaves the disk; one
            point beyond each side is kept for interpolation.  Default: the whole file.
    """
    if not (ensemble in ENSEMBLE_MODES or (isinstance(ensemble, int) and not isinstance(ensemble, bool))):
        raise DataError(f'ensemble must be "spread", "mean", "members" or a member number, got {ensemble!r}')
    u_name, v_name, others = pick_components(ds, u, v)
    u_var, v_var = ds[u_name], ds[v_name]
    if u_var.dims != v_var.dims or u_var.shape != v_var.shape:
        raise DataError(
            f"u ({u_name!r}, dims {list(u_var.dims)} shape {u_var.shape}) and v ({v_name!r}, dims "
            f"{list(v_var.dims)} shape {v_var.shape}) do not have the same grid"
        )
    for dim, size in u_var.sizes.items():
        if size == 0:
            raise DataError(f"variable {u_name!r} has no points along {dim!r} (a zero-length axis): the file holds no field")
    by_kind, geographic = classify(ds, u_var)
    t_index, t_used, all_times = select_time(ds, u_var, by_kind.get("time"), departure)
    lev_index, lev_value, all_levels = select_level(ds, u_var, by_kind.get("level"), level)
    n_members = int(u_var.sizes[by_kind["member"]]) if "member" in by_kind else 1
    if isinstance(ensemble, int):
        if "member" not in by_kind:
            if ensemble != 0:
                raise DataError(f"member {ensemble} was asked for but the file has no ensemble dimension")
            ensemble = "mean"
        elif not 0 <= ensemble < n_members:
            raise DataError(
                f"member {ensemble} is out of range: the file has {n_members} members (0 .. {n_members - 1})"
            )
    member = ensemble if isinstance(ensemble, int) else None

    ykey = by_kind.get("lat", by_kind.get("y"))
    xkey = by_kind.get("lon", by_kind.get("x"))
    crs = None
    is_global = False
    if geographic:
        for key in (ykey, xkey):
            if coord_of(ds, u_var, key) is None:
                raise DataError(f"the axis {key!r} has no coordinate values; windpath needs the latitudes and longitudes")
        y = np.asarray(coord_of(ds, u_var, ykey).values, dtype=np.float64)
        x_raw = np.asarray(coord_of(ds, u_var, xkey).values, dtype=np.float64)
        _check_axes(y, x_raw, geographic, ykey, xkey)
        x_index, x, is_global = arrange_longitude(x_raw, centre_lon)
    else:
        y = metre_axis(ds, u_var, ykey)
        x = metre_axis(ds, u_var, xkey)
        _check_axes(y, x, geographic, ykey, xkey)
        x_index = np.argsort(x)
        x = x[x_index]
        crs = crs_wkt(ds, u_var)
    y_index = np.argsort(y)
    y = y[y_index]
    if np.any(np.diff(y) <= 0) or np.any(np.diff(x) <= 0):
        raise DataError(f"the {ykey!r} or {xkey!r} axis repeats a coordinate; each point needs its own position")
    file_extent = (float(x[0]), float(x[-1]), float(y[0]), float(y[-1]))
    region = region_lonlat if geographic else region_xy
    if region is not None:
        keep_x, keep_y = _region_indices(x, y, region, geographic)
        x, x_index, y, y_index = x[keep_x], x_index[keep_x], y[keep_y], y_index[keep_y]
    where = {ykey: y_index, xkey: x_index}
    kept_members = n_members if member is None else 1
    n_sigma = sum(name is not None for name in (sigma_speed, sigma_direction))
    check_fits(
        read_memory_bytes(y.size * x.size, kept_members, u_var.dtype.itemsize, n_sigma),
        f"reading u and v of {y.size} x {x.size} points"
        + (f" x {kept_members} members" if kept_members > 1 else ""),
        "select a region or a coarser file",
    )

    u_vals, u_units = _speed_values(ds, u_var, by_kind, t_index, lev_index, member, units, where)
    v_vals, _ = _speed_values(ds, v_var, by_kind, t_index, lev_index, member, units, where)
    sigma = {"speed": None, "direction": None}
    sources = {"speed": None, "direction": None}
    if u_vals.ndim == 3:
        u_vals, v_vals, s_s, s_d = ensemble_mean_and_spread(u_vals, v_vals)
        if ensemble in ("spread", "members") and n_members > 1:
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
            values, _ = _speed_values(ds, var, by_kind, t_index, lev_index, member, None, where)
        else:
            values = _direction_values(ds, var, by_kind, t_index, lev_index, member, where)
        sigma[kind] = values.mean(axis=0) if values.ndim == 3 else values
        sources[kind] = name

    with np.errstate(invalid="ignore"):
        too_fast = np.hypot(u_vals, v_vals) > MAX_PLAUSIBLE_SPEED_MPS
    if too_fast.any():
        peak = float(np.nanmax(np.hypot(u_vals, v_vals)))
        raise DataError(
            f"{u_name}/{v_name} reach {peak:.3g} m/s at {int(too_fast.sum())} points, more than any wind "
            f"({MAX_PLAUSIBLE_SPEED_MPS:g} m/s): check the units ({u_units!r}) or an undeclared fill value"
        )

    return WindData(
        u_mps=u_vals,
        v_mps=v_vals,
        sigma_speed_mps=sigma["speed"],
        sigma_direction_deg=sigma["direction"],
        y=y,
        x=x,
        is_geographic=geographic,
        path=source,
        u_name=u_name,
        v_name=v_name,
        units=str(u_units),
        time_used=None if t_used is None else iso(t_used),
        n_times=int(all_times.size),
        times=tuple(iso(t) for t in all_times),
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
        file_extent=file_extent,
    )
