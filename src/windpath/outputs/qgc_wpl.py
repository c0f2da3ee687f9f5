"""The plain-text ``QGC WPL 110`` mission format (QGroundControl, Mission Planner, MAVProxy).

One line per item, tab-separated: index, current, frame, command, param1..param4, latitude,
longitude, altitude, autocontinue.  Item 0 is the home position (the start, frame 0 = global,
altitude 0, current = 1); items 1..n are the route's waypoints, the start included, as
MAV_CMD_NAV_WAYPOINT in the relative-altitude frame, with MAV_CMD_DO_CHANGE_SPEED after the
first waypoint and wherever the airspeed changes — the same items as the ``.plan`` file (an
underwater vehicle's depths as negative altitudes, as ArduSub reads them).
"""

from __future__ import annotations

from windpath.outputs.outdir import write_text_atomic
from windpath.outputs.qgc_plan import MAV_CMD_NAV_WAYPOINT, mission_items
from windpath.outputs.route import Route

__all__ = ["wpl_text", "write_qgc_wpl"]

MAV_FRAME_GLOBAL = 0


def _line(index, current, frame, command, params, lat, lon, alt) -> str:
    # repr-exact floats (shortest round-trip form): a reader gets back the very same numbers
    fields = [index, current, frame, command, *params, repr(float(lat)), repr(float(lon)), repr(float(alt)), 1]
    return "\t".join(str(f) for f in fields)


def wpl_text(route: Route) -> str:
    """The ``QGC WPL 110`` text of ``route`` (home, then every waypoint)."""
    lines = ["QGC WPL 110"]
    lines.append(_line(0, 1, MAV_FRAME_GLOBAL, MAV_CMD_NAV_WAYPOINT, (0, 0, 0, 0), route.lat_deg[0], route.lon_deg[0], 0.0))
    for item in mission_items(route):
        p = item["params"]
        lines.append(_line(item["doJumpId"], 0, item["frame"], item["command"], p[:4], p[4], p[5], p[6]))
    return "\n".join(lines) + "\n"


def write_qgc_wpl(route: Route, path):
    """Write ``route`` as a ``QGC WPL 110`` ``.waypoints`` file; returns the path."""
    return write_text_atomic(path, wpl_text(route))
