"""Small CF-style wind and current files written by the tests (into tmp_path)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import xarray as xr

SPEED = {"units": "m s-1"}


def linear_u(lat, lon):
    """An eastward component that tells latitude and longitude apart: bilinear is exact on it."""
    return 2.0 + 0.5 * (lon - 150.0) + 0.25 * (lat + 30.0)


def linear_v(lat, lon):
    return -1.0 + 0.1 * (lon - 150.0) - 0.4 * (lat + 30.0)


def geographic(
    lat=None,
    lon=None,
    *,
    u_name="u",
    v_name="v",
    lat_name="lat",
    lon_name="lon",
    units="m s-1",
    u_attrs=None,
    v_attrs=None,
    lon_values=None,
    extra_dims=(),
    u_func=linear_u,
    v_func=linear_v,
) -> xr.Dataset:
    """A lat/lon dataset with u = linear_u, v = linear_v at each point.

    ``lon_values`` overrides the stored longitudes (e.g. 0-360) while the functions are evaluated
    on ``lon``; ``extra_dims`` is a sequence of (name, values, attrs) put before lat/lon, along
    which the field is repeated.
    """
    lat = np.arange(-29.0, -25.99, 0.5) if lat is None else np.asarray(lat, dtype=float)
    lon = np.arange(151.0, 155.01, 0.5) if lon is None else np.asarray(lon, dtype=float)
    la, lo = np.meshgrid(lat, lon, indexing="ij")
    u = u_func(la, lo)
    v = v_func(la, lo)
    dims = [name for name, _, _ in extra_dims] + [lat_name, lon_name]
    shape = [len(values) for _, values, _ in extra_dims] + [lat.size, lon.size]
    u = np.broadcast_to(u, shape).copy()
    v = np.broadcast_to(v, shape).copy()
    coords = {name: (name, values, attrs) for name, values, attrs in extra_dims}
    coords[lat_name] = (lat_name, lat, {"units": "degrees_north", "standard_name": "latitude"})
    coords[lon_name] = (lon_name, lon if lon_values is None else np.asarray(lon_values), {"units": "degrees_east"})
    ua = {"units": units} if units is not None else {}
    va = dict(ua)
    ua.update(u_attrs or {})
    va.update(v_attrs or {})
    return xr.Dataset({u_name: (dims, u, ua), v_name: (dims, v, va)}, coords=coords)


def times(n=4, start="2026-12-14T00:00", freq="6h"):
    return pd.date_range(start, periods=n, freq=freq)


def write(ds: xr.Dataset, path) -> str:
    ds.to_netcdf(path)
    return str(path)


def write_grib(path, lat, lon, fields: dict, *, date=20261214, steps_h=(0, 6)) -> str:
    """A GRIB2 file (ecCodes) with one message per field and step; ``fields`` maps shortName to
    a function (lat, lon) -> values.  ``lat`` is written north to south, as GRIB usually is.
    The value of each step adds ``step`` (hours) so steps can be told apart."""
    import eccodes

    lat = np.sort(np.asarray(lat, dtype=float))[::-1]
    lon = np.asarray(lon, dtype=float)
    la, lo = np.meshgrid(lat, lon, indexing="ij")
    step = float(lat[0] - lat[1])
    with open(path, "wb") as fh:
        for hours in steps_h:
            for short_name, func in fields.items():
                gid = eccodes.codes_grib_new_from_samples("regular_ll_sfc_grib2")
                settings = {
                    "Ni": lon.size,
                    "Nj": lat.size,
                    "latitudeOfFirstGridPointInDegrees": lat[0],
                    "longitudeOfFirstGridPointInDegrees": lon[0],
                    "latitudeOfLastGridPointInDegrees": lat[-1],
                    "longitudeOfLastGridPointInDegrees": lon[-1],
                    "iDirectionIncrementInDegrees": float(lon[1] - lon[0]),
                    "jDirectionIncrementInDegrees": step,
                    "dataDate": date,
                    "dataTime": 0,
                    "stepUnits": 1,
                    "step": hours,
                }
                for key, value in settings.items():
                    eccodes.codes_set(gid, key, value)
                eccodes.codes_set_string(gid, "shortName", short_name)
                eccodes.codes_set_values(gid, (func(la, lo) + hours).ravel())
                eccodes.codes_write(gid, fh)
                eccodes.codes_release(gid)
    return str(path)


def write_grib_levels(path, lat, lon, messages) -> str:
    """A GRIB2 file (ecCodes) of one message per (shortName, typeOfLevel, level, value): a
    constant field each, on a lat/lon grid written north to south."""
    import eccodes

    lat = np.sort(np.asarray(lat, dtype=float))[::-1]
    lon = np.asarray(lon, dtype=float)
    with open(path, "wb") as fh:
        for short_name, type_of_level, level, value in messages:
            gid = eccodes.codes_grib_new_from_samples("regular_ll_pl_grib2")
            settings = {
                "Ni": lon.size,
                "Nj": lat.size,
                "latitudeOfFirstGridPointInDegrees": lat[0],
                "longitudeOfFirstGridPointInDegrees": lon[0],
                "latitudeOfLastGridPointInDegrees": lat[-1],
                "longitudeOfLastGridPointInDegrees": lon[-1],
                "iDirectionIncrementInDegrees": float(lon[1] - lon[0]),
                "jDirectionIncrementInDegrees": float(lat[0] - lat[1]),
                "dataDate": 20261214,
                "dataTime": 0,
            }
            for key, val in settings.items():
                eccodes.codes_set(gid, key, val)
            eccodes.codes_set_string(gid, "typeOfLevel", type_of_level)
            eccodes.codes_set(gid, "level", level)
            eccodes.codes_set_string(gid, "shortName", short_name)
            eccodes.codes_set_values(gid, np.full(lat.size * lon.size, float(value)))
            eccodes.codes_write(gid, fh)
            eccodes.codes_release(gid)
    return str(path)


def projected(crs_proj4: str, x, y, *, u, v, u_name="x_wind", v_name="y_wind", u_std="x_wind", v_std="y_wind",
              mapping_attrs=None, latlon_proj4=None) -> xr.Dataset:
    """A projected x/y (metres) dataset with auxiliary 2-D lat/lon (``coordinates``) computed
    with pyproj from ``latlon_proj4`` (default: the grid's own CRS), and a grid mapping
    variable holding ``mapping_attrs``.  ``u`` and ``v`` are (ny, nx) arrays."""
    import pyproj

    xx, yy = np.meshgrid(x, y)
    proj = pyproj.Proj(latlon_proj4 or crs_proj4)
    lon2d, lat2d = proj(xx, yy, inverse=True)
    common = {"units": "m s-1", "grid_mapping": "crs", "coordinates": "lat lon"}
    return xr.Dataset(
        {
            u_name: (("y", "x"), np.asarray(u, float), {**common, "standard_name": u_std}),
            v_name: (("y", "x"), np.asarray(v, float), {**common, "standard_name": v_std}),
            "crs": ((), 0, dict(mapping_attrs or {})),
        },
        coords={
            "x": ("x", np.asarray(x, float), {"standard_name": "projection_x_coordinate", "units": "m"}),
            "y": ("y", np.asarray(y, float), {"standard_name": "projection_y_coordinate", "units": "m"}),
            "lat": (("y", "x"), lat2d, {"standard_name": "latitude", "units": "degrees_north"}),
            "lon": (("y", "x"), lon2d, {"standard_name": "longitude", "units": "degrees_east"}),
        },
    )
