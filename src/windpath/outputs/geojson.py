"""GeoJSON (RFC 7946): a FeatureCollection with the route, its start and goal, and no-fly zones.

Positions are ``[longitude, latitude, altitude]`` in WGS 84 (RFC 7946 §3.1.1: longitude first);
the altitude is the route's altitude above home, or for an underwater vehicle minus its depth
(metres above the surface).  Zones carry the names their file gave them.  Polygon rings follow the right-hand rule
(exterior counter-clockwise, §3.1.6).  The route's properties ride on the LineString feature.
"""

from __future__ import annotations

import json

from shapely.geometry import mapping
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


def geojson_document(route: Route) -> dict:
    """The GeoJSON FeatureCollection of ``route`` as a dict."""
    z = route.elevations_m()
    if route.medium == "air":
        vertical = {"altitude_above_home_m": route.altitude_m, "cruise_speed_mps": route.cruise_speed_mps,
                    "leg_airspeeds_mps": route.leg_speeds_mps().tolist()}
    else:
        vertical = {"depth_m": route.depth_m, "cruise_speed_mps": route.cruise_speed_mps,
                    "leg_water_speeds_mps": route.leg_speeds_mps().tolist()}
    line = {
        "type": "Feature",
        "geometry": {
            "type": "LineString",
            "coordinates": [[float(lon), float(lat), float(z[k]) + 0.0] for k, (lon, lat) in enumerate(route.lonlat_deg)],
        },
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
