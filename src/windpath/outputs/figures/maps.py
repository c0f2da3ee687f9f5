"""Maps of a planned mission: a static ``map.png`` (matplotlib) and an interactive ``map.html``
(Leaflet, through folium).

Both show the same layers: wind arrows, obstacle cells (blocked, or without wind data), no-fly
zones, the planned path with its waypoints, and the start and goal.  The PNG's axes are
longitude / latitude when the grid has a projection to WGS 84, else kilometres east / north.

``map.html`` inlines Leaflet's JavaScript and CSS (a vendored copy of Leaflet 1.9.4, BSD-2, in
``windpath/outputs/leaflet``) instead of loading them from a CDN as folium does by default, so the
path, markers, zones and arrows draw with no network.  Only the background tiles come from
OpenStreetMap, and the page says so in a visible note.
"""

from __future__ import annotations

import base64
import contextlib
import hashlib
import io
import itertools
import math
import threading
from dataclasses import dataclass
from importlib import resources

import numpy as np

from windpath.errors import DataError, InvalidParameterError
from windpath.outputs.route import project_to_lonlat
from windpath.wind.field import WindField

__all__ = ["MapLayers", "map_figure", "map_png_bytes", "map_html", "OFFLINE_NOTE"]

#: the note shown on every map.html
OFFLINE_NOTE = (
    "Background map tiles load from OpenStreetMap and need a network connection; "
    "the route, markers, no-fly zones and wind arrows are drawn without one."
)
#: most wind arrows along one axis of a map
MAX_ARROWS_PER_AXIS = 25
#: most obstacle blocks along one axis of map.png (about one per pixel of the map)
MAX_MESH_PER_AXIS = 600
#: class name of the route polyline in map.html (tests and style sheets find it by this)
ROUTE_CLASS = "windpath-route"


@dataclass(frozen=True)
class MapLayers:
    """What a mission map shows, in the grid's metric frame.

    Attributes:
        wind: the wind field the plan used.
        path_m: (n, 2) the planned grid path (cell centres, x, y) metres, start to goal.
        waypoints_m: (m, 2) the waypoints flown (x, y) metres; the route is the polyline through
            them (the grid path itself unless it was smoothed).
        blocked: (rows, cols) bool, cells the planner may not enter (obstacles, no wind data).
        no_fly: shapely (Multi)Polygons in lon / lat (drawn when the grid has lon / lat).
        no_fly_m: shapely (Multi)Polygons in the local metric frame (drawn on a grid without
            lon / lat, where zones are given in the file's x / y).
        grid: the mission's projection — an object with ``to_lonlat(x_m, y_m) -> (lon, lat)``
            and ``from_lonlat(lon, lat) -> (x_m, y_m)`` — or None for a purely local grid.
        title: one line drawn above the map.
        member_routes_m: optional (label, (k, 2) metres) routes drawn thin under the route flown
            (an ensemble's members' own routes; one layer each in map.html).
        robust_route_m: optional (k, 2) metres, an ensemble's robust route, drawn over the
            members' routes when it is not the route flown.
    """

    wind: WindField
    path_m: np.ndarray
    waypoints_m: np.ndarray
    blocked: np.ndarray | None = None
    no_fly: tuple = ()
    no_fly_m: tuple = ()
    grid: object | None = None
    title: str = ""
    member_routes_m: tuple = ()
    robust_route_m: np.ndarray | None = None

    def __post_init__(self) -> None:
        for name in ("path_m", "waypoints_m"):
            arr = np.asarray(getattr(self, name), dtype=np.float64)
            if arr.ndim != 2 or arr.shape[1] != 2 or len(arr) < 1:
                raise InvalidParameterError(f"{name} must be an (n, 2) array of (x, y) metres, got shape {arr.shape}")
            object.__setattr__(self, name, arr)
        blocked = np.zeros(self.wind.shape, bool) if self.blocked is None else np.asarray(self.blocked, bool)
        if blocked.shape != self.wind.shape:
            raise InvalidParameterError(f"blocked has shape {blocked.shape} but the wind grid is {self.wind.shape}")
        object.__setattr__(self, "blocked", blocked)
        object.__setattr__(self, "no_fly", tuple(self.no_fly))
        object.__setattr__(self, "no_fly_m", tuple(self.no_fly_m))
        object.__setattr__(
            self, "member_routes_m", tuple((str(label), np.asarray(p, np.float64)) for label, p in self.member_routes_m)
        )
        if self.robust_route_m is not None:
            object.__setattr__(self, "robust_route_m", np.asarray(self.robust_route_m, np.float64))

    @property
    def has_lonlat(self) -> bool:
        """True when the grid converts to longitude / latitude."""
        return callable(getattr(self.grid, "to_lonlat", None)) and getattr(self.grid, "has_lonlat", True) is not False

    @property
    def route_is_grid_path(self) -> bool:
        """True when the waypoints trace the grid path itself (same ground, not smoothed)."""
        if len(self.path_m) < 2 or len(self.waypoints_m) < 2:
            return True
        from shapely.geometry import LineString

        return LineString(self.path_m).equals(LineString(self.waypoints_m))

    def to_lonlat(self, x_m, y_m) -> tuple[np.ndarray, np.ndarray]:
        """Arrays (lon, lat) in degrees of metric points (any matching shapes)."""
        if not self.has_lonlat:
            raise DataError("this mission's grid has no projection to longitude / latitude")
        return project_to_lonlat(self.grid, x_m, y_m)

    def zone_rings_m(self) -> list[np.ndarray]:
        """Exterior rings (k, 2) in metres of the zones to draw on metric axes."""
        return [np.asarray(p.exterior.coords, dtype=np.float64) for p in _polygons(self.no_fly_m)]


def _polygons(geoms) -> list:
    out = []
    for geom in geoms:
        out.extend(getattr(geom, "geoms", [geom]))
    return [p for p in out if not p.is_empty]


def _arrow_cells(shape: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    rows, cols = shape
    step = max(1, math.ceil(max(rows, cols) / MAX_ARROWS_PER_AXIS))
    r, c = np.meshgrid(np.arange(step // 2, rows, step), np.arange(step // 2, cols, step), indexing="ij")
    return r.ravel(), c.ravel()


def _cell_corners_m(wind: WindField, step: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """(x, y) metres of the corners of blocks of step x step cells (the last block of a row or
    column may be smaller), each ((rows + step - 1) // step + 1, (cols + ...) // step + 1)."""
    rows, cols = wind.shape
    h = wind.cell_size_m
    x = wind.origin_x_m + (np.minimum(np.arange(0, cols + step, step), cols) - 0.5) * h
    y = wind.origin_y_m + (np.minimum(np.arange(0, rows + step, step), rows) - 0.5) * h
    return np.meshgrid(x, y)


def _mesh_step(shape: tuple[int, int]) -> int:
    """Cells per side of the blocks map.png draws obstacles in (1 up to MAX_MESH_PER_AXIS cells)."""
    return max(1, math.ceil(max(shape) / MAX_MESH_PER_AXIS))


def _blocks_any(mask: np.ndarray, step: int) -> np.ndarray:
    """(ceil(rows / step), ceil(cols / step)) bool: blocks of step x step cells with any cell set."""
    if step == 1:
        return mask
    rows, cols = mask.shape
    nr, nc = -(-rows // step), -(-cols // step)
    padded = np.zeros((nr * step, nc * step), dtype=bool)
    padded[:rows, :cols] = mask
    return padded.reshape(nr, step, nc, step).any(axis=(1, 3))


# ---- map.png ---------------------------------------------------------------------------------
def map_figure(layers: MapLayers):
    """A matplotlib Figure of the mission (no pyplot, so no display is needed)."""
    from matplotlib.colors import ListedColormap
    from matplotlib.figure import Figure

    wind = layers.wind
    geo = layers.has_lonlat
    scale = 1.0 if geo else 1e-3  # km on metric axes

    def xy(x_m, y_m):
        if geo:
            return layers.to_lonlat(x_m, y_m)
        return np.asarray(x_m) * scale, np.asarray(y_m) * scale

    rows, cols = wind.shape
    # the figure follows the grid's shape, so a long thin domain is not lost in white space
    height_in = float(np.clip(8.0 * rows / cols, 3.5, 9.0)) + 1.2
    fig = Figure(figsize=(9.0, height_in), layout="constrained")
    ax = fig.add_subplot()
    # beyond MAX_MESH_PER_AXIS cells (finer than the picture's pixels) obstacles are drawn in
    # blocks, any blocked cell filling its block: a million-cell mesh takes seconds to draw
    step = _mesh_step(wind.shape)
    cx, cy = xy(*_cell_corners_m(wind, step))
    if layers.blocked.any():
        shown = _blocks_any(layers.blocked, step)
        # opaque and edge-free: a translucent mesh shows seams between cells
        ax.pcolormesh(
            cx, cy, np.ma.masked_where(~shown, shown.astype(float)),
            cmap=ListedColormap(["0.78"]), shading="flat", edgecolors="face", linewidth=0, zorder=1,
        )
        ax.plot([], [], "s", color="0.78", label="obstacle / no wind data")
    r, c = _arrow_cells(wind.shape)
    open_cell = ~layers.blocked[r, c]  # no arrows on land or in cells without data
    r, c = r[open_cell], c[open_cell]
    centres = wind.cell_centre_m(np.stack([r, c], axis=1))
    ax_x, ax_y = xy(centres[:, 0], centres[:, 1])
    speed = wind.speed_mps[r, c]
    # angles="uv": each arrow points along (u, v) on the screen, i.e. its true compass direction,
    # whatever the axes' aspect
    q = ax.quiver(ax_x, ax_y, wind.u_mps[r, c], wind.v_mps[r, c], speed, cmap="viridis",
                  angles="uv", pivot="middle", zorder=2)
    fig.colorbar(q, ax=ax, shrink=0.9, fraction=0.04, label="wind (or current) speed (m/s)")
    if geo:
        for k, polygon in enumerate(_polygons(layers.no_fly)):
            lon, lat = np.asarray(polygon.exterior.coords).T
            ax.fill(lon, lat, facecolor="red", edgecolor="darkred", alpha=0.25, hatch="//", zorder=3,
                    label="no-fly zone" if k == 0 else None)
    else:
        for k, ring in enumerate(layers.zone_rings_m()):
            ax.fill(ring[:, 0] * scale, ring[:, 1] * scale, facecolor="red", edgecolor="darkred", alpha=0.25,
                    hatch="//", zorder=3, label="no-fly zone" if k == 0 else None)
    px, py = xy(layers.path_m[:, 0], layers.path_m[:, 1])
    if not layers.route_is_grid_path:
        ax.plot(px, py, "--", color="0.25", lw=1.2, zorder=4, label="grid path (cells)")
    wx, wy = xy(layers.waypoints_m[:, 0], layers.waypoints_m[:, 1])
    _draw_ensemble_png(ax, layers, xy)
    ax.plot(wx, wy, "-", color="tab:orange", lw=2.5, zorder=4, label="route flown")
    ax.plot(wx, wy, "o", color="black", ms=4, zorder=5, label="waypoints")
    ax.plot(px[0], py[0], "^", color="tab:green", ms=12, mec="black", zorder=6, label="start")
    ax.plot(px[-1], py[-1], "*", color="tab:red", ms=16, mec="black", zorder=6, label="goal")
    if geo:
        mid_lat = float(np.nanmean(cy))
        ax.set_aspect(1.0 / max(math.cos(math.radians(mid_lat)), 1e-6))
        ax.set_xlabel("longitude (°)")
        ax.set_ylabel("latitude (°)")
    else:
        ax.set_aspect("equal")
        ax.set_xlabel("x east (km)")
        ax.set_ylabel("y north (km)")
    ax.set_xlim(float(np.min(cx)), float(np.max(cx)))
    ax.set_ylim(float(np.min(cy)), float(np.max(cy)))
    # below the map, so it never hides the route
    fig.legend(loc="outside lower center", ncols=4, fontsize=8, frameon=False)
    if layers.title:
        ax.set_title(layers.title, fontsize=10)
    return fig


def _draw_ensemble_png(ax, layers: MapLayers, xy) -> None:
    """The members' routes (thin) and the robust route under the route flown, when given."""
    for k, (_, points) in enumerate(layers.member_routes_m):
        mx, my = xy(points[:, 0], points[:, 1])
        ax.plot(mx, my, "-", color="tab:blue", lw=1.2, alpha=0.5, zorder=3.5,
                label="members' own routes" if k == 0 else None)
    if layers.robust_route_m is not None:
        rx, ry = xy(layers.robust_route_m[:, 0], layers.robust_route_m[:, 1])
        ax.plot(rx, ry, "-", color="tab:red", lw=1.8, zorder=3.8, label="robust route (most visited cells)")


def map_png_bytes(layers: MapLayers, *, dpi: int = 120) -> bytes:
    """``map.png`` as bytes."""
    buf = io.BytesIO()
    map_figure(layers).savefig(buf, format="png", dpi=dpi)
    return buf.getvalue()


# ---- map.html --------------------------------------------------------------------------------
def _leaflet_assets() -> tuple[str, str]:
    """Leaflet's CSS (with its control images inlined as data URIs) and JavaScript."""
    root = resources.files("windpath.outputs") / "leaflet"
    css = (root / "leaflet.css").read_text(encoding="utf-8")
    for name in ("layers.png", "layers-2x.png"):
        data = base64.b64encode((root / "images" / name).read_bytes()).decode("ascii")
        css = css.replace(f"url(images/{name})", f"url(data:image/png;base64,{data})")
    licence = (root / "LICENSE").read_text(encoding="utf-8")
    js = (root / "leaflet.js").read_text(encoding="utf-8")
    return css, f"/*\n{licence}*/\n{js}"


def _blocked_outline_m(layers: MapLayers) -> list:
    """Shapely polygons (metres) covering the blocked cells."""
    from shapely.geometry import box
    from shapely.ops import unary_union

    wind = layers.wind
    h = wind.cell_size_m
    # one rectangle per run of blocked cells along a row, not one per cell: the union of a
    # few hundred rectangles instead of tens of thousands of squares, the same area
    edges = np.diff(np.pad(layers.blocked, ((0, 0), (1, 1))).astype(np.int8), axis=1)
    rows, first = np.nonzero(edges == 1)  # row-major, so the runs' starts and ends pair up
    _, end = np.nonzero(edges == -1)
    x0 = wind.origin_x_m + (first - 0.5) * h
    x1 = wind.origin_x_m + (end - 0.5) * h
    y0 = wind.origin_y_m + (rows - 0.5) * h
    y1 = wind.origin_y_m + (rows + 0.5) * h
    merged = unary_union([box(*corners) for corners in zip(x0, y0, x1, y1)])
    return _polygons([merged])


def _arrow_lines_lonlat(layers: MapLayers) -> list[list[list[float]]]:
    """Wind arrows as polylines of [lat, lon]: shaft tail → tip, then the two barbs of the head."""
    wind = layers.wind
    r, c = _arrow_cells(wind.shape)
    open_cell = ~layers.blocked[r, c]
    r, c = r[open_cell], c[open_cell]
    step = max(1, math.ceil(max(wind.shape) / MAX_ARROWS_PER_AXIS))
    vmax = max(wind.max_speed_mps, 1e-9)
    length = 0.8 * step * wind.cell_size_m / vmax  # metres per m/s: the strongest wind fills a cell
    centre = wind.cell_centre_m(np.stack([r, c], axis=1))
    u, v = wind.u_mps[r, c] * length, wind.v_mps[r, c] * length
    tail = centre - 0.5 * np.stack([u, v], axis=1)
    tip = centre + 0.5 * np.stack([u, v], axis=1)
    back = -0.3 * np.stack([u, v], axis=1)
    rot = np.radians(25.0)

    def turn(vec, a):
        return np.stack([vec[:, 0] * np.cos(a) - vec[:, 1] * np.sin(a), vec[:, 0] * np.sin(a) + vec[:, 1] * np.cos(a)], 1)

    left, right = tip + turn(back, rot), tip + turn(back, -rot)
    pts = np.stack([tail, tip, left, tip, right], axis=1)  # (k, 5, 2) one stroke per arrow
    lon, lat = layers.to_lonlat(pts[..., 0], pts[..., 1])
    keep = np.hypot(u, v) > 0
    return [np.stack([lat[i], lon[i]], axis=1).tolist() for i in np.flatnonzero(keep)]


#: held while branca's id generator is replaced (it is one class attribute for every thread)
_ID_LOCK = threading.Lock()


@contextlib.contextmanager
def _deterministic_element_ids(seed: str):
    """Make branca (folium) elements created inside take ids from a counter instead of os.urandom.

    Every element gets a 32-hex-digit id (its JavaScript variable and HTML id) when it is made;
    branca draws it from ``os.urandom``, so two renders of the same map differed.  Here the n-th
    element made gets sha256(seed/n), so the same map renders to the same bytes.
    """
    from branca.element import Element

    counter = itertools.count()

    def generate(cls) -> str:
        return hashlib.sha256(f"{seed}/{next(counter)}".encode()).hexdigest()[:32]

    with _ID_LOCK:
        original = Element.__dict__["_generate_id"]
        Element._generate_id = classmethod(generate)
        try:
            yield
        finally:
            Element._generate_id = original


def map_html(layers: MapLayers) -> str:
    """``map.html``: a self-contained Leaflet page (only the background tiles need a network).

    The same layers give the same bytes (element ids come from a counter, not from random bytes).
    """
    if not layers.has_lonlat:
        raise DataError("map.html needs longitude / latitude, but this mission's grid has no projection to them")
    with _deterministic_element_ids("windpath-map"):
        return _render_map_html(layers)


def _render_map_html(layers: MapLayers) -> str:
    import folium
    from branca.element import Element
    from jinja2 import Template

    class _Markup(Element):
        """Raw markup in the page (no template parsing of the vendored code)."""

        _template = Template("{{ this.markup }}")

        def __init__(self, markup: str):
            super().__init__()
            self.markup = markup

    cx, cy = _cell_corners_m(layers.wind, step=max(layers.wind.shape))  # the grid's four corners
    lon_c, lat_c = layers.to_lonlat(cx[[0, 0, -1, -1], [0, -1, 0, -1]], cy[[0, 0, -1, -1], [0, -1, 0, -1]])
    bounds = [[float(lat_c.min()), float(lon_c.min())], [float(lat_c.max()), float(lon_c.max())]]
    fmap = folium.Map(location=np.mean(bounds, axis=0).tolist(), zoom_start=8, tiles="OpenStreetMap",
                      control_scale=True, zoom_snap=0.25)
    # folium links Leaflet, jQuery, Bootstrap and marker fonts from CDNs; we use Leaflet only,
    # inlined below, so the layers draw offline
    fmap.default_js = []
    fmap.default_css = []
    fmap.glyphicons_css = ""
    css, js = _leaflet_assets()
    header = fmap.get_root().header
    header.add_child(_Markup(f"<style>{css}</style>"), name="leaflet_css_inline")
    header.add_child(_Markup(f"<script>{js}</script>"), name="leaflet_js_inline")
    title = f"<b>{_escape(layers.title)}</b><br>" if layers.title else ""
    fmap.get_root().html.add_child(_Markup(
        '<div id="windpath-offline-note" style="position:fixed;top:10px;left:56px;z-index:1000;'
        'max-width:420px;background:rgba(255,255,255,0.92);padding:6px 9px;border:1px solid #888;'
        f'border-radius:4px;font:12px sans-serif;">{title}{_escape(OFFLINE_NOTE)}</div>'
    ))

    wind_layer = folium.FeatureGroup(name="wind or current (arrows)").add_to(fmap)
    arrows = _arrow_lines_lonlat(layers)
    if arrows:
        # one multi-polyline: folium renders each element through its own freshly compiled
        # template, so 600 separate arrows took most of a second to write
        folium.PolyLine(arrows, color="#1f5fa8", weight=1.5, opacity=0.8, class_name="windpath-wind").add_to(wind_layer)
    if layers.blocked.any():
        blocked_layer = folium.FeatureGroup(name="obstacles / no wind data").add_to(fmap)
        for polygon in _blocked_outline_m(layers):
            x, y = np.asarray(polygon.exterior.coords).T
            lon, lat = layers.to_lonlat(x, y)
            folium.Polygon(np.stack([lat, lon], axis=1).tolist(), color="#555", weight=1, fill=True,
                           fill_color="#777", fill_opacity=0.45, class_name="windpath-blocked").add_to(blocked_layer)
    zones = _polygons(layers.no_fly)
    if zones:
        zone_layer = folium.FeatureGroup(name="no-fly zones").add_to(fmap)
        for k, polygon in enumerate(zones):
            lon, lat = np.asarray(polygon.exterior.coords).T
            folium.Polygon(np.stack([lat, lon], axis=1).tolist(), color="darkred", weight=2, fill=True,
                           fill_color="red", fill_opacity=0.25, tooltip=f"no-fly zone {k + 1}",
                           class_name="windpath-no-fly").add_to(zone_layer)
    for label, points in layers.member_routes_m:
        mlon, mlat = layers.to_lonlat(points[:, 0], points[:, 1])
        member_layer = folium.FeatureGroup(name=label).add_to(fmap)
        folium.PolyLine(np.stack([mlat, mlon], axis=1).tolist(), color="#1f77b4", weight=1.5, opacity=0.5,
                        tooltip=label, class_name="windpath-member-route").add_to(member_layer)
    if layers.robust_route_m is not None:
        rlon, rlat = layers.to_lonlat(layers.robust_route_m[:, 0], layers.robust_route_m[:, 1])
        robust_layer = folium.FeatureGroup(name="robust route (most visited cells)").add_to(fmap)
        folium.PolyLine(np.stack([rlat, rlon], axis=1).tolist(), color="#d62728", weight=3,
                        tooltip="robust route", class_name="windpath-robust-route").add_to(robust_layer)
    route_layer = folium.FeatureGroup(name="planned route").add_to(fmap)
    lon, lat = layers.to_lonlat(layers.path_m[:, 0], layers.path_m[:, 1])
    if not layers.route_is_grid_path:
        folium.PolyLine(np.stack([lat, lon], axis=1).tolist(), color="#333", weight=2, dash_array="6 6",
                        tooltip="grid path (cells)", class_name="windpath-grid-path").add_to(route_layer)
    wlon, wlat = layers.to_lonlat(layers.waypoints_m[:, 0], layers.waypoints_m[:, 1])
    folium.PolyLine(np.stack([wlat, wlon], axis=1).tolist(), color="#e8710a", weight=4, tooltip="route flown",
                    class_name=ROUTE_CLASS).add_to(route_layer)
    for k, (a, b) in enumerate(zip(wlat, wlon)):
        folium.CircleMarker([float(a), float(b)], radius=3, color="black", fill=True, fill_opacity=1.0,
                            tooltip=f"waypoint {k}: {a:.6f}, {b:.6f}", class_name="windpath-waypoint").add_to(route_layer)
    # circle markers, not folium's default icon markers: those need images from the network
    for name, i, colour in (("start", 0, "green"), ("goal", -1, "red")):
        folium.CircleMarker([float(lat[i]), float(lon[i])], radius=9, color="black", weight=2, fill=True,
                            fill_color=colour, fill_opacity=0.9, tooltip=name,
                            class_name=f"windpath-{name}").add_to(route_layer)
    folium.LayerControl(collapsed=False).add_to(fmap)
    fmap.fit_bounds(bounds)
    return fmap.get_root().render()


def _escape(text: str) -> str:
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
