"""QGroundControl ``.plan`` files (JSON; the "Plan File Format" of the QGC developer guide).

The mission is written for ArduPilot (``firmwareType`` 3 = MAV_AUTOPILOT_ARDUPILOTMEGA) and the
route's vehicle: ArduPlane on a fixed wing (``vehicleType`` 1 = MAV_TYPE_FIXED_WING), or ArduSub
on an underwater vehicle (``vehicleType`` 12 = MAV_TYPE_SUBMARINE).  Every waypoint,
the start included, is a ``SimpleItem`` with MAV_CMD_NAV_WAYPOINT (16) in
MAV_FRAME_GLOBAL_RELATIVE_ALT (3): altitude above home, ``AltitudeMode`` 1 ("relative"); ArduSub
reads a negative altitude there as the depth below the surface, so a depth of 20 m is written
as altitude -20.  ArduSub applies a speed change as its horizontal waypoint speed.  The
planned home position is the start waypoint at AMSL altitude 0 (windpath knows no terrain; QGC
uses it only to draw the plan).  A MAV_CMD_DO_CHANGE_SPEED (178) item after the first waypoint
commands the planned airspeed, and another follows each waypoint where the airspeed changes.  No-fly zones become exclusion polygons of the geofence
(``inclusion`` false, clockwise vertices as the format asks); holes in a zone are not written,
which makes the fence larger, never smaller.
"""

from __future__ import annotations

import json

from shapely.geometry.polygon import orient

from windpath.outputs.outdir import write_text_atomic
from windpath.outputs.route import Route

__all__ = [
    "plan_document",
    "write_qgc_plan",
    "FIRMWARE_ARDUPILOT",
    "VEHICLE_FIXED_WING",
    "MAV_CMD_NAV_WAYPOINT",
    "MAV_CMD_DO_CHANGE_SPEED",
    "mission_items",
    "MAV_FRAME_GLOBAL_RELATIVE_ALT",
    "VEHICLE_SUBMARINE",
    "vehicle_type",
]

FIRMWARE_ARDUPILOT = 3  # MAV_AUTOPILOT_ARDUPILOTMEGA
VEHICLE_FIXED_WING = 1  # MAV_TYPE_FIXED_WING
VEHICLE_SUBMARINE = 12  # MAV_TYPE_SUBMARINE (ArduSub)
MAV_CMD_NAV_WAYPOINT = 16
MAV_CMD_DO_CHANGE_SPEED = 178
SPEED_TYPE_AIRSPEED = 0
MAV_FRAME_MISSION = 2
MAV_FRAME_GLOBAL_RELATIVE_ALT = 3
ALTITUDE_MODE_RELATIVE = 1


def vehicle_type(route: Route) -> int:
    """MAV_TYPE of the route's vehicle: fixed wing (ArduPlane) or submarine (ArduSub)."""
    return VEHICLE_FIXED_WING if route.medium == "air" else VEHICLE_SUBMARINE


def _waypoint_item(seq: int, lat: float, lon: float, alt: float, route: Route) -> dict:
    return {
        "AMSLAltAboveTerrain": None,
        "Altitude": alt,
        "AltitudeMode": ALTITUDE_MODE_RELATIVE,
        "autoContinue": True,
        "command": MAV_CMD_NAV_WAYPOINT,
        "doJumpId": seq,
        "frame": MAV_FRAME_GLOBAL_RELATIVE_ALT,
        # hold s, acceptance radius m, pass radius m (0 = through the waypoint), yaw deg, lat, lon, alt
        "params": [0, route.acceptance_radius_m, 0, 0, lat, lon, alt],
        "type": "SimpleItem",
    }


def _speed_item(seq: int, speed_mps: float) -> dict:
    return {
        "autoContinue": True,
        "command": MAV_CMD_DO_CHANGE_SPEED,
        "doJumpId": seq,
        "frame": MAV_FRAME_MISSION,
        # speed type (airspeed), speed m/s, throttle (-1 = no change), then unused
        "params": [SPEED_TYPE_AIRSPEED, speed_mps, -1, 0, 0, 0, 0],
        "type": "SimpleItem",
    }


def mission_items(route: Route) -> list[dict]:
    """The mission's SimpleItems in order: waypoints, with speed changes where needed."""
    items: list[dict] = []
    changes = route.speed_changes()
    alts = route.elevations_m()  # above home; negative below the surface (ArduSub's depth)
    for k, (lat, lon) in enumerate(zip(route.lat_deg, route.lon_deg)):
        items.append(_waypoint_item(len(items) + 1, float(lat), float(lon), float(alts[k]) + 0.0, route))
        if k in changes:
            items.append(_speed_item(len(items) + 1, changes[k]))
    return items


def _exclusion_polygon(polygon) -> dict:
    ring = list(orient(polygon, sign=-1.0).exterior.coords)[:-1]  # clockwise, not closed
    return {"inclusion": False, "polygon": [[lat, lon] for lon, lat in ring], "version": 1}


def plan_document(route: Route) -> dict:
    """The ``.plan`` JSON document of ``route`` as a dict."""
    items = mission_items(route)
    return {
        "fileType": "Plan",
        "version": 1,
        "groundStation": "QGroundControl",
        "mission": {
            "version": 2,
            "firmwareType": FIRMWARE_ARDUPILOT,
            "vehicleType": vehicle_type(route),
            "globalPlanAltitudeMode": ALTITUDE_MODE_RELATIVE,
            "cruiseSpeed": route.cruise_speed_mps,
            "hoverSpeed": route.cruise_speed_mps,
            "plannedHomePosition": [float(route.lat_deg[0]), float(route.lon_deg[0]), 0.0],
            "items": items,
        },
        "geoFence": {
            "circles": [],
            "polygons": [_exclusion_polygon(p) for p in route.no_fly_polygons()],
            "version": 2,
        },
        "rallyPoints": {"points": [], "version": 2},
    }


def write_qgc_plan(route: Route, path):
    """Write ``route`` as a QGroundControl ``.plan`` file; returns the path."""
    text = json.dumps(plan_document(route), indent=4, allow_nan=False)
    return write_text_atomic(path, text + "\n")
