"""GPX 1.1: the route as a ``<rte>`` of ``<rtept lat=".." lon="..">`` points.

GPX elevations (``<ele>``) are metres above mean sea level; windpath knows an aircraft's altitude
above home only, so it goes into each point's ``<desc>`` instead of a wrong ``<ele>``.  An
underwater vehicle's depth is an elevation below sea level, so its points carry ``<ele>`` minus
the depth (and the depth in ``<desc>``).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

from windpath.outputs.kml import clean_xml_tree
from windpath.outputs.outdir import write_bytes_atomic
from windpath.outputs.route import Route
from windpath.outputs.wording import format_speed, wording_for

__all__ = ["GPX_NAMESPACE", "gpx_tree", "write_gpx"]

GPX_NAMESPACE = "http://www.topografix.com/GPX/1/1"


def _sub(parent, tag: str, text: str | None = None, **attrs) -> ET.Element:
    el = ET.SubElement(parent, f"{{{GPX_NAMESPACE}}}{tag}", attrs)
    if text is not None:
        el.text = text
    return el


def gpx_tree(route: Route) -> ET.ElementTree:
    """The GPX 1.1 document of ``route``."""
    ET.register_namespace("", GPX_NAMESPACE)
    root = ET.Element(f"{{{GPX_NAMESPACE}}}gpx", {"version": "1.1", "creator": "windpath"})
    meta = _sub(root, "metadata")
    _sub(meta, "name", route.name)
    rte = _sub(root, "rte")
    _sub(rte, "name", route.name)
    words = wording_for(route.kind)
    water = route.medium == "water"
    vertical = route.vertical_m()
    where = "depth {:g} m" if water else "{:g} m above home"
    _sub(rte, "desc", f"{where.format(vertical[0])}, cruise {words.speed} {format_speed(route.cruise_speed_mps)}")
    n = len(route)
    for i, (lat, lon) in enumerate(zip(route.lat_deg, route.lon_deg)):
        pt = _sub(rte, "rtept", lat=repr(float(lat)), lon=repr(float(lon)))
        if water:
            _sub(pt, "ele", repr(-float(vertical[i]) + 0.0))
        label = "start" if i == 0 else "goal" if i == n - 1 else f"WP{i}"
        _sub(pt, "name", label)
        _sub(pt, "desc", where.format(vertical[i]))
    ET.indent(root)
    return ET.ElementTree(clean_xml_tree(root))


def write_gpx(route: Route, path):
    """Write ``route`` as a GPX 1.1 file; returns the path."""
    data = ET.tostring(gpx_tree(route).getroot(), encoding="utf-8", xml_declaration=True)
    return write_bytes_atomic(path, data + b"\n")
