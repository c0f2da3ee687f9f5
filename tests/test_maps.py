import re
import shutil
import subprocess

import numpy as np
import pytest
from matplotlib.image import imread

from mission_standin import TangentPlaneGrid, standin_mission
from windpath.errors import DataError
from windpath.outputs.figures.maps import (
    LEGEND_ID,
    MIN_ARROW_FRACTION,
    OFFLINE_NOTE,
    ROUTE_CLASS,
    STRAIGHT_CLASS,
    MapLayers,
    map_figure,
    map_html,
    map_png_bytes,
)
from windpath.paths.waypoints import simplify_path


def _layers(geographic=True):
    m = standin_mission(geographic=geographic)
    cells = np.array([m.start_cell, (2, 3), (3, 4), (4, 4), (8, 4), (9, 5), (10, 7), m.goal_cell])
    path = m.wind.cell_centre_m(cells)
    return MapLayers(
        wind=m.wind, path_m=path, waypoints_m=simplify_path(path), blocked=m.blocked, no_fly=m.no_fly,
        grid=m.grid if geographic else None, title="test mission", straight_m=path[[0, -1]],
        no_fly_names=('"test zone"',) if m.no_fly else (),
    )


def test_png_map_is_a_real_image_with_lonlat_axes(tmp_path):
    layers = _layers()
    data = map_png_bytes(layers, dpi=60)
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    (tmp_path / "map.png").write_bytes(data)
    img = imread(tmp_path / "map.png")
    assert img.shape[0] > 200 and img.shape[1] > 200
    ax = map_figure(layers).axes[0]
    assert "longitude" in ax.get_xlabel() and "latitude" in ax.get_ylabel()
    lon0, lat0 = TangentPlaneGrid().to_lonlat(0.0, 0.0)
    assert ax.get_xlim()[0] < lon0 < ax.get_xlim()[1] and ax.get_ylim()[0] < lat0 < ax.get_ylim()[1]
    labels = {t.get_text() for t in ax.figure.legends[0].get_texts()}
    assert {"route flown", "waypoints", "start", "goal", "no-fly zone", "obstacle / no wind data"} <= labels
    assert "grid path (cells)" not in labels  # the waypoints trace the grid path: no second line


def test_smoothed_route_is_drawn_beside_the_grid_path():
    layers = _layers()
    shortcut = MapLayers(layers.wind, layers.path_m, layers.path_m[[0, -1]], layers.blocked, grid=layers.grid)
    assert layers.route_is_grid_path and not shortcut.route_is_grid_path
    labels = {t.get_text() for t in map_figure(shortcut).legends[0].get_texts()}
    assert {"grid path (cells)", "route flown"} <= labels
    assert "windpath-grid-path" in map_html(shortcut) and "windpath-grid-path" not in map_html(layers)


def test_png_map_of_a_local_grid_is_in_km():
    ax = map_figure(_layers(geographic=False)).axes[0]
    assert "km" in ax.get_xlabel() and "km" in ax.get_ylabel()
    assert ax.get_xlim()[1] == pytest.approx(11.5)  # 12 cells of 1 km, centres from 0


def test_html_map_inlines_leaflet_and_states_the_tile_note():
    html = map_html(_layers())
    assert "Leaflet 1.9.4" in html and "BSD 2-Clause License" in html
    # no script or style sheet comes from the network: only the tile URL template and links remain
    assert not re.search(r"<script[^>]+src=", html)
    assert not re.search(r"<link[^>]+stylesheet", html)
    assert OFFLINE_NOTE in html
    assert ROUTE_CLASS in html


def test_html_map_needs_lonlat():
    with pytest.raises(DataError, match="longitude"):
        map_html(_layers(geographic=False))


def _chromium():
    return shutil.which("chromium") or shutil.which("chromium-browser")


@pytest.mark.skipif(_chromium() is None, reason="chromium is not installed (apt-get install chromium); .ci/run installs it")
def test_html_map_draws_the_route_in_a_real_headless_browser(tmp_path):
    page = tmp_path / "map.html"
    page.write_text(map_html(_layers()), encoding="utf-8")
    cmd = [
        _chromium(), "--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
        "--virtual-time-budget=5000", "--dump-dom", page.as_uri(),
    ]
    dom = subprocess.run(cmd, capture_output=True, text=True, timeout=120).stdout
    # Leaflet ran (offline: it is inlined) and drew the route as an SVG path with geometry
    paths = re.findall(r"<path[^>]*>", dom)
    route = [p for p in paths if ROUTE_CLASS in p]
    assert route, "the route polyline was not drawn"
    assert "leaflet-interactive" in route[0]
    d = re.search(r'\sd="([^"]+)"', route[0]).group(1)
    assert d.startswith("M") and len(re.findall(r"[ML]", d)) >= 2
    assert sum("windpath-start" in p for p in paths) == 1 and sum("windpath-goal" in p for p in paths) == 1
    assert any("windpath-no-fly" in p for p in paths) and any("windpath-wind" in p for p in paths)
    assert "windpath-offline-note" in dom


def _dom(tmp_path, html: str) -> str:
    page = tmp_path / "map.html"
    page.write_text(html, encoding="utf-8")
    cmd = [
        _chromium(), "--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
        "--virtual-time-budget=5000", "--dump-dom", page.as_uri(),
    ]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=120).stdout


@pytest.mark.skipif(_chromium() is None, reason="chromium is not installed (apt-get install chromium); .ci/run installs it")
def test_html_map_draws_the_straight_line_and_a_legend_in_a_real_headless_browser(tmp_path):
    layers = _layers()
    dom = _dom(tmp_path, map_html(layers))
    paths = re.findall(r"<path[^>]*>", dom)
    straight = [p for p in paths if STRAIGHT_CLASS in p]
    assert len(straight) == 1 and 'stroke-dasharray="8 6"' in straight[0]
    d = re.search(r'\sd="([^"]+)"', straight[0]).group(1)
    assert len(re.findall(r"[ML]", d)) == 2  # start to goal, one segment
    # arrows in several colours (coloured by speed), and a legend naming every layer
    wind_colours = {re.search(r'stroke="([^"]+)"', p).group(1) for p in paths if "windpath-wind" in p}
    assert len(wind_colours) >= 2
    legend = re.search(rf'<div id="{LEGEND_ID}".*?</div></div></div>', dom, re.S)
    assert legend, "no legend in the page"
    for label in ("start", "goal", "route flown", "straight line", 'no-fly zone "test zone"', "speed (m/s)"):
        assert label in legend.group(0).replace("&quot;", '"'), label
    assert "windpath-colour-scale" in legend.group(0)


def test_png_map_has_the_straight_line_and_a_speed_colour_bar():
    fig = map_figure(_layers())
    labels = {t.get_text() for t in fig.legends[0].get_texts()}
    assert "straight line (compared with)" in labels
    assert any("speed (m/s)" in ax.get_ylabel() for ax in fig.axes[1:])  # the colour bar


@pytest.mark.parametrize(
    ("shape", "geographic"), [((12, 12), True), ((30, 6), False), ((6, 30), False), ((4, 60), False), ((60, 4), False)]
)
def test_png_map_texts_stay_in_the_picture_clear_of_each_other(shape, geographic):
    m = standin_mission(shape=shape, no_fly_zone=False, geographic=geographic)
    path = m.wind.cell_centre_m(np.array([m.start_cell, m.goal_cell]))
    layers = MapLayers(
        wind=m.wind, path_m=path, waypoints_m=path, grid=m.grid if geographic else None, straight_m=path,
        title="a title long enough to need more than one line of the picture " * 3, arrival_radius_m=500.0,
        extra_routes=(("another plan with a long name", path), ("a third plan", path)),
    )
    fig = map_figure(layers)
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    ax, bar = fig.axes
    parts = {
        "map": [ax.bbox, ax.xaxis.get_tightbbox(renderer), ax.yaxis.get_tightbbox(renderer)],
        "colour bar": [bar.get_tightbbox(renderer)],
        "legend": [fig.legends[0].get_window_extent(renderer)],
        "title": [ax.title.get_window_extent(renderer)],
    }
    picture = fig.bbox
    for name, boxes in parts.items():
        for box in boxes:
            assert picture.x0 <= box.x0 and box.x1 <= picture.x1 and picture.y0 <= box.y0 and box.y1 <= picture.y1, name
    names = list(parts)
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            assert not any(p.overlaps(q) for p in parts[a] for q in parts[b]), f"{a} overlaps {b}"
    assert "\n" in ax.get_title()  # wrapped to the picture's width


def test_weak_arrows_keep_a_visible_length():
    layers = _layers()
    _, unit, speed, fraction = layers.arrows()
    assert fraction.min() >= MIN_ARROW_FRACTION and fraction.max() == pytest.approx(1.0)
    np.testing.assert_allclose(np.hypot(*unit.T), 1.0)
    assert np.all(np.diff(fraction[np.argsort(speed)]) >= -1e-12)  # longer with speed


def test_png_map_of_a_tall_region_is_tall():
    m = standin_mission(shape=(30, 6), no_fly_zone=False, geographic=False)
    path = m.wind.cell_centre_m(np.array([m.start_cell, m.goal_cell]))
    fig = map_figure(MapLayers(wind=m.wind, path_m=path, waypoints_m=path))
    box = fig.axes[0].get_position()
    width, height = fig.get_size_inches()
    assert box.height * height > 2 * box.width * width  # the map's box follows the 30 x 6 region


def test_html_map_shows_each_legs_numbers_on_hover():
    from dataclasses import replace

    from windpath.evaluation.timing import time_along_polyline
    from windpath.outputs.legs import route_legs
    from windpath.vehicle.model import Vehicle

    layers = _layers()
    vehicle = Vehicle()
    timing = time_along_polyline(layers.wind, vehicle, layers.waypoints_m)
    legs = route_legs(layers.waypoints_m, timing, vehicle.airspeed_mps, layers.wind, vehicle)
    assert len(legs) == len(layers.waypoints_m) - 1
    assert sum(leg.time_s for leg in legs) == pytest.approx(timing.time_s)
    first = legs[0]
    assert first.ground_speed_mps == pytest.approx(first.distance_m / first.time_s)
    html = map_html(replace(layers, legs=legs))
    for field in ("heading", "airspeed", "ground speed", "leg time", "energy"):
        assert f'"{field}"' in html, field
    assert f'"{first.time_s:.0f} s"' in html


def test_html_arrow_colours_are_the_png_colour_maps_steps():
    from matplotlib import colormaps
    from matplotlib.colors import to_hex

    from windpath.outputs.figures.maps import ARROW_CMAP, ARROW_COLOURS

    n = len(ARROW_COLOURS)
    assert list(ARROW_COLOURS) == [to_hex(colormaps[ARROW_CMAP]((b + 0.5) / n)) for b in range(n)]


def test_html_arrows_point_true_north_on_a_grid_whose_y_axis_is_not_north():
    import pyproj

    from windpath.inputs.geo import LocalGrid
    from windpath.outputs.figures.maps import _arrow_lines_lonlat
    from windpath.wind.field import WindField

    # UTM zone 56 S, 300 km west of its central meridian (153° E): grid north is about 1.5° off true north
    grid = LocalGrid.projected(pyproj.CRS.from_epsg(32756).to_wkt())
    x0, y0 = 200_000.0, 7_000_000.0
    beta = float(grid.north_bearing_rad(x0, y0))
    assert abs(np.degrees(beta)) > 1.0
    shape = (4, 4)
    # 10 m/s toward true north, written in the grid's own x / y components
    wind = WindField(np.full(shape, 10 * np.sin(beta)), np.full(shape, 10 * np.cos(beta)), np.zeros(shape), np.zeros(shape),
                     cell_size_m=1000.0, origin_x_m=x0, origin_y_m=y0)
    path = wind.cell_centre_m(np.array([[0, 0], [3, 3]]))
    layers = MapLayers(wind=wind, path_m=path, waypoints_m=path, grid=grid)
    (_, strokes), = _arrow_lines_lonlat(layers)
    for stroke in strokes:
        (lat0, lon0), (lat1, lon1) = stroke[0], stroke[1]  # tail, tip
        east = (lon1 - lon0) * np.cos(np.radians(lat0))
        assert abs(np.degrees(np.arctan2(east, lat1 - lat0))) < 0.05
