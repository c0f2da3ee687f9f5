import json
import os
import xml.etree.ElementTree as ET
from dataclasses import replace

import numpy as np
import pytest
import shapely

from mission_standin import standin_mission
from windpath.errors import InvalidParameterError, OutputError, UnreachableGoalError
from windpath.evaluation.timing import time_along_polyline
from windpath.inputs.mission import PlannerSettings
from windpath.objectives.paper import PaperObjective, build_paper_mdp
from windpath.outputs import plan_files
from windpath.outputs.plan_files import OUTPUT_FILES, write_plan_outputs
from windpath.outputs.route import route_lonlat
from windpath.paths.walk import most_likely_path, path_is_connected
from windpath.solvers import value_iteration
from windpath.wind.field import WindField
from windpath.workflows.mission import mission_settings, plan_mission


@pytest.fixture(scope="module")
def mission():
    return standin_mission()


@pytest.fixture(scope="module")
def plan(mission):
    return plan_mission(mission)


def test_plan_matches_solving_the_paper_mdp_by_hand(mission, plan):
    objective = PaperObjective(discount=0.95, goal_reward=1000.0, sigma_omega_deg=20.0)
    mdp = build_paper_mdp(mission.wind, mission.vehicle, mission.goal_cell, objective, mission.blocked)
    path = most_likely_path(mdp, value_iteration(mdp), mission.start_cell)
    assert plan.objective == "paper" and plan.settings.objective == objective
    assert np.array_equal(plan.path.cells, path.cells)
    assert plan.reached and path_is_connected(plan.path.cells)


def test_plan_avoids_the_no_fly_cells(mission, plan):
    assert not mission.blocked[plan.path.cells[:, 0], plan.path.cells[:, 1]].any()


def test_the_route_is_timed_as_flown_and_beats_the_grid_path(mission, plan):
    t = time_along_polyline(mission.wind, mission.vehicle, plan.route_m, wind_model="interpolated").time_s
    assert t == pytest.approx(plan.time_s, rel=1e-12)
    assert plan.time_s < plan.grid_timing.time_s
    straight = plan.straight_line_timing.time_s
    assert plan.efficiency_pct == pytest.approx(100 * (straight - plan.time_s) / straight)
    assert plan.energy_wh == pytest.approx(mission.vehicle.cruise_power_w * plan.time_s / 3600)


def test_route_starts_and_ends_at_the_mission_points(mission, plan):
    assert plan.route_m[0].tolist() == list(mission.start_xy_m)
    assert plan.route_m[-1].tolist() == list(mission.goal_xy_m)
    lonlat, note = route_lonlat(mission.grid, plan.route_m)
    lon, lat = mission.grid.to_lonlat(plan.route_m[:, 0], plan.route_m[:, 1])
    assert note == "" and np.array_equal(lonlat, np.stack([lon, lat], axis=1))
    assert lonlat[0].tolist() == pytest.approx(list(mission.start_lonlat), abs=1e-9)
    assert lonlat[-1].tolist() == pytest.approx(list(mission.goal_lonlat), abs=1e-9)


def test_written_outputs_agree_with_each_other(mission, plan, tmp_path):
    written = write_plan_outputs(plan, mission, tmp_path / "out")
    assert sorted(p.name for p in written) == sorted(OUTPUT_FILES)
    assert sorted(os.listdir(tmp_path / "out")) == sorted(OUTPUT_FILES)  # no temp folder left
    report = json.loads((tmp_path / "out" / "report.json").read_text())
    for key in ("reached", "path_time_s", "straight_line_time_s", "efficiency_pct", "energy_wh", "timings_s"):
        assert key in report
    assert report["solver"]["method"] == plan.solution.method and report["route_stage"] == "refined"
    assert report["reached"] is True and report["path_time_s"] == pytest.approx(plan.time_s)
    assert report["wind_time_used"] == mission.wind_time_used
    assert report["planner"]["objective"] == "paper" and report["objective_settings"]["discount"] == 0.95
    geo = json.loads((tmp_path / "out" / "path.geojson").read_text())
    line = [c[:2] for c in geo["features"][0]["geometry"]["coordinates"]]
    assert line == [[wp["lon"], wp["lat"]] for wp in report["waypoints"]]
    plan_doc = json.loads((tmp_path / "out" / "mission.plan").read_text())
    items = [it for it in plan_doc["mission"]["items"] if it["command"] == 16]
    assert [it["params"][4:6] for it in items] == [[wp["lat"], wp["lon"]] for wp in report["waypoints"]]
    assert len(plan_doc["geoFence"]["polygons"]) == 1
    gpx = ET.parse(tmp_path / "out" / "path.gpx").getroot()
    assert len(gpx.findall("{http://www.topografix.com/GPX/1/1}rte/{http://www.topografix.com/GPX/1/1}rtept")) == len(
        report["waypoints"]
    )
    md = (tmp_path / "out" / "report.md").read_text()
    assert "paper" in md and f"{plan.time_s:.1f} s" in md


def test_existing_output_folder_keeps_other_files(mission, plan, tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    write_plan_outputs(plan, mission, out)
    assert (out / "notes.txt").read_text() == "mine" and (out / "mission.plan").exists()


def test_failed_write_leaves_nothing(mission, plan, tmp_path, monkeypatch):
    def broken(layers, path):
        raise RuntimeError("rendering failed")

    monkeypatch.setattr(plan_files, "write_map_html", broken)
    with pytest.raises(RuntimeError):
        write_plan_outputs(plan, mission, tmp_path / "out")
    assert not (tmp_path / "out").exists()


def test_output_folder_that_is_a_file_is_an_output_error(mission, plan, tmp_path):
    blocker = tmp_path / "taken"
    blocker.write_text("a file, not a folder")
    with pytest.raises(OutputError, match="output folder"):
        write_plan_outputs(plan, mission, blocker)
    with pytest.raises(OutputError):
        write_plan_outputs(plan, mission, blocker / "sub")
    assert blocker.read_text() == "a file, not a folder"


def test_projected_mission_writes_metres_and_says_what_it_skipped(tmp_path):
    mission = standin_mission(geographic=False)
    plan = plan_mission(mission)
    lonlat, note = route_lonlat(mission.grid, plan.route_m)
    assert lonlat is None and "longitude" in note
    written = {p.name for p in write_plan_outputs(plan, mission, tmp_path / "out")}
    assert written == {"report.json", "report.md", "map.png"}
    report = json.loads((tmp_path / "out" / "report.json").read_text())
    assert set(report["waypoints"][0]) == {"x_m", "y_m", "airspeed_to_next_mps"}
    assert set(report["waypoints"][-1]) == {"x_m", "y_m"}
    assert set(report["skipped"]) == {"map.html", "mission.plan", "mission.waypoints", "path.geojson", "path.kml", "path.gpx"}
    assert "Not written" in (tmp_path / "out" / "report.md").read_text()


def test_unreachable_goal_is_reported_not_returned():
    # a wall of obstacles across the whole grid between start and goal
    mission = standin_mission(no_fly_zone=False)
    blocked = np.zeros(mission.wind.shape, bool)
    blocked[6, :] = True
    with pytest.raises(UnreachableGoalError, match=r"is cut off from the start \[1, 2\] by obstacles"):
        plan_mission(replace(mission, blocked=blocked))


def test_headwind_too_strong_to_beat_is_unreachable():
    mission = standin_mission(no_fly_zone=False)
    # 30 m/s toward the south-west against a 20 m/s aircraft heading north-east
    wind = WindField.uniform(mission.wind.shape, 30.0, 225.0, 1.0, 5.0)
    with pytest.raises(UnreachableGoalError):
        plan_mission(replace(mission, wind=wind))


def test_unknown_objective_is_a_clear_error():
    with pytest.raises(InvalidParameterError, match="objective must be one of paper, time, energy"):
        PlannerSettings(objective="no_such_objective")


def test_bad_planner_settings_raise_our_error():
    with pytest.raises(InvalidParameterError, match="gamma"):
        PlannerSettings(gamma=1.5)
    with pytest.raises(InvalidParameterError, match="method must be one of auto"):
        PlannerSettings(method="simplex")


def test_start_in_an_obstacle_raises():
    mission = standin_mission()
    blocked = mission.blocked.copy()
    blocked[mission.start_cell] = True
    with pytest.raises(InvalidParameterError, match="start"):
        plan_mission(replace(mission, blocked=blocked))


def test_progress_stages_are_reported(mission):
    seen = []

    class Recorder:
        def stage(self, description, total=None):
            import contextlib

            seen.append(description)
            return contextlib.nullcontext(type("H", (), {"advance": lambda self, n=1: None})())

    plan_mission(mission, progress=Recorder())
    assert any("Solving" in s for s in seen) and any("MDP" in s for s in seen)


@pytest.mark.parametrize("objective", ["time", "energy"])
def test_cost_objectives_plan_through_the_same_pipeline(objective, tmp_path):
    mission = standin_mission(objective=objective)
    plan = plan_mission(mission)
    assert plan.objective == objective and plan.reached
    assert plan.settings.objective.discount == 1.0  # the objective's own default: gamma not set
    assert not mission.blocked[plan.path.cells[:, 0], plan.path.cells[:, 1]].any()
    written = {p.name for p in write_plan_outputs(plan, mission, tmp_path / objective)}
    assert written == set(OUTPUT_FILES)


def test_time_objective_is_no_slower_than_the_paper_objective():
    # the time objective minimises expected time; its most-likely path should not lose to Eq. 13's
    paper = plan_mission(standin_mission(no_fly_zone=False))
    timed = plan_mission(standin_mission(no_fly_zone=False, objective="time"))
    assert timed.time_s <= paper.time_s * 1.02


def test_energy_objective_may_choose_airspeeds_and_the_files_command_them(tmp_path):
    from windpath.vehicle.presets import get_preset

    mission = replace(standin_mission(objective="energy"), vehicle=get_preset("skywalker-x8"))
    plan = plan_mission(mission)
    speeds = plan.route.leg_airspeeds_mps
    assert len(speeds) == len(plan.route_m) - 1
    assert np.all((speeds >= 13.0) & (speeds <= 28.0))
    # energy summed leg by leg at each leg's own airspeed
    vehicle = mission.vehicle
    legs = [
        time_along_polyline(mission.wind, replace(vehicle, airspeed_mps=s), plan.route_m[k : k + 2], wind_model="interpolated")
        for k, s in enumerate(speeds)
    ]
    assert plan.time_s == pytest.approx(sum(t.time_s for t in legs), rel=1e-9)
    assert plan.energy_wh == pytest.approx(sum(vehicle.energy_wh(t.time_s, s) for t, s in zip(legs, speeds)), rel=1e-9)
    write_plan_outputs(plan, mission, tmp_path / "out")
    doc = json.loads((tmp_path / "out" / "mission.plan").read_text())
    commanded = [it["params"][1] for it in doc["mission"]["items"] if it["command"] == 178]
    assert commanded[0] == speeds[0] and set(commanded) == set(speeds.tolist())


def test_action_model_reaches_the_cost_objective_and_defaults_to_its_own():
    heading = mission_settings(standin_mission(objective="time", action_model="heading"))
    assert heading.objective.action_model == "heading"
    assert mission_settings(standin_mission(objective="time")).objective.action_model == "track"


def test_command_line_overrides_win_over_the_mission_file():
    mission = standin_mission(objective="time", method="value_iteration")
    assert mission_settings(mission).method == "value_iteration"
    settings = mission_settings(mission, method="gauss_seidel", refine=False, backend=None)
    assert settings.method == "gauss_seidel" and settings.refine is False and settings.backend == "auto"
    assert plan_mission(mission, settings).solution.method == "gauss_seidel"


def test_a_solver_stopped_short_of_its_tolerance_is_a_warning_in_the_report(tmp_path):
    mission = standin_mission(objective="time", max_iter=1)
    plan = plan_mission(mission)
    assert not plan.solution.converged
    assert len(plan.warnings) == 1 and "stopped after 1 sweeps" in plan.warnings[0] and "max_iter" in plan.warnings[0]
    write_plan_outputs(plan, mission, tmp_path / "out")
    assert json.loads((tmp_path / "out" / "report.json").read_text())["warnings"] == list(plan.warnings)
    converged = plan_mission(standin_mission(objective="time"))
    assert converged.solution.converged and converged.warnings == ()


def test_report_says_when_the_straight_line_crosses_a_no_fly_zone(tmp_path):
    # a wall across the middle with a gap at the west edge: the straight line must cross it
    mission = standin_mission(no_fly_zone=False, objective="time")
    blocked = np.zeros(mission.wind.shape, bool)
    blocked[6, 1:] = True
    plan = plan_mission(replace(mission, blocked=blocked))
    write_plan_outputs(plan, mission, tmp_path / "a")
    assert json.loads((tmp_path / "a" / "report.json").read_text())["straight_line_crosses_blocked"] is False
    write_plan_outputs(plan, replace(mission, blocked=blocked), tmp_path / "b")
    report = json.loads((tmp_path / "b" / "report.json").read_text())
    assert report["straight_line_crosses_blocked"] is True
    assert "not a legal route" in (tmp_path / "b" / "report.md").read_text()
    assert not blocked[plan.path.cells[:, 0], plan.path.cells[:, 1]].any()


def test_start_and_goal_in_one_cell_is_a_clear_error():
    mission = standin_mission()
    with pytest.raises(InvalidParameterError, match="same cell"):
        plan_mission(replace(mission, goal_xy_m=mission.start_xy_m))


def test_projected_mission_map_draws_zones_given_in_metres():
    from windpath.outputs.figures.maps import MapLayers, map_figure

    mission = standin_mission(geographic=False)
    plan = plan_mission(mission)
    zones = mission.no_fly_m()
    assert zones and zones[0].bounds == pytest.approx((4500.0, 4500.0, 7500.0, 7500.0), abs=1e-6)
    layers = MapLayers(mission.wind, plan.path_m, plan.route_m, mission.blocked, no_fly_m=zones)
    labels = {t.get_text() for t in map_figure(layers).legends[0].get_texts()}
    assert "no-fly zone" in labels


@pytest.mark.parametrize("objective", ["paper", "time"])
def test_each_route_stage_is_never_slower_and_clears_the_no_fly_zone(objective):
    mission = standin_mission(objective=objective)
    stages = {}
    for name, smooth, refine in (("grid", False, False), ("shortcut", True, False), ("refined", True, True)):
        stages[name] = plan_mission(mission, mission_settings(mission, smooth=smooth, refine=refine))
    for name, plan in stages.items():
        assert plan.route.stage == name
        assert np.array_equal(plan.path.cells, stages["grid"].path.cells)
        assert plan.route_m[0].tolist() == list(mission.start_xy_m) and plan.route_m[-1].tolist() == list(mission.goal_xy_m)
        flown = time_along_polyline(mission.wind, mission.vehicle, plan.route_m, wind_model="interpolated")
        assert flown.time_s == pytest.approx(plan.time_s, rel=1e-12)
        assert not mission.blocked[flown.cells[:, 0], flown.cells[:, 1]].any()
        lonlat, _ = route_lonlat(mission.grid, plan.route_m)
        assert not shapely.LineString(lonlat).intersects(mission.no_fly[0])  # the exact polygon, not cells
    assert stages["refined"].time_s <= stages["shortcut"].time_s * (1 + 1e-12)
    assert stages["shortcut"].time_s <= stages["grid"].time_s * (1 + 1e-12)
    assert len(stages["shortcut"].route_m) <= len(stages["grid"].route_m)


def test_large_plans_show_their_expected_duration_and_their_sweeps_and_small_ones_do_not(monkeypatch):
    import contextlib

    from windpath.workflows import plan as plan_module

    seen, notes = [], []

    class Handle:
        def advance(self, n=1):
            pass

        def note(self, text):
            notes.append((seen[-1], text))

    class Recorder:
        def stage(self, description, total=None):
            seen.append(description)
            return contextlib.nullcontext(Handle())

    mission = standin_mission(objective="time")
    small = plan_mission(mission, progress=Recorder())
    assert not any("about" in s for s in seen) and notes == []
    monkeypatch.setattr(plan_module, "ESTIMATE_MIN_CELLS", 1)
    seen.clear()
    large = plan_mission(mission, progress=Recorder())
    assert sum("s on a 2-core machine" in s for s in seen) == 2  # building and solving
    # the solve's bar shows its first sweep (then at most twice a second) against the stopping rule
    assert notes and all(stage.startswith("Solving") for stage, _ in notes)
    assert notes[0][1].startswith("sweep 1, largest change ") and notes[0][1].endswith(f"(stops at {mission.planner.tolerance:g} s)")
    assert np.array_equal(large.path.cells, small.path.cells)  # watching changes nothing
