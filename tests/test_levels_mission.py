"""``windpath plan`` over a file's levels: a 3-D route, altitude-carrying mission files read back by
pymavlink, json and xml, the profile in report.json; a glider on the depth-averaged current."""

import json
import xml.etree.ElementTree as ET

import numpy as np
import pytest
import xarray as xr

from windpath.cli.main import main
from windpath.errors import DataError
from windpath.inputs.levels import depth_averaged_current, isa_altitude_m, level_altitudes, load_level_winds
from windpath.inputs.mission import load_mission
from windpath.vehicle.power import STANDARD_GRAVITY_MPS2
from windpath.workflows.levels import mission_level_problem

LAT = np.arange(-28.5, -26.49, 0.25)
LON = np.arange(151.0, 154.01, 0.25)
LEVELS_HPA = np.array([1000.0, 850.0, 700.0])


def _pressure_file(tmp_path, u_by_level, geopotential_m=None, omega=None, name="wind.nc"):
    shape = (len(LEVELS_HPA), LAT.size, LON.size)
    u = np.broadcast_to(np.asarray(u_by_level, float)[:, None, None], shape).copy()
    data = {"u": (("level", "lat", "lon"), u, {"units": "m s-1"}),
            "v": (("level", "lat", "lon"), np.zeros(shape), {"units": "m s-1"})}
    if geopotential_m is not None:
        z = np.broadcast_to(np.asarray(geopotential_m, float)[:, None, None] * STANDARD_GRAVITY_MPS2, shape).copy()
        data["z"] = (("level", "lat", "lon"), z, {"units": "m2 s-2", "standard_name": "geopotential"})
    if omega is not None:
        data["omega"] = (("level", "lat", "lon"), np.full(shape, float(omega)), {"units": "Pa s-1"})
    ds = xr.Dataset(data, coords={
        "level": ("level", LEVELS_HPA, {"units": "hPa", "standard_name": "air_pressure"}),
        "lat": ("lat", LAT, {"units": "degrees_north"}), "lon": ("lon", LON, {"units": "degrees_east"}),
    })
    path = tmp_path / name
    ds.to_netcdf(path)
    return path


def _mission(tmp_path, wind_file, mission_extra="altitude_min_m = 0.0\naltitude_max_m = 2000.0\n", objective="time"):
    path = tmp_path / "m.toml"
    path.write_text(
        f'[wind]\nfile = "{wind_file.name}"\nsigma_speed_mps = 0.5\n\n[vehicle]\npreset = "paper"\n\n'
        f"[mission]\nstart = {{ lat = -27.5, lon = 152.0 }}\ngoal = {{ lat = -27.5, lon = 153.0 }}\n{mission_extra}\n"
        f'[planner]\nobjective = "{objective}"\ncell_size_m = 5000.0\n'
    )
    return path


def test_plan_over_pressure_levels_climbs_into_the_tailwind_and_writes_altitudes(tmp_path, capsys):
    pymavlink = pytest.importorskip("pymavlink.mavwp")
    # still air at 1000 hPa, 10 m/s tailwind at 850 hPa, 700 hPa outside the altitude range (ISA 3012 m)
    wind = _pressure_file(tmp_path, [0.0, 10.0, -30.0])
    out = tmp_path / "out"
    assert main(["plan", str(_mission(tmp_path, wind)), "--out", str(out)]) == 0
    assert "2 levels" in capsys.readouterr().out
    report = json.loads((out / "report.json").read_text())
    isa = isa_altitude_m(LEVELS_HPA[:2] * 100.0)
    assert report["levels"]["altitude_source"] == "ISA"
    assert report["levels"]["altitudes_m"] == pytest.approx(isa.tolist())
    assert report["level_changes"] == 1
    profile = report["altitude_profile"]
    assert profile[0]["altitude_m"] == pytest.approx(isa[0]) and profile[-1]["altitude_m"] == pytest.approx(isa[1])
    # climbing pays: ~100 km saves 1/20 − 1/30 s/m against a climb of (1457 − 111) m / 5 m/s
    assert report["expected_cost"] <= report["best_single_level_expected_cost"] + 1e-6
    assert report["single_level_expected_cost"]["0"] > report["expected_cost"]
    # .waypoints: pymavlink reads every waypoint with its altitude, relative to home (frame 3), the
    # planned home at mean sea level: the numbers are the levels' altitudes above mean sea level
    loader = pymavlink.MAVWPLoader()
    loader.load(str(out / "mission.waypoints"))
    wps = [loader.wp(k) for k in range(1, loader.count()) if loader.wp(k).command == 16]
    alts = [p["altitude_m"] for p in profile]
    assert [wp.z for wp in wps] == pytest.approx(alts)
    assert {wp.frame for wp in wps} == {3}
    plan = json.loads((out / "mission.plan").read_text())
    items = [i for i in plan["mission"]["items"] if i["command"] == 16]
    assert [i["params"][6] for i in items] == pytest.approx(alts)
    assert plan["mission"]["plannedHomePosition"][2] == 0.0
    line = json.loads((out / "path.geojson").read_text())["features"][0]["geometry"]["coordinates"]
    assert [c[2] for c in line] == pytest.approx(alts)
    ns = {"k": "http://www.opengis.net/kml/2.2"}
    kml = ET.parse(out / "path.kml").getroot()
    ls = kml.find(".//k:LineString", ns)
    assert [float(t.split(",")[2]) for t in ls.find("k:coordinates", ns).text.split()] == pytest.approx(alts)
    gpx = ET.parse(out / "path.gpx").getroot()
    assert len(list(gpx.iter("{http://www.topografix.com/GPX/1/1}rtept"))) == len(alts)
    assert (out / "profile.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_geopotential_in_the_file_gives_the_levels_their_altitude(tmp_path):
    wind = _pressure_file(tmp_path, [0.0, 10.0, 0.0], geopotential_m=[150.0, 1500.0, 3100.0])
    mission = load_mission(_mission(tmp_path, wind, "altitude_min_m = 100.0\naltitude_max_m = 3200.0\n"))
    problem = mission_level_problem(mission)
    assert problem.levels.altitude_source == "geopotential"
    assert problem.levels.altitudes_m == pytest.approx([150.0, 1500.0, 3100.0])


def test_omega_on_pressure_levels_becomes_vertical_air_by_the_isa_density(tmp_path):
    wind = _pressure_file(tmp_path, [0.0, 0.0, 0.0], omega=-1.0)  # ω < 0: rising air
    problem = mission_level_problem(load_mission(_mission(tmp_path, wind)))
    rho = 1.225 * (1 - 0.0065 * isa_altitude_m(100000.0) / 288.15) ** 4.2559  # ISA density at 1000 hPa
    assert problem.levels.vertical_mps[0] == pytest.approx(1.0 / (rho * STANDARD_GRAVITY_MPS2), rel=1e-3)


def test_an_altitude_range_with_no_level_is_refused_naming_the_levels(tmp_path):
    wind = _pressure_file(tmp_path, [0.0, 0.0, 0.0])
    mission = load_mission(_mission(tmp_path, wind, "altitude_min_m = 5000.0\naltitude_max_m = 6000.0\n"))
    with pytest.raises(DataError, match="no level of the file lies between .* levels are at 111, 1457, 3012 m"):
        mission_level_problem(mission)


def test_plan_over_an_empty_altitude_range_exits_2_with_one_line(tmp_path, capsys):
    wind = _pressure_file(tmp_path, [0.0, 0.0, 0.0])
    path = _mission(tmp_path, wind, "altitude_min_m = 5000.0\naltitude_max_m = 6000.0\n")
    assert main(["plan", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "altitude_min_m" in err
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())


def test_dive_depth_and_an_altitude_range_together_are_refused(tmp_path):
    wind = _pressure_file(tmp_path, [0.0, 0.0, 0.0])
    with pytest.raises(DataError, match="exclude each other"):
        load_mission(_mission(tmp_path, wind, "altitude_max_m = 2000.0\ndive_depth_m = 100.0\n"))


def test_an_arrival_radius_over_levels_is_refused_and_a_plan_over_levels_flies_to_the_point(tmp_path):
    wind = _pressure_file(tmp_path, [0.0, 0.0, 0.0])
    with pytest.raises(DataError, match="arrival_radius_m is not taken by a plan over levels"):
        load_mission(_mission(tmp_path, wind, "altitude_min_m = 0.0\naltitude_max_m = 2000.0\narrival_radius_m = 500.0\n"))
    assert load_mission(_mission(tmp_path, wind)).arrival_radius_m == 0.0


def test_an_altitude_range_upside_down_is_refused_when_the_mission_loads(tmp_path):
    wind = _pressure_file(tmp_path, [0.0, 0.0, 0.0])
    with pytest.raises(DataError, match="altitude_min_m .* is above altitude_max_m"):
        load_mission(_mission(tmp_path, wind, "altitude_min_m = 3000.0\naltitude_max_m = 2000.0\n"))


def test_a_mission_without_altitude_keys_plans_at_one_level(tmp_path):
    wind = _pressure_file(tmp_path, [0.0, 0.0, 0.0])
    assert not load_mission(_mission(tmp_path, wind, "")).levels.over_levels


def _current_file(tmp_path, depths, u_by_depth, floor_lon=None):
    shape = (len(depths), LAT.size, LON.size)
    u = np.broadcast_to(np.asarray(u_by_depth, float)[:, None, None], shape).copy()
    if floor_lon is not None:  # east of floor_lon the sea is shallower than the deepest level
        u[-1][:, LON > floor_lon] = np.nan
    ds = xr.Dataset(
        {"uo": (("depth", "lat", "lon"), u, {"units": "m s-1", "standard_name": "eastward_sea_water_velocity"}),
         "vo": (("depth", "lat", "lon"), np.zeros(shape), {"units": "m s-1", "standard_name": "northward_sea_water_velocity"})},
        coords={"depth": ("depth", np.asarray(depths, float), {"units": "m", "positive": "down"}),
                "lat": ("lat", LAT, {"units": "degrees_north"}), "lon": ("lon", LON, {"units": "degrees_east"})},
    )
    path = tmp_path / "current.nc"
    ds.to_netcdf(path)
    return path


def test_depth_average_is_trapezoidal_and_stops_at_the_sea_floor(tmp_path):
    current = _current_file(tmp_path, [0.0, 50.0, 100.0, 200.0], [0.4, 0.2, 0.1, -0.3], floor_lon=152.6)
    mission = load_mission(_mission(tmp_path, current, "dive_depth_m = 100.0\n"))
    levels = load_level_winds(mission, None, None)
    field, land, depth_range = depth_averaged_current(levels, 100.0)
    # ∫0..100 u dz / 100 = (50·(0.4 + 0.2)/2 + 50·(0.2 + 0.1)/2) / 100 = 0.225
    assert depth_range == (0.0, 100.0)
    # (the local frame turns east by a few arc-seconds off the centre: compare speeds)
    assert np.allclose(np.hypot(field.u_mps, field.v_mps)[~land], 0.225, rtol=1e-6)
    deep, _, _ = depth_averaged_current(levels, 200.0)
    # to 200 m: + 100·(0.1 − 0.3)/2 → (15 + 7.5 − 10) / 200 = 0.0625 where the sea is 200 m deep;
    # where the floor is shallower (no data at 200 m) the mean stops at 100 m: 0.225
    west = mission.wind.cell_of(*mission.start_xy_m)
    assert np.hypot(deep.u_mps, deep.v_mps)[west] == pytest.approx(0.0625, rel=1e-6)
    assert np.any(np.isclose(np.hypot(deep.u_mps, deep.v_mps), 0.225, rtol=1e-6))


def test_a_glider_mission_with_dive_depth_plans_on_the_depth_mean_and_reports_the_range(tmp_path):
    current = _current_file(tmp_path, [0.0, 50.0, 100.0, 200.0], [0.4, 0.2, 0.1, -0.3])
    path = tmp_path / "g.toml"
    path.write_text(
        f'[wind]\nfile = "{current.name}"\n\n[vehicle]\npreset = "slocum-glider"\n\n'
        "[mission]\nstart = { lat = -27.5, lon = 152.0 }\ngoal = { lat = -27.5, lon = 152.3 }\ndive_depth_m = 100.0\n\n"
        '[planner]\nobjective = "time"\ncell_size_m = 3000.0\n'
    )
    out = tmp_path / "out"
    assert main(["plan", str(path), "--out", str(out), "--quiet"]) == 0
    report = json.loads((out / "report.json").read_text())
    assert report["wind_source"]["depth_average_m"] == [0.0, 100.0]
    # 0.35 m/s through the water + 0.225 m/s mean current eastward
    distance = report["straight_line_distance_m"]
    assert report["straight_line_time_s"] == pytest.approx(distance / (0.35 + 0.225), rel=2e-3)


def _level_dataset(level_name, values, attrs):
    shape = (len(values), LAT.size, LON.size)
    return xr.Dataset(
        {"u": (("lev", "lat", "lon"), np.zeros(shape), {"units": "m s-1"}),
         "v": (("lev", "lat", "lon"), np.zeros(shape), {"units": "m s-1"})},
        coords={"lev": ("lev", np.asarray(values, float), attrs),
                "lat": ("lat", LAT, {"units": "degrees_north"}), "lon": ("lon", LON, {"units": "degrees_east"})},
    ).rename({"lev": level_name})


@pytest.mark.parametrize(
    "name, values, attrs, kind, altitudes",
    [
        ("height", [0.1, 0.5, 1.0], {"units": "km", "positive": "up"}, "height", [100.0, 500.0, 1000.0]),
        ("depth", [0.0, 50.0, 200.0], {"units": "m", "positive": "down"}, "depth", [0.0, -50.0, -200.0]),
        ("plev", [100000.0, 85000.0], {"units": "Pa", "axis": "Z"}, "pressure", isa_altitude_m([100000.0, 85000.0]).tolist()),
    ],
)
def test_levels_become_altitudes_by_their_units(name, values, attrs, kind, altitudes):
    _, _, found_kind, _, found, _ = level_altitudes(_level_dataset(name, values, attrs), "u")
    assert found_kind == kind and found == pytest.approx(altitudes)


def test_heading_in_state_plans_the_levels_with_turns_limited_and_reports_them(tmp_path):
    from windpath.outputs.level_files import level_plan_report
    from windpath.workflows.mission import plan_as_asked

    wind = _pressure_file(tmp_path, [0.0, 10.0, -30.0])
    path = _mission(tmp_path, wind)
    path.write_text(path.read_text() + "heading_in_state = true\nmax_turn_deg = 45.0\n")
    mission = load_mission(path)
    plan = plan_as_asked(mission).plan
    plain = plan_as_asked(load_mission(_mission(tmp_path, wind))).plan
    assert plan.heading_solution is not None and plain.heading_solution is None
    turns = np.abs((np.diff(plan.path.headings) + 4) % 8 - 4)
    assert plan.reached and turns.max(initial=0) <= 1 and plan.route.level_changes == 1  # it climbs as before
    # the free start heading points east along the route: the turn limit and cost (none for time) change nothing
    assert plan.expected_cost == pytest.approx(plain.expected_cost, rel=1e-6)
    report = level_plan_report(plan, mission)
    assert report["heading_in_state"]["max_turn_deg"] == 45.0 and report["solver"]["method"] == "heading_level_value_iteration"
    assert level_plan_report(plain, mission)["heading_in_state"] is None


@pytest.mark.parametrize("levels, planner, message", [
    ("", "", r"heading_in_state plans over the wind's levels: set \[mission\] altitude_min_m"),
    ("altitude_max_m = 2000.0\n", "max_turn_deg = 30.0\n", r"max_turn_deg = 30 is out of range"),
    ("altitude_max_m = 2000.0\n", 'objective = "paper"\n', r'heading_in_state takes the "time" or "energy"'),
])
def test_heading_in_state_needs_levels_a_cost_objective_and_a_turn_limit_in_range(tmp_path, levels, planner, message):
    wind = _pressure_file(tmp_path, [0.0, 10.0, -30.0])
    path = _mission(tmp_path, wind, levels)
    text = path.read_text().replace('objective = "time"\n', "")
    path.write_text(text + "heading_in_state = true\n" + (planner or 'objective = "time"\n'))
    with pytest.raises(DataError, match=message):
        load_mission(path)
