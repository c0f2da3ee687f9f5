"""GeoJSON (RFC 7946): a FeatureCollection with the route, its start and goal, and no-fly zones.

Positions are ``[longitude, latitude, altitude]`` in WGS 84 (RFC 7946 §3.1.1: longitude first);
the altitude is the route's altitude above home.  Polygon rings follow the right-hand rule
(exterior counter-clockwise, §3.1.6).  The route's properties ride on the LineString feature.
A route across the antimeridian is cut there into a MultiLineString whose parts meet at ±180°
(§3.1.9), by the ``antimeridian`` package, so no reader draws it the long way round the world.
"""

from __future__ import annotations

import json

import antimeridian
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
            "coordinates": [float(route.lon_deg[i]), float(route.lat_deg[i]), route.altitude_m],
        },
        "properties": {"role": role, "name": f"{role} of {route.name}"},
    }


def _route_geometry(route: Route) -> dict:
    """The route's LineString, or the MultiLineString of its parts either side of the antimeridian."""
    fixed = antimeridian.fix_line_string(LineString(route.lonlat_deg), great_circle=True)
    parts = getattr(fixed, "geoms", None)
    lines = [fixed] if parts is None else list(parts)
    coords = [[[float(lon), float(lat), route.altitude_m] for lon, lat in line.coords] for line in lines]
    if parts is None:
        return {"type": "LineString", "coordinates": coords[0]}
    return {"type": "MultiLineString", "coordinates": coords}


def geojson_document(route: Route) -> dict:
    """The GeoJSON FeatureCollection of ``route`` as a dict."""
    line = {
        "type": "Feature",
        "geometry": _route_geometry(route),
        "properties": {
            **route.properties,
            "role": "route",
            "name": route.name,
            "altitude_above_home_m": route.altitude_m,
            "cruise_speed_mps": route.cruise_speed_mps,
            "leg_airspeeds_mps": route.leg_speeds_mps().tolist(),
        },
    }
    zones = [
        {
            "type": "Feature",
            "geometry": mapping(orient(p, sign=1.0)),
            "properties": {"role": "no-fly", "name": f"no-fly zone {k + 1}"},
        }
        for k, p in enumerate(route.no_fly_polygons())
    ]
    features = [line, _point(route, 0, "start"), _point(route, len(route) - 1, "goal"), *zones]
    return json.loads(json.dumps({"type": "FeatureCollection", "features": features}, allow_nan=False))


def write_geojson(route: Route, path):
    """Write ``route`` as ``path.geojson``-style GeoJSON; returns the path."""
    return write_text_atomic(path, json.dumps(geojson_document(route), indent=2, allow_nan=False) + "\n")
