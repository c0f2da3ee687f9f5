"""The route that is flown, from the grid path of a solved MDP.

Three stages, each kept only when it is no slower than the one before (timed by
:func:`~windpath.evaluation.timing.time_along_polyline` in the plan's wind model, the evaluation
its report uses) and clear of every obstacle:

1. ``grid``: the most-likely path's cell centres, with the first and last replaced by the exact
   start and goal — the route starts and ends at the mission's points, not at cell centres (the
   start cell's centre is kept as a vertex where the straight leg from the exact start would
   cut an obstacle).
2. ``shortcut``: runs of legs replaced by straight legs (:func:`~windpath.paths.smoothing.smooth_path`).
3. ``refined``: the vertices moved continuously to the least flight time in the interpolated wind
   (:func:`~windpath.paths.refine.refine_route`): the 8-connected grid's metric bias, which
   shortcutting cannot curve away, is gone.

Each stage works within a run of legs flown at one airspeed (the energy objective may choose one
per leg); the points where the airspeed changes stay fixed.  A route is clear when it crosses
the inside of no blocked cell's square (it may run along the edge of one, as the grid path's
diagonal legs do at corners) and touches no no-fly polygon at all (local metres, exact shapes).
The loader blocks every cell whose square touches a zone, so a polygon never reaches the edge of
the blocked area, and a route that keeps out of blocked squares keeps off the polygons too; the
polygons are checked all the same.  A stage that is not clear is refused and the previous one kept.

With an arrival radius every stage ends where it first comes within that distance of the goal
(:func:`~windpath.paths.arrival.clip_at_arrival`): the rest of it is never flown.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
import shapely
from scipy.optimize import minimize_scalar

from windpath.errors import InvalidParameterError
from windpath.evaluation.timing import PathTiming, time_along_polyline
from windpath.paths.arrival import clip_at_arrival
from windpath.paths.refine import blocked_geometry, refine_route
from windpath.paths.smoothing import no_slower, smooth_path
from windpath.paths.waypoints import simplify_path
from windpath.vehicle.model import Vehicle
from windpath.wind.field import WindField

__all__ = ["ROUTE_STAGES", "FlownRoute", "flown_route", "timing_at_airspeeds"]

#: the stages in order; the route flown is the last one asked for that held
ROUTE_STAGES = ("grid", "shortcut", "refined")


@dataclass(frozen=True)
class FlownRoute:
    """The route handed to the aircraft, with every stage it went through.

    Attributes:
        points_m: (m, 2) the route's vertices (x, y), metres: the exact start first, the exact
            goal last (or, with an arrival radius, the point where the route reaches it),
            turning points and airspeed changes between.
        leg_airspeeds_mps: (m − 1,) the airspeed of each leg.
        stage: the stage flown ("grid", "shortcut" or "refined").
        stages: stage name → (k, 2) its polyline, for every stage computed (research and
            validation read them).
        stage_times_s: stage name → its flight time, s.
        notes: why a stage asked for was not kept (empty when every one was).
    """

    points_m: np.ndarray
    leg_airspeeds_mps: np.ndarray
    stage: str
    stages: dict
    stage_times_s: dict
    notes: tuple[str, ...] = ()


def _speed_runs(leg_speeds: np.ndarray) -> list[tuple[int, int, float]]:
    """(first point, last point, airspeed) of each run of legs flown at one airspeed."""
    runs, start = [], 0
    for k in range(1, len(leg_speeds) + 1):
        if k == len(leg_speeds) or leg_speeds[k] != leg_speeds[start]:
            runs.append((start, k, float(leg_speeds[start])))
            start = k
    return runs


def _flyer(vehicle: Vehicle, speed: float) -> Vehicle:
    return vehicle if speed == vehicle.airspeed_mps else dataclasses.replace(vehicle, airspeed_mps=speed)


def timing_at_airspeeds(
    wind: WindField, vehicle: Vehicle, points_m: np.ndarray, leg_speeds: np.ndarray, *, wind_model: str = "cells"
) -> PathTiming:
    """The flight along ``points_m`` with each leg at its own airspeed (energy at that airspeed),
    in ``wind_model`` (see :mod:`windpath.evaluation.timing`)."""
    points_m = np.asarray(points_m, float)
    leg_speeds = np.asarray(leg_speeds, float)
    if len(leg_speeds) != len(points_m) - 1:
        raise InvalidParameterError(f"{len(points_m)} points need {len(points_m) - 1} leg airspeeds, got {len(leg_speeds)}")
    if len(leg_speeds) == 0:
        return time_along_polyline(wind, vehicle, points_m, wind_model=wind_model)
    parts = []
    for i0, i1, speed in _speed_runs(leg_speeds):
        timing = time_along_polyline(wind, _flyer(vehicle, speed), points_m[i0 : i1 + 1], wind_model=wind_model)
        parts.append((timing, vehicle.energy_wh(timing.time_s, speed)))
    if len(parts) == 1:
        timing, energy = parts[0]
        return dataclasses.replace(timing, energy_wh=float(energy) if timing.feasible else float("inf"))
    t_off, d_off = 0.0, 0.0
    cum_t, cum_d, pts = [np.zeros(1)], [np.zeros(1)], [points_m[:1]]
    for timing, _ in parts:
        cum_t.append(timing.cumulative_time_s[1:] + t_off)
        cum_d.append(timing.cumulative_distance_m[1:] + d_off)
        pts.append(timing.points_m[1:])
        t_off += timing.time_s
        d_off += timing.distance_m
    feasible = all(t.feasible for t, _ in parts)
    return PathTiming(
        time_s=float(t_off) if feasible else float("inf"),
        distance_m=float(d_off),
        feasible=feasible,
        energy_wh=float(sum(e for _, e in parts)) if feasible else float("inf"),
        points_m=np.concatenate(pts),
        cumulative_time_s=np.concatenate(cum_t),
        cumulative_distance_m=np.concatenate(cum_d),
        cells=np.concatenate([t.cells for t, _ in parts]),
        ground_speed_mps=np.concatenate([t.ground_speed_mps for t, _ in parts]),
    )


def _exact_ends(points: np.ndarray, speeds: np.ndarray, start_m, goal_m, clear) -> tuple[np.ndarray, np.ndarray]:
    """The grid polyline with its ends moved to the exact start and goal.

    Where the straight leg from the exact start to the second vertex (or from the second-last to
    the exact goal) would touch an obstacle, the cell centre stays as an extra vertex.
    """
    points = np.array(points, float)
    speeds = np.array(speeds, float)
    start_m, goal_m = np.asarray(start_m, float), np.asarray(goal_m, float)
    if len(points) == 1:  # start and goal in one cell
        return np.array([start_m, goal_m]), np.array([speeds[0]] if len(speeds) else [np.nan])
    head = [start_m] if clear(np.array([start_m, points[1]])) else [start_m, points[0]]
    tail = [goal_m] if clear(np.array([points[-2], goal_m])) else [points[-1], goal_m]
    inner = points[1:-1]
    out = np.concatenate([np.array(head), inner.reshape(-1, 2), np.array(tail)])
    speeds_out = np.concatenate([[speeds[0]] * (len(head) - 1), speeds, [speeds[-1]] * (len(tail) - 1)])
    # drop zero-length legs (an exact point on its cell centre)
    keep = np.ones(len(out), bool)
    keep[1:] = np.hypot(*np.diff(out, axis=0).T) > 0
    if not keep[-1]:  # keep the goal itself, drop the centre before it
        keep[-1], keep[np.flatnonzero(keep)[-1]] = True, False
    legs = keep[1:]
    return out[keep], speeds_out[legs]


def _clearance_check(wind: WindField, blocked: np.ndarray, no_fly):
    """clear(points) -> bool: the polyline enters no blocked square and touches no no-fly polygon."""
    squares = blocked_geometry(blocked, wind.cell_size_m, wind.origin_x_m, wind.origin_y_m) if blocked.any() else None
    zones = None if no_fly is None or shapely.is_empty(no_fly) else no_fly
    for geometry in (squares, zones):
        if geometry is not None:
            shapely.prepare(geometry)

    def clear(points: np.ndarray) -> bool:
        line = shapely.LineString(points)
        if zones is not None and shapely.intersects(zones, line):
            return False
        # interiors meet: the line crosses into a square (running along an edge is allowed)
        return squares is None or not shapely.relate_pattern(squares, line, "T********")

    return clear


def flown_route(
    wind: WindField,
    vehicle: Vehicle,
    grid_points_m: np.ndarray,
    leg_speeds_mps: np.ndarray,
    start_m,
    goal_m,
    *,
    cells: np.ndarray,
    blocked: np.ndarray | None = None,
    no_fly=None,
    smooth: bool = True,
    refine: bool = True,
    wind_model: str = "interpolated",
    arrival_radius_m: float = 0.0,
) -> FlownRoute:
    """The route flown along the grid path ``cells`` (module docstring).

    Args:
        wind, vehicle: the problem (the vehicle's energy at each leg's airspeed).
        grid_points_m: (n, 2) the grid path's cell centres; leg_speeds_mps: (n − 1,) airspeeds.
        start_m, goal_m: the exact start and goal (x, y), metres.
        cells: (n, 2) the grid path's [row, col] (for shortcutting).
        blocked: (rows, cols) obstacle cells; no_fly: a shapely geometry of no-fly polygons in
            local metres, or None.
        smooth, refine: which stages to try after the grid stage.
        wind_model: the wind between cell centres in which stages are timed and compared.
        arrival_radius_m: every stage ends where it first comes this close to the goal, metres.
    """
    blocked = np.zeros(wind.shape, bool) if blocked is None else np.asarray(blocked, bool)
    clear = _clearance_check(wind, blocked, no_fly)

    def arrived(candidate: np.ndarray, candidate_speeds: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        clipped, n_legs = clip_at_arrival(candidate, goal_m, arrival_radius_m)
        return clipped, candidate_speeds[:n_legs]

    points, speeds = arrived(*_exact_ends(grid_points_m, leg_speeds_mps, start_m, goal_m, clear))
    stages = {"grid": points}
    times = {"grid": timing_at_airspeeds(wind, vehicle, points, speeds, wind_model=wind_model).time_s}
    stage, notes = "grid", []
    runs = _speed_runs(speeds)

    def accept(name: str, candidate: np.ndarray, candidate_speeds: np.ndarray, *, retry: bool = False) -> None:
        """Keep ``candidate`` as stage ``name`` when it is clear and no slower; ``retry``: a second
        try at a stage already kept, dropped without a note when it does not hold."""
        nonlocal points, speeds, stage
        candidate, candidate_speeds = arrived(candidate, candidate_speeds)
        t = timing_at_airspeeds(wind, vehicle, candidate, candidate_speeds, wind_model=wind_model).time_s
        if retry and not (clear(candidate) and no_slower(t, times[stage])):
            return
        stages[name], times[name] = candidate, t
        if not clear(candidate):
            notes.append(f"the {name} route touched an obstacle; the {stage} route is flown")
        elif not no_slower(t, times[stage]):
            notes.append(f"the {name} route was slower ({t:.6g} s against {times[stage]:.6g} s); the {stage} route is flown")
        else:
            points, speeds, stage = candidate, candidate_speeds, name

    if smooth and len(points) > 2:
        # shortcut the interior cells of each run; the run's own ends (exact points, airspeed
        # changes) stay where they are
        pieces, piece_speeds = [points[:1]], []
        for i0, i1, speed in runs:
            run = points[i0 : i1 + 1]
            run_cells = np.array([wind.cell_of(x, y) for x, y in run], np.int64)
            shortcut = smooth_path(wind, _flyer(vehicle, speed), run_cells, blocked)
            shortcut[0], shortcut[-1] = run[0], run[-1]
            if not clear(shortcut):
                shortcut = run
            shortcut = simplify_path(shortcut)
            pieces.append(shortcut[1:])
            piece_speeds.extend([speed] * (len(shortcut) - 1))
        accept("shortcut", np.concatenate(pieces), np.asarray(piece_speeds, float))
    if refine:
        # a straight shortcut is refined too: refine_route subdivides its legs, and a straight leg
        # is rarely the least time in a wind that varies
        pieces, piece_speeds = [points[:1]], []
        for i0, i1, speed in _speed_runs(speeds):
            run = points[i0 : i1 + 1]
            refined = refine_route(wind, speed, run, blocked=blocked, obstacles=no_fly).points_m
            pieces.append(refined[1:])
            piece_speeds.extend([speed] * (len(refined) - 1))
        accept("refined", np.concatenate(pieces), np.asarray(piece_speeds, float))
        if arrival_radius_m > 0 and stage == "refined":
            # the refined route ends where the grid path entered the circle; the best point on
            # it lies elsewhere: slide the end along the circle, then refine the last run to it
            for _ in range(ARRIVAL_SLIDE_ROUNDS):
                slid = _slide_end(wind, vehicle, points, speeds, goal_m, arrival_radius_m, wind_model)
                i0, _, speed = _speed_runs(speeds)[-1]
                run = refine_route(wind, speed, slid[i0:], blocked=blocked, obstacles=no_fly).points_m
                accept("refined", np.concatenate([slid[: i0 + 1], run[1:]]),
                       np.concatenate([speeds[:i0], np.full(len(run) - 1, speed)]), retry=True)
    return FlownRoute(points, speeds, stage, stages, times, tuple(notes))


#: rounds of sliding a refined route's end along the arrival circle and refining to it
ARRIVAL_SLIDE_ROUNDS = 2


def _slide_end(wind, vehicle, points, speeds, goal_m, radius_m: float, wind_model: str) -> np.ndarray:
    """``points`` with the last vertex moved along the circle of ``radius_m`` about ``goal_m`` to
    where the route is quickest (the other vertices fixed; a bounded search over the half circle
    facing the route's end)."""
    goal = np.asarray(goal_m, float)
    phi0 = math.atan2(points[-1, 1] - goal[1], points[-1, 0] - goal[0])

    def at(phi: float) -> np.ndarray:
        moved = points.copy()
        moved[-1] = goal + radius_m * np.array([math.cos(phi), math.sin(phi)])
        return moved

    def time_s(phi: float) -> float:
        t = timing_at_airspeeds(wind, vehicle, at(phi), speeds, wind_model=wind_model).time_s
        return t if math.isfinite(t) else 1e300

    best = minimize_scalar(time_s, bounds=(phi0 - math.pi / 2, phi0 + math.pi / 2), method="bounded",
                           options={"xatol": 1e-7})
    return at(float(best.x)) if best.fun < time_s(phi0) else points
