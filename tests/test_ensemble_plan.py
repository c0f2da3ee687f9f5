"""Ensemble forecasts planned member by member: the robust route, the risk, the choice, the files."""

import dataclasses
import importlib
import json
import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from PIL import Image

from ensemble_files import (
    AIRSPEED_MPS,
    BAND_HALF_WIDTH_M,
    GOAL_M,
    HEADWIND_MPS,
    START_M,
    calm_member,
    headwind_member,
    uniform_member,
    write_ensemble,
    write_mission,
)
from windpath.errors import DataError, InvalidParameterError
from windpath.evaluation.ensemble import FlightSpread
from windpath.inputs.mission import load_mission
from windpath.inputs.windfile.loader import load_wind_members
from windpath.workflows.ensemble import choose
from windpath.workflows.mission import plan_mission_ensemble

STRAIGHT_M = GOAL_M[0] - START_M[0]  # 15 km due east


@pytest.fixture(scope="module")
def agreeing(tmp_path_factory):
    """Three members with the same uniform wind (3 m/s east, 2 m/s north)."""
    mission = load_mission(write_mission(tmp_path_factory.mktemp("agree"), [uniform_member(3.0, 2.0)] * 3))
    return plan_mission_ensemble(mission)


@pytest.fixture(scope="module")
def split_mission(tmp_path_factory):
    """Four members: two with a headwind band over the straight line, two calm."""
    return load_mission(write_mission(tmp_path_factory.mktemp("split"), [headwind_member(), calm_member()] * 2))


@pytest.fixture(scope="module")
def split(split_mission):
    return plan_mission_ensemble(split_mission)


def _max_offset_m(candidate) -> float:
    return float(np.abs(candidate.route.points_m[:, 1] - START_M[1]).max())


def test_the_loader_reads_every_member_and_their_mean(tmp_path):
    members = [uniform_member(1.0, -2.0), uniform_member(3.0, 0.0), headwind_member()]
    path = write_ensemble(tmp_path / "e.nc", members)
    mean, each = load_wind_members(path)
    assert [m.member_used for m in each] == [0, 1, 2] and mean.members == 3
    for data, (u, v) in zip(each, members):
        np.testing.assert_array_equal(data.u_mps, u)
        np.testing.assert_array_equal(data.v_mps, v)
    np.testing.assert_allclose(mean.u_mps, np.mean([m[0] for m in members], axis=0))
    assert mean.sigma_speed_source == "ensemble"


def test_members_that_agree_give_one_route_and_a_spread_of_zero(agreeing):
    assert agreeing.n_distinct_routes == 1
    # crabbing due east at 15 m/s with 2 m/s across and 3 m/s along: 3 + sqrt(15² − 2²) m/s
    expected_s = STRAIGHT_M / (3.0 + math.sqrt(AIRSPEED_MPS**2 - 2.0**2))
    for c in agreeing.candidates:
        assert c.spread.time_spread_s == 0.0 and c.spread.time_s["worst"] == c.spread.time_s["mean"]
        assert c.spread.arrival_share == 1.0
        assert c.spread.time_s["p50"] == pytest.approx(expected_s, rel=1e-9)
    assert agreeing.chosen == "robust"
    for stat in ("mean", "p95", "worst"):  # the statistics do not differ, so neither does the choice
        assert choose(agreeing.candidates, stat).name == "robust"


def test_half_the_members_with_a_headwind_the_p95_choice_flies_round_it(split):
    robust = split.candidate("robust")
    # the members' paths split evenly, so the most visited cells include the straight line's
    assert _max_offset_m(robust) < 1.0
    in_headwind = STRAIGHT_M / (AIRSPEED_MPS - HEADWIND_MPS)
    np.testing.assert_allclose(robust.times_s, [in_headwind, STRAIGHT_M / AIRSPEED_MPS] * 2, rtol=1e-9)
    chosen = split.candidate(split.chosen)
    assert split.choice == "p95" and split.chosen.startswith("member_")
    assert _max_offset_m(chosen) > BAND_HALF_WIDTH_M  # round the band
    assert chosen.spread.time_s["p95"] < robust.spread.time_s["p95"]
    assert "95th-percentile" in split.why and chosen.label in split.why


def test_with_an_arrival_radius_every_candidate_ends_on_the_circle_and_is_timed_to_it(tmp_path):
    radius = 3000.0
    members = [headwind_member(), calm_member()] * 2
    mission = load_mission(write_mission(tmp_path, members, extra_mission=f"arrival_radius_m = {radius}\n"))
    result = plan_mission_ensemble(mission)
    for name in ("robust", "mean_field", result.chosen):
        end = result.candidate(name).route.points_m[-1]
        assert np.hypot(*(end - np.asarray(GOAL_M))) == pytest.approx(radius, rel=1e-9)
    robust = result.candidate("robust")
    flown = STRAIGHT_M - radius
    np.testing.assert_allclose(robust.times_s, [flown / (AIRSPEED_MPS - HEADWIND_MPS), flown / AIRSPEED_MPS] * 2,
                               rtol=1e-9)


def test_ensemble_choice_changes_the_route_only_where_the_statistics_differ(split):
    detour = choose(split.candidates, "p95")
    straight = choose(split.candidates, "mean")
    # the straight line is better on average (1000 s and 3000 s), the detour in the worst members
    assert straight.spread.time_s["mean"] < detour.spread.time_s["mean"]
    assert detour.spread.time_s["worst"] < straight.spread.time_s["worst"]
    assert straight.name == "robust" and _max_offset_m(straight) < 1.0
    assert choose(split.candidates, "worst").same_as == detour.same_as


def test_a_route_that_fails_in_a_member_loses_to_one_that_always_arrives(split):
    worse = split.candidates[0]
    # faster than anything at every statistic, but it does not arrive in the last member
    spread = FlightSpread(arrived=np.array([True, True, True, False]), time_s={k: 1.0 for k in worse.spread.time_s},
                          energy_wh=worse.spread.energy_wh, worst_battery_margin_wh=0.0)
    failing = dataclasses.replace(worse, name="failing", spread=spread)
    for stat in ("mean", "p95", "worst"):
        assert choose([failing, worse], stat).name == worse.name


def test_members_run_in_this_process_and_on_one_and_two_workers_give_the_same_plan(split_mission, split):
    distributed = pytest.importorskip("distributed")
    for workers in (1, 2):
        with distributed.LocalCluster(n_workers=workers, threads_per_worker=1, processes=False,
                                      dashboard_address=":0") as cluster, distributed.Client(cluster) as client:
            other = plan_mission_ensemble(split_mission, scheduler=client)
        assert other.chosen == split.chosen
        for a, b in zip(split.candidates, other.candidates):
            assert a.name == b.name and a.same_as == b.same_as
            np.testing.assert_array_equal(a.route.points_m, b.route.points_m)
            np.testing.assert_array_equal(a.times_s, b.times_s)
        np.testing.assert_array_equal(split.visit_counts, other.visit_counts)


def test_progress_counts_each_member(split_mission):
    stages = []

    class Recorder:
        def stage(self, description, total=None):
            import contextlib

            @contextlib.contextmanager
            def cm():
                record = [description, total, 0]
                stages.append(record)

                class Bar:
                    def advance(self, n=1):
                        record[2] += n

                yield Bar()

            return cm()

    plan_mission_ensemble(split_mission, progress=Recorder())
    members = [s for s in stages if s[0].startswith("Planning 4 ensemble members")]
    assert members == [["Planning 4 ensemble members", 4, 4]]


# ---- the command -------------------------------------------------------------------------------
@pytest.fixture
def cli_main():
    return importlib.import_module("windpath.cli.main").main


def test_plan_command_writes_the_chosen_route_members_risk_and_pictures(cli_main, tmp_path, capsys, monkeypatch):
    plan_cli = importlib.import_module("windpath.cli.plan")
    written_from = []

    def spy(result, *args, ensemble=None, **kwargs):
        written_from.append((result, ensemble))
        return real(result, *args, ensemble=ensemble, **kwargs)

    real = plan_cli.write_plan_files
    monkeypatch.setattr(plan_cli, "write_plan_files", spy)
    mission = write_mission(tmp_path, [headwind_member(), calm_member()] * 2, choice="mean", crs=True)
    out = tmp_path / "out"
    assert cli_main(["plan", mission, "--out", str(out)]) == 0
    # written from plans that no longer hold the MDP (nearly all of a plan's memory)
    ((result, ensemble),) = written_from
    assert result.mdp is None and ensemble.plan.mdp is None and ensemble.mean_plan.mdp is None
    assert "ensemble: robust route written (best mean of 4 members)" in capsys.readouterr().out
    report = json.loads((out / "report.json").read_text())
    assert report["ensemble_choice"]["statistic"] == "mean" and report["ensemble_choice"]["chosen"] == "robust"
    assert len(report["members"]) == 4
    head, calm = report["members"][0], report["members"][1]
    # the file's east / north winds are turned onto the projection's grid axes (its meridian
    # convergence, a fraction of a degree here): the headwind is not exactly along the route
    assert head["robust_time_s"] == pytest.approx(STRAIGHT_M / (AIRSPEED_MPS - HEADWIND_MPS), rel=1e-6)
    assert calm["own_time_s"] == pytest.approx(STRAIGHT_M / AIRSPEED_MPS, rel=1e-6)
    assert head["own_time_s"] < head["robust_time_s"] and head["robust_arrives"] is True
    robust = report["ensemble_summary"]["robust"]
    assert set(robust["time_s"]) == {"mean", "p5", "p50", "p95", "worst"} and robust["arrival_share"] == 1.0
    assert robust["time_s"]["mean"] == pytest.approx(0.5 * (STRAIGHT_M / 5.0 + STRAIGHT_M / 15.0), rel=1e-6)
    assert robust["battery_margin_worst_member_wh"] is None  # no battery limit
    assert report["ensemble_summary"]["member_1"]["same_route_as"] == "robust"
    # the route written is the straight line: two waypoints, in the QGC plan as well
    assert len(report["waypoints"]) == 2
    items = json.loads((out / "mission.plan").read_text())["mission"]["items"]
    assert len([i for i in items if i.get("command") == 16]) == 2
    for name in ("ensemble_visits.png", "ensemble_times.png", "map.png"):
        with Image.open(out / name) as image:
            assert image.format == "PNG"
    html = (out / "map.html").read_text()
    assert html.count("windpath-member-route") == 4  # a layer per member
    assert "## Ensemble" in (out / "report.md").read_text()
    ET.fromstring((out / "path.kml").read_bytes())  # still a well-formed file


def test_workers_without_a_local_cluster_is_refused(cli_main, tmp_path, capsys):
    mission = write_mission(tmp_path, [calm_member()] * 2)
    assert cli_main(["plan", mission, "--out", str(tmp_path / "out"), "--workers", "2"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--scheduler local" in err
    assert not (tmp_path / "out").exists()


def test_a_scheduler_for_a_mission_without_members_is_refused(cli_main, tmp_path, capsys):
    mission = write_mission(tmp_path, [calm_member()] * 2, ensemble="spread")
    assert cli_main(["plan", mission, "--out", str(tmp_path / "out"), "--scheduler", "local"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and 'ensemble = "members"' in err
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())


def test_members_asked_of_a_file_with_one_member_is_a_data_error(tmp_path):
    path = write_mission(tmp_path, [calm_member()])
    with pytest.raises(DataError, match="one member"):
        load_mission(path)


def test_an_unknown_ensemble_choice_is_refused(tmp_path):
    path = write_mission(tmp_path, [calm_member()] * 2, choice="median")
    with pytest.raises(DataError, match="ensemble_choice must be one of mean, p95, worst"):
        load_mission(path)


def test_plan_mission_ensemble_needs_members(split_mission):
    with pytest.raises(InvalidParameterError, match="no ensemble members"):
        plan_mission_ensemble(dataclasses.replace(split_mission, member_winds=()))


def test_members_that_would_not_fit_in_memory_are_refused_before_resampling(tmp_path, monkeypatch):
    from windpath.inputs.windfile import memory as memory_module
    from windpath.inputs.windfile.memory import MachineMemory

    # 40 members on 250 m cells: about 11 MB of member fields, more than the 7 MB said to be free
    # (the file's read and the mean's plan need less)
    path = write_mission(tmp_path, [calm_member()] * 40)
    text = open(path).read().replace("cell_size_m = 1000.0", "cell_size_m = 250.0")
    open(path, "w").write(text)
    monkeypatch.setattr(memory_module, "machine_memory", lambda: MachineMemory(available=7 * 10**6, total=8 * 10**9))
    with pytest.raises(DataError, match="holding 40 ensemble members on a"):
        load_mission(path)


def test_a_member_the_vehicle_cannot_fly_is_reported_and_counts_against_every_route(tmp_path):
    storm = uniform_member(-20.0, 0.0)  # a 20 m/s wind against a 15 m/s aircraft: no way east
    mission = load_mission(write_mission(tmp_path, [calm_member(), calm_member(), storm]))
    result = plan_mission_ensemble(mission)
    assert [m.reached for m in result.members] == [True, True, False]
    assert "faster than the airspeed" in result.members[2].failure
    for c in result.candidates:
        assert c.spread.arrival_share == pytest.approx(2 / 3) and math.isinf(c.times_s[2])
        assert math.isinf(c.spread.time_s["mean"]) and math.isinf(c.spread.time_s["worst"])
        assert c.spread.time_s["p5"] == pytest.approx(STRAIGHT_M / AIRSPEED_MPS, rel=1e-9)
