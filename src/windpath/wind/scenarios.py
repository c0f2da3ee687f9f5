"""Named scenarios: the paper's three experiments, reconstructed.

The paper does not print its grids or fields (Figs. 6 and 8 show arrows only).  These fields
follow its description — 1 km cells, wind magnitudes 5–15 m/s, a regular flow for Case 1, the
same flow with its direction changed in the middle of the grid for Case 2, and Case 1 perturbed
by ζσ for Case 3 — and are fixed here so that every run is the same.  They are reconstructions,
not the paper's data: numbers computed on them are ours.

Case 1 — a regular flow.  The speed grows from 5 m/s on the western edge to 15 m/s on the
eastern edge; the direction turns smoothly from toward the east (90°) on the southern edge to
toward the north (0°) on the northern edge.  σ of speed 1.5 m/s, σ of direction 10° everywhere.

Case 2 — Case 1 with the wind turned by 180° inside a disc of radius 4 km at the centre of the
grid (the middle of the straight line from start to goal), so that flying straight means a
headwind and the planner must decide whether to go around.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from windpath.errors import InvalidParameterError
from windpath.wind.field import WindField

__all__ = ["Scenario", "SCENARIOS", "get_scenario", "paper_case1_wind", "paper_case2_wind", "CASE3_ZETAS"]

GRID_SHAPE = (20, 20)
CELL_SIZE_M = 1000.0
SIGMA_SPEED_MPS = 1.5
SIGMA_DIRECTION_DEG = 10.0
REVERSED_RADIUS_CELLS = 4.0
#: ζ = −1.0, −0.9, …, 1.0 (21 fields) of Case 3
CASE3_ZETAS = np.round(np.linspace(-1.0, 1.0, 21), 10)


def _case1_speed_direction(shape: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    rows, cols = shape
    row, col = np.mgrid[0:rows, 0:cols].astype(np.float64)
    speed = 5.0 + 10.0 * col / (cols - 1)
    direction = 90.0 - 90.0 * row / (rows - 1)
    return speed, direction


def paper_case1_wind(shape: tuple[int, int] = GRID_SHAPE, cell_size_m: float = CELL_SIZE_M) -> WindField:
    """Case 1: the regular flow described in the module docstring."""
    speed, direction = _case1_speed_direction(shape)
    return WindField.from_speed_direction(
        speed, direction, SIGMA_SPEED_MPS, SIGMA_DIRECTION_DEG, cell_size_m=cell_size_m
    )


def paper_case2_wind(shape: tuple[int, int] = GRID_SHAPE, cell_size_m: float = CELL_SIZE_M) -> WindField:
    """Case 2: Case 1 with the direction reversed in a disc at the centre of the grid."""
    rows, cols = shape
    speed, direction = _case1_speed_direction(shape)
    row, col = np.mgrid[0:rows, 0:cols].astype(np.float64)
    radius = REVERSED_RADIUS_CELLS * min(rows, cols) / min(GRID_SHAPE)
    inside = np.hypot(row - (rows - 1) / 2, col - (cols - 1) / 2) <= radius
    direction = np.where(inside, direction + 180.0, direction)
    return WindField.from_speed_direction(
        speed, direction, SIGMA_SPEED_MPS, SIGMA_DIRECTION_DEG, cell_size_m=cell_size_m
    )


@dataclass(frozen=True)
class Scenario:
    """A named planning problem on a built-in wind field.

    Attributes:
        name: the name used on the command line.
        description: one sentence for reports.
        wind: the (mean) field with its σ.
        start, goal: (row, col) cells.
        robust: True for Case 3 (plan on the 21 ζ-perturbed fields and build the robust path).
    """

    name: str
    description: str
    wind: WindField
    start: tuple[int, int]
    goal: tuple[int, int]
    robust: bool = False

    def with_grid(self, rows: int, cols: int) -> "Scenario":
        """The same scenario rebuilt on a (rows, cols) grid, start and goal scaled with it."""
        if rows < 4 or cols < 4:
            raise InvalidParameterError(f"grid must be at least 4 x 4, got {rows} x {cols}")
        build = paper_case2_wind if self.name == "paper-case2" else paper_case1_wind
        r0, c0 = GRID_SHAPE

        def scale(cell):
            return (round(cell[0] * (rows - 1) / (r0 - 1)), round(cell[1] * (cols - 1) / (c0 - 1)))

        return Scenario(self.name, self.description, build((rows, cols)), scale(self.start), scale(self.goal), self.robust)

    def with_endpoints(self, start=None, goal=None) -> "Scenario":
        """The same scenario from another start and/or to another goal (validated)."""
        start = self.start if start is None else tuple(int(v) for v in start)
        goal = self.goal if goal is None else tuple(int(v) for v in goal)
        for label, cell in (("start", start), ("goal", goal)):
            if not self.wind.contains(cell):
                rows, cols = self.wind.shape
                raise InvalidParameterError(
                    f"{label} [row, col] = {list(cell)} is outside the {rows} x {cols} grid "
                    f"(rows 0..{rows - 1}, cols 0..{cols - 1})"
                )
        if start == goal:
            raise InvalidParameterError(f"start and goal are the same cell {list(start)}: choose two different cells")
        return Scenario(self.name, self.description, self.wind, start, goal, self.robust)


_START = (2, 3)
_GOAL = (17, 16)

SCENARIOS: dict[str, Scenario] = {
    "paper-case1": Scenario(
        "paper-case1",
        "Case 1 of the paper: a regular wind flow of 5-15 m/s (reconstruction).",
        paper_case1_wind(),
        _START,
        _GOAL,
    ),
    "paper-case2": Scenario(
        "paper-case2",
        "Case 2 of the paper: Case 1 with the wind direction reversed in the middle of the grid (reconstruction).",
        paper_case2_wind(),
        _START,
        _GOAL,
    ),
    "paper-case3": Scenario(
        "paper-case3",
        "Case 3 of the paper: Case 1 perturbed by zeta*sigma for zeta = -1.0 ... 1.0; robust path (reconstruction).",
        paper_case1_wind(),
        _START,
        _GOAL,
        robust=True,
    ),
}


def get_scenario(name: str) -> Scenario:
    """The scenario called ``name``; a clear error listing the known names otherwise."""
    try:
        return SCENARIOS[name]
    except KeyError:
        raise InvalidParameterError(
            f"unknown scenario {name!r}; choose one of: {', '.join(sorted(SCENARIOS))}"
        ) from None
