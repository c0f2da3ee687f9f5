"""The figure helper: draws the writers that pickle, fails as a forked child does, leaves nothing running."""

import functools
import os
import signal
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from windpath.errors import DataError, OutputError
from windpath.outputs import figure_server as figure_server_module
from windpath.outputs import fork_safety
from windpath.outputs.figure_server import current_server, figure_server
from windpath.outputs.forked import write_files
from written_lines import wait_for_line

pytestmark = [
    pytest.mark.skipif(not sys.platform.startswith("linux"), reason="the helper forks, on Linux only"),
    pytest.mark.filterwarnings("ignore:os.fork:RuntimeWarning"),  # the suite loads JAX elsewhere
]


@pytest.fixture(autouse=True)
def _fork_despite_the_suites_imports(monkeypatch):
    monkeypatch.setattr(fork_safety, "FORK_UNSAFE_MODULES", ())


# writers at module level pickle; the helper's workers run them
def _ids_writer(path):
    path.write_text(f"{os.getpid()} {os.getppid()}\n")


def _sum_writer(values, path):
    path.write_text(f"{values.sum()!r} {values.dtype} {values.shape}\n")


def _failing_writer(path):
    raise DataError("map.html needs longitude / latitude")


def _killed_writer(path):
    os.kill(os.getpid(), signal.SIGKILL)


def _slow_writer(path):
    path.write_text(f"{os.getpid()}\n")
    time.sleep(60)


def _ids(path):
    pid, parent = path.read_text().split()
    return int(pid), int(parent)


def _alive(pid: int) -> bool:
    """Whether ``pid`` runs (a zombie waiting for its reaper does not)."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except FileNotFoundError:
        return False


def _gone(pid: int, seconds=10.0) -> bool:
    """Whether ``pid`` stops running within ``seconds`` (a SIGKILL is delivered asynchronously)."""
    deadline = time.monotonic() + seconds
    while _alive(pid) and time.monotonic() < deadline:
        time.sleep(0.01)
    return not _alive(pid)


def test_the_helper_draws_the_writers_that_pickle_and_this_process_forks_the_others(tmp_path):
    writers = {"a.png": _ids_writer, "b.png": lambda path: _ids_writer(path), "c.txt": _ids_writer}
    with figure_server(("json",)) as server:
        assert current_server() is server
        write_files(writers, tmp_path, list(writers), forked=("a.png", "b.png"))
        helper = server.pid
    assert current_server() is None
    assert _ids(tmp_path / "a.png")[1] == helper  # a worker of the helper
    b_pid, b_parent = _ids(tmp_path / "b.png")  # a lambda does not pickle: forked here
    assert b_parent == os.getpid() and b_pid != os.getpid()
    assert _ids(tmp_path / "c.txt")[0] == os.getpid()
    assert _gone(helper)


def test_arrays_reach_the_helper_intact_and_a_job_over_the_size_limit_is_not_sent(tmp_path, monkeypatch):
    values = np.arange(200, dtype=np.float32).reshape(10, 20)[:, ::2]  # not contiguous: pickled in band
    with figure_server(()) as server:
        job = server.submit(functools.partial(_sum_writer, np.asfortranarray(values)), tmp_path / "f.txt")
        assert os.waitstatus_to_exitcode(server.wait(job)[0]) == 0
        job = server.submit(functools.partial(_sum_writer, values), tmp_path / "v.txt")
        assert os.waitstatus_to_exitcode(server.wait(job)[0]) == 0
        monkeypatch.setattr(figure_server_module, "MAX_JOB_BYTES", values.nbytes - 1)
        assert server.submit(functools.partial(_sum_writer, values), tmp_path / "big.txt") is None
    want = f"{values.sum()!r} float32 (10, 10)\n"
    assert (tmp_path / "f.txt").read_text() == want and (tmp_path / "v.txt").read_text() == want
    assert not (tmp_path / "big.txt").exists()


def test_writers_sent_together_share_their_arrays_and_count_them_once(tmp_path, monkeypatch):
    values = np.arange(1000.0)
    monkeypatch.setattr(figure_server_module, "MAX_JOB_BYTES", values.nbytes + values.nbytes // 2)
    jobs = [(functools.partial(_sum_writer, values), tmp_path / "a.txt"),
            (functools.partial(_sum_writer, values), tmp_path / "b.txt")]
    with figure_server(()) as server:
        ids = server.submit_all(jobs)
        assert ids is not None and len(set(ids)) == 2  # under the limit: the shared array counts once
        assert all(os.waitstatus_to_exitcode(server.wait(job)[0]) == 0 for job in ids)
        other = np.arange(1000.0)
        assert server.submit_all([jobs[0], (functools.partial(_sum_writer, other), tmp_path / "c.txt")]) is None
    want = f"{values.sum()!r} float64 (1000,)\n"
    assert (tmp_path / "a.txt").read_text() == want and (tmp_path / "b.txt").read_text() == want
    assert not (tmp_path / "c.txt").exists()


def test_a_writers_exception_in_the_helper_is_raised_here_with_its_traceback(tmp_path):
    with figure_server(()), pytest.raises(DataError, match="needs longitude") as caught:
        write_files({"map.html": _failing_writer}, tmp_path, ["map.html"], forked=("map.html",))
    assert any("child process writing map.html" in note for note in caught.value.__notes__)


def test_a_worker_killed_by_a_signal_is_an_output_error_naming_the_file(tmp_path):
    with figure_server(()), pytest.raises(OutputError, match="process writing map.png was killed by SIGKILL"):
        write_files({"map.png": _killed_writer}, tmp_path, ["map.png"], forked=("map.png",))


def test_closing_the_helper_kills_it_and_the_worker_still_drawing(tmp_path):
    with figure_server(()) as server:
        assert server.submit(_slow_writer, tmp_path / "slow.png") is not None
        wait_for_line(tmp_path / "slow.png")
        worker = int((tmp_path / "slow.png").read_text())
        assert _alive(worker) and _alive(server.pid)
    assert _gone(worker) and _gone(server.pid)


def test_a_failure_here_stops_the_helpers_workers(tmp_path):
    def failing(path):
        wait_for_line(tmp_path / "slow.png")
        raise OutputError("disk full")

    with figure_server(()) as server:
        with pytest.raises(OutputError, match="disk full"):
            write_files({"slow.png": _slow_writer, "report.json": failing}, tmp_path, ["slow.png", "report.json"],
                        forked=("slow.png",))
        assert not server.alive and current_server() is None  # later figures are forked here
    assert _gone(int((tmp_path / "slow.png").read_text()))


def test_writers_go_back_to_this_process_when_the_helper_died(tmp_path):
    with figure_server(()) as server:
        os.kill(server.pid, signal.SIGKILL)
        assert _gone(server.pid)
        write_files({"a.png": _ids_writer}, tmp_path, ["a.png"], forked=("a.png",))
    assert _ids(tmp_path / "a.png")[1] == os.getpid()


def test_a_disabled_or_unforkable_helper_is_none(monkeypatch):
    with figure_server(("json",), enabled=False) as server:
        assert server is None and current_server() is None
    monkeypatch.setenv(fork_safety.NO_FORK_VARIABLE, "1")
    with figure_server(("json",)) as server:
        assert server is None


def test_windpath_plan_sends_its_maps_to_the_helper(run_cli, tmp_path, monkeypatch):
    from mission_standin import standin_mission

    sent = []
    submit_all = figure_server_module.FigureServer.submit_all

    def recording(self, jobs):
        ids = submit_all(self, jobs)
        sent.append(sorted((Path(path).name, ids is not None) for _, path in jobs))
        return ids

    monkeypatch.setattr(figure_server_module.FigureServer, "submit_all", recording)
    monkeypatch.setattr("windpath.cli.plan.load_mission", lambda path: standin_mission())
    mission = tmp_path / "mission.toml"
    mission.write_text('[planner]\nobjective = "time"\n')
    code, _, err = run_cli("plan", mission, "--out", tmp_path / "out", "--quiet")
    assert code == 0, err
    assert sent == [[("map.html", True), ("map.png", True)]]  # in one message: the wind is sent once
    assert (tmp_path / "out" / "map.png").stat().st_size > 0 and current_server() is None
