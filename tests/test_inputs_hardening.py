"""Every input file validated at the edge: bad GeoJSON, mission TOML and wind files give one-line
user errors (exit 2 from the command line, nothing written), never a traceback or a warning."""

from __future__ import annotations

import importlib.util
import json
import warnings

import netCDF4
import numpy as np
import pytest
from click.testing import CliRunner

from cf_files import geographic, linear_u, linear_v, times, write, write_grib
from windpath.cli.main import cli
from windpath.errors import DataError, WindpathError
from windpath.inputs.geo import (
    LocalGrid,
    check_plan_size,
    mission_grid,
    plan_memory_bytes,
)
from windpath.inputs.mission import load_mission
from windpath.inputs.nofly import (
    load_no_fly_zones,
    no_fly_mask,
    wrapped_to_180,
    zone_containing,
)
from windpath.inputs.windfile import load_wind
from windpath.inputs.windfile import memory as memory_module
from windpath.inputs.windfile.memory import MachineMemory

GB = 10**9


# ---- helpers ----------------------------------------------------------------------------
def _one_line_error(excinfo) -> str:
    message = str(excinfo.value)
    assert "\n" not in message and message.strip() == message and message
    assert isinstance(excinfo.value, WindpathError)
    return message


def _geojson(tmp_path, doc, name="zones.geojson"):
    path = tmp_path / name
    path.write_text(doc if isinstance(doc, str) else json.dumps(doc))
    return path


def _square(x0, y0, x1, y1):
    return [[[x0, y0], [x1, y0], [x1, y1], [x0, y1], [x0, y0]]]


def _collection(*features):
    return {"type": "FeatureCollection", "features": list(features)}


def _feature(coords, name=None, kind="Polygon"):
    return {
        "type": "Feature",
        "properties": {} if name is None else {"name": name},
        "geometry": {"type": kind, "coordinates": coords},
    }


MISSION = """\
[wind]
file = "wind.nc"
{wind}
[vehicle]
preset = "paper"
{vehicle}
[mission]
start = {{ lat = {start_lat}, lon = {start_lon} }}
goal = {{ lat = -27.9, lon = 153.3 }}
departure = "2026-12-14T06:00:00Z"
{mission}
[planner]
objective = "time"
cell_size_m = {cell}
{planner}
"""


def _mission(tmp_path, wind="", vehicle="", mission="", planner="", start_lat=-27.5, start_lon=152.5, name="m.toml",
             cell="4000.0"):
    if not (tmp_path / "wind.nc").exists():
        write(geographic(extra_dims=[("time", times(4), {})]), tmp_path / "wind.nc")
    path = tmp_path / name
    path.write_text(
        MISSION.format(
            wind=wind, vehicle=vehicle, mission=mission, planner=planner, start_lat=start_lat, start_lon=start_lon,
            cell=cell,
        )
    )
    return path


def _invoke(args):
    """The real command line in-process: (exit code, stdout, stderr)."""
    result = CliRunner().invoke(cli, args)
    return result.exit_code, result.stdout, result.stderr


def _assert_refused(code, err, *fragments):
    assert code == 2, err
    assert err.count("\n") == 1 and err.startswith("windpath: error:"), err
    assert "Traceback" not in err
    for fragment in fragments:
        assert fragment in err, err


# ---- no-fly GeoJSON ---------------------------------------------------------------------
@pytest.mark.parametrize(
    "doc, fragments",
    [
        ({"type": "FeatureCollection", "features": 5}, ['"features" must be a list', "got 5"]),
        (
            _collection({"type": "Feature", "properties": {"name": "Range A"}, "geometry": "abc"}),
            ['"Range A"', '"geometry" must be a GeoJSON geometry object', "'abc'"],
        ),
        (_collection(_feature(_square(0, 0, 1, 1)), _feature([[[0, 0], [1, 1], [2, 2], [0, 0]]])), ["feature 2", "encloses no area"]),
        (_collection(_feature(_square(0, 0, 1e308, 1))), ["feature 1", "longitude 1e+308", "-540 .. 540"]),
        (_collection(_feature(_square(150, 80, 151, 95), name="North")), ['"North"', "latitude 95", "-90 .. 90"]),
        (_collection(_feature([[[0, 0], [1, 0]]])), ["feature 1", "at least 4 positions"]),
        (_collection(_feature([[["a", 0], [1, 0], [1, 1], ["a", 0]]])), ["feature 1", "two finite numbers"]),
        (_collection(_feature(_square(0, 0, 1, 1), kind="Circle")), ["feature 1", "unknown geometry type 'Circle'"]),
        (_collection(5), ["feature 1", "not a GeoJSON Feature"]),
        ([1, 2], ["top level must be a GeoJSON object"]),
    ],
)
def test_malformed_geojson_is_one_line_naming_the_file_and_the_feature(tmp_path, doc, fragments):
    path = _geojson(tmp_path, doc)
    with pytest.raises(DataError) as excinfo:
        load_no_fly_zones(path)
    message = _one_line_error(excinfo)
    assert str(path) in message
    for fragment in fragments:
        assert fragment in message


def test_json_nested_100000_deep_is_a_data_error(tmp_path):
    path = _geojson(tmp_path, "[" * 100_000 + "]" * 100_000)
    with pytest.raises(DataError) as excinfo:
        load_no_fly_zones(path)
    assert "too deeply" in _one_line_error(excinfo)


def test_geometry_collections_nested_deep_are_refused(tmp_path):
    geom = {"type": "Polygon", "coordinates": _square(0, 0, 1, 1)}
    for _ in range(50):
        geom = {"type": "GeometryCollection", "geometries": [geom]}
    path = _geojson(tmp_path, {"type": "Feature", "properties": {}, "geometry": geom})
    with pytest.raises(DataError) as excinfo:
        load_no_fly_zones(path)
    assert "nested more than" in _one_line_error(excinfo)


def test_positions_with_an_altitude_are_read_as_two_dimensional(tmp_path):
    flat = _square(152.5, -27.6, 152.7, -27.4)
    with_alt = [[[x, y, 120.0] for x, y in flat[0]]]
    (zone,) = load_no_fly_zones(_geojson(tmp_path, _collection(_feature(with_alt))))
    assert not zone.geometry.has_z
    assert zone.geometry.area == pytest.approx(0.2 * 0.2)
    # what the map does with a zone: its exterior as (lon, lat) rows
    lon, lat = np.asarray(wrapped_to_180(zone.geometry).exterior.coords).T
    assert lon.min() == pytest.approx(152.5) and lat.max() == pytest.approx(-27.4)


def test_features_are_named_by_name_or_one_based_number_and_control_characters_are_hidden(tmp_path):
    doc = _collection(
        _feature(_square(0, 0, 1, 1), name="Danger\nArea\x07"),
        _feature(_square(2, 0, 3, 1)),
        _feature(_square(4, 0, 5, 1), name="   "),
    )
    zones = load_no_fly_zones(_geojson(tmp_path, doc))
    assert [z.label for z in zones] == ['"Danger?Area?"', "feature 2", "feature 3"]


def test_a_zone_across_the_antimeridian_is_the_short_way_round(tmp_path):
    doc = _collection(_feature([[[170, -10], [-170, -10], [-170, 10], [170, 10], [170, -10]]], name="Dateline"))
    (zone,) = load_no_fly_zones(_geojson(tmp_path, doc))
    assert zone.geometry.area == pytest.approx(20.0 * 20.0)
    drawn = wrapped_to_180(zone.geometry)
    assert len(drawn.geoms) == 2 and drawn.bounds == pytest.approx((-180.0, -10.0, 180.0, 10.0))
    grid = LocalGrid(is_geographic=True, lon0_deg=180.0, lat0_deg=0.0)
    for lon, inside in ((180.0, True), (175.0, True), (-175.0, True), (160.0, False), (0.0, False)):
        x, y = grid.from_lonlat(lon, 0.0)
        assert (zone_containing([zone], grid, float(x), float(y)) == 0) is inside, lon
    # the cells blocked on a grid centred on the antimeridian span the zone's 20 degrees (2226 km)
    mask = no_fly_mask([zone], grid, shape=(5, 61), cell_size_m=50e3, origin_x_m=-1500e3, origin_y_m=-100e3)
    blocked_cols = np.flatnonzero(mask[2])
    assert mask[2, 30] and not mask[2, 0] and not mask[2, 60]
    assert 2226e3 / 50e3 - 1 <= blocked_cols.size <= 2226e3 / 50e3 + 3


@pytest.mark.parametrize(
    "ring",
    [
        [[-180, -90], [180, -90], [180, 90], [-180, 90], [-180, -90]],
        [[0, -90], [359, -90], [359, 90], [0, 90], [0, -90]],
        [[0, -80], [360, -80], [360, 80], [0, 80], [0, -80]],
    ],
)
def test_a_zone_spanning_the_world_blocks_the_mission_in_one_line(tmp_path, ring):
    _geojson(tmp_path, _collection(_feature([ring], name="Everywhere")))
    path = _mission(tmp_path, mission='no_fly = "zones.geojson"')
    with pytest.raises(DataError) as excinfo:
        load_mission(path)
    message = _one_line_error(excinfo)
    assert 'start is inside no-fly zone "Everywhere"' in message and "zones.geojson" in message


def test_the_zone_a_start_lies_in_is_named_with_the_numbering_of_the_file(tmp_path):
    doc = _collection(_feature(_square(140, -20, 141, -19)), _feature(_square(152.4, -27.6, 152.6, -27.4)))
    _geojson(tmp_path, doc)
    with pytest.raises(DataError, match=r"start is inside no-fly zone feature 2 of .*zones.geojson"):
        load_mission(_mission(tmp_path, mission='no_fly = "zones.geojson"'))


# ---- mission TOML -----------------------------------------------------------------------
@pytest.mark.parametrize(
    "table, line, fragments",
    [
        ("wind", "sigma_direction_deg = 720", ["[wind] sigma_direction_deg = 720", "<= 180", "degrees"]),
        ("wind", "sigma_speed_mps = nan", ["[wind] sigma_speed_mps = nan", "m/s"]),
        ("planner", "sigma_omega_deg = 1e308", ["[planner] sigma_omega_deg = 1e+308", "<= 180", "degrees"]),
        ("vehicle", "airspeed_mps = 1e308", ["[vehicle] airspeed_mps = 1e+308", "<= 300", "m/s"]),
        ("cell", "1e-300", ["[planner] cell_size_m = 1e-300", "0.01 <= value", "(m)"]),
        ("planner", "margin_m = inf", ["[planner] margin_m = inf", "(m)"]),
        ("planner", "max_iter = 1e9", ["max_iter must be a whole number"]),
        ("planner", "gamma = 2", ["[planner] gamma = 2", "<= 1"]),
        ("wind", 'u = "u"\nv = "u"', ["u and v both name the variable 'u'"]),
        ("mission", 'name = "a\\u0007b"', ["[mission] name", "U+0007"]),
        ("mission", 'name = "two\\nlines"', ["[mission] name", "U+000A"]),
    ],
)
def test_out_of_range_mission_values_are_refused_before_any_arithmetic(tmp_path, table, line, fragments):
    path = _mission(tmp_path, **{table: line})
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a numpy RuntimeWarning would mean the check came too late
        with pytest.raises(DataError) as excinfo:
            load_mission(path)
    message = _one_line_error(excinfo)
    for fragment in fragments:
        assert fragment in message


@pytest.mark.parametrize(
    "start, fragment",
    [((-27.5, 1e6), "[mission] start.lon = 1e+06"), ((91.0, 152.5), "[mission] start.lat = 91"), ((-95.0, 152.5), "start.lat = -95")],
)
def test_positions_out_of_range_name_the_key_value_range_and_unit(tmp_path, start, fragment):
    path = _mission(tmp_path, start_lat=start[0], start_lon=start[1])
    with pytest.raises(DataError) as excinfo:
        load_mission(path)
    message = _one_line_error(excinfo)
    assert fragment in message and "allowed" in message and "degrees" in message


def test_toml_nested_very_deep_is_a_data_error(tmp_path):
    path = tmp_path / "deep.toml"
    path.write_text("a = " + "[" * 100_000 + "]" * 100_000 + "\n")
    with pytest.raises(DataError) as excinfo:
        load_mission(path)
    assert "too deeply" in _one_line_error(excinfo)


@pytest.mark.parametrize("table, line", [("wind", None), ("mission", "no_fly = \"{long}.geojson\"")])
def test_a_path_component_over_255_characters_is_one_line(tmp_path, table, line):
    long = "z" * 300
    path = _mission(tmp_path, **({table: line.format(long=long)} if line else {}))
    if line is None:
        path.write_text(path.read_text().replace('file = "wind.nc"', f'file = "{long}.nc"'))
    with pytest.raises(DataError) as excinfo:
        load_mission(path)
    assert "over the 255" in _one_line_error(excinfo)


def test_a_wind_file_path_too_long_for_the_system_is_one_line(tmp_path):
    with pytest.raises(DataError) as excinfo:
        load_wind(tmp_path / ("w" * 300 + ".nc"))
    _one_line_error(excinfo)


# ---- wind files -------------------------------------------------------------------------
def test_a_zero_length_time_axis_is_a_data_error(tmp_path):
    ds = geographic(extra_dims=[("time", times(0), {})])
    with pytest.raises(DataError) as excinfo:
        load_wind(write(ds, tmp_path / "w.nc"))
    assert "'time'" in _one_line_error(excinfo) and "zero-length" in str(excinfo.value)


def test_a_zero_length_latitude_axis_is_a_data_error(tmp_path):
    ds = geographic(lat=np.array([]))
    with pytest.raises(DataError) as excinfo:
        load_wind(write(ds, tmp_path / "w.nc"))
    assert "'lat'" in _one_line_error(excinfo)


def test_a_single_latitude_is_a_data_error(tmp_path):
    ds = geographic(lat=np.array([-27.0]))
    with pytest.raises(DataError, match="at least 2"):
        load_wind(write(ds, tmp_path / "w.nc"))


@pytest.mark.skipif(importlib.util.find_spec("cfgrib") is None, reason="cfgrib not installed")
def test_a_truncated_grib_file_is_one_line_with_nothing_logged(tmp_path, capfd):
    path = write_grib(tmp_path / "w.grib2", np.arange(-29.0, -25.9, 0.5), np.arange(151.0, 155.1, 0.5),
                      {"10u": linear_u, "10v": linear_v})
    data = (tmp_path / "w.grib2").read_bytes()
    cut = tmp_path / "cut.grib2"
    cut.write_bytes(data[: len(data) * 2 // 3])
    capfd.readouterr()
    code, out, err = _invoke(["wind", "info", str(cut)])
    captured = capfd.readouterr()
    _assert_refused(code, err, "cut.grib2", "truncated or corrupt")
    assert "Traceback" not in captured.err and captured.err.count("\n") <= 1
    assert load_wind(path).u_name  # the whole file still reads


def _huge_file(path, n=50_000):
    """A 50000 x 50000 float32 lat/lon file whose data were never written (small on disk)."""
    with netCDF4.Dataset(path, "w") as ds:
        ds.createDimension("lat", n)
        ds.createDimension("lon", n)
        lat = ds.createVariable("lat", "f8", ("lat",))
        lat.units = "degrees_north"
        lat[:] = np.linspace(-60.0, 60.0, n)
        lon = ds.createVariable("lon", "f8", ("lon",))
        lon.units = "degrees_east"
        lon[:] = np.linspace(0.0, 120.0, n)
        for name in ("u", "v"):
            var = ds.createVariable(name, "f4", ("lat", "lon"), chunksizes=(1000, 1000))
            var.units = "m s-1"
    return str(path)


def test_wind_info_on_a_50000_squared_file_states_the_estimate_and_the_machine(tmp_path, monkeypatch):
    monkeypatch.setattr(memory_module, "machine_memory", lambda: MachineMemory(available=23 * GB, total=32 * GB))
    code, out, err = _invoke(["wind", "info", _huge_file(tmp_path / "huge.nc")])
    _assert_refused(code, err, "50000 x 50000", "more than the 23 GB", "select a region")
    estimate = float(err.split("needs about ")[1].split(" GB")[0])
    # at least u and v as float64: 2 x 8 bytes a point
    assert estimate >= 2 * 8 * 50_000**2 / GB


def test_wind_info_reports_the_plan_memory_at_the_file_resolution(tmp_path):
    path = write(geographic(extra_dims=[("time", times(2), {})]), tmp_path / "w.nc")
    code, out, err = _invoke(["wind", "info", path, "--json"])
    assert code == 0, err
    plan = json.loads(out)["plan_at_file_resolution"]
    assert plan["shape"] == [7, 9] and plan["bytes"] == plan_memory_bytes((7, 9)) and plan["fits"]
    code, out, _ = _invoke(["wind", "info", path])
    assert "planning at the file's resolution (7 x 9 cells" in out


# ---- the plan's memory ------------------------------------------------------------------
def test_the_plan_estimate_covers_the_stencil_a_built_mdp_holds():
    from windpath.objectives import build_mdp
    from windpath.objectives.time import TimeObjective
    from windpath.vehicle.model import Vehicle
    from windpath.wind.field import WindField

    rows, cols = 30, 40
    wind = WindField(np.ones((rows, cols)), np.zeros((rows, cols)), np.ones((rows, cols)), np.full((rows, cols), 10.0),
                     cell_size_m=1000.0)
    mdp = build_mdp(wind, Vehicle(), (15, 20), TimeObjective(), None)
    held = mdp.transitions.nbytes + mdp.rewards.nbytes
    estimate = plan_memory_bytes((rows, cols), mdp.n_actions)
    assert held < estimate < 1.5 * held
    assert plan_memory_bytes((rows, cols), 40) > 4 * estimate  # the energy objective's 5 airspeeds


def test_check_plan_size_refuses_with_the_estimate_and_the_machine():
    small = MachineMemory(available=23 * GB, total=32 * GB)
    with pytest.raises(DataError) as excinfo:
        check_plan_size((20_000, 20_000), 8, memory=small)
    message = _one_line_error(excinfo)
    assert "a 20000 x 20000 plan (8 actions) needs about" in message
    assert "more than the 23 GB" in message and "larger cell_size_m" in message
    # a 4096 x 4096 plan, refused by the old fixed cap of 4 million cells, fits in 16 GB
    assert check_plan_size((4096, 4096), 8, memory=MachineMemory(16 * GB, 16 * GB)) < 16 * GB


def test_mission_grid_refuses_a_tiny_cell_without_warnings(tmp_path):
    data = load_wind(write(geographic(), tmp_path / "w.nc"))
    grid = LocalGrid.centred_between((152.0, -27.0), (154.0, -28.0))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(DataError) as excinfo:
            mission_grid(data, grid, [(-1e5, 0.0), (1e5, 0.0)], 1e-300, 50e3)
    assert "larger cell_size_m" in _one_line_error(excinfo)


def test_mission_grid_refuses_a_plan_larger_than_memory(tmp_path):
    data = load_wind(write(geographic(), tmp_path / "w.nc"))
    grid = LocalGrid.centred_between((152.0, -27.0), (154.0, -28.0))
    with pytest.raises(DataError) as excinfo:
        mission_grid(data, grid, [(-1e5, 0.0), (1e5, 0.0)], 100.0, 50e3, memory=MachineMemory(GB, 2 * GB))
    message = _one_line_error(excinfo)
    assert "plan (8 actions) needs about" in message and "1.0 GB this machine has" in message


# ---- through the command line ----------------------------------------------------------
@pytest.mark.parametrize(
    "case, fragments",
    [
        ("features", ['"features" must be a list']),
        ("world", ['start is inside no-fly zone "World"']),
        ("sigma_omega", ["sigma_omega_deg = 1e+308"]),
        ("cell", ["cell_size_m = 1e-300"]),
        ("deep", ["too deeply"]),
        ("long", ["over the 255"]),
    ],
)
def test_plan_refuses_bad_inputs_with_exit_2_one_line_and_no_output(tmp_path, case, fragments):
    if case == "features":
        _geojson(tmp_path, {"type": "FeatureCollection", "features": 5})
        path = _mission(tmp_path, mission='no_fly = "zones.geojson"')
    elif case == "world":
        _geojson(tmp_path, _collection(_feature([[[-180, -90], [180, -90], [180, 90], [-180, 90], [-180, -90]]], "World")))
        path = _mission(tmp_path, mission='no_fly = "zones.geojson"')
    elif case == "sigma_omega":
        path = _mission(tmp_path, planner="sigma_omega_deg = 1e308")
    elif case == "cell":
        path = _mission(tmp_path, cell="1e-300")
    elif case == "deep":
        path = tmp_path / "m.toml"
        path.write_text("x = " + "{a = " * 5000 + "1" + "}" * 5000 + "\n")
    else:
        path = _mission(tmp_path, mission=f'no_fly = "{"n" * 256}.geojson"')
    out = tmp_path / "out"
    code, stdout, err = _invoke(["plan", str(path), "--out", str(out), "--quiet"])
    _assert_refused(code, err, *fragments)
    assert not out.exists()


# ---- properties -------------------------------------------------------------------------
hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

PROPERTY = settings(max_examples=150, derandomize=True, deadline=None,
                    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])

_numbers = st.one_of(
    st.integers(min_value=-(10**20), max_value=10**20),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0, -1, 1e-300, 1e308, -1e308, 180.0, 90.0, 91.0, 360.0]),
)
_scalars = st.one_of(_numbers, st.booleans(), st.none(), st.text(max_size=8))
_json = st.recursive(_scalars, lambda inner: st.one_of(st.lists(inner, max_size=4),
                                                       st.dictionaries(st.text(max_size=6), inner, max_size=4)),
                     max_leaves=20)
_position = st.one_of(st.lists(_numbers, min_size=2, max_size=3), _json)
_ring = st.one_of(st.lists(_position, min_size=0, max_size=6),
                  st.lists(st.tuples(st.floats(-200, 200), st.floats(-95, 95)).map(list), min_size=3, max_size=6)
                  .map(lambda r: r + r[:1]))
_geometry = st.one_of(
    st.fixed_dictionaries({"type": st.just("Polygon"), "coordinates": st.lists(_ring, max_size=2)}),
    st.fixed_dictionaries({"type": st.just("MultiPolygon"), "coordinates": st.lists(st.lists(_ring, max_size=2), max_size=2)}),
    st.fixed_dictionaries({"type": st.sampled_from(["Point", "LineString", "GeometryCollection", "Nope"]),
                           "coordinates": _json, "geometries": _json}),
    _json,
)
_feature_doc = st.fixed_dictionaries({
    "type": st.sampled_from(["Feature", "Feature", "Thing"]),
    "properties": st.one_of(st.none(), st.fixed_dictionaries({"name": _scalars})),
    "geometry": st.one_of(st.none(), _geometry),
})
_document = st.one_of(
    st.fixed_dictionaries({"type": st.just("FeatureCollection"), "features": st.one_of(st.lists(_feature_doc, max_size=3), _json)}),
    _feature_doc,
    _geometry,
)


@PROPERTY
@given(doc=_document)
def test_any_geojson_document_loads_or_is_a_one_line_user_error(tmp_path_factory, doc):
    path = tmp_path_factory.mktemp("geo") / "z.geojson"
    path.write_text(json.dumps(doc))
    grid = LocalGrid(is_geographic=True, lon0_deg=153.0, lat0_deg=-27.5)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            zones = load_no_fly_zones(path)
        except WindpathError as exc:
            assert "\n" not in str(exc) and str(path) in str(exc)
            return
        no_fly_mask(zones, grid, shape=(6, 7), cell_size_m=20e3, origin_x_m=-60e3, origin_y_m=-60e3)
        zone_containing(zones, grid, 0.0, 0.0)
        for zone in zones:
            assert not zone.geometry.has_z and zone.geometry.area > 0 and "\n" not in zone.label


_VALID = {
    "wind": {"file": "wind.nc"},
    "vehicle": {"preset": "paper"},
    "mission": {"start": {"lat": -27.5, "lon": 152.5}, "goal": {"lat": -27.9, "lon": 153.3}},
    "planner": {"objective": "time", "cell_size_m": 8000.0},
}
_KEYS = [
    ("wind", k) for k in ("file", "u", "v", "units", "level", "ensemble", "sigma_speed_mps", "sigma_direction_deg")
] + [("vehicle", k) for k in ("preset", "name", "airspeed_mps", "min_turn_radius_m", "cruise_power_w", "battery_wh")] + [
    ("mission", k) for k in ("name", "start", "goal", "no_fly", "departure", "arrival_radius_m")
] + [("planner", k) for k in ("objective", "margin_m", "gamma", "goal_reward", "sigma_omega_deg", "max_wind_mps",
                              "tolerance", "max_iter", "action_model", "cell_size_m")]
_toml_scalars = st.one_of(_numbers, st.booleans(), st.text(max_size=10))
_toml_values = st.recursive(_toml_scalars, lambda inner: st.one_of(
    st.lists(inner, max_size=3), st.dictionaries(st.sampled_from(["lat", "lon", "x_m", "y_m", "q"]), inner, max_size=3)),
    max_leaves=8)


def _toml(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return "nan" if value != value else ("inf" if value > 0 else "-inf") if abs(value) == float("inf") else repr(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, list):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    return "{" + ", ".join(f"{json.dumps(k)} = {_toml(v)}" for k, v in value.items()) + "}"


@PROPERTY
@given(changes=st.lists(st.tuples(st.sampled_from(_KEYS), _toml_values), min_size=1, max_size=3))
def test_any_mission_file_loads_or_is_a_one_line_user_error(tmp_path_factory, changes):
    folder = tmp_path_factory.mktemp("mission")
    write(geographic(), folder / "wind.nc")
    tables = {name: dict(table) for name, table in _VALID.items()}
    for (table, key), value in changes:
        if key == "cell_size_m" and isinstance(value, (int, float)) and not isinstance(value, bool) and 0.01 <= value < 4000:
            value = 4000.0  # keep each example's grid small; the range itself is tested above
        tables[table][key] = value
    text = "\n".join(f"[{name}]\n" + "\n".join(f"{k} = {_toml(v)}" for k, v in t.items()) for name, t in tables.items())
    path = folder / "m.toml"
    path.write_text(text + "\n")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            load_mission(path)
        except WindpathError as exc:
            assert "\n" not in str(exc)
