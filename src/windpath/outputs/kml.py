"""KML 2.2 (OGC 07-147r2): the route as a LineString Placemark, start and goal as Points.

Coordinates are ``lon,lat,alt`` tuples; the altitude is relative to the ground
(``relativeToGround``), which is what the other formats' "above home" means on flat terrain.
No-fly zones are Polygon Placemarks clamped to the ground.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET

from windpath.outputs.outdir import write_bytes_atomic
from windpath.outputs.route import Route

__all__ = ["KML_NAMESPACE", "kml_tree", "write_kml", "xml_text", "clean_xml_tree"]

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


def _point_placemark(doc, name: str, lon: float, lat: float, alt: float, mode: str = "relativeToGround") -> None:
    pm = _sub(doc, "Placemark")
    _sub(pm, "name", name)
    point = _sub(pm, "Point")
    _sub(point, "altitudeMode", mode)
    _sub(point, "coordinates", _coords([(lon, lat, alt)]))


def kml_tree(route: Route) -> ET.ElementTree:
    """The KML document of ``route``."""
    ET.register_namespace("", KML_NAMESPACE)
    root = ET.Element(f"{{{KML_NAMESPACE}}}kml")
    doc = _sub(root, "Document")
    _sub(doc, "name", route.name)
    details = ", ".join(f"{k} = {v}" for k, v in route.properties.items() if not isinstance(v, (dict, list)))
    alts = route.waypoint_altitudes_m()
    # altitudes above mean sea level are KML's "absolute"; above home (the ground at the start), relativeToGround
    mode = "absolute" if route.above_msl else "relativeToGround"
    if route.altitudes_m is None:
        summary = f"altitude {route.altitude_m:g} m above home, cruise {route.cruise_speed_mps:g} m/s"
    else:
        where = "above mean sea level (absolute)" if route.above_msl else "above the ground (relativeToGround)"
        summary = (f"altitude {alts.min():g} to {alts.max():g} m {where}, cruise {route.cruise_speed_mps:g} m/s")
    _sub(doc, "description", f"{summary}; {details}" if details else summary)
    pm = _sub(doc, "Placemark")
    _sub(pm, "name", "route")
    line = _sub(pm, "LineString")
    _sub(line, "tessellate", "1")
    _sub(line, "altitudeMode", mode)
    _sub(line, "coordinates", _coords((float(lon), float(lat), float(a)) for (lon, lat), a in zip(route.lonlat_deg, alts)))
    _point_placemark(doc, "start", float(route.lon_deg[0]), float(route.lat_deg[0]), float(alts[0]), mode)
    _point_placemark(doc, "goal", float(route.lon_deg[-1]), float(route.lat_deg[-1]), float(alts[-1]), mode)
    for k, polygon in enumerate(route.no_fly_polygons()):
        zone = _sub(doc, "Placemark")
        _sub(zone, "name", f"no-fly zone {k + 1}")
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
