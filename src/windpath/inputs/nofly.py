"""No-fly zones from GeoJSON, turned into obstacle cells of the planning grid.

GeoJSON positions are longitude, latitude (RFC 7946); a third element (altitude) and any beyond
it are ignored.  On a projected file grid without a named coordinate reference system they are
read as the file's x/y metres instead.  A cell is blocked when its closed square (side
``cell_size_m`` around the centre) intersects a zone, its boundary included: the rule never lets
a path clip a zone's corner between two cell centres.

Every input is checked before use: a malformed document, position or ring is a one-line
:class:`~windpath.errors.DataError` naming the file, the feature and what to fix.  A feature is
named by its ``name`` property when it has one, else by its 1-based number in the file
(``feature 3``); a member of a top-level GeometryCollection is ``geometry 3``.  The same label
is used in every message, including a start or goal that lies in a zone.

Longitudes (the rule, for files that cross the antimeridian or span the Earth):
    * edges are straight in longitude/latitude, longitudes as written, so ``170 .. 190`` crosses
      the antimeridian, ``0 .. 359`` spans 359° and ``-180 .. 180`` the whole Earth;
    * but where two consecutive positions, neither at a pole, are more than 180° and less than
      360° apart in longitude, the edge is taken the short way across the antimeridian (the
      unsplit form RFC 7946 §3.1.9 warns of, such as 170 → -170), and the positions after it are
      moved by whole turns.  At a pole longitude means nothing, so an edge there is kept;
    * a zone is compared with the planning area one whole turn at a time, so a zone written in
      0 .. 360 longitudes blocks a mission written in -180 .. 180 and the other way round.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Point, Polygon, box

from windpath.errors import DataError
from windpath.inputs.geo import lonlat_box

__all__ = [
    "NoFlyZone",
    "load_no_fly",
    "load_no_fly_zones",
    "no_fly_mask",
    "wrapped_to_180",
    "zone_containing",
    "zones_in_local",
]

#: Edges are split to this length (degrees) before projection, so long edges follow the projection.
SEGMENT_DEG = 0.01
#: Longitudes a position may have, degrees (-180 .. 180 and the 0 .. 360 convention, with room
#: for a zone continued across the antimeridian).
LON_LIMIT_DEG = 540.0
#: Coordinates of a projected grid's zone, metres: well beyond the Earth, far below overflow.
XY_LIMIT_M = 1e9
#: Deepest GeometryCollection nesting followed (RFC 7946 advises against any).
MAX_NESTING = 8
#: Longest feature name quoted in a message.
MAX_NAME_CHARS = 80
#: Whole turns tried when a zone is compared with the planning area (k · 360° for |k| <= this).
TURNS = 2


@dataclass(frozen=True)
class NoFlyZone:
    """One zone of a no-fly file.

    Attributes:
        geometry: 2-D shapely Polygon or MultiPolygon in the file's coordinates: longitude /
            latitude degrees with continuous longitudes (they may run past ±180), or the file's
            x/y metres on a projected grid without CRS.
        label: how messages name it: ``"its name"`` (quoted) or ``feature 3`` (1-based).
        file: the GeoJSON file.
    """

    geometry: object
    label: str
    file: str

    @property
    def description(self) -> str:
        """``no-fly zone "X" of FILE`` for messages."""
        return f"no-fly zone {self.label} of {self.file}"


# ---- reading ------------------------------------------------------------------------------
def _short(value, limit: int = 40) -> str:
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _quoted_name(name) -> str | None:
    """A feature's name for messages: one printable line in double quotes, or None."""
    if not isinstance(name, str):
        return None
    clean = "".join(ch if ch.isprintable() else "?" for ch in name).strip()
    if not clean:
        return None
    if len(clean) > MAX_NAME_CHARS:
        clean = clean[: MAX_NAME_CHARS - 3] + "..."
    return f'"{clean}"'


def _position(pos, lonlat: bool) -> tuple[float, float]:
    if not isinstance(pos, list) or len(pos) < 2:
        raise DataError(f"position {_short(pos)} must be a list [longitude, latitude] (an altitude may follow)")
    xy = pos[:2]
    for v in xy:
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(float(v)):
            raise DataError(f"position {_short(pos)} must hold two finite numbers")
    x, y = (float(v) for v in xy)
    if lonlat:
        if not -90.0 <= y <= 90.0:
            raise DataError(f"position {_short(pos)} has latitude {y:g}, outside -90 .. 90 degrees; positions are [longitude, latitude]")
        if not -LON_LIMIT_DEG <= x <= LON_LIMIT_DEG:
            raise DataError(f"position {_short(pos)} has longitude {x:g}, outside -{LON_LIMIT_DEG:g} .. {LON_LIMIT_DEG:g} degrees")
    elif not (abs(x) <= XY_LIMIT_M and abs(y) <= XY_LIMIT_M):
        raise DataError(f"position {_short(pos)} lies beyond {XY_LIMIT_M:g} m: positions are the file's x/y metres")
    return x, y


def _continuous(ring: np.ndarray) -> np.ndarray:
    """The ring's longitudes made continuous by the module's antimeridian rule."""
    lon, lat = ring[:, 0].copy(), ring[:, 1]
    shift = 0.0
    out = lon.copy()
    for i in range(1, lon.size):
        step = lon[i] - lon[i - 1]
        at_pole = abs(lat[i]) == 90.0 or abs(lat[i - 1]) == 90.0
        if not at_pole and 180.0 < abs(step) < 360.0:
            shift -= 360.0 * math.copysign(1.0, step)
        out[i] = lon[i] + shift
    if abs(shift) > 0 and abs(out[-1] - out[0]) > 1e-9:
        # A ring that crossed the antimeridian an odd number of times goes round a pole: it is
        # closed through that pole (the side its latitudes lean to).
        pole = 90.0 if float(np.mean(lat)) > 0 else -90.0
        tail = np.array([[out[-1], pole], [out[0], pole], [out[0], lat[0]]])
        return np.vstack([np.column_stack([out, lat]), tail])
    return np.column_stack([out, lat])


def _ring(coords, lonlat: bool) -> np.ndarray:
    if not isinstance(coords, list):
        raise DataError(f"a ring must be a list of positions, got {_short(coords)}")
    points = np.array([_position(p, lonlat) for p in coords], dtype=np.float64).reshape(-1, 2)
    if len(points) and not np.array_equal(points[0], points[-1]):
        points = np.vstack([points, points[:1]])  # RFC 7946 closes rings; be lenient
    if len(points) < 4:
        raise DataError(f"a ring needs at least 4 positions (3 corners and the first repeated), got {len(coords)}")
    if lonlat:
        points = _continuous(points)
    return points


def _polygon(rings, lonlat: bool):
    if not isinstance(rings, list) or not rings:
        raise DataError('Polygon "coordinates" must be a non-empty list of rings (lists of positions)')
    shell, *holes = (_ring(r, lonlat) for r in rings)
    return Polygon(shell, holes)


def _polygonal(geom, lonlat: bool, depth: int) -> list:
    """The polygons of one GeoJSON geometry object (points and lines give none)."""
    if not isinstance(geom, dict):
        raise DataError(f'"geometry" must be a GeoJSON geometry object or null, got {_short(geom)}')
    kind = geom.get("type")
    if kind == "GeometryCollection":
        members = geom.get("geometries")
        if not isinstance(members, list):
            raise DataError(f'a GeometryCollection\'s "geometries" must be a list, got {_short(members)}')
        if depth >= MAX_NESTING:
            raise DataError(f"GeometryCollections are nested more than {MAX_NESTING} deep; flatten them")
        out = []
        for i, member in enumerate(members, start=1):
            try:
                out.extend(_polygonal(member, lonlat, depth + 1))
            except DataError as exc:
                raise DataError(f"geometry {i}: {exc}") from None
        return out
    if kind not in ("Polygon", "MultiPolygon", "Point", "MultiPoint", "LineString", "MultiLineString"):
        raise DataError(f"unknown geometry type {_short(kind)}; a no-fly zone is a Polygon or MultiPolygon")
    coords = geom.get("coordinates")
    if kind == "Polygon":
        return [_polygon(coords, lonlat)]
    if kind == "MultiPolygon":
        if not isinstance(coords, list):
            raise DataError('MultiPolygon "coordinates" must be a list of polygons (lists of rings)')
        return [_polygon(p, lonlat) for p in coords]
    return []


def _areal(polygons):
    """The valid 2-D area of some polygons, or None when they enclose none."""
    parts = []
    for p in polygons:
        if not p.is_valid:
            p = shapely.make_valid(p)
        parts.extend(g for g in shapely.get_parts(p) if isinstance(g, (Polygon, MultiPolygon)))
    area = shapely.union_all(parts) if parts else None
    if area is None or area.is_empty or not area.area > 0:
        return None
    return area


def _entries(doc):
    """(label, geometry object or None) of each zone candidate of a GeoJSON document."""
    if not isinstance(doc, dict):
        raise DataError(f"the top level must be a GeoJSON object, got {_short(doc)}")
    kind = doc.get("type")
    if kind == "FeatureCollection":
        features = doc.get("features")
        if not isinstance(features, list):
            raise DataError(f'"features" must be a list of Feature objects, got {_short(features)}')
        for i, feature in enumerate(features, start=1):
            yield from _feature(feature, i)
    elif kind == "Feature":
        yield from _feature(doc, 1)
    elif kind == "GeometryCollection":
        members = doc.get("geometries")
        if not isinstance(members, list):
            raise DataError(f'"geometries" must be a list of geometry objects, got {_short(members)}')
        for i, member in enumerate(members, start=1):
            yield f"geometry {i}", member
    elif isinstance(kind, str) and kind in ("Polygon", "MultiPolygon", "Point", "MultiPoint", "LineString", "MultiLineString"):
        yield "feature 1", doc
    else:
        raise DataError(f"not a GeoJSON object (type {_short(kind)}); expected a FeatureCollection, Feature or geometry")


def _feature(feature, number: int):
    if not isinstance(feature, dict) or feature.get("type") != "Feature":
        raise DataError(f'feature {number}: not a GeoJSON Feature (an object with "type": "Feature"), got {_short(feature)}')
    properties = feature.get("properties")
    name = _quoted_name(properties.get("name")) if isinstance(properties, dict) else None
    yield (name or f"feature {number}"), feature.get("geometry")


def _read_json(path: Path):
    try:
        if path.is_dir():
            raise DataError(f"no-fly file {path} is a folder; name the GeoJSON file in it")
        if not path.is_file():
            raise DataError(f"no-fly file not found: {path}")
        text = path.read_text(encoding="utf-8")
    except OSError as exc:  # a name too long, a folder without permission, ...
        raise DataError(f"cannot read no-fly file {path}: {exc.strerror or exc}") from None
    except UnicodeDecodeError as exc:
        raise DataError(f"no-fly file {path} is not UTF-8 text (byte {exc.start})") from None
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise DataError(f"no-fly file {path} is not valid JSON (line {exc.lineno}: {exc.msg})") from None
    except RecursionError:
        raise DataError(f"no-fly file {path} nests JSON arrays or objects too deeply to be GeoJSON") from None


def load_no_fly_zones(path, *, lonlat: bool = True) -> tuple[NoFlyZone, ...]:
    """The zones of a GeoJSON file, each labelled, checked and 2-D.

    Args:
        path: the GeoJSON file.
        lonlat: True when positions are longitude/latitude degrees (checked against -90 .. 90
            and ±540, longitudes made continuous); False on a projected grid without CRS, where
            they are the file's x/y metres.

    Raises DataError for a missing or malformed file, a bad position or ring, a polygon that
    encloses no area, and a file with no Polygon or MultiPolygon.  Points and lines are ignored.
    """
    path = Path(path)
    doc = _read_json(path)
    zones = []
    label = "the document"
    try:
        for label, geom in _entries(doc):
            if geom is None:
                continue  # a Feature without geometry (RFC 7946 allows null)
            polygons = _polygonal(geom, lonlat, 0)
            if not polygons:
                continue
            area = _areal(polygons)
            if area is None:
                raise DataError(
                    "the polygon encloses no area (its corners are collinear or repeated); give at least three distinct corners"
                )
            zones.append(NoFlyZone(geometry=area, label=label, file=str(path)))
    except DataError as exc:
        where = "" if str(exc).startswith(("feature ", "the top level", "not a GeoJSON", '"features"', '"geometries"')) else f"{label}: "
        raise DataError(f"no-fly file {path}, {where}{exc}") from None
    except RecursionError:
        raise DataError(f"no-fly file {path}, {label}: nested too deeply") from None
    if not zones:
        raise DataError(f"no-fly file {path} holds no Polygon or MultiPolygon")
    return tuple(zones)


def load_no_fly(path, *, lonlat: bool = True) -> tuple:
    """The zones of a GeoJSON file as shapely geometries (see :func:`load_no_fly_zones`)."""
    return tuple(zone.geometry for zone in load_no_fly_zones(path, lonlat=lonlat))


# ---- longitudes ---------------------------------------------------------------------------
def _turned(geom, turns: int):
    return shapely.transform(geom, lambda xy: xy + np.array([360.0 * turns, 0.0]))


def wrapped_to_180(geom):
    """A lon/lat geometry cut at ±180° and its pieces moved into -180 .. 180 (for drawing)."""
    lo, hi = geom.bounds[0], geom.bounds[2]
    if -180.0 <= lo and hi <= 180.0:
        return geom
    pieces = []
    for k in range(-TURNS, TURNS + 1):
        piece = _turned(geom, k).intersection(box(-180.0, -90.0, 180.0, 90.0))
        if not piece.is_empty:
            pieces.extend(g for g in shapely.get_parts(piece) if isinstance(g, Polygon) and g.area > 0)
    return MultiPolygon(pieces) if len(pieces) != 1 else pieces[0]


def _near(geom, lon_box):
    """The part of a lon/lat geometry inside ``lon_box`` = (lon_min, lon_max, lat_min, lat_max),
    trying whole turns, in the box's longitudes."""
    lon_min, lon_max, lat_min, lat_max = lon_box
    window = box(lon_min, lat_min, lon_max, lat_max)
    pieces = []
    for k in range(-TURNS, TURNS + 1):
        piece = _turned(geom, k).intersection(window)
        if not piece.is_empty and piece.area > 0:
            pieces.append(piece)
    return shapely.union_all(pieces) if pieces else None


def _geometry(zone):
    return zone.geometry if isinstance(zone, NoFlyZone) else zone


# ---- onto the grid ------------------------------------------------------------------------
def zones_in_local(zones, grid, lon_box=None) -> tuple:
    """The zones in the local frame's metres (a LocalGrid), edges densified before projection.

    ``lon_box`` (lon_min, lon_max, lat_min, lat_max) clips lon/lat zones to the area in use
    first, so a zone spanning the Earth is projected only where the projection is sound.
    """
    geoms = [_geometry(z) for z in zones]
    if not (grid.is_geographic or grid.has_lonlat):
        return tuple(geoms)

    def project(coords):
        x, y = grid.from_lonlat(coords[:, 0], coords[:, 1])
        return np.column_stack([x, y])

    out = []
    for geom in geoms:
        part = geom if lon_box is None else _near(geom, lon_box)
        if part is None:
            out.append(Polygon())
            continue
        local = shapely.transform(shapely.segmentize(part, SEGMENT_DEG), project)
        if not local.is_valid:
            local = shapely.make_valid(local)
        out.append(local)
    return tuple(out)


def zone_containing(zones, grid, x_m: float, y_m: float) -> int | None:
    """Index of the first zone that contains or touches a local point (metres), or None."""
    if not (grid.is_geographic or grid.has_lonlat):
        point = Point(float(x_m), float(y_m))
        hits = [i for i, z in enumerate(zones) if _geometry(z).intersects(point)]
        return hits[0] if hits else None
    lon, lat = (float(c) for c in grid.to_lonlat(x_m, y_m))
    for i, zone in enumerate(zones):
        geom = _geometry(zone)
        if any(geom.intersects(Point(lon + 360.0 * k, lat)) for k in range(-TURNS, TURNS + 1)):
            return i
    return None


def no_fly_mask(zones, grid, *, shape: tuple[int, int], cell_size_m: float, origin_x_m: float, origin_y_m: float):
    """(rows, cols) True for cells whose square intersects any zone (zones in lon/lat, grid a LocalGrid)."""
    rows, cols = shape
    mask = np.zeros(shape, dtype=bool)
    if not zones:
        return mask
    half = cell_size_m / 2.0
    extent = (
        origin_x_m - cell_size_m,
        origin_x_m + (cols - 1) * cell_size_m + cell_size_m,
        origin_y_m - cell_size_m,
        origin_y_m + (rows - 1) * cell_size_m + cell_size_m,
    )
    lon_box = None
    if grid.is_geographic or grid.has_lonlat:
        lon_ref = float(grid.to_lonlat(origin_x_m, origin_y_m)[0])
        lon_box = lonlat_box(grid, extent, lon_ref, pad_deg=0.05)
    local = [z for z in zones_in_local(zones, grid, lon_box) if not z.is_empty]
    if not local:
        return mask
    xx, yy = np.meshgrid(origin_x_m + np.arange(cols) * cell_size_m, origin_y_m + np.arange(rows) * cell_size_m)
    boxes = shapely.box((xx - half).ravel(), (yy - half).ravel(), (xx + half).ravel(), (yy + half).ravel())
    tree = shapely.STRtree(boxes)
    _, hit = tree.query(local, predicate="intersects")
    mask.ravel()[np.unique(hit)] = True
    return mask
