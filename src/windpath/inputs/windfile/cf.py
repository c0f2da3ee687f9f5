"""CF conventions through kept libraries: cf-xarray for roles of coordinates, pyproj for grid mappings.

- :func:`cf_roles` asks cf-xarray which coordinate of a dataset is the latitude, longitude,
  vertical or time, and which is the X, Y, Z or T axis (by ``standard_name``, ``units``,
  ``axis``, ``positive`` and its name criteria).
- :func:`grid_crs` builds the coordinate reference system of a variable's ``grid_mapping``:
  ``crs_wkt`` / ``spatial_ref`` first, then the CF attributes through ``pyproj.CRS.from_cf``
  when they give the earth's shape, then a ``proj4`` / ``proj4_string`` / ``proj4text``
  attribute (which usually does, e.g. ``+R=6370000`` for a spherical earth), then the CF
  attributes alone (pyproj then assumes WGS84).
- :func:`auxiliary_latlon` finds 2-D latitude / longitude coordinates (the ``coordinates``
  attribute), :func:`latlon_disagreement_m` checks them against the CRS.
- :func:`grid_axes` gives, at points of a projected grid, the directions of true east and north
  along the grid's x / y (the meridian convergence), to turn grid-relative vectors.
"""

from __future__ import annotations

import numpy as np

from windpath.errors import DataError

__all__ = [
    "auxiliary_latlon",
    "cf_roles",
    "grid_axes",
    "grid_crs",
    "grid_mapping_name",
    "latlon_disagreement_m",
]

_PROJ4_KEYS = ("proj4", "proj4_string", "proj4text", "proj4_params", "proj_params")
_SHAPE_KEYS = (
    "earth_radius",
    "semi_major_axis",
    "semi_minor_axis",
    "inverse_flattening",
    "reference_ellipsoid_name",
    "geographic_crs_name",
    "horizontal_datum_name",
)


#: cf-xarray's answers by the dataset's signature: one load asks several times (each pair,
#: u and v), and cf-xarray scans every variable each time (tens of milliseconds).
_ROLES_CACHE: dict[tuple, dict[str, str]] = {}


def _signature(ds) -> tuple:
    """What cf-xarray's answer depends on: each variable's name, dims, dtype, attributes and encoding's units."""
    return tuple(
        (str(name), var.dims, str(var.dtype), repr(sorted(var.attrs.items())), str(var.encoding.get("units", "")))
        for name, var in ds.variables.items()
    )


def cf_roles(ds) -> dict[str, str]:
    """{coordinate name: "lat" | "lon" | "level" | "time" | "x" | "y"} as cf-xarray reads them."""
    import cf_xarray  # noqa: F401  (registers the .cf accessor; a tenth of a second, so only here)

    key = _signature(ds)
    if key in _ROLES_CACHE:
        return dict(_ROLES_CACHE[key])
    roles: dict[str, str] = {}
    try:
        coords, axes = ds.cf.coordinates, ds.cf.axes
    except Exception:  # cf-xarray is strict about some malformed attributes; the name tables remain
        return roles
    for name_key, role in (("latitude", "lat"), ("longitude", "lon"), ("vertical", "level"), ("time", "time")):
        for name in coords.get(name_key, []):
            roles.setdefault(str(name), role)
    for axis_key, role in (("X", "x"), ("Y", "y"), ("Z", "level"), ("T", "time")):
        for name in axes.get(axis_key, []):
            roles.setdefault(str(name), role)
    if len(_ROLES_CACHE) >= 16:
        _ROLES_CACHE.pop(next(iter(_ROLES_CACHE)))
    _ROLES_CACHE[key] = dict(roles)
    return roles


def grid_mapping_name(ds, var) -> str | None:
    """The grid-mapping variable of ``var`` (its ``grid_mapping`` attribute, or the one
    cf-xarray finds when only one is in the file), or None."""
    mapping = var.attrs.get("grid_mapping") or var.encoding.get("grid_mapping")
    if mapping:
        name = str(mapping).split(":")[0].strip()
        return name if name in ds.variables else None
    candidates = [n for n in ds.variables if "grid_mapping_name" in ds[n].attrs and ds[n].ndim == 0]
    return str(candidates[0]) if len(candidates) == 1 else None


def grid_crs(ds, var):
    """(pyproj CRS, what it was read from) of the variable's grid mapping, or (None, None)."""
    import pyproj

    name = grid_mapping_name(ds, var)
    if name is None:
        proj4 = next((ds.attrs[k] for k in _PROJ4_KEYS if k in ds.attrs), None)
        if proj4 is None:
            return None, None
        attrs, name = {}, "the file's global attributes"
    else:
        attrs = dict(ds[name].attrs)
        proj4 = next((attrs[k] for k in _PROJ4_KEYS if k in attrs), None)
    tries = []
    for key in ("crs_wkt", "spatial_ref"):
        if key in attrs:
            tries.append((f"{key} of {name!r}", lambda v=attrs[key]: pyproj.CRS.from_user_input(str(v))))
    has_shape = any(k in attrs for k in _SHAPE_KEYS)
    if "grid_mapping_name" in attrs and has_shape:
        tries.append((f"the CF attributes of {name!r}", lambda: pyproj.CRS.from_cf(attrs)))
    if proj4 is not None:
        tries.append((f"the proj4 string of {name!r}", lambda: pyproj.CRS.from_proj4(str(proj4).strip())))
    if "grid_mapping_name" in attrs and not has_shape:
        tries.append((f"the CF attributes of {name!r} (no earth shape given: WGS84)", lambda: pyproj.CRS.from_cf(attrs)))
    errors = []
    for label, build in tries:
        try:
            return build(), label
        except Exception as exc:  # pyproj rejects incomplete or unknown parameters in several ways
            errors.append(f"{label}: {str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__}")
    if errors:
        raise DataError(f"cannot read the grid mapping {name!r}: " + "; ".join(errors))
    return None, None


def auxiliary_latlon(ds, var, ydim: str, xdim: str):
    """(latitude, longitude) 2-D coordinate arrays on (ydim, xdim) of ``var``, or None.

    Found by cf-xarray (standard_name / units, from the ``coordinates`` attribute) and, for
    coordinates cf-xarray does not tag, by name (lat, latitude, nav_lat, lat_rho ...).
    """
    roles = cf_roles(ds)
    names = list(var.coords) + str(var.attrs.get("coordinates", var.encoding.get("coordinates", ""))).split()
    names += [n for n, role in roles.items() if role in ("lat", "lon")]
    found = {}
    for name in dict.fromkeys(names):
        if name not in ds.variables and name not in var.coords:
            continue
        coord = var.coords[name] if name in var.coords else ds[name]
        if coord.ndim != 2 or set(coord.dims) != {ydim, xdim}:
            continue
        low = str(name).lower()
        role = roles.get(str(name))
        if role is None:
            if low.startswith(("lat", "nav_lat", "gphi")) or "latitude" in low:
                role = "lat"
            elif low.startswith(("lon", "nav_lon", "glam")) or "longitude" in low:
                role = "lon"
        if role in ("lat", "lon"):
            found.setdefault(role, np.asarray(coord.transpose(ydim, xdim).values, dtype=np.float64))
    if "lat" in found and "lon" in found:
        return found["lat"], found["lon"]
    return None


def latlon_disagreement_m(crs, x: np.ndarray, y: np.ndarray, lat2d: np.ndarray, lon2d: np.ndarray) -> float:
    """Largest distance (m, in the projection) between the 2-D lat/lon of the grid's points and
    where the CRS puts those points; checked on at most 64 x 64 points."""
    import pyproj

    step_y = max(1, y.size // 64)
    step_x = max(1, x.size // 64)
    yy, xx = np.meshgrid(y[::step_y], x[::step_x], indexing="ij")
    lat = lat2d[::step_y, ::step_x]
    lon = lon2d[::step_y, ::step_x]
    ok = np.isfinite(lat) & np.isfinite(lon)
    if not ok.any():
        return 0.0
    to_xy = pyproj.Transformer.from_crs(crs.geodetic_crs or pyproj.CRS.from_epsg(4326), crs, always_xy=True)
    px, py = to_xy.transform(lon[ok], lat[ok])
    return float(np.nanmax(np.hypot(np.asarray(px) - xx[ok], np.asarray(py) - yy[ok])))


def grid_axes(crs, x_m, y_m):
    """Directions of true east and north along a projected grid's x / y at points (metres).

    Returns (east_x, east_y, north_x, north_y), unit vectors in grid components, shaped like
    the points.  Found from short steps east and north of each point's longitude / latitude
    on the CRS's own datum; a step beyond a pole is taken the other way.
    """
    import pyproj

    x_m, y_m = np.broadcast_arrays(np.asarray(x_m, dtype=np.float64), np.asarray(y_m, dtype=np.float64))
    geodetic = crs.geodetic_crs or pyproj.CRS.from_epsg(4326)
    to_ll = pyproj.Transformer.from_crs(crs, geodetic, always_xy=True)
    to_xy = pyproj.Transformer.from_crs(geodetic, crs, always_xy=True)
    lon, lat = (np.asarray(a) for a in to_ll.transform(x_m, y_m))
    step = 1e-4  # degrees, about 11 m: a local tangent
    sign = np.where(lat + step <= 90.0, 1.0, -1.0)
    xn, yn = (np.asarray(a) for a in to_xy.transform(lon, lat + sign * step))
    xe, ye = (np.asarray(a) for a in to_xy.transform(lon + step / np.maximum(np.cos(np.radians(lat)), 1e-9), lat))
    nx, ny = sign * (xn - x_m), sign * (yn - y_m)
    ex, ey = xe - x_m, ye - y_m
    n_len, e_len = np.hypot(nx, ny), np.hypot(ex, ey)
    return ex / e_len, ey / e_len, nx / n_len, ny / n_len
