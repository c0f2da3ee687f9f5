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
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from windpath.errors import DataError
from windpath.inputs.windfile import names as N
from windpath.inputs.windfile.axes import (
    apply_select,
    arrange_longitude,
    attr,
    classify,
    coord_of,
    crs_wkt,
    levels_of,
    metre_axis,
    select_level,
)
from windpath.inputs.windfile.cf import auxiliary_latlon, grid_crs, grid_mapping_name, latlon_disagreement_m
from windpath.inputs.windfile.components import is_grid_relative, pick_components
from windpath.inputs.windfile.ensemble import ensemble_mean_and_spread
from windpath.inputs.windfile.levels import NEAR_SURFACE_HEIGHT_M, level_axis, match_level
from windpath.inputs.windfile.memory import check_fits
from windpath.inputs.windfile.regrid import grid_angle_rad, nearest_onto, regular_target
from windpath.inputs.windfile.times import iso, parse_time, select_time
from windpath.inputs.windfile.units import speed_factor_to_mps
from windpath.inputs.windfile.winddata import WindData

if TYPE_CHECKING:
    import xarray as xr

__all__ = [
    "ENSEMBLE_MODES",
    "choose_pair",
    "load_wind",
    "load_wind_members",
    "open_wind_dataset",
    "parse_time",
    "read_memory_bytes",
    "wind_from_dataset",
    "wind_levels",
]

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
def _grib_filter(grib_filter) -> dict:
    if grib_filter is None:
        return {}
    if not isinstance(grib_filter, dict) or not all(isinstance(k, str) for k in grib_filter):
        raise DataError(f'grib_filter must be a table of ecCodes keys, e.g. {{ typeOfLevel = "isobaricInhPa" }}, got {grib_filter!r}')
    for key, value in grib_filter.items():
        if not isinstance(value, (str, int, float)) or isinstance(value, bool):
            raise DataError(f"grib_filter {key} = {value!r}: a value must be a text or a number")
    return dict(grib_filter)


def _merge_grib(parts) -> xr.Dataset:
    """One Dataset of cfgrib's per-hypercube datasets: a level (or other) coordinate that two
    parts hold with different values is renamed ``NAME__2``, ``NAME__3`` ... in the later part
    (u and v on different level sets keep their own axes), and a variable name that comes again
    (u on isobaric and on height levels) gets its level type appended (``u_isobaricInhPa``)."""
    import xarray as xr

    merged: xr.Dataset | None = None
    for k, part in enumerate(parts):
        if merged is None:
            merged = part
            continue
        renames = {}
        for name in part.coords:
            if name in merged.coords and name not in part.dims and name in ("latitude", "longitude"):
                continue
            if name in merged.coords:
                a, b = merged[name], part[name]
                if a.shape != b.shape or a.dims != b.dims or not np.array_equal(np.asarray(a.values), np.asarray(b.values)):
                    renames[name] = f"{name}__{k + 1}"
        part = part.rename(renames) if renames else part
        var_renames = {}
        for name in part.data_vars:
            if name in merged.data_vars:
                level_type = str(part[name].attrs.get("GRIB_typeOfLevel", k + 1))
                var_renames[name] = f"{name}_{level_type}"
        part = part.rename(var_renames) if var_renames else part
        merged = xr.merge([merged, part], compat="override", join="outer", combine_attrs="drop_conflicts")
    return merged


def _open_grib(path: Path, grib_filter: dict) -> xr.Dataset:
    """A GRIB file as one Dataset: cfgrib's one hypercube when the file is one, else its
    datasets per level type and level set (``cfgrib.open_datasets``) merged; ``grib_filter`` is
    cfgrib's ``filter_by_keys``.  Log records and errors of the GRIB stack become one line."""
    import cfgrib
    import xarray as xr

    backend = {"indexpath": ""}
    if grib_filter:
        backend["filter_by_keys"] = grib_filter
    try:
        with _captured_grib_logs() as logged:
            kwargs = {"create_default_indexes": False} if "create_default_indexes" in inspect.signature(
                xr.open_dataset).parameters else {}
            ds = xr.open_dataset(path, engine="cfgrib", decode_timedelta=True, backend_kwargs=backend, **kwargs)
    except Exception as exc:  # a file cfgrib cannot build one hypercube of: read it per variable
        ds, logged = None, [str(exc)]
    split = [m for m in logged if "skipping variable" in m or "DatasetBuildError" in m or "key present and new value" in m]
    if ds is not None and not logged:
        if grib_filter and not ds.data_vars:
            ds.close()
            raise DataError(f"the GRIB file {path} has no messages matching grib_filter {grib_filter}")
        return ds
    if ds is not None and not split:
        ds.close()
        raise DataError(f"the GRIB file {path} is truncated or corrupt: {logged[0]}")
    if ds is not None:
        ds.close()
    try:
        with _captured_grib_logs() as logged:
            parts = cfgrib.open_datasets(str(path), backend_kwargs=backend, decode_timedelta=True)
    except Exception as exc:  # ecCodes and cfgrib raise many types for a damaged file
        text = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise DataError(f"cannot read the GRIB file {path}: {text}") from None
    if not parts:
        raise DataError(f"the GRIB file {path} holds no field cfgrib can read" + (f": {logged[0]}" if logged else ""))
    return _merge_grib(parts)


def open_wind_dataset(path, grib_filter: dict | None = None):
    """Open a NetCDF or GRIB file as an xarray Dataset; DataError naming the path on failure.

    ``grib_filter`` ({ecCodes key: value}, e.g. ``{"typeOfLevel": "isobaricInhPa"}``) keeps only
    the GRIB messages that match (cfgrib's ``filter_by_keys``); it is refused for NetCDF.

    xarray (and pandas with it, 0.3–0.5 s) is imported here, when a file is opened, not with
    this module, which every command imports: ``windpath paper`` reads no file and never
    imports them.
    """
    import xarray as xr

    path = Path(path)
    _check_path(path)
    grib_filter = _grib_filter(grib_filter)
    if path.suffix.lower() in GRIB_SUFFIXES:
        try:
            import cfgrib  # noqa: F401  (an optional extra; only GRIB files need it)
        except (ImportError, RuntimeError, OSError) as exc:  # cfgrib raises RuntimeError without ecCodes
            raise DataError(
                f"{path} is a GRIB file; reading GRIB needs the optional extra: pip install 'windpath[grib]'"
            ) from exc
        return _open_grib(path, grib_filter)
    if grib_filter:
        raise DataError(f"grib_filter is for GRIB files; {path} is not one (its suffix is not .grib/.grb/.grib2)")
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
            return xr.open_dataset(path, decode_timedelta=True, **kwargs)
        except ImportError:  # a fallback backend that is not installed says nothing of the file
            continue
        except Exception as exc:  # each backend fails in its own way on a file it cannot read
            errors.append(f"{engine or 'auto'}: {str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__}")
    if not errors:
        raise DataError(f"cannot read wind file {path}: no NetCDF backend is installed (pip install netCDF4)")
    raise DataError(
        f"cannot read wind file {path}: it is not a readable NetCDF file ({'; '.join(errors[:2])}); "
        "a GRIB file needs its suffix (.grib/.grb/.grib2)"
    )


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
    level, departure, ensemble, units, centre_lon, region_lonlat, region_xy, select,
    grib_filter); ``grib_filter`` also chooses the GRIB messages read (:func:`open_wind_dataset`).
    """
    ds = open_wind_dataset(path, grib_filter=options.get("grib_filter"))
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


def _pair_rank(ds, pair, level) -> int:
    """How well a (u, v) pair fits a default choice: 0 no level, near-surface heights or depths
    (or, with ``level``, a pair whose levels hold it), 1 pressure, model levels or heights far
    above the ground, 2 a pair without ``level``, 3 a level no default should pick
    (tropopause, maximum wind, layer means)."""
    u_var = ds[pair[0]]
    try:
        by_kind, _ = classify(ds, u_var)
    except DataError:
        return 4
    dim = by_kind.get("level")
    words = f"{pair[0]} {dim or ''}".lower()
    if any(word in words for word in N.ALOFT_WORDS):
        return 3
    levels = levels_of(ds, u_var, dim)
    if level is not None:
        if not levels:
            return 2
        try:
            match_level(levels, level, pair[0])
        except DataError:
            return 2
        return 0
    if not levels or levels[0].kind == "depth":
        return 0
    if levels[0].kind == "height":
        # near-surface heights (10 m above ground) before altitudes of kilometres
        return 0 if min(abs(lev.canonical - NEAR_SURFACE_HEIGHT_M) for lev in levels) <= 10.0 else 1
    return 1  # pressure and model levels


def choose_pair(ds, pairs, level):
    """The pairs in the order a default takes them: near-surface winds (10 m above ground) and
    surface currents before pressure levels, the tropopause and maximum-wind levels last; with
    ``level``, the pairs whose level axis holds it first.  Ties keep the recognition order."""
    return sorted(pairs, key=lambda pair: _pair_rank(ds, pair, level))


def wind_levels(ds, *, u: str | None = None, v: str | None = None, level: float | None = None,
                select: dict | None = None):
    """(u name, v name, every Level of the pair's level axis) of the pair a load would use.

    For planning through levels: each :class:`~windpath.inputs.windfile.levels.Level` has its
    index, stored value and units, kind (pressure, height, depth, model) and value in hPa or m.
    Empty when the pair has no level axis.  The pair is chosen as :func:`wind_from_dataset`
    chooses it (``level`` prefers the pairs that hold it).
    """
    u_name, v_name, others = pick_components(ds, u, v)
    if u is None and others:
        u_name, v_name = choose_pair(ds, [(u_name, v_name), *others], level)[0]
    ds = apply_select(ds, [u_name, v_name], select)
    by_kind, _ = classify(ds, ds[u_name])
    return u_name, v_name, levels_of(ds, ds[u_name], by_kind.get("level"))


@dataclass(frozen=True)
class _Reading:
    """Where one variable is read: its dimensions by kind, time and level indices."""

    by_kind: dict
    time_index: int | None
    level_index: int | None


def _readings(ds, u_var, v_var, departure, level):
    """(u reading, v reading, layout, time used, all times, Level used, all Levels)."""
    by_u, layout = classify(ds, u_var)
    by_v, layout_v = classify(ds, v_var)
    for kind in ("lat", "lon", "y", "x"):
        du, dv = by_u.get(kind), by_v.get(kind)
        if (du is None) != (dv is None) or (du is not None and (du != dv or u_var.sizes[du] != v_var.sizes[dv])):
            raise DataError(
                f"u ({u_var.name!r}, dims {list(u_var.dims)} shape {u_var.shape}) and v ({v_var.name!r}, dims "
                f"{list(v_var.dims)} shape {v_var.shape}) do not have the same grid"
            )
    if ("member" in by_u) != ("member" in by_v) or (
        "member" in by_u and u_var.sizes[by_u["member"]] != v_var.sizes[by_v["member"]]
    ):
        raise DataError(f"u ({u_var.name!r}) and v ({v_var.name!r}) do not have the same ensemble members")
    tu, t_used, all_times = select_time(ds, u_var, by_u.get("time"), departure)
    tv, tv_used, _ = select_time(ds, v_var, by_v.get("time"), departure)
    if (t_used is None) != (tv_used is None) or (t_used is not None and t_used != tv_used):
        raise DataError(f"u ({u_var.name!r}) and v ({v_var.name!r}) hold different times; name a departure both have")
    lu, lev, all_levels = select_level(ds, u_var, by_u.get("level"), level)
    if by_v.get("level") == by_u.get("level"):
        lv = lu
    elif lev is None:
        raise DataError(f"u ({u_var.name!r}) has no level axis but v ({v_var.name!r}) has {by_v.get('level')!r}")
    else:
        lv, _, _ = select_level(ds, v_var, by_v.get("level"), lev.canonical)
    return _Reading(by_u, tu, lu), _Reading(by_v, tv, lv), layout, t_used, all_times, lev, all_levels


def _scalar_level(var):
    """(coordinate name, Level) of a one-value level coordinate (cfgrib's ``heightAboveGround``
    = 10 of a 10 m wind), or None: the level is then reported though there is no level axis."""
    for name, coord in var.coords.items():
        if coord.ndim != 0 or not np.issubdtype(coord.dtype, np.number):
            continue
        low = str(name).lower()
        std = attr(coord, "standard_name")
        if low.rstrip("0123456789") in N.LEVEL_NAMES or low.startswith(("height", "isobaric", "depth")) or std in (
            "air_pressure", "height", "depth", "altitude"
        ):
            return str(name), level_axis(str(name), [float(coord.values)], dict(coord.attrs))[0]
    return None


def _rotate(u, v, angle_rad):
    """Components along axes turned ``angle_rad`` counter-clockwise from east / north, as east / north."""
    c, s = np.cos(angle_rad), np.sin(angle_rad)
    return u * c - v * s, u * s + v * c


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
    select: dict | None = None,
    grib_filter: dict | None = None,
) -> WindData:
    """One wind (or current) field from an open xarray Dataset.

    Args:
        ds: the dataset (as opened by :func:`open_wind_dataset`, or built in memory).
        source: a label for reports (the file's path).
        u, v: names of the eastward / northward variables (default: found by standard_name,
            common names, GRIB abbreviations or NCEP names; naming u alone finds its partner).
            Of several pairs the default is the near-surface one (see :func:`choose_pair`).
        sigma_speed, sigma_direction: variables holding the standard deviation of speed (a
            speed unit) and of direction (degrees or radians), used instead of ensemble spread.
        level: the vertical level, in hPa for pressure levels and metres for heights and
            depths, whatever units the axis is stored in (default: the near-surface level, see
            :mod:`windpath.inputs.windfile.levels`).
        departure: a time (ISO string or datetime); the nearest time step is used; one outside
            the file's times is a DataError.  Default: the first step.
        ensemble: "spread" (mean vector, σ from the members), "mean" (mean vector, no σ) or a
            member index; "members" reads as "spread" here (:func:`load_wind_members` reads
            each member too).
        units: units of u and v when the file's attribute is missing or wrong.
        centre_lon: longitude the mission is near, so a global grid is cut far from it.
        region_lonlat, region_xy: (x_min, x_max, y_min, y_max) to read, in degrees (lon, lat)
            on a geographic (or curvilinear) grid or in metres on a projected grid (the one that
            does not match the file is ignored), so that only the part a mission needs leaves
            the disk; one point beyond each side is kept for interpolation.  Default: the whole file.
        select: {dimension: value} picking one value along dimensions windpath does not know
            (``{"month": 7}``) or any other.
        grib_filter: recorded in the result (the file was opened with it).

    Vectors: on a geographic grid u / v are true east / north; grid-relative components of a
    curvilinear grid (``x_wind``, ROMS u / v with its ``angle``) are turned to east / north
    before resampling.  On a projected grid they stay as the file gives them
    (``WindData.vector_frame``): the planner works in the grid's own x / y, and
    :func:`windpath.inputs.geo.resample_wind` turns east / north components into it.
    """
    if not (ensemble in ENSEMBLE_MODES or (isinstance(ensemble, int) and not isinstance(ensemble, bool))):
        raise DataError(f'ensemble must be "spread", "mean", "members" or a member number, got {ensemble!r}')
    u_name, v_name, others = pick_components(ds, u, v)
    if u is None and others:
        ranked = choose_pair(ds, [(u_name, v_name), *others], level)
        (u_name, v_name), others = ranked[0], ranked[1:]
    named = [u_name, v_name] + [n for n in (sigma_speed, sigma_direction) if n is not None and n in ds.variables]
    ds = apply_select(ds, named, select)
    u_var, v_var = ds[u_name], ds[v_name]
    for dim, size in u_var.sizes.items():
        if size == 0:
            raise DataError(f"variable {u_name!r} has no points along {dim!r} (a zero-length axis): the file holds no field")
    read_u, read_v, layout, t_used, all_times, lev, all_levels = _readings(ds, u_var, v_var, departure, level)
    by_kind = read_u.by_kind
    scalar_level = _scalar_level(u_var) if lev is None else None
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
    notes: list[str] = []
    crs = None
    crs_from = None
    is_global = False
    geographic = layout == "geographic"
    grid_relative = is_grid_relative(ds, u_name)
    latlon2d = None
    if layout == "projected":
        mapping = grid_mapping_name(ds, u_var)
        rotated = mapping is not None and attr(ds[mapping], "grid_mapping_name") == "rotated_latitude_longitude"
        latlon2d = auxiliary_latlon(ds, u_var, ykey, xkey)
        if rotated:
            # a rotated pole (COSMO, CORDEX, UKV): its axes are degrees on the rotated sphere, not
            # metres; the 2-D latitude / longitude such files carry place every point
            if latlon2d is None:
                raise DataError(
                    f"{u_name!r} is on a rotated-pole grid ({ykey!r}, {xkey!r} in rotated degrees) without 2-D "
                    "latitude/longitude coordinates, which windpath reads such a grid by; add them to the file "
                    "(e.g. cdo setgridtype,curvilinear)"
                )
            layout = "curvilinear"
            notes.append("a rotated-pole grid: resampled from its 2-D latitude/longitude")
        else:
            crs_obj, crs_from = grid_crs(ds, u_var)
            if crs_obj is None and latlon2d is not None:
                layout = "curvilinear"  # x / y without a projection: the 2-D latitude / longitude place it
                notes.append("the grid names no projection: resampled from its 2-D latitude/longitude")
    if layout == "curvilinear":
        return _curvilinear(
            ds, u_var, v_var, read_u, read_v, member, units, region_lonlat, source=source,
            notes=notes, t_used=t_used, all_times=all_times, lev=lev, all_levels=all_levels,
            n_members=n_members, ensemble=ensemble, others=others, select=select, grib_filter=grib_filter,
            sigma_names=(sigma_speed, sigma_direction), grid_relative=grid_relative,
        )
    if geographic:
        for key in (ykey, xkey):
            if coord_of(ds, u_var, key) is None:
                raise DataError(f"the axis {key!r} has no coordinate values; windpath needs the latitudes and longitudes")
        y = np.asarray(coord_of(ds, u_var, ykey).values, dtype=np.float64)
        x_raw = np.asarray(coord_of(ds, u_var, xkey).values, dtype=np.float64)
        _check_axes(y, x_raw, geographic, ykey, xkey)
        x_index, x, is_global = arrange_longitude(x_raw, centre_lon)
        frame = "east_north"
    else:
        y = metre_axis(ds, u_var, ykey)
        x = metre_axis(ds, u_var, xkey)
        _check_axes(y, x, geographic, ykey, xkey)
        crs = crs_wkt(ds, u_var)
        if crs_obj is not None and latlon2d is not None:
            miss = latlon_disagreement_m(crs_obj, x, y, *latlon2d)
            spacing = float(min(np.median(np.abs(np.diff(x))), np.median(np.abs(np.diff(y)))))
            if miss > 0.5 * spacing:
                notes.append(
                    f"the file's 2-D latitude/longitude disagree with its grid mapping ({crs_from}) by up to "
                    f"{miss / 1000.0:.3g} km, more than half a cell ({spacing / 2000.0:.3g} km): positions follow "
                    "the grid mapping; check its earth shape (earth_radius) or proj4 string"
                )
        x_index = np.argsort(x)
        x = x[x_index]
        # east / north components on a projected grid are turned into the grid's x / y when
        # the grid is resampled; without a CRS x / y are taken as east / north
        frame = "east_north" if grid_relative is False and crs is not None else "grid"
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
    values = _read_fields(ds, u_var, v_var, read_u, read_v, member, units, where, (y.size, x.size), n_members, ensemble,
                          (sigma_speed, sigma_direction))
    u_vals, v_vals, u_units, sigma, sources = values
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
        levels=tuple(lev_.value for lev_ in all_levels),
        members=n_members,
        member_used=member,
        level=None if lev is None else lev.value,
        level_name=by_kind.get("level"),
        sigma_speed_source=sources["speed"],
        sigma_direction_source=sources["direction"],
        crs_wkt=crs,
        single_level=scalar_level,
        alternatives=tuple(others),
        global_longitude=is_global,
        file_extent=file_extent,
        level_info=lev,
        level_axis=tuple(all_levels),
        vector_frame=frame,
        grid_layout=layout,
        crs_source=crs_from,
        selected=tuple((str(k), _plain(val)) for k, val in (select or {}).items()),
        grib_filter=tuple((str(k), _plain(val)) for k, val in (grib_filter or {}).items()),
        notes=tuple(notes),
    )


def _plain(value):
    return value if isinstance(value, (str, int, float)) else str(value)


def _read_fields(ds, u_var, v_var, read_u, read_v, member, units, where, shape, n_members, ensemble, sigma_names):
    """(u, v, u's units, {σ kind: values}, {σ kind: source}) read at ``where``, in m/s."""
    sigma_speed, sigma_direction = sigma_names
    kept_members = n_members if member is None else 1
    n_sigma = sum(name is not None for name in (sigma_speed, sigma_direction))
    check_fits(
        read_memory_bytes(shape[0] * shape[1], kept_members, u_var.dtype.itemsize, n_sigma),
        f"reading u and v of {shape[0]} x {shape[1]} points" + (f" x {kept_members} members" if kept_members > 1 else ""),
        "select a region or a coarser file",
    )
    u_vals, u_units = _speed_values(ds, u_var, read_u.by_kind, read_u.time_index, read_u.level_index, member, units, where)
    v_vals, _ = _speed_values(ds, v_var, read_v.by_kind, read_v.time_index, read_v.level_index, member, units, where)
    sigma = {"speed": None, "direction": None}
    sources = {"speed": None, "direction": None}
    # a field with no value at all would surface later as "the start lies on a cell with no data"
    read = "in the region, time step and level read" if u_vals.ndim == 2 else "in the region read"
    for values, var in ((u_vals, u_var), (v_vals, v_var)):
        empty = ~np.isfinite(values).reshape(values.shape[0] if values.ndim == 3 else 1, -1).any(axis=1)
        if values.ndim == 3 and empty.any() and not empty.all():
            raise DataError(
                f"member {int(np.argmax(empty))} of {var.name!r} has no value {read} (all NaN or the fill value): "
                "choose another member with [wind] ensemble, or repair the file"
            )
        if empty.all():
            raise DataError(f"{var.name!r} has no value {read}: every point is NaN or the fill value")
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
        t, lev = read_u.time_index, read_u.level_index
        if kind == "speed":
            values, _ = _speed_values(ds, var, read_u.by_kind, t, lev, member, None, where)
        else:
            values = _direction_values(ds, var, read_u.by_kind, t, lev, member, where)
        sigma[kind] = values.mean(axis=0) if values.ndim == 3 else values
        sources[kind] = name

    with np.errstate(invalid="ignore"):
        too_fast = np.hypot(u_vals, v_vals) > MAX_PLAUSIBLE_SPEED_MPS
    if too_fast.any():
        peak = float(np.nanmax(np.hypot(u_vals, v_vals)))
        raise DataError(
            f"{u_var.name}/{v_var.name} reach {peak:.3g} m/s at {int(too_fast.sum())} points, more than any wind "
            f"({MAX_PLAUSIBLE_SPEED_MPS:g} m/s): check the units ({u_units!r}) or an undeclared fill value"
        )
    return u_vals, v_vals, u_units, sigma, sources


def _grid_angle(ds, var, ydim, xdim, lat2d, lon2d):
    """(eta, xi) angle of the grid's x axis from east, radians: the file's ROMS-style ``angle``
    variable, or WRF's ``COSALPHA`` / ``SINALPHA`` (the same angle's cosine and sine), when it
    has one, else from the 2-D latitude / longitude."""

    def on_grid(name):
        return name in ds.variables and set(ds[name].dims) - set(var.dims) <= {"Time", "time"} and {
            ydim, xdim} <= set(ds[name].dims)

    def grid_values(name):
        field = ds[name]
        extra = [d for d in field.dims if d not in (ydim, xdim)]
        return np.asarray(field.isel({d: 0 for d in extra}).transpose(ydim, xdim).values, dtype=np.float64)

    for name in ("angle", "grid_angle", "ANGLE"):
        if on_grid(name):
            angle = grid_values(name)
            if attr(ds[name], "units").startswith("deg"):
                angle = np.radians(angle)
            return angle, name
    if on_grid("COSALPHA") and on_grid("SINALPHA"):
        return np.arctan2(grid_values("SINALPHA"), grid_values("COSALPHA")), "COSALPHA/SINALPHA"
    return grid_angle_rad(lat2d, lon2d), None


def _curvilinear(ds, u_var, v_var, read_u, read_v, member, units, region_lonlat, *, source, notes, t_used, all_times,
                 lev, all_levels, n_members, ensemble, others, select, grib_filter, sigma_names, grid_relative):
    """A field on 2-D latitude / longitude, resampled onto a regular grid (see
    :mod:`windpath.inputs.windfile.regrid`) with its vectors turned to true east / north."""
    by_kind = read_u.by_kind
    ydim, xdim = by_kind["y"], by_kind["x"]
    lat2d, lon2d = auxiliary_latlon(ds, u_var, ydim, xdim)
    where = {ydim: np.arange(u_var.sizes[ydim]), xdim: np.arange(u_var.sizes[xdim])}
    u_vals, v_vals, u_units, sigma, sources = _read_fields(
        ds, u_var, v_var, read_u, read_v, member, units, where, lat2d.shape, n_members, ensemble, sigma_names
    )
    angle, angle_name = _grid_angle(ds, u_var, ydim, xdim, lat2d, lon2d)
    if grid_relative or (grid_relative is None and angle_name is not None):
        u_vals, v_vals = _rotate(u_vals, v_vals, angle)
        how = f"the file's {angle_name!r}" if angle_name else "the grid's latitude/longitude"
        notes.append(f"grid-relative {u_var.name}/{v_var.name} turned to true east/north by {how}")
    target = regular_target(lat2d, lon2d, region_lonlat)
    fields = [nearest_onto(a, target) if a is not None else None for a in (u_vals, v_vals, sigma["speed"], sigma["direction"])]
    notes.append(
        f"curvilinear {lat2d.shape[0]} x {lat2d.shape[1]} grid resampled (nearest point) onto a regular "
        f"{target.lat.size} x {target.lon.size} latitude/longitude grid at its {target.spacing_m / 1000.0:.3g} km spacing"
    )
    return WindData(
        u_mps=fields[0],
        v_mps=fields[1],
        sigma_speed_mps=fields[2],
        sigma_direction_deg=fields[3],
        y=target.lat,
        x=target.lon,
        is_geographic=True,
        path=source,
        u_name=str(u_var.name),
        v_name=str(v_var.name),
        units=str(u_units),
        time_used=None if t_used is None else iso(t_used),
        n_times=int(all_times.size),
        times=tuple(iso(t) for t in all_times),
        levels=tuple(lev_.value for lev_ in all_levels),
        members=n_members,
        member_used=member,
        level=None if lev is None else lev.value,
        level_name=by_kind.get("level"),
        sigma_speed_source=sources["speed"],
        sigma_direction_source=sources["direction"],
        alternatives=tuple(others),
        level_info=lev,
        level_axis=tuple(all_levels),
        vector_frame="east_north",
        grid_layout="curvilinear",
        selected=tuple((str(k), _plain(val)) for k, val in (select or {}).items()),
        grib_filter=tuple((str(k), _plain(val)) for k, val in (grib_filter or {}).items()),
        notes=tuple(notes),
    )
