"""What the command line prints when things go wrong: one line on stderr, the right exit status."""

import json
import logging
import socket
import sys
import warnings
from pathlib import Path

import pytest

import windpath.outputs.paper_report as report_module
import windpath.workflows.distributed as distributed
import windpath.workflows.paper as experiments
from windpath.cli import main as cli_main_module
from windpath.errors import InvalidParameterError
from windpath.workflows.distributed import check_scheduler_address


def _raiser_in(module_name: str, exc: BaseException):
    """A function whose frame belongs to ``module_name`` (as if that windpath module raised ``exc``)."""
    namespace = {"__name__": module_name, "_exc": exc}
    exec("def fail(*args, **kwargs):\n    raise _exc\n", namespace)
    return namespace["fail"]


def _one_line(err: str) -> str:
    lines = err.strip("\n").split("\n")
    assert len(lines) == 1, err
    assert "Traceback" not in err
    return lines[0]


@pytest.fixture
def small_run(tmp_path):
    return ["run", "paper-case1", "--grid", "8x8", "--out", str(tmp_path / "out"), "--quiet"]


def test_unexpected_exception_is_one_line_naming_command_activity_and_traceback_file(
    run_cli, monkeypatch, small_run, tmp_path
):
    boom = _raiser_in("windpath.solvers.injected", ValueError("injected failure\nsecond line"))
    monkeypatch.setattr("windpath.workflows.plan.solve", boom)
    code, _, err = run_cli(*small_run)
    line = _one_line(err)
    assert code == 1
    assert line.startswith(
        "windpath run: internal error while solving the MDP: ValueError: injected failure second line; full traceback in "
    )
    path = Path(line.split("full traceback in ", 1)[1].split(" ('windpath --debug run ...' prints it)", 1)[0])
    try:
        text = path.read_text()
        assert "Traceback (most recent call last)" in text and "injected failure" in text and "run paper-case1" in text
    finally:
        path.unlink()
    assert not (tmp_path / "out").exists()


def test_a_real_process_prints_one_line_for_a_bad_option(tmp_path):
    import subprocess

    result = subprocess.run(
        [sys.executable, "-m", "windpath.cli.main", "validate", "--quick", "--airspeed", "1e308"],
        capture_output=True, text=True, cwd=tmp_path, timeout=120,
    )
    assert result.returncode == 2 and result.stdout == ""
    assert _one_line(result.stderr) == (
        "windpath: error: Invalid value for '--airspeed': 1e+308 m/s is out of range: give a number in (0, 343] m/s"
    )


def test_debug_prints_the_traceback_then_the_one_line(run_cli, monkeypatch, small_run):
    monkeypatch.setattr("windpath.workflows.plan.solve", _raiser_in("windpath.solvers.injected", ValueError("boom")))
    code, _, err = run_cli("--debug", *small_run)
    assert code == 1
    assert "Traceback (most recent call last)" in err and "ValueError: boom" in err
    assert err.strip().splitlines()[-1].startswith("windpath run: internal error while solving the MDP: ValueError: boom")


@pytest.mark.parametrize(
    "module, doing",
    [
        ("windpath.objectives.paper", "building the MDP"),
        ("windpath.outputs.figures.paper", "drawing the figures"),
        ("windpath.outputs.kml", "writing the output files"),
        ("windpath.workflows.paper", "running the command"),  # a workflow module names no stage
    ],
)
def test_the_deepest_windpath_stage_in_the_traceback_names_the_activity(module, doing):
    try:
        _raiser_in(module, RuntimeError("x"))()
    except RuntimeError as err:
        assert cli_main_module.activity_of(err) == doing


def test_ctrl_c_exits_130_with_one_line_and_no_output_folder(run_cli, monkeypatch, small_run, tmp_path):
    monkeypatch.setattr("windpath.cli.run.write_case_figures", _raiser_in("windpath.outputs.figures.paper", KeyboardInterrupt()))
    code, _, err = run_cli(*small_run)
    assert code == 130 and _one_line(err) == "windpath run: interrupted"
    assert not (tmp_path / "out").exists()


def test_running_out_of_memory_is_a_one_line_user_error(run_cli, monkeypatch, small_run):
    monkeypatch.setattr("windpath.objectives.paper.build_paper_mdp", _raiser_in("windpath.objectives.paper", MemoryError()))
    code, _, err = run_cli(*small_run)
    assert code == 2
    assert _one_line(err) == "windpath run: ran out of memory while building the MDP; try a coarser grid or a smaller problem"


def _noisy(real):
    def run_case(*args, **kwargs):
        warnings.warn("library noise", RuntimeWarning)
        logging.getLogger("distributed.injected").warning("scheduler noise")
        logging.getLogger("some.library").warning("root-handled noise")
        return real(*args, **kwargs)

    return run_case


def test_library_warnings_and_log_records_stay_off_the_terminal(monkeypatch, small_run, capfd, recwarn):
    monkeypatch.setattr("windpath.cli.run.run_case", _noisy(experiments.run_case))
    assert cli_main_module.main(small_run) == 0
    out, err = capfd.readouterr()
    assert err == "" and out == ""
    assert not [w for w in recwarn if "library noise" in str(w.message)]


def test_debug_lets_warnings_and_log_records_through(monkeypatch, small_run, caplog):
    monkeypatch.setattr("windpath.cli.run.run_case", _noisy(experiments.run_case))
    with pytest.warns(RuntimeWarning, match="library noise"):
        assert cli_main_module.main(["--debug", *small_run]) == 0
    assert {"scheduler noise", "root-handled noise"} <= {r.getMessage() for r in caplog.records}


@pytest.mark.parametrize(
    "argv, message",
    [
        (["run", "paper-case1", "--airspeed", "0"], "'--airspeed': 0 m/s is out of range: give a number in (0, 343] m/s"),
        (["run", "paper-case1", "--airspeed", "1e308"], "'--airspeed': 1e+308 m/s is out of range"),
        (["run", "paper-case1", "--airspeed", "inf"], "'--airspeed': inf is not a finite number; give one in (0, 343] m/s"),
        (["run", "paper-case1", "--max-wind", "-1"], "'--max-wind': -1 m/s is out of range"),
        (["run", "paper-case1", "--gamma", "1"], "'--gamma': 1 is out of range: give a number in (0, 1)"),
        (["run", "paper-case1", "--gamma", "-0.5"], "'--gamma': -0.5 is out of range"),
        (["run", "paper-case1", "--sigma-omega-deg", "0"], "'--sigma-omega-deg': 0° is out of range: give a number in (0, 180]°"),
        (["run", "paper-case1", "--goal-reward", "inf"], "'--goal-reward': inf is not a finite number"),
        (["run", "paper-case1", "--reward-weight", "1e300"], "'--reward-weight': 1e+300 is out of range"),
        (["run", "paper-case1", "--grid", "3x40"], "'--grid': 3x40: the grid must be at least 4 x 4 cells"),
        (["run", "paper-case1", "--grid", "ax4"], "is not a grid size"),
        (["run", "paper-case1", "--start", f"{10**30},1"], "is not a cell index of any grid"),
        (["export-mdp", "paper-case1", ""], "'OUT_NPZ': the output file name is empty"),
        (["export-mdp", "paper-case1", "{tmp}"], "is an existing folder, not a file"),
        (["export-mdp", "paper-case1", "x.npz", "--grid", "100000x100000"], "more than the"),
        (["validate", "--quick", "--airspeed", "1e308"], "'--airspeed': 1e+308 m/s is out of range"),
        (["validate", "--quick", "--airspeed", "nan"], "'--airspeed': nan is not a finite number"),
        (["validate", "--cell-sizes", "1e308"], "each cell size must lie in [50, 1000] m, got 1e+308 m"),
        (["validate", "--cell-sizes", "300"], "each cell size must divide 1000 m"),
        (["validate", "--cell-sizes", "1000,,x"], "--cell-sizes must be comma-separated metres"),
        (["paper", "--seed", "-1"], "'--seed': -1 is out of range: give a number in [0, 9223372036854775807]"),
        (["paper", "--seed", "1.5"], "'--seed': '1.5' is not an integer"),
        (["paper", "--flights", "-3"], "'--flights': -3 flights is out of range: give a number in [0, 100000] flights"),
        (["paper", "--scheduler", "bogus::address"], "'bogus::address' is not a Dask scheduler address"),
        (["paper", "--scheduler", "inproc://x"], "the scheme must be one of tcp, tls, ws, wss, ucx"),
        (["paper", "--scheduler", "tcp://10.0.0.5:99999"], "the port must be a number in 1..65535"),
    ],
)
def test_every_bad_number_is_one_line_with_its_range_and_exit_2(run_cli, tmp_path, argv, message):
    out = tmp_path / "out"
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    if argv[0] in ("run", "paper"):
        argv += ["--out", str(out)]
    code, stdout, err = run_cli(*argv)
    line = _one_line(err)
    assert code == 2 and line.startswith("windpath: error: ") and message in line, line
    assert not out.exists() and not (tmp_path / "x.npz").exists()


def _closed_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def test_an_unreachable_scheduler_is_refused_in_one_line(run_cli, monkeypatch, tmp_path):
    pytest.importorskip("distributed")
    monkeypatch.setattr(distributed, "CONNECT_TIMEOUT_S", 0.5)
    address = f"tcp://127.0.0.1:{_closed_port()}"
    code, _, err = run_cli("paper", "--scheduler", address, "--out", tmp_path / "out")
    assert code == 2
    assert _one_line(err).endswith(f"could not reach the Dask scheduler at {address} within 0.5 s")
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(
    "address, expected",
    [
        ("tcp://10.0.0.5:8786", "tcp://10.0.0.5:8786"),
        ("10.0.0.5:8786", "tcp://10.0.0.5:8786"),
        (" tls://sched.example.org:8786 ", "tls://sched.example.org:8786"),
        ("tcp://[::1]:8786", "tcp://[::1]:8786"),
    ],
)
def test_scheduler_addresses_are_normalised(address, expected):
    assert check_scheduler_address(address) == expected


@pytest.mark.parametrize("address", ["", "localhost", "tcp://:8786", "a b:1", "tcp://[::1", "tcp://h:0", "udp://h:1", "h:\x00"])
def test_malformed_scheduler_addresses_are_refused(address):
    with pytest.raises(InvalidParameterError, match="not a Dask scheduler address"):
        check_scheduler_address(address)


def test_a_grid_beyond_this_machines_memory_is_refused_with_the_estimate(run_cli, tmp_path):
    code, _, err = run_cli("run", "paper-case1", "--grid", "40000x40000", "--out", tmp_path / "out")
    assert code == 2 and err.count("\n") == 1 and "40000x40000" in err and "GB" in err and "coarser grid" in err
    assert not (tmp_path / "out").exists()


def test_slow_airspeed_writes_a_report_with_dashes_not_a_crash(run_cli, tmp_path):
    # 5 m/s is slower than every wind of Case 1: the path and the straight line cannot be flown
    code, stdout, err = run_cli("run", "paper-case1", "--grid", "8x8", "--airspeed", "5", "--out", tmp_path)
    assert err == "" and code == 0
    assert "straight line not flyable" in stdout and "efficiency n/a" in stdout
    record = json.loads((tmp_path / "report.json").read_text())["cases"]["case"]
    assert record["straight_line_time_s"] is None and record["efficiency_pct"] is None
    markdown = (tmp_path / "report.md").read_text()
    assert "| straight line | — |" in markdown and "Efficiency (Eq. 17): **—**" in markdown


def test_case_markdown_writes_every_missing_number_as_a_dash():
    record = {
        "scenario": "s", "description": "d", "grid": {"rows": 4, "cols": 4, "cell_size_m": 1000.0},
        "start": [0, 0], "goal": [3, 3],
        "settings": {"airspeed_mps": 5.0, "reward_weight": 30.0, "max_wind_mps": 15.0, "discount": 0.95,
                     "goal_reward": 1000.0, "sigma_omega_deg": 20.0},
        "reached": True, "reason": "goal", "path": [[0, 0], [3, 3]],
        "path_time_s": None, "path_distance_m": None, "energy_wh": None,
        "straight_line_time_s": None, "straight_line_distance_m": None, "straight_line_energy_wh": None,
        "efficiency_pct": None, "iterations": 3, "converged": False, "residual": None, "solve_s": 0.25,
    }
    text = report_module.case_markdown(record, {})
    assert "| MDP path | — | — | — |" in text and "| straight line | — | — | — |" in text
    assert "residual —" in text and "0.25" not in text and "ms" not in text  # no wall-clock time in report.md


def test_the_traceback_file_keeps_the_warnings_and_log_records_before_a_crash(run_cli, monkeypatch, small_run):
    fail = _raiser_in("windpath.evaluation.injected", ZeroDivisionError("late"))

    def run_case(*args, **kwargs):
        warnings.warn("numpy said something", RuntimeWarning)
        logging.getLogger("distributed.scheduler").warning("dask said something")
        fail()

    monkeypatch.setattr("windpath.cli.run.run_case", run_case)
    code, _, err = run_cli(*small_run)
    line = _one_line(err)
    assert code == 1 and "internal error while evaluating the path: ZeroDivisionError: late" in line
    path = Path(line.split("full traceback in ", 1)[1].split(" (", 1)[0])
    try:
        text = path.read_text()
    finally:
        path.unlink()
    assert "RuntimeWarning" in text and "numpy said something" in text and "dask said something" in text
