"""Wind and current files laid out as real products publish them: THREDDS/NCEP names and Pa
levels, projected grids with auxiliary lat/lon and a spherical earth, curvilinear ocean grids,
climatologies with a month dimension, GRIB with u and v on different levels."""

from __future__ import annotations

import importlib.util
import json
import textwrap

import numpy as np
import pyproj
import pytest
import xarray as xr
from click.testing import CliRunner

from cf_files import geographic, linear_u, linear_v, projected, times, write, write_grib_levels
from windpath.cli.main import cli
from windpath.errors import DataError
from windpath.inputs.geo import LocalGrid, resample_wind
from windpath.inputs.mission import load_mission
from windpath.inputs.windfile import load_wind
from windpath.inputs.windfile.levels import level_axis, match_level
from windpath.workflows.mission import plan_mission

needs_grib = pytest.mark.skipif(importlib.util.find_spec("cfgrib") is None, reason="cfgrib not installed")

LAT = np.arange(-29.0, -25.99, 0.5)
LON = np.arange(151.0, 155.01, 0.5)


def _thredds(tmp_path, pressure_pa=(1000.0, 5000.0, 85000.0, 100000.0)):
    """A GFS subset as a THREDDS server writes it: winds on isobaric levels (Pa), at heights
    above ground and at the tropopause, named u-/v-component_of_wind_*, with GRIB abbreviations."""
    la, lo = np.meshgrid(LAT, LON, indexing="ij")
    p = np.asarray(pressure_pa)
    h = np.array([10.0, 80.0, 100.0])
    base_u, base_v = linear_u(la, lo), linear_v(la, lo)
    coords = {
        "time": ("time", times(2), {}),
        "isobaric": ("isobaric", p, {"units": "Pa", "positive": "down", "long_name": "Isobaric surface"}),
        "height_above_ground1": ("height_above_ground1", h, {"units": "m", "positive": "up"}),
        "altitude_above_msl": ("altitude_above_msl", [1829.0, 2743.0], {"units": "m", "positive": "up"}),
        "sigma": ("sigma", [0.995], {"positive": "down"}),
        "lat": ("lat", LAT, {"units": "degrees_north"}),
        "lon": ("lon", LON, {"units": "degrees_east"}),
    }

    def var(base, offsets, dim, abbreviation):
        values = base[None, None] + np.asarray(offsets)[None, :, None, None] + np.zeros((2, 1, 1, 1))
        return (("time", dim, "lat", "lon"), values, {"units": "m/s", "abbreviation": abbreviation})

    ds = xr.Dataset(
        {
            # listed first, as a server may: none of these is the default
            "u-component_of_wind_altitude_above_msl": var(base_u, [50.0, 60.0], "altitude_above_msl", "UGRD"),
            "v-component_of_wind_altitude_above_msl": var(base_v, [50.0, 60.0], "altitude_above_msl", "VGRD"),
            "u-component_of_wind_sigma": var(base_u, [70.0], "sigma", "UGRD"),
            "v-component_of_wind_sigma": var(base_v, [70.0], "sigma", "VGRD"),
            "u-component_of_wind_isobaric": var(base_u, p / 10000.0, "isobaric", "UGRD"),
            "v-component_of_wind_isobaric": var(base_v, -p / 10000.0, "isobaric", "VGRD"),
            "u-component_of_wind_height_above_ground": var(base_u, h / 100.0, "height_above_ground1", "UGRD"),
            "v-component_of_wind_height_above_ground": var(base_v, -h / 100.0, "height_above_ground1", "VGRD"),
            "u-component_of_wind_tropopause": (("time", "lat", "lon"), 30.0 + np.zeros((2, *la.shape)),
                                               {"units": "m/s", "abbreviation": "UGRD"}),
            "v-component_of_wind_tropopause": (("time", "lat", "lon"), np.zeros((2, *la.shape)),
                                               {"units": "m/s", "abbreviation": "VGRD"}),
        },
        coords=coords,
    )
    return write(ds, tmp_path / "gfs.nc"), la, lo


# ---- names and levels ----------------------------------------------------------------------
def test_thredds_names_default_to_the_10_m_wind_above_ground(tmp_path):
    path, la, lo = _thredds(tmp_path)
    data = load_wind(path)
    assert (data.u_name, data.v_name) == (
        "u-component_of_wind_height_above_ground",
        "v-component_of_wind_height_above_ground",
    )
    assert data.level == 10.0 and data.level_info.kind == "height" and data.level_info.label == "10 m above ground"
    np.testing.assert_allclose(data.u_mps, linear_u(la, lo) + 0.1)
    np.testing.assert_allclose(data.v_mps, linear_v(la, lo) - 0.1)
    assert ("u-component_of_wind_tropopause", "v-component_of_wind_tropopause") in data.alternatives


def test_level_850_finds_850_hpa_on_an_axis_stored_in_pa(tmp_path):
    path, la, lo = _thredds(tmp_path)
    data = load_wind(path, level=850)
    assert data.u_name == "u-component_of_wind_isobaric"
    assert data.level == 85000.0 and data.level_info.units == "Pa" and data.level_info.label == "850 hPa"
    np.testing.assert_allclose(data.u_mps, linear_u(la, lo) + 8.5)


def test_an_isobaric_file_defaults_to_its_highest_pressure_not_the_stratosphere(tmp_path):
    ds = geographic(extra_dims=[("isobaric", np.array([1000.0, 5000.0, 85000.0, 100000.0]), {"units": "Pa"})])
    ds["u"] = ds["u"] + xr.DataArray([40.0, 30.0, 5.0, 0.0], dims="isobaric")
    data = load_wind(write(ds, tmp_path / "p.nc"))
    assert data.level == 100000.0 and data.level_info.canonical == 1000.0
    la, lo = np.meshgrid(data.y, data.x, indexing="ij")
    np.testing.assert_allclose(data.u_mps, linear_u(la, lo))


def test_a_missing_level_lists_every_level_in_the_users_units(tmp_path):
    pressures = np.arange(100.0, 1001.0, 36.0) * 100.0  # 26 levels in Pa
    path, _, _ = _thredds(tmp_path, pressure_pa=pressures)
    with pytest.raises(DataError) as err:
        load_wind(path, u="u-component_of_wind_isobaric", level=333)
    text = str(err.value)
    assert "26 pressure levels" in text
    assert all(f"{p / 100.0:g}" in text for p in pressures) and text.endswith("hPa")


def test_heights_and_depths_are_matched_in_metres_whatever_their_units():
    km = level_axis("height", [0.01, 0.1], {"units": "km"})
    assert [lev.canonical for lev in km] == pytest.approx([10.0, 100.0])
    cm = level_axis("depth", [50.0, 500.0], {"units": "cm", "positive": "down"})
    assert [lev.kind for lev in cm] == ["depth", "depth"] and cm[1].canonical == pytest.approx(5.0)


def test_plural_and_spelt_out_units_read_as_their_kind():
    # the old ERA5 pressure-level files call their axis "level" in "millibars"
    old_era5 = level_axis("level", [10.0, 500.0, 1000.0], {"units": "millibars"})
    assert [lev.kind for lev in old_era5] == ["pressure"] * 3 and old_era5[2].label == "1000 hPa"
    assert level_axis("plev", [85000.0], {"units": "Pascals"})[0].canonical == pytest.approx(850.0)
    assert level_axis("height", [2.0], {"units": "kilometres"})[0].canonical == pytest.approx(2000.0)


def test_an_old_era5_millibars_axis_defaults_to_1000_hpa_not_10(tmp_path):
    ds = geographic(extra_dims=[("level", np.array([10.0, 500.0, 1000.0]), {"units": "millibars"})])
    ds["u"] = ds["u"] + xr.DataArray([40.0, 5.0, 0.0], dims="level")
    data = load_wind(write(ds, tmp_path / "era5_old.nc"))
    assert data.level == 1000.0 and data.level_info.kind == "pressure"


def test_a_level_is_found_from_its_listed_or_catalogue_value():
    depths = level_axis("depth", [0.494025, 9.572997, 29.444729], {"units": "m", "positive": "down"})
    assert match_level(depths, 0.494, "uo") == 0  # CMEMS's name for its first depth
    assert match_level(depths, 29.4447, "uo") == 2  # as the error's listing prints it
    with pytest.raises(DataError, match=r"level 20 is not among the 3 depth levels of uo: 0.494025, 9.573, 29.4447 m"):
        match_level(depths, 20.0, "uo")


def test_x_sea_water_velocity_and_barotropic_names_are_recognised(tmp_path):
    for std, name in (("x_sea_water_velocity", "u"), ("barotropic_eastward_sea_water_velocity", "ubar")):
        north = std.replace("x_", "y_").replace("eastward", "northward")
        ds = geographic(u_name=name, v_name=name.replace("u", "v"), u_attrs={"standard_name": std},
                        v_attrs={"standard_name": north})
        data = load_wind(write(ds, tmp_path / f"{name}.nc"))
        assert data.u_name == name


# ---- select along unknown dimensions --------------------------------------------------------
def _climatology(tmp_path):
    ds = geographic(extra_dims=[("month", np.arange(1, 13), {"long_name": "month of the year"})])
    ds["u"] = ds["u"] + xr.DataArray(np.arange(12.0), dims="month")
    return write(ds, tmp_path / "clim.nc")


def test_a_month_dimension_is_chosen_with_select(tmp_path):
    path = _climatology(tmp_path)
    data = load_wind(path, select={"month": 7})
    la, lo = np.meshgrid(data.y, data.x, indexing="ij")
    np.testing.assert_allclose(data.u_mps, linear_u(la, lo) + 6.0)
    assert data.selected == (("month", 7),)


def test_a_month_dimension_without_select_says_how_to_choose(tmp_path):
    with pytest.raises(DataError, match=r"select = \{ month = \.\.\. \}: 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12"):
        load_wind(_climatology(tmp_path))


def test_a_bad_select_value_or_dimension_lists_what_exists(tmp_path):
    path = _climatology(tmp_path)
    with pytest.raises(DataError, match=r"month = 13 is not among the 12 values of 'month': 1, 2, .*, 12"):
        load_wind(path, select={"month": 13})
    with pytest.raises(DataError, match=r"'season'.*dimensions are: month, lat, lon"):
        load_wind(path, select={"season": 1})


# ---- projected grids with auxiliary lat/lon --------------------------------------------------
STERE_SPHERE = "+proj=stere +lat_0=90 +lat_ts=60 +lon_0=-45 +x_0=0 +y_0=0 +R=6371000 +units=m +no_defs"
STERE_CF = {
    "grid_mapping_name": "polar_stereographic",
    "straight_vertical_longitude_from_pole": -45.0,
    "latitude_of_projection_origin": 90.0,
    "standard_parallel": 60.0,
    "false_easting": 0.0,
    "false_northing": 0.0,
}
LCC_SPHERE = "+proj=lcc +lat_1=25 +lat_2=25 +lat_0=25 +lon_0=-95 +x_0=0 +y_0=0 +R=6371229 +units=m +no_defs"
LCC_CF = {
    "grid_mapping_name": "lambert_conformal_conic",
    "standard_parallel": 25.0,
    "longitude_of_central_meridian": -95.0,
    "latitude_of_projection_origin": 25.0,
    "earth_radius": 6371229.0,
}
X_STERE = np.arange(-400e3, 400.1e3, 20e3)
Y_STERE = np.arange(-2600e3, -1799e3, 20e3)


def _stere_file(tmp_path, *, latlon_proj4=None, name="polar.nc"):
    shape = (Y_STERE.size, X_STERE.size)
    attrs = {**STERE_CF, "proj4_string": STERE_SPHERE}
    ds = projected(STERE_SPHERE, X_STERE, Y_STERE, u=np.full(shape, 10.0), v=np.zeros(shape),
                   mapping_attrs=attrs, latlon_proj4=latlon_proj4)
    return write(ds, tmp_path / name), ds


def test_a_polar_stereographic_grid_with_auxiliary_latlon_is_read_as_projected_on_its_sphere(tmp_path):
    path, ds = _stere_file(tmp_path)
    data = load_wind(path)
    assert not data.is_geographic and data.grid_layout == "projected" and not data.notes
    assert "proj4" in data.crs_source
    grid = LocalGrid.projected(data.crs_wkt)
    lon, lat = -30.0, 70.0
    expected = pyproj.Proj(STERE_SPHERE)(lon, lat)
    np.testing.assert_allclose(grid.from_lonlat(lon, lat), expected, atol=0.01)
    wgs84 = pyproj.Proj(STERE_SPHERE.replace("+R=6371000", "+ellps=WGS84"))(lon, lat)
    assert np.hypot(*(np.subtract(expected, wgs84))) > 5e3  # the sphere matters by kilometres


def test_a_mission_on_a_spherical_polar_grid_puts_lat_lon_where_the_sphere_does(tmp_path):
    _stere_file(tmp_path)
    path = tmp_path / "m.toml"
    path.write_text(textwrap.dedent("""\
        [wind]
        file = "polar.nc"
        [vehicle]
        preset = "paper"
        [mission]
        start = { lat = 70.0, lon = -40.0 }
        goal = { lat = 71.0, lon = -50.0 }
        [planner]
        objective = "time"
        cell_size_m = 20000.0
        """))
    m = load_mission(path)
    # planned in true metres, the file read where its sphere puts the start
    assert m.grid.is_geographic and m.grid.reads_projected_file
    np.testing.assert_allclose(m.grid.to_source(*m.start_xy_m), pyproj.Proj(STERE_SPHERE)(-40.0, 70.0), atol=0.01)
    assert m.wind_source.vector_frame == "grid" and m.wind_source.grid_layout == "projected"


POLE_TRUE = "+proj=stere +lat_0=90 +lat_ts=90 +lon_0=0 +x_0=0 +y_0=0 +datum=WGS84 +units=m +no_defs"


def _pole_true_mission(tmp_path, start: str, goal: str, *, cell_size_m: float, u_mps: float = 0.0,
                       x=np.arange(-400e3, 400.1e3, 10e3), y=np.arange(-2900e3, -2300e3, 10e3)):
    """A polar stereographic file true at the pole (POLE_TRUE), with a uniform grid-relative wind
    of ``u_mps`` along its x axis, and a time mission across it from ``start`` to ``goal``."""
    crs = pyproj.CRS.from_proj4(POLE_TRUE)
    shape = (y.size, x.size)
    ds = projected(POLE_TRUE, x, y, u=np.full(shape, u_mps), v=np.zeros(shape), mapping_attrs=crs.to_cf())
    write(ds, tmp_path / "arctic.nc")
    path = tmp_path / "m.toml"
    path.write_text(textwrap.dedent(f"""\
        [wind]
        file = "arctic.nc"
        [vehicle]
        preset = "paper"
        [mission]
        start = {start}
        goal = {goal}
        [planner]
        objective = "time"
        cell_size_m = {cell_size_m}
        """))
    return path


@pytest.mark.parametrize("wind_mps", [0.0, 8.0])
def test_a_lat_lon_mission_on_a_stretched_projection_is_planned_in_true_metres(tmp_path, wind_mps):
    # polar stereographic true at the pole: 4 % too long at 66°N in the file's metres.  Still air
    # flies the geodesic at the airspeed; a grid-relative wind along the file's x axis (due east
    # at lon 0°, turned 5° at the route's ends) is a tailwind of its true speed
    path = _pole_true_mission(tmp_path, "{ lat = 66.0, lon = -5.0 }", "{ lat = 66.4, lon = 5.0 }",
                              cell_size_m=5000.0, u_mps=wind_mps)
    m = load_mission(path)
    assert m.grid.reads_projected_file
    assert pyproj.Proj(POLE_TRUE).get_factors(0.0, 66.2).parallel_scale > 1.04  # the file's metres here
    distance = pyproj.Geod(ellps="WGS84").inv(-5.0, 66.0, 5.0, 66.4)[2]
    result = plan_mission(m)
    if wind_mps == 0.0:
        assert result.time_s == pytest.approx(distance / 20.0, rel=2e-4)
    else:
        assert distance / 28.0 < result.time_s < distance / 27.8  # 20 m/s + 8 m/s · cos(≤ 5°)


def test_an_x_y_mission_on_a_stretched_projection_is_planned_as_given_and_warns(tmp_path, run_cli):
    path = _pole_true_mission(tmp_path, "{ x_m = -200000.0, y_m = -2700000.0 }", "{ x_m = 200000.0, y_m = -2600000.0 }",
                              cell_size_m=10000.0)
    m = load_mission(path)
    assert not m.grid.is_geographic and m.start_xy_m == (-200000.0, -2700000.0)  # the file's own metres
    assert len(m.warnings) == 1 and "% off true distances" in m.warnings[0] and "lat/lon" in m.warnings[0]
    code, _, err = run_cli("plan", path, "--out", tmp_path / "out", "--quiet")
    assert code == 0 and err == f"windpath plan: warning: {m.warnings[0]}\n"
    assert json.loads((tmp_path / "out" / "report.json").read_text())["warnings"] == list(m.warnings)
    # near the pole the same projection is true to scale: nothing to say
    near = np.arange(-300e3, 300.1e3, 10e3)
    path = _pole_true_mission(tmp_path, "{ x_m = -200000.0, y_m = -100000.0 }", "{ x_m = 200000.0, y_m = 100000.0 }",
                              cell_size_m=10000.0, x=near, y=near)
    assert load_mission(path).warnings == ()


def test_auxiliary_latlon_that_disagree_with_the_grid_mapping_give_a_note(tmp_path):
    path, _ = _stere_file(tmp_path, latlon_proj4=STERE_SPHERE.replace("+R=6371000", "+ellps=WGS84"), name="bad.nc")
    data = load_wind(path)
    assert len(data.notes) == 1 and "disagree with its grid mapping" in data.notes[0]


def test_grid_relative_winds_on_a_polar_grid_turn_to_true_east_by_the_longitude(tmp_path):
    path, ds = _stere_file(tmp_path)
    data = load_wind(path)
    assert data.vector_frame == "grid"
    east, north = data.east_north()
    # north polar stereographic: the grid's x axis points (cos γ, -sin γ) east/north, γ = λ - λ0
    gamma = np.radians(ds["lon"].values + 45.0)
    np.testing.assert_allclose(east, 10.0 * np.cos(gamma), atol=1e-3)
    np.testing.assert_allclose(north, -10.0 * np.sin(gamma), atol=1e-3)


def test_eastward_winds_on_a_lambert_grid_are_turned_into_the_grid_for_planning(tmp_path):
    x = np.arange(-1000e3, 1000.1e3, 50e3)
    y = np.arange(0.0, 1000.1e3, 50e3)
    shape = (y.size, x.size)
    ds = projected(LCC_SPHERE, x, y, u=np.full(shape, 10.0), v=np.zeros(shape), u_name="u", v_name="v",
                   u_std="eastward_wind", v_std="northward_wind", mapping_attrs=LCC_CF)
    data = load_wind(write(ds, tmp_path / "lcc.nc"))
    assert data.vector_frame == "east_north" and "CF attributes" in data.crs_source
    grid = LocalGrid.projected(data.crs_wkt)
    local = resample_wind(data, grid, origin_x_m=-900e3, origin_y_m=100e3, shape=(3, 4), cell_size_m=400e3)
    xx, yy = np.meshgrid(-900e3 + 400e3 * np.arange(4), 100e3 + 400e3 * np.arange(3))
    lon, _ = pyproj.Proj(LCC_SPHERE)(xx, yy, inverse=True)
    gamma = np.sin(np.radians(25.0)) * np.radians(lon + 95.0)  # convergence of a tangent cone
    np.testing.assert_allclose(local.wind.u_mps, 10.0 * np.cos(gamma), atol=1e-3)
    np.testing.assert_allclose(local.wind.v_mps, 10.0 * np.sin(gamma), atol=1e-3)
    assert abs(np.degrees(gamma)).max() > 3.0  # the turn is degrees, not rounding
    back_e, back_n = grid.to_east_north(local.wind.u_mps, local.wind.v_mps, xx, yy)
    np.testing.assert_allclose(back_e, 10.0, atol=1e-3)
    np.testing.assert_allclose(back_n, 0.0, atol=1e-3)


# ---- curvilinear grids -------------------------------------------------------------------------
def _roms(tmp_path, angle_deg=30.0):
    """A ROMS-like grid: (s_rho, eta_rho, xi_rho) turned ``angle_deg`` from east, 2-D lat_rho /
    lon_rho, grid-relative u / v of a 1 m/s eastward surface current, an ``angle`` variable and
    a block of land (NaN)."""
    a = np.radians(angle_deg)
    eta, xi = np.meshgrid(np.arange(30.0), np.arange(40.0), indexing="ij")
    step = 0.02  # degrees
    lon = 10.0 + step * (xi * np.cos(a) - eta * np.sin(a)) / np.cos(np.radians(60.0))
    lat = 60.0 + step * (xi * np.sin(a) + eta * np.cos(a))
    u = np.where(True, np.cos(a), 0.0) * np.ones_like(lat)
    v = -np.sin(a) * np.ones_like(lat)
    land = (eta >= 10) & (eta < 16) & (xi >= 15) & (xi < 25)
    u[land] = np.nan
    v[land] = np.nan
    s_rho = np.array([-0.9, -0.5, 0.0])
    deep = np.array([0.1, 0.5, 1.0])[:, None, None]  # the surface (s_rho = 0) carries the full current
    attrs = {"units": "meter second-1", "coordinates": "lat_rho lon_rho"}
    ds = xr.Dataset(
        {
            "u": (("s_rho", "eta_rho", "xi_rho"), deep * u, attrs),
            "v": (("s_rho", "eta_rho", "xi_rho"), deep * v, attrs),
            "angle": (("eta_rho", "xi_rho"), np.full(lat.shape, a), {"units": "radians"}),
        },
        coords={
            "s_rho": ("s_rho", s_rho, {"standard_name": "ocean_s_coordinate_g2", "positive": "up"}),
            "lat_rho": (("eta_rho", "xi_rho"), lat, {"units": "degree_north"}),
            "lon_rho": (("eta_rho", "xi_rho"), lon, {"units": "degree_east"}),
        },
    )
    return write(ds, tmp_path / "roms.nc"), lat, lon, land


def test_a_curvilinear_roms_grid_is_resampled_with_land_kept_and_vectors_turned_east(tmp_path):
    path, lat, lon, land = _roms(tmp_path)
    data = load_wind(path)
    assert data.is_geographic and data.grid_layout == "curvilinear"
    assert data.level == 0.0 and data.level_info.kind == "model"  # the surface of an s-coordinate
    ok = np.isfinite(data.u_mps)
    np.testing.assert_allclose(data.u_mps[ok], 1.0, atol=1e-9)
    np.testing.assert_allclose(data.v_mps[ok], 0.0, atol=1e-9)
    # the middle of the land block is missing on the regular grid, the open sea is not
    land_lat, land_lon = lat[13, 20], lon[13, 20]
    sea_lat, sea_lon = lat[25, 5], lon[25, 5]
    iy, ix = np.argmin(abs(data.y - land_lat)), np.argmin(abs(data.x - land_lon))
    assert np.isnan(data.u_mps[iy, ix])
    iy, ix = np.argmin(abs(data.y - sea_lat)), np.argmin(abs(data.x - sea_lon))
    assert np.isfinite(data.u_mps[iy, ix])
    assert any("resampled" in note for note in data.notes) and any("'angle'" in note for note in data.notes)


def test_wrf_grid_relative_winds_are_turned_east_by_cosalpha_and_sinalpha(tmp_path):
    # a wrfout-style file: U10 / V10 along the model grid's axes, turned 25° from east here,
    # with the grid's turn as COSALPHA / SINALPHA and no standard names to say so
    a = np.radians(25.0)
    sn, we = np.meshgrid(np.arange(30.0), np.arange(40.0), indexing="ij")
    step = 0.02
    lon = -100.0 + step * (we * np.cos(a) - sn * np.sin(a)) / np.cos(np.radians(40.0))
    lat = 40.0 + step * (we * np.sin(a) + sn * np.cos(a))
    dims = ("Time", "south_north", "west_east")
    attrs = {"units": "m s-1", "coordinates": "XLONG XLAT"}
    ds = xr.Dataset(
        {
            "U10": (dims, np.full((1, *lat.shape), 10.0 * np.cos(a)), attrs),  # 10 m/s toward the east
            "V10": (dims, np.full((1, *lat.shape), -10.0 * np.sin(a)), attrs),
            "COSALPHA": (dims, np.full((1, *lat.shape), np.cos(a))),
            "SINALPHA": (dims, np.full((1, *lat.shape), np.sin(a))),
        },
        coords={
            "Time": ("Time", times(1)),
            "XLAT": (("south_north", "west_east"), lat, {"units": "degree_north"}),
            "XLONG": (("south_north", "west_east"), lon, {"units": "degree_east"}),
        },
    )
    data = load_wind(write(ds, tmp_path / "wrfout.nc"))
    ok = np.isfinite(data.u_mps)
    np.testing.assert_allclose(data.u_mps[ok], 10.0, atol=1e-9)
    np.testing.assert_allclose(data.v_mps[ok], 0.0, atol=1e-9)
    assert any("'COSALPHA/SINALPHA'" in note for note in data.notes)


ROTATED_POLE = {"grid_mapping_name": "rotated_latitude_longitude", "grid_north_pole_latitude": 39.25,
                "grid_north_pole_longitude": -162.0}


def _rotated_pole(tmp_path, *, latlon=True):
    """A COSMO / CORDEX-style file: axes rlat / rlon in rotated degrees, a rotated_latitude_longitude
    grid mapping, 10 m/s toward the east as eastward components, and (``latlon``) 2-D lat / lon."""
    rlat, rlon = np.arange(-2.0, 2.01, 0.1), np.arange(-3.0, 3.01, 0.1)
    rlon2d, rlat2d = np.meshgrid(rlon, rlat)
    rotated = pyproj.CRS.from_cf(ROTATED_POLE)
    lon2d, lat2d = pyproj.Transformer.from_crs(rotated, "EPSG:4326", always_xy=True).transform(rlon2d, rlat2d)
    attrs = {"units": "m s-1", "grid_mapping": "rotated_pole", **({"coordinates": "lat lon"} if latlon else {})}
    ds = xr.Dataset(
        {
            "uas": (("rlat", "rlon"), np.full(rlat2d.shape, 10.0), {**attrs, "standard_name": "eastward_wind"}),
            "vas": (("rlat", "rlon"), np.zeros(rlat2d.shape), {**attrs, "standard_name": "northward_wind"}),
            "rotated_pole": ((), 0, ROTATED_POLE),
        },
        coords={
            "rlat": ("rlat", rlat, {"standard_name": "grid_latitude", "units": "degrees"}),
            "rlon": ("rlon", rlon, {"standard_name": "grid_longitude", "units": "degrees"}),
        },
    )
    if latlon:
        ds = ds.assign_coords(lat=(("rlat", "rlon"), lat2d, {"standard_name": "latitude", "units": "degrees_north"}),
                              lon=(("rlat", "rlon"), lon2d, {"standard_name": "longitude", "units": "degrees_east"}))
    return write(ds, tmp_path / "rotpole.nc"), lat2d, lon2d


def test_a_rotated_pole_grid_is_read_through_its_2d_latitude_and_longitude(tmp_path):
    path, lat2d, lon2d = _rotated_pole(tmp_path)
    data = load_wind(path)
    assert data.is_geographic and data.grid_layout == "curvilinear"
    assert data.y[0] >= lat2d.min() - 0.1 and data.y[-1] <= lat2d.max() + 0.1
    ok = np.isfinite(data.u_mps)
    assert ok.mean() > 0.5
    np.testing.assert_allclose(data.u_mps[ok], 10.0)
    np.testing.assert_allclose(data.v_mps[ok], 0.0)
    assert any("rotated-pole" in note for note in data.notes)


def test_a_rotated_pole_grid_without_latitude_and_longitude_says_what_is_missing(tmp_path):
    path, _, _ = _rotated_pole(tmp_path, latlon=False)
    with pytest.raises(DataError, match=r"^'uas' is on a rotated-pole grid \('rlat', 'rlon' in rotated degrees\) without 2-D"):
        load_wind(path)


# ---- GRIB as published -------------------------------------------------------------------------
def _grib(tmp_path):
    messages = [("u", "isobaricInhPa", p, p / 100.0) for p in (1000, 850, 500)]
    messages += [("v", "isobaricInhPa", p, -p / 100.0) for p in (1000, 850)]
    messages += [("10u", "heightAboveGround", 10, 3.0), ("10v", "heightAboveGround", 10, 4.0)]
    return write_grib_levels(tmp_path / "mixed.grib2", np.arange(-28.0, -25.9, 1.0), np.arange(151.0, 154.1, 1.0),
                             messages)


@needs_grib
def test_grib_with_several_level_types_defaults_to_the_10_m_wind(tmp_path):
    data = load_wind(_grib(tmp_path))
    assert (data.u_name, data.v_name) == ("u10", "v10")
    assert data.single_level[1].label == "10 m above ground"
    np.testing.assert_allclose(data.u_mps, 3.0)
    np.testing.assert_allclose(data.v_mps, 4.0)


@needs_grib
def test_grib_u_and_v_on_different_level_sets_are_both_read(tmp_path):
    data = load_wind(_grib(tmp_path), level=850)
    assert (data.u_name, data.v_name) == ("u", "v") and data.level_info.label == "850 hPa"
    np.testing.assert_allclose(data.u_mps, 8.5)
    np.testing.assert_allclose(data.v_mps, -8.5)
    with pytest.raises(DataError, match=r"level 500 is not among the 2 pressure levels of 'v'.*1000, 850 hPa"):
        load_wind(_grib(tmp_path), level=500)


@needs_grib
def test_grib_filter_passes_ecCodes_keys_to_cfgrib(tmp_path):
    data = load_wind(_grib(tmp_path), grib_filter={"typeOfLevel": "isobaricInhPa"})
    assert (data.u_name, data.v_name) == ("u", "v") and data.level == 1000.0
    assert data.grib_filter == (("typeOfLevel", "isobaricInhPa"),)
    with pytest.raises(DataError, match="no messages matching grib_filter"):
        load_wind(_grib(tmp_path), grib_filter={"typeOfLevel": "surface"})


def test_grib_filter_on_a_netcdf_file_is_refused(tmp_path):
    with pytest.raises(DataError, match="grib_filter is for GRIB files"):
        load_wind(write(geographic(), tmp_path / "w.nc"), grib_filter={"typeOfLevel": "surface"})


# ---- what the user sees -----------------------------------------------------------------------
def test_wind_info_shows_the_pair_and_level_the_loader_chose(tmp_path):
    path, _, _ = _thredds(tmp_path)
    result = CliRunner().invoke(cli, ["wind", "info", path])
    assert result.exit_code == 0, result.output
    assert "u = u-component_of_wind_height_above_ground" in result.output
    assert "10 m above ground" in result.output
    result = CliRunner().invoke(cli, ["wind", "info", _climatology(tmp_path), "--select", "month=7", "--json"])
    summary = json.loads(result.stdout)
    assert summary["select"] == {"month": 7}


def test_a_mission_with_select_reports_the_choice_and_a_bad_one_is_one_line(tmp_path):
    _climatology(tmp_path)
    body = textwrap.dedent("""\
        [wind]
        file = "clim.nc"
        select = {{ month = {month} }}
        [vehicle]
        preset = "paper"
        [mission]
        start = {{ lat = -27.5, lon = 152.5 }}
        goal = {{ lat = -27.9, lon = 153.3 }}
        [planner]
        objective = "time"
        cell_size_m = 4000.0
        """)
    path = tmp_path / "m.toml"
    path.write_text(body.format(month=7))
    assert load_mission(path).wind_source.select == {"month": 7}
    path.write_text(body.format(month=13))
    result = CliRunner().invoke(cli, ["plan", str(path), "--out", str(tmp_path / "out")])
    assert result.exit_code == 2 and result.stderr.count("\n") == 1 and "1, 2, 3" in result.stderr


def test_abbreviation_attributes_pair_variables_with_any_names(tmp_path):
    ds = geographic(u_name="wind_a", v_name="wind_b", u_attrs={"abbreviation": "UGRD"},
                    v_attrs={"abbreviation": "VGRD"})
    data = load_wind(write(ds, tmp_path / "abbr.nc"))
    assert (data.u_name, data.v_name) == ("wind_a", "wind_b")


def test_map_arrows_on_a_polar_grid_point_true_east_north(tmp_path):
    from windpath.outputs.figures.maps import MapLayers, map_figure
    from windpath.wind.field import WindField

    path, _ = _stere_file(tmp_path)
    grid = LocalGrid.projected(load_wind(path).crs_wkt)
    shape = (6, 8)
    zeros = np.zeros(shape)
    wind = WindField(np.full(shape, 10.0), zeros, zeros, zeros, cell_size_m=50e3,
                     origin_x_m=-200e3, origin_y_m=-2500e3)
    ends = np.array([[-200e3, -2500e3], [150e3, -2250e3]])
    fig = map_figure(MapLayers(wind=wind, path_m=ends, waypoints_m=ends, grid=grid))
    quiver = next(c for c in fig.axes[0].collections if hasattr(c, "U"))
    gamma = np.radians(np.asarray(quiver.X) + 45.0)  # the axes are lon / lat: X is each arrow's longitude
    # the arrows' lengths follow the speed (one speed here), their directions true east / north
    length = np.hypot(quiver.U, quiver.V)
    np.testing.assert_allclose(quiver.U / length, np.cos(gamma), atol=1e-4)
    np.testing.assert_allclose(quiver.V / length, -np.sin(gamma), atol=1e-4)


def test_wind_levels_lists_the_chosen_pairs_levels_with_kind_and_units(tmp_path):
    from windpath.inputs.windfile import open_wind_dataset, wind_levels

    path, _, _ = _thredds(tmp_path)
    with open_wind_dataset(path) as ds:
        u, _, levels = wind_levels(ds, level=850)
    assert u == "u-component_of_wind_isobaric"
    assert [(lev.kind, lev.units, lev.canonical) for lev in levels] == [
        ("pressure", "Pa", 10.0), ("pressure", "Pa", 50.0), ("pressure", "Pa", 850.0), ("pressure", "Pa", 1000.0)
    ]


def test_report_json_names_the_pair_level_and_units_used(tmp_path):
    _thredds(tmp_path)
    path = tmp_path / "m.toml"
    path.write_text(textwrap.dedent("""\
        [wind]
        file = "gfs.nc"
        level = 850
        [vehicle]
        preset = "paper"
        [mission]
        start = { lat = -27.5, lon = 152.5 }
        goal = { lat = -27.9, lon = 153.3 }
        [planner]
        objective = "time"
        cell_size_m = 8000.0
        """))
    result = CliRunner().invoke(cli, ["plan", str(path), "--out", str(tmp_path / "out")])
    assert result.exit_code == 0, result.output
    source = json.loads((tmp_path / "out" / "report.json").read_text())["wind_source"]
    assert source["u_name"] == "u-component_of_wind_isobaric" and source["v_name"] == "v-component_of_wind_isobaric"
    assert (source["level"], source["level_units"], source["level_kind"], source["level_label"]) == (
        85000.0, "Pa", "pressure", "850 hPa"
    )
    assert source["units"] == "m/s" and source["vector_frame"] == "east_north"


def test_a_mission_on_a_curvilinear_grid_blocks_its_land(tmp_path):
    _, lat, lon, _ = _roms(tmp_path)
    path = tmp_path / "m.toml"
    path.write_text(textwrap.dedent(f"""\
        [wind]
        file = "roms.nc"
        [vehicle]
        preset = "slocum-glider"
        [mission]
        start = {{ lat = {lat[3, 3]:.5f}, lon = {lon[3, 3]:.5f} }}
        goal = {{ lat = {lat[26, 30]:.5f}, lon = {lon[26, 30]:.5f} }}
        [planner]
        objective = "time"
        cell_size_m = 1000.0
        """))
    m = load_mission(path)
    assert m.is_geographic and m.wind_source.grid_layout == "curvilinear" and m.wind_source.level_kind == "model"
    land_cell = tuple(int(c) for c in m.wind.cell_of(*m.grid.from_lonlat(lon[13, 20], lat[13, 20])))
    sea_cell = tuple(int(c) for c in m.wind.cell_of(*m.grid.from_lonlat(lon[5, 8], lat[5, 8])))
    assert m.blocked_no_data[land_cell] and not m.blocked[sea_cell]


@pytest.mark.parametrize(
    ("line", "fragment"),
    [
        ("select = 7", "[wind] select must be a table"),
        ("select = {}", "[wind] select must be a table"),
        ("select = { month = [1, 2] }", "[wind] select.month must be a number"),
        ('grib_filter = "isobaricInhPa"', "[wind] grib_filter must be a table"),
    ],
)
def test_malformed_select_and_grib_filter_tables_are_refused(tmp_path, line, fragment):
    write(geographic(), tmp_path / "w.nc")
    path = tmp_path / "m.toml"
    path.write_text(textwrap.dedent(f"""\
        [wind]
        file = "w.nc"
        {line}
        [vehicle]
        preset = "paper"
        [mission]
        start = {{ lat = -27.5, lon = 152.5 }}
        goal = {{ lat = -27.9, lon = 153.3 }}
        """))
    with pytest.raises(DataError) as err:
        load_mission(path)
    assert fragment in str(err.value)


def test_several_variables_of_one_standard_name_pair_by_name(tmp_path):
    ds = geographic(u_name="x_wind_10m", v_name="y_wind_10m", u_attrs={"standard_name": "x_wind"},
                    v_attrs={"standard_name": "y_wind"})
    gust = ds["y_wind_10m"] * 3.0
    ds = xr.Dataset({"y_wind_gust_10m": gust, **ds.data_vars})  # listed first, same standard name
    ds["x_wind_gust_10m"] = ds["x_wind_10m"] * 3.0
    data = load_wind(write(ds, tmp_path / "meps.nc"))
    assert (data.u_name, data.v_name) == ("x_wind_10m", "y_wind_10m")
    assert ("x_wind_gust_10m", "y_wind_gust_10m") in data.alternatives
