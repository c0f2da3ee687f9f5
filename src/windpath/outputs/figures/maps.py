"""Maps of a planned mission: a static ``map.png`` (matplotlib) and an interactive ``map.html``
(Leaflet, through folium).

Both show the same layers: wind (or current) arrows coloured by speed with a colour scale, obstacle
cells (blocked, or without data), no-fly zones under their names, the straight line the plan is
compared with (dashed), the planned path with its waypoints, and the start and goal, with a
legend.  Arrow length grows with speed from a floor of :data:`MIN_ARROW_FRACTION` of the longest,
so weak currents stay visible (the colour gives the speed).  The PNG's axes are longitude /
latitude when the grid has a projection to WGS 84, else kilometres east / north; its shape
follows the region's.  ``map.html`` shows each leg's heading, speed, ground speed, time and
energy on hover.

``map.html`` inlines Leaflet's JavaScript and CSS (a vendored copy of Leaflet 1.9.4, BSD-2, in
``windpath/outputs/leaflet``) instead of loading them from a CDN as folium does by default, so the
path, markers, zones and arrows draw with no network.  Only the background tiles come from
OpenStreetMap, and the page says so in a visible note.
"""

from __future__ import annotations

import base64
import contextlib
import functools
import hashlib
import itertools
import math
import threading
from dataclasses import dataclass
from importlib import resources
from textwrap import fill

import numpy as np

from windpath.errors import DataError, InvalidParameterError
from windpath.outputs.figures.png import DPI, figure_png_bytes
from windpath.outputs.outdir import write_bytes_atomic, write_text_atomic
from windpath.outputs.route import project_to_lonlat
from windpath.outputs.wording import format_speed, wording_for
from windpath.wind.field import WindField

__all__ = ["MapLayers", "map_figure", "map_png_bytes", "map_html", "write_map_png", "write_map_html", "OFFLINE_NOTE", "ROUTE_CLASS", "STRAIGHT_CLASS", "LEGEND_ID"]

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
#: class name of the dashed straight line in map.html
STRAIGHT_CLASS = "windpath-straight-line"
#: id of map.html's legend box
LEGEND_ID = "windpath-legend"
#: the weakest arrow's length as a fraction of the strongest's
MIN_ARROW_FRACTION = 0.3
#: the arrows' colour map (both maps)
ARROW_CMAP = "viridis"
#: map.html's arrow colours: viridis at the middles of 8 equal steps of speed (written out, so
#: map.html needs no matplotlib); a test checks them against matplotlib's colour map
ARROW_COLOURS = ("#48186a", "#424086", "#33638d", "#26828e", "#1fa088", "#3fbc73", "#84d44b", "#d8e219")
ARROW_COLOUR_STEPS = len(ARROW_COLOURS)
#: colours of the map layers (both maps)
ROUTE_COLOUR = "#e8710a"
STRAIGHT_COLOUR = "#222222"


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
        level_changes: ((x_m, y_m, label), ...) where a plan over levels climbs or descends,
            marked with the label (e.g. "↑ 1457 m").
        no_fly_names: a name for each of ``no_fly`` (or of ``no_fly_m``), as error messages
            name them; empty to number them 1, 2, ...
        straight_m: (2, 2) start and goal (x, y) metres of the straight line the plan is compared
            with (drawn dashed), or None.
        legs: the route's :class:`~windpath.outputs.legs.Leg` s (map.html's tooltips), or ().
        kind: the vehicle kind ("fixed-wing", "auv", "glider"): the words of labels.
        extra_routes: more routes to draw, as (label, (k, 2) x, y metres) pairs (thin lines
            under the route, e.g. other plans of an ensemble).
        member_routes_m: optional (label, (k, 2) metres) routes drawn thin under the route flown
            (an ensemble's members' own routes; one layer each in map.html).
        robust_route_m: optional (k, 2) metres, an ensemble's robust route, drawn over the
            members' routes when it is not the route flown.
        goal_m: (x, y) metres of the goal point, marked as the goal (None: the route's last point).
        arrival_radius_m: the circle about the goal within which the flight has arrived, drawn
            dashed when positive.
    """

    wind: WindField
    path_m: np.ndarray
    waypoints_m: np.ndarray
    blocked: np.ndarray | None = None
    no_fly: tuple = ()
    no_fly_m: tuple = ()
    grid: object | None = None
    title: str = ""
    no_fly_names: tuple = ()
    straight_m: np.ndarray | None = None
    legs: tuple = ()
    kind: str = "fixed-wing"
    extra_routes: tuple = ()
    member_routes_m: tuple = ()
    robust_route_m: np.ndarray | None = None
    level_changes: tuple = ()
    goal_m: tuple | None = None
    arrival_radius_m: float = 0.0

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
        object.__setattr__(self, "no_fly_names", tuple(str(n) for n in self.no_fly_names))
        if self.straight_m is not None:
            straight = np.asarray(self.straight_m, dtype=np.float64)
            if straight.shape != (2, 2):
                raise InvalidParameterError(f"straight_m must be (2, 2) start and goal (x, y) metres, got {straight.shape}")
            object.__setattr__(self, "straight_m", straight)
        object.__setattr__(self, "legs", tuple(self.legs))
        object.__setattr__(self, "extra_routes", tuple((str(a), np.asarray(b, dtype=np.float64)) for a, b in self.extra_routes))
        object.__setattr__(
            self, "member_routes_m", tuple((str(label), np.asarray(p, np.float64)) for label, p in self.member_routes_m)
        )
        if self.robust_route_m is not None:
            object.__setattr__(self, "robust_route_m", np.asarray(self.robust_route_m, np.float64))
        goal = self.waypoints_m[-1] if self.goal_m is None else np.asarray(self.goal_m, np.float64)
        object.__setattr__(self, "goal_m", (float(goal[0]), float(goal[1])))
        object.__setattr__(self, "arrival_radius_m", float(self.arrival_radius_m))

    def arrival_circle_m(self, n: int = 97) -> np.ndarray | None:
        """(n, 2) the arrival circle about the goal (x, y) metres, closed; None without a radius."""
        if not self.arrival_radius_m > 0:
            return None
        angle = np.linspace(0.0, 2.0 * np.pi, n)
        return np.asarray(self.goal_m) + self.arrival_radius_m * np.stack([np.cos(angle), np.sin(angle)], axis=1)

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

    @property
    def words(self):
        """The vehicle's :class:`~windpath.outputs.wording.Wording`."""
        return wording_for(self.kind)

    def named_zones(self, geo: bool) -> list[tuple[str, object]]:
        """[(``no-fly zone <name>``, Polygon)] of the zones to draw (lon / lat when ``geo``, else metres)."""
        out = []
        for k, geom in enumerate(self.no_fly if geo else self.no_fly_m):
            name = self.no_fly_names[k] if len(self.no_fly_names) > k else str(k + 1)
            out.extend((f"no-fly zone {name}", p) for p in _polygons([geom]))
        return out

    def arrows(self, *, east_north: bool = True):
        """The arrows both maps draw: (centres (k, 2) m, unit directions (k, 2), speeds (k,) m/s,
        length fractions (k,) in [MIN_ARROW_FRACTION, 1]) of open cells with a nonzero speed.

        ``east_north``: directions as (east, north) for longitude / latitude axes; False keeps
        them in the local frame (for arrows drawn in metres and then projected, as map.html's)."""
        wind = self.wind
        r, c = _arrow_cells(wind.shape)
        keep = ~self.blocked[r, c]  # no arrows on land or in cells without data
        r, c = r[keep], c[keep]
        u, v = wind.u_mps[r, c], wind.v_mps[r, c]
        speed = np.hypot(u, v)
        moving = speed > 0
        r, c, u, v, speed = r[moving], c[moving], u[moving], v[moving], speed[moving]
        vmax = max(float(speed.max()) if speed.size else 0.0, 1e-12)
        fraction = MIN_ARROW_FRACTION + (1.0 - MIN_ARROW_FRACTION) * speed / vmax
        centres = wind.cell_centre_m(np.stack([r, c], axis=1))
        if east_north and self.grid is not None and hasattr(self.grid, "to_east_north") and speed.size:
            # on longitude / latitude axes an arrow is drawn east / north: local-frame vectors (a
            # projected grid's x / y, or the azimuthal frame away from its centre) are turned there
            u, v = self.grid.to_east_north(u, v, centres[:, 0], centres[:, 1])
        unit = np.stack([u, v], axis=1) / np.hypot(u, v)[:, None] if speed.size else np.zeros((0, 2))
        return centres, unit, speed, fraction

    @functools.cached_property
    def _highest_open_speed(self) -> float:
        # the largest squared speed, then one square root: no grid of speeds, no copy of the open
        # cells (a 4096² map took 0.65 s a call), and the scale is asked for by both maps' layers
        u, v = self.wind.u_mps, self.wind.v_mps
        squared = np.max(u * u + v * v, where=~np.asarray(self.blocked, bool), initial=0.0)
        return math.sqrt(float(squared))

    def speed_range(self) -> tuple[float, float]:
        """(0, highest speed of the open cells) m/s: the colour scale's ends."""
        high = self._highest_open_speed
        return 0.0, high if high > 0 else 1.0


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
def _map_box_in(cx, cy, geo: bool) -> tuple[tuple[float, float], bool]:
    """((width, height) inches of the map's box, tall) in map.png: the box follows the region's shape."""
    width = float(np.max(cx) - np.min(cx))
    height = float(np.max(cy) - np.min(cy))
    if geo:  # a degree of longitude is cos(latitude) of a degree of latitude
        width *= max(math.cos(math.radians(float(np.nanmean(cy)))), 1e-6)
    aspect = height / max(width, 1e-12)
    side = 7.5
    box = (side, float(np.clip(side * aspect, 2.5, side))) if aspect <= 1 else (float(np.clip(side / aspect, 2.5, side)), side)
    return box, aspect > 1.3


#: map.png's frame, inches: room left of and below the map for the tick and axis labels, above
#: it for the title, right of it for the colour bar and its labels, and around the legend (below
#: a wide map, beside a tall one).  Fixed, not a layout engine's: that measured every text twice,
#: 0.13-0.2 s of a 0.4 s map.  A test checks that no text leaves the picture or overlaps another.
MAP_LEFT_IN, MAP_BOTTOM_IN, MAP_TOP_IN, MAP_EDGE_IN = 0.95, 0.62, 0.3, 0.12
TITLE_LINE_IN = 0.2
COLOURBAR_GAP_IN, COLOURBAR_WIDTH_IN, COLOURBAR_LABELS_IN = 0.25, 0.2, 0.8
#: the most legend columns below a wide map (fewer where they would not fit the picture's width)
LEGEND_COLUMNS = 4
#: how far the colour bar's end tick labels reach beyond its ends, inches
_BAR_TICK_IN = 0.08


def _place(fig, ax, cax, box_in: tuple[float, float], tall: bool) -> None:
    """Size ``fig`` and place the map ``ax``, its colour bar ``cax``, the title and the legend.

    Heights are reckoned from the map's centre, so that a flat strip of a region keeps a colour
    bar long enough for its label, and a narrow one keeps its axis labels, with the title above
    and the legend below whatever reaches furthest.
    """
    # the box the map's aspect leaves of box_in (a region five times taller than wide is narrower)
    fig.set_size_inches(box_in)
    ax.set_position((0.0, 0.0, 1.0, 1.0))
    ax.apply_aspect()
    fraction = ax.get_position()
    map_w, map_h = fraction.width * box_in[0], fraction.height * box_in[1]
    renderer = fig.canvas.get_renderer()

    def size_in(text):
        return [v / fig.dpi for v in text.get_window_extent(renderer).size]

    bar_h = max(0.9 * map_h, size_in(cax.yaxis.label)[1] + 0.2)  # the label runs along the bar
    ylabel_h, xlabel_w = size_in(ax.yaxis.label)[1], size_in(ax.xaxis.label)[0]
    high = max(map_h / 2, bar_h / 2 + _BAR_TICK_IN, ylabel_h / 2)  # above the map's centre
    low = max(map_h / 2 + MAP_BOTTOM_IN, bar_h / 2 + _BAR_TICK_IN, ylabel_h / 2)  # below it
    map_left = max(MAP_LEFT_IN, MAP_EDGE_IN + xlabel_w / 2 - map_w / 2)
    gap = max(COLOURBAR_GAP_IN, xlabel_w / 2 - map_w / 2 + 0.05)  # clear of the x label
    bar_right = map_left + map_w + gap + COLOURBAR_WIDTH_IN + COLOURBAR_LABELS_IN
    handles, labels = ax.get_legend_handles_labels()
    if tall:
        legend = fig.legend(handles, labels, loc="upper left", ncols=1, fontsize=8, frameon=False)
        legend_w, legend_h = size_in(legend)
        width = bar_right + legend_w + MAP_EDGE_IN
    else:
        width = bar_right + MAP_EDGE_IN
    centre = map_left + map_w / 2
    span = 2 * (min(centre, width - centre) - MAP_EDGE_IN)  # for a text centred over the map
    if not tall:
        for ncols in range(LEGEND_COLUMNS, 0, -1):  # as many columns as fit
            legend = fig.legend(handles, labels, loc="upper center", ncols=ncols, fontsize=8, frameon=False)
            legend_w, legend_h = size_in(legend)
            if legend_w <= span or ncols == 1:
                break
            legend.remove()
    title = ax.get_title()
    lines = 1
    if title:  # wrapped at spaces to fit
        title_w = size_in(ax.title)[0]
        chars = len(title)
        while title_w > span and chars > 10:
            chars = max(10, min(chars - 1, int(chars * span / title_w)))
            ax.set_title(fill(title, width=chars), fontsize=ax.title.get_fontsize())
            title_w = size_in(ax.title)[0]
        lines = ax.get_title().count("\n") + 1
    top = MAP_TOP_IN + (lines * TITLE_LINE_IN if title else 0.0)
    bottom = MAP_EDGE_IN + (legend_h if labels and not tall else 0.0)
    height = top + high + low + bottom
    if tall:
        height = max(height, top + legend_h + MAP_EDGE_IN)
    fig.set_size_inches(width, height)
    mid = bottom + low  # the map's centre, inches from the bottom
    ax.set_position((map_left / width, (mid - map_h / 2) / height, map_w / width, map_h / height))
    if title and high > map_h / 2:  # above the colour bar beside a flat map
        ax.set_title(ax.get_title(), fontsize=ax.title.get_fontsize(), y=0.5 + high / map_h)
    cax.set_position(((map_left + map_w + gap) / width, (mid - bar_h / 2) / height,
                      COLOURBAR_WIDTH_IN / width, bar_h / height))
    if tall:
        legend.set_bbox_to_anchor((bar_right / width, (mid + high) / height), transform=fig.transFigure)
    else:
        legend.set_bbox_to_anchor((centre / width, (mid - low) / height), transform=fig.transFigure)


def map_figure(layers: MapLayers):
    """A matplotlib Figure of the mission (no pyplot, so no display is needed)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.colors import ListedColormap, Normalize
    from matplotlib.figure import Figure

    wind = layers.wind
    words = layers.words
    geo = layers.has_lonlat
    scale = 1.0 if geo else 1e-3  # km on metric axes

    def xy(x_m, y_m):
        if geo:
            return layers.to_lonlat(x_m, y_m)
        return np.asarray(x_m) * scale, np.asarray(y_m) * scale

    # beyond MAX_MESH_PER_AXIS cells (finer than the picture's pixels) obstacles are drawn in
    # blocks, any blocked cell filling its block: a million-cell mesh takes seconds to draw
    step = _mesh_step(wind.shape)
    cx, cy = xy(*_cell_corners_m(wind, step))
    box_in, tall = _map_box_in(cx, cy, geo)
    fig = Figure(dpi=DPI)
    FigureCanvasAgg(fig)  # text is measured, to place the legend and title, as it will be drawn
    ax = fig.add_axes((0.0, 0.0, 1.0, 1.0))
    cax = fig.add_axes((0.0, 0.0, 0.1, 0.1))
    if layers.blocked.any():
        shown = _blocks_any(layers.blocked, step)
        # opaque and edge-free: a translucent mesh shows seams between cells
        ax.pcolormesh(
            cx, cy, np.ma.masked_where(~shown, shown.astype(float)),
            cmap=ListedColormap(["0.78"]), shading="flat", edgecolors="face", linewidth=0, zorder=1,
        )
        ax.plot([], [], "s", color="0.78", label=f"obstacle / no {words.flow} data")
    centres, unit, speed, fraction = layers.arrows()
    ax_x, ax_y = xy(centres[:, 0], centres[:, 1])
    norm = Normalize(*layers.speed_range())
    # angles="uv": each arrow points along (u, v) on the screen, i.e. its true compass direction,
    # whatever the axes' aspect; its length grows with speed from a floor, its colour is the speed
    q = ax.quiver(ax_x, ax_y, unit[:, 0] * fraction, unit[:, 1] * fraction, speed, cmap=ARROW_CMAP, norm=norm,
                  angles="uv", pivot="middle", zorder=2)
    fig.colorbar(q, cax=cax, label=f"{words.flow} speed (m/s)")
    for k, (name, polygon) in enumerate(layers.named_zones(geo)):
        ring = np.asarray(polygon.exterior.coords, dtype=np.float64)
        zx, zy = (ring[:, 0], ring[:, 1]) if geo else (ring[:, 0] * scale, ring[:, 1] * scale)
        ax.fill(zx, zy, facecolor="red", edgecolor="darkred", alpha=0.25, hatch="//", zorder=3,
                label="no-fly zone" if k == 0 else None)
        point = polygon.representative_point()
        px_, py_ = (point.x, point.y) if geo else (point.x * scale, point.y * scale)
        ax.annotate(name.removeprefix("no-fly zone ").strip('"'), (px_, py_), fontsize=7, color="darkred",
                    ha="center", va="center", zorder=7)
    for label, pts in layers.extra_routes:
        ex, ey = xy(pts[:, 0], pts[:, 1])
        ax.plot(ex, ey, "-", lw=1.0, alpha=0.6, zorder=3.5, label=label)
    px, py = xy(layers.path_m[:, 0], layers.path_m[:, 1])
    if layers.straight_m is not None:
        sx, sy = xy(layers.straight_m[:, 0], layers.straight_m[:, 1])
        ax.plot(sx, sy, ls=(0, (6, 4)), color=STRAIGHT_COLOUR, lw=1.6, zorder=4, label="straight line (compared with)")
    if not layers.route_is_grid_path:
        ax.plot(px, py, ":", color="0.25", lw=1.2, zorder=4, label="grid path (cells)")
    wx, wy = xy(layers.waypoints_m[:, 0], layers.waypoints_m[:, 1])
    _draw_ensemble_png(ax, layers, xy)
    ax.plot(wx, wy, "-", color=ROUTE_COLOUR, lw=2.5, zorder=4, label="route flown")
    ax.plot(wx, wy, "o", color="black", ms=4, zorder=5, label="waypoints")
    for k, (x_m, y_m, label) in enumerate(layers.level_changes):
        lx, ly = xy(x_m, y_m)
        ax.plot(lx, ly, "D", color="tab:purple", ms=8, mec="black", zorder=6, label="level change" if k == 0 else None)
        ax.annotate(label, (float(lx), float(ly)), textcoords="offset points", xytext=(6, 6), fontsize=8, zorder=7)
    ax.plot(px[0], py[0], "^", color="tab:green", ms=12, mec="black", zorder=6, label="start")
    gx, gy = xy(np.array([layers.goal_m[0]]), np.array([layers.goal_m[1]]))
    ax.plot(gx, gy, "*", color="tab:red", ms=16, mec="black", zorder=6, label="goal")
    circle = layers.arrival_circle_m()
    if circle is not None:
        cx_, cy_ = xy(circle[:, 0], circle[:, 1])
        ax.plot(cx_, cy_, "--", color="tab:red", lw=1.2, zorder=5,
                label=f"arrival circle ({layers.arrival_radius_m:g} m)")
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
    if layers.title:
        ax.set_title(layers.title, fontsize=10)
    # the legend outside the map, so it never hides the route: beside a tall map, below a wide one
    _place(fig, ax, cax, box_in, tall)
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


def map_png_bytes(layers: MapLayers, *, dpi: int = DPI) -> bytes:
    """``map.png`` as bytes (:func:`~windpath.outputs.figures.png.figure_png_bytes`)."""
    return figure_png_bytes(map_figure(layers), dpi)


def write_map_png(layers: MapLayers, path) -> None:
    """Write ``map.png`` of ``layers`` to ``path``, atomically.  A module-level function, so that
    ``functools.partial(write_map_png, layers)`` pickles (:mod:`windpath.outputs.figure_server`)."""
    write_bytes_atomic(path, map_png_bytes(layers))


def write_map_html(layers: MapLayers, path) -> None:
    """Write ``map.html`` of ``layers`` to ``path``, atomically (a module-level function, as
    :func:`write_map_png`)."""
    write_text_atomic(path, map_html(layers))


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


def _arrow_lines_lonlat(layers: MapLayers) -> list[tuple[str, list[list[list[float]]]]]:
    """Arrows as polylines of [lat, lon] (shaft tail → tip, then the two barbs of the head),
    grouped by colour: [(hex colour, strokes)] in :data:`ARROW_COLOUR_STEPS` steps of speed."""
    wind = layers.wind
    # built in the local frame's metres and projected point by point: the projection turns them
    # to true east / north itself, so the directions stay in the local frame here
    centre, unit, speed, fraction = layers.arrows(east_north=False)
    if speed.size == 0:
        return []
    step = max(1, math.ceil(max(wind.shape) / MAX_ARROWS_PER_AXIS))
    vec = unit * (fraction * 0.8 * step * wind.cell_size_m)[:, None]  # the strongest fills 0.8 of a spacing
    tail, tip = centre - 0.5 * vec, centre + 0.5 * vec
    back = -0.3 * vec
    rot = np.radians(25.0)

    def turn(v, a):
        return np.stack([v[:, 0] * np.cos(a) - v[:, 1] * np.sin(a), v[:, 0] * np.sin(a) + v[:, 1] * np.cos(a)], 1)

    left, right = tip + turn(back, rot), tip + turn(back, -rot)
    pts = np.stack([tail, tip, left, tip, right], axis=1)  # (k, 5, 2) one stroke per arrow
    lon, lat = layers.to_lonlat(pts[..., 0], pts[..., 1])
    low, high = layers.speed_range()
    level = np.clip(((speed - low) / (high - low) * ARROW_COLOUR_STEPS).astype(int), 0, ARROW_COLOUR_STEPS - 1)
    out = []
    for b, colour in enumerate(ARROW_COLOURS):
        idx = np.flatnonzero(level == b)
        if idx.size:
            out.append((colour, [np.stack([lat[i], lon[i]], axis=1).round(7).tolist() for i in idx]))
    return out


def _legend_html(layers: MapLayers, zones: list[tuple[str, object]]) -> str:
    """The legend box of map.html: symbols of every layer and the arrows' colour scale."""
    words = layers.words
    low, high = layers.speed_range()
    # hard stops: one band per colour step, as the arrows are coloured
    n = len(ARROW_COLOURS)
    stops = ", ".join(f"{c} {100 * b / n:g}% {100 * (b + 1) / n:g}%" for b, c in enumerate(ARROW_COLOURS))

    def line(colour, dash="", width=4):
        return (f'<svg width="26" height="10"><line x1="1" y1="5" x2="25" y2="5" stroke="{colour}" '
                f'stroke-width="{width}" stroke-dasharray="{dash}"/></svg>')

    def dot(colour, r=6):
        return f'<svg width="26" height="14"><circle cx="13" cy="7" r="{r}" fill="{colour}" stroke="black" stroke-width="1.5"/></svg>'

    rows = [
        (dot("green"), "start"),
        (dot("red"), "goal"),
        (line(ROUTE_COLOUR), "route flown"),
        (dot("black", 3), "waypoints"),
    ]
    if layers.straight_m is not None:
        rows.append((line(STRAIGHT_COLOUR, "6 4", 2), "straight line (compared with)"))
    if layers.arrival_radius_m > 0:
        rows.append((line("red", "4 3", 2), f"arrival circle ({layers.arrival_radius_m:g} m)"))
    if not layers.route_is_grid_path:
        rows.append((line("#333", "2 3", 2), "grid path (cells)"))
    for label, _ in layers.extra_routes:
        rows.append((line("#3388ff", "", 2), _escape(label)))
    seen = []
    for name, _ in zones:
        if name not in seen:
            seen.append(name)
    for name in seen:
        rows.append(('<svg width="26" height="14"><rect x="2" y="1" width="22" height="12" fill="red" '
                     'fill-opacity="0.25" stroke="darkred" stroke-width="2"/></svg>', _escape(name)))
    if layers.blocked.any():
        rows.append(('<svg width="26" height="14"><rect x="2" y="1" width="22" height="12" fill="#777" '
                     'fill-opacity="0.45" stroke="#555"/></svg>', f"obstacle / no {words.flow} data"))
    body = "".join(f'<div style="display:flex;align-items:center;gap:6px">{sym}<span>{text}</span></div>'
                   for sym, text in rows)
    scale = (
        f'<div style="margin-top:6px">{words.flow} arrows, speed (m/s)</div>'
        f'<div class="windpath-colour-scale" style="height:10px;width:180px;border:1px solid #888;'
        f'background:linear-gradient(to right, {stops})"></div>'
        f'<div style="display:flex;justify-content:space-between;width:182px">'
        f'<span>{low:.2f}</span><span>{(low + high) / 2:.2f}</span><span>{high:.2f}</span></div>'
    )
    return (
        f'<div id="{LEGEND_ID}" style="position:fixed;bottom:24px;right:10px;z-index:1000;'
        'background:rgba(255,255,255,0.92);padding:6px 9px;border:1px solid #888;border-radius:4px;'
        f'font:12px sans-serif;max-width:260px">{body}{scale}</div>'
    )


def _leg_features(layers: MapLayers, wlat, wlon) -> dict:
    """GeoJSON of the route's legs, each with the numbers its tooltip shows."""
    words = layers.words
    features = []
    for leg in layers.legs:
        k = leg.index
        if k + 1 >= len(wlat):
            break
        heading = "n/a (cannot be held)" if not math.isfinite(leg.heading_deg) else f"{leg.heading_deg:.0f}°"
        features.append({
            "type": "Feature",
            "geometry": {"type": "LineString", "coordinates": [
                [round(float(wlon[k]), 7), round(float(wlat[k]), 7)],
                [round(float(wlon[k + 1]), 7), round(float(wlat[k + 1]), 7)],
            ]},
            "properties": {
                "leg": f"{k} → {k + 1}",
                "track": f"{leg.track_deg:.0f}°",
                "heading": heading,
                words.speed: format_speed(leg.speed_mps),
                "ground speed": format_speed(leg.ground_speed_mps),
                "leg time": f"{leg.time_s:.0f} s",
                "distance": f"{leg.distance_m / 1000:.2f} km",
                "energy": f"{leg.energy_wh:.2f} Wh",
            },
        })
    return {"type": "FeatureCollection", "features": features}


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
        f'border-radius:4px;font:12px sans-serif;">{title}{_escape(_offline_note(layers.words.flow))}</div>'
    ))

    words = layers.words
    wind_layer = folium.FeatureGroup(name=f"{words.flow} (arrows, coloured by speed)").add_to(fmap)
    # one multi-polyline per colour: folium renders each element through its own freshly
    # compiled template, so 600 separate arrows took most of a second to write
    for colour, strokes in _arrow_lines_lonlat(layers):
        folium.PolyLine(strokes, color=colour, weight=2, opacity=0.9, class_name="windpath-wind").add_to(wind_layer)
    if layers.blocked.any():
        blocked_layer = folium.FeatureGroup(name=f"obstacles / no {words.flow} data").add_to(fmap)
        for polygon in _blocked_outline_m(layers):
            x, y = np.asarray(polygon.exterior.coords).T
            lon, lat = layers.to_lonlat(x, y)
            folium.Polygon(np.stack([lat, lon], axis=1).round(7).tolist(), color="#555", weight=1, fill=True,
                           fill_color="#777", fill_opacity=0.45, class_name="windpath-blocked").add_to(blocked_layer)
    zones = layers.named_zones(geo=True)
    if zones:
        zone_layer = folium.FeatureGroup(name="no-fly zones").add_to(fmap)
        for name, polygon in zones:
            lon, lat = np.asarray(polygon.exterior.coords).T
            folium.Polygon(np.stack([lat, lon], axis=1).round(7).tolist(), color="darkred", weight=2, fill=True,
                           fill_color="red", fill_opacity=0.25, tooltip=_escape(name),
                           class_name="windpath-no-fly").add_to(zone_layer)
    for label, pts in layers.extra_routes:
        elon, elat = layers.to_lonlat(pts[:, 0], pts[:, 1])
        folium.PolyLine(np.stack([elat, elon], axis=1).round(7).tolist(), color="#3388ff", weight=2, opacity=0.6,
                        tooltip=_escape(label), class_name="windpath-extra-route").add_to(
            folium.FeatureGroup(name=_escape(label)).add_to(fmap))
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
    if layers.straight_m is not None:
        slon, slat = layers.to_lonlat(layers.straight_m[:, 0], layers.straight_m[:, 1])
        folium.PolyLine(np.stack([slat, slon], axis=1).round(7).tolist(), color=STRAIGHT_COLOUR, weight=2,
                        dash_array="8 6", tooltip="straight line, start to goal (compared with)",
                        class_name=STRAIGHT_CLASS).add_to(route_layer)
    if not layers.route_is_grid_path:
        folium.PolyLine(np.stack([lat, lon], axis=1).round(7).tolist(), color="#333", weight=2, dash_array="2 4",
                        tooltip="grid path (cells)", class_name="windpath-grid-path").add_to(route_layer)
    wlon, wlat = layers.to_lonlat(layers.waypoints_m[:, 0], layers.waypoints_m[:, 1])
    folium.PolyLine(np.stack([wlat, wlon], axis=1).round(7).tolist(), color=ROUTE_COLOUR, weight=4, tooltip="route flown",
                    class_name=ROUTE_CLASS).add_to(route_layer)
    legs = _leg_features(layers, wlat, wlon)
    if legs["features"]:
        # a wide, nearly transparent line over each leg: hovering anywhere near it shows the leg's numbers
        fields = list(legs["features"][0]["properties"])
        folium.GeoJson(
            legs, name="legs", style_function=_leg_style, highlight_function=_leg_highlight,
            tooltip=folium.GeoJsonTooltip(fields=fields, aliases=[f"{f}:" for f in fields], sticky=True),
            control=False,
        ).add_to(route_layer)
    # the waypoints as one GeoJSON layer: a folium element (and its tooltip) per waypoint costs a
    # template compilation each, most of map.html's writing time on a curved route
    points = {"type": "FeatureCollection", "features": [
        {"type": "Feature", "geometry": {"type": "Point", "coordinates": [round(float(b), 7), round(float(a), 7)]},
         "properties": {"waypoint": f"waypoint {k}: {a:.7f}, {b:.7f}"}}
        for k, (a, b) in enumerate(zip(wlat, wlon))
    ]}
    folium.GeoJson(
        points, name="waypoints", control=False,
        marker=folium.CircleMarker(radius=3, color="black", fill=True, fill_opacity=1.0, class_name="windpath-waypoint"),
        tooltip=folium.GeoJsonTooltip(fields=["waypoint"], labels=False),
    ).add_to(route_layer)
    circle = layers.arrival_circle_m()
    if circle is not None:
        clon, clat = layers.to_lonlat(circle[:, 0], circle[:, 1])
        folium.PolyLine(np.stack([clat, clon], axis=1).round(7).tolist(), color="red", weight=2, dash_array="4 3",
                        tooltip=f"arrival circle: within {layers.arrival_radius_m:g} m of the goal",
                        class_name="windpath-arrival").add_to(route_layer)
    glon, glat = layers.to_lonlat(np.array([layers.goal_m[0]]), np.array([layers.goal_m[1]]))
    # circle markers, not folium's default icon markers: those need images from the network
    for name, (a, b), colour in (("start", (lat[0], lon[0]), "green"), ("goal", (glat[0], glon[0]), "red")):
        folium.CircleMarker([round(float(a), 7), round(float(b), 7)], radius=9, color="black", weight=2, fill=True,
                            fill_color=colour, fill_opacity=0.9, tooltip=name,
                            class_name=f"windpath-{name}").add_to(route_layer)
    fmap.get_root().html.add_child(_Markup(_legend_html(layers, zones)))
    folium.LayerControl(collapsed=False).add_to(fmap)
    fmap.fit_bounds(bounds)
    return fmap.get_root().render()


def _offline_note(flow: str) -> str:
    """:data:`OFFLINE_NOTE` in the vehicle's words ("current arrows" for an underwater vehicle)."""
    return OFFLINE_NOTE.replace("wind arrows", f"{flow} arrows")


def _leg_style(feature) -> dict:
    return {"color": ROUTE_COLOUR, "weight": 14, "opacity": 0.01}


def _leg_highlight(feature) -> dict:
    return {"color": ROUTE_COLOUR, "weight": 8, "opacity": 0.5}


def _escape(text: str) -> str:
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
