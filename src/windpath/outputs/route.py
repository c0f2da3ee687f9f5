"""A route ready for export: waypoints in WGS 84 latitude / longitude, altitude and speed.

Every mission writer in :mod:`windpath.outputs` takes a :class:`Route`; none of them knows about
grids, MDPs or projections.  Altitudes are metres above the home position (the start waypoint),
the frame ground stations call "relative altitude".
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Mapping

import numpy as np

from windpath.errors import InvalidParameterError, WindpathError

__all__ = ["Route", "project_to_lonlat"]


def _positive(name: str, value: float, *, allow_zero: bool = False) -> float:
    value = float(value)
    ok = math.isfinite(value) and (value >= 0 if allow_zero else value > 0)
    if not ok:
        kind = "a non-negative" if allow_zero else "a positive"
        raise InvalidParameterError(f"{name} must be {kind} number, got {value}")
    return value


def project_to_lonlat(grid, x_m, y_m) -> tuple[np.ndarray, np.ndarray]:
    """(lon, lat) degrees of metric points through ``grid.to_lonlat`` (vectorised or not).

    ``grid`` is the mission's projection object; a projection that takes scalars only is called
    point by point.
    """
    x = np.asarray(x_m, dtype=np.float64)
    y = np.asarray(y_m, dtype=np.float64)
    lon, lat = grid.to_lonlat(x, y)
    lon, lat = np.asarray(lon, dtype=np.float64), np.asarray(lat, dtype=np.float64)
    if lon.shape != x.shape or lat.shape != y.shape:
        pairs = [grid.to_lonlat(float(a), float(b)) for a, b in zip(x.ravel(), y.ravel())]
        lon = np.array([p[0] for p in pairs], dtype=np.float64).reshape(x.shape)
        lat = np.array([p[1] for p in pairs], dtype=np.float64).reshape(y.shape)
    return lon, lat


def route_lonlat(grid, points_m: np.ndarray) -> tuple[np.ndarray | None, str]:
    """((n, 2) (lon, lat) degrees of the metric ``points_m``, "") or (None, why there are none)."""
    if grid is None or not grid.has_lonlat:
        return None, "the mission's grid has no projection to longitude / latitude"
    try:
        lon, lat = project_to_lonlat(grid, points_m[:, 0], points_m[:, 1])
    except (WindpathError, NotImplementedError) as err:
        return None, f"the mission's grid gives no longitude / latitude ({err})"
    if not (np.all(np.isfinite(lon)) and np.all(np.isfinite(lat))):
        return None, "the mission's projection gave non-finite longitude / latitude for the waypoints"
    return np.stack([lon, lat], axis=1), ""


#: what per-waypoint altitudes are measured from (:attr:`Route.altitude_reference`)
ALTITUDE_REFERENCES = ("home", "msl")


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
        altitudes_m: (n,) altitude of each waypoint, metres, or None for ``altitude_m`` at every
            one (a plan over levels; negative: a depth).
        altitude_reference: what ``altitudes_m`` are measured from: "home" (above the start, as
            ``altitude_m``) or "msl" (above mean sea level: pressure levels, depths).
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
    altitudes_m: np.ndarray | None = None
    altitude_reference: str = "home"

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
        if self.altitude_reference not in ALTITUDE_REFERENCES:
            raise InvalidParameterError(
                f"altitude_reference must be one of {', '.join(ALTITUDE_REFERENCES)}, got {self.altitude_reference!r}"
            )
        if self.altitudes_m is not None:
            alts = np.asarray(self.altitudes_m, dtype=np.float64).reshape(-1)
            if alts.size != lat.size or not np.all(np.isfinite(alts)):
                raise InvalidParameterError(f"altitudes_m needs one finite altitude per waypoint ({lat.size}), got {alts.size}")
            alts.flags.writeable = False
            object.__setattr__(self, "altitudes_m", alts)

    def waypoint_altitudes_m(self) -> np.ndarray:
        """(n,) altitude of each waypoint, metres (``altitude_m`` everywhere without ``altitudes_m``)."""
        if self.altitudes_m is None:
            return np.full(len(self), self.altitude_m)
        return self.altitudes_m

    @property
    def above_msl(self) -> bool:
        return self.altitudes_m is not None and self.altitude_reference == "msl"

    @classmethod
    def from_lonlat(cls, lonlat_deg, **kwargs) -> "Route":
        """A route from an (n, 2) array of (lon, lat) degrees — GeoJSON's order."""
        arr = np.asarray(lonlat_deg, dtype=np.float64)
        if arr.ndim != 2 or arr.shape[1] != 2:
            raise InvalidParameterError(f"lonlat_deg must have shape (n, 2), got {arr.shape}")
        return cls(lat_deg=arr[:, 1], lon_deg=arr[:, 0], **kwargs)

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
        """The no-fly zones as a flat list of shapely Polygons (MultiPolygons split)."""
        polygons = []
        for geom in self.no_fly:
            parts = getattr(geom, "geoms", None)
            polygons.extend(parts if parts is not None else [geom])
        return [p for p in polygons if not p.is_empty]
