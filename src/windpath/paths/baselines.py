"""Deterministic baselines: the straight line, and the shortest path on the mean wind.

The shortest path is the "energy map" approach: forget the wind's uncertainty, give every leg
from a cell centre to a neighbour's centre its cost on the *mean* wind, and take the cheapest
8-connected path.  The cost is the one the time and energy planners minimise:

    objective "time":   c(s → k) = t(s → k), seconds (:func:`~windpath.mdp.legs.neighbour_leg_times`);
    objective "energy": c(s → k) = min over airspeeds V of  t_V(s → k) · P(V) / 3600, Wh,

so a baseline and an MDP planner differ only in how they treat the uncertainty.  Legs that cannot
be flown (the wind triangle has no solution), legs into or out of an obstacle cell, and legs off
the grid are left out of the graph.

Dijkstra (:func:`scipy.sparse.csgraph.dijkstra`) on a sparse graph built with array operations is
used rather than a heap-based A* in Python: the graph is built without a Python loop over cells,
the search itself runs in compiled code, and no admissible heuristic is needed (a wind-aware one —
octile distance over the best ground speed — would be weak and save little on these grids).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import dijkstra

from windpath.angles import N_DIRECTIONS, NEIGHBOUR_OFFSETS
from windpath.errors import InvalidParameterError, UnreachableGoalError
from windpath.evaluation.timing import PathTiming, straight_line
from windpath.mdp.legs import neighbour_leg_times
from windpath.vehicle.model import Vehicle
from windpath.wind.field import WindField

__all__ = ["ShortestPath", "shortest_path", "leg_costs", "straight_line", "PathTiming", "OBJECTIVES"]

OBJECTIVES = ("time", "energy")


@dataclass(frozen=True)
class ShortestPath:
    """The cheapest grid path on the mean wind.

    Attributes:
        cells: (n, 2) int64 [row, col], start first, goal last.
        cost: total cost, seconds (objective "time") or Wh (objective "energy").
        reached: True when ``cells`` ends at the goal (False only with ``strict=False``).
        objective: "time" or "energy".
        time_s: total flight time along the path on the mean wind, seconds.
        energy_wh: total battery energy along the path, Wh.
        leg_airspeeds_mps: (n − 1,) the airspeed chosen for each leg.
    """

    cells: np.ndarray
    cost: float
    reached: bool
    objective: str
    time_s: float
    energy_wh: float
    leg_airspeeds_mps: np.ndarray


def _check_objective(objective: str) -> str:
    if objective not in OBJECTIVES:
        raise InvalidParameterError(f"objective must be one of {', '.join(OBJECTIVES)}, got {objective!r}")
    return objective


def _check_airspeeds(vehicle: Vehicle, airspeeds_mps) -> np.ndarray:
    speeds = np.atleast_1d(np.asarray(vehicle.airspeed_mps if airspeeds_mps is None else airspeeds_mps, float))
    if speeds.ndim != 1 or len(speeds) == 0 or not np.all(np.isfinite(speeds) & (speeds > 0)):
        raise InvalidParameterError(f"airspeeds_mps must be a non-empty list of positive speeds, got {airspeeds_mps!r}")
    return speeds


def leg_costs(
    wind: WindField, vehicle: Vehicle, *, objective: str = "time", airspeeds_mps=None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Cost of every leg on the mean wind, minimised over the airspeeds.

    Returns:
        (cost, time_s, airspeed_mps), each (rows, 8, cols): the leg's cost (s or Wh, ``inf`` where
        it cannot be flown), its time at the chosen airspeed, and that airspeed.
    """
    _check_objective(objective)
    speeds = _check_airspeeds(vehicle, airspeeds_mps)
    times = np.stack([neighbour_leg_times(wind, float(v)) for v in speeds])  # (S, rows, 8, cols)
    if objective == "time":
        costs = times
    else:
        power = np.array([float(vehicle.power_w(float(v))) for v in speeds])
        costs = times * (power / 3600.0)[:, None, None, None]
    best = np.argmin(costs, axis=0)
    take = best[None]
    return (
        np.take_along_axis(costs, take, 0)[0],
        np.take_along_axis(times, take, 0)[0],
        speeds[best],
    )


def _graph(cost: np.ndarray, blocked: np.ndarray) -> sp.csr_matrix:
    rows, _, cols = cost.shape
    r, c = np.meshgrid(np.arange(rows), np.arange(cols), indexing="ij")
    src, dst, w = [], [], []
    for k in range(N_DIRECTIONS):
        nr, nc = r + NEIGHBOUR_OFFSETS[k, 0], c + NEIGHBOUR_OFFSETS[k, 1]
        inside = (nr >= 0) & (nr < rows) & (nc >= 0) & (nc < cols)
        ok = inside & np.isfinite(cost[:, k, :]) & ~blocked
        ok[inside] &= ~blocked[nr[inside], nc[inside]]
        src.append((r * cols + c)[ok])
        dst.append((nr * cols + nc)[ok])
        w.append(cost[:, k, :][ok])
    n = rows * cols
    return sp.csr_matrix((np.concatenate(w), (np.concatenate(src), np.concatenate(dst))), shape=(n, n))


def shortest_path(
    wind: WindField,
    vehicle: Vehicle,
    start,
    goal,
    *,
    objective: str = "time",
    blocked: np.ndarray | None = None,
    airspeeds_mps=None,
    strict: bool = True,
) -> ShortestPath:
    """Cheapest 8-connected path from ``start`` to ``goal`` on the mean wind (see module doc).

    Args:
        wind: the field; only its mean u, v are used.
        vehicle: airspeed and power model.
        start, goal: (row, col) cells.
        objective: "time" (cost in s) or "energy" (cost in Wh).
        blocked: (rows, cols) bool obstacle cells, or None.
        airspeeds_mps: airspeeds to choose from on every leg (default: the vehicle's airspeed).
        strict: raise :class:`UnreachableGoalError` when no path exists (else return
            ``reached=False`` with the start cell alone and an infinite cost).
    """
    rows, cols = wind.shape
    blocked = np.zeros((rows, cols), bool) if blocked is None else np.asarray(blocked, bool)
    if blocked.shape != (rows, cols):
        raise InvalidParameterError(f"blocked must have shape {(rows, cols)}, got {blocked.shape}")
    cells = {}
    for name, cell in (("start", start), ("goal", goal)):
        try:
            row, col = (int(v) for v in cell)
        except (TypeError, ValueError):
            raise InvalidParameterError(f"{name} must be a (row, col) pair, got {cell!r}") from None
        if not wind.contains((row, col)):
            raise InvalidParameterError(f"{name} [row, col] = [{row}, {col}] is outside the {rows} x {cols} grid")
        if blocked[row, col]:
            raise InvalidParameterError(f"{name} [row, col] = [{row}, {col}] lies in an obstacle cell")
        cells[name] = (row, col)
    cost, time_s, speed = leg_costs(wind, vehicle, objective=objective, airspeeds_mps=airspeeds_mps)
    s0 = cells["start"][0] * cols + cells["start"][1]
    s1 = cells["goal"][0] * cols + cells["goal"][1]
    dist, pred = dijkstra(_graph(cost, blocked), directed=True, indices=s0, return_predecessors=True)
    if not np.isfinite(dist[s1]):
        if strict:
            raise UnreachableGoalError(
                f"no flyable path from {list(cells['start'])} to {list(cells['goal'])} on the mean wind "
                f"at airspeed(s) {_check_airspeeds(vehicle, airspeeds_mps).tolist()} m/s; "
                "raise the airspeed or remove obstacles"
            )
        start_cell = np.array([cells["start"]], np.int64)
        return ShortestPath(start_cell, float("inf"), False, objective, float("inf"), float("inf"), np.zeros(0))
    order = [s1]
    while order[-1] != s0:
        order.append(int(pred[order[-1]]))
    states = np.array(order[::-1])
    path = np.stack([states // cols, states % cols], axis=1).astype(np.int64)
    steps = np.diff(path, axis=0)
    k = np.array([int(np.flatnonzero((NEIGHBOUR_OFFSETS == d).all(axis=1))[0]) for d in steps], dtype=np.int64)
    r, c = path[:-1, 0], path[:-1, 1]
    leg_time = time_s[r, k, c]
    leg_speed = speed[r, k, c]
    energy = float(np.sum(leg_time * np.array([float(vehicle.power_w(float(v))) for v in leg_speed]) / 3600.0))
    return ShortestPath(
        cells=path,
        cost=float(dist[s1]),
        reached=True,
        objective=objective,
        time_s=float(leg_time.sum()),
        energy_wh=energy,
        leg_airspeeds_mps=leg_speed,
    )
