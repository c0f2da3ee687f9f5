"""Mission files: parsing, the planning grid, and every bad input a user can give."""

from __future__ import annotations

import json
import textwrap

import numpy as np
import pytest
import xarray as xr

from cf_files import geographic, times, write
from windpath.errors import DataError
from windpath.inputs.mission import ALLOWED_KEYS, Mission, PlannerSettings, load_mission
from windpath.vehicle.presets import SMALL_AUV


def _wind(tmp_path, **kw):
    ds = geographic(extra_dims=[("time", times(4), {})], **kw)
    return write(ds, tmp_path / "wind.nc")


def _mission(tmp_path, body: str, name="m.toml"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(body))
    return path


BASE = """\
[wind]
file = "wind.nc"
{wind}
[vehicle]
preset = "paper"
{vehicle}
[mission]
start = {{ lat = -27.5, lon = 152.5 }}
goal = {{ lat = -27.9, lon = 153.3 }}
departure = "2026-12-14T06:00:00Z"
{mission}
[planner]
objective = "time"
cell_size_m = 2000.0
{planner}
"""


def _base(tmp_path, wind="", vehicle="", mission="", planner="", **kw):
    _wind(tmp_path, **kw)
    return _mission(tmp_path, BASE.format(wind=wind, vehicle=vehicle, mission=mission, planner=planner))


def test_a_mission_loads_onto_a_local_grid_with_start_and_goal_cells(tmp_path):
    m = load_mission(_base(tmp_path))
    assert isinstance(m, Mission)
    assert m.is_geographic and m.grid.is_geographic
    assert m.wind.cell_size_m == 2000.0
    assert m.blocked.shape == m.wind.shape and not m.blocked.any()
    # The start lies exactly on its cell centre; the goal within half a cell of its centre.
    np.testing.assert_allclose(m.wind.cell_centre_m(m.start_cell), m.start_xy_m, atol=1e-6)
    assert np.all(np.abs(m.wind.cell_centre_m(m.goal_cell) - np.array(m.goal_xy_m)) <= 1000.0 + 1e-6)
    assert m.start_lonlat == pytest.approx((152.5, -27.5))
    lon, lat = m.cell_lonlat(np.array([m.goal_cell]))
    assert abs(lon[0] - 153.3) < 0.02 and abs(lat[0] + 27.9) < 0.02
    assert m.wind_time_used == "2026-12-14T06:00:00Z" and m.departure == "2026-12-14T06:00:00Z"
    assert m.wind_source.u_name == "u" and m.wind_source.n_times == 4
    assert m.vehicle.airspeed_mps == 20.0 and m.planner.objective == "time"
    assert np.all(np.isfinite(m.wind.u_mps)) and np.all(np.isfinite(m.wind.sigma_speed_mps))


def test_toml_datetimes_and_relative_paths_work_from_another_directory(tmp_path, monkeypatch):
    (tmp_path / "sub").mkdir()
    _wind(tmp_path / "sub")
    text = BASE.format(wind="", vehicle="", mission="", planner="").replace(
        '"2026-12-14T06:00:00Z"', "2026-12-14T12:00:00Z"
    )
    _mission(tmp_path / "sub", text)
    monkeypatch.chdir(tmp_path)
    m = load_mission("sub/m.toml")
    assert m.wind_time_used == "2026-12-14T12:00:00Z"


def test_sigma_values_from_the_mission_fill_every_cell(tmp_path):
    m = load_mission(_base(tmp_path, wind="sigma_speed_mps = 1.5\nsigma_direction_deg = 10"))
    np.testing.assert_array_equal(m.wind.sigma_speed_mps, 1.5)
    np.testing.assert_array_equal(m.wind.sigma_direction_deg, 10.0)
    assert m.wind_source.sigma_speed == "mission"


def test_sigma_variable_and_value_for_one_quantity_is_an_error(tmp_path):
    with pytest.raises(DataError, match="both sigma_speed"):
        load_mission(_base(tmp_path, wind='sigma_speed = "su"\nsigma_speed_mps = 1.0'))


def test_vehicle_preset_with_an_override(tmp_path):
    path = _base(tmp_path).read_text().replace('preset = "paper"', 'preset = "small-auv"\nbattery_wh = 500.0')
    m = load_mission(_mission(tmp_path, path))
    assert m.vehicle.airspeed_mps == SMALL_AUV.airspeed_mps and m.vehicle.battery_wh == 500.0


def test_vehicle_from_numbers_alone(tmp_path):
    text = _base(tmp_path).read_text().replace('preset = "paper"', "airspeed_mps = 15.0\ncruise_power_w = 120.0")
    m = load_mission(_mission(tmp_path, text))
    assert m.vehicle.airspeed_mps == 15.0 and m.vehicle.cruise_power_w == 120.0


def test_unknown_preset_lists_the_known_ones(tmp_path):
    text = _base(tmp_path).read_text().replace('preset = "paper"', 'preset = "concorde"')
    with pytest.raises(DataError, match="concorde.*small-auv"):
        load_mission(_mission(tmp_path, text))


@pytest.mark.parametrize("table", ["wind", "vehicle", "mission", "planner"])
def test_an_unknown_key_names_the_key_and_the_allowed_ones(tmp_path, table):
    kwargs = {table: 'colour = "blue"'}
    with pytest.raises(
        DataError, match=rf"unknown key 'colour' in \[{table}\]; allowed keys: {ALLOWED_KEYS[table][0]}"
    ):
        load_mission(_base(tmp_path, **kwargs))


def test_an_unknown_table_is_an_error(tmp_path):
    path = _base(tmp_path)
    path.write_text(path.read_text() + "\n[weather]\nsunny = true\n")
    with pytest.raises(DataError, match="unknown key 'weather'"):
        load_mission(path)


def test_malformed_toml_names_the_line(tmp_path):
    path = _mission(tmp_path, '[wind]\nfile = "wind.nc"\n[vehicle\npreset = "paper"\n')
    with pytest.raises(DataError, match="not valid TOML.*line 3"):
        load_mission(path)


def test_missing_mission_file_names_the_path(tmp_path):
    with pytest.raises(DataError, match="not found: .*absent.toml"):
        load_mission(tmp_path / "absent.toml")


def test_missing_wind_file_names_the_path(tmp_path):
    path = _mission(tmp_path, BASE.format(wind="", vehicle="", mission="", planner=""))
    with pytest.raises(DataError, match="wind file not found: .*wind.nc"):
        load_mission(path)


@pytest.mark.parametrize(
    "which, point", [("start", "{ lat = -20.0, lon = 152.5 }"), ("goal", "{ lat = -27.9, lon = 160.0 }")]
)
def test_start_or_goal_outside_the_data_is_named(tmp_path, which, point):
    text = _base(tmp_path).read_text()
    line = [row for row in text.splitlines() if row.startswith(which)][0]
    with pytest.raises(DataError, match=rf"{which} .* is outside the wind data"):
        load_mission(_mission(tmp_path, text.replace(line, f"{which} = {point}")))


def test_start_equal_to_goal_says_there_is_nothing_to_plan(tmp_path):
    text = _base(tmp_path).read_text().replace("goal = { lat = -27.9, lon = 153.3 }", "goal = { lat = -27.5, lon = 152.5 }")
    with pytest.raises(DataError, match=r"^\[mission\] start and goal are the same point: there is nothing to plan$"):
        load_mission(_mission(tmp_path, text))


def test_a_vehicle_without_preset_or_airspeed_says_so_once(tmp_path):
    text = _base(tmp_path).read_text().replace('preset = "paper"', 'name = "mine"')
    with pytest.raises(DataError, match=r'^\[vehicle\] needs preset = "\.\.\." or airspeed_mps$'):
        load_mission(_mission(tmp_path, text))


def test_departure_outside_the_file_times_is_a_data_error(tmp_path):
    text = _base(tmp_path).read_text().replace("2026-12-14T06:00:00Z", "2027-01-01T00:00:00Z")
    with pytest.raises(DataError, match="outside the file's times"):
        load_mission(_mission(tmp_path, text))


def _zones(tmp_path, x0, y0, x1, y1):
    poly = {"type": "Polygon", "coordinates": [[[x0, y0], [x1, y0], [x1, y1], [x0, y1], [x0, y0]]]}
    (tmp_path / "zones.geojson").write_text(
        json.dumps({"type": "FeatureCollection", "features": [{"type": "Feature", "properties": {}, "geometry": poly}]})
    )


def test_no_fly_zone_cells_are_blocked_and_kept_as_lonlat_polygons(tmp_path):
    _zones(tmp_path, 152.8, -27.8, 152.9, -27.6)
    m = load_mission(_base(tmp_path, mission='no_fly = "zones.geojson"'))
    assert m.blocked_no_fly.any() and np.array_equal(m.blocked, m.blocked_no_fly)
    assert len(m.no_fly) == 1 and m.no_fly[0].bounds == pytest.approx((152.8, -27.8, 152.9, -27.6))
    rows, cols = np.nonzero(m.blocked_no_fly)
    lon, lat = m.cell_lonlat(np.stack([rows, cols], axis=1))
    # Every blocked cell centre is within half a cell diagonal (≈ 1.5 km) of the zone.
    assert np.all((lon > 152.8 - 0.016) & (lon < 152.9 + 0.016) & (lat > -27.8 - 0.014) & (lat < -27.6 + 0.014))


@pytest.mark.parametrize("which", ["start", "goal"])
def test_start_or_goal_inside_a_no_fly_zone_is_named(tmp_path, which):
    lon, lat = (152.5, -27.5) if which == "start" else (153.3, -27.9)
    _zones(tmp_path, lon - 0.05, lat - 0.05, lon + 0.05, lat + 0.05)
    with pytest.raises(DataError, match=rf"{which} is inside no-fly zone feature 1 of .*zones.geojson"):
        load_mission(_base(tmp_path, mission='no_fly = "zones.geojson"'))


def test_a_no_fly_file_without_polygons_is_a_data_error(tmp_path):
    (tmp_path / "zones.geojson").write_text(json.dumps({"type": "Point", "coordinates": [153, -27]}))
    with pytest.raises(DataError, match="no Polygon"):
        load_mission(_base(tmp_path, mission='no_fly = "zones.geojson"'))


@pytest.mark.parametrize("which", ["start", "goal"])
def test_start_or_goal_on_a_nan_cell_is_named(tmp_path, which):
    lat_i, lon_i = (3, 3) if which == "start" else (2, 5)  # grid lat -29..-26, lon 151..155 step 0.5

    def u_func(la, lo, lat_i=lat_i, lon_i=lon_i):
        u = 1.0 + 0 * la
        u[lat_i, lon_i] = np.nan
        return u

    _wind(tmp_path, u_func=u_func)
    text = BASE.format(wind="", vehicle="", mission="", planner="")
    text = text.replace("lat = -27.5, lon = 152.5", "lat = -27.5, lon = 152.5").replace(
        "lat = -27.9, lon = 153.3", "lat = -28.0, lon = 153.5"
    )
    with pytest.raises(DataError, match=rf"{which} lies on cell .* no wind/current data"):
        load_mission(_mission(tmp_path, text))


def test_planner_settings_are_validated(tmp_path):
    text = _base(tmp_path).read_text().replace('objective = "time"', 'objective = "fast"')
    with pytest.raises(DataError, match=r"\[planner\].*objective"):
        load_mission(_mission(tmp_path, text))
    assert PlannerSettings(objective="paper").discount == 0.95
    assert PlannerSettings(objective="energy").discount == 1.0
    assert PlannerSettings(objective="paper", gamma=0.9).paper_objective().discount == 0.9


def test_a_projected_mission_uses_x_and_y_metres(tmp_path):
    x = np.arange(0.0, 40001.0, 2000.0)
    y = np.arange(0.0, 30001.0, 2000.0)
    ds = xr.Dataset(
        {
            "u": (("y", "x"), np.full((y.size, x.size), 3.0), {"units": "m/s"}),
            "v": (("y", "x"), np.zeros((y.size, x.size)), {"units": "m/s"}),
        },
        coords={
            "x": ("x", x, {"standard_name": "projection_x_coordinate", "units": "m"}),
            "y": ("y", y, {"standard_name": "projection_y_coordinate", "units": "m"}),
        },
    )
    write(ds, tmp_path / "wind.nc")
    text = BASE.format(wind="", vehicle="", mission="", planner="margin_m = 4000.0")
    text = text.replace("lat = -27.5, lon = 152.5", "x_m = 5000.0, y_m = 5000.0").replace(
        "lat = -27.9, lon = 153.3", "x_m = 30000.0, y_m = 20000.0"
    )
    text = text.replace('departure = "2026-12-14T06:00:00Z"\n', "")
    m = load_mission(_mission(tmp_path, text))
    assert not m.is_geographic and m.start_lonlat is None
    np.testing.assert_allclose(m.wind.cell_centre_m(m.start_cell), (5000.0, 5000.0))
    np.testing.assert_allclose(m.wind.u_mps, 3.0)
    assert m.wind.origin_x_m == pytest.approx(1000.0) and m.wind.origin_y_m == pytest.approx(1000.0)
    with pytest.raises(DataError, match="lat/lon|projected grid with no named CRS"):
        load_mission(
            _mission(
                tmp_path,
                text.replace("x_m = 5000.0, y_m = 5000.0", "lat = 1.0, lon = 1.0").replace(
                    "x_m = 30000.0, y_m = 20000.0", "lat = 1.1, lon = 1.1"
                ),
            )
        )


def test_a_mission_across_the_antimeridian_reads_only_its_region_of_a_global_file(tmp_path):
    lon = np.arange(0.0, 359.9, 1.0)
    lat = np.arange(-40.0, 0.1, 1.0)
    ds = geographic(lat=lat, lon=lon, lon_values=lon, u_func=lambda la, lo: 5.0 + 0 * la, v_func=lambda la, lo: 0 * la)
    write(ds, tmp_path / "wind.nc")
    text = BASE.format(wind="", vehicle="", mission="", planner="").replace('departure = "2026-12-14T06:00:00Z"\n', "")
    text = text.replace("lat = -27.5, lon = 152.5", "lat = -17.0, lon = 179.5").replace(
        "lat = -27.9, lon = 153.3", "lat = -18.0, lon = -179.0"
    )
    text = text.replace("cell_size_m = 2000.0", "cell_size_m = 5000.0")
    m = load_mission(_mission(tmp_path, text))
    assert not m.blocked.any()
    assert m.wind_source.read_shape[1] < 20  # a few degrees of longitude, not 360
    assert m.wind_source.read_extent[0] < 180.0 < m.wind_source.read_extent[1]
    # Goal east of start across the date line: its x is ~160 km east.
    assert 150e3 < m.goal_xy_m[0] - m.start_xy_m[0] < 170e3
    np.testing.assert_allclose(m.wind.speed_mps, 5.0)


def test_aircraft_presets_are_known_to_missions(tmp_path):
    text = _base(tmp_path).read_text().replace('preset = "paper"', 'preset = "skywalker-x8"')
    assert load_mission(_mission(tmp_path, text)).vehicle.name == "skywalker-x8"


def test_metric_positions_on_a_geographic_file_are_refused(tmp_path):
    text = _base(tmp_path).read_text()
    text = text.replace("lat = -27.5, lon = 152.5", "x_m = 0.0, y_m = 0.0").replace(
        "lat = -27.9, lon = 153.3", "x_m = 9000.0, y_m = 0.0"
    )
    with pytest.raises(DataError, match="latitude/longitude grid: give start and goal as"):
        load_mission(_mission(tmp_path, text))


def test_a_point_with_other_keys_lists_the_allowed_ones(tmp_path):
    text = _base(tmp_path).read_text().replace("lat = -27.5, lon = 152.5", "lat = -27.5, lon = 152.5, alt = 100")
    with pytest.raises(DataError, match="allowed: lat and lon, or x_m and y_m"):
        load_mission(_mission(tmp_path, text))


def test_a_binary_mission_file_is_a_data_error_naming_it(tmp_path):
    path = tmp_path / "binary.toml"
    path.write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(DataError, match="binary.toml"):
        load_mission(path)


def test_the_mission_is_named_after_its_file_unless_named(tmp_path):
    assert load_mission(_base(tmp_path)).name == "m"
    assert load_mission(_base(tmp_path, mission='name = "ferry"')).name == "ferry"
