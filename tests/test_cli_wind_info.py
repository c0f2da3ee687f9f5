"""``windpath wind info``."""

from __future__ import annotations

import importlib.util

import numpy as np
import pytest
from click.testing import CliRunner

from cf_files import geographic, times, write
from windpath.cli.wind_info import wind


def _run(args):
    result = CliRunner().invoke(wind, args)
    return result.exit_code, result.stdout, result.stderr


def test_info_prints_variables_grid_times_ensemble_speed_and_nan_share(tmp_path):
    ds = geographic(
        u_name="u10",
        v_name="v10",
        units="m s**-1",
        extra_dims=[("valid_time", times(3), {}), ("number", np.arange(4), {})],
    )
    ds["u10"][:, :, 0, 0] = np.nan
    code, out, err = _run(["info", write(ds, tmp_path / "w.nc"), "--time", "2026-12-14T07:00:00Z"])
    assert code == 0, err
    assert "u = u10, v = v10" in out
    assert "7 x 9 points" in out
    assert "3 steps" in out and "used 2026-12-14T06:00:00Z" in out
    assert "4 members" in out
    assert "1.6 % of points" in out  # 1 of 63


def test_info_gives_the_time_range_of_a_file_storing_its_steps_out_of_order(tmp_path):
    t = times(4)  # 00, 06, 12, 18
    ds = geographic(extra_dims=[("time", np.array([t[2], t[0], t[3], t[1]]), {})])
    code, out, err = _run(["info", write(ds, tmp_path / "w.nc")])
    assert code == 0, err
    assert "4 steps, 2026-12-14T00:00:00Z .. 2026-12-14T18:00:00Z" in out


@pytest.mark.parametrize(
    "args, message",
    [
        (["info", "MISSING"], "not found"),
        (["info", "GOOD", "--time", "2030-01-01T00:00:00Z"], "outside the file's times"),
        (["info", "GOOD", "--u", "nope"], "'nope'"),
    ],
)
def test_errors_exit_2_with_one_line(tmp_path, args, message):
    good = write(geographic(extra_dims=[("time", times(2), {})]), tmp_path / "w.nc")
    args = [good if a == "GOOD" else str(tmp_path / "missing.nc") if a == "MISSING" else a for a in args]
    code, out, err = _run(args)
    assert code == 2
    assert err.count("\n") == 1 and err.startswith("windpath: error:") and message in err


@pytest.mark.skipif(
    importlib.util.find_spec("windpath.cli.paper") is None, reason="the full command set is not installed"
)
def test_wind_info_through_the_main_entry_point(tmp_path, capsys):
    from windpath.cli.main import main

    path = write(geographic(), tmp_path / "w.nc")
    assert main(["wind", "info", path]) == 0
    assert "u = u, v = v" in capsys.readouterr().out
    assert main(["wind", "info", str(tmp_path / "none.nc")]) == 2


def test_info_as_json_matches_the_loader(tmp_path):
    import json

    from windpath.inputs.windfile import load_wind

    ds = geographic(extra_dims=[("time", times(2), {}), ("member", np.arange(3), {})])
    path = write(ds, tmp_path / "w.nc")
    code, out, _ = _run(["info", path, "--json"])
    assert code == 0
    summary = json.loads(out)
    data = load_wind(path)
    assert summary["shape"] == list(data.shape) and summary["members"] == 3
    assert summary["speed_mps"]["max"] == pytest.approx(float(np.nanmax(data.speed_mps)))
    assert summary["times"] == ["2026-12-14T00:00:00Z", "2026-12-14T06:00:00Z"]
