"""Output folders that never lose data: staging, publication, the run manifest, locks, signals."""

import contextlib
import errno
import hashlib
import json
import os
import select
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

import windpath.outputs.outdir as outdir
from windpath.errors import OutputError
from windpath.outputs.outdir import (
    MANIFEST,
    Interrupted,
    check_output_file,
    check_output_folder,
    output_files,
    output_folder,
    read_manifest,
    staged_output_dir,
)

SRC = str(Path(__file__).resolve().parent.parent / "src")


def snapshot(folder: Path) -> dict:
    """Every path under ``folder`` with its bytes (None for a folder): what must not change."""
    return {
        str(p.relative_to(folder)): (None if p.is_dir() else p.read_bytes())
        for p in sorted(folder.rglob("*"))
    }


def hidden_leftovers(folder: Path) -> list[str]:
    """windpath stages and lock files left in ``folder``."""
    return sorted(p.name for p in folder.iterdir() if p.name.startswith(".windpath-") and p.name != MANIFEST)


def write_run(out: Path, files: dict, *, force: bool = False) -> None:
    with output_folder(out, command="test", force=force, signals=False) as stage:
        for name, text in files.items():
            (stage / name).write_text(text)


# ---------------------------------------------------------------------------------------------
# publication and the manifest


def test_a_new_folder_is_the_stage_renamed_with_a_manifest_of_sha256s(tmp_path):
    out = tmp_path / "results"
    with output_folder(out, command="paper", signals=False) as stage:
        assert stage.parent == tmp_path and not out.exists()  # staged beside --out, not inside
        assert f".{os.getpid()}." in stage.name  # the stage names its owner
        (stage / "report.md").write_text("# report\n")
        (stage / "case1.png").write_bytes(b"\x89PNG fake")
        inode = os.stat(stage).st_ino
    assert os.stat(out).st_ino == inode  # one rename, no copy
    assert sorted(os.listdir(out)) == sorted([MANIFEST, "report.md", "case1.png"])
    doc = json.loads((out / MANIFEST).read_text())
    assert doc["command"] == "paper" and doc["complete"] is True
    assert doc["files"] == {
        "case1.png": [hashlib.sha256(b"\x89PNG fake").hexdigest()],
        "report.md": [hashlib.sha256(b"# report\n").hexdigest()],
    }
    assert hidden_leftovers(tmp_path) == []  # no stage, no lock file


def test_a_failed_run_leaves_an_existing_folder_exactly_as_it_was(tmp_path):
    out = tmp_path / "out"
    write_run(out, {"report.md": "old", "case_visits.png": "old png"})
    (out / "notes.txt").write_text("mine")
    before = snapshot(out)
    with pytest.raises(RuntimeError):
        with output_folder(out, command="test", signals=False) as stage:
            (stage / "report.md").write_text("new")
            raise RuntimeError("a writer failed")
    assert snapshot(out) == before
    assert hidden_leftovers(tmp_path) == [] and hidden_leftovers(out) == []


def test_a_failed_run_removes_only_the_empty_folders_it_made(tmp_path):
    with pytest.raises(RuntimeError):
        with output_folder(tmp_path / "a" / "b" / "out", command="test", signals=False) as stage:
            (stage / "x").write_text("x")
            raise RuntimeError
    assert os.listdir(tmp_path) == []
    with pytest.raises(RuntimeError):
        with output_folder(tmp_path / "a" / "b" / "out", command="test", signals=False) as stage:
            (tmp_path / "a" / "saved meanwhile.txt").write_text("mine")
            raise RuntimeError
    assert os.listdir(tmp_path / "a") == ["saved meanwhile.txt"]  # its folder is kept


@pytest.mark.parametrize("fail", [False, True])
def test_a_file_saved_into_the_new_folder_during_the_run_survives(tmp_path, fail):
    out = tmp_path / "out"
    with pytest.raises(RuntimeError) if fail else contextlib.nullcontext():
        with output_folder(out, command="test", signals=False) as stage:
            (stage / "report.md").write_text("new")
            out.mkdir()  # the user makes the folder and saves a file there meanwhile
            (out / "saved.txt").write_text("mine")
            if fail:
                raise RuntimeError("a writer failed")
    assert (out / "saved.txt").read_text() == "mine"
    assert sorted(os.listdir(out)) == (["saved.txt"] if fail else sorted([MANIFEST, "report.md", "saved.txt"]))
    assert hidden_leftovers(tmp_path) == []


def test_a_new_run_replaces_the_previous_run_as_a_whole_and_keeps_the_users_files(tmp_path):
    out = tmp_path / "out"
    write_run(out, {"report.md": "case 3", "case_visits.png": "visits"})
    (out / "notes.txt").write_text("mine")
    write_run(out, {"report.md": "case 1"})
    assert sorted(os.listdir(out)) == sorted([MANIFEST, "report.md", "notes.txt"])  # stale png gone
    assert (out / "report.md").read_text() == "case 1" and (out / "notes.txt").read_text() == "mine"
    assert set(read_manifest(out)) == {"report.md"}


def test_a_file_changed_since_windpath_wrote_it_is_neither_overwritten_nor_removed(tmp_path):
    out = tmp_path / "out"
    write_run(out, {"report.md": "old", "case_visits.png": "visits"})
    (out / "report.md").write_text("edited by hand")
    before = snapshot(out)
    with pytest.raises(OutputError, match=r"report\.md exists and was changed since windpath wrote it"):
        write_run(out, {"report.md": "new"})
    assert snapshot(out) == before
    (out / "report.md").write_text("old")  # back as windpath wrote it
    (out / "case_visits.png").write_text("annotated")  # now the user's
    write_run(out, {"report.md": "new"})
    assert (out / "case_visits.png").read_text() == "annotated" and (out / "report.md").read_text() == "new"


def test_a_folder_without_a_manifest_takes_new_files_beside_but_never_over_the_users(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    (out / "report.md").write_text("my own report")
    before = snapshot(out)
    with pytest.raises(OutputError, match=r"out/report\.md exists and was not written by windpath.*--force") as info:
        write_run(out, {"report.md": "new", "map.png": "png"})
    assert len(str(info.value).splitlines()) == 1
    assert snapshot(out) == before
    write_run(out, {"report.md": "new", "map.png": "png"}, force=True)
    assert (out / "report.md").read_text() == "new" and (out / "notes.txt").read_text() == "mine"
    assert set(read_manifest(out)) == {"report.md", "map.png"}


@pytest.mark.parametrize("force", [False, True])
def test_a_target_that_is_a_folder_is_refused_before_any_file_moves(tmp_path, force):
    out = tmp_path / "out"
    names = ["report.json", "a.png", "b.png", "c.png", "map.html", "path.kml", "path.gpx", "zz.txt", "report.md"]
    write_run(out, {name: "old " + name for name in names})
    (out / "report.md").unlink()
    (out / "report.md").mkdir()
    (out / "report.md" / "inside.txt").write_text("mine")
    before = snapshot(out)
    with pytest.raises(OutputError, match=r"cannot replace .*report\.md: it is a folder"):
        write_run(out, {name: "new " + name for name in names}, force=force)
    assert snapshot(out) == before  # report.json and the others untouched
    assert hidden_leftovers(tmp_path) == []


def test_a_manifest_naming_files_outside_the_folder_is_ignored(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    victim = tmp_path / "victim.txt"
    victim.write_text("keep")
    digest = hashlib.sha256(b"keep").hexdigest()
    (out / MANIFEST).write_text(json.dumps({"files": {"../victim.txt": [digest], "/etc/hostname": [digest]}}))
    write_run(out, {"report.md": "new"})
    assert victim.read_text() == "keep"


def test_an_empty_existing_folder_keeps_its_own_inode(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    inode = os.stat(out).st_ino
    write_run(out, {"report.md": "new"})
    assert os.stat(out).st_ino == inode and (out / "report.md").read_text() == "new"


def test_staged_output_dir_writes_no_manifest_and_replaces_same_names(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "a.txt").write_text("old")
    (out / "keep.txt").write_text("keep")
    with staged_output_dir(out) as stage:
        (stage / "a.txt").write_text("new")
    assert sorted(os.listdir(out)) == ["a.txt", "keep.txt"] and (out / "a.txt").read_text() == "new"


def test_output_files_replace_only_the_named_files(tmp_path):
    (tmp_path / "other.txt").write_text("mine")
    (tmp_path / "m.npz").write_text("old")
    with output_files(tmp_path / "m.npz", command="export-mdp", signals=False) as stage:
        assert stage.parent == tmp_path
        (stage / "m.npz").write_text("new")
        (stage / "m.transitions.npz").write_text("new t")
    assert sorted(os.listdir(tmp_path)) == ["m.npz", "m.transitions.npz", "other.txt"]
    assert (tmp_path / "m.npz").read_text() == "new"
    (tmp_path / "m.transitions.npz").unlink()
    (tmp_path / "m.transitions.npz").mkdir()
    with pytest.raises(OutputError, match="it is a folder"):
        with output_files(tmp_path / "m.npz", command="export-mdp", signals=False) as stage:
            (stage / "m.npz").write_text("newer")
            (stage / "m.transitions.npz").write_text("newer t")
    assert (tmp_path / "m.npz").read_text() == "new"  # nothing moved


# ---------------------------------------------------------------------------------------------
# checks before any work


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda tmp: "", "empty string"),
        (lambda tmp: tmp / ("a" * 300), "300 bytes long"),
        (lambda tmp: tmp / ("é" * 128) / "out", "256 bytes long"),  # bytes, not characters
        (lambda tmp: (tmp / "f").write_text("x") and tmp / "f", "exists and is not a folder"),
        (lambda tmp: (tmp / "f").write_text("x") and tmp / "f" / "out", "is not a folder"),
        (lambda tmp: os.symlink(tmp / "nowhere", tmp / "link") or tmp / "link", "broken symbolic link"),
    ],
)
def test_unusable_output_folders_are_refused_in_one_line(tmp_path, make, message):
    target = make(tmp_path)
    with pytest.raises(OutputError, match=message) as info:
        check_output_folder(target)
    assert len(str(info.value).splitlines()) == 1
    with pytest.raises(OutputError, match=message):
        with output_folder(target, command="test", signals=False):
            pytest.fail("the body must not run")
    assert not [p for p in os.listdir(tmp_path) if p.startswith(".")]


def test_a_newline_in_a_name_keeps_the_message_on_one_line(tmp_path):
    (tmp_path / "f").write_text("a file")
    with pytest.raises(OutputError, match="is not a folder") as info:
        check_output_folder(tmp_path / "f" / "two\nlines")
    assert len(str(info.value).splitlines()) == 1 and "two\\nlines" in str(info.value)


def test_hidden_folders_that_are_not_stages_are_never_swept(tmp_path):
    mine = [tmp_path / ".windpath-settings", tmp_path / ".windpath-0123456789abcdef.1.x.stage.bak"]
    for folder in mine:
        folder.mkdir()
        (folder / "f").write_text("mine")
    write_run(tmp_path / "out", {"a": "a"})
    assert all((folder / "f").read_text() == "mine" for folder in mine)


def test_a_255_byte_name_is_fine(tmp_path):
    assert check_output_folder(tmp_path / ("a" * 255)) == tmp_path / ("a" * 255)


def test_output_file_checks(tmp_path):
    with pytest.raises(OutputError, match="empty string"):
        check_output_file("")
    with pytest.raises(OutputError, match="it is a folder"):
        check_output_file(tmp_path)
    with pytest.raises(OutputError, match="300 bytes"):
        check_output_file(tmp_path / ("m" * 296 + ".npz"))


# ---------------------------------------------------------------------------------------------
# locks


def test_a_second_run_into_the_same_folder_is_refused_at_once(tmp_path):
    out = tmp_path / "out"
    (tmp_path / "alias").symlink_to(tmp_path)
    with output_folder(out, command="plan", signals=False):
        for spelling in (out, tmp_path / "x" / ".." / "out", tmp_path / "alias" / "out"):
            with pytest.raises(OutputError, match=r"another windpath run \(pid \d+, plan\) is writing to") as info:
                with output_folder(spelling, command="plan", signals=False):
                    pytest.fail("the second run must not start")
            assert len(str(info.value).splitlines()) == 1
        write_run(tmp_path / "elsewhere", {"a": "a"})  # another folder in the same parent is free
    write_run(out, {"a": "a"})  # free again once the first run ended
    assert hidden_leftovers(tmp_path) == []


# ---------------------------------------------------------------------------------------------
# signals, in real child processes

CHILD = textwrap.dedent(
    """
    import signal, sys, time
    signal.signal(signal.SIGINT, signal.default_int_handler)  # as on a terminal, even when started in the background
    for name in ("SIGTERM", "SIGHUP"):
        signal.signal(getattr(signal, name), signal.SIG_DFL)
    if "--nohup" in sys.argv:
        signal.signal(signal.SIGHUP, signal.SIG_IGN)
    from windpath.outputs.outdir import exit_on_signal, output_folder

    @exit_on_signal
    def main(out):
        with output_folder(out, command="child") as stage:
            (stage / "report.md").write_text("new")
            (stage / "case_visits.png").write_text("new png")
            print(stage, flush=True)
            time.sleep(120)  # until the test signals

    main(sys.argv[1])
    """
)


def start_child(*argv, script=CHILD):
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([SRC, os.environ.get("PYTHONPATH", "")])}
    return subprocess.Popen(
        [sys.executable, "-c", script, *map(str, argv)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env
    )


def wait_for_line(proc, timeout_s=120.0) -> str:
    """The child's first stdout line (it prints once it is staged), or fail with its stderr."""
    ready, _, _ = select.select([proc.stdout], [], [], timeout_s)
    line = proc.stdout.readline() if ready else ""
    if not line:
        proc.kill()
        pytest.fail(f"the child never got staged: {proc.communicate()[1]}")
    return line.strip()


@pytest.fixture
def previous_run(tmp_path):
    """--out holding an earlier run and a file the user saved there."""
    out = tmp_path / "out"
    write_run(out, {"report.md": "old", "report.json": "{}"})
    (out / "notes.txt").write_text("mine")
    return out


@pytest.mark.parametrize("sig, status", [(signal.SIGINT, 130), (signal.SIGTERM, 143), (signal.SIGHUP, 129)])
def test_a_signal_while_staged_removes_the_stage_and_exits_128_plus_its_number(tmp_path, previous_run, sig, status):
    before = snapshot(previous_run)
    proc = start_child(previous_run)
    stage = Path(wait_for_line(proc))
    assert stage.parent == tmp_path and sorted(os.listdir(stage)) == ["case_visits.png", "report.md"]
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == status
    assert err.splitlines() == [f"windpath: stopped by {signal.Signals(sig).name}; no output was written"]
    assert snapshot(previous_run) == before
    assert hidden_leftovers(tmp_path) == [] and not stage.exists()


def test_a_signal_into_a_new_folder_leaves_no_folder(tmp_path):
    proc = start_child(tmp_path / "new" / "out")
    wait_for_line(proc)
    proc.send_signal(signal.SIGTERM)
    proc.communicate(timeout=60)
    assert proc.returncode == 143 and os.listdir(tmp_path) == []


def test_an_ignored_sighup_stays_ignored(tmp_path, previous_run):
    before = snapshot(previous_run)
    proc = start_child(previous_run, "--nohup")
    wait_for_line(proc)
    proc.send_signal(signal.SIGHUP)  # nohup: the run goes on ...
    proc.send_signal(signal.SIGTERM)  # ... until it is terminated (SIGHUP, the lower number, would come first)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 143 and "stopped by SIGTERM" in err
    assert snapshot(previous_run) == before


def test_a_second_run_is_refused_while_a_first_process_holds_the_folder(tmp_path, previous_run):
    proc = start_child(previous_run)
    wait_for_line(proc)
    try:
        with pytest.raises(OutputError, match=rf"another windpath run \(pid {proc.pid}, child\)"):
            write_run(previous_run, {"report.md": "second"})
    finally:
        proc.send_signal(signal.SIGTERM)
        proc.communicate(timeout=60)
    assert (previous_run / "report.md").read_text() == "old"


def test_the_stage_of_a_killed_run_is_swept_by_the_next_run_into_the_same_parent(tmp_path, previous_run):
    proc = start_child(tmp_path / "other")
    stage = Path(wait_for_line(proc))
    proc.kill()  # SIGKILL: no clean-up possible
    proc.communicate(timeout=60)
    assert stage.exists()
    live = tmp_path / f".windpath-{'0' * 16}.1.abcdefgh.stage"  # pid 1 is alive: not swept
    live.mkdir()
    write_run(previous_run, {"report.md": "next"})
    assert not stage.exists() and live.exists()
    write_run(tmp_path / "other", {"a": "a"})  # the killed run's lock died with it
    assert sorted(hidden_leftovers(tmp_path)) == [live.name]


def test_a_signal_during_publication_lets_it_finish_and_says_so(tmp_path, previous_run, monkeypatch):
    before_handler = signal.getsignal(signal.SIGTERM)
    real = outdir._Run._move_manifest

    def signal_midway(self, text):
        os.kill(os.getpid(), signal.SIGTERM)  # arrives while the files are being moved in
        return real(self, text)

    monkeypatch.setattr(outdir._Run, "_move_manifest", signal_midway)
    with pytest.raises(Interrupted) as info:
        with output_folder(previous_run, command="test") as stage:
            (stage / "report.md").write_text("new")
    assert info.value.exit_status == 143 and "after writing every output" in str(info.value)
    assert (previous_run / "report.md").read_text() == "new" and not (previous_run / "report.json").exists()
    assert read_manifest(previous_run) == {"report.md": [hashlib.sha256(b"new").hexdigest()]}
    assert signal.getsignal(signal.SIGTERM) == before_handler  # handlers restored


def test_a_signal_in_the_body_in_process_raises_interrupted_and_restores_the_handlers(tmp_path, previous_run):
    before_handler = signal.getsignal(signal.SIGTERM)
    before = snapshot(previous_run)
    with pytest.raises(Interrupted) as info:
        with output_folder(previous_run, command="test") as stage:
            (stage / "report.md").write_text("new")
            os.kill(os.getpid(), signal.SIGTERM)
            pytest.fail("the signal must stop the body")
    assert info.value.exit_status == 143 and str(info.value) == "stopped by SIGTERM; no output was written"
    assert snapshot(previous_run) == before and hidden_leftovers(tmp_path) == []
    assert signal.getsignal(signal.SIGTERM) == before_handler


def test_a_full_disk_names_the_file_not_the_stage_and_says_what_to_do(tmp_path, previous_run, monkeypatch):
    before = snapshot(previous_run)

    def full(self, data):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(Path, "write_bytes", full)
    with pytest.raises(OutputError) as info:
        with output_folder(previous_run, command="test") as stage:
            outdir.write_bytes_atomic(stage / "map.png", b"png")
    assert str(info.value) == (
        "cannot write map.png: No space left on device; free some space, or choose an output folder on another disk"
    )
    assert snapshot(previous_run) == before and hidden_leftovers(tmp_path) == []


def test_an_output_folder_on_a_read_only_file_system_says_so(tmp_path, monkeypatch):
    class ReadOnly:
        f_flag = os.ST_RDONLY

    monkeypatch.setattr(os, "access", lambda *a, **k: False)
    monkeypatch.setattr(os, "statvfs", lambda path: ReadOnly())
    with pytest.raises(OutputError, match=r"cannot write to output folder .*: it is on a read-only file system"):
        check_output_folder(tmp_path)


class _Closes:
    """An object whose finaliser runs Python code, as xarray's file manager does when a dataset
    is dropped; the signal comes while it runs, and Python drops the handler's exception there."""

    def __del__(self):
        os.kill(os.getpid(), signal.SIGHUP)
        sum(range(1000))  # the handler runs here


def test_a_signal_whose_exception_python_drops_still_stops_the_run_quietly(tmp_path, previous_run, capfd):
    before = snapshot(previous_run)
    with pytest.raises(Interrupted) as info:
        with output_folder(previous_run, command="test") as stage:
            (stage / "report.md").write_text("new")
            closing = _Closes()
            del closing
            (stage / "report.json").write_text("{}")  # the body goes on as if nothing had come
    assert info.value.exit_status == 129 and str(info.value) == "stopped by SIGHUP; no output was written"
    assert snapshot(previous_run) == before and hidden_leftovers(tmp_path) == []
    assert capfd.readouterr().err == ""  # no "Exception ignored in ..." traceback


def test_a_signal_that_surfaces_as_another_exception_is_reported_as_the_signal(tmp_path, previous_run):
    # a compiled numba function hands a handler's exception back as a SystemError
    before = snapshot(previous_run)
    with pytest.raises(Interrupted) as info:
        with output_folder(previous_run, command="test") as stage:
            (stage / "report.md").write_text("new")
            try:
                os.kill(os.getpid(), signal.SIGINT)
                time.sleep(1.0)
            except Interrupted as stop:
                raise SystemError("returned a result with an exception set") from stop
    assert info.value.exit_status == 130 and snapshot(previous_run) == before


CLI_CHILD = textwrap.dedent(
    """
    import signal, sys, time
    signal.signal(signal.SIGINT, signal.default_int_handler)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    import windpath.outputs.outdir as outdir

    real = outdir._Run.publish

    def held(self, guard):  # every output is in the stage; wait here for the test's signal
        print(self.stage, flush=True)
        time.sleep(120)
        return real(self, guard)

    outdir._Run.publish = held
    from windpath.cli.main import main
    sys.exit(main(sys.argv[1:]))
    """
)


LOADING_CHILD = textwrap.dedent(
    """
    import signal, sys, time
    signal.signal(signal.SIGINT, signal.default_int_handler)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    import windpath.cli.main as cli_main

    real = cli_main._Group.get_command

    def slow(self, ctx, name):  # the command's modules load: wait here for the test's signal
        print("loading", flush=True)
        time.sleep(120)
        return real(self, ctx, name)

    cli_main._Group.get_command = slow
    sys.exit(cli_main.main(sys.argv[1:]))
    """
)


@pytest.mark.parametrize("sig, status", [(signal.SIGINT, 130), (signal.SIGTERM, 143), (signal.SIGHUP, 129)])
def test_a_command_stopped_while_its_modules_load_says_so_in_one_line(tmp_path, sig, status):
    proc = start_child("run", "paper-case1", "--out", tmp_path / "out", "--quiet", script=LOADING_CHILD)
    assert wait_for_line(proc) == "loading"
    proc.send_signal(sig)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == status and out == ""
    assert err.splitlines() == [f"windpath: stopped by {signal.Signals(sig).name}; no output was written"]
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("sig, status", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_the_run_command_stopped_while_staged_exits_cleanly(tmp_path, previous_run, sig, status):
    before = snapshot(previous_run)
    proc = start_child("run", "paper-case1", "--out", previous_run, "--quiet", script=CLI_CHILD)
    stage = Path(wait_for_line(proc))
    assert {"report.json", "report.md", "case_wind_path.png"} <= set(os.listdir(stage))
    proc.send_signal(sig)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == status and out == ""
    assert err.splitlines() == [f"windpath: stopped by {signal.Signals(sig).name}; no output was written"]
    assert snapshot(previous_run) == before and hidden_leftovers(tmp_path) == []
