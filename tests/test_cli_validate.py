"""``windpath validate`` prints the convergence table and says whether the planner passed."""

import pytest
from click.testing import CliRunner

from windpath.cli.validate import validate
from windpath.errors import InvalidParameterError


def test_quick_validate_prints_the_table_and_passes():
    result = CliRunner().invoke(validate, ["--quick"])
    assert result.exit_code == 0, result.output
    lines = result.output.splitlines()
    assert "resolution m" in lines[0] and "analytic s" in lines[0] and "planner s" in lines[0] and "error %" in lines[0]
    assert sum("shear" in line for line in lines) == 2
    assert "PASS" in result.output


def test_quick_validate_runs_at_the_cell_sizes_given():
    result = CliRunner().invoke(validate, ["--quick", "--cell-sizes", "1000"])
    assert result.exit_code == 0, result.output
    rows = [line for line in result.output.splitlines() if "shear" in line or "uniform" in line]
    assert len(rows) == 2 and "at 1000 m" in result.output


def test_bad_cell_sizes_are_a_user_error():
    result = CliRunner().invoke(validate, ["--cell-sizes", "1000,abc"])
    assert isinstance(result.exception, InvalidParameterError)
    result = CliRunner().invoke(validate, ["--cell-sizes", "300"])
    assert isinstance(result.exception, InvalidParameterError) and "divide 1000" in str(result.exception)


def _main():
    try:
        from windpath.cli.main import main
    except ModuleNotFoundError as err:  # the other commands' modules live on other branches until merged
        pytest.skip(f"windpath.cli.main cannot load all its commands yet: {err}")
    return main


def test_validate_through_the_windpath_entry_point(capsys):
    main = _main()
    assert main(["validate", "--cell-sizes", "300"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("windpath: error:") and "divide 1000" in err[0]
    assert main(["validate", "--quick"]) == 0
    assert "PASS" in capsys.readouterr().out
