"""Missions that cannot be flown are refused in one line that says why, in the objective's terms."""

from __future__ import annotations

import json
import re
import textwrap

import numpy as np
import pytest

from cf_files import geographic, times, write

MISSION = """\
[wind]
file = "wind.nc"
[vehicle]
preset = "paper"
{vehicle}
[mission]
start = {{ lat = -27.5, lon = 152.0 }}
goal = {{ lat = -27.5, lon = 152.6 }}
{mission}
[planner]
objective = "{objective}"
cell_size_m = 4000.0
"""


def _files(tmp_path, *, u=5.0, v=0.0, objective="time", vehicle="", mission="", land_lon=None, steps=0):
    def u_func(la, lo):
        out = u + 0 * la
        if land_lon is not None:  # a strip of land (no data) from the south edge to the north edge
            out = np.where(np.abs(lo - land_lon) < 0.11, np.nan, out)
        return out

    lat = np.arange(-29.0, -25.99, 0.1)
    lon = np.arange(151.0, 153.61, 0.1)
    extra = [("time", times(steps, freq="1h"), {})] if steps else ()
    write(geographic(lat=lat, lon=lon, u_func=u_func, v_func=lambda la, lo: v + 0 * la, extra_dims=extra),
          tmp_path / "wind.nc")
    path = tmp_path / "m.toml"
    path.write_text(textwrap.dedent(MISSION.format(vehicle=vehicle, mission=mission, objective=objective)))
    return path


def _refused(run_cli, tmp_path, path) -> str:
    code, out, err = run_cli("plan", path, "--out", tmp_path / "out", "--quiet")
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and "Traceback" not in err
    assert not (tmp_path / "out" / "report.json").exists()
    return err


@pytest.mark.parametrize("objective", ["time", "paper", "energy"])
def test_wind_faster_than_the_airspeed_at_the_start_is_named(run_cli, tmp_path, objective):
    # 31 m/s from the east (toward the west) against the paper's 20 m/s aircraft flying east
    err = _refused(run_cli, tmp_path, _files(tmp_path, u=-31.0, objective=objective))
    assert "at the start the wind is 31 m/s, faster than the" in err
    assert "airspeed of 20 m/s" in err or "highest airspeed of" in err
    assert "goal_reward" not in err


@pytest.mark.parametrize("objective", ["time", "paper"])
def test_goal_cut_off_by_a_no_fly_wall_is_named(run_cli, tmp_path, objective):
    zones = {"type": "FeatureCollection", "features": [{
        "type": "Feature", "properties": {"name": "wall"},
        "geometry": {"type": "Polygon", "coordinates": [[[152.25, -35], [152.35, -35], [152.35, -20], [152.25, -20], [152.25, -35]]]},
    }]}
    (tmp_path / "zones.geojson").write_text(json.dumps(zones))
    err = _refused(run_cli, tmp_path, _files(tmp_path, objective=objective, mission='no_fly = "zones.geojson"'))
    assert re.search(r"the goal \[\d+, \d+\] is cut off from the start \[\d+, \d+\] by obstacles", err)
    assert "goal_reward" not in err


@pytest.mark.parametrize("steps", [0, 3])  # a forecast's later steps cannot open a way through land
def test_goal_cut_off_by_land_is_named(run_cli, tmp_path, steps):
    err = _refused(run_cli, tmp_path, _files(tmp_path, land_lon=152.3, steps=steps))
    assert re.search(r"the goal \[\d+, \d+\] is cut off from the start \[\d+, \d+\] by obstacles", err)


def test_flight_longer_than_the_battery_says_how_long_each_is(run_cli, tmp_path):
    # ~59 km at 20 m/s with a 5 m/s tailwind: about 40 min; the paper's 200 W on 50 Wh lasts 15 min
    err = _refused(run_cli, tmp_path, _files(tmp_path, vehicle="battery_wh = 50.0"))
    assert "the fastest route takes" in err and "longer than the battery lasts at cruise (15 min: 50 Wh at 200 W)" in err
    minutes = int(err.split("takes ", 1)[1].split(" min", 1)[0])
    assert 37 <= minutes <= 42


def test_energy_objective_names_the_battery_in_energy(run_cli, tmp_path):
    err = _refused(run_cli, tmp_path, _files(tmp_path, objective="energy", vehicle="battery_wh = 50.0"))
    assert "battery of 50 Wh is too small" in err
