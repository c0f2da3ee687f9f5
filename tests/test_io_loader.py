"""Reading wind and current files: names, units, orientation, times, levels, ensembles, errors."""

from __future__ import annotations

import importlib.util
import sys

import netCDF4
import numpy as np
import pytest
import xarray as xr

from cf_files import geographic, linear_u, linear_v, times, write, write_grib
from windpath.errors import DataError
from windpath.inputs.windfile import load_wind


def _assert_linear(data, atol=1e-9):
    la, lo = np.meshgrid(data.y, data.x, indexing="ij")
    np.testing.assert_allclose(data.u_mps, linear_u(la, lo), atol=atol)
    np.testing.assert_allclose(data.v_mps, linear_v(la, lo), atol=atol)


def test_latitude_stored_north_to_south_is_turned_south_to_north(tmp_path):
    lat = np.arange(-26.0, -29.01, -0.5)
    path = write(geographic(lat=lat, lat_name="latitude", lon_name="longitude"), tmp_path / "w.nc")
    data = load_wind(path)
    assert np.all(np.diff(data.y) > 0)
    assert data.y[0] == -29.0
    _assert_linear(data)


def test_values_match_an_independent_netcdf4_read(tmp_path):
    lat = np.arange(-26.0, -29.01, -0.5)
    path = write(geographic(lat=lat, u_name="u10", v_name="v10"), tmp_path / "w.nc")
    with netCDF4.Dataset(path) as nc:
        raw_u = np.asarray(nc["u10"][:])
        raw_lat = np.asarray(nc["lat"][:])
    data = load_wind(path)
    order = np.argsort(raw_lat)
    np.testing.assert_array_equal(data.u_mps, raw_u[order])


def test_longitude_0_360_across_the_antimeridian_is_continuous(tmp_path):
    lon = np.arange(170.0, 190.01, 1.0)  # stored as 170..180, then 181..190 written as 0-360
    path = write(geographic(lon=lon, lon_values=lon), tmp_path / "w.nc")
    data = load_wind(path)
    np.testing.assert_allclose(data.x, lon)
    _assert_linear(data)
    assert data.contains(-175.0, -27.0)  # -175 is 185 in this grid's range
    assert not data.contains(-165.0, -27.0)


def test_longitude_minus180_180_across_the_antimeridian_is_rearranged(tmp_path):
    lon = np.arange(170.0, 190.01, 1.0)
    stored = (lon + 180.0) % 360.0 - 180.0  # 170..179, -180..-170: not monotonic as stored
    path = write(geographic(lon=lon, lon_values=stored), tmp_path / "w.nc")
    data = load_wind(path)
    np.testing.assert_allclose(data.x, lon)
    _assert_linear(data)


def test_0_360_longitudes_west_of_greenwich_become_negative(tmp_path):
    lon = np.arange(-10.0, 10.01, 2.0)
    path = write(geographic(lon=lon, lon_values=np.mod(lon, 360.0)), tmp_path / "w.nc")
    data = load_wind(path)
    np.testing.assert_allclose(data.x, lon)
    _assert_linear(data)


def test_global_longitudes_wrap_with_a_repeated_column(tmp_path):
    lon = np.arange(0.0, 359.9, 10.0)
    ds = geographic(lon=lon, u_func=lambda la, lo: np.cos(np.radians(lo)) + 0 * la, v_func=lambda la, lo: 0 * lo)
    path = write(ds, tmp_path / "w.nc")
    data = load_wind(path, centre_lon=175.0)
    assert data.global_longitude
    assert data.x[-1] - data.x[0] == pytest.approx(360.0)
    np.testing.assert_allclose(data.u_mps[0], np.cos(np.radians(data.x)), atol=1e-12)
    assert data.contains(180.0, -27.0) and data.contains(-5.0, -27.0)


@pytest.mark.parametrize(
    "u_name, v_name, attrs",
    [
        ("u", "v", None),
        ("u10", "v10", None),
        ("u100", "v100", None),
        ("uo", "vo", None),
        ("water_u", "water_v", None),
        ("UGRD", "VGRD", None),
        ("east_thing", "north_thing", ("eastward_wind", "northward_wind")),
        ("cur_e", "cur_n", ("eastward_sea_water_velocity", "northward_sea_water_velocity")),
    ],
)
def test_components_found_by_name_or_standard_name(tmp_path, u_name, v_name, attrs):
    u_attrs = {"standard_name": attrs[0]} if attrs else None
    v_attrs = {"standard_name": attrs[1]} if attrs else None
    ds = geographic(u_name=u_name, v_name=v_name, u_attrs=u_attrs, v_attrs=v_attrs)
    data = load_wind(write(ds, tmp_path / "w.nc"))
    assert (data.u_name, data.v_name) == (u_name, v_name)
    _assert_linear(data)


def test_naming_u_alone_finds_its_partner_and_other_pairs_are_listed(tmp_path):
    ds = geographic(u_name="u10", v_name="v10")
    ds["u100"] = ds["u10"] * 2
    ds["v100"] = ds["v10"] * 2
    path = write(ds, tmp_path / "w.nc")
    data = load_wind(path, u="u100")
    assert (data.u_name, data.v_name) == ("u100", "v100")
    la, lo = np.meshgrid(data.y, data.x, indexing="ij")
    np.testing.assert_allclose(data.u_mps, 2 * linear_u(la, lo))
    assert ("u10", "v10") in data.alternatives


def test_coordinate_names_latitude_longitude_and_lat_lon_read_the_same(tmp_path):
    a = load_wind(write(geographic(lat_name="latitude", lon_name="longitude"), tmp_path / "a.nc"))
    b = load_wind(write(geographic(lat_name="lat", lon_name="lon"), tmp_path / "b.nc"))
    np.testing.assert_array_equal(a.u_mps, b.u_mps)
    np.testing.assert_array_equal(a.x, b.x)


@pytest.mark.parametrize(
    "units, factor",
    [
        ("m s-1", 1.0),
        ("m/s", 1.0),
        ("m s**-1", 1.0),
        ("knots", 1852 / 3600),
        ("kt", 1852 / 3600),
        ("cm/s", 0.01),
        ("km/h", 1 / 3.6),
    ],
)
def test_units_are_converted_to_metres_per_second(tmp_path, units, factor):
    ds = geographic(units=units)
    data = load_wind(write(ds, tmp_path / "w.nc"))
    la, lo = np.meshgrid(data.y, data.x, indexing="ij")
    np.testing.assert_allclose(data.u_mps, factor * linear_u(la, lo))
    assert data.units == units


def test_unknown_units_are_a_data_error(tmp_path):
    path = write(geographic(units="furlongs per fortnight"), tmp_path / "w.nc")
    with pytest.raises(DataError, match="furlongs"):
        load_wind(path)


def test_missing_units_are_an_error_unless_given(tmp_path):
    path = write(geographic(units=None), tmp_path / "w.nc")
    with pytest.raises(DataError, match="no 'units'"):
        load_wind(path)
    data = load_wind(path, units="knots")
    la, lo = np.meshgrid(data.y, data.x, indexing="ij")
    np.testing.assert_allclose(data.u_mps, linear_u(la, lo) * 1852 / 3600)


@pytest.mark.parametrize("time_name", ["time", "valid_time"])
def test_the_time_nearest_the_departure_is_used_and_reported(tmp_path, time_name):
    t = times(4)
    ds = geographic(extra_dims=[(time_name, t, {})])
    ds["u"] = ds["u"] + xr.DataArray(np.arange(4.0) * 10, dims=time_name)
    path = write(ds, tmp_path / "w.nc")
    data = load_wind(path, departure="2026-12-14T08:00:00Z")  # steps at 00, 06, 12, 18
    assert data.time_used == "2026-12-14T06:00:00Z"
    assert data.n_times == 4
    la, lo = np.meshgrid(data.y, data.x, indexing="ij")
    np.testing.assert_allclose(data.u_mps, linear_u(la, lo) + 10.0)


def test_a_departure_with_a_time_zone_is_converted_to_utc(tmp_path):
    ds = geographic(extra_dims=[("time", times(4), {})])
    ds["u"] = ds["u"] + xr.DataArray(np.arange(4.0), dims="time")
    data = load_wind(write(ds, tmp_path / "w.nc"), departure="2026-12-14T22:00:00+10:00")  # 12:00 UTC
    assert data.time_used == "2026-12-14T12:00:00Z"


@pytest.mark.parametrize("calendar", ["noleap", "360_day", "julian"])
def test_a_model_calendar_time_axis_is_read_by_its_dates(tmp_path, calendar):
    # climate and ocean models keep their own calendars; xarray decodes them into cftime dates
    hours = np.array([0.0, 6.0, 12.0, 18.0])
    ds = geographic(extra_dims=[("time", hours, {"units": "hours since 2026-12-14 00:00:00", "calendar": calendar})])
    ds["u"] = ds["u"] + xr.DataArray(np.arange(4.0) * 10, dims="time")
    data = load_wind(write(ds, tmp_path / "w.nc"), departure="2026-12-14T13:00:00Z")
    assert data.time_used == "2026-12-14T12:00:00Z" and data.n_times == 4
    la, lo = np.meshgrid(data.y, data.x, indexing="ij")
    np.testing.assert_allclose(data.u_mps, linear_u(la, lo) + 20.0)


def test_a_360_day_date_the_standard_calendar_lacks_is_named(tmp_path):
    days = np.array([0.0, 1.0])  # 2027-02-29 and 2027-02-30 on a 360-day clock
    ds = geographic(extra_dims=[("time", days, {"units": "days since 2027-02-29", "calendar": "360_day"})])
    with pytest.raises(DataError, match=r"'360_day' calendar, whose date 2027-02-29 the standard calendar lacks"):
        load_wind(write(ds, tmp_path / "w.nc"))


def test_a_time_axis_holding_one_time_twice_is_refused(tmp_path):
    t = times(4)
    ds = geographic(extra_dims=[("time", np.array([t[0], t[1], t[1], t[2]]), {})])
    with pytest.raises(DataError, match=r"the time axis 'time' holds 2026-12-14T06:00:00Z 2 times"):
        load_wind(write(ds, tmp_path / "w.nc"), departure="2026-12-14T06:00:00Z")


def test_without_departure_the_first_time_is_used(tmp_path):
    ds = geographic(extra_dims=[("time", times(3), {})])
    assert load_wind(write(ds, tmp_path / "w.nc")).time_used == "2026-12-14T00:00:00Z"


@pytest.mark.parametrize("departure", ["2026-12-13T23:00:00Z", "2026-12-15T00:00:00Z"])
def test_departure_outside_the_file_times_is_a_data_error(tmp_path, departure):
    ds = geographic(extra_dims=[("time", times(4), {})])
    with pytest.raises(DataError, match="outside the file's times"):
        load_wind(write(ds, tmp_path / "w.nc"), departure=departure)


@pytest.mark.parametrize("level_name", ["level", "pressure_level", "isobaricInhPa", "depth"])
def test_a_named_level_is_picked_by_value(tmp_path, level_name):
    levels = np.array([1000.0, 850.0, 500.0])
    ds = geographic(extra_dims=[(level_name, levels, {})])
    ds["u"] = ds["u"] + xr.DataArray([0.0, 5.0, 9.0], dims=level_name)
    path = write(ds, tmp_path / "w.nc")
    first = load_wind(path)
    # the near-surface default: the highest pressure, the shallowest depth, else the first
    assert first.level == (500.0 if level_name == "depth" else 1000.0) and first.level_name == level_name
    data = load_wind(path, level=850)
    la, lo = np.meshgrid(data.y, data.x, indexing="ij")
    np.testing.assert_allclose(data.u_mps, linear_u(la, lo) + 5.0)
    with pytest.raises(DataError, match="level 700"):
        load_wind(path, level=700)


def _ensemble_file(tmp_path, member_dim="number", n=7, seed=3):
    rng = np.random.default_rng(seed)
    ds = geographic(extra_dims=[(member_dim, np.arange(n), {})])
    ds["u"] = ds["u"] + xr.DataArray(rng.normal(0, 2, ds["u"].shape), dims=ds["u"].dims)
    ds["v"] = ds["v"] + xr.DataArray(rng.normal(0, 2, ds["v"].shape), dims=ds["v"].dims)
    return ds, write(ds, tmp_path / "ens.nc")


@pytest.mark.parametrize("member_dim", ["number", "member", "realization", "ensemble"])
def test_an_ensemble_is_reduced_to_mean_and_spread(tmp_path, member_dim):
    from scipy.stats import circstd

    ds, path = _ensemble_file(tmp_path, member_dim)
    data = load_wind(path)
    u, v = ds["u"].values, ds["v"].values  # (members, lat, lon), lat already south-to-north
    assert data.members == 7 and data.sigma_speed_source == "ensemble"
    np.testing.assert_allclose(data.u_mps, u.mean(axis=0))
    np.testing.assert_allclose(data.sigma_speed_mps, np.hypot(u, v).std(axis=0, ddof=1))
    bearings = np.arctan2(u, v)
    np.testing.assert_allclose(data.sigma_direction_deg, np.degrees(circstd(bearings, axis=0)), rtol=1e-9)


def test_ensemble_mean_only_and_a_single_member(tmp_path):
    ds, path = _ensemble_file(tmp_path)
    mean = load_wind(path, ensemble="mean")
    assert mean.sigma_speed_mps is None and mean.sigma_direction_deg is None
    one = load_wind(path, ensemble=2)
    np.testing.assert_allclose(one.u_mps, ds["u"].values[2])
    assert one.member_used == 2
    with pytest.raises(DataError, match="out of range"):
        load_wind(path, ensemble=7)


def test_nan_cells_are_masked_in_every_array(tmp_path):
    ds = geographic(u_name="uo", v_name="vo")
    ds["uo"][2:4, 0:3] = np.nan
    data = load_wind(write(ds, tmp_path / "c.nc"))
    assert data.nan_mask.sum() == 6
    assert np.all(np.isnan(data.v_mps[data.nan_mask]))
    assert np.all(np.isfinite(data.u_mps[~data.nan_mask]))


def test_a_field_with_no_value_at_all_says_so(tmp_path):
    ds = geographic()
    ds["v"][:] = np.nan
    with pytest.raises(DataError, match=r"^'v' has no value in the region, time step and level read: every point is NaN"):
        load_wind(write(ds, tmp_path / "w.nc"))


def test_an_ensemble_member_with_no_value_at_all_is_named(tmp_path):
    ds, _ = _ensemble_file(tmp_path, "number")
    ds["u"][3] = np.nan
    with pytest.raises(DataError, match=r"^member 3 of 'u' has no value in the region read"):
        load_wind(write(ds, tmp_path / "e.nc"))


def test_explicit_sigma_variables_are_used(tmp_path):
    ds = geographic()
    ds["su"] = (ds["u"].dims, np.full(ds["u"].shape, 2.0), {"units": "knots"})
    ds["sd"] = (ds["u"].dims, np.full(ds["u"].shape, np.radians(10.0)), {"units": "radians"})
    data = load_wind(write(ds, tmp_path / "w.nc"), sigma_speed="su", sigma_direction="sd")
    np.testing.assert_allclose(data.sigma_speed_mps, 2.0 * 1852 / 3600)
    np.testing.assert_allclose(data.sigma_direction_deg, 10.0)
    assert data.sigma_speed_source == "su"


def test_projected_grid_in_km_is_read_in_metres_with_its_crs(tmp_path):
    x = np.arange(0.0, 50.1, 10.0)
    y = np.arange(0.0, 40.1, 10.0)
    ds = xr.Dataset(
        {
            "u": (("y", "x"), np.add.outer(y, x), {"units": "m/s", "grid_mapping": "crs"}),
            "v": (("y", "x"), np.zeros((y.size, x.size)), {"units": "m/s", "grid_mapping": "crs"}),
            "crs": ((), 0, {"grid_mapping_name": "transverse_mercator", "crs_wkt": "EPSG:32756"}),
        },
        coords={
            "x": ("x", x, {"standard_name": "projection_x_coordinate", "units": "km"}),
            "y": ("y", y, {"standard_name": "projection_y_coordinate", "units": "km"}),
        },
    )
    data = load_wind(write(ds, tmp_path / "p.nc"))
    assert not data.is_geographic
    np.testing.assert_allclose(data.x, x * 1000.0)
    assert data.crs_wkt == "EPSG:32756"
    np.testing.assert_allclose(data.u_mps, np.add.outer(y, x))


def test_missing_file_names_the_path(tmp_path):
    with pytest.raises(DataError, match="not found: .*nothere.nc"):
        load_wind(tmp_path / "nothere.nc")


def test_unreadable_file_names_the_path(tmp_path):
    bad = tmp_path / "garbage.nc"
    bad.write_bytes(b"this is not netcdf at all" * 10)
    with pytest.raises(DataError, match="cannot read wind file .*garbage.nc: it is not a readable NetCDF file") as err:
        load_wind(bad)
    assert "No module named" not in str(err.value)  # a backend that is not installed says nothing of the file


def test_no_wind_variables_is_a_data_error_listing_the_variables(tmp_path):
    ds = geographic(u_name="temperature", v_name="humidity")
    with pytest.raises(DataError, match="no wind or current variables found.*humidity, temperature"):
        load_wind(write(ds, tmp_path / "w.nc"))


def test_named_variable_missing_is_a_data_error(tmp_path):
    with pytest.raises(DataError, match="'u99'"):
        load_wind(write(geographic(), tmp_path / "w.nc"), u="u99", v="v")


def test_mismatched_u_and_v_shapes_are_a_data_error(tmp_path):
    ds = geographic()
    ds = ds.assign(v=ds["v"].isel(lon=slice(0, 4)).rename(lon="lon2"))
    with pytest.raises(DataError, match="do not have the same grid"):
        load_wind(write(ds, tmp_path / "w.nc"))


def test_an_unknown_dimension_longer_than_one_is_a_data_error(tmp_path):
    ds = geographic(extra_dims=[("mystery", np.arange(3), {})])
    with pytest.raises(DataError, match="'mystery'"):
        load_wind(write(ds, tmp_path / "w.nc"))


def test_grib_without_the_extra_says_how_to_install_it(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "cfgrib", None)  # import cfgrib now raises ImportError
    path = tmp_path / "forecast.grib2"
    path.write_bytes(b"GRIB")
    with pytest.raises(DataError, match=r"windpath\[grib\]"):
        load_wind(path)


@pytest.mark.skipif(importlib.util.find_spec("cfgrib") is None, reason="the grib extra is not installed")
def test_grib_file_reads_like_netcdf_and_picks_the_step_nearest_departure(tmp_path):
    lat = np.arange(-29.0, -25.99, 0.5)
    lon = np.arange(151.0, 155.01, 0.5)
    path = write_grib(tmp_path / "f.grib2", lat, lon, {"10u": linear_u, "10v": linear_v}, steps_h=(0, 6, 12))
    data = load_wind(path, departure="2026-12-14T07:00:00Z")
    assert (data.u_name, data.v_name) == ("u10", "v10")
    assert data.time_used == "2026-12-14T06:00:00Z" and data.n_times == 3
    assert np.all(np.diff(data.y) > 0)
    la, lo = np.meshgrid(data.y, data.x, indexing="ij")
    # GRIB packs values (here 16 bits over the field's range), so compare to the packing step.
    np.testing.assert_allclose(data.u_mps, linear_u(la, lo) + 6.0, atol=1e-3)
    np.testing.assert_allclose(data.v_mps, linear_v(la, lo) + 6.0, atol=1e-3)


def test_reading_a_region_gives_the_same_values_as_the_whole_file(tmp_path):
    lon = np.arange(0.0, 359.9, 2.0)
    lat = np.arange(-60.0, 60.1, 2.0)
    path = write(geographic(lat=lat, lon=lon, lon_values=lon), tmp_path / "g.nc")
    whole = load_wind(path, centre_lon=-170.0)
    part = load_wind(path, centre_lon=-170.0, region_lonlat=(175.0, 195.0, -31.0, -20.0))
    # One point beyond each side: lon 174..196, lat -32..-18.
    np.testing.assert_allclose(part.x, np.arange(174.0, 196.1, 2.0))
    np.testing.assert_allclose(part.y, np.arange(-32.0, -17.9, 2.0))
    cols = np.searchsorted(whole.x, part.x)
    rows = np.searchsorted(whole.y, part.y)
    np.testing.assert_array_equal(part.u_mps, whole.u_mps[np.ix_(rows, cols)])
    assert part.file_extent == whole.extent
    with pytest.raises(DataError, match="does not overlap"):
        load_wind(path, region_lonlat=(0.0, 10.0, 70.0, 80.0))


def test_a_region_between_two_grid_points_keeps_the_two_around_it(tmp_path):
    path = write(geographic(), tmp_path / "w.nc")  # lat -29..-26 and lon 151..155, step 0.5
    part = load_wind(path, region_lonlat=(152.1, 152.2, -27.4, -27.3))
    np.testing.assert_allclose(part.x, [152.0, 152.5])
    np.testing.assert_allclose(part.y, [-27.5, -27.0])


def test_a_region_given_in_the_other_longitude_convention_is_found(tmp_path):
    lon = np.arange(170.0, 190.01, 1.0)
    path = write(geographic(lon=lon, lon_values=lon), tmp_path / "w.nc")
    part = load_wind(path, region_lonlat=(-178.5, -176.5, -28.0, -27.0))  # 181.5 .. 183.5
    np.testing.assert_allclose(part.x, [181.0, 182.0, 183.0, 184.0])


def test_packed_int16_values_with_scale_and_offset_are_decoded(tmp_path):
    ds = geographic(u_name="u10", v_name="v10", units="m s**-1")
    encoding = {
        name: {"dtype": "int16", "scale_factor": 0.001, "add_offset": 0.0, "_FillValue": -32767}
        for name in ("u10", "v10")
    }
    path = tmp_path / "packed.nc"
    ds.to_netcdf(path, encoding=encoding)
    with netCDF4.Dataset(path) as nc:
        assert nc["u10"].dtype == np.int16
    _assert_linear(load_wind(path), atol=6e-4)


def test_longitudes_0_and_360_both_present_are_read_once(tmp_path):
    lon = np.arange(0.0, 360.01, 30.0)  # 0 and 360 are the same meridian
    ds = geographic(
        lon=lon, lon_values=lon, u_func=lambda la, lo: np.cos(np.radians(lo)) + 0 * la, v_func=lambda la, lo: 0 * la
    )
    data = load_wind(write(ds, tmp_path / "w.nc"))
    assert data.global_longitude and data.x.size == 13  # 12 meridians + the repeated seam column
    np.testing.assert_allclose(data.u_mps[0], np.cos(np.radians(data.x)), atol=1e-12)


def test_implausible_speeds_point_at_fill_values_or_units(tmp_path):
    ds = geographic()
    ds["u"][0, 0] = 9.96921e36  # a fill value the file does not declare
    with pytest.raises(DataError, match="undeclared fill value"):
        load_wind(write(ds, tmp_path / "w.nc"))


def test_a_dataset_in_memory_reads_like_the_file(tmp_path):
    from windpath.inputs.windfile import wind_from_dataset

    ds = geographic(lat=np.arange(-26.0, -29.01, -0.5))
    a = wind_from_dataset(ds, source="memory")
    b = load_wind(write(ds, tmp_path / "w.nc"))
    np.testing.assert_array_equal(a.u_mps, b.u_mps)
    assert a.path == "memory"
