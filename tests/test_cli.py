import json
import os
import warnings

import numpy as np
import pytest

from windpath.outputs.mdp_export import read_mdp_npz


def test_paper_writes_report_and_figures_for_all_three_cases(run_cli, tmp_path):
    out = tmp_path / "results"
    code, stdout, err = run_cli("paper", "--out", out, "--flights", "20")
    assert code == 0, err
    report = json.loads((out / "report.json").read_text())
    cases = report["cases"]
    assert set(cases) == {"case1", "case2", "case3"}
    for key, case in cases.items():
        assert case["reached"], key
        for field in ("path", "path_time_s", "straight_line_time_s", "efficiency_pct", "iterations", "solve_s"):
            assert case[field] is not None, (key, field)
        assert case["path"][0] == case["start"] and case["path"][-1] == case["goal"]
    for case in cases.values():
        assert set(case["planners"]) == {"straight_line", "paper_mdp", "time_mdp", "energy_mdp", "shortest_path"}
        for planner in case["planners"].values():
            for field in ("path_time_s", "energy_wh", "mc_arrival_probability", "mc_mean_time_s", "mc_mean_energy_wh"):
                assert planner[field] is not None, field
    assert (out / "case2_planners.png").stat().st_size > 10_000
    assert cases["case3"]["robust_path"][0] == cases["case3"]["start"]
    assert np.array(cases["case3"]["visit_counts"]).shape == (20, 20)
    assert "29.45" in (out / "report.md").read_text()
    for png in ("case1_wind_path.png", "case2_wind_path.png", "case3_visits.png", "case2_displacement.png"):
        assert (out / png).stat().st_size > 10_000
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no staging folder left


def test_case2_goes_around_the_reversed_wind(run_cli, tmp_path):
    from windpath.wind.scenarios import REVERSED_RADIUS_CELLS

    code, _, err = run_cli("run", "paper-case2", "--out", tmp_path)
    assert code == 0, err
    case = json.loads((tmp_path / "report.json").read_text())["cases"]["case"]
    cells = np.array(case["path"])
    centre = (np.array(case["grid"]["rows"]) - 1) / 2
    inside = np.hypot(cells[:, 0] - centre, cells[:, 1] - centre) <= REVERSED_RADIUS_CELLS
    assert not inside.any()  # the path never enters the adverse disc
    assert case["path_time_s"] < case["straight_line_time_s"]


def test_run_takes_what_a_researcher_varies(run_cli, tmp_path):
    code, _, err = run_cli(
        "run", "paper-case1", "--out", tmp_path, "--start", "1,1", "--goal", "10,12", "--gamma", "0.9",
        "--sigma-omega-deg", "15", "--goal-reward", "2000", "--reward-weight", "20", "--airspeed", "25", "--grid", "16x18",
    )
    assert code == 0, err
    case = json.loads((tmp_path / "report.json").read_text())["cases"]["case"]
    assert case["start"] == [1, 1] and case["goal"] == [10, 12]
    assert case["grid"]["rows"] == 16 and case["grid"]["cols"] == 18
    assert case["settings"]["discount"] == 0.9 and case["settings"]["airspeed_mps"] == 25.0
    assert (tmp_path / "case_wind_path.png").exists()


def test_run_reports_a_policy_that_never_arrives_with_status_1(run_cli, tmp_path):
    code, _, err = run_cli("run", "paper-case1", "--out", tmp_path, "--goal-reward", "50", "--gamma", "0.98")
    assert code == 1 and "does not reach the goal" in err
    case = json.loads((tmp_path / "report.json").read_text())["cases"]["case"]
    assert case["reached"] is False and case["path"] == [] and case["path_time_s"] is None


def test_export_mdp_round_trips_and_pymdptoolbox_finds_the_same_values(run_cli, tmp_path):
    mdptoolbox = pytest.importorskip("mdptoolbox.mdp")
    out = tmp_path / "case2.npz"
    code, _, err = run_cli("export-mdp", "paper-case2", out, "--grid", "10x10")
    assert code == 0, err
    matrix, arrays = read_mdp_npz(out)
    rows, cols = arrays["shape"]
    n, n_actions = rows * cols, arrays["rewards"].shape[0]
    assert matrix.shape == (n_actions * n, n)
    np.testing.assert_allclose(np.asarray(matrix.sum(axis=1)).ravel(), 1.0, atol=1e-12)
    for key in ("discount", "goal", "start", "wind_speed_mps", "wind_direction_deg", "sigma_speed_mps",
                "sigma_direction_deg", "sigma_omega_deg", "airspeed_mps", "max_wind_mps", "reward_weight",
                "goal_reward", "cell_size_m", "values", "policy"):
        assert key in arrays, key
    assert arrays["wind_speed_mps"].shape == (rows, cols)
    blocks = [matrix[a * n:(a + 1) * n] for a in range(n_actions)]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        vi = mdptoolbox.ValueIteration(blocks, arrays["rewards"].T, float(arrays["discount"]), epsilon=1e-8, max_iter=100000)
        vi.run()
    free = arrays["policy"] >= 0
    np.testing.assert_allclose(np.array(vi.V)[free], arrays["values"][free], rtol=1e-5, atol=1e-3)


@pytest.mark.parametrize(
    "argv, message",
    [
        (["run", "paper-case9", "--out", "{tmp}"], "unknown scenario 'paper-case9'"),
        (["run", "paper-case1", "--out", "{tmp}", "--gamma", "1.0"], "gamma"),
        (["run", "paper-case1", "--out", "{tmp}", "--gamma", "0"], "gamma"),
        (["run", "paper-case1", "--out", "{tmp}", "--gamma", "abc"], "not a valid float"),
        (["run", "paper-case1", "--out", "{tmp}", "--airspeed", "-3"], "'--airspeed': -3 m/s is out of range: give a number in (0, 343] m/s"),
        (["run", "paper-case1", "--out", "{tmp}", "--sigma-omega-deg", "nan"], "'--sigma-omega-deg': nan is not a finite number"),
        (["run", "paper-case1", "--out", "{tmp}", "--start", "40,2"], "start [row, col] = [40, 2] is outside"),
        (["run", "paper-case1", "--out", "{tmp}", "--goal", "-1,2"], "goal [row, col] = [-1, 2] is outside"),
        (["run", "paper-case1", "--out", "{tmp}", "--start", "5,5", "--goal", "5,5"], "same cell"),
        (["run", "paper-case1", "--out", "{tmp}", "--start", "5"], "ROW,COL"),
        (["run", "paper-case1", "--out", "{tmp}", "--grid", "2x2"], "at least 4 x 4"),
        (["export-mdp", "paper-case1", "{tmp}/x.npz", "--goal-reward", "-5"], "'--goal-reward': -5 is out of range"),
    ],
)
def test_user_errors_print_one_line_and_exit_2(run_cli, tmp_path, argv, message):
    out = tmp_path / "out"
    code, stdout, err = run_cli(*[a.replace("{tmp}", str(out)) for a in argv])
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], err
    assert "Traceback" not in err
    assert not out.exists() or not any(out.iterdir())  # nothing half-written


@pytest.mark.skipif(os.geteuid() == 0, reason="root can write anywhere")
def test_unwritable_output_folder_is_a_user_error(run_cli, tmp_path):
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    try:
        code, _, err = run_cli("paper", "--out", locked / "results")
    finally:
        locked.chmod(0o700)
    assert code == 2 and "cannot write" in err


@pytest.mark.skipif(not os.path.isdir("/proc/self"), reason="needs Linux /proc")
def test_output_folder_where_nothing_can_be_created_is_a_user_error(run_cli):
    code, _, err = run_cli("run", "paper-case1", "--out", "/proc/self/windpath-results")
    assert code == 2 and "cannot write to output folder" in err and len(err.strip().splitlines()) == 1


def test_output_folder_below_a_file_is_a_user_error(run_cli, tmp_path):
    (tmp_path / "file").write_text("x")
    code, _, err = run_cli("export-mdp", "paper-case1", tmp_path / "file" / "mdp.npz")
    assert code == 2 and "is not a folder" in err


def test_output_path_that_is_a_file_is_a_user_error(run_cli, tmp_path):
    target = tmp_path / "report"
    target.write_text("not a folder")
    code, _, err = run_cli("run", "paper-case1", "--out", target)
    assert code == 2 and "is not a folder" in err
    assert target.read_text() == "not a folder"


def test_paper_on_a_local_dask_cluster_gives_the_same_robust_path(run_cli, tmp_path):
    pytest.importorskip("distributed")
    reports = {}
    for name, extra in (("serial", []), ("dask", ["--scheduler", "local"])):
        code, _, err = run_cli("paper", "--out", tmp_path / name, "--flights", "0", "--quiet", *extra)
        assert code == 0, err
        reports[name] = json.loads((tmp_path / name / "report.json").read_text())["cases"]["case3"]
    for key in ("robust_path", "visit_counts", "perturbed_paths"):
        assert reports["dask"][key] == reports["serial"][key]


# --- output folders: staged, checked first, locked, and never losing a file ---------------------


def _snapshot(folder):
    return {p.name: (None if p.is_dir() else p.read_bytes()) for p in sorted(folder.iterdir())}


def test_run_into_its_previous_output_replaces_that_run_and_keeps_the_users_files(run_cli, tmp_path):
    from windpath.outputs.outdir import MANIFEST, read_manifest

    out = tmp_path / "out"
    assert run_cli("run", "paper-case3", "--out", out, "--quiet")[0] == 0
    assert (out / "case_visits.png").exists()  # only Case 3 has a robust path
    assert "robust_path" in json.loads((out / "report.json").read_text())["cases"]["case"]
    (out / "notes.txt").write_text("mine")
    code, _, err = run_cli("run", "paper-case1", "--out", out, "--quiet")
    assert code == 0, err
    assert not (out / "case_visits.png").exists()  # no stale figure beside the new report
    assert (out / "notes.txt").read_text() == "mine"
    assert set(read_manifest(out)) == set(os.listdir(out)) - {"notes.txt", MANIFEST}
    assert "robust_path" not in json.loads((out / "report.json").read_text())["cases"]["case"]


def test_run_never_overwrites_a_report_it_did_not_write_unless_forced(run_cli, tmp_path):
    (tmp_path / "report.md").write_text("my own report")
    code, _, err = run_cli("run", "paper-case1", "--out", tmp_path, "--quiet")
    assert code == 2 and err.count("\n") == 1 and "report.md exists and was not written by windpath" in err
    assert os.listdir(tmp_path) == ["report.md"] and (tmp_path / "report.md").read_text() == "my own report"
    code, _, err = run_cli("run", "paper-case1", "--out", tmp_path, "--quiet", "--force")
    assert code == 0, err
    assert (tmp_path / "report.md").read_text().startswith("# windpath run paper-case1")


def test_report_md_being_a_folder_leaves_every_old_file_untouched(run_cli, tmp_path):
    out = tmp_path / "out"
    assert run_cli("run", "paper-case1", "--out", out, "--quiet")[0] == 0
    (out / "report.md").unlink()
    (out / "report.md").mkdir()
    before = _snapshot(out)
    code, _, err = run_cli("run", "paper-case1", "--out", out, "--quiet", "--gamma", "0.9", "--force")
    assert code == 2 and err.count("\n") == 1 and "report.md: it is a folder" in err
    assert _snapshot(out) == before  # report.json and the figures are the old ones
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]


@pytest.mark.parametrize(
    "argv",
    [
        ["run", "paper-case1", "--out", ""],
        ["paper", "--flights", "0", "--out", ""],
        ["export-mdp", "paper-case1", ""],
    ],
)
def test_an_empty_output_path_is_refused_and_nothing_lands_in_the_current_folder(run_cli, tmp_path, monkeypatch, argv):
    monkeypatch.chdir(tmp_path)
    code, _, err = run_cli(*argv)
    assert code == 2 and err.count("\n") == 1 and "empty" in err and "Traceback" not in err
    assert os.listdir(tmp_path) == []


@pytest.mark.parametrize(
    "argv",
    [
        ["run", "paper-case1", "--out", "{long}"],
        ["paper", "--flights", "0", "--out", "{long}/results"],
        ["export-mdp", "paper-case1", "{long}.npz"],
    ],
)
def test_a_300_character_name_is_refused_in_one_line(run_cli, tmp_path, argv):
    long = str(tmp_path / ("x" * 300))
    code, _, err = run_cli(*[a.replace("{long}", long) for a in argv])
    assert code == 2 and err.count("\n") == 1 and "is 30" in err and "at most 255 bytes" in err
    assert os.listdir(tmp_path) == []


def test_a_second_run_into_a_folder_in_use_is_refused(run_cli, tmp_path):
    from windpath.outputs.outdir import output_folder

    out = tmp_path / "out"
    with output_folder(out, command="paper", signals=False):
        code, _, err = run_cli("run", "paper-case1", "--out", out, "--quiet")
        assert code == 2 and err.count("\n") == 1 and f"another windpath run (pid {os.getpid()}, paper)" in err
        code, _, err = run_cli("export-mdp", "paper-case1", tmp_path / "out.npz")
        assert code == 0, err  # a file beside it is another target
    assert sorted(os.listdir(out)) == [".windpath-run.json"]


def test_export_mdp_onto_a_folder_is_refused(run_cli, tmp_path):
    (tmp_path / "m.npz").mkdir()
    code, _, err = run_cli("export-mdp", "paper-case1", tmp_path / "m.npz")
    assert code == 2 and err.count("\n") == 1 and "folder" in err
    assert os.listdir(tmp_path) == ["m.npz"] and os.listdir(tmp_path / "m.npz") == []


#: report.json keys that hold wall-clock seconds (the only bytes allowed to differ between runs)
WALL_CLOCK_KEYS = ("timings_s", "solve_s")


def _without_wall_clock(obj):
    if isinstance(obj, dict):
        return {k: _without_wall_clock(v) for k, v in obj.items() if k not in WALL_CLOCK_KEYS}
    if isinstance(obj, list):
        return [_without_wall_clock(v) for v in obj]
    return obj


def _assert_same_files(first, second):
    names = sorted(p.name for p in first.iterdir())
    assert names == sorted(p.name for p in second.iterdir()) and names
    for name in names:
        a, b = (first / name).read_bytes(), (second / name).read_bytes()
        if name == "report.json":
            a, b = (json.dumps(_without_wall_clock(json.loads(x))) for x in (a, b))
        elif name == ".windpath-run.json":  # the manifest hashes report.json, wall-clock times and all
            a, b = (json.dumps({k: v for k, v in json.loads(x)["files"].items() if k != "report.json"}) for x in (a, b))
        assert a == b, f"{name} differs between two identical runs"
    return names


def test_two_identical_plan_runs_write_byte_identical_files(run_cli, tmp_path, monkeypatch):
    from mission_standin import standin_mission

    monkeypatch.setattr("windpath.cli.plan.load_mission", lambda path: standin_mission())
    mission = tmp_path / "mission.toml"
    mission.write_text('[planner]\nobjective = "paper"\n')
    for name in ("a", "b"):
        code, _, err = run_cli("plan", mission, "--out", tmp_path / name, "--quiet")
        assert code == 0, err
    names = _assert_same_files(tmp_path / "a", tmp_path / "b")
    assert {"map.html", "report.md", "path.kml", "path.gpx", "map.png"} <= set(names)
    report = json.loads((tmp_path / "a" / "report.json").read_text())
    assert report["timings_s"]["solve"] > 0  # the wall-clock time is kept, in report.json only


@pytest.mark.filterwarnings("ignore:os.fork:RuntimeWarning")  # the suite loads JAX elsewhere
def test_figures_drawn_in_child_processes_are_the_bytes_drawn_here(run_cli, tmp_path, monkeypatch):
    from mission_standin import standin_mission
    from windpath.outputs import fork_safety
    from windpath.outputs.forked import NO_FORK_VARIABLE, can_fork

    monkeypatch.setattr(fork_safety, "FORK_UNSAFE_MODULES", ())  # the suite loads JAX elsewhere
    if not can_fork():
        pytest.skip("figures are drawn in forked children only on Linux")
    monkeypatch.setattr("windpath.cli.plan.load_mission", lambda path: standin_mission())
    mission = tmp_path / "mission.toml"
    mission.write_text('[planner]\nobjective = "time"\n')
    for name, no_fork in (("forked", "0"), ("here", "1")):
        monkeypatch.setenv(NO_FORK_VARIABLE, no_fork)
        code, _, err = run_cli("plan", mission, "--out", tmp_path / name, "--quiet")
        assert code == 0, err
    assert {"map.png", "map.html"} <= set(_assert_same_files(tmp_path / "forked", tmp_path / "here"))


@pytest.mark.filterwarnings("ignore:os.fork:RuntimeWarning")  # the suite loads JAX elsewhere
def test_paper_figures_drawn_in_child_processes_are_the_bytes_drawn_here(run_cli, tmp_path, monkeypatch):
    from windpath.outputs import fork_safety
    from windpath.outputs.forked import NO_FORK_VARIABLE, can_fork

    monkeypatch.setattr(fork_safety, "FORK_UNSAFE_MODULES", ())
    if not can_fork():
        pytest.skip("figures are drawn in forked children only on Linux")
    for name, no_fork in (("forked", "0"), ("here", "1")):
        monkeypatch.setenv(NO_FORK_VARIABLE, no_fork)
        code, _, err = run_cli("run", "paper-case3", "--grid", "10x10", "--out", tmp_path / name, "--quiet")
        assert code == 0, err
    pngs = [n for n in _assert_same_files(tmp_path / "forked", tmp_path / "here") if n.endswith(".png")]
    assert len(pngs) >= 3  # wind and path, visit counts, displacement (and the planners)


def test_two_identical_scenario_runs_write_byte_identical_files(run_cli, tmp_path):
    for name in ("a", "b"):
        code, _, err = run_cli("run", "paper-case1", "--grid", "10x10", "--out", tmp_path / name, "--quiet")
        assert code == 0, err
    _assert_same_files(tmp_path / "a", tmp_path / "b")
    assert " ms" not in (tmp_path / "a" / "report.md").read_text()
