"""What windpath read from a wind or current file: one mean field with its uncertainty."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from windpath.errors import DataError
from windpath.inputs.windfile.cf import grid_axes
from windpath.inputs.windfile.levels import Level

__all__ = ["WindData"]


def _frozen(arr) -> np.ndarray:
    arr = np.array(arr, dtype=np.float64)
    arr.flags.writeable = False
    return arr


@dataclass(frozen=True)
class WindData:
    """A wind (or current) field as read from a file, on the file's own grid.

    Attributes:
        u_mps, v_mps: (ny, nx) mean eastward / northward "to" vector, m/s; NaN where the file has
            no value (land in a current file).
        sigma_speed_mps, sigma_direction_deg: (ny, nx) standard deviation of speed (m/s) and of
            direction (degrees, circular), or None when the file gives no uncertainty.
        y, x: (ny,), (nx,) strictly increasing cell-centre coordinates: latitude / longitude in
            degrees on a geographic grid (longitude may run past 180 to stay continuous across
            the antimeridian), or projection y / x in metres.
        is_geographic: True for a latitude/longitude grid.
        path: the file read.
        u_name, v_name: the variables used.
        units: the units attribute of the u variable, as written in the file.
        time_used: ISO 8601 UTC time of the step used, or None when the file has no time.
        n_times: number of time steps in the file (0 without a time axis).
        times: ISO 8601 UTC times of every step in the file.
        levels: values of every vertical level in the file (empty without a level axis).
        members: number of ensemble members reduced (1 without an ensemble axis).
        member_used: the member index picked, or None when members were averaged.
        level: value of the vertical level used, or None; level_name: its axis name.
        sigma_speed_source, sigma_direction_source: where each σ came from: "ensemble", the
            variable's name, or None.
        crs_wkt: the projected grid's coordinate reference system (WKT) when the file names one.
        alternatives: other (u, v) pairs found in the file and not used.
        global_longitude: True when the longitudes wrap around the whole earth.
        file_extent: (x_min, x_max, y_min, y_max) of the whole file when only a region was read.
        level_info: the Level used (value, units, kind, hPa / m), or None; level_axis: every
            Level of the axis (see :func:`windpath.inputs.windfile.levels.level_axis`).
        vector_frame: "east_north" when u / v are true east / north (always on a geographic
            grid), "grid" when they run along a projected grid's x / y (see :meth:`east_north`).
        grid_layout: "geographic", "projected" or "curvilinear" (2-D latitude / longitude in
            the file, resampled onto the regular grid held here).
        crs_source: what the projected grid's CRS was read from (crs_wkt, CF attributes, proj4).
        selected: the (dimension, value) pairs picked by ``select``; grib_filter: the GRIB
            filter keys the file was opened with.
        notes: what the loader did or doubted that a reader should know (one sentence each).
        single_level: (coordinate name, Level) of a field on one level without a level axis
            (a GRIB 10 m wind's ``heightAboveGround`` = 10), or None.
    """

    u_mps: np.ndarray
    v_mps: np.ndarray
    sigma_speed_mps: np.ndarray | None
    sigma_direction_deg: np.ndarray | None
    y: np.ndarray
    x: np.ndarray
    is_geographic: bool
    path: str
    u_name: str
    v_name: str
    units: str = "m/s"
    time_used: str | None = None
    n_times: int = 0
    times: tuple[str, ...] = field(default=())
    levels: tuple[float, ...] = field(default=())
    members: int = 1
    member_used: int | None = None
    level: float | None = None
    level_name: str | None = None
    sigma_speed_source: str | None = None
    sigma_direction_source: str | None = None
    crs_wkt: str | None = None
    alternatives: tuple[tuple[str, str], ...] = field(default=())
    global_longitude: bool = False
    file_extent: tuple[float, float, float, float] | None = None
    level_info: Level | None = None
    level_axis: tuple[Level, ...] = field(default=())
    vector_frame: str = "east_north"
    grid_layout: str = ""
    crs_source: str | None = None
    selected: tuple[tuple[str, object], ...] = field(default=())
    grib_filter: tuple[tuple[str, object], ...] = field(default=())
    notes: tuple[str, ...] = field(default=())
    single_level: tuple[str, Level] | None = None

    def __post_init__(self) -> None:
        u, v = _frozen(self.u_mps), _frozen(self.v_mps)
        y, x = _frozen(self.y), _frozen(self.x)
        if u.ndim != 2 or u.shape != v.shape:
            raise DataError(f"u and v must be 2-D of one shape, got {u.shape} and {v.shape}")
        if u.shape != (y.size, x.size):
            raise DataError(f"wind grid {u.shape} does not match coordinates ({y.size}, {x.size})")
        if y.size < 2 or x.size < 2:
            raise DataError(f"the wind grid needs at least 2 x 2 points, got {u.shape}")
        for name, axis in (("y", y), ("x", x)):
            if not (np.all(np.isfinite(axis)) and np.all(np.diff(axis) > 0)):
                raise DataError(f"the {name} coordinate must be finite and strictly increasing")
        nan = ~(np.isfinite(u) & np.isfinite(v))
        for name in ("sigma_speed_mps", "sigma_direction_deg"):
            value = getattr(self, name)
            if value is None:
                continue
            value = _frozen(value)
            if value.shape != u.shape:
                raise DataError(f"{name} has shape {value.shape} but the wind grid is {u.shape}")
            if np.any(value[np.isfinite(value)] < 0):
                raise DataError(f"{name} must be non-negative")
            nan |= ~np.isfinite(value)
            object.__setattr__(self, name, value)
        # One mask for every array: a cell is either fully known or missing.
        u, v = u.copy(), v.copy()
        u[nan] = np.nan
        v[nan] = np.nan
        u.flags.writeable = False
        v.flags.writeable = False
        for name, value in (("u_mps", u), ("v_mps", v), ("y", y), ("x", x)):
            object.__setattr__(self, name, value)
        object.__setattr__(self, "alternatives", tuple(tuple(p) for p in self.alternatives))
        object.__setattr__(self, "times", tuple(str(t) for t in self.times))
        object.__setattr__(self, "is_geographic", bool(self.is_geographic))
        object.__setattr__(self, "global_longitude", bool(self.global_longitude))
        object.__setattr__(self, "members", int(self.members))
        object.__setattr__(self, "n_times", int(self.n_times))
        object.__setattr__(self, "levels", tuple(float(x) for x in self.levels))
        if self.file_extent is None:
            object.__setattr__(self, "file_extent", self.extent)
        if self.vector_frame not in ("east_north", "grid"):
            raise DataError(f'vector_frame must be "east_north" or "grid", got {self.vector_frame!r}')
        if not self.grid_layout:
            object.__setattr__(self, "grid_layout", "geographic" if self.is_geographic else "projected")
        object.__setattr__(self, "level_axis", tuple(self.level_axis))
        object.__setattr__(self, "notes", tuple(str(n) for n in self.notes))

    def east_north(self) -> tuple[np.ndarray, np.ndarray]:
        """(u_east, v_north) m/s on this grid: the components as stored when they are east /
        north, else turned from the projected grid's x / y by the CRS's meridian convergence
        (as stored when no CRS is named)."""
        if self.vector_frame == "east_north" or self.crs_wkt is None:
            return self.u_mps, self.v_mps
        import pyproj

        xx, yy = np.meshgrid(self.x, self.y)
        ex, ey, nx, ny = grid_axes(pyproj.CRS.from_user_input(self.crs_wkt), xx, yy)
        return self.u_mps * ex + self.v_mps * ey, self.u_mps * nx + self.v_mps * ny

    @property
    def shape(self) -> tuple[int, int]:
        return self.u_mps.shape  # type: ignore[return-value]

    @property
    def nan_mask(self) -> np.ndarray:
        """(ny, nx) True where the file has no value (land in a current file)."""
        return ~np.isfinite(self.u_mps)

    @property
    def speed_mps(self) -> np.ndarray:
        """(ny, nx) mean speed, m/s (NaN where missing)."""
        return np.hypot(self.u_mps, self.v_mps)

    def wrap_lon(self, lon_deg):
        """Longitudes moved by whole turns into this grid's longitude range (geographic grids)."""
        lon = np.asarray(lon_deg, dtype=np.float64)
        if not self.is_geographic:
            return lon
        return self.x[0] + np.mod(lon - self.x[0], 360.0)

    def contains(self, x, y) -> np.ndarray:
        """True where the point (x, y) (lon, lat on a geographic grid) lies inside the data extent."""
        x = self.wrap_lon(x) if self.is_geographic else np.asarray(x, dtype=np.float64)
        y = np.asarray(y, dtype=np.float64)
        return (x >= self.x[0]) & (x <= self.x[-1]) & (y >= self.y[0]) & (y <= self.y[-1])

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """(x_min, x_max, y_min, y_max) of the cell centres."""
        return float(self.x[0]), float(self.x[-1]), float(self.y[0]), float(self.y[-1])
