"""The ``windpath`` command as a process: what it prints reaches a pipe, its exit status is kept,
and a command imports only what it needs."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src"


def _windpath(*args: str, code: str = "from windpath.cli.main import main; main()") -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(SRC), os.environ.get("PYTHONPATH", "")]))
    return subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True, env=env, timeout=120)


def test_the_command_flushes_its_output_into_a_pipe_and_keeps_the_exit_status(tmp_path):
    ok = _windpath("--help")
    assert ok.returncode == 0 and "plan" in ok.stdout and ok.stdout.endswith("\n")
    bad = _windpath("plan", str(tmp_path / "missing.toml"), "--out", str(tmp_path / "out"))
    assert bad.returncode == 2
    assert bad.stderr.strip().startswith("windpath: error:") and len(bad.stderr.strip().splitlines()) == 1


def test_an_atexit_handler_still_runs_when_the_command_ends(tmp_path):
    marker = tmp_path / "ran"
    code = (
        "import atexit, pathlib; atexit.register(pathlib.Path(%r).write_text, 'yes'); "
        "from windpath.cli.main import main; main()" % str(marker)
    )
    assert _windpath("--help", code=code).returncode == 0
    assert marker.read_text() == "yes"


def test_plan_does_not_import_the_paper_workflow_or_other_commands():
    code = (
        "import sys; from windpath.cli.main import cli, run; run(['plan', '--help']); "
        "print(' '.join(sorted(m for m in sys.modules if m.startswith('windpath.'))))"
    )
    out = _windpath(code=code)
    assert out.returncode == 0, out.stderr
    loaded = set(out.stdout.split())
    assert "windpath.cli.plan" in loaded
    for module in ("windpath.cli.paper", "windpath.workflows.paper", "windpath.evaluation.zermelo", "windpath.cli.validate"):
        assert module not in loaded


def test_a_command_that_reads_no_wind_file_imports_neither_xarray_nor_pandas(tmp_path):
    # half a second of every `windpath paper` and `run`: the loader imports them when it opens a file
    code = (
        "import atexit, sys; atexit.register(lambda: print(sorted(m for m in ('xarray', 'pandas', 'netCDF4') "
        "if m in sys.modules))); from windpath.cli.main import main; main()"
    )
    out = _windpath("run", "paper-case1", "--out", str(tmp_path / "out"), "--quiet", code=code)
    assert out.returncode == 0, out.stderr
    assert (tmp_path / "out" / "report.json").is_file()
    assert out.stdout.strip().splitlines()[-1] == "[]"
