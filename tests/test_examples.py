"""The example data script runs offline and the example missions load."""

from __future__ import annotations

import importlib.util
import shutil
from pathlib import Path

import netCDF4
import numpy as np
import pytest

from windpath.inputs.mission import load_mission

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


@pytest.fixture(scope="module")
def example_dir(tmp_path_factory):
    spec = importlib.util.spec_from_file_location("make_example_data", EXAMPLES / "make_example_data.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    out = tmp_path_factory.mktemp("examples")
    for item in list(EXAMPLES.glob("*.toml")) + list(EXAMPLES.glob("*.geojson")):
        shutil.copy(item, out / item.name)
    assert module.main(["--out", str(out / "data")]) == 0
    return out


def test_example_files_are_small_and_shaped_like_their_products(example_dir):
    wind = example_dir / "data" / "seq_wind_era5.nc"
    current = example_dir / "data" / "moreton_currents.nc"
    for path in (wind, current):
        assert path.stat().st_size < 1_000_000
    with netCDF4.Dataset(wind) as nc:
        assert nc["u10"].dimensions == ("valid_time", "number", "latitude", "longitude")
        assert nc["u10"].units == "m s**-1"
        assert np.all(np.diff(nc["latitude"][:]) < 0)  # north to south, as ERA5
    with netCDF4.Dataset(current) as nc:
        assert nc["uo"].standard_name == "eastward_sea_water_velocity"
        assert np.ma.count_masked(nc["uo"][:]) > 0  # land


@pytest.mark.parametrize("name", ["seq_aircraft.toml", "moreton_auv.toml", "moreton_glider.toml"])
def test_example_missions_load(example_dir, name):
    m = load_mission(example_dir / name)
    assert not m.blocked[m.start_cell] and not m.blocked[m.goal_cell]
    assert np.all(np.isfinite(m.wind.u_mps)) and np.all(np.isfinite(m.wind.sigma_direction_deg))
    assert m.start_lonlat is not None


def test_aircraft_example_uses_ensemble_spread_and_its_no_fly_zone(example_dir):
    m = load_mission(example_dir / "seq_aircraft.toml")
    assert m.wind_source.members == 10 and m.wind_source.sigma_speed == "ensemble"
    assert m.blocked_no_fly.any()
    assert m.wind.sigma_speed_mps.max() > 0


def test_auv_example_blocks_land(example_dir):
    m = load_mission(example_dir / "moreton_auv.toml")
    assert m.blocked_no_data.any()
    assert m.wind_source.level == pytest.approx(0.494)
    # The current outruns a glider somewhere: such cells must still be finite numbers.
    g = load_mission(example_dir / "moreton_glider.toml")
    assert g.wind.speed_mps.max() > g.vehicle.airspeed_mps


def test_a_plan_on_the_auv_example_reaches_the_goal_without_crossing_land(example_dir):
    from windpath.objectives.paper import build_paper_mdp
    from windpath.paths.walk import most_likely_path
    from windpath.solvers import value_iteration

    m = load_mission(example_dir / "moreton_auv.toml")
    mdp = build_paper_mdp(m.wind, m.vehicle, m.goal_cell, m.planner.paper_objective(), m.blocked)
    path = most_likely_path(mdp, value_iteration(mdp, tolerance=1e-6), m.start_cell)
    assert path.reached
    rows, cols = path.cells[:, 0], path.cells[:, 1]
    assert not m.blocked[rows, cols].any()
    lon, lat = m.cell_lonlat(path.cells[-1:])
    assert abs(lon[0] - 153.80) < 0.02 and abs(lat[0] + 27.35) < 0.02


def test_example_missions_name_their_vehicle_and_height(example_dir):
    aircraft = load_mission(example_dir / "seq_aircraft.toml")
    auv = load_mission(example_dir / "moreton_auv.toml")
    glider = load_mission(example_dir / "moreton_glider.toml")
    assert (aircraft.vehicle.kind, aircraft.altitude_m, aircraft.depth_m) == ("fixed-wing", 100.0, None)
    assert (auv.vehicle.kind, auv.vehicle.medium, auv.depth_m) == ("auv", "water", 0.5)
    assert glider.vehicle.kind == "glider" and glider.name == "glider-eac-south"
