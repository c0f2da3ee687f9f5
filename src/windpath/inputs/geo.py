"""From a file's grid to the planner's local metric grid, and back.

A mission on a latitude/longitude grid is planned in an azimuthal equidistant projection
centred on the geodesic midpoint of start and goal.  It is chosen over UTM because it has no
zone edges (south-east Queensland sits on the UTM 55/56 boundary), works across the
antimeridian and near the poles, and keeps distances from the centre exact: within 300 km of
the centre the scale error across is below 0.06 %, well under a planning cell.  So is a mission
given in latitude / longitude on a projected file that names its CRS: a projection's metres are
true to scale only on its standard lines (a polar stereographic grid true at the pole stretches
distances by 4 % at 66°N, a Lambert grid by 1.5 % at 10° from its standard parallel), and a
route planned in them would be timed that much too long.  The file is then read at each planning
cell through its CRS.  A mission given in a projected file's x/y metres is planned in the file's
own coordinates, as given.

Wind is resampled bilinearly to the planning cells (u, v and the σ of speed and direction),
then each vector is turned from true east/north into the local x/y (the meridian convergence,
a degree or two at a few hundred kilometres), keeping its speed.  On a projected frame the
planner's x / y are the grid's own axes, not east / north away from the central meridian:
grid-relative components (``x_wind`` / ``y_wind``, the usual case on a projected product) are
used as they are, east / north components are turned into the grid's x / y by the meridian
convergence, and :meth:`LocalGrid.to_east_north` turns local vectors back to true east / north
for maps and reports.  A cell that touches a missing
value (land in a current file) becomes an obstacle, and so does one outside the data.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from windpath.angles import N_DIRECTIONS
from windpath.errors import DataError, InvalidParameterError
from windpath.inputs.mesh_kernels import MESH_KERNEL_POINTS, bilinear_mesh_rows, rotate_on_lattice
from windpath.inputs.windfile.cf import grid_axes
from windpath.inputs.windfile.memory import MachineMemory, check_fits
from windpath.inputs.windfile.winddata import WindData
from windpath.wind.field import WindField

__all__ = [
    "LocalGrid",
    "LocalWind",
    "check_plan_size",
    "lonlat_box",
    "mission_grid",
    "plan_memory_bytes",
    "projection_scales",
    "bilinear_mesh",
    "resample_wind",
]

#: Bytes per planning cell besides the stencil: the WindField's u and v (2 float64; a mission's
#: single σ holds none), the solver's padded values, its policy and the shortest-path start's
#: frame (3 float64 at their peak), the masks, and the float64 rewards the paper objective keeps
#: (4 bytes more per action than the stencil's float32 below).  The time objective's 4096² plan
#: peaked at 51 bytes a cell beyond its stencil and the interpreter (docs in :func:`plan_memory_bytes`).
PLAN_BYTES_PER_CELL = 10 * 8
#: Bytes per cell and action of the MDP: transitions float32 (rows, A, 8, cols) and rewards
#: float32 (rows, A, cols) (see windpath.mdp.GridMDP and windpath.objectives.cost_mdp).
STENCIL_BYTES_PER_ACTION = N_DIRECTIONS * 4 + 4
#: Bytes per cell of mission_grid's own arrays on the untrimmed grid (coordinates and masks).
GRID_BYTES_PER_CELL = 6 * 8
#: No grid beyond this many cells is sized (its count alone would overflow an index).
MAX_GRID_CELLS = 1e12


def plan_memory_bytes(shape, n_actions: int = N_DIRECTIONS) -> int:
    """Estimated peak memory (bytes) of building and solving the MDP of a (rows, cols) grid.

    ``rows·cols·(A·(8·4 + 4) + 80)``: the float32 stencil (rows, A, 8, cols) and rewards
    (rows, A, cols), and 10 float64 of wind and solver arrays per cell.  With the 8 actions of
    the time and paper objectives that is 368 bytes a cell (6.2 GB for 4096 x 4096, whose whole
    ``windpath plan`` process peaked at 5.9 GB, the interpreter and libraries included); the
    energy objective offers 8 actions per airspeed.
    """
    rows, cols = (float(n) for n in shape)
    if int(n_actions) != n_actions or n_actions < 1:
        raise InvalidParameterError(f"n_actions must be a positive integer, got {n_actions}")
    cells = rows * cols
    return int(min(cells, MAX_GRID_CELLS) * (int(n_actions) * STENCIL_BYTES_PER_ACTION + PLAN_BYTES_PER_CELL))


def check_plan_size(
    shape,
    n_actions: int = N_DIRECTIONS,
    *,
    what: str = "use a larger cell_size_m",
    memory: MachineMemory | None = None,
) -> int:
    """The plan's estimated bytes (:func:`plan_memory_bytes`); DataError when over the memory
    available, naming the grid, the estimate, the machine's memory and ``what`` to change.

    ``memory`` defaults to this machine's (:func:`windpath.inputs.windfile.memory.machine_memory`).
    """
    rows, cols = (int(n) for n in shape)
    need = plan_memory_bytes((rows, cols), n_actions)
    check_fits(need, f"a {rows} x {cols} plan ({int(n_actions)} actions)", what, memory)
    return need


#: a projected file whose metres are this far from true along a mission given in them gets a warning
PROJECTION_STRETCH_WARNING = 0.005


def projection_scales(crs_wkt: str, x_m, y_m) -> tuple[float, float]:
    """(lowest, highest) scale factor of a projected CRS, along meridians and parallels, at
    points given in its x / y metres: above 1 its metres are longer than true there.  (1, 1)
    where pyproj cannot tell."""
    import pyproj

    crs = pyproj.CRS.from_user_input(crs_wkt)
    try:
        to_geodetic = pyproj.Transformer.from_crs(crs, crs.geodetic_crs, always_xy=True)
        lon, lat = to_geodetic.transform(np.asarray(x_m, dtype=np.float64), np.asarray(y_m, dtype=np.float64))
        factors = pyproj.Proj(crs).get_factors(lon, lat)
        scales = np.concatenate([np.atleast_1d(factors.meridional_scale), np.atleast_1d(factors.parallel_scale)])
    except (pyproj.exceptions.CRSError, pyproj.exceptions.ProjError, TypeError):
        return 1.0, 1.0
    scales = scales[np.isfinite(scales)]
    return (float(scales.min()), float(scales.max())) if scales.size else (1.0, 1.0)


def lonlat_box(grid, box_m, lon_ref: float, pad_deg: float = 0.0):
    """(lon_min, lon_max, lat_min, lat_max) covering a local rectangle (x0, x1, y0, y1) metres.

    Longitudes are kept continuous near ``lon_ref`` (so a box across the antimeridian is not the
    whole world); a box around a pole holds every longitude.  ``pad_deg`` widens it on each side.
    """
    x0, x1, y0, y1 = box_m
    t = np.linspace(0.0, 1.0, 33)
    xs = np.concatenate([x0 + (x1 - x0) * t, np.full(t.size, x1), x1 - (x1 - x0) * t, np.full(t.size, x0)])
    ys = np.concatenate([np.full(t.size, y0), y0 + (y1 - y0) * t, np.full(t.size, y1), y1 - (y1 - y0) * t])
    lon, lat = grid.to_lonlat(xs, ys)
    lon = lon_ref + (np.mod(lon - lon_ref + 180.0, 360.0) - 180.0)
    lat_min, lat_max = float(lat.min()) - pad_deg, float(lat.max()) + pad_deg
    for pole in (90.0, -90.0):
        x_pole, y_pole = grid.from_lonlat(0.0, pole)
        if np.isfinite(x_pole) and x0 <= float(x_pole) <= x1 and y0 <= float(y_pole) <= y1:
            return (-180.0, 540.0, -90.0 if pole < 0 else lat_min, 90.0 if pole > 0 else lat_max)
    return (float(lon.min()) - pad_deg, float(lon.max()) + pad_deg, max(lat_min, -90.0), min(lat_max, 90.0))


@dataclass(frozen=True)
class LocalGrid:
    """The local metric frame (x east, y north, metres) a mission is planned in.

    Attributes:
        is_geographic: True when the local frame is an azimuthal equidistant projection centred
            on (lon0_deg, lat0_deg), true to scale: a latitude / longitude file's, or a projected
            file's (``source_crs_wkt``) for a mission given in latitude / longitude.  False: the
            projected file's own x / y.
        lon0_deg, lat0_deg: the projection centre (None on a projected frame).
        source_crs_wkt: the file's projected coordinate reference system, when named: the local
            frame itself when not ``is_geographic``, else what :meth:`to_source` converts to.
    """

    is_geographic: bool
    lon0_deg: float | None = None
    lat0_deg: float | None = None
    source_crs_wkt: str | None = None
    _to_local: object = field(default=None, repr=False, compare=False)
    _from_local: object = field(default=None, repr=False, compare=False)
    #: local metres to the projected file's x / y and back (an equidistant frame on a projected file)
    _to_file: object = field(default=None, repr=False, compare=False)
    _from_file: object = field(default=None, repr=False, compare=False)
    #: the lattices of :meth:`east_north_axes_on_mesh`, by mesh (an ensemble's members share one)
    _mesh_lattices: dict = field(default_factory=dict, repr=False, compare=False)

    def __post_init__(self) -> None:
        import pyproj

        if self.is_geographic:
            if self.lon0_deg is None or self.lat0_deg is None:
                raise InvalidParameterError("a geographic LocalGrid needs lon0_deg and lat0_deg")
            if not (-90.0 <= self.lat0_deg <= 90.0 and np.isfinite(self.lon0_deg)):
                raise InvalidParameterError(f"invalid projection centre ({self.lon0_deg}, {self.lat0_deg})")
            lon0 = float((self.lon0_deg + 180.0) % 360.0 - 180.0)
            object.__setattr__(self, "lon0_deg", lon0)
            object.__setattr__(self, "lat0_deg", float(self.lat0_deg))
            source = pyproj.CRS.from_epsg(4326)
        elif self.source_crs_wkt is not None:
            source = pyproj.CRS.from_user_input(self.source_crs_wkt)
        else:
            return
        local = self.crs if self.is_geographic else source
        lonlat = pyproj.CRS.from_epsg(4326)
        object.__setattr__(self, "_to_local", pyproj.Transformer.from_crs(lonlat, local, always_xy=True))
        object.__setattr__(self, "_from_local", pyproj.Transformer.from_crs(local, lonlat, always_xy=True))
        if self.is_geographic and self.source_crs_wkt is not None:
            file_crs = pyproj.CRS.from_user_input(self.source_crs_wkt)
            object.__setattr__(self, "_to_file", pyproj.Transformer.from_crs(local, file_crs, always_xy=True))
            object.__setattr__(self, "_from_file", pyproj.Transformer.from_crs(file_crs, local, always_xy=True))

    # ---- named constructors -------------------------------------------------------------
    @classmethod
    def centred_between(cls, start_lonlat, goal_lonlat, source_crs_wkt: str | None = None) -> "LocalGrid":
        """Azimuthal equidistant frame centred on the geodesic midpoint of two (lon, lat) points;
        ``source_crs_wkt``: the projected file's CRS, whose x / y :meth:`to_source` gives."""
        import pyproj

        geod = pyproj.Geod(ellps="WGS84")
        (lon1, lat1), (lon2, lat2) = start_lonlat, goal_lonlat
        azimuth, _, distance = geod.inv(lon1, lat1, lon2, lat2)
        lon0, lat0, _ = geod.fwd(lon1, lat1, azimuth, distance / 2.0)
        return cls(is_geographic=True, lon0_deg=lon0, lat0_deg=lat0, source_crs_wkt=source_crs_wkt)

    @classmethod
    def projected(cls, source_crs_wkt: str | None = None) -> "LocalGrid":
        """The file's own x/y metres as the local frame (identity), with its CRS if known."""
        return cls(is_geographic=False, source_crs_wkt=source_crs_wkt)

    # ---- conversions --------------------------------------------------------------------
    @property
    def crs(self):
        """The pyproj CRS of the local frame (None on a projected grid without a named CRS)."""
        import pyproj

        if self.is_geographic:
            return pyproj.CRS.from_proj4(
                f"+proj=aeqd +lat_0={self.lat0_deg} +lon_0={self.lon0_deg} +x_0=0 +y_0=0 +datum=WGS84 +units=m"
            )
        return None if self.source_crs_wkt is None else pyproj.CRS.from_user_input(self.source_crs_wkt)

    @property
    def has_lonlat(self) -> bool:
        """True when local metres can be turned into longitude/latitude."""
        return self._from_local is not None

    @property
    def description(self) -> str:
        if self.is_geographic:
            centre = f"azimuthal equidistant centred on lon {self.lon0_deg:.5f}, lat {self.lat0_deg:.5f} (WGS84)"
            if self.source_crs_wkt is not None:
                import pyproj

                name = pyproj.CRS.from_user_input(self.source_crs_wkt).name
                return f"{centre}, true to scale; the file's projected x/y ({name}) read at each cell"
            return centre
        if self.source_crs_wkt is not None:
            return f"the file's projected x/y metres ({self.crs.name})"
        return "the file's projected x/y metres (no CRS named: positions stay in x_m/y_m)"

    def from_lonlat(self, lon_deg, lat_deg):
        """(x_m, y_m) in the local frame of points given in degrees."""
        if self._to_local is None:
            raise DataError("this projected grid names no coordinate reference system; give positions as x_m/y_m")
        x, y = self._to_local.transform(np.asarray(lon_deg, dtype=np.float64), np.asarray(lat_deg, dtype=np.float64))
        return np.asarray(x), np.asarray(y)

    def to_lonlat(self, x_m, y_m):
        """(lon_deg, lat_deg) of points given in local metres; lon in [-180, 180)."""
        if self._from_local is None:
            raise DataError("this projected grid names no coordinate reference system; positions stay in x_m/y_m")
        lon, lat = self._from_local.transform(np.asarray(x_m, dtype=np.float64), np.asarray(y_m, dtype=np.float64))
        return (np.asarray(lon) + 180.0) % 360.0 - 180.0, np.asarray(lat)

    @property
    def reads_projected_file(self) -> bool:
        """True for an equidistant frame on a projected file (its x / y are the source's)."""
        return self._to_file is not None

    def from_source(self, x, y):
        """Local metres of points in the file's coordinates (lon/lat, or projected x/y)."""
        if self._from_file is not None:
            fx, fy = self._from_file.transform(np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64))
            return np.asarray(fx), np.asarray(fy)
        if self.is_geographic:
            return self.from_lonlat(x, y)
        return np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)

    def to_source(self, x_m, y_m):
        """The file's coordinates (lon/lat, or projected x/y) of points in local metres."""
        if self._to_file is not None:
            fx, fy = self._to_file.transform(np.asarray(x_m, dtype=np.float64), np.asarray(y_m, dtype=np.float64))
            return np.asarray(fx), np.asarray(fy)
        if self.is_geographic:
            return self.to_lonlat(x_m, y_m)
        return np.asarray(x_m, dtype=np.float64), np.asarray(y_m, dtype=np.float64)

    def east_north_axes(self, x_m, y_m):
        """Unit vectors of true east and true north in the local frame at local points.

        Returns (east_x, east_y, north_x, north_y), each shaped like the points: the directions
        of short steps due east and due north, projected.  The projection is not conformal, so
        the two are not exactly perpendicular away from the centre (by about 0.01° at 150 km).
        """
        x_m, y_m = np.broadcast_arrays(np.asarray(x_m, dtype=np.float64), np.asarray(y_m, dtype=np.float64))
        if not self.is_geographic:
            if self.source_crs_wkt is not None:
                # a projected frame: east and north turn by the meridian convergence
                return grid_axes(self.crs, x_m, y_m)
            one, zero = np.ones(x_m.shape), np.zeros(x_m.shape)
            return one, zero, zero.copy(), one.copy()
        lon, lat = self.to_lonlat(x_m, y_m)
        step = 1e-4  # degrees of arc, about 11 m: a local tangent
        sign = np.where(lat + step <= 90.0, 1.0, -1.0)
        xn, yn = self.from_lonlat(lon, lat + sign * step)
        xe, ye = self.from_lonlat(lon + step / np.maximum(np.cos(np.radians(lat)), 1e-9), lat)
        nx, ny = sign * (xn - x_m), sign * (yn - y_m)
        ex, ey = xe - x_m, ye - y_m
        n_len, e_len = np.hypot(nx, ny), np.hypot(ex, ey)
        return ex / e_len, ey / e_len, nx / n_len, ny / n_len

    def east_north_axes_on_mesh(self, x_m, y_m):
        """:meth:`east_north_axes` at the mesh of the 1-D axes ``x_m`` (C,) and ``y_m`` (R,):
        four (R, C) arrays.

        A mesh of more than :data:`MESH_AXES_EXACT_POINTS` points takes them exactly at a lattice
        of at most :data:`MESH_AXES_NODES` x :data:`MESH_AXES_NODES` of its points (its first and
        last rows and columns among them) and bilinearly in between, renormalised: the directions
        of east and north turn smoothly across a projection (the meridian convergence), and
        projecting all of a 4096² grid's 16.7 M points would take 10 s and 1.6 GB.  The lattice
        is checked at the midpoints of its intervals: where the interpolated directions are off
        by more than :data:`MESH_AXES_TOLERANCE_RAD` there (near a pole), every point is taken
        exactly.  The lattice is kept for the next call on the same mesh (an ensemble's members).
        """
        x_m, y_m = np.asarray(x_m, dtype=np.float64), np.asarray(y_m, dtype=np.float64)
        lattice = self.east_north_lattice(x_m, y_m)
        if lattice is None:
            return self.east_north_axes(*np.meshgrid(x_m, y_m))
        coarse, ix, iy = lattice
        return _interpolate(coarse, ix, iy, np.arange(x_m.size), np.arange(y_m.size))

    def east_north_lattice(self, x_m, y_m):
        """The checked lattice that :meth:`east_north_axes_on_mesh` interpolates on the mesh of
        ``x_m`` (C,) and ``y_m`` (R,): ((east_x, east_y, north_x, north_y) at its nodes, the node
        columns, the node rows), or None where every point is taken exactly (a small mesh, or
        one the lattice does not fit)."""
        x_m, y_m = np.asarray(x_m, dtype=np.float64), np.asarray(y_m, dtype=np.float64)
        if x_m.size * y_m.size <= MESH_AXES_EXACT_POINTS:
            return None

        def make():
            ix, iy = _lattice(x_m.size), _lattice(y_m.size)
            coarse = self.east_north_axes(*np.meshgrid(x_m[ix], y_m[iy]))
            mid_x, mid_y = (ix[:-1] + ix[1:]) // 2, (iy[:-1] + iy[1:]) // 2
            exact = self.east_north_axes(*np.meshgrid(x_m[mid_x], y_m[mid_y]))
            # a node off the projection (NaN) would blur into its neighbours: exact points there
            smooth = all(np.isfinite(a).all() for a in (*coarse, *exact)) and (
                _turn_rad(_interpolate(coarse, ix, iy, mid_x, mid_y), exact) <= MESH_AXES_TOLERANCE_RAD
            )
            return (coarse, ix, iy) if smooth else None

        return self._kept_lattice((x_m.tobytes(), y_m.tobytes()), make)

    def to_source_on_mesh(self, x_m, y_m):
        """:meth:`to_source` at the mesh of the 1-D axes ``x_m`` (C,) and ``y_m`` (R,): two (R, C)
        arrays.

        On an equidistant frame, a mesh of more than :data:`MESH_AXES_EXACT_POINTS` points is
        projected exactly at a lattice of its points (:func:`_source_lattice`: nodes at most
        :data:`MESH_SOURCE_SPACING_M` apart, its first and last rows and columns among them) and
        bilinearly in between (longitudes unwrapped across ±180°; a projected file's x / y as
        they are): projecting every centre of a 3.3-million-cell grid took 2.9 s a time.  The
        lattice is checked at the midpoints of its intervals: where an interpolated centre lies
        more than :data:`MESH_SOURCE_TOLERANCE_M` from its exact position there, every point is
        projected.  Kept for the next call on the same mesh.
        """
        x_m, y_m = np.asarray(x_m, dtype=np.float64), np.asarray(y_m, dtype=np.float64)
        if not self.is_geographic or x_m.size * y_m.size <= MESH_AXES_EXACT_POINTS:
            return self.to_source(*np.meshgrid(x_m, y_m))
        planar = self.reads_projected_file  # the file's metres, else longitude and latitude

        def make():
            ix, iy = _source_lattice(x_m), _source_lattice(y_m)
            sx, sy = self.to_source(*np.meshgrid(x_m[ix], y_m[iy]))
            if not planar:
                sx = np.unwrap(np.unwrap(sx, period=360.0, axis=1), period=360.0, axis=0)
            mid_x, mid_y = (ix[:-1] + ix[1:]) // 2, (iy[:-1] + iy[1:]) // 2
            exact_x, exact_y = self.to_source(*np.meshgrid(x_m[mid_x], y_m[mid_y]))
            near_x, near_y = _bilinear_lattice((sx, sy), ix, iy, mid_x, mid_y)
            if planar:
                error_m = np.hypot(near_x - exact_x, near_y - exact_y)
            else:
                d_lon = np.radians((near_x - exact_x + 180.0) % 360.0 - 180.0) * np.cos(np.radians(exact_y))
                error_m = _EARTH_RADIUS_M * np.hypot(d_lon, np.radians(near_y - exact_y))
            smooth = bool(np.isfinite(sx).all() and np.isfinite(sy).all() and np.isfinite(error_m).all()
                          and error_m.max() <= MESH_SOURCE_TOLERANCE_M)
            return ((sx, sy), ix, iy) if smooth else None

        lattice = self._kept_lattice(("file" if planar else "source", x_m.tobytes(), y_m.tobytes()), make)
        if lattice is None:
            return self.to_source(*np.meshgrid(x_m, y_m))
        coarse, ix, iy = lattice
        sx, sy = _bilinear_lattice(coarse, ix, iy, np.arange(x_m.size), np.arange(y_m.size))
        return (sx, sy) if planar else ((sx + 180.0) % 360.0 - 180.0, sy)

    def _kept_lattice(self, key, make):
        """The lattice kept under ``key``, made by ``make()`` the first time (None: take every point
        exactly); at most MESH_LATTICES_KEPT are kept."""
        if key not in self._mesh_lattices:
            if len(self._mesh_lattices) >= MESH_LATTICES_KEPT:
                self._mesh_lattices.clear()
            self._mesh_lattices[key] = make()
        return self._mesh_lattices[key]

    def to_east_north(self, u, v, x_m, y_m):
        """(east, north) components of local-frame vectors (u along x, v along y) at local points:
        what a map in longitude / latitude or a report in compass terms shows.  The identity on
        a projected frame without a CRS."""
        ex, ey, nx, ny = self.east_north_axes(x_m, y_m)
        u, v = np.asarray(u, dtype=np.float64), np.asarray(v, dtype=np.float64)
        return u * ex + v * ey, u * nx + v * ny

    def north_bearing_rad(self, x_m, y_m):
        """Bearing of true north in the local frame, radians, at local points (on a projected
        grid the meridian convergence; 0 without a CRS)."""
        if not self.is_geographic:
            if self.source_crs_wkt is not None:
                _, _, nx, ny = self.east_north_axes(x_m, y_m)
                return np.arctan2(nx, ny)
            return np.zeros(np.broadcast(np.asarray(x_m), np.asarray(y_m)).shape)
        lon, lat = self.to_lonlat(x_m, y_m)
        step = 1e-4  # degrees of latitude, about 11 m: a local tangent, far from the poles' singularity
        sign = np.where(lat + step <= 90.0, 1.0, -1.0)
        x2, y2 = self.from_lonlat(lon, lat + sign * step)
        return np.arctan2(sign * (x2 - np.asarray(x_m)), sign * (y2 - np.asarray(y_m)))


@dataclass(frozen=True)
class LocalWind:
    """A wind field resampled onto the planning grid.

    Attributes:
        wind: the WindField (rows, cols); cells with no data hold zero wind and zero σ.
        no_data: (rows, cols) True where a cell touches a missing value in the file (land).
        outside: (rows, cols) True where a cell centre lies outside the file's extent.
    """

    wind: WindField
    no_data: np.ndarray
    outside: np.ndarray

    @property
    def blocked(self) -> np.ndarray:
        """(rows, cols) cells the planner must treat as obstacles."""
        return self.no_data | self.outside


#: meshes of at most this many points get their east / north axes exactly at every point (a
#: larger one's lattice and its check points are at most 33 k points)
MESH_AXES_EXACT_POINTS = 1 << 16
#: lattices a LocalGrid keeps (east / north axes and cell positions of each mesh it has resampled onto;
#: at most 0.5 MB each for the axes, 17 MB for the positions of a 4000 km grid's 4 km nodes)
MESH_LATTICES_KEPT = 4
#: lattice nodes per axis from which a larger mesh's axes are interpolated
MESH_AXES_NODES = 129


#: the most apart the lattice nodes of a mesh's longitudes and latitudes lie, metres: their
#: bilinear error grows as the spacing squared over the earth's radius (0.3 m at 4 km)
MESH_SOURCE_SPACING_M = 4000.0
#: the most an interpolated cell centre may lie from its exact longitude / latitude at the
#: lattice's check points, metres: far below any planning cell or file's grid spacing
MESH_SOURCE_TOLERANCE_M = 0.5
_EARTH_RADIUS_M = 6_371_008.8


def _lattice(n: int, nodes: int | None = None) -> np.ndarray:
    """Indices of at most ``nodes`` (default MESH_AXES_NODES) points of an axis of n, its first
    and last included."""
    nodes = MESH_AXES_NODES if nodes is None else nodes
    return np.unique(np.linspace(0, n - 1, min(n, nodes)).round().astype(np.int64))


def _source_lattice(axis_m: np.ndarray) -> np.ndarray:
    """Lattice indices along a mesh axis for :meth:`LocalGrid.to_source_on_mesh`: at least
    MESH_AXES_NODES, and no two nodes more than MESH_SOURCE_SPACING_M apart."""
    extent = float(axis_m[-1] - axis_m[0]) if axis_m.size > 1 else 0.0
    return _lattice(axis_m.size, max(MESH_AXES_NODES, int(np.ceil(abs(extent) / MESH_SOURCE_SPACING_M)) + 1))


#: the most an interpolated east or north direction may be off at the lattice's check points:
#: 0.006°, far below what a forecast's wind direction means, and above what the lattice misses on a
#: continental grid (at most 3.4e-5 rad on the 4096 km LAEA benchmark grid; the exact directions are
#: themselves finite differences over 11 m steps)
MESH_AXES_TOLERANCE_RAD = 1e-4


def _bracket(nodes: np.ndarray, at: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For each index in ``at``, the lattice interval it lies in (into ``nodes``) and its weight
    toward that interval's upper node."""
    k = np.clip(np.searchsorted(nodes, at, side="right") - 1, 0, nodes.size - 2)
    return k, (at - nodes[k]) / (nodes[k + 1] - nodes[k])


def _bilinear_lattice(coarse, ix, iy, at_x, at_y) -> list[np.ndarray]:
    """Each array of ``coarse`` (given at the mesh of indices iy x ix) at the mesh of indices
    at_y x at_x, bilinear between the lattice's nodes."""
    (cx, wx), (cy, wy) = _bracket(ix, at_x), _bracket(iy, at_y)
    out = []
    for a in coarse:
        rows = a[cy] * (1.0 - wy)[:, None] + a[cy + 1] * wy[:, None]  # (len(at_y), nodes in x): small
        full = rows[:, cx] * (1.0 - wx)
        full += rows[:, cx + 1] * wx
        out.append(full)
    return out


def _interpolate(coarse, ix, iy, at_x, at_y):
    """Unit (east_x, east_y, north_x, north_y) at the mesh of indices at_y x at_x, bilinear between
    the lattice ``coarse`` (four arrays at the mesh iy x ix), renormalised."""
    out = _bilinear_lattice(coarse, ix, iy, at_x, at_y)
    for a, b in (out[:2], out[2:]):
        length = np.hypot(a, b)
        a /= length
        b /= length
    return tuple(out)


def _turn_rad(axes, reference) -> float:
    """The largest angle (radians) between the east, or the north, directions of two axis sets."""
    ex, ey, nx, ny = axes
    rx_e, ry_e, rx_n, ry_n = reference
    east = np.abs(np.arctan2(ex * ry_e - ey * rx_e, ex * rx_e + ey * ry_e))
    north = np.abs(np.arctan2(nx * ry_n - ny * rx_n, nx * rx_n + ny * ry_n))
    return float(max(np.nanmax(east), np.nanmax(north)))


def _source_points(data: WindData, grid: LocalGrid, x_m, y_m):
    """The file's coordinates of the mesh of the local axes ``x_m`` (C,) and ``y_m`` (R,): two
    (R, C) arrays, or, on a projected frame (the file's own x / y), the axes themselves as a
    (1, C) row and an (R, 1) column, which broadcast to the mesh."""
    if not grid.is_geographic:
        return np.asarray(x_m, dtype=np.float64)[None, :], np.asarray(y_m, dtype=np.float64)[:, None]
    sx, sy = grid.to_source_on_mesh(x_m, y_m)
    if data.is_geographic:
        sx = data.wrap_lon(sx)
    return sx, sy


def mission_grid(
    data: WindData,
    grid: LocalGrid,
    points_m,
    cell_size_m: float,
    margin_m: float,
    n_actions: int = N_DIRECTIONS,
    memory: MachineMemory | None = None,
) -> tuple[float, float, tuple[int, int]]:
    """Origin (x, y of cell [0, 0]'s centre) and shape of a planning grid covering ``points_m``.

    The grid covers the (n, 2) local points with ``margin_m`` on each side, puts the first
    point (the start) exactly on a cell centre, and is trimmed of whole border rows and columns
    that lie outside the data.  Raises DataError when the untrimmed grid's own arrays or the
    trimmed grid's plan (:func:`check_plan_size` with ``n_actions``) would not fit in memory.
    """
    if not (np.isfinite(cell_size_m) and cell_size_m > 0):
        raise InvalidParameterError(f"cell_size_m must be a positive number, got {cell_size_m}")
    if not (np.isfinite(margin_m) and margin_m >= 0):
        raise InvalidParameterError(f"margin_m must be a non-negative number, got {margin_m}")
    pts = np.asarray(points_m, dtype=np.float64).reshape(-1, 2)
    if not np.all(np.isfinite(pts)):
        raise InvalidParameterError(f"the grid's points must be finite metres, got {pts.tolist()}")
    anchor = pts[0]
    lo = pts.min(axis=0) - margin_m
    hi = pts.max(axis=0) + margin_m
    # Counted in floats first: a tiny cell would overflow an integer before any check.
    with np.errstate(over="ignore", invalid="ignore"):
        n_lo = np.ceil((anchor - lo) / cell_size_m)
        n_hi = np.ceil((hi - anchor) / cell_size_m)
        counts = n_lo + n_hi + 1
    cells = max(float(counts[0]), 2.0) * max(float(counts[1]), 2.0)  # Python floats reach inf quietly
    if not (np.all(np.isfinite(counts)) and cells <= MAX_GRID_CELLS):
        raise DataError(
            f"a planning grid of {cell_size_m:g} m cells over {margin_m:g} m margins would have more than "
            f"{MAX_GRID_CELLS:.0e} cells; use a larger cell_size_m or a smaller margin_m"
        )
    check_fits(
        cells * GRID_BYTES_PER_CELL,
        f"laying out a planning grid of {int(counts[1])} x {int(counts[0])} cells",
        "use a larger cell_size_m or a smaller margin_m",
        memory,
    )
    origin = anchor - n_lo * cell_size_m
    cols, rows = counts.astype(int)
    rows, cols = max(rows, 2), max(cols, 2)
    x = origin[0] + np.arange(cols) * cell_size_m
    y = origin[1] + np.arange(rows) * cell_size_m
    inside = data.contains(*_source_points(data, grid, x, y))
    keep_rows = np.flatnonzero(inside.any(axis=1))
    keep_cols = np.flatnonzero(inside.any(axis=0))
    if keep_rows.size < 2 or keep_cols.size < 2:
        raise DataError("the mission area does not overlap the wind data: check the positions and the file")
    r0, r1 = keep_rows[0], keep_rows[-1]
    c0, c1 = keep_cols[0], keep_cols[-1]
    shape = (int(r1 - r0 + 1), int(c1 - c0 + 1))
    check_plan_size(shape, n_actions, what="use a larger cell_size_m or a smaller margin_m", memory=memory)
    return float(x[c0]), float(y[r0]), shape


def bilinear(y_axis: np.ndarray, x_axis: np.ndarray, fields, py: np.ndarray, px: np.ndarray) -> list[np.ndarray]:
    """Bilinear interpolation of several fields on one rectilinear grid at the same points.

    Args:
        y_axis, x_axis: (ny,), (nx,) strictly increasing node coordinates, at least 2 each.
        fields: arrays (ny, nx) of values at the nodes.
        py, px: the points' coordinates, arrays of one shape.

    Returns one array of the points' shape per field: NaN at a point outside the axes' range,
    and NaN where any of the four surrounding nodes is NaN (even one of zero weight), as
    scipy's ``RegularGridInterpolator(method="linear", bounds_error=False, fill_value=nan)``
    gives.  The cell and weights of each point are found once for all fields, a block of
    points at a time, so a 4096 x 4096 grid needs no full-size temporaries beyond the results.
    """
    py, px = np.asarray(py, dtype=np.float64), np.asarray(px, dtype=np.float64)
    out = [np.empty(py.shape) for _ in fields]
    flat_y, flat_x = py.reshape(-1), px.reshape(-1)
    flat_out = [o.reshape(-1) for o in out]
    block = 1 << 18  # points per block: a few MB of temporaries
    for p0 in range(0, flat_y.size, block):
        qy, qx = flat_y[p0 : p0 + block], flat_x[p0 : p0 + block]
        # the node at or below each point (side="right"), the last cell for a point on the far edge
        iy = np.clip(np.searchsorted(y_axis, qy, side="right") - 1, 0, y_axis.size - 2)
        ix = np.clip(np.searchsorted(x_axis, qx, side="right") - 1, 0, x_axis.size - 2)
        ty = (qy - y_axis[iy]) / (y_axis[iy + 1] - y_axis[iy])
        tx = (qx - x_axis[ix]) / (x_axis[ix + 1] - x_axis[ix])
        outside = ~((qy >= y_axis[0]) & (qy <= y_axis[-1]) & (qx >= x_axis[0]) & (qx <= x_axis[-1]))
        for values, dest in zip(fields, flat_out):
            below = values[iy, ix] * (1.0 - tx) + values[iy, ix + 1] * tx
            above = values[iy + 1, ix] * (1.0 - tx) + values[iy + 1, ix + 1] * tx
            res = below * (1.0 - ty) + above * ty
            res[outside] = np.nan
            dest[p0 : p0 + block] = res
    return out


def bilinear_mesh(y_axis: np.ndarray, x_axis: np.ndarray, fields, py: np.ndarray, px: np.ndarray) -> list[np.ndarray]:
    """:func:`bilinear` at the mesh of the points' own axes ``py`` (R,) x ``px`` (C,): (R, C) arrays.

    The same values bit for bit (along x on the rows needed, then along y, the operations
    :func:`bilinear` does per point, with its NaN rules), found once per row and column instead
    of once per point: a 4096² planning grid on the file's own projected axes.  A mesh of more
    than :data:`~windpath.inputs.mesh_kernels.MESH_KERNEL_POINTS` points is computed by a
    compiled kernel, the same values again.
    """
    py, px = np.asarray(py, dtype=np.float64), np.asarray(px, dtype=np.float64)
    (iy, ty), (ix, tx) = _bracket(y_axis, py), _bracket(x_axis, px)  # as bilinear's cells and weights
    out_y, out_x = ~((py >= y_axis[0]) & (py <= y_axis[-1])), ~((px >= x_axis[0]) & (px <= x_axis[-1]))
    if py.size * px.size > MESH_KERNEL_POINTS:
        out = [np.empty((py.size, px.size)) for _ in fields]
        for values, res in zip(fields, out):
            bilinear_mesh_rows(np.ascontiguousarray(values, dtype=np.float64), iy, ty, ix, tx, out_y, out_x, res)
        return out
    lo, hi = int(iy.min()), int(iy.max()) + 2
    below_w, above_w = (1.0 - ty)[:, None], ty[:, None]
    outside = out_y[:, None] | out_x[None, :]
    out = []
    for values in fields:
        rows = values[lo:hi]
        along_x = rows[:, ix] * (1.0 - tx)
        along_x += rows[:, ix + 1] * tx
        res = along_x[iy - lo]
        res *= below_w
        above = along_x[iy + 1 - lo]
        above *= above_w
        res += above
        res[outside] = np.nan
        out.append(res)
    return out


def _rotated(u, v, axes) -> tuple[np.ndarray, np.ndarray]:
    """East / north components (u, v) turned onto the local ``axes`` (east_x, east_y, north_x,
    north_y), each vector keeping its speed."""
    ex, ey, nx, ny = axes
    u_local = u * ex + v * nx
    v_local = u * ey + v * ny
    with np.errstate(invalid="ignore", divide="ignore"):
        scale = np.where(np.hypot(u_local, v_local) > 0, np.hypot(u, v) / np.hypot(u_local, v_local), 1.0)
    u_local *= scale
    v_local *= scale
    return u_local, v_local


def resample_wind(
    data: WindData,
    grid: LocalGrid,
    *,
    origin_x_m: float,
    origin_y_m: float,
    shape: tuple[int, int],
    cell_size_m: float,
) -> LocalWind:
    """Bilinear resampling of the file's u, v and σ onto the planning cells' centres.

    Components are interpolated (not speed and direction), so a mean through a turning wind
    is the vector mean.  Interpolation runs in the file's own coordinates (degrees on a
    geographic grid); vectors are then rotated into the local frame.
    """
    rows, cols = shape
    x = origin_x_m + np.arange(cols) * cell_size_m
    y = origin_y_m + np.arange(rows) * cell_size_m
    sx, sy = _source_points(data, grid, x, y)
    outside = ~data.contains(sx, sy)
    given = [f for f in (data.sigma_speed_mps, data.sigma_direction_deg) if f is not None]
    if not grid.is_geographic:  # the cells lie on the file's own axes: a mesh (see _source_points)
        u, v, *sigmas = bilinear_mesh(data.y, data.x, [data.u_mps, data.v_mps, *given], y, x)
    else:
        # the equidistant frame carries true east / north (below): a projected file's
        # grid-relative components are turned to them first, on the file's own grid
        u_file, v_file = data.east_north() if grid.reads_projected_file else (data.u_mps, data.v_mps)
        u, v, *sigmas = bilinear(data.y, data.x, [u_file, v_file, *given], sy, sx)
    # a σ the file does not give is zero everywhere: a broadcast view, no grid of zeros
    sigma_speed = sigmas.pop(0) if data.sigma_speed_mps is not None else np.broadcast_to(0.0, shape)
    sigma_dir = sigmas.pop(0) if data.sigma_direction_deg is not None else np.broadcast_to(0.0, shape)
    no_data = ~(np.isfinite(u) & np.isfinite(v) & np.isfinite(sigma_speed) & np.isfinite(sigma_dir)) & ~outside
    bad = no_data | outside
    if grid.is_geographic or (data.vector_frame == "east_north" and grid.source_crs_wkt is not None):
        # Carry the vector on the local images of true east and north, keeping its speed (on a
        # projected frame, east / north components turn into the grid's x / y).
        lattice = grid.east_north_lattice(x, y) if rows * cols > MESH_KERNEL_POINTS else None
        if lattice is not None:  # the same arithmetic, compiled, in one pass
            coarse, ix, iy = lattice
            (cx, wx), (cy, wy) = _bracket(ix, np.arange(cols)), _bracket(iy, np.arange(rows))
            u_local, v_local = np.empty(shape), np.empty(shape)
            rotate_on_lattice(u, v, np.ascontiguousarray(np.stack(coarse)), cy, wy, cx, wx, u_local, v_local)
        else:
            u_local, v_local = _rotated(u, v, grid.east_north_axes_on_mesh(x, y))
    else:
        # grid-relative components of a projected file are already in the local frame (its
        # x / y), and a 4096 x 4096 grid skips seconds of arithmetic
        u_local, v_local = u, v
    for arr in (u_local, v_local, sigma_speed, sigma_dir):
        if arr.flags.writeable:  # not the zero σ views
            arr[bad] = 0.0
    wind = WindField(
        u_local,
        v_local,
        sigma_speed,
        sigma_dir,
        cell_size_m=cell_size_m,
        origin_x_m=origin_x_m,
        origin_y_m=origin_y_m,
    )
    for arr in (no_data, outside):
        arr.flags.writeable = False
    return LocalWind(wind=wind, no_data=no_data, outside=outside)
