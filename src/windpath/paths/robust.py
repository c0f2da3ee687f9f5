"""Case 3: paths over perturbed winds, visit counts, and the robust path.

The field is shifted by ζσ (speed by ζσ_w, direction by ζσ_θ) for ζ = −1.0, −0.9, …, 1.0; each
shifted field gets its own optimal policy and most-likely path, and every cell counts how many of
those paths pass through it.

The robust path (the red line of Fig. 10) is built so that it is *always* a connected path from
start to goal: it is the cheapest 8-connected path through cells that at least one path visited,
where entering a cell costs ``(N + 1 − visits) × leg length in cells`` (N = number of paths that
reached the goal).  A cell on every path costs one leg; a rarely used cell costs up to N + 1, so
the path follows the most visited cells and takes the shorter way between equally visited ones.
The visited cells hold each reaching path whole, so such a path exists whenever any perturbed plan
reaches the goal — unlike a greedy walk to the most visited neighbour, which can dead-end.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import dijkstra

from windpath.angles import NEIGHBOUR_OFFSETS
from windpath.errors import UnreachableGoalError
from windpath.paths.walk import GridPath
from windpath.wind.field import WindField

__all__ = ["RobustResult", "visit_counts", "robust_path", "plan_robust"]


@dataclass(frozen=True)
class RobustResult:
    """Outcome of planning over perturbed fields.

    Attributes:
        zetas: (n,) the perturbations ζ.
        paths: the most-likely path in each perturbed field (reached or not), in ζ order.
        visit_counts: (rows, cols) int, how many reaching paths pass through each cell.
        robust: the robust path (see module docstring).
    """

    zetas: np.ndarray
    paths: tuple[GridPath, ...]
    visit_counts: np.ndarray
    robust: GridPath

    @property
    def n_reached(self) -> int:
        return sum(p.reached for p in self.paths)


def visit_counts(shape: tuple[int, int], paths) -> np.ndarray:
    """(rows, cols) number of reaching paths through each cell (a path counts a cell once)."""
    counts = np.zeros(shape, dtype=np.int64)
    for path in paths:
        if path.reached:
            cells = np.unique(path.cells, axis=0)
            counts[cells[:, 0], cells[:, 1]] += 1
    return counts


def robust_path(counts: np.ndarray, start, goal, arrival: np.ndarray | None = None) -> GridPath:
    """The cheapest connected path through visited cells (see the module docstring), from
    ``start`` to ``goal`` or, given ``arrival`` ((rows, cols) bool arrival cells), to the visited
    arrival cell it reaches most cheaply."""
    rows, cols = counts.shape
    n_paths = int(counts.max())
    targets = np.zeros((rows, cols), bool)
    targets[tuple(goal)] = True
    if arrival is not None:
        targets |= np.asarray(arrival, bool)
    targets &= counts > 0
    if counts[tuple(start)] == 0 or not targets.any():
        raise UnreachableGoalError("no perturbed plan reached the goal, so there is no robust path")
    visited = counts > 0
    index = np.arange(rows * cols).reshape(rows, cols)
    src, dst, weight = [], [], []
    for d_row, d_col in NEIGHBOUR_OFFSETS:
        r0, r1 = max(0, -d_row), rows - max(0, d_row)
        c0, c1 = max(0, -d_col), cols - max(0, d_col)
        here = (slice(r0, r1), slice(c0, c1))
        there = (slice(r0 + d_row, r1 + d_row), slice(c0 + d_col, c1 + d_col))
        ok = visited[here] & visited[there]
        src.append(index[here][ok])
        dst.append(index[there][ok])
        weight.append((n_paths + 1 - counts[there][ok]) * np.hypot(d_row, d_col))
    graph = sp.csr_matrix(
        (np.concatenate(weight).astype(float), (np.concatenate(src), np.concatenate(dst))),
        shape=(rows * cols, rows * cols),
    )
    s = index[tuple(start)]
    distance, predecessors = dijkstra(graph, indices=s, return_predecessors=True)
    candidates = index[targets]
    g = int(candidates[np.argmin(distance[candidates])])
    if not np.isfinite(distance[g]):  # cannot happen when a reaching path exists; kept as a guard
        raise UnreachableGoalError("the visited cells do not connect start and goal")
    chain = [g]
    while chain[-1] != s:
        chain.append(predecessors[chain[-1]])
    cells = np.array([divmod(int(i), cols) for i in reversed(chain)], dtype=np.int64)
    return GridPath(cells=cells, reached=True, reason="goal", actions=np.full(len(cells) - 1, -1, np.int64))


def plan_robust(
    wind: WindField,
    zetas,
    plan_one: Callable[[WindField], GridPath],
    start,
    goal,
    *,
    map_fn: Callable = map,
) -> RobustResult:
    """Plan in every ζ-perturbed field with ``plan_one`` and build the robust path.

    ``map_fn`` lets the plans run elsewhere (e.g. a Dask client's ``map`` + ``gather``); it must
    return the paths in ζ order.
    """
    zetas = np.asarray(zetas, dtype=np.float64)
    paths = tuple(map_fn(plan_one, [wind.perturbed(float(z)) for z in zetas]))
    counts = visit_counts(wind.shape, paths)
    return RobustResult(zetas=zetas, paths=paths, visit_counts=counts, robust=robust_path(counts, start, goal))
