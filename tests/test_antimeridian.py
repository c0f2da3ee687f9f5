"""A route across 180° (Suva → Lakeba, Fiji) in every output: split GeoJSON, continuous files, local maps."""

from __future__ import annotations

import json
import re
import textwrap
import xml.etree.ElementTree as ET

import gpxpy
import numpy as np
import pytest

from cf_files import geographic, write
from windpath.inputs.mission import load_mission
from windpath.outputs.figures.maps import MapLayers, map_figure
from windpath.outputs.plan_files import write_plan_outputs
from windpath.outputs.route import project_to_lonlat
from windpath.workflows.mission import plan_mission

SUVA = (178.44, -18.14)
LAKEBA = (-178.81, -18.20)


@pytest.fixture(scope="module")
def fiji(tmp_path_factory):
    """The mission planned, and its files written, on a small 0..360° wind file around Fiji."""
    folder = tmp_path_factory.mktemp("fiji")
    lat = np.arange(-20.0, -16.49, 0.25)
    lon = np.arange(176.0, 184.01, 0.25)  # 0..360 longitudes, as many global files store them
    write(geographic(lat=lat, lon=lon, u_func=lambda la, lo: 4.0 + 0 * la, v_func=lambda la, lo: 2.0 + 0 * la),
          folder / "wind.nc")
    path = folder / "fiji.toml"
    path.write_text(textwrap.dedent(f"""\
        [wind]
        file = "wind.nc"
        [vehicle]
        preset = "paper"
        [mission]
        start = {{ lat = {SUVA[1]}, lon = {SUVA[0]} }}
        goal = {{ lat = {LAKEBA[1]}, lon = {LAKEBA[0]} }}
        [planner]
        objective = "time"
        cell_size_m = 10000.0
        """))
    mission = load_mission(path)
    plan = plan_mission(mission)
    write_plan_outputs(plan, mission, folder / "out")
    return mission, plan, folder / "out"


def _short_steps(lon) -> bool:
    """Every step between consecutive longitudes is short once whole turns are taken out."""
    step = np.diff(np.asarray(lon, float))
    return bool(np.all(np.abs((step + 180.0) % 360.0 - 180.0) < 2.0))


def test_geojson_route_is_split_at_the_antimeridian(fiji):
    _, _, out = fiji
    doc = json.loads((out / "path.geojson").read_text())
    route = next(f for f in doc["features"] if f["properties"]["role"] == "route")
    assert route["geometry"]["type"] == "MultiLineString"
    west, east = route["geometry"]["coordinates"]
    # RFC 7946 §3.1.9: each part stays on its side and the parts meet at ±180° at one latitude
    assert all(170 < p[0] <= 180 for p in west) and all(-180 <= p[0] < -170 for p in east)
    assert west[-1][0] == 180.0 and east[0][0] == -180.0 and west[-1][1] == pytest.approx(east[0][1])
    assert west[0][:2] == pytest.approx(list(SUVA)) and east[-1][:2] == pytest.approx(list(LAKEBA))
    for part in (west, east):
        assert np.all(np.abs(np.diff([p[0] for p in part])) < 2.0)


def test_gpx_kml_and_qgc_hold_valid_longitudes_joined_the_short_way(fiji):
    _, _, out = fiji
    gpx = gpxpy.parse((out / "path.gpx").read_text())
    lon = [p.longitude for p in gpx.routes[0].points]
    assert all(-180 <= x < 180 for x in lon) and _short_steps(lon)
    assert lon[0] == pytest.approx(SUVA[0]) and lon[-1] == pytest.approx(LAKEBA[0])
    kml = ET.parse(out / "path.kml").getroot()
    ns = {"k": "http://www.opengis.net/kml/2.2"}
    text = kml.find(".//k:LineString/k:coordinates", ns).text
    kml_lon = [float(t.split(",")[0]) for t in text.split()]
    assert all(-180 <= x < 180 for x in kml_lon) and _short_steps(kml_lon)
    plan = json.loads((out / "mission.plan").read_text())
    qgc_lon = [item["params"][5] for item in plan["mission"]["items"] if item.get("command") == 16]
    assert len(qgc_lon) >= 2 and all(-180 <= x < 180 for x in qgc_lon) and _short_steps(qgc_lon)


def test_maps_are_drawn_at_the_region_s_own_scale(fiji):
    mission, plan, out = fiji
    layers = MapLayers(wind=mission.wind, path_m=plan.path_m, waypoints_m=plan.route_m, blocked=mission.blocked,
                       grid=mission.grid)
    ax = map_figure(layers).axes[0]
    x0, x1 = ax.get_xlim()
    # the grid is some 500 km wide: about 5° of longitude around 180°, not −180 … 180
    assert 177.0 < x0 < 178.5 and 181.0 < x1 < 183.0
    lon, _ = project_to_lonlat(mission.grid, plan.route_m[:, 0], plan.route_m[:, 1])
    assert np.all(np.abs(np.diff(lon)) < 2.0) and lon[-1] == pytest.approx(360.0 + LAKEBA[0])
    html = (out / "map.html").read_text()
    bounds = re.search(r"fitBounds\(\s*\[\[([-\d.]+), ([-\d.]+)\], \[([-\d.]+), ([-\d.]+)\]\]", html)
    west, east = float(bounds.group(2)), float(bounds.group(4))
    assert 177.0 < west < 178.5 and 181.0 < east < 183.0
