"""``windpath plan`` in-process, with the mission loader replaced by the stand-in mission."""

import importlib
import importlib.util
import io
import json
import os

import pytest

from mission_standin import standin_mission
from windpath.errors import DataError

LOADED = []  # the mission files the stand-in loader was asked for


def _fake_load_mission(path):
    """Reads only what these tests vary; the wind and the rest come from the stand-in mission."""
    LOADED.append(path)
    text = open(path, encoding="utf-8").read()
    if "broken" in text:
        raise DataError(f"{path}: [wind] needs a 'file'")
    objective = text.split("objective", 1)[1].split('"')[1] if "objective" in text else "paper"
    return standin_mission(objective=objective, geographic="projected" not in text)


@pytest.fixture
def cli_main(monkeypatch):
    """``windpath.cli.main.main`` with the mission loader of the commands replaced by the stand-in."""
    for command in ("windpath.cli.plan", "windpath.cli.export"):
        monkeypatch.setattr(importlib.import_module(command), "load_mission", _fake_load_mission)
    return importlib.import_module("windpath.cli.main").main


@pytest.fixture
def mission_file(tmp_path):
    path = tmp_path / "mission.toml"
    path.write_text('[planner]\nobjective = "paper"\n')
    return path


def test_plan_writes_all_files_and_one_summary_line(cli_main, mission_file, tmp_path, capsys):
    out = tmp_path / "out"
    assert cli_main(["plan", str(mission_file), "--out", str(out)]) == 0
    captured = capsys.readouterr()
    assert captured.err == ""  # stderr is not a terminal here: no progress bars
    assert captured.out.count("\n") == 1 and "paper" in captured.out and "wrote 9 files" in captured.out
    report = json.loads((out / "report.json").read_text())
    assert report["reached"] is True
    assert (out / "mission.plan").exists() and (out / "map.html").exists()


def test_plan_writes_its_files_from_a_plan_that_no_longer_holds_the_mdp(cli_main, mission_file, tmp_path, monkeypatch):
    # the MDP is nearly all of a plan's memory; the writers never read it, so it is freed first
    plan_cli = importlib.import_module("windpath.cli.plan")
    written_from = []

    def spy(result, *args, **kwargs):
        written_from.append(result)
        return real(result, *args, **kwargs)

    real = plan_cli.write_plan_files
    monkeypatch.setattr(plan_cli, "write_plan_files", spy)
    assert cli_main(["plan", str(mission_file), "--out", str(tmp_path / "out"), "--quiet"]) == 0
    (result,) = written_from
    assert result.mdp is None and result.reached and result.solution.values.size
    report = json.loads((tmp_path / "out" / "report.json").read_text())
    assert report["solver"]["method"] == result.solution.method


def test_quiet_prints_nothing(cli_main, mission_file, tmp_path, capsys):
    assert cli_main(["plan", str(mission_file), "--out", str(tmp_path / "out"), "--quiet"]) == 0
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err == ""


def test_unwritable_output_folder_exits_2_with_one_line(cli_main, mission_file, tmp_path, capsys):
    taken = tmp_path / "taken"
    taken.write_text("a file")
    assert cli_main(["plan", str(mission_file), "--out", str(taken / "out")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("windpath: error:") and "output folder" in err


def test_missing_mission_file_exits_2(cli_main, tmp_path, capsys):
    assert cli_main(["plan", str(tmp_path / "nope.toml"), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "nope.toml" in err
    assert not (tmp_path / "out").exists()


def test_loader_error_exits_2(cli_main, tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text("broken = true\n")
    assert cli_main(["plan", str(bad), "--out", str(tmp_path / "out")]) == 2
    assert "windpath: error:" in capsys.readouterr().err


def test_unknown_objective_exits_2(cli_main, tmp_path, capsys):
    path = tmp_path / "m.toml"
    path.write_text('[planner]\nobjective = "warp_drive"\n')
    assert cli_main(["plan", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "warp_drive" in err and "paper" in err and err.count("\n") == 1
    assert not (tmp_path / "out").exists()


def test_progress_bars_appear_on_a_terminal():
    from windpath.progress import NullProgress, RichProgress, progress_for

    class Tty(io.StringIO):
        def isatty(self):
            return True

    stream = Tty()
    progress = progress_for(stream=stream)
    assert isinstance(progress, RichProgress)
    with progress:
        with progress.stage("Solving", total=2) as bar:
            bar.advance()
            bar.advance()
    assert "Solving" in stream.getvalue() and "2/2" in stream.getvalue()
    assert isinstance(progress_for(stream=Tty(), quiet=True), NullProgress)
    assert isinstance(progress_for(stream=io.StringIO()), NullProgress)


def test_smooth_flag_reaches_the_report(cli_main, mission_file, tmp_path):
    out = tmp_path / "out"
    assert cli_main(["plan", str(mission_file), "--out", str(out), "--smooth", "--quiet"]) == 0
    report = json.loads((out / "report.json").read_text())
    assert report["smoothed"] is True and report["path_time_s"] <= report["grid_path_time_s"]


def test_a_battery_too_small_for_any_route_is_refused_with_nothing_written(tmp_path, capsys):
    import shutil
    from pathlib import Path

    from windpath.cli.main import main as cli_main

    examples = Path(__file__).resolve().parent.parent / "examples"
    data = tmp_path / "data"
    shutil.copytree(examples / "data", data) if (examples / "data").exists() else None
    if not data.exists():
        pytest.skip("example data not generated")
    text = (examples / "moreton_auv.toml").read_text().replace('preset = "small-auv"', 'preset = "small-auv"\nbattery_wh = 100.0')
    mission = tmp_path / "auv.toml"
    mission.write_text(text)
    out = tmp_path / "out"
    assert cli_main(["plan", str(mission), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "battery of 100 Wh is too small" in err[0]
    assert not out.exists()


def test_export_mdp_takes_a_mission_file(tmp_path, capsys):
    from pathlib import Path

    import numpy as np

    from windpath.cli.main import main as cli_main
    from windpath.inputs.mission import load_mission
    from windpath.outputs.mdp_export import read_mdp_npz

    mission_file = Path(__file__).resolve().parent.parent / "examples" / "seq_aircraft.toml"
    out = tmp_path / "seq.npz"
    assert cli_main(["export-mdp", str(mission_file), str(out)]) == 0
    matrix, arrays = read_mdp_npz(out)
    mission = load_mission(mission_file)
    rows, cols = mission.shape
    assert list(arrays["shape"]) == [rows, cols] and str(arrays["objective"]) == mission.planner.objective
    assert list(arrays["start"]) == list(mission.start_cell) and list(arrays["goal"]) == list(mission.goal_cell)
    assert matrix.shape == (arrays["rewards"].shape[0] * rows * cols, rows * cols)
    np.testing.assert_array_equal(arrays["blocked"], mission.blocked.ravel())
    capsys.readouterr()
    assert cli_main(["export-mdp", str(mission_file), str(tmp_path / "x.npz"), "--gamma", "0.9"]) == 2
    assert "set them in the mission file" in capsys.readouterr().err
    assert not (tmp_path / "x.npz").exists()


# --- the output folder ------------------------------------------------------------------------


def test_replanning_into_the_same_folder_replaces_the_previous_plan_as_a_whole(cli_main, mission_file, tmp_path):
    from windpath.outputs.outdir import MANIFEST

    out = tmp_path / "out"
    assert cli_main(["plan", str(mission_file), "--out", str(out), "--quiet"]) == 0
    assert {"mission.plan", "path.kml", "map.html"} <= set(os.listdir(out))
    (out / "notes.txt").write_text("mine")
    projected = tmp_path / "projected.toml"
    projected.write_text('# projected\n[planner]\nobjective = "paper"\n')
    assert cli_main(["plan", str(projected), "--out", str(out), "--quiet"]) == 0
    # the lon/lat formats of the first plan are gone: no mission.plan from another plan
    assert sorted(os.listdir(out)) == sorted([MANIFEST, "notes.txt", "report.json", "report.md", "map.png"])
    assert json.loads((out / MANIFEST).read_text())["command"] == "plan"


@pytest.mark.parametrize("bad_out", ["", "{tmp}/file", "{tmp}/file/out", "{tmp}/" + "n" * 300])
def test_out_is_checked_before_the_mission_is_loaded(cli_main, mission_file, tmp_path, capsys, monkeypatch, bad_out):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "file").write_text("a file")
    before = sorted(os.listdir(tmp_path))
    LOADED.clear()
    assert cli_main(["plan", str(mission_file), "--out", bad_out.replace("{tmp}", str(tmp_path))]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("windpath: error:") and "Traceback" not in err
    assert LOADED == []  # refused before any work
    assert sorted(os.listdir(tmp_path)) == before


def test_two_plans_into_one_folder_the_second_is_refused(cli_main, mission_file, tmp_path, capsys):
    from windpath.outputs.outdir import output_folder

    out = tmp_path / "out"
    LOADED.clear()
    with output_folder(out, command="plan", signals=False) as stage:
        (stage / "report.md").write_text("first")
        assert cli_main(["plan", str(mission_file), "--out", str(out), "--quiet"]) == 2
        assert LOADED == []
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "another windpath run" in err and "is writing to" in err
    assert sorted(os.listdir(out)) == [".windpath-run.json", "report.md"]  # only the first run's files
