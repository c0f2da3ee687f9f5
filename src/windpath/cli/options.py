"""Option types of the commands, and the solver options (the scenario options: :mod:`windpath.cli.scenario`).

Every number a user types is checked here, at the edge: finite, in range, and refused with one
line that names the option, the allowed range and its unit (exit status 2), before any work starts.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import click

from windpath.errors import DataError, InvalidParameterError
from windpath.inputs.geo import check_plan_size
from windpath.solvers import BACKEND_CHOICES, METHOD_CHOICES
from windpath.workflows.distributed import check_scheduler_address, ensure_scheduler_reachable

__all__ = [
    "Number",
    "CellType",
    "GridType",
    "SchedulerType",
    "OutputFileType",
    "MAX_SPEED_MPS",
    "MAX_GRID_SIDE",
]

#: fastest airspeed or wind the commands accept, m/s: the speed of sound at sea level (windpath
#: plans for small aircraft, gliders and AUVs; a larger number is a typo)
MAX_SPEED_MPS = 343.0
#: largest goal reward and reward weight: far beyond any useful setting, small enough that
#: values and rewards stay finite in float64
MAX_REWARD = 1e9
#: most rows or columns of a grid (the memory check below usually stops far earlier)
MAX_GRID_SIDE = 100_000
#: largest |row| or |col| of a cell (the scenario then says whether it lies on its grid)
MAX_CELL_INDEX = 10**9
def _format_number(value) -> str:
    return str(value) if isinstance(value, int) else f"{value:g}"


class Number(click.ParamType):
    """A finite number in a range, refused with its unit and range in one line.

    Args:
        unit: printed after numbers, e.g. "m/s" or "°" (empty for dimensionless).
        low, high: the bounds (None: unbounded on that side).
        low_open, high_open: exclude the bound itself.
        integer: accept integers only.
    """

    def __init__(self, unit: str = "", *, low=None, high=None, low_open=False, high_open=False, integer=False):
        self.unit = unit
        self.low, self.high = low, high
        self.low_open, self.high_open = low_open, high_open
        self.integer = integer
        self.name = "INTEGER" if integer else "FLOAT"

    def _range_text(self) -> str:
        unit = f" {self.unit}" if self.unit and self.unit != "°" else self.unit
        if self.low is not None and self.high is not None:
            left = "(" if self.low_open else "["
            right = ")" if self.high_open else "]"
            return f"in {left}{_format_number(self.low)}, {_format_number(self.high)}{right}{unit}"
        if self.low is not None:
            return f"{'>' if self.low_open else '>='} {_format_number(self.low)}{unit}"
        if self.high is not None:
            return f"{'<' if self.high_open else '<='} {_format_number(self.high)}{unit}"
        return "finite"

    def convert(self, value, param, ctx):
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            number = value
        else:
            text = str(value).strip()
            try:
                number = int(text) if self.integer else float(text)
            except (ValueError, OverflowError):
                kind = "an integer" if self.integer else "a valid float"
                self.fail(f"{value!r} is not {kind}; give a number {self._range_text()}", param, ctx)
        if not self.integer and not math.isfinite(number):
            self.fail(f"{number} is not a finite number; give one {self._range_text()}", param, ctx)
        below = self.low is not None and (number <= self.low if self.low_open else number < self.low)
        above = self.high is not None and (number >= self.high if self.high_open else number > self.high)
        if below or above:
            unit = f" {self.unit}" if self.unit and self.unit != "°" else self.unit
            self.fail(f"{_format_number(number)}{unit} is out of range: give a number {self._range_text()}", param, ctx)
        return number


class CellType(click.ParamType):
    """A grid cell written ROW,COL."""

    name = "ROW,COL"

    def convert(self, value, param, ctx):
        if isinstance(value, tuple):
            return value
        try:
            row, col = (int(v) for v in str(value).split(","))
        except ValueError:
            self.fail(f"{value!r} is not a cell: write ROW,COL with two integers, e.g. 2,3", param, ctx)
        if max(abs(row), abs(col)) > MAX_CELL_INDEX:
            self.fail(f"{row},{col} is not a cell index of any grid windpath can hold", param, ctx)
        return row, col


class GridType(click.ParamType):
    """A grid size written ROWSxCOLS, refused when its MDP cannot fit in this machine's memory."""

    name = "ROWSxCOLS"

    def convert(self, value, param, ctx):
        if isinstance(value, tuple):
            return value
        try:
            rows, cols = (int(v) for v in str(value).lower().split("x"))
        except ValueError:
            self.fail(f"{value!r} is not a grid size: write ROWSxCOLS, e.g. 40x40", param, ctx)
        if rows < 4 or cols < 4:
            self.fail(f"{rows}x{cols}: the grid must be at least 4 x 4 cells", param, ctx)
        if rows > MAX_GRID_SIDE or cols > MAX_GRID_SIDE:
            self.fail(f"{rows}x{cols}: at most {MAX_GRID_SIDE} cells along a side", param, ctx)
        try:
            check_plan_size((rows, cols), what="choose a coarser grid")
        except DataError as err:
            self.fail(f"{rows}x{cols}: {err}", param, ctx)
        return rows, cols


class SchedulerType(click.ParamType):
    """'local' or the address of a running Dask scheduler, which must answer within a few seconds."""

    name = "ADDRESS|local"

    def convert(self, value, param, ctx):
        text = str(value).strip()
        if text == "local":
            return text
        try:
            address = check_scheduler_address(text)
            ensure_scheduler_reachable(address)
        except InvalidParameterError as err:
            self.fail(str(err), param, ctx)
        return address


class OutputFileType(click.ParamType):
    """The path of an output file: a non-empty file name, not an existing folder."""

    name = "FILE"

    def convert(self, value, param, ctx):
        text = os.fspath(value) if isinstance(value, os.PathLike) else str(value)
        if not text.strip():
            self.fail("the output file name is empty; give a file name such as case1.npz", param, ctx)
        if "\x00" in text:
            self.fail(f"{text!r} is not a file name: it holds a NUL character", param, ctx)
        path = Path(text)
        if path.name in ("", ".", "..") or text.endswith(("/", os.sep)):
            self.fail(f"{text!r} names a folder, not a file; give a file name such as case1.npz", param, ctx)
        try:
            is_dir = path.is_dir()
        except OSError:  # e.g. a name too long for the system: the output-file check says so in one line
            is_dir = False
        if is_dir:
            self.fail(f"{text!r} is an existing folder, not a file; give a file name inside it", param, ctx)
        return path


#: the numeric options of the paper's objective and vehicle, shared by run and export-mdp
GAMMA = Number(low=0.0, high=1.0, low_open=True, high_open=True)
SIGMA_OMEGA_DEG = Number("°", low=0.0, high=180.0, low_open=True)
GOAL_REWARD = Number(low=0.0, high=MAX_REWARD, low_open=True)
REWARD_WEIGHT = Number(low=0.0, high=MAX_REWARD, low_open=True)
SPEED_MPS = Number("m/s", low=0.0, high=MAX_SPEED_MPS, low_open=True)


def method_options(fn):
    """--method and --backend: the solver the plan step runs (default: chosen by the MDP)."""
    fn = click.option(
        "--backend", type=click.Choice(BACKEND_CHOICES), default=None,
        help="Array backend of the solver (default: the mission's, else chosen by the MDP).",
    )(fn)
    return click.option(
        "--method", type=click.Choice(METHOD_CHOICES), default=None,
        help="Solver (default: the mission's [planner] method, else the fastest verified for the objective).",
    )(fn)
