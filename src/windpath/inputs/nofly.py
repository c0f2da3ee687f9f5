"""No-fly zones from GeoJSON, turned into obstacle cells of the planning grid.

GeoJSON positions are longitude, latitude (RFC 7946).  On a projected file grid without a named
coordinate reference system they are read as the file's x/y metres instead.  A cell is blocked
when its closed square (side ``cell_size_m`` around the centre) intersects a zone, its boundary
included: the rule never lets a path clip a zone's corner between two cell centres.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from windpath.errors import DataError

__all__ = ["load_no_fly", "no_fly_mask", "zone_containing", "zones_in_local"]

#: Edges are split to this length (degrees) before projection, so long edges follow the projection.
SEGMENT_DEG = 0.01


def _geometries(obj, where: str):
    kind = obj.get("type") if isinstance(obj, dict) else None
    if kind == "FeatureCollection":
        for i, feature in enumerate(obj.get("features") or []):
            yield from _geometries(feature, f"feature {i}")
    elif kind == "Feature":
        if obj.get("geometry") is not None:
            yield where, obj["geometry"]
    elif kind == "GeometryCollection":
        for i, geom in enumerate(obj.get("geometries") or []):
            yield f"{where} geometry {i}", geom
    elif kind in ("Polygon", "MultiPolygon", "Point", "MultiPoint", "LineString", "MultiLineString"):
        yield where, obj
    else:
        raise DataError(f"{where}: not a GeoJSON object (type {kind!r})")


def load_no_fly(path) -> tuple:
    """Polygons and multipolygons of a GeoJSON file, as shapely geometries in the file's coordinates.

    Other geometry types (points, lines) are ignored; a file with no polygon is a DataError.
    """
    import shapely
    from shapely.geometry import shape

    path = Path(path)
    if not path.is_file():
        raise DataError(f"no-fly file not found: {path}")
    try:
        obj = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as exc:
        raise DataError(f"cannot read no-fly file {path}: {exc}") from exc
    except json.JSONDecodeError as exc:
        raise DataError(f"no-fly file {path} is not valid JSON (line {exc.lineno}: {exc.msg})") from exc
    zones = []
    try:
        for where, geom in _geometries(obj, "top level"):
            if geom.get("type") not in ("Polygon", "MultiPolygon"):
                continue
            try:
                zone = shape(geom)
            except Exception as exc:  # shapely raises several types on malformed coordinates
                raise DataError(f"{where}: bad polygon ({exc})") from exc
            if zone.is_empty:
                continue
            if not zone.is_valid:
                zone = shapely.make_valid(zone)
            zones.append(zone)
    except DataError as exc:
        raise DataError(f"no-fly file {path}, {exc}") from exc
    if not zones:
        raise DataError(f"no-fly file {path} holds no Polygon or MultiPolygon")
    return tuple(zones)


def zones_in_local(zones, grid) -> tuple:
    """The zones in the local frame's metres (a LocalGrid), edges densified before projection."""
    import shapely

    if not (grid.is_geographic or grid.has_lonlat):
        return tuple(zones)

    def project(coords):
        x, y = grid.from_lonlat(coords[:, 0], coords[:, 1])
        return np.column_stack([x, y])

    return tuple(shapely.transform(shapely.segmentize(zone, SEGMENT_DEG), project) for zone in zones)


def zone_containing(zones, grid, x_m: float, y_m: float) -> int | None:
    """Index of the first zone that contains or touches a local point (metres), or None."""
    from shapely.geometry import Point

    point = Point(float(x_m), float(y_m))
    for i, zone in enumerate(zones_in_local(zones, grid)):
        if zone.intersects(point):
            return i
    return None


def no_fly_mask(zones, grid, *, shape: tuple[int, int], cell_size_m: float, origin_x_m: float, origin_y_m: float):
    """(rows, cols) True for cells whose square intersects any zone (zones in lon/lat, grid a LocalGrid)."""
    import shapely

    rows, cols = shape
    mask = np.zeros(shape, dtype=bool)
    if not zones:
        return mask
    half = cell_size_m / 2.0
    xx, yy = np.meshgrid(origin_x_m + np.arange(cols) * cell_size_m, origin_y_m + np.arange(rows) * cell_size_m)
    boxes = shapely.box((xx - half).ravel(), (yy - half).ravel(), (xx + half).ravel(), (yy + half).ravel())
    tree = shapely.STRtree(boxes)
    local = list(zones_in_local(zones, grid))
    _, hit = tree.query(local, predicate="intersects")
    mask.ravel()[np.unique(hit)] = True
    return mask
