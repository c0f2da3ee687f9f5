"""The real command line under fuzzed option values: never a traceback, never an internal error.

Every example runs ``windpath`` in-process and checks what a user sees: exit status 0 (or a
documented 1: ``run``'s policy that does not reach the goal, ``validate``'s FAIL), or exit status 2
with exactly one line on stderr; and no output folder or file left behind by a refused command.

The examples are derandomised (the same ones every run) and kept cheap (small grids, no Monte-Carlo
flights beyond a couple).  ``WINDPATH_FUZZ_SCALE=N`` multiplies every test's example count, for a
longer local search.
"""

from __future__ import annotations

import contextlib
import io
import os
import tempfile
from pathlib import Path

import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, event, example, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

import windpath.cli.paper as paper_cli  # noqa: E402
import windpath.cli.validate as validate_cli  # noqa: E402
from windpath.cli.main import main  # noqa: E402
from windpath.outputs.outdir import MANIFEST  # noqa: E402
from windpath.wind.scenarios import get_scenario  # noqa: E402

SCALE = max(1, int(os.environ.get("WINDPATH_FUZZ_SCALE", "1")))


def _settings(examples: int):
    return settings(
        max_examples=examples * SCALE,
        derandomize=True,
        database=None,
        deadline=None,
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture, HealthCheck.filter_too_much],
    )


# ---- values a user might type -----------------------------------------------------------------
#: text that is not a usable number, or is one only at the edge of what float() accepts
ODD_NUMBERS = [
    "nan", "NaN", "-nan", "inf", "-inf", "+Infinity", "1e308", "-1e308", "1e309", "5e-324", "1e-320", "-0", "0",
    "-0.0", "", " ", "abc", "1,5", "0x10", "1e", "--", "1_000", " 7 ", "١٢", "9" * 400, "1e-300", "-1", "1.0000001",
    "0.9999999999", "180", "180.0001", "343", "343.0001", "1e9", "1000000001",
]


def mostly(valid, invalid, share: float = 0.7):
    """``valid`` about ``share`` of the time, else ``invalid`` (so that whole command lines are often valid)."""
    cut = round(share * 10)
    return st.integers(0, 9).flatmap(lambda k: valid if k < cut else invalid)


def numbers(low: float, high: float, typical=()):
    """Text for a numeric option: mostly values in [low, high] (often a ``typical`` one); else odd text, any float."""
    valid = st.floats(min_value=low, max_value=high, allow_nan=False).map(repr)
    if typical:
        valid = st.one_of(st.sampled_from([str(t) for t in typical]), valid)
    return mostly(
        valid,
        st.one_of(
            st.sampled_from(ODD_NUMBERS),
            st.sampled_from(ODD_NUMBERS),
            st.floats(allow_nan=True, allow_infinity=True).map(repr),
            st.integers(min_value=-(10**6), max_value=10**6).map(str),
        ),
    )


def integers_text(low: int, high: int):
    return st.one_of(
        st.sampled_from(["-1", "0", "1.5", "1e3", "", "x", str(2**63), str(2**63 - 1), "-0", " 3 ", "9" * 5000]),
        st.integers(min_value=low, max_value=high).map(str),
        st.integers().map(str),
    )


CELLS = mostly(
    st.tuples(st.integers(0, 5), st.integers(0, 5)).map(lambda rc: f"{rc[0]},{rc[1]}"),
    st.one_of(
        st.sampled_from(["", "1", "1,2,3", "a,b", "1.5,2", ",", "-1,-1", f"{10**30},1", "1 ,2", "0,0", "3,3"]),
        st.tuples(st.integers(-3, 14), st.integers(-3, 14)).map(lambda rc: f"{rc[0]},{rc[1]}"),
    ),
)
#: small grids only (a valid one is planned for real), and shapes that must be refused
GRIDS = mostly(
    st.tuples(st.integers(4, 12), st.integers(4, 12)).map(lambda rc: f"{rc[0]}x{rc[1]}"),
    st.sampled_from(["", "x", "4x", "3x3", "0x0", "-4x-4", "4X4", "4x4x4", "100000x100000", "99999999999x4", "4 x 5"]),
    share=0.8,
)

SCENARIO_OPTIONS = {
    "--start": CELLS,
    "--goal": CELLS,
    "--gamma": numbers(1e-9, 1.0, typical=(0.5, 0.9, 0.99, 0.999999)),
    "--sigma-omega-deg": numbers(1e-6, 180.0, typical=(1e-6, 1, 20, 90, 180)),
    "--goal-reward": numbers(1e-9, 1e9, typical=(1e-9, 1, 50, 1000, 1e9)),
    "--reward-weight": numbers(1e-9, 1e9, typical=(1e-9, 1, 30, 1e9)),
    "--max-wind": numbers(1e-6, 343.0, typical=(1e-6, 1, 15, 343)),
    "--airspeed": numbers(1e-6, 343.0, typical=(1e-6, 0.5, 5, 10, 15, 20, 343)),
}


@st.composite
def scenario_argv(draw):
    """A scenario name, a small grid and a few of the scenario options with fuzzed values."""
    scenario = draw(st.sampled_from(["paper-case1", "paper-case2", "paper-case1", "paper-case2", "paper-case3", "paper-case9", ""]))
    argv = [scenario, "--grid", draw(GRIDS)]
    for name in draw(st.lists(st.sampled_from(sorted(SCENARIO_OPTIONS)), max_size=4, unique=True)):
        argv += [name, draw(SCENARIO_OPTIONS[name])]
    return argv


# ---- running and checking -------------------------------------------------------------------
def invoke(argv: list[str]) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(argv)
    return code, out.getvalue(), err.getvalue()


def check(argv, code: int, err: str, *, out: str = "", exit_1_says: str | None = None) -> None:
    """Exit 0, exit 2 with one line, or a documented exit 1; never a traceback or an internal error.

    ``exit_1_says``: the text (on stderr or stdout) of the command's documented exit status 1.
    """
    with contextlib.suppress(hypothesis.errors.InvalidArgument):  # outside @given there is no statistics
        event(f"exit {code}")  # shown by pytest --hypothesis-show-statistics
    assert "Traceback" not in err, (argv, err)
    assert "internal error" not in err, (argv, err)
    if code == 2:
        lines = err.split("\n")
        assert len(lines) == 2 and lines[1] == "" and lines[0].startswith("windpath"), (argv, err)
    elif code == 1:
        assert exit_1_says is not None and exit_1_says in err + out, (argv, err)
        assert len(err.splitlines()) <= 1, (argv, err)
    else:
        assert code == 0, (argv, code, err)


def _leftovers(folder: Path) -> list[str]:
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))


# ---- the commands -----------------------------------------------------------------------------
@_settings(50)
@given(argv=scenario_argv())
@example(argv=["paper-case1", "--grid", "8x8", "--airspeed", "5"])  # once formatted None and crashed
@example(argv=["paper-case1", "--grid", "8x8", "--airspeed", "1e-300", "--sigma-omega-deg", "1e-300"])
def test_run_never_crashes(argv):
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "out"
        full = ["run", *argv, "--out", str(out)]  # not --quiet: the summary line is formatted too
        code, _, err = invoke(full)
        check(full, code, err, exit_1_says="does not reach the goal")
        if code == 2:
            assert not out.exists(), (full, _leftovers(Path(tmp)))
        else:
            assert (out / "report.json").is_file() and (out / "report.md").is_file()
            assert not [p for p in out.iterdir() if p.name.startswith(".") and p.name != MANIFEST], full  # no staging folder left


OUT_NAMES = st.one_of(
    st.sampled_from(["", ".", "..", "sub/", "x", "x.npz", "sub/deeper/x.npz", "a b.npz", "ü.npz", "a\x00b.npz", " "]),
    st.text(alphabet=st.characters(codec="utf-8", exclude_characters="/\x00"), min_size=1, max_size=12),
)


@_settings(80)
@given(argv=scenario_argv(), name=OUT_NAMES)
@example(argv=["paper-case1", "--grid", "8x8"], name="")  # an empty name once crashed
@example(argv=["paper-case1", "--grid", "100000x100000"], name="x.npz")  # once a MemoryError
def test_export_mdp_never_crashes(argv, name):
    with tempfile.TemporaryDirectory() as tmp:
        target = "" if name == "" else str(Path(tmp) / name)
        full = ["export-mdp", *argv, target]
        code, _, err = invoke(full)
        check(full, code, err)
        if code == 2:
            assert _leftovers(Path(tmp)) == [], (full, _leftovers(Path(tmp)))


@pytest.fixture
def uniform_validation_only(monkeypatch):
    """``validate --quick`` with its uniform-wind case only (the shear case's shooting costs seconds)."""
    monkeypatch.setattr(validate_cli, "SHEAR_CASES", ())


@_settings(50)
@given(
    airspeed=numbers(1e-6, 343.0, typical=(1e-6, 1, 5, 8, 20, 343)),
    cell_sizes=mostly(
        st.lists(st.sampled_from(["1000", "500", "250", "200", "125", "100", "50", "1e3", " 500 "]), min_size=1, max_size=3).map(",".join),
        st.one_of(
            st.sampled_from(["", ",", "nan", "-1000", "0", "1e308", "300", "1000,x", "49.99", "1000," * 9]),
            st.lists(numbers(50.0, 1000.0), min_size=1, max_size=3).map(",".join),
        ),
    ),
)
@example(airspeed="1e308", cell_sizes="1000")  # once an OverflowError
def test_validate_quick_options_never_crash(uniform_validation_only, airspeed, cell_sizes):
    full = ["validate", "--quick", "--airspeed", airspeed, "--cell-sizes", cell_sizes]
    code, out, err = invoke(full)
    check(full, code, err, out=out, exit_1_says="FAIL: largest |error|")


@_settings(4)
@given(airspeed=st.one_of(st.sampled_from(["1e-6", "7", "8.06", "343"]), st.floats(1e-6, 343.0).map(repr)))
def test_validate_quick_with_the_shear_case_never_crashes(airspeed):
    full = ["validate", "--quick", "--airspeed", airspeed]
    code, out, err = invoke(full)
    check(full, code, err, out=out, exit_1_says="FAIL: largest |error|")


@pytest.fixture
def tiny_paper(monkeypatch):
    """``paper`` on 6 x 6 versions of the three cases (every stage still runs, in seconds)."""
    monkeypatch.setattr(paper_cli, "get_scenario", lambda name: get_scenario(name).with_grid(6, 6))


SCHEDULERS = st.sampled_from(
    ["bogus::address", "", "local:", "tcp://", "tcp://:1", "inproc://x", "tcp://h:0", "tcp://h:65536", "udp://h:1",
     "tcp://[::1", "h\x00:1", "a b:1", "ws://", "tcp://10.0.0.5:notaport"]
)


@_settings(20)
@given(
    flights=st.one_of(st.sampled_from(["0", "0", "1"]), integers_text(-5, 2)),
    seed=integers_text(0, 2**63 - 1),
    scheduler=st.one_of(st.none(), SCHEDULERS),
)
@example(flights="0", seed="-1", scheduler=None)  # once a ValueError from numpy
@example(flights="0", seed="1", scheduler="bogus::address")  # once a ValueError from dask
def test_paper_never_crashes(tiny_paper, flights, seed, scheduler):
    try:
        cheap = int(flights) <= 1
    except ValueError:
        cheap = True
    if not cheap:  # a valid large count is a long run, not a parsing question
        flights = "0"
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "out"
        full = ["paper", "--out", str(out), "--flights", flights, "--seed", seed]
        if scheduler is not None:
            full += ["--scheduler", scheduler]
        code, _, err = invoke(full)
        check(full, code, err)
        if code == 2:
            assert not out.exists(), full
        else:
            assert (out / "report.md").is_file()


def test_bare_and_unknown_invocations_are_one_line_or_help():
    code, out, err = invoke([])
    assert code == 0 and "Usage:" in out and err == ""
    for argv in (["frobnicate"], ["run"], ["--debug"], ["run", "--nope"], ["export-mdp", "paper-case1"]):
        code, _, err = invoke(argv)
        check(argv, code, err)
        assert code == 2, argv


@pytest.fixture(scope="module")
def wind_file(tmp_path_factory):
    """A small CF netCDF file with times and ensemble members (as ``windpath wind info`` reads)."""
    import numpy as np

    from cf_files import geographic, times, write

    ds = geographic(
        u_name="u10", v_name="v10", units="m s**-1",
        extra_dims=[("valid_time", times(3), {}), ("number", np.arange(3), {})],
    )
    return write(ds, tmp_path_factory.mktemp("wind") / "w.nc")


@_settings(50)
@given(
    level=st.one_of(st.none(), numbers(-1e4, 1e4)),
    member=st.one_of(st.none(), integers_text(-2, 4)),
    when=st.one_of(
        st.none(),
        st.sampled_from(["2026-12-14T07:00:00Z", "2026-12-14", "", "yesterday", "2026-13-40T99:00", "1e308", "NaT",
                         "9999-12-31T23:59:59Z", "0001-01-01", "2026-12-14T07:00:00+25:00"]),
    ),
    units=st.one_of(st.none(), st.sampled_from(["m/s", "knots", "km/h", "", "furlongs", "m s-1", "1e308"])),
    as_json=st.booleans(),
)
def test_wind_info_never_crashes(wind_file, level, member, when, units, as_json):
    full = ["wind", "info", wind_file]
    for name, value in (("--level", level), ("--member", member), ("--time", when), ("--units", units)):
        if value is not None:
            full += [name, value]
    if as_json:
        full.append("--json")
    code, out, err = invoke(full)
    check(full, code, err)
