"""KML 2.2 (OGC 07-147r2): the route as a LineString Placemark, start and goal as Points.

Coordinates are ``lon,lat,alt`` tuples; an aircraft's altitude is relative to the ground
(``relativeToGround``), which is what the other formats' "above home" means on flat terrain; an
underwater vehicle's is minus its depth, ``absolute`` (metres above sea level).  No-fly zones
are Polygon Placemarks clamped to the ground, named as their file names them.  The document's
description lists the plan's numbers with their units, one per line, as report.md does.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET

from windpath.outputs.outdir import write_bytes_atomic
from windpath.outputs.route import Route
from windpath.outputs.wording import format_speed, wording_for

__all__ = ["KML_NAMESPACE", "kml_tree", "write_kml", "xml_text", "clean_xml_tree", "description_text"]

KML_NAMESPACE = "http://www.opengis.net/kml/2.2"

#: characters XML 1.0 cannot hold even as references (C0 controls but tab, LF and CR; lone
#: surrogates, e.g. from undecodable file names; U+FFFE, U+FFFF), and the C1 controls and DEL,
#: which it allows but readers of GPS files choke on
_NOT_XML = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\x7f-\x9f\ud800-\udfff\ufffe\uffff]")


def xml_text(text: str) -> str:
    """``text`` without the characters an XML document cannot carry (ElementTree writes them as they are)."""
    return _NOT_XML.sub("", text)


def clean_xml_tree(root: ET.Element) -> ET.Element:
    """Drop those characters from every text, tail and attribute value under ``root`` (in place)."""
    for el in root.iter():
        if el.text:
            el.text = xml_text(el.text)
        if el.tail:
            el.tail = xml_text(el.tail)
        for key, value in el.attrib.items():
            el.attrib[key] = xml_text(value)
    return root


def _coords(points) -> str:
    return " ".join(f"{lon!r},{lat!r},{alt!r}" for lon, lat, alt in points)


def _sub(parent, tag: str, text: str | None = None) -> ET.Element:
    el = ET.SubElement(parent, f"{{{KML_NAMESPACE}}}{tag}")
    if text is not None:
        el.text = text
    return el


def _point_placemark(doc, name: str, lon: float, lat: float, alt: float, mode: str) -> None:
    pm = _sub(doc, "Placemark")
    _sub(pm, "name", name)
    point = _sub(pm, "Point")
    _sub(point, "altitudeMode", mode)
    _sub(point, "coordinates", _coords([(lon, lat, alt)]))


#: route properties the description shows: label and unit (None: as text)
_DESCRIBED = {
    "objective": ("objective", None),
    "reached": ("reached the goal", None),
    "path_time_s": ("{travel} time along the route", "s"),
    "straight_line_time_s": ("{travel} time along the straight line", "s"),
    "comparison": ("the route is", None),
    "efficiency_pct": ("efficiency vs straight line (Eq. 17; positive = faster)", "%"),
    "energy_wh": ("battery energy", "Wh"),
    "wind_time_used": ("{flow} time used", None),
}


def _value_text(value, unit) -> str:
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, (int, float)):
        return f"{value:.{2 if unit == '%' else 1}f}{(' ' + unit) if unit else ''}"
    return str(value)


def description_text(route: Route) -> str:
    """The KML description: the route's numbers with units, one ``label: value`` per line."""
    words = wording_for(route.kind)
    lines = []
    for key, (label, unit) in _DESCRIBED.items():
        value = route.properties.get(key)
        if value is not None and not isinstance(value, (dict, list)):
            lines.append(f"{label.format(travel=words.travel, flow=words.flow)}: {_value_text(value, unit)}")
    if route.medium == "air":
        lines.append(f"altitude above home: {route.altitude_m:g} m")
    else:
        lines.append(f"depth below the surface: {route.depth_m:g} m")
    lines.append(f"cruise {words.speed}: {format_speed(route.cruise_speed_mps)}")
    return "\n".join(lines)


def kml_tree(route: Route) -> ET.ElementTree:
    """The KML document of ``route``."""
    ET.register_namespace("", KML_NAMESPACE)
    root = ET.Element(f"{{{KML_NAMESPACE}}}kml")
    doc = _sub(root, "Document")
    _sub(doc, "name", route.name)
    _sub(doc, "description", description_text(route))
    pm = _sub(doc, "Placemark")
    _sub(pm, "name", "route")
    line = _sub(pm, "LineString")
    _sub(line, "tessellate", "1")
    mode = "relativeToGround" if route.medium == "air" else "absolute"
    _sub(line, "altitudeMode", mode)
    alt = [float(z) + 0.0 for z in route.elevations_m()]
    _sub(line, "coordinates", _coords((float(lon), float(lat), alt[k]) for k, (lon, lat) in enumerate(route.lonlat_deg)))
    _point_placemark(doc, "start", float(route.lon_deg[0]), float(route.lat_deg[0]), alt[0], mode)
    _point_placemark(doc, "goal", float(route.lon_deg[-1]), float(route.lat_deg[-1]), alt[-1], mode)
    for name, polygon in route.named_no_fly_polygons():
        zone = _sub(doc, "Placemark")
        _sub(zone, "name", name)
        poly = _sub(zone, "Polygon")
        _sub(poly, "altitudeMode", "clampToGround")
        ring = _sub(_sub(poly, "outerBoundaryIs"), "LinearRing")
        _sub(ring, "coordinates", _coords((float(x), float(y), 0.0) for x, y in polygon.exterior.coords))
    ET.indent(root)
    return ET.ElementTree(clean_xml_tree(root))


def write_kml(route: Route, path):
    """Write ``route`` as a KML 2.2 file; returns the path."""
    data = ET.tostring(kml_tree(route).getroot(), encoding="utf-8", xml_declaration=True)
    return write_bytes_atomic(path, data + b"\n")
