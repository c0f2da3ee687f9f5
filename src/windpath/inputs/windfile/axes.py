"""What each dimension of a variable is (latitude, x, time, level, member), and their values."""

from __future__ import annotations

import numpy as np

from windpath.errors import DataError
from windpath.inputs.windfile import names as N
from windpath.inputs.windfile.cf import auxiliary_latlon, cf_roles, grid_crs, grid_mapping_name
from windpath.inputs.windfile.levels import Level, default_level_index, level_axis, match_level

__all__ = [
    "apply_select",
    "arrange_longitude",
    "attr",
    "axis_kind",
    "classify",
    "coord_of",
    "crs_wkt",
    "levels_of",
    "metre_axis",
    "select_level",
]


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


def axis_kind(ds, var, dim, roles: dict[str, str] | None = None) -> str:
    """One of 'lat', 'lon', 'y', 'x', 'time', 'level', 'member' or 'other' for a dimension.

    ``roles`` are cf-xarray's (:func:`windpath.inputs.windfile.cf.cf_roles`), asked first for a
    1-D coordinate along the dimension; the attribute and name tables decide the rest.
    """
    name = dim.lower()
    coord = coord_of(ds, var, dim)
    if name in N.ENSEMBLE_NAMES:
        return "member"
    role = (roles or {}).get(str(dim))
    if role is not None and coord is not None and coord.ndim == 1:
        return role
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
    if name.rstrip("0123456789") in N.LEVEL_NAMES or std in ("air_pressure", "depth", "height", "altitude"):
        return "level"
    if units in N.PRESSURE_UNITS:
        return "level"
    if coord is not None and np.issubdtype(coord.dtype, np.datetime64):
        return "time"
    return "other"


def _values_text(ds, var, dim) -> str:
    coord = coord_of(ds, var, dim)
    values = coord.values if coord is not None else np.arange(var.sizes[dim])
    return ", ".join(str(v) for v in np.asarray(values).reshape(-1))


def classify(ds, var):
    """({kind: dimension name}, layout) for a variable; DataError for a grid windpath cannot use.

    ``layout`` is "geographic" (1-D latitude and longitude), "projected" (1-D x / y in metres,
    maybe with auxiliary 2-D latitude / longitude) or "curvilinear" (2-D latitude / longitude
    on two dimensions windpath resamples: by_kind's "y" and "x" then name them).
    """
    roles = cf_roles(ds)
    kinds: dict[str, str] = {}
    for dim in var.dims:
        kind = axis_kind(ds, var, dim, roles)
        if kind != "other" and kind in kinds.values():
            raise DataError(f"variable {var.name!r} has two {kind} dimensions: {list(var.dims)}")
        kinds[dim] = kind
    by_kind = {kind: dim for dim, kind in kinds.items() if kind != "other"}
    geographic = "lat" in by_kind and "lon" in by_kind
    projected = "y" in by_kind and "x" in by_kind and not geographic
    layout = "geographic" if geographic else "projected" if projected else None
    if layout is None and var.ndim >= 2:
        ydim, xdim = var.dims[-2], var.dims[-1]
        if auxiliary_latlon(ds, var, ydim, xdim) is not None:
            layout = "curvilinear"
            for dim in (ydim, xdim):
                kinds[dim] = "y" if dim == ydim else "x"
            by_kind = {kind: dim for dim, kind in kinds.items() if kind not in ("other", "lat", "lon")}
            by_kind["y"], by_kind["x"] = ydim, xdim
    if layout is None:
        raise DataError(
            f"variable {var.name!r} has dimensions {list(var.dims)}; windpath needs a latitude/longitude grid "
            "(1-D lat and lon coordinates), a projected grid with x/y in metres, or 2-D latitude/longitude "
            "coordinates (a curvilinear grid)"
        )
    for dim, kind in kinds.items():
        if kind == "other" and var.sizes[dim] > 1:
            raise DataError(
                f"variable {var.name!r} has a dimension {dim!r} of size {var.sizes[dim]} that windpath does not "
                f"know; pick one of its values with [wind] select = {{ {dim} = ... }}: {_values_text(ds, var, dim)}"
            )
    return by_kind, layout


def apply_select(ds, names, select: dict | None):
    """``ds`` with one value picked along each dimension of ``select`` ({dim: value}).

    A value matches a coordinate number (to 1e-6), a coordinate text, a date (ISO text, for a
    datetime coordinate) or, along a dimension without coordinate values, an index.  DataError
    naming the dimensions of ``names`` (the variables read) or the values that exist.
    """
    if not select:
        return ds
    if not isinstance(select, dict):
        raise DataError(f"select must be a table {{ dim = value, ... }}, got {select!r}")
    dims: dict[str, None] = {}
    for name in names:
        dims.update(dict.fromkeys(str(d) for d in ds[name].dims))
    indexers = {}
    for dim, wanted in select.items():
        if dim not in dims:
            raise DataError(
                f"select names the dimension {dim!r}, which {' / '.join(names)} do not have; their dimensions are: "
                + ", ".join(dims)
            )
        coord = ds[dim] if dim in ds.variables else None
        values = np.asarray(coord.values).reshape(-1) if coord is not None else np.arange(ds.sizes[dim])
        index = _value_index(values, wanted)
        if index is None:
            shown = ", ".join(str(v) for v in values)
            raise DataError(f"select {dim} = {wanted!r} is not among the {values.size} values of {dim!r}: {shown}")
        indexers[dim] = index
    return ds.isel(indexers)


def _value_index(values: np.ndarray, wanted) -> int | None:
    if np.issubdtype(values.dtype, np.datetime64):
        try:
            target = np.datetime64(str(wanted).rstrip("Zz"))
        except ValueError:
            return None
        hits = np.flatnonzero(values.astype("datetime64[s]") == target.astype("datetime64[s]"))
    elif np.issubdtype(values.dtype, np.number) and not isinstance(wanted, (str, bool)):
        try:
            hits = np.flatnonzero(np.isclose(values.astype(np.float64), float(wanted), rtol=1e-6, atol=1e-6))
        except (TypeError, ValueError):
            return None
    else:
        hits = np.flatnonzero(np.array([str(v).strip() == str(wanted).strip() for v in values]))
    return int(hits[0]) if hits.size else None


def levels_of(ds, var, dim) -> tuple[Level, ...]:
    """Every level of ``var`` along its level dimension ``dim`` (none when ``dim`` is None),
    with kind (pressure, height, depth, model) and units: see :mod:`windpath.inputs.windfile.levels`."""
    if dim is None:
        return ()
    coord = coord_of(ds, var, dim)
    values = coord.values if coord is not None else np.arange(var.sizes[dim])
    attrs = dict(coord.attrs) if coord is not None else {}
    return level_axis(str(dim).split("__")[0], values, attrs)


def select_level(ds, var, dim, level):
    """(index or None, the Level used or None, every Level): ``level`` in hPa / m (see
    :func:`windpath.inputs.windfile.levels.match_level`), by default the near-surface one."""
    if dim is None:
        if level is not None:
            raise DataError(f"level = {level} was asked for but variable {var.name!r} has no vertical level axis")
        return None, None, ()
    levels = levels_of(ds, var, dim)
    if level is None:
        coord = coord_of(ds, var, dim)
        index = default_level_index(levels, attr(coord, "positive") if coord is not None else "")
    else:
        index = match_level(levels, level, f"{var.name!r} ({dim!r})")
    return index, levels[index], levels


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
    """The WKT of a projected variable's CRS (see :func:`windpath.inputs.windfile.cf.grid_crs`), or None.

    A ``crs_wkt`` / ``spatial_ref`` attribute is returned as written."""
    name = grid_mapping_name(ds, var)
    if name is not None:
        for key in ("crs_wkt", "spatial_ref"):
            if key in ds[name].attrs:
                return str(ds[name].attrs[key])
    crs, _ = grid_crs(ds, var)
    return None if crs is None else crs.to_wkt()
