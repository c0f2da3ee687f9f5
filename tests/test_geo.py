"""The local projected grid and resampling of wind onto it."""

from __future__ import annotations

import numpy as np
import pyproj
import pytest

from cf_files import geographic, linear_u, linear_v, write
from windpath.errors import DataError
from windpath.inputs import geo
from windpath.inputs.geo import LocalGrid, mission_grid, resample_wind
from windpath.inputs.windfile import WindData, load_wind
from windpath.inputs.windfile.memory import MachineMemory

GEOD = pyproj.Geod(ellps="WGS84")


def test_projection_centre_is_the_geodesic_midpoint():
    grid = LocalGrid.centred_between((152.0, -27.0), (154.0, -28.5))
    _, _, d1 = GEOD.inv(152.0, -27.0, grid.lon0_deg, grid.lat0_deg)
    _, _, d2 = GEOD.inv(154.0, -28.5, grid.lon0_deg, grid.lat0_deg)
    assert d1 == pytest.approx(d2, rel=1e-9)


def test_distances_from_the_centre_are_geodesic_distances():
    grid = LocalGrid(is_geographic=True, lon0_deg=153.0, lat0_deg=-27.5)
    lon = np.array([151.0, 153.0, 155.5, 152.2])
    lat = np.array([-26.0, -29.5, -27.5, -28.9])
    x, y = grid.from_lonlat(lon, lat)
    _, _, dist = GEOD.inv(np.full(4, 153.0), np.full(4, -27.5), lon, lat)
    np.testing.assert_allclose(np.hypot(x, y), dist, rtol=1e-9)


def test_to_lonlat_inverts_from_lonlat_across_the_antimeridian():
    grid = LocalGrid.centred_between((179.5, -17.0), (-179.0, -18.0))
    lon, lat = np.array([179.5, -179.0, 180.0]), np.array([-17.0, -18.0, -17.5])
    back_lon, back_lat = grid.to_lonlat(*grid.from_lonlat(lon, lat))
    np.testing.assert_allclose(np.mod(back_lon, 360), np.mod(lon, 360), atol=1e-9)
    np.testing.assert_allclose(back_lat, lat, atol=1e-9)
    x, _ = grid.from_lonlat(np.array([179.5, -179.0]), np.array([-17.0, -18.0]))
    assert x[1] - x[0] == pytest.approx(GEOD.inv(179.5, -17.0, -179.0, -17.0)[2], rel=0.01)


def test_true_north_is_grid_north_on_the_central_meridian_and_turns_away_from_it():
    grid = LocalGrid(is_geographic=True, lon0_deg=153.0, lat0_deg=-27.5)
    x, y = grid.from_lonlat(np.array([153.0, 155.0]), np.array([-28.0, -28.0]))
    theta = np.degrees(grid.north_bearing_rad(x, y))
    assert theta[0] == pytest.approx(0.0, abs=1e-6)
    # Meridians converge toward the south pole: east of the centre, true north leans east of grid
    # north in the south (about Δlon·sin|lat| ≈ 2° · 0.47).
    assert 0.5 < abs(theta[1]) < 1.5


def _data(lat=None, lon=None, tmp_path=None, **kw):
    return load_wind(write(geographic(lat, lon, **kw), tmp_path / "w.nc"))


def test_bilinear_resampling_reproduces_a_linear_field(tmp_path):
    data = _data(tmp_path=tmp_path)
    grid = LocalGrid(is_geographic=True, lon0_deg=153.0, lat0_deg=-27.5)
    local = resample_wind(data, grid, origin_x_m=-60e3, origin_y_m=-40e3, shape=(9, 13), cell_size_m=10e3)
    xx, yy = local.wind.cell_centres_m()
    lon, lat = grid.to_lonlat(xx, yy)
    u, v = linear_u(lat, lon), linear_v(lat, lon)
    assert not local.blocked.any()
    # Speed: bilinear is exact on a linear field, and turning the vector keeps its length.
    np.testing.assert_allclose(local.wind.speed_mps, np.hypot(u, v), atol=1e-9)
    # Direction: the wind's true bearing, carried by a short geodesic step and projected.
    bearing = np.degrees(np.arctan2(u, v))
    lon2, lat2, _ = GEOD.fwd(lon, lat, bearing, np.full(lon.shape, 20.0))
    x2, y2 = grid.from_lonlat(lon2, lat2)
    np.testing.assert_allclose(np.arctan2(local.wind.u_mps, local.wind.v_mps), np.arctan2(x2 - xx, y2 - yy), atol=1e-5)


def test_a_uniform_east_wind_points_along_the_local_east_line(tmp_path):
    data = _data(tmp_path=tmp_path, u_func=lambda la, lo: 10.0 + 0 * la, v_func=lambda la, lo: 0 * la)
    grid = LocalGrid(is_geographic=True, lon0_deg=153.0, lat0_deg=-27.5)
    local = resample_wind(data, grid, origin_x_m=-150e3, origin_y_m=-100e3, shape=(21, 31), cell_size_m=10e3)
    xx, yy = local.wind.cell_centres_m()
    # Independent check: the bearing of a short step due east, projected.
    lon, lat = grid.to_lonlat(xx, yy)
    lon2, lat2, _ = GEOD.fwd(lon, lat, np.full(lon.shape, 90.0), np.full(lon.shape, 50.0))
    x2, y2 = grid.from_lonlat(lon2, lat2)
    expected = np.arctan2(x2 - xx, y2 - yy)
    got = np.arctan2(local.wind.u_mps, local.wind.v_mps)
    np.testing.assert_allclose(got, expected, atol=1e-6)


def test_nan_cells_become_blocked_and_hold_no_nan(tmp_path):
    ds = geographic(u_name="uo", v_name="vo")
    ds["uo"][3, 4] = np.nan  # lat -27.5, lon 153.0
    data = load_wind(write(ds, tmp_path / "w.nc"))
    grid = LocalGrid(is_geographic=True, lon0_deg=153.0, lat0_deg=-27.5)
    local = resample_wind(data, grid, origin_x_m=-100e3, origin_y_m=-100e3, shape=(21, 21), cell_size_m=10e3)
    assert local.no_data[10, 10]
    assert not local.no_data[0, 0]
    # Only cells within one data spacing (0.5° ≈ 50 km) of the missing point are affected.
    xx, yy = local.wind.cell_centres_m()
    assert np.all(np.hypot(xx, yy)[local.no_data] < 80e3)
    assert np.all(np.isfinite(local.wind.u_mps))
    assert np.all(local.wind.u_mps[local.no_data] == 0.0)


def test_cells_outside_the_data_are_marked_outside(tmp_path):
    data = _data(tmp_path=tmp_path)  # lon 151..155
    grid = LocalGrid(is_geographic=True, lon0_deg=155.0, lat0_deg=-27.5)
    local = resample_wind(data, grid, origin_x_m=-50e3, origin_y_m=0.0, shape=(2, 11), cell_size_m=10e3)
    assert local.outside[0, -1] and not local.outside[0, 0]
    assert np.all(local.blocked[local.outside])


def test_mission_grid_covers_both_points_with_the_margin_and_centres_the_start(tmp_path):
    data = _data(tmp_path=tmp_path)
    grid = LocalGrid.centred_between((152.5, -27.0), (153.5, -28.0))
    start = np.array(grid.from_lonlat(152.5, -27.0), dtype=float)
    goal = np.array(grid.from_lonlat(153.5, -28.0), dtype=float)
    ox, oy, (rows, cols) = mission_grid(data, grid, [start, goal], 2000.0, 10e3)
    xs = ox + np.arange(cols) * 2000.0
    ys = oy + np.arange(rows) * 2000.0
    assert np.min(np.abs(xs - start[0])) < 1e-6 and np.min(np.abs(ys - start[1])) < 1e-6
    for p in (start, goal):
        assert xs[0] <= p[0] - 10e3 and xs[-1] >= p[0] + 10e3 - 2000.0
        assert ys[0] <= p[1] - 10e3 and ys[-1] >= p[1] + 10e3 - 2000.0


def test_mission_grid_is_trimmed_to_the_data(tmp_path):
    data = _data(tmp_path=tmp_path)  # lat -29..-26
    grid = LocalGrid.centred_between((153.0, -26.2), (153.0, -26.8))
    pts = [grid.from_lonlat(153.0, -26.2), grid.from_lonlat(153.0, -26.8)]
    ox, oy, (rows, cols) = mission_grid(data, grid, pts, 5000.0, 200e3)
    lon, lat = grid.to_lonlat(ox, oy + (rows - 1) * 5000.0)
    assert lat <= -26.0 + 0.05  # the top row stops at the data's northern edge


def test_a_grid_whose_plan_exceeds_memory_is_refused_with_the_estimate(tmp_path):
    data = _data(tmp_path=tmp_path)
    grid = LocalGrid.centred_between((152.0, -27.0), (154.0, -28.0))
    # 300 km wide, 100 km tall of 200 m cells: 501 rows x 1501 columns, 368 bytes each with 8 actions
    need = 501 * 1501 * (8 * (8 * 4 + 4) + 10 * 8)
    with pytest.raises(DataError, match=rf"501 x 1501 plan \(8 actions\) needs about {need / 1e6:.0f} MB.*larger cell_size_m"):
        mission_grid(data, grid, [(-1e5, 0.0), (1e5, 0.0)], 200.0, 50e3, memory=MachineMemory(200 * 10**6, 10**9))
    _, _, shape = mission_grid(data, grid, [(-1e5, 0.0), (1e5, 0.0)], 200.0, 50e3, memory=MachineMemory(400 * 10**6, 10**9))
    assert shape == (501, 1501)


def test_projected_grid_is_the_identity_and_has_no_lonlat_without_crs():
    grid = LocalGrid.projected(None)
    x, y = grid.from_source(5.0, 7.0)
    assert (float(x), float(y)) == (5.0, 7.0)
    assert not grid.has_lonlat
    with pytest.raises(DataError, match="no coordinate reference system"):
        grid.to_lonlat(0.0, 0.0)


def test_projected_grid_with_a_crs_converts_to_lonlat():
    grid = LocalGrid.projected("EPSG:32756")
    lon, lat = grid.to_lonlat(500000.0, 10000000.0 - 3_000_000.0)
    assert float(lon) == pytest.approx(153.0, abs=1e-9)  # zone 56's central meridian
    assert float(lat) < -26.0


def test_resampling_a_projected_grid_needs_no_rotation():
    x = np.arange(0.0, 10001.0, 1000.0)
    y = np.arange(0.0, 8001.0, 1000.0)
    u = np.add.outer(0 * y, x / 1000.0)
    data = WindData(u, np.ones_like(u), None, None, y, x, False, "mem", "u", "v")
    local = resample_wind(
        data, LocalGrid.projected(), origin_x_m=250.0, origin_y_m=0.0, shape=(9, 10), cell_size_m=1000.0
    )
    xx, _ = local.wind.cell_centres_m()
    np.testing.assert_allclose(local.wind.u_mps, xx / 1000.0)
    np.testing.assert_allclose(local.wind.v_mps, 1.0)


def _max_turn_rad(axes, reference) -> float:
    ex, ey, nx, ny = (np.asarray(a) for a in axes)
    rex, rey, rnx, rny = (np.asarray(a) for a in reference)
    east = np.arctan2(ex * rey - ey * rex, ex * rex + ey * rey)
    north = np.arctan2(nx * rny - ny * rnx, nx * rnx + ny * rny)
    return float(np.max(np.abs([east, north])))


def test_a_large_mesh_gets_east_and_north_from_a_lattice_within_a_ten_thousandth_of_a_radian(monkeypatch):
    # a 2000 km LAEA grid (convergence of several degrees across it), mesh made "large" here
    monkeypatch.setattr(geo, "MESH_AXES_EXACT_POINTS", 100)
    monkeypatch.setattr(geo, "MESH_AXES_NODES", 17)
    crs = pyproj.CRS.from_proj4("+proj=laea +lat_0=-27.5 +lon_0=153.0 +datum=WGS84 +units=m +no_defs")
    grid = LocalGrid(is_geographic=False, source_crs_wkt=crs.to_wkt())
    x = np.linspace(-1.0e6, 1.0e6, 97)
    y = np.linspace(-0.8e6, 1.2e6, 83)
    mesh = grid.east_north_axes_on_mesh(x, y)
    exact = grid.east_north_axes(*np.meshgrid(x, y))
    assert mesh[0].shape == (83, 97)
    assert not np.array_equal(mesh[0], exact[0])  # interpolated, not projected point by point
    assert _max_turn_rad(mesh, exact) < geo.MESH_AXES_TOLERANCE_RAD
    turn = np.degrees(np.abs(np.arctan2(exact[2], exact[3])).max())
    assert turn > 3.0  # a grid whose north really turns


def test_a_mesh_over_a_pole_takes_every_point_exactly(monkeypatch):
    monkeypatch.setattr(geo, "MESH_AXES_EXACT_POINTS", 100)
    monkeypatch.setattr(geo, "MESH_AXES_NODES", 9)
    grid = LocalGrid(is_geographic=True, lon0_deg=10.0, lat0_deg=88.0)
    x = np.linspace(-500e3, 500e3, 41)
    mesh = grid.east_north_axes_on_mesh(x, x)
    exact = grid.east_north_axes(*np.meshgrid(x, x))
    for a, b in zip(mesh, exact):
        np.testing.assert_array_equal(a, b)


def test_members_on_one_mesh_share_its_lattice(monkeypatch):
    monkeypatch.setattr(geo, "MESH_AXES_EXACT_POINTS", 100)
    crs = pyproj.CRS.from_proj4("+proj=laea +lat_0=-27.5 +lon_0=153.0 +datum=WGS84 +units=m +no_defs")
    grid = LocalGrid(is_geographic=False, source_crs_wkt=crs.to_wkt())
    x, y = np.linspace(-2e5, 2e5, 31), np.linspace(0.0, 3e5, 29)
    first = grid.east_north_axes_on_mesh(x, y)
    calls = []
    monkeypatch.setattr(LocalGrid, "east_north_axes", lambda self, *a: calls.append(a) or None)
    again = grid.east_north_axes_on_mesh(x, y)  # no projection at all: from the kept lattice
    assert calls == []
    for a, b in zip(first, again):
        np.testing.assert_array_equal(a, b)


def _ground_error_m(lonlat, exact) -> float:
    d_lon = np.radians((lonlat[0] - exact[0] + 180.0) % 360.0 - 180.0) * np.cos(np.radians(exact[1]))
    return float((6_371_008.8 * np.hypot(d_lon, np.radians(lonlat[1] - exact[1]))).max())


@pytest.mark.parametrize("lon0", [153.0, 179.9])  # the second grid straddles the antimeridian
def test_a_large_mesh_gets_its_longitudes_and_latitudes_from_a_lattice_within_half_a_metre(monkeypatch, lon0):
    monkeypatch.setattr(geo, "MESH_AXES_EXACT_POINTS", 100)
    grid = LocalGrid(is_geographic=True, lon0_deg=lon0, lat0_deg=-27.5)
    x = np.linspace(-150e3, 150e3, 301)
    y = np.linspace(-100e3, 120e3, 223)
    lon, lat = grid.to_source_on_mesh(x, y)
    exact = grid.to_source(*np.meshgrid(x, y))
    assert lon.shape == (223, 301)
    assert not np.array_equal(lat, exact[1])  # interpolated, not projected point by point
    assert _ground_error_m((lon, lat), exact) < geo.MESH_SOURCE_TOLERANCE_M
    assert np.all((lon >= -180.0) & (lon < 180.0))


def test_a_mesh_too_coarse_for_its_lattice_is_projected_point_by_point(monkeypatch):
    monkeypatch.setattr(geo, "MESH_AXES_EXACT_POINTS", 100)
    monkeypatch.setattr(geo, "MESH_AXES_NODES", 3)
    monkeypatch.setattr(geo, "MESH_SOURCE_SPACING_M", 1e9)  # three nodes across 3000 km: metres off
    grid = LocalGrid(is_geographic=True, lon0_deg=10.0, lat0_deg=60.0)
    x = np.linspace(-1.5e6, 1.5e6, 61)
    lon, lat = grid.to_source_on_mesh(x, x)
    exact = grid.to_source(*np.meshgrid(x, x))
    np.testing.assert_array_equal(lon, exact[0])
    np.testing.assert_array_equal(lat, exact[1])


def test_the_compiled_rotation_on_the_lattice_gives_the_numpy_local_wind_bit_for_bit(tmp_path, monkeypatch):
    import windpath.inputs.geo as geo

    data = _data(tmp_path=tmp_path)
    grid = LocalGrid(is_geographic=True, lon0_deg=153.0, lat0_deg=-27.5)
    shape = (300, 310)  # past MESH_AXES_EXACT_POINTS: east and north come from the lattice

    def local_wind():
        fresh = LocalGrid(is_geographic=True, lon0_deg=153.0, lat0_deg=-27.5)
        return resample_wind(data, fresh, origin_x_m=-150e3, origin_y_m=-150e3, shape=shape, cell_size_m=1000.0).wind

    assert grid.east_north_lattice(np.arange(310.0) * 1e3, np.arange(300.0) * 1e3) is not None
    with_numpy = local_wind()
    monkeypatch.setattr(geo, "MESH_KERNEL_POINTS", 0)
    compiled = local_wind()
    np.testing.assert_array_equal(compiled.u_mps, with_numpy.u_mps)
    np.testing.assert_array_equal(compiled.v_mps, with_numpy.v_mps)
    assert np.abs(compiled.u_mps).max() > 0
