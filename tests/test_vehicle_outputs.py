"""Mission files, reports and maps in the words and formats of the vehicle that flies them."""

import json
import re
from dataclasses import replace

import numpy as np
import pytest
from shapely.geometry import Polygon

from mission_standin import standin_mission
from windpath.errors import DataError, InvalidParameterError
from windpath.inputs.schema import mission_vertical, vehicle_settings
from windpath.outputs.geojson import geojson_document
from windpath.outputs.kml import kml_tree
from windpath.outputs.plan_files import write_plan_outputs
from windpath.outputs.qgc_plan import plan_document
from windpath.outputs.qgc_wpl import wpl_text
from windpath.outputs.route import Route
from windpath.outputs.slocum import ddmm, goto_list_text
from windpath.outputs.wording import comparison_text, format_speed
from windpath.vehicle.model import Vehicle
from windpath.vehicle.presets import get_preset
from windpath.workflows.mission import plan_mission

KML = "{http://www.opengis.net/kml/2.2}"


def _route(**kw):
    lat = np.array([-27.2, -27.45, -27.7, -27.95])
    lon = np.array([153.75, 153.81, 153.8125, 153.8])
    return Route(lat_deg=lat, lon_deg=lon, altitude_m=100.0, cruise_speed_mps=0.35, name="glider", **kw)


def _parse_goto_list(text: str) -> tuple[dict, list[tuple[float, float]]]:
    """b_args and (lon, lat) degrees of a goto_lNN.ma, read as a glider does (DDMM.MMMM)."""
    args, points, section = {}, [], None
    for raw in text.splitlines():
        line = raw.split("#", 1)[0].strip()
        if line.startswith("<start:"):
            section = line[7:-1]
        elif line.startswith("<end:"):
            section = None
        elif line and section == "b_arg":
            key, value = line.removeprefix("b_arg:").split()
            args[key] = float(value)
        elif line and section == "waypoints":
            pair = []
            for field in line.split():
                v = float(field)
                deg = int(abs(v) // 100)
                pair.append(np.copysign(deg + (abs(v) - 100 * deg) / 60.0, v))
            points.append(tuple(pair))
    return args, points


def test_ddmm_is_degrees_times_100_plus_minutes():
    assert ddmm(-27.5) == "-2730.0000"
    assert ddmm(153.7625) == "15345.7500"
    assert ddmm(0.5) == "30.0000"
    # 59.99999 minutes rounds up to the next whole degree, never to "60.0000" minutes
    assert ddmm(-27.9999999) == "-2800.0000"


def test_slocum_goto_list_parses_back_to_the_route():
    route = _route(kind="glider", acceptance_radius_m=150.0)
    text = goto_list_text(route)
    assert text.startswith("behavior_name=goto_list\n")
    args, points = _parse_goto_list(text)
    assert args["num_waypoints(nodim)"] == len(route) - 1 == len(points)
    assert args["num_legs_to_run(nodim)"] == -2 and args["initial_wpt(enum)"] == 0
    assert args["list_stop_when(enum)"] == 7 and args["list_when_wpt_dist(m)"] == 150
    lon, lat = np.array(points).T
    # the start is the deployment point, not a waypoint; longitude comes first on each line
    np.testing.assert_allclose(lon, route.lon_deg[1:], atol=1e-4 / 60)
    np.testing.assert_allclose(lat, route.lat_deg[1:], atol=1e-4 / 60)


def test_ardusub_plan_has_the_submarine_type_and_depths_below_the_surface(tmp_path):
    mavwp = pytest.importorskip("pymavlink.mavwp")
    route = _route(kind="auv", depth_m=20.0)
    doc = json.loads(json.dumps(plan_document(route)))
    assert doc["mission"]["firmwareType"] == 3 and doc["mission"]["vehicleType"] == 12  # ArduPilot, MAV_TYPE_SUBMARINE
    waypoints = [it for it in doc["mission"]["items"] if it["command"] == 16]
    assert [w["params"][6] for w in waypoints] == [-20.0] * len(route)
    path = tmp_path / "mission.waypoints"
    path.write_text(wpl_text(route))
    loader = mavwp.MAVWPLoader()
    loader.load(str(path))
    nav = [loader.wp(i) for i in range(1, loader.count()) if loader.wp(i).command == 16]
    assert [w.z for w in nav] == [-20.0] * len(route)
    assert [round(w.x, 7) for w in nav] == list(route.lat_deg)


def test_aircraft_plan_flies_at_the_mission_altitude():
    route = _route(kind="fixed-wing")
    doc = plan_document(replace(route, altitude_m=150.0))
    assert doc["mission"]["vehicleType"] == 1
    assert {it["params"][6] for it in doc["mission"]["items"] if it["command"] == 16} == {150.0}


def test_coordinates_are_written_to_1e_7_degrees():
    route = Route(lat_deg=[-27.469999999999999, -27.5600000001], lon_deg=[153.02000000000001, 151.95], altitude_m=100,
                  cruise_speed_mps=20)
    text = wpl_text(route)
    assert "-27.47\t153.02\t" in text and "-27.56\t151.95\t" in text
    assert not re.search(r"\d{9,}", text)


def test_zones_keep_their_names_in_geojson_and_kml():
    zone = Polygon([(153.76, -27.5), (153.78, -27.5), (153.78, -27.52), (153.76, -27.52)])
    route = _route(no_fly=(zone, zone), no_fly_names=('"harbour"', "feature 2"))
    names = [f["properties"]["name"] for f in geojson_document(route)["features"] if f["properties"]["role"] == "no-fly"]
    assert names == ['no-fly zone "harbour"', "no-fly zone feature 2"]
    kml = kml_tree(route).getroot()
    placemarks = [p.find(f"{KML}name").text for p in kml.iter(f"{KML}Placemark")]
    assert 'no-fly zone "harbour"' in placemarks and "no-fly zone feature 2" in placemarks


def test_comparison_reads_as_slower_or_faster():
    assert comparison_text(-4.3, crosses="a no-fly zone") == "4.3 % slower than the straight line (which crosses a no-fly zone)"
    assert comparison_text(12.04) == "12.0 % faster than the straight line"
    assert "cannot" in comparison_text(float("nan"))


def test_speeds_keep_two_significant_digits():
    assert format_speed(0.35) == "0.35 m/s" and format_speed(1.5) == "1.50 m/s" and format_speed(20) == "20.0 m/s"


def test_presets_name_their_vehicle_kind():
    assert get_preset("slocum-glider").kind == "glider" and get_preset("small-auv").medium == "water"
    assert get_preset("paper").medium == "air" and get_preset("aerosonde").kind == "fixed-wing"
    with pytest.raises(InvalidParameterError, match="kind"):
        Vehicle(kind="boat")
    with pytest.raises(DataError, match="kind"):
        vehicle_settings({"airspeed_mps": 2.0, "kind": "boat"})


def test_mission_depth_and_altitude_are_checked():
    auv, aircraft = get_preset("small-auv"), get_preset("paper")
    assert mission_vertical({"depth_m": 20}, auv) == {"altitude_m": None, "depth_m": 20.0}
    assert mission_vertical({"altitude_m": 120}, aircraft) == {"altitude_m": 120.0, "depth_m": None}
    with pytest.raises(DataError, match=r"\[mission\] depth_m"):
        mission_vertical({"depth_m": -5}, auv)
    with pytest.raises(DataError, match=r"\[mission\] altitude_m"):
        mission_vertical({"altitude_m": 0}, aircraft)


@pytest.mark.parametrize("preset, key", [("paper", "depth_m"), ("small-auv", "altitude_m"), ("slocum-glider", "altitude_m")])
def test_a_depth_for_an_aircraft_or_an_altitude_for_a_submarine_is_refused_not_dropped(preset, key):
    vehicle = get_preset(preset)
    with pytest.raises(DataError, match=rf"^\[mission\] {key} does not apply to .*: use \[mission\] "):
        mission_vertical({key: 10.0}, vehicle)


def _plan_files(tmp_path, **changes):
    mission = standin_mission(shape=(8, 8), no_fly_zone=False, objective="time")
    vehicle = changes.pop("vehicle", mission.vehicle)
    mission = replace(mission, vehicle=vehicle, **changes)
    out = tmp_path / "out"
    write_plan_outputs(plan_mission(mission), mission, out)
    return out


def test_an_auv_mission_is_written_for_ardusub_in_water_words(tmp_path):
    out = _plan_files(tmp_path, vehicle=replace(Vehicle(airspeed_mps=20.0), kind="auv", name="sub"), depth_m=30.0)
    doc = json.loads((out / "mission.plan").read_text())
    assert doc["mission"]["vehicleType"] == 12
    assert {it["Altitude"] for it in doc["mission"]["items"] if it["command"] == 16} == {-30.0}
    report = json.loads((out / "report.json").read_text())
    assert report["depth_m"] == 30.0 and "altitude_above_home_m" not in report
    for name in ("report.md", "path.kml", "path.gpx", "report.json"):
        # (the format's own element names aside)
        text = (out / name).read_text(encoding="utf-8").lower().replace("altitudemode", "")
        assert "airspeed" not in text and "altitude" not in text and "wind speed" not in text, name
    assert "water speed" in (out / "report.md").read_text()
    assert not (out / "goto_l10.ma").exists()


def test_a_glider_mission_gets_a_goto_list_and_no_mavlink_mission(tmp_path):
    out = _plan_files(tmp_path, vehicle=replace(Vehicle(airspeed_mps=20.0), kind="glider", name="slocum"))
    assert (out / "goto_l10.ma").exists()
    assert not (out / "mission.plan").exists() and not (out / "mission.waypoints").exists()
    args, points = _parse_goto_list((out / "goto_l10.ma").read_text())
    report = json.loads((out / "report.json").read_text())
    assert len(points) == len(report["waypoints"]) - 1 == args["num_waypoints(nodim)"]
    goal = report["waypoints"][-1]
    assert points[-1] == pytest.approx((goal["lon"], goal["lat"]), abs=1e-4 / 60)


def test_an_aircraft_report_lists_only_the_settings_that_applied(tmp_path):
    out = _plan_files(tmp_path, altitude_m=150.0)
    report = json.loads((out / "report.json").read_text())
    assert report["altitude_above_home_m"] == 150.0
    assert None not in report["planner"].values()
    assert "goal_reward" not in report["planner"] and report["planner"]["objective"] == "time"
    text = (out / "report.md").read_text()
    assert "null" not in text.split("## Settings used")[1]
    assert re.search(r"The route is \d+\.\d % (slower|faster) than the straight line", text)
    doc = json.loads((out / "mission.plan").read_text())
    assert doc["mission"]["vehicleType"] == 1
    assert {it["Altitude"] for it in doc["mission"]["items"] if it["command"] == 16} == {150.0}


def test_a_leg_north_in_a_westerly_crabs_into_the_wind_by_the_wind_triangle():
    from windpath.evaluation.timing import time_along_polyline
    from windpath.outputs.legs import route_legs
    from windpath.wind.field import WindField

    wind = WindField.from_speed_direction(np.full((6, 6), 5.0), np.full((6, 6), 90.0), 0.0, 0.0)  # 5 m/s toward the east
    vehicle = Vehicle(airspeed_mps=20.0)
    points = np.array([[2000.0, 0.0], [2000.0, 4000.0]])
    (leg,) = route_legs(points, time_along_polyline(wind, vehicle, points), 20.0, wind, vehicle)
    ground = np.sqrt(20.0**2 - 5.0**2)  # the crosswind costs speed along the track
    assert leg.track_deg == pytest.approx(0.0)
    assert leg.heading_deg == pytest.approx(360.0 - np.degrees(np.arcsin(5.0 / 20.0)))  # 345.5°: nose into the wind
    assert leg.ground_speed_mps == pytest.approx(ground)
    assert leg.time_s == pytest.approx(4000.0 / ground)
    assert leg.energy_wh == pytest.approx(vehicle.cruise_power_w * leg.time_s / 3600.0)


def test_the_comparison_names_the_zone_the_straight_line_crosses(tmp_path):
    mission = standin_mission(shape=(12, 12), objective="time")
    mission = replace(mission, no_fly_names=('"centre square"',))
    out = tmp_path / "out"
    write_plan_outputs(plan_mission(mission), mission, out)
    report = json.loads((out / "report.json").read_text())
    assert report["comparison"].endswith('than the straight line (which crosses no-fly zone "centre square")')
    zones = [f["properties"]["name"] for f in json.loads((out / "path.geojson").read_text())["features"]
             if f["properties"]["role"] == "no-fly"]
    assert zones == ['no-fly zone "centre square"']
