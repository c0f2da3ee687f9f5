"""GeoJSON (RFC 7946): a FeatureCollection with the route, its start and goal, and no-fly zones.

Positions are ``[longitude, latitude, altitude]`` in WGS 84 (RFC 7946 §3.1.1: longitude first);
the altitude is the route's altitude above home, or for an underwater vehicle minus its depth
(metres above the surface).  Zones carry the names their file gave them.  Polygon rings follow the right-hand rule
(exterior counter-clockwise, §3.1.6).  The route's properties ride on the LineString feature.
A route across the antimeridian is cut there into a MultiLineString whose parts meet at ±180°
(§3.1.9), by the ``antimeridian`` package, so no reader draws it the long way round the world.
"""

from __future__ import annotations

import json

import antimeridian
import numpy as np
from shapely.geometry import LineString, mapping
from shapely.geometry.polygon import orient

from windpath.outputs.outdir import write_text_atomic
from windpath.outputs.route import Route

__all__ = ["geojson_document", "write_geojson"]


def _point(route: Route, i: int, role: str) -> dict:
    return {
        "type": "Feature",
        "geometry": {
            "type": "Point",
            "coordinates": [float(route.lon_deg[i]), float(route.lat_deg[i]), float(route.elevations_m()[i]) + 0.0],
        },
        "properties": {"role": role, "name": f"{role} of {route.name}"},
    }


def _route_geometry(route: Route) -> dict:
    """The route's LineString, or the MultiLineString of its parts either side of the antimeridian.

    Each position carries the route's elevation there (:meth:`Route.elevations_m`); a point the cut
    adds at ±180° takes the elevation of the waypoint before it.
    """
    z = route.elevations_m()
    lonlat = route.lonlat_deg
    fixed = antimeridian.fix_line_string(LineString(lonlat), great_circle=True)
    parts = getattr(fixed, "geoms", None)
    if parts is None:
        return {"type": "LineString",
                "coordinates": [[float(lon), float(lat), float(z[k]) + 0.0] for k, (lon, lat) in enumerate(lonlat)]}
    wrapped = (lonlat[:, 0] + 180.0) % 360.0 - 180.0
    coords, k = [], 0
    for line in parts:
        part = []
        for lon, lat in line.coords:
            # the waypoint this position is (or, for a point on the cut, the one before it)
            while k + 1 < len(lonlat) and np.hypot(wrapped[k + 1] - lon, lonlat[k + 1, 1] - lat) < 1e-9:
                k += 1
            part.append([float(lon), float(lat), float(z[k]) + 0.0])
        coords.append(part)
    return {"type": "MultiLineString", "coordinates": coords}


def geojson_document(route: Route) -> dict:
    """The GeoJSON FeatureCollection of ``route`` as a dict."""
    if route.medium == "air":
        vertical = {"altitude_above_home_m": route.altitude_m, "cruise_speed_mps": route.cruise_speed_mps,
                    "leg_airspeeds_mps": route.leg_speeds_mps().tolist()}
    else:
        vertical = {"depth_m": route.depth_m, "cruise_speed_mps": route.cruise_speed_mps,
                    "leg_water_speeds_mps": route.leg_speeds_mps().tolist()}
    line = {
        "type": "Feature",
        "geometry": _route_geometry(route),
        "properties": {
            **route.properties,
            "role": "route",
            "name": route.name,
            "vehicle_kind": route.kind,
            **vertical,
        },
    }
    zones = [
        {
            "type": "Feature",
            "geometry": mapping(orient(p, sign=1.0)),
            "properties": {"role": "no-fly", "name": name},
        }
        for name, p in route.named_no_fly_polygons()
    ]
    features = [line, _point(route, 0, "start"), _point(route, len(route) - 1, "goal"), *zones]
    return json.loads(json.dumps({"type": "FeatureCollection", "features": features}, allow_nan=False))


def write_geojson(route: Route, path):
    """Write ``route`` as ``path.geojson``-style GeoJSON; returns the path."""
    return write_text_atomic(path, json.dumps(geojson_document(route), indent=2, allow_nan=False) + "\n")
