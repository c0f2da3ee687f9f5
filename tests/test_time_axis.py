"""Missions planned through the forecast's time axis: the time-expanded plan, its departure
window, the forecast times it used and a flight that outlasts the forecast."""

from __future__ import annotations

import json
import textwrap

import numpy as np
import pandas as pd
import pytest

from cf_files import geographic, write
from windpath.inputs.mission import load_mission
from windpath.workflows.mission import mission_problem, plan_mission
from windpath.workflows.plan import plan

AIRSPEED = 20.0  # the paper's aircraft

MISSION = """\
[wind]
file = "wind.nc"
[vehicle]
preset = "paper"
[mission]
start = {{ lat = -27.5, lon = 152.0 }}
goal = {{ lat = -27.5, lon = 152.6 }}
{mission}
[planner]
objective = "{objective}"
cell_size_m = 3000.0
"""


def _files(tmp_path, steps: dict[str, float], *, mission="", objective="time"):
    """A file whose wind blows east at ``steps[time]`` m/s everywhere, and a mission flying due east."""
    stamps = pd.to_datetime(list(steps))
    ds = geographic(lat=np.arange(-28.5, -26.49, 0.25), lon=np.arange(151.5, 153.11, 0.25),
                    extra_dims=[("time", stamps, {})])
    ds["u"].values[:] = np.array(list(steps.values()))[:, None, None]
    ds["v"].values[:] = 0.0
    write(ds, tmp_path / "wind.nc")
    path = tmp_path / "m.toml"
    path.write_text(textwrap.dedent(MISSION.format(mission=mission, objective=objective)))
    return path


def _distance(mission) -> float:
    return float(np.hypot(*np.subtract(mission.goal_xy_m, mission.start_xy_m)))


RAMP = {  # a 10 m/s headwind turning into a 10 m/s tailwind over the first half hour
    "2026-12-14T00:00": -10.0, "2026-12-14T00:30": 10.0, "2026-12-14T01:00": 10.0, "2026-12-14T02:00": 10.0,
}


@pytest.fixture(scope="module")
def ramp(tmp_path_factory):
    folder = tmp_path_factory.mktemp("ramp")
    mission = load_mission(_files(folder, RAMP))
    return mission, plan_mission(mission)


def test_a_flight_across_steps_is_planned_through_them_and_timed_as_flown(ramp):
    mission, result = ramp
    assert result.time_axis.planner == "time-expanded" and result.solution.method == "time_expanded"
    # by hand: x(t) = ∫ (V + u(t)) dt; over the ramp's 1800 s u averages 0, so 36 km are flown,
    # the rest at V + 10 m/s
    expected = 1800.0 + (_distance(mission) - AIRSPEED * 1800.0) / (AIRSPEED + 10.0)
    assert result.time_s == pytest.approx(expected, rel=2e-3)
    # the first step alone holds the headwind all the way: three times slower
    first = plan(mission_problem(mission))
    assert first.time_s == pytest.approx(_distance(mission) / (AIRSPEED - 10.0), rel=2e-3)
    assert result.time_s < 0.45 * first.time_s
    assert result.time_axis.departure == "2026-12-14T00:00:00Z"
    assert result.time_axis.times_used == ("2026-12-14T00:00:00Z", "2026-12-14T00:30:00Z", "2026-12-14T01:00:00Z")
    assert result.time_axis.warnings == ()


def test_a_straight_route_through_still_air_is_not_refused_over_a_rounding_difference(tmp_path):
    # the grid path and its straight shortcut take the same time to the last digit or two: the
    # straight line is flown, not the grid's 21 cell centres
    still = dict.fromkeys(("2026-12-14T00:00", "2026-12-14T00:30", "2026-12-14T01:00", "2026-12-14T02:00"), 0.0)
    mission = load_mission(_files(tmp_path, still))
    result = plan_mission(mission)
    assert result.time_axis.planner == "time-expanded"
    assert result.route.stage != "grid" and len(result.route_m) == 2 and result.route.notes == ()
    assert result.time_s == pytest.approx(_distance(mission) / AIRSPEED, rel=1e-9)


def test_report_lists_the_times_used_and_no_warnings(ramp, tmp_path):
    from windpath.outputs.plan_files import write_plan_outputs

    mission, result = ramp
    write_plan_outputs(result, mission, tmp_path / "out")
    report = json.loads((tmp_path / "out" / "report.json").read_text())
    assert report["wind_source"]["times_used"] == list(result.time_axis.times_used)
    assert report["warnings"] == [] and report["time_planner"] == "time-expanded"
    assert report["path_time_s"] == pytest.approx(result.time_s)


def test_departure_window_picks_the_departure_with_the_tailwind(tmp_path):
    steps = {"2026-12-14T00:00": -10.0, "2026-12-14T01:00": -10.0, "2026-12-14T02:00": 10.0,
             "2026-12-14T04:00": 10.0}
    window = 'departure_window = { earliest = 2026-12-14T00:00:00Z, latest = 2026-12-14T02:30:00Z }'
    mission = load_mission(_files(tmp_path, steps, mission=window))
    result = plan_mission(mission)
    leave = pd.Timestamp(result.time_axis.departure.rstrip("Z"))
    # every departure from 02:00 on flies the tailwind all the way; any earlier one meets the headwind
    assert pd.Timestamp("2026-12-14T02:00") <= leave <= pd.Timestamp("2026-12-14T02:30")
    assert result.time_s == pytest.approx(_distance(mission) / (AIRSPEED + 10.0), rel=2e-3)
    assert result.time_axis.departure_window == ("2026-12-14T00:00:00Z", "2026-12-14T02:30:00Z")


def test_a_window_reports_the_first_step_the_flight_meets_not_the_one_before_the_window(tmp_path, run_cli):
    steps = {"2026-12-14T00:00": -10.0, "2026-12-14T03:00": -10.0, "2026-12-14T06:00": 10.0, "2026-12-14T09:00": 10.0}
    window = 'departure_window = { earliest = 2026-12-14T01:00:00Z, latest = 2026-12-14T05:00:00Z }'
    code, _, err = run_cli("plan", _files(tmp_path, steps, mission=window), "--out", tmp_path / "out", "--quiet")
    assert code == 0, err
    report = json.loads((tmp_path / "out" / "report.json").read_text())
    assert report["departure"] >= "2026-12-14T03:00:00Z"  # as late as it may: the tailwind comes at 06:00
    assert report["times_used"][0] == "2026-12-14T03:00:00Z"
    assert report["wind_time_used"] == report["wind_source"]["time_used"] == "2026-12-14T03:00:00Z"


def test_a_flight_that_outlasts_the_forecast_holds_the_last_step_and_says_so(tmp_path, run_cli):
    steps = {"2026-12-14T00:00": 10.0, "2026-12-14T01:00": 10.0, "2026-12-14T02:00": 10.0}
    path = _files(tmp_path, steps, mission="departure = 2026-12-14T01:50:00Z")
    code, _, err = run_cli("plan", path, "--out", tmp_path / "out", "--quiet")
    assert code == 0
    report = json.loads((tmp_path / "out" / "report.json").read_text())
    flight = report["path_time_s"]
    assert flight == pytest.approx(_distance(load_mission(path)) / (AIRSPEED + 10.0), rel=2e-3)
    held_min = round((flight - 600.0) / 60.0)  # leaves 10 min before the last step
    assert len(report["warnings"]) == 1
    warning = report["warnings"][0]
    assert "after the forecast's last step 2026-12-14T02:00:00Z" in warning and f"last {held_min} min" in warning
    assert err == f"windpath plan: warning: {warning}\n"


@pytest.mark.parametrize("key, window", [
    ("latest", "{ earliest = 2026-12-14T00:00:00Z, latest = 2026-12-15T00:00:00Z }"),
    ("earliest", "{ earliest = 2026-12-13T00:00:00Z, latest = 2026-12-14T01:00:00Z }"),
])
def test_a_departure_window_outside_the_file_is_refused_naming_its_end(tmp_path, run_cli, key, window):
    code, _, err = run_cli("plan", _files(tmp_path, RAMP, mission=f"departure_window = {window}"), "--out", tmp_path / "out")
    assert code == 2 and err.count("\n") == 1
    value = "2026-12-15T00:00:00Z" if key == "latest" else "2026-12-13T00:00:00Z"
    assert f"[mission] departure_window.{key} {value} is outside the file's times 2026-12-14T00:00:00Z .. " in err
    assert not (tmp_path / "out").exists()


def _fly(forecast, points_m, departure_s, dt=4.0) -> float:
    """Seconds to fly ``points_m`` holding each track, by small steps in time through the wind
    interpolated (scipy) bilinearly between cell centres and linearly between forecast steps."""
    from scipy.interpolate import RegularGridInterpolator

    first = forecast.fields[0]
    rows, cols = first.shape
    xs = first.cell_centre_m(np.stack([np.zeros(cols, int), np.arange(cols)], axis=1))[:, 0]
    ys = first.cell_centre_m(np.stack([np.arange(rows), np.zeros(rows, int)], axis=1))[:, 1]
    uv = np.stack([np.stack([f.u_mps, f.v_mps], axis=-1) for f in forecast.fields])
    wind = RegularGridInterpolator((forecast.times_s, ys, xs), uv, bounds_error=False, fill_value=None)
    t = float(departure_s)
    for p0, p1 in zip(points_m[:-1], points_m[1:]):
        length = float(np.hypot(*(p1 - p0)))
        d = (p1 - p0) / length
        s = 0.0
        while s < length:
            p = p0 + s * d
            w = wind([[np.clip(t, forecast.times_s[0], forecast.times_s[-1]), p[1], p[0]]])[0]
            along, cross = w @ d, w[0] * d[1] - w[1] * d[0]
            g = along + np.sqrt(AIRSPEED**2 - cross**2)
            step = min(dt, (length - s) / g)
            s += g * step
            t += step
    return t - departure_s


def test_a_wind_that_turns_mid_flight_is_planned_through_and_beats_the_first_step_plan(tmp_path):
    """A wall with a way round north and south: at the departure the north has a 15 m/s headwind,
    a quarter of an hour later the south has it.  The first step sends the aircraft south into
    what becomes the headwind; the plan through the steps goes north."""
    stamps = ["2026-12-14T00:00", "2026-12-14T00:15", "2026-12-14T01:00", "2026-12-14T03:00"]
    lat, lon = np.arange(-28.0, -26.99, 0.05), np.arange(151.7, 152.91, 0.05)
    ds = geographic(lat=lat, lon=lon, extra_dims=[("time", pd.to_datetime(stamps), {})])
    north = 0.5 * (1 + np.tanh((lat[:, None] + 0 * lon[None, :] + 27.5) / 0.03))
    ds["u"].values[:] = np.stack([-15 * north] + [-15 * (1 - north)] * 3)
    ds["v"].values[:] = 0.0
    write(ds, tmp_path / "wind.nc")
    wall = [[152.28, -27.62], [152.32, -27.62], [152.32, -27.38], [152.28, -27.38], [152.28, -27.62]]
    (tmp_path / "zones.geojson").write_text(json.dumps({"type": "FeatureCollection", "features": [
        {"type": "Feature", "properties": {}, "geometry": {"type": "Polygon", "coordinates": [wall]}}]}))
    path = tmp_path / "m.toml"
    path.write_text(textwrap.dedent(MISSION.format(mission='no_fly = "zones.geojson"', objective="time")))
    mission = load_mission(path)
    steps = mission.forecast.forecast
    result = plan_mission(mission)
    first = plan(mission_problem(mission))
    assert result.time_axis.planner == "time-expanded"
    # the wall spans y = ±13 km: the first-step route passes south of it, the plan through the steps north
    assert first.route_m[:, 1].min() < -10e3 and first.route_m[:, 1].max() < 10e3
    assert result.route_m[:, 1].max() > 10e3 and result.route_m[:, 1].min() > -10e3
    through = _fly(steps, result.route_m, steps.start_s)
    assert result.time_s == pytest.approx(through, rel=5e-3)
    assert through < 0.6 * _fly(steps, first.route_m, steps.start_s)


def test_a_short_flight_in_a_long_forecast_reads_only_its_own_step(tmp_path, monkeypatch):
    import windpath.inputs.forecast_steps as steps_module

    reads = []
    real = steps_module.load_wind
    monkeypatch.setattr(steps_module, "load_wind", lambda *a, **k: reads.append(k["departure"]) or real(*a, **k))
    steps = {f"2026-12-{day}T{hour:02d}:00": 10.0 for day in (14, 15) for hour in range(0, 24, 6)}
    mission = load_mission(_files(tmp_path, steps, mission="departure = 2026-12-14T06:00:00Z"))
    result = plan_mission(mission)  # about 33 min, well before the next step
    assert result.time_axis.planner == "one step" and reads == []
    assert result.time_axis.times_used == ("2026-12-14T06:00:00Z",)
    assert len(mission.forecast.times) == 7  # 06:00 on the 14th to 18:00 on the 15th, read when needed


def test_the_paper_objective_plans_in_one_step_and_says_the_flight_spans_more(tmp_path):
    result = plan_mission(load_mission(_files(tmp_path, RAMP, objective="paper")))
    assert result.time_axis.planner == "one step"
    assert result.time_axis.times_used == ("2026-12-14T00:00:00Z",)
    assert len(result.time_axis.warnings) == 1
    assert 'the paper objective plans in the wind of one forecast step (2026-12-14T00:00:00Z)' in result.time_axis.warnings[0]


def test_a_departure_window_needs_the_time_objective(tmp_path, run_cli):
    window = 'departure_window = { earliest = 2026-12-14T00:00:00Z, latest = 2026-12-14T01:00:00Z }'
    code, _, err = run_cli("plan", _files(tmp_path, RAMP, mission=window, objective="paper"), "--out", tmp_path / "o")
    assert code == 2 and err.count("\n") == 1 and 'needs objective = "time"' in err


def test_a_plan_through_the_forecast_ends_at_its_arrival_radius(tmp_path):
    radius = 6_000.0
    mission = load_mission(_files(tmp_path, RAMP, mission=f"arrival_radius_m = {radius}"))
    result = plan_mission(mission)
    assert result.time_axis.planner == "time-expanded"
    assert np.hypot(*np.subtract(result.route_m[-1], mission.goal_xy_m)) == pytest.approx(radius, rel=1e-9)
    # by hand, as above, with the last 6 km not flown (all of them at V + 10 m/s)
    expected = 1800.0 + (_distance(mission) - radius - AIRSPEED * 1800.0) / (AIRSPEED + 10.0)
    assert result.time_s == pytest.approx(expected, rel=2e-3)
