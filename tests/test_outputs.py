"""Every writer is read back by an independent parser (json, xml.etree, pymavlink)."""

import json
import math
import os
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from shapely.geometry import MultiPolygon, Polygon

from windpath.errors import InvalidParameterError, OutputError
from windpath.outputs import (
    Route,
    write_geojson,
    write_gpx,
    write_kml,
    write_qgc_plan,
    write_qgc_wpl,
)
from windpath.outputs.outdir import staged_output_dir

KML = "{http://www.opengis.net/kml/2.2}"
GPX = "{http://www.topografix.com/GPX/1/1}"


@pytest.fixture
def route():
    lat = np.array([-27.4698, -27.4650, -27.4603, -27.4590])
    lon = np.array([153.0251, 153.0302, 153.0303, 153.0400])
    zone = Polygon([(153.031, -27.468), (153.036, -27.468), (153.036, -27.464), (153.031, -27.464)])
    return Route(
        lat_deg=lat,
        lon_deg=lon,
        altitude_m=120.0,
        cruise_speed_mps=20.0,
        acceptance_radius_m=40.0,
        name="test route",
        no_fly=(zone,),
        properties={"path_time_s": 812.5, "reached": True},
    )


def _signed_area(ring_xy) -> float:
    x, y = np.asarray(ring_xy, float).T
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def test_qgc_plan_has_the_documented_structure(route, tmp_path):
    doc = json.loads(write_qgc_plan(route, tmp_path / "mission.plan").read_text())
    assert doc["fileType"] == "Plan" and doc["groundStation"] == "QGroundControl" and doc["version"] == 1
    mission = doc["mission"]
    assert mission["version"] == 2 and mission["firmwareType"] == 3 and mission["vehicleType"] == 1
    assert mission["cruiseSpeed"] == 20.0
    assert mission["plannedHomePosition"] == [-27.4698, 153.0251, 0.0]
    items = mission["items"]
    # every waypoint, and after the first one the command to fly the planned airspeed
    assert [it["command"] for it in items] == [16, 178, 16, 16, 16]
    assert [it["doJumpId"] for it in items] == [1, 2, 3, 4, 5]
    assert items[1]["params"][:3] == [0, 20.0, -1] and items[1]["frame"] == 2
    waypoints = [it for it in items if it["command"] == 16]
    for k, item in enumerate(waypoints):
        assert item["type"] == "SimpleItem" and item["frame"] == 3 and item["autoContinue"] is True
        assert item["AMSLAltAboveTerrain"] is None and item["Altitude"] == 120.0 and item["AltitudeMode"] == 1
        hold, accept, pass_r, yaw, lat, lon, alt = item["params"]
        assert (lat, lon, alt) == (route.lat_deg[k], route.lon_deg[k], 120.0)
        assert accept == 40.0 and hold == 0
    assert doc["rallyPoints"] == {"points": [], "version": 2}
    fence = doc["geoFence"]
    assert fence["version"] == 2 and fence["circles"] == []
    (poly,) = fence["polygons"]
    assert poly["inclusion"] is False and len(poly["polygon"]) == 4
    # [lat, lon] pairs, clockwise in (lon, lat): negative signed area
    lonlat = [(p[1], p[0]) for p in poly["polygon"]]
    assert _signed_area(lonlat) < 0
    assert all(-28 < p[0] < -27 and 153 < p[1] < 154 for p in poly["polygon"])


def test_qgc_wpl_reads_back_with_pymavlink(route, tmp_path):
    mavwp = pytest.importorskip("pymavlink.mavwp")
    path = write_qgc_wpl(route, tmp_path / "mission.waypoints")
    assert path.read_text().splitlines()[0] == "QGC WPL 110"
    assert all(len(line.split("\t")) == 12 for line in path.read_text().splitlines()[1:])
    loader = mavwp.MAVWPLoader()
    assert loader.load(str(path)) == len(route) + 2  # home, every waypoint, one speed command
    home = loader.wp(0)
    assert (home.x, home.y) == (route.lat_deg[0], route.lon_deg[0])
    assert [loader.wp(k).seq for k in range(loader.count())] == list(range(loader.count()))
    speed = [loader.wp(k) for k in range(1, loader.count()) if loader.wp(k).command == 178]
    assert len(speed) == 1 and speed[0].param2 == 20.0
    waypoints = [loader.wp(k) for k in range(1, loader.count()) if loader.wp(k).command == 16]
    geo = json.loads(write_geojson(route, tmp_path / "path.geojson").read_text())
    line = geo["features"][0]["geometry"]["coordinates"]
    assert len(waypoints) == len(line) == len(route)
    for wp, position in zip(waypoints, line):
        assert wp.frame == 3 and wp.z == 120.0
        assert [wp.y, wp.x] == position[:2]  # the very same numbers, lon first in GeoJSON


def test_geojson_is_rfc7946_lon_lat_feature_collection(route, tmp_path):
    doc = json.loads(write_geojson(route, tmp_path / "path.geojson").read_text())
    assert doc["type"] == "FeatureCollection"
    by_role = {f["properties"]["role"]: f for f in doc["features"]}
    assert set(by_role) == {"route", "start", "goal", "no-fly"}
    line = by_role["route"]
    assert line["geometry"]["type"] == "LineString"
    coords = np.array(line["geometry"]["coordinates"])
    assert np.array_equal(coords[:, 0], route.lon_deg) and np.array_equal(coords[:, 1], route.lat_deg)
    assert line["properties"]["path_time_s"] == 812.5 and line["properties"]["reached"] is True
    assert by_role["start"]["geometry"]["coordinates"][:2] == [route.lon_deg[0], route.lat_deg[0]]
    assert by_role["goal"]["geometry"]["coordinates"][:2] == [route.lon_deg[-1], route.lat_deg[-1]]
    ring = by_role["no-fly"]["geometry"]["coordinates"][0]
    assert ring[0] == ring[-1] and _signed_area(ring[:-1]) > 0  # closed, right-hand rule


def test_kml_linestring_and_placemarks_parse_back(route, tmp_path):
    root = ET.parse(write_kml(route, tmp_path / "path.kml")).getroot()
    assert root.tag == f"{KML}kml"
    doc = root.find(f"{KML}Document")
    names = [pm.findtext(f"{KML}name") for pm in doc.findall(f"{KML}Placemark")]
    assert names == ["route", "start", "goal", "no-fly zone 1"]
    text = doc.find(f"{KML}Placemark/{KML}LineString/{KML}coordinates").text.split()
    triples = np.array([[float(v) for v in t.split(",")] for t in text])
    assert np.array_equal(triples[:, 0], route.lon_deg) and np.array_equal(triples[:, 1], route.lat_deg)
    assert np.all(triples[:, 2] == 120.0)
    start = doc.findall(f"{KML}Placemark")[1].find(f"{KML}Point/{KML}coordinates").text
    assert [float(v) for v in start.split(",")][:2] == [route.lon_deg[0], route.lat_deg[0]]


def test_gpx_route_points_carry_lat_lon_attributes(route, tmp_path):
    root = ET.parse(write_gpx(route, tmp_path / "path.gpx")).getroot()
    assert root.tag == f"{GPX}gpx" and root.get("version") == "1.1" and root.get("creator")
    pts = root.findall(f"{GPX}rte/{GPX}rtept")
    assert [float(p.get("lat")) for p in pts] == route.lat_deg.tolist()
    assert [float(p.get("lon")) for p in pts] == route.lon_deg.tolist()
    assert pts[0].findtext(f"{GPX}name") == "start" and pts[-1].findtext(f"{GPX}name") == "goal"


def test_multipolygon_no_fly_zone_becomes_two_fences(route, tmp_path):
    a = Polygon([(153.0, -27.0), (153.1, -27.0), (153.1, -26.9)])
    b = Polygon([(153.2, -27.0), (153.3, -27.0), (153.3, -26.9)])
    r = Route(route.lat_deg, route.lon_deg, 100.0, 18.0, no_fly=(MultiPolygon([a, b]),))
    doc = json.loads(write_qgc_plan(r, tmp_path / "m.plan").read_text())
    assert len(doc["geoFence"]["polygons"]) == 2


def test_writer_replaces_an_existing_file_whole(route, tmp_path):
    target = tmp_path / "mission.plan"
    target.write_text("old contents that are much longer than nothing " * 1000)
    write_qgc_plan(route, target)
    assert json.loads(target.read_text())["fileType"] == "Plan"
    assert os.listdir(tmp_path) == ["mission.plan"]  # no temporary file left over


def test_writing_below_a_file_is_an_output_error(route, tmp_path):
    (tmp_path / "a file").write_text("x")
    with pytest.raises(OutputError, match="is not a folder"):
        write_gpx(route, tmp_path / "a file" / "path.gpx")


def test_writing_into_a_missing_folder_creates_it(route, tmp_path):
    write_gpx(route, tmp_path / "no such folder" / "path.gpx")
    assert (tmp_path / "no such folder" / "path.gpx").exists()


def test_staged_output_dir_leaves_nothing_on_failure(tmp_path):
    out = tmp_path / "out"
    with pytest.raises(RuntimeError):
        with staged_output_dir(out) as stage:
            (stage / "a.txt").write_text("a")
            raise RuntimeError("a writer failed")
    assert not out.exists()
    out.mkdir()
    (out / "keep.txt").write_text("keep")
    with pytest.raises(RuntimeError):
        with staged_output_dir(out) as stage:
            (stage / "a.txt").write_text("a")
            raise RuntimeError("a writer failed")
    assert os.listdir(out) == ["keep.txt"]
    with staged_output_dir(out) as stage:
        (stage / "a.txt").write_text("a")
    assert sorted(os.listdir(out)) == ["a.txt", "keep.txt"]


def test_route_rejects_swapped_or_short_coordinates():
    with pytest.raises(InvalidParameterError, match="swapped"):
        Route(lat_deg=[153.0, 153.1], lon_deg=[-27.0, -27.1], altitude_m=100, cruise_speed_mps=20)
    with pytest.raises(InvalidParameterError, match="at least 2"):
        Route(lat_deg=[1.0], lon_deg=[2.0], altitude_m=100, cruise_speed_mps=20)
    with pytest.raises(InvalidParameterError, match="altitude_m"):
        Route(lat_deg=[1.0, 1.1], lon_deg=[2.0, 2.1], altitude_m=-5, cruise_speed_mps=20)
    with pytest.raises(InvalidParameterError, match="finite"):
        Route(lat_deg=[1.0, math.nan], lon_deg=[2.0, 2.1], altitude_m=100, cruise_speed_mps=20)


def test_written_files_get_the_usual_mode_not_0600(route, tmp_path):
    old = os.umask(0o022)
    try:
        path = write_kml(route, tmp_path / "path.kml")
    finally:
        os.umask(old)
    assert path.stat().st_mode & 0o777 == 0o644


def test_speed_changes_become_do_change_speed_items(route, tmp_path):
    mavwp = pytest.importorskip("pymavlink.mavwp")
    r = Route(route.lat_deg, route.lon_deg, 100.0, 20.0, leg_airspeeds_mps=[20.0, 20.0, 15.0])
    doc = json.loads(write_qgc_plan(r, tmp_path / "m.plan").read_text())
    commands = [it["command"] for it in doc["mission"]["items"]]
    assert commands == [16, 178, 16, 16, 178, 16]  # 20 m/s from the start, 15 m/s from waypoint 2
    assert doc["mission"]["items"][4]["params"][:3] == [0, 15.0, -1]
    loader = mavwp.MAVWPLoader()
    assert loader.load(str(write_qgc_wpl(r, tmp_path / "m.waypoints"))) == 7
    assert [loader.wp(k).command for k in range(7)] == [16, 16, 178, 16, 16, 178, 16]
    assert loader.wp(5).param2 == 15.0
    waypoints = [(loader.wp(k).x, loader.wp(k).y) for k in range(1, 7) if loader.wp(k).command == 16]
    assert waypoints == list(zip(r.lat_deg, r.lon_deg))
    geo = json.loads(write_geojson(r, tmp_path / "p.geojson").read_text())
    assert geo["features"][0]["properties"]["leg_airspeeds_mps"] == [20.0, 20.0, 15.0]


def test_leg_airspeeds_need_one_per_leg(route):
    with pytest.raises(InvalidParameterError, match="one value per leg"):
        Route(route.lat_deg, route.lon_deg, 100.0, 20.0, leg_airspeeds_mps=[20.0])


#: C0 controls (XML 1.0 cannot hold them, not even as &#1;), DEL, a C1 control, a lone surrogate
#: (what an undecodable file name becomes) and U+FFFF, around ordinary and non-ASCII text
NASTY = "a\x00b\x01c\x07d\x0be\x1bf\x7fg\x85h\udcffi\uffffj Brisbane–Moreton ✈"


def test_control_characters_in_names_never_make_kml_or_gpx_ill_formed(route, tmp_path):
    gpxpy = pytest.importorskip("gpxpy")
    from dataclasses import replace

    nasty = replace(route, name=NASTY, properties={"wind_source": NASTY, "reached": True})
    kml = ET.parse(write_kml(nasty, tmp_path / "path.kml")).getroot()
    assert kml.find(f"{KML}Document/{KML}name").text == "abcdefghij Brisbane–Moreton ✈"
    assert "\x1b" not in kml.find(f"{KML}Document/{KML}description").text
    gpx_file = write_gpx(nasty, tmp_path / "path.gpx")
    root = ET.parse(gpx_file).getroot()
    assert root.find(f"{GPX}metadata/{GPX}name").text == "abcdefghij Brisbane–Moreton ✈"
    parsed = gpxpy.parse(gpx_file.read_text(encoding="utf-8"))
    assert parsed.routes[0].name == "abcdefghij Brisbane–Moreton ✈"
    assert [p.latitude for p in parsed.routes[0].points] == route.lat_deg.tolist()


def test_a_mission_named_with_control_characters_plans_to_well_formed_xml(tmp_path):
    gpxpy = pytest.importorskip("gpxpy")
    from dataclasses import replace

    from mission_standin import standin_mission
    from windpath.inputs.mission import WindSource
    from windpath.outputs.plan_files import write_plan_outputs
    from windpath.workflows.mission import plan_mission

    source = WindSource(NASTY, "u", "v", "m s-1", 1, None, None, None, None, 0, "mission", "mission", "local")
    mission = replace(standin_mission(shape=(8, 8), no_fly_zone=False), path=f"{NASTY}.toml", name=NASTY,
                      wind_source=source)
    write_plan_outputs(plan_mission(mission), mission, tmp_path / "out")
    kml = ET.parse(tmp_path / "out" / "path.kml").getroot()
    assert kml.find(f"{KML}Document/{KML}name").text == "abcdefghij Brisbane–Moreton ✈"
    gpx = gpxpy.parse((tmp_path / "out" / "path.gpx").read_text(encoding="utf-8"))
    assert gpx.routes[0].name == "abcdefghij Brisbane–Moreton ✈"
