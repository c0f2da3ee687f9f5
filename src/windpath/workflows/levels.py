"""Plan over levels: choose the altitude (or depth) as well as the track.

:func:`plan_levels` is the plan step of a problem over levels — build the stacked MDP
(:func:`windpath.objectives.levels.build_level_mdp`), solve it with the shared solvers
(:func:`windpath.solvers.levels.solve_levels`), walk the most-likely path over (level, cell)
states, and fly it: the route is the path's cell centres, from the exact start to the exact goal,
with collinear cells on one level merged, and each level change a climb or descent over its cell
(two waypoints at one position, the second at the new altitude).  It is evaluated leg by leg in
each level's wind (the plan's ``wind_model``), the level changes at the climb and sink rates.

Every single-level plan of the same problem is evaluated beside it (the start climbs or descends
to that level first), so reports show what choosing the level gained.

:func:`mission_level_problem` reads a mission's levels (:mod:`windpath.inputs.levels`);
:func:`plan_level_mission` plans it and insists on a route that can be flown.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field

import numpy as np
import shapely

from windpath.errors import DataError, InvalidParameterError, UnreachableGoalError
from windpath.evaluation.timing import PathTiming, time_along_polyline
from windpath.inputs.levels import LevelMissionSettings, LevelWinds, depth_averaged_current, load_level_winds
from windpath.inputs.mission import Mission
from windpath.mdp.levels import LevelMDP
from windpath.objectives.heading_levels import (
    HeadingInState,
    HeadingLevelMDP,
    HeadingLevelSolution,
    build_heading_level_mdp,
    heading_level_value_iteration,
)
from windpath.objectives.levels import build_level_mdp, level_vehicle, power_floor_w, vertical_costs
from windpath.paths.levels import LevelPath, most_likely_heading_level_path, most_likely_level_path
from windpath.paths.route import timing_at_airspeeds
from windpath.solvers.levels import LevelSolution, solve_levels
from windpath.vehicle.model import Vehicle
from windpath.vehicle.power import STANDARD_GRAVITY_MPS2
from windpath.workflows.plan import EndpointCells, PlanSettings, _point

__all__ = [
    "LevelMissionSettings",
    "LevelPlan",
    "LevelProblem",
    "LevelRoute",
    "depth_averaged_mission",
    "mission_level_problem",
    "plan_level_mission",
    "plan_levels",
]


@dataclass(frozen=True)
class LevelProblem(EndpointCells):
    """What to plan over levels.

    Attributes:
        levels: the wind at each level (:class:`~windpath.inputs.levels.LevelWinds`).
        vehicle: the vehicle (needs ``climb_rate_mps`` and ``sink_rate_mps`` to change level).
        start_m, goal_m: exact (x, y), metres.
        start_level: index of the level the flight starts at (0: the lowest).
        blocked: (R, C) obstacle cells at every level (no-fly zones, outside the data), or None;
            each level's own cells without data are added.
        no_fly: shapely no-fly geometry in metres, or None (drawn only).
        use_vertical_air: take the file's vertical air into account (when it has any).
    """

    levels: LevelWinds
    vehicle: Vehicle
    start_m: tuple[float, float]
    goal_m: tuple[float, float]
    start_level: int = 0
    blocked: np.ndarray | None = None
    no_fly: object = None
    use_vertical_air: bool = True

    def __post_init__(self) -> None:
        object.__setattr__(self, "start_m", _point("start", self.start_m))
        object.__setattr__(self, "goal_m", _point("goal", self.goal_m))
        n = len(self.levels.winds)
        if not (0 <= int(self.start_level) < n):
            raise InvalidParameterError(f"start_level must be one of the {n} levels 0..{n - 1}, got {self.start_level}")
        object.__setattr__(self, "start_level", int(self.start_level))

    @property
    def wind(self):
        return self.levels.winds[0]

    def blocked_levels(self) -> np.ndarray:
        """(L, R, C) obstacle cells of each level."""
        base = np.zeros(self.wind.shape, bool) if self.blocked is None else np.asarray(self.blocked, bool)
        return self.levels.no_data | base[None]


@dataclass(frozen=True)
class LevelRoute:
    """The route flown over levels.

    Attributes:
        points_m: (n, 2) waypoints (x, y), metres, exact start first, exact goal last.
        altitudes_m: (n,) altitude of each waypoint; levels: (n,) its level index.
        leg_airspeeds_mps: (n − 1,) airspeed of each leg (the cruise airspeed on level changes).
        leg_kinds: (n − 1,) "level", "climb" or "descend".
        leg_time_s, leg_energy_wh, leg_distance_m: (n − 1,) per leg.
        leg_along_track_wind_mps: (n − 1,) mean wind along the leg's track (0 on level changes).
        feasible: every leg can be flown.
    """

    points_m: np.ndarray
    altitudes_m: np.ndarray
    levels: np.ndarray
    leg_airspeeds_mps: np.ndarray
    leg_kinds: tuple[str, ...]
    leg_time_s: np.ndarray
    leg_energy_wh: np.ndarray
    leg_distance_m: np.ndarray
    leg_along_track_wind_mps: np.ndarray
    feasible: bool

    @property
    def time_s(self) -> float:
        return float(np.sum(self.leg_time_s)) if self.feasible else math.inf

    @property
    def energy_wh(self) -> float:
        return float(np.sum(self.leg_energy_wh)) if self.feasible else math.inf

    @property
    def distance_m(self) -> float:
        return float(np.sum(self.leg_distance_m))

    @property
    def level_changes(self) -> int:
        return sum(kind != "level" for kind in self.leg_kinds)

    def profile(self) -> list[dict]:
        """The altitude profile: one entry per waypoint (distance flown, altitude, time)."""
        dist = np.concatenate([[0.0], np.cumsum(self.leg_distance_m)])
        t = np.concatenate([[0.0], np.cumsum(self.leg_time_s)])
        return [
            {
                "distance_m": float(dist[i]),
                "altitude_m": float(self.altitudes_m[i]),
                "level": int(self.levels[i]),
                "time_s": float(t[i]),
                "along_track_wind_mps": float(self.leg_along_track_wind_mps[min(i, len(self.leg_kinds) - 1)])
                if self.leg_kinds else 0.0,
            }
            for i in range(len(self.points_m))
        ]


@dataclass(frozen=True)
class LevelPlan:
    """The result of :func:`plan_levels`.

    Attributes:
        problem, settings: the inputs; level_mdp, solution: the solved MDP over levels.
        path: the most-likely (level, cell) path; route: the route flown (None when the path does
            not reach the goal).
        single_level: {level index: (time_s, energy_wh)} of the best plan held at each single
            level (climbing or descending to it at the start), inf where it cannot reach.
        straight_line_timing: the straight line at the start level.
        timings_s: seconds of each step.
        heading_mdp, heading_solution: with the heading in the state
            (:mod:`windpath.objectives.heading_levels`), its MDP and solution over (level, cell,
            heading); ``solution`` then holds the best heading of every state, ``path`` the
            headings flown and ``single_level`` each level held from the start heading.  None otherwise.
    """

    problem: LevelProblem
    settings: PlanSettings
    level_mdp: LevelMDP
    solution: LevelSolution
    path: LevelPath
    route: LevelRoute | None
    single_level: dict
    straight_line_timing: PathTiming
    timings_s: dict = field(default_factory=dict)
    heading_mdp: HeadingLevelMDP | None = None
    heading_solution: HeadingLevelSolution | None = None

    @property
    def objective(self) -> str:
        return self.settings.objective.name

    @property
    def reached(self) -> bool:
        return self.path.reached

    @property
    def time_s(self) -> float:
        return self.route.time_s if self.route is not None else math.inf

    @property
    def energy_wh(self) -> float:
        return self.route.energy_wh if self.route is not None else math.inf

    @property
    def expected_cost(self) -> float:
        """The objective's expected cost from the start (seconds or Wh; with the heading in the state,
        from the start heading)."""
        s = self.problem
        if self.heading_solution is not None:
            r, c = s.start_cell
            return -float(self.heading_solution.values[s.start_level, r, self.path.headings[0], c])
        return -float(self.solution.values[s.start_level][s.start_cell])

    def require_reached(self) -> "LevelPlan":
        if not self.reached:
            raise UnreachableGoalError(
                f"the {self.objective} policy over levels does not reach the goal from the start: its most-likely "
                f"path {self.path.reason} after {len(self.path)} states; check the wind at each level, "
                "the altitude range and the no-fly zones"
            )
        if not self.route.feasible:
            raise UnreachableGoalError(f"the {self.objective} route over levels cannot be flown in the mean wind")
        if self.energy_wh > self.problem.vehicle.battery_wh:
            hint = "a larger battery_wh" if self.objective == "energy" else 'objective = "energy", a larger battery_wh'
            raise UnreachableGoalError(
                f"the {self.objective} route over levels needs {self.energy_wh:.4g} Wh but the battery holds "
                f"{self.problem.vehicle.battery_wh:.4g} Wh; plan with {hint} or a nearer goal"
            )
        return self


def _leg_energy_wh(timing: PathTiming, vehicle: Vehicle, airspeed_mps: float, vertical_mps: np.ndarray) -> float:
    """Energy of one level leg, piece by piece: P(V) − m·g·w / η in each piece's cell, floored
    (:mod:`windpath.objectives.levels`); the timing's own energy in still air."""
    mg_eta = 0.0 if vehicle.flying_mass_kg is None else vehicle.flying_mass_kg * STANDARD_GRAVITY_MPS2 / vehicle.efficiency
    if not timing.feasible or mg_eta == 0.0 or not np.any(vertical_mps):
        return timing.energy_wh
    level_power = float(vehicle.power_w(airspeed_mps))
    rows, cols = vertical_mps.shape
    r = np.clip(timing.cells[:, 0], 0, rows - 1)
    c = np.clip(timing.cells[:, 1], 0, cols - 1)
    power = np.maximum(level_power - mg_eta * vertical_mps[r, c], power_floor_w(vehicle, airspeed_mps))
    return float(np.sum(power * np.diff(timing.cumulative_time_s)) / 3600.0)


def _merge_collinear(cells: np.ndarray) -> np.ndarray:
    """Indices of the cells to keep: the ends and every cell where the step changes direction."""
    if len(cells) <= 2:
        return np.arange(len(cells))
    steps = np.diff(cells, axis=0)
    turn = np.any(steps[1:] != steps[:-1], axis=1)
    return np.concatenate([[0], np.flatnonzero(turn) + 1, [len(cells) - 1]])


def _fly(problem: LevelProblem, level_mdp: LevelMDP, path: LevelPath, speeds_of_actions, wind_model: str) -> LevelRoute:
    """The route of ``path`` (module docstring), evaluated leg by leg."""
    levels = problem.levels
    vehicle = problem.vehicle
    vehicles = [level_vehicle(vehicle, a) for a in levels.altitudes_m]
    L = len(levels.winds)
    w = (levels.vertical_mps if (problem.use_vertical_air and levels.vertical_mps is not None)
         else np.zeros((L, *problem.wind.shape)))
    up_wh, down_wh, up_t, down_t = vertical_costs(vehicles, levels.altitudes_m, w, "energy")
    states = path.states
    # runs of states on one level
    runs, start = [], 0
    for i in range(1, len(states) + 1):
        if i == len(states) or states[i, 0] != states[start, 0]:
            runs.append((start, i))
            start = i
    points, alts, lev_of, speeds, kinds, times, energies, dists, along = [], [], [], [], [], [], [], [], []
    feasible = True
    for run_index, (i0, i1) in enumerate(runs):
        lev = int(states[i0, 0])
        cells = states[i0:i1, 1:]
        keep = _merge_collinear(cells)
        centres = levels.winds[lev].cell_centre_m(cells[keep])
        if run_index == 0:
            centres[0] = problem.start_m
        if run_index == len(runs) - 1 and path.reached:
            centres[-1] = problem.goal_m
        if points:  # a level change from the last waypoint to this level, over the same cell
            prev_lev = lev_of[-1]
            r, c = (int(x) for x in cells[0])
            climbing = lev > prev_lev
            kinds.append("climb" if climbing else "descend")
            t = up_t[prev_lev, r, c] if climbing else down_t[prev_lev, r, c]
            e = up_wh[prev_lev, r, c] if climbing else down_wh[prev_lev, r, c]
            times.append(float(t))
            energies.append(float(e))
            dists.append(0.0)
            along.append(0.0)
            speeds.append(vehicle.airspeed_mps)
            feasible &= bool(np.isfinite(t))
            centres[0] = points[-1]
        leg_speeds = []
        for k in range(len(keep) - 1):
            a = int(path.actions[i0 + keep[k]])
            s = float(speeds_of_actions[a]) if a < len(speeds_of_actions) else math.nan
            leg_speeds.append(s if np.isfinite(s) else vehicle.airspeed_mps)
        for k in range(len(keep) - 1):
            seg = np.asarray([centres[k], centres[k + 1]])
            timing = timing_at_airspeeds(levels.winds[lev], vehicles[lev], seg, np.array([leg_speeds[k]]),
                                         wind_model=wind_model)
            feasible &= timing.feasible
            times.append(timing.time_s)
            energies.append(_leg_energy_wh(timing, vehicles[lev], leg_speeds[k], w[lev]))
            dists.append(timing.distance_m)
            d = seg[1] - seg[0]
            unit = d / max(np.hypot(*d), 1e-12)
            mid = levels.winds[lev].cell_of(*(0.5 * (seg[0] + seg[1])))
            wind = levels.winds[lev]
            mr = min(max(int(mid[0]), 0), wind.shape[0] - 1)
            mc = min(max(int(mid[1]), 0), wind.shape[1] - 1)
            along.append(float(wind.u_mps[mr, mc] * unit[0] + wind.v_mps[mr, mc] * unit[1]))
            speeds.append(leg_speeds[k])
            kinds.append("level")
        for p in centres:  # after a level change the first is the last waypoint's position at the new altitude
            points.append(np.asarray(p, float))
            alts.append(float(levels.altitudes_m[lev]))
            lev_of.append(lev)
    return LevelRoute(
        points_m=np.array(points),
        altitudes_m=np.array(alts),
        levels=np.array(lev_of, np.int64),
        leg_airspeeds_mps=np.array(speeds, float),
        leg_kinds=tuple(kinds),
        leg_time_s=np.array(times, float),
        leg_energy_wh=np.array(energies, float),
        leg_distance_m=np.array(dists, float),
        leg_along_track_wind_mps=np.array(along, float),
        feasible=bool(feasible),
    )


def plan_levels(
    problem: LevelProblem, settings: PlanSettings = PlanSettings(), *, heading: HeadingInState | None = None,
    progress=None,
) -> LevelPlan:
    """Plan ``problem`` over its levels (module docstring); ``heading`` keeps the heading in the
    state, turns limited (:mod:`windpath.objectives.heading_levels`; solved by value iteration,
    ``settings.method`` and ``backend`` aside).

    Raises:
        InvalidParameterError: an objective other than time or energy; bad settings.
        UnreachableGoalError: no state of the start's cell at the start level reaches the goal.
    """
    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    levels = problem.levels
    w = levels.vertical_mps if problem.use_vertical_air else None
    level_mdp = build_level_mdp(
        list(levels.winds), levels.altitudes_m, problem.vehicle, problem.goal_cell, settings.objective,
        blocked=problem.blocked_levels(), vertical_mps=w,
    )
    heading_mdp = heading_solution = None
    if heading is not None:
        heading_mdp = build_heading_level_mdp(level_mdp, problem.vehicle, problem.wind.cell_size_m,
                                              max_turn_deg=heading.max_turn_deg,
                                              turn_cost_per_rad=heading.turn_cost_per_rad)
    timings["build"] = time.perf_counter() - t0
    if heading_mdp is None:
        solution = solve_levels(level_mdp, settings.method, settings.backend, tolerance=settings.tolerance,
                                max_iter=settings.max_iter)
        held = solution.held_values
    else:
        stop = dict(tolerance=settings.tolerance, max_iter=settings.max_iter)
        heading_solution = heading_level_value_iteration(heading_mdp, **stop)
        solution = heading_solution.as_level_solution(level_mdp, settings.tolerance)
        held_headings = heading_level_value_iteration(heading_mdp, level_changes=False, **stop).values
    timings["solve"] = time.perf_counter() - t0 - timings["build"]
    t0 = time.perf_counter()
    start_value = solution.values[problem.start_level][problem.start_cell]
    if start_value <= level_mdp.mdp.value_floor:
        raise UnreachableGoalError(
            f"from the start {list(problem.start_cell)} at level {problem.start_level} no route over the levels "
            f"reaches the goal {list(problem.goal_cell)}: the wind or current is stronger than the vehicle at every "
            "level on every way there — widen the altitude range, move the start or goal, or fly faster"
        )
    if heading_mdp is None:
        path = most_likely_level_path(level_mdp, solution, problem.start_level, problem.start_cell)
    else:
        path = most_likely_heading_level_path(heading_mdp, heading_solution, problem.start_level, problem.start_cell,
                                              heading.start_heading)
        held = held_headings[:, :, path.headings[0], :]  # each level held from the start heading
    timings["walk"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    route = None
    if path.reached:
        route = _fly(problem, level_mdp, path, level_mdp.mdp.action_speeds_mps, settings.wind_model)
    timings["route"] = time.perf_counter() - t0
    single = {lev: _held_level_cost(level_mdp, held, lev, problem) for lev in range(level_mdp.n_levels)}
    timings["single_levels"] = time.perf_counter() - t0 - timings["route"]
    start_wind = levels.winds[problem.start_level]
    straight = time_along_polyline(start_wind, level_vehicle(problem.vehicle, levels.altitudes_m[problem.start_level]),
                                   problem.straight_m, wind_model=settings.wind_model)
    return LevelPlan(problem, settings, level_mdp, solution, path, route, single, straight, timings,
                     heading_mdp, heading_solution)


def _held_level_cost(level_mdp: LevelMDP, held: np.ndarray, level: int, problem: LevelProblem) -> float:
    """Expected cost (objective units) of changing to ``level`` over the start cell, then the best
    plan that holds it (``held``: the (L, R, C) values with no level change); inf where none."""
    from_level = problem.start_level
    r, c = problem.start_cell
    step = 1 if level > from_level else -1
    change = 0.0
    for lev in range(from_level, level, step):
        change += float(level_mdp.up_cost[lev, r, c] if step > 0 else level_mdp.down_cost[lev, r, c])
    value = held[level][r, c]
    if not np.isfinite(change) or value <= level_mdp.mdp.value_floor:
        return math.inf
    return change - float(value)


# ---- missions ------------------------------------------------------------------------------------
def mission_level_problem(mission: Mission, settings: LevelMissionSettings | None = None) -> LevelProblem:
    """The mission's problem over the levels of its file between altitude_min_m and altitude_max_m;
    the start level is the one nearest ``start_altitude_m`` (default: the lowest — the surface
    for depths, where a vehicle starts)."""
    settings = settings or mission.levels
    levels = load_level_winds(mission, settings.altitude_min_m, settings.altitude_max_m)
    if settings.start_altitude_m is not None:
        start_level = int(np.argmin(np.abs(levels.altitudes_m - settings.start_altitude_m)))
    else:
        start_level = len(levels.altitudes_m) - 1 if levels.kind == "depth" else 0
    blocked = mission.blocked_outside | mission.blocked_no_fly
    if levels.no_data[start_level][mission.start_cell]:
        raise DataError(
            f"the start has no wind data at its level ({levels.altitudes_m[start_level]:.0f} m); "
            "set [mission] start_altitude_m to a level with data"
        )
    return LevelProblem(
        levels=levels,
        vehicle=mission.vehicle,
        start_m=mission.start_xy_m,
        goal_m=mission.goal_xy_m,
        start_level=start_level,
        blocked=blocked,
        no_fly=shapely.union_all(mission.no_fly_m()) if mission.no_fly else None,
    )


def depth_averaged_mission(mission, dive_depth_m: float):
    """``mission`` with its current replaced by the mean over depth from the surface to
    ``dive_depth_m`` (:func:`~windpath.inputs.levels.depth_averaged_current`), the cells with no
    data at the surface blocked, and the depth range in its wind source."""
    levels = load_level_winds(mission, None, None)
    current, land, depth_range = depth_averaged_current(levels, dive_depth_m)
    blocked = np.asarray(mission.blocked, bool) | land
    blocked.flags.writeable = False
    for name, cell in (("start", mission.start_cell), ("goal", mission.goal_cell)):
        if blocked[cell]:
            raise DataError(f"the {name} lies on a cell with no current data at the surface (land)")
    source = dataclasses.replace(mission.wind_source, level=None, level_name=f"{levels.level_name} (depth mean)",
                                 depth_average_m=depth_range) if mission.wind_source else None
    return dataclasses.replace(mission, wind=current, blocked=blocked, blocked_no_data=np.asarray(mission.blocked_no_data) | land,
                               wind_source=source)


def plan_level_mission(mission, settings: PlanSettings, *, progress=None) -> LevelPlan:
    """Plan ``mission`` over its levels, with the heading in the state where its [planner] asks; a
    route that flies (:meth:`LevelPlan.require_reached`)."""
    heading = mission.planner.heading_settings()
    return plan_levels(mission_level_problem(mission), settings, heading=heading, progress=progress).require_reached()
