import numpy as np
import pytest

from windpath.cli.main import main


@pytest.fixture
def run_cli(capsys):
    """Run the command line in-process: returns (exit status, stdout, stderr)."""

    def _run(*argv):
        code = main([str(a) for a in argv])
        out, err = capsys.readouterr()
        return code, out, err

    return _run


@pytest.fixture
def rng():
    return np.random.default_rng(20120101)
