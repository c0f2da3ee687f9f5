"""A route ready for export: waypoints in WGS 84 latitude / longitude, altitude and speed.

Every mission writer in :mod:`windpath.outputs` takes a :class:`Route`; none of them knows about
grids, MDPs or projections.  Altitudes are metres above the home position (the start waypoint),
the frame ground stations call "relative altitude"; an underwater vehicle's route has depths
below the surface instead (:attr:`Route.medium` ``"water"``).  Coordinates are kept to
:data:`COORDINATE_DECIMALS` decimals of a degree (about 1 cm), so files carry ``-27.47``, not
``-27.469999999999999``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Mapping

import numpy as np
import shapely

from windpath.errors import InvalidParameterError, WindpathError
from windpath.vehicle.model import VEHICLE_KINDS

__all__ = [
    "Route", "project_to_lonlat", "reference_lon", "unwrap_lon", "wrap_lon", "unwrap_geometry",
    "COORDINATE_DECIMALS", "round_coordinates",
]

#: decimals of a degree every written latitude / longitude keeps (1e-7° ≈ 1.1 cm)
COORDINATE_DECIMALS = 7


def round_coordinates(values) -> np.ndarray:
    """``values`` (degrees) rounded to :data:`COORDINATE_DECIMALS` decimals, as float64."""
    return np.round(np.asarray(values, dtype=np.float64), COORDINATE_DECIMALS) + 0.0  # + 0.0: no -0.0


def _positive(name: str, value: float, *, allow_zero: bool = False) -> float:
    value = float(value)
    ok = math.isfinite(value) and (value >= 0 if allow_zero else value > 0)
    if not ok:
        kind = "a non-negative" if allow_zero else "a positive"
        raise InvalidParameterError(f"{name} must be {kind} number, got {value}")
    return value


def wrap_lon(lon_deg) -> np.ndarray:
    """Longitudes moved by whole turns into [-180, 180) degrees (what the file formats hold)."""
    return np.mod(np.asarray(lon_deg, dtype=np.float64) + 180.0, 360.0) - 180.0


def unwrap_lon(lon_deg, reference_deg: float) -> np.ndarray:
    """Longitudes moved by whole turns to within 180° of ``reference_deg`` (continuous about it)."""
    return reference_deg + wrap_lon(np.asarray(lon_deg, dtype=np.float64) - reference_deg)


def reference_lon(grid, lon_deg=None) -> float | None:
    """The longitude a mission's region is drawn about: its projection centre (``lon0_deg``) when
    the grid has one, else the circular mean of ``lon_deg`` (None when there are none)."""
    lon0 = getattr(grid, "lon0_deg", None)
    if lon0 is not None:
        return float(lon0)
    lon = np.radians(np.asarray([] if lon_deg is None else lon_deg, dtype=np.float64))
    lon = lon[np.isfinite(lon)]
    if lon.size == 0:
        return None
    return float(np.degrees(np.arctan2(np.mean(np.sin(lon)), np.mean(np.cos(lon)))))


def unwrap_geometry(geometry, reference_deg: float | None):
    """A shapely geometry in lon / lat with every vertex's longitude continuous about ``reference_deg``
    (pieces cut at ±180° join up again); as it is when the reference is None."""
    if reference_deg is None:
        return geometry
    def move(xy: np.ndarray) -> np.ndarray:
        return np.stack([unwrap_lon(xy[:, 0], reference_deg), xy[:, 1]], axis=1)

    return shapely.transform(geometry, move)


def project_to_lonlat(grid, x_m, y_m) -> tuple[np.ndarray, np.ndarray]:
    """(lon, lat) degrees of metric points through ``grid.to_lonlat`` (vectorised or not).

    ``grid`` is the mission's projection object; a projection that takes scalars only is called
    point by point.  Longitudes are continuous about the region's :func:`reference_lon`: a region
    across the antimeridian gets longitudes past 180 (or below −180), so every map draws it at
    its own scale and joins its points the short way.  The file formats wrap them again
    (:func:`route_lonlat`).
    """
    x = np.asarray(x_m, dtype=np.float64)
    y = np.asarray(y_m, dtype=np.float64)
    lon, lat = grid.to_lonlat(x, y)
    lon, lat = np.asarray(lon, dtype=np.float64), np.asarray(lat, dtype=np.float64)
    if lon.shape != x.shape or lat.shape != y.shape:
        pairs = [grid.to_lonlat(float(a), float(b)) for a, b in zip(x.ravel(), y.ravel())]
        lon = np.array([p[0] for p in pairs], dtype=np.float64).reshape(x.shape)
        lat = np.array([p[1] for p in pairs], dtype=np.float64).reshape(y.shape)
    reference = reference_lon(grid, lon)
    if reference is not None:
        lon = unwrap_lon(lon, reference)
    return lon, lat


def route_lonlat(grid, points_m: np.ndarray) -> tuple[np.ndarray | None, str]:
    """((n, 2) (lon, lat) degrees of the metric ``points_m``, "") or (None, why there are none).

    Longitudes are wrapped into [-180, 180), the range every mission format holds; a route
    across the antimeridian then steps from near 180 to near −180, which ground stations, GPX
    and KML readers (``tessellate``) join the short way and GeoJSON splits (RFC 7946 §3.1.9).
    """
    if grid is None or not grid.has_lonlat:
        return None, "the mission's grid has no projection to longitude / latitude"
    try:
        lon, lat = project_to_lonlat(grid, points_m[:, 0], points_m[:, 1])
    except (WindpathError, NotImplementedError) as err:
        return None, f"the mission's grid gives no longitude / latitude ({err})"
    if not (np.all(np.isfinite(lon)) and np.all(np.isfinite(lat))):
        return None, "the mission's projection gave non-finite longitude / latitude for the waypoints"
    return np.stack([wrap_lon(lon), lat], axis=1), ""


@dataclass(frozen=True)
class Route:
    """Waypoints of one flight, start first and goal last.

    Attributes:
        lat_deg, lon_deg: (n,) WGS 84 latitude and longitude of each waypoint, degrees, n ≥ 2.
        altitude_m: flight altitude above the home position (the first waypoint), metres.
        cruise_speed_mps: commanded airspeed, m/s.
        acceptance_radius_m: distance at which a waypoint counts as reached, metres
            (0 = the autopilot's own default).
        leg_airspeeds_mps: (n − 1,) airspeed of each leg, m/s, or None to fly every leg at
            ``cruise_speed_mps``; the mission formats command a change of speed where it changes.
        name: a label for the mission files.
        no_fly: shapely (Multi)Polygons in lon / lat that the route avoids (written as exclusion
            geofences where the format has them).
        properties: JSON-serialisable facts about the route (times, energy, settings) that the
            formats with free-form properties carry along.
        kind: the vehicle kind (``"fixed-wing"``, ``"auv"``, ``"glider"``; see
            :data:`windpath.vehicle.model.VEHICLE_KINDS`); underwater kinds use ``depth_m``, not
            ``altitude_m``, and their speeds are through the water.
        depth_m: depth below the surface of an underwater vehicle, metres (0 = at the surface).
        waypoint_vertical_m: optional (n,) altitude above home (aircraft) or depth (underwater)
            of each waypoint, metres; None flies every waypoint at ``altitude_m`` / ``depth_m``.
        no_fly_names: how each of ``no_fly`` is named (as in error messages: ``"its name"`` or
            ``feature 3``, 1-based in its file); empty to number them 1, 2, ...
    """

    lat_deg: np.ndarray
    lon_deg: np.ndarray
    altitude_m: float
    cruise_speed_mps: float
    acceptance_radius_m: float = 0.0
    leg_airspeeds_mps: np.ndarray | None = None
    name: str = "windpath route"
    no_fly: tuple = ()
    properties: Mapping[str, Any] = field(default_factory=dict)
    kind: str = "fixed-wing"
    depth_m: float = 0.0
    waypoint_vertical_m: np.ndarray | None = None
    no_fly_names: tuple = ()

    def __post_init__(self) -> None:
        lat = np.asarray(self.lat_deg, dtype=np.float64).reshape(-1)
        lon = np.asarray(self.lon_deg, dtype=np.float64).reshape(-1)
        if lat.shape != lon.shape:
            raise InvalidParameterError(f"lat_deg has {lat.size} values but lon_deg has {lon.size}")
        if lat.size < 2:
            raise InvalidParameterError(
                f"a route needs at least 2 waypoints (start and goal), got {lat.size}; "
                "are the start and the goal the same cell?"
            )
        if not (np.all(np.isfinite(lat)) and np.all(np.isfinite(lon))):
            raise InvalidParameterError("waypoint latitudes and longitudes must be finite")
        if np.any(np.abs(lat) > 90) or np.any(np.abs(lon) > 180):
            raise InvalidParameterError(
                "waypoints must have latitude in [-90, 90] and longitude in [-180, 180] degrees "
                "(are latitude and longitude swapped?)"
            )
        lat, lon = round_coordinates(lat), round_coordinates(lon)
        for arr in (lat, lon):
            arr.flags.writeable = False
        object.__setattr__(self, "lat_deg", lat)
        object.__setattr__(self, "lon_deg", lon)
        object.__setattr__(self, "altitude_m", _positive("altitude_m", self.altitude_m))
        object.__setattr__(self, "cruise_speed_mps", _positive("cruise_speed_mps", self.cruise_speed_mps))
        object.__setattr__(
            self, "acceptance_radius_m", _positive("acceptance_radius_m", self.acceptance_radius_m, allow_zero=True)
        )
        if self.leg_airspeeds_mps is not None:
            legs = np.asarray(self.leg_airspeeds_mps, dtype=np.float64).reshape(-1)
            if legs.size != lat.size - 1:
                raise InvalidParameterError(
                    f"leg_airspeeds_mps needs one value per leg ({lat.size - 1}), got {legs.size}"
                )
            if not np.all(np.isfinite(legs) & (legs > 0)):
                raise InvalidParameterError("leg_airspeeds_mps must be positive numbers")
            legs.flags.writeable = False
            object.__setattr__(self, "leg_airspeeds_mps", legs)
        object.__setattr__(self, "no_fly", tuple(self.no_fly))
        object.__setattr__(self, "properties", dict(self.properties))
        if self.kind not in VEHICLE_KINDS:
            raise InvalidParameterError(f"kind must be one of {', '.join(VEHICLE_KINDS)}; got {self.kind!r}")
        object.__setattr__(self, "depth_m", _positive("depth_m", self.depth_m, allow_zero=True))
        if self.waypoint_vertical_m is not None:
            vertical = np.asarray(self.waypoint_vertical_m, dtype=np.float64).reshape(-1)
            if vertical.size != lat.size or not np.all(np.isfinite(vertical) & (vertical >= 0)):
                raise InvalidParameterError(
                    f"waypoint_vertical_m needs one non-negative number per waypoint ({lat.size})"
                )
            vertical.flags.writeable = False
            object.__setattr__(self, "waypoint_vertical_m", vertical)
        names = tuple(str(n) for n in self.no_fly_names)
        if names and len(names) != len(self.no_fly):
            raise InvalidParameterError(f"no_fly_names needs one name per zone ({len(self.no_fly)}), got {len(names)}")
        object.__setattr__(self, "no_fly_names", names)

    @classmethod
    def from_lonlat(cls, lonlat_deg, **kwargs) -> "Route":
        """A route from an (n, 2) array of (lon, lat) degrees — GeoJSON's order."""
        arr = np.asarray(lonlat_deg, dtype=np.float64)
        if arr.ndim != 2 or arr.shape[1] != 2:
            raise InvalidParameterError(f"lonlat_deg must have shape (n, 2), got {arr.shape}")
        return cls(lat_deg=arr[:, 1], lon_deg=arr[:, 0], **kwargs)

    @property
    def medium(self) -> str:
        """``"air"`` or ``"water"``."""
        return VEHICLE_KINDS[self.kind]

    def vertical_m(self) -> np.ndarray:
        """(n,) altitude above home (air) or depth below the surface (water) of each waypoint, metres."""
        if self.waypoint_vertical_m is not None:
            return self.waypoint_vertical_m
        return np.full(len(self), self.altitude_m if self.medium == "air" else self.depth_m)

    def elevations_m(self) -> np.ndarray:
        """(n,) height of each waypoint above home (air) or above the surface (water: minus the depth), metres."""
        return self.vertical_m() if self.medium == "air" else -self.vertical_m()

    def __len__(self) -> int:
        return int(self.lat_deg.size)

    @property
    def lonlat_deg(self) -> np.ndarray:
        """(n, 2) (lon, lat) of the waypoints, degrees."""
        return np.stack([self.lon_deg, self.lat_deg], axis=1)

    def leg_speeds_mps(self) -> np.ndarray:
        """(n − 1,) airspeed of each leg, m/s."""
        if self.leg_airspeeds_mps is None:
            return np.full(len(self) - 1, self.cruise_speed_mps)
        return self.leg_airspeeds_mps

    def speed_changes(self) -> dict[int, float]:
        """{waypoint index k: new airspeed} where the leg leaving waypoint k changes the speed.

        The first leg always has one: an autopilot flies its own cruise-speed parameter unless
        told otherwise, and the planned times hold only at the planned airspeed.
        """
        changes, current = {}, None
        for k, speed in enumerate(self.leg_speeds_mps()):
            if speed != current:
                changes[k] = float(speed)
                current = speed
        return changes

    def no_fly_polygons(self) -> list:
        """The no-fly zones as a flat list of shapely Polygons (MultiPolygons split, coordinates rounded)."""
        return [p for _, p in self.named_no_fly_polygons()]

    def named_no_fly_polygons(self) -> list[tuple[str, object]]:
        """[(``no-fly zone <name>``, Polygon)]: each zone's parts under its one name, coordinates
        rounded to :data:`COORDINATE_DECIMALS` decimals."""
        out = []
        for k, geom in enumerate(self.no_fly):
            label = f"no-fly zone {self.no_fly_names[k] if self.no_fly_names else k + 1}"
            parts = getattr(geom, "geoms", None)
            for p in parts if parts is not None else [geom]:
                if not p.is_empty:
                    out.append((label, shapely.transform(p, round_coordinates)))
        return out
