"""Writers run in forked children: same files, the child's errors raised here, nothing left running."""

import os
import signal
import sys
import time
import types

import pytest

from windpath.errors import DataError, OutputError
from windpath.outputs import fork_safety
from windpath.outputs.forked import NO_FORK_VARIABLE, background_writes, can_fork, write_files
from windpath.outputs.outdir import Interrupted
from written_lines import wait_for_line

pytestmark = [
    pytest.mark.skipif(not sys.platform.startswith("linux"), reason="writers are forked only on Linux"),
    # the suite loads JAX elsewhere; these children only write a few bytes
    pytest.mark.filterwarnings("ignore:os.fork:RuntimeWarning"),
]


@pytest.fixture(autouse=True)
def _fork_despite_the_suites_imports(monkeypatch):
    monkeypatch.setattr(fork_safety, "FORK_UNSAFE_MODULES", ())


def _pid_writer(path):
    path.write_text(f"{os.getpid()}\n")


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return True


class _Counter:
    def __init__(self):
        self.n = 0

    def advance(self, n=1):
        self.n += n


def test_forked_writers_run_in_children_and_the_others_here(tmp_path):
    writers = {name: _pid_writer for name in ("a.txt", "b.txt", "c.txt", "d.txt")}
    bar = _Counter()
    write_files(writers, tmp_path, list(writers), forked=("a.txt", "b.txt", "c.txt"), bar=bar)
    pids = {name: int((tmp_path / name).read_text()) for name in writers}
    assert pids["d.txt"] == os.getpid()
    assert len({pids["a.txt"], pids["b.txt"], pids["c.txt"], os.getpid()}) == 4  # three children
    assert bar.n == 4
    assert not any(_alive(pids[name]) for name in ("a.txt", "b.txt", "c.txt"))  # all reaped


def test_a_loaded_fork_unsafe_library_keeps_the_writers_here(tmp_path, monkeypatch):
    assert can_fork()
    monkeypatch.setattr(fork_safety, "FORK_UNSAFE_MODULES", ("windpath_test_threaded_runtime",))
    monkeypatch.setitem(sys.modules, "windpath_test_threaded_runtime", types.ModuleType("windpath_test_threaded_runtime"))
    assert not can_fork()
    write_files({"a.txt": _pid_writer}, tmp_path, ["a.txt"], forked=("a.txt",))
    assert int((tmp_path / "a.txt").read_text()) == os.getpid()


def test_without_fork_every_writer_runs_here(tmp_path, monkeypatch):
    monkeypatch.setenv(NO_FORK_VARIABLE, "1")
    assert not can_fork()
    writers = {name: _pid_writer for name in ("a.txt", "b.txt")}
    write_files(writers, tmp_path, list(writers), forked=("a.txt",))
    assert {int((tmp_path / n).read_text()) for n in writers} == {os.getpid()}


def test_a_childs_exception_is_raised_here_with_its_traceback(tmp_path):
    def bad(path):
        raise DataError("map.html needs longitude / latitude")

    with pytest.raises(DataError, match="needs longitude") as caught:
        write_files({"map.html": bad, "x.txt": _pid_writer}, tmp_path, ["map.html", "x.txt"], forked=("map.html",))
    assert any("child process writing map.html" in note for note in caught.value.__notes__)


def test_an_exception_that_does_not_pickle_comes_back_as_its_text(tmp_path):
    class Local(Exception):  # defined in a function: pickle cannot find it again
        pass

    def bad(path):
        raise Local("odd failure")

    with pytest.raises(OutputError, match="Local: odd failure"):
        write_files({"f": bad}, tmp_path, ["f"], forked=("f",))


def test_a_child_killed_by_a_signal_is_an_output_error_naming_the_file(tmp_path):
    def killed(path):
        os.kill(os.getpid(), signal.SIGKILL)

    with pytest.raises(OutputError, match="process writing map.png was killed by SIGKILL"):
        write_files({"map.png": killed}, tmp_path, ["map.png"], forked=("map.png",))


def test_a_child_stopped_by_sigterm_stops_the_run(tmp_path):
    def terminated(path):
        os.kill(os.getpid(), signal.SIGTERM)  # the child's handler is the default one: it dies
        time.sleep(30)

    with pytest.raises(Interrupted) as caught:
        write_files({"map.png": terminated}, tmp_path, ["map.png"], forked=("map.png",))
    assert caught.value.signum == signal.SIGTERM and caught.value.exit_status == 143


def test_children_still_running_when_this_process_fails_are_killed(tmp_path):
    def slow(path):
        _pid_writer(path)
        time.sleep(60)

    def failing(path):
        wait_for_line(tmp_path / "slow.png", seconds=10.0)
        raise OutputError("disk full")

    started = time.monotonic()
    with pytest.raises(OutputError, match="disk full"):
        write_files({"slow.png": slow, "report.json": failing}, tmp_path, ["slow.png", "report.json"],
                    forked=("slow.png",))
    assert time.monotonic() - started < 30
    assert not _alive(int((tmp_path / "slow.png").read_text()))


def test_background_writes_run_beside_the_block_and_are_all_written_when_it_ends(tmp_path):
    def slow_pid_writer(path):
        time.sleep(0.2)
        _pid_writer(path)

    with background_writes() as writes:
        writes.start({"a.png": slow_pid_writer, "b.txt": _pid_writer}, tmp_path, ["a.png", "b.txt"], forked=("a.png",))
        assert int((tmp_path / "b.txt").read_text()) == os.getpid()  # written here, at once
        assert not (tmp_path / "a.png").exists()  # still being drawn while the block goes on
        writes.start({"c.png": slow_pid_writer}, tmp_path, ["c.png"], forked=("c.png",))
    pids = {int((tmp_path / name).read_text()) for name in ("a.png", "c.png")}
    assert os.getpid() not in pids and not any(_alive(pid) for pid in pids)


def test_background_writes_left_by_an_exception_are_stopped(tmp_path):
    def slow(path):
        _pid_writer(path)
        time.sleep(60)

    started = time.monotonic()
    with pytest.raises(DataError, match="next case failed"), background_writes() as writes:
        writes.start({"slow.png": slow}, tmp_path, ["slow.png"], forked=("slow.png",))
        wait_for_line(tmp_path / "slow.png", seconds=10.0)
        raise DataError("next case failed")
    assert time.monotonic() - started < 30
    assert not _alive(int((tmp_path / "slow.png").read_text()))
