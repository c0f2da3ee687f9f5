"""What each dimension of a variable is (latitude, x, time, level, member), and their values."""

from __future__ import annotations

import numpy as np

from windpath.errors import DataError
from windpath.inputs.windfile import names as N

__all__ = ["arrange_longitude", "attr", "axis_kind", "classify", "coord_of", "crs_wkt", "metre_axis", "select_level"]


def attr(var, key) -> str:
    """An attribute of a variable as stripped lower-case text ('' when absent)."""
    return str(var.attrs.get(key, "")).strip().lower()


def coord_of(ds, var, dim):
    """The coordinate variable of a dimension, or None when the file has none."""
    if dim in var.coords:
        return var.coords[dim]
    if dim in ds.variables:
        return ds[dim]
    return None


def axis_kind(ds, var, dim) -> str:
    """One of 'lat', 'lon', 'y', 'x', 'time', 'level', 'member' or 'other' for a dimension."""
    name = dim.lower()
    coord = coord_of(ds, var, dim)
    std = attr(coord, "standard_name") if coord is not None else ""
    units = attr(coord, "units") if coord is not None else ""
    axis = attr(coord, "axis") if coord is not None else ""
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
    if axis == "z" or (coord is not None and attr(coord, "positive") in ("up", "down")):
        return "level"
    if name in N.LEVEL_NAMES or std in ("air_pressure", "depth", "height", "altitude"):
        return "level"
    if coord is not None and np.issubdtype(coord.dtype, np.datetime64):
        return "time"
    return "other"


def classify(ds, var):
    """({kind: dimension name}, is_geographic) for a variable; DataError for a grid windpath cannot use."""
    kinds: dict[str, str] = {}
    for dim in var.dims:
        kind = axis_kind(ds, var, dim)
        if kind != "other" and kind in kinds.values():
            raise DataError(f"variable {var.name!r} has two {kind} dimensions: {list(var.dims)}")
        kinds[dim] = kind
    by_kind = {kind: dim for dim, kind in kinds.items()}
    geographic = "lat" in by_kind and "lon" in by_kind
    projected = "y" in by_kind and "x" in by_kind
    if projected and not geographic:
        for name in var.coords:
            c = var.coords[name]
            if c.ndim == 2 and (attr(c, "standard_name") == "latitude" or attr(c, "units") in N.LATITUDE_UNITS):
                raise DataError(
                    f"variable {var.name!r} is on a curvilinear grid (2-D {name!r}); windpath reads regular "
                    "latitude/longitude grids or projected x/y grids: regrid the file first"
                )
    if not (geographic or projected):
        raise DataError(
            f"variable {var.name!r} has dimensions {list(var.dims)}; windpath needs a latitude/longitude grid "
            "(1-D lat and lon coordinates) or a projected grid with x/y in metres"
        )
    for dim, kind in kinds.items():
        if kind == "other" and var.sizes[dim] > 1:
            raise DataError(
                f"variable {var.name!r} has a dimension {dim!r} of size {var.sizes[dim]} that windpath does not know"
            )
    return by_kind, geographic


def select_level(ds, var, dim, level):
    """(index or None, level value or None, every level value)."""
    if dim is None:
        if level is not None:
            raise DataError(f"level = {level} was asked for but variable {var.name!r} has no vertical level axis")
        return None, None, np.array([])
    coord = coord_of(ds, var, dim)
    values = np.asarray(coord.values if coord is not None else np.arange(var.sizes[dim]), dtype=np.float64)
    if level is None:
        return 0, float(values[0]), values
    matches = np.flatnonzero(np.isclose(values, float(level), rtol=1e-6, atol=1e-6))
    if matches.size == 0:
        listing = ", ".join(f"{x:g}" for x in values[:20])
        raise DataError(f"level {level} is not in the file's {dim!r} axis; it has: {listing}")
    return int(matches[0]), float(values[matches[0]]), values


def arrange_longitude(lon: np.ndarray, centre_lon: float | None):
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


def metre_axis(ds, var, dim) -> np.ndarray:
    coord = coord_of(ds, var, dim)
    if coord is None:
        raise DataError(f"the projected axis {dim!r} has no coordinate values")
    units = attr(coord, "units") or "m"
    if units not in N.METRE_UNITS:
        raise DataError(f"the projected axis {dim!r} has units {units!r}; expected m or km")
    return np.asarray(coord.values, dtype=np.float64) * N.METRE_UNITS[units]


def crs_wkt(ds, var) -> str | None:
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
