"""What a simulated aircraft flies: a policy, re-decided in every cell, or a fixed path.

:class:`PolicyPilot` follows a solved :class:`~windpath.mdp.grid.GridMDP`.  Each time the aircraft
enters a cell it takes that cell's action a (heading index a mod 8, airspeed
``mdp.action_speeds_mps[a]``), and until it enters another cell it flies

    * the *heading* model (the paper's, Eq. 9–12): the heading 45°·(a mod 8), letting the wind
      drift it; or
    * the *track* model: the track from where it is toward the centre of neighbour a mod 8 of the
      cell where it decided, crabbing into the cell's *mean* wind (the wind the planner knows; the
      gusts it does not know are corrected by re-aiming every step); or
    * the *aim* model: the same, but toward the cell's any-angle aim point, computed once per
      policy (:mod:`windpath.evaluation.simulation.lookahead`: on the MDP's values, or by string pulling
      along the policy's walk), so a policy is flown without the grid's zigzag.

Where the policy has no action (−1) the aircraft keeps its last command.

:class:`PathPilot` flies a polyline: carrot chasing on the current leg — the commanded track
points at the point ``lookahead_m`` ahead of the aircraft's projection on the leg (never past
the leg's end), crabbed into the cell's mean wind — with the standard waypoint-switching rule:
the next leg starts once the aircraft crosses the line through the leg's end perpendicular to it.

For both, inside the goal cell the aircraft homes on the goal centre (see
:mod:`windpath.evaluation.simulation.flights` for the arrival rule).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from windpath.errors import InvalidParameterError
from windpath.evaluation.simulation.lookahead import value_aim_points, walk_aim_points
from windpath.mdp.grid import GridMDP
from windpath.solvers.result import Solution

__all__ = ["PolicyPilot", "PathPilot", "ACTION_MODELS", "crab_heading"]

ACTION_MODELS = ("heading", "track", "aim")


def crab_heading(u_mps, v_mps, track_rad, airspeed_mps):
    """Heading (rad) whose air velocity plus the wind (u, v) lies along ``track_rad``.

    The cross-track part of the air velocity cancels the wind's: V sin(ψ − θ) = −w×.  Where the
    crosswind exceeds the airspeed the aircraft turns fully into it (the best it can do).
    """
    cross = u_mps * np.cos(track_rad) - v_mps * np.sin(track_rad)  # wind component to the right of track
    return track_rad - np.arcsin(np.clip(cross / airspeed_mps, -1.0, 1.0))


@dataclass(frozen=True)
class PolicyPilot:
    """Follow ``solution``'s policy on ``mdp`` (module doc).

    Attributes:
        mdp: the solved MDP (its goal and obstacles are the simulation's).
        solution: its solution; ``policy`` (rows, cols) gives the action per cell.
        action_model: "heading", "track" or "aim"; None picks "heading" for the paper
            objective (its transitions model a held heading) and "track" for the others.
        aim_points_m: (rows·cols, 2) aim point of each cell, for "aim" (see
            :meth:`with_value_lookahead` and :meth:`with_walk_lookahead`).
    """

    mdp: GridMDP
    solution: Solution
    action_model: str | None = None
    aim_points_m: np.ndarray | None = field(default=None, repr=False)

    @classmethod
    def with_walk_lookahead(cls, mdp: GridMDP, solution: Solution, wind, airspeed_mps: float, *, max_cells: int = 6):
        """An "aim" pilot string-pulling the policy's walk on ``wind``'s mean (no values used)."""

        aims = walk_aim_points(mdp, solution, wind, airspeed_mps, max_cells=max_cells)
        return cls(mdp, solution, "aim", aims)

    @classmethod
    def with_value_lookahead(cls, mdp: GridMDP, solution: Solution, wind, vehicle):
        """An "aim" pilot choosing its aim on the MDP's values (time or energy objective)."""

        rate = 1.0 if mdp.objective != "energy" else float(vehicle.power_w(vehicle.airspeed_mps)) / 3600.0
        aims = value_aim_points(mdp, solution, wind, vehicle.airspeed_mps, cost_per_second=rate)
        return cls(mdp, solution, "aim", aims)

    def __post_init__(self) -> None:
        if self.solution.policy.shape != self.mdp.shape:
            raise InvalidParameterError(
                f"the policy has shape {self.solution.policy.shape} but the MDP grid is {self.mdp.shape}"
            )
        model = self.action_model
        if model is None:
            model = "heading" if self.mdp.objective == "paper" else "track"
        if model not in ACTION_MODELS:
            raise InvalidParameterError(f"action_model must be one of {', '.join(ACTION_MODELS)}, got {model!r}")
        if model == "aim" and (
            self.aim_points_m is None or np.shape(self.aim_points_m) != (self.mdp.n_states, 2)
        ):
            raise InvalidParameterError(
                "an aim pilot needs aim_points_m of shape (rows*cols, 2): use with_value_lookahead"
            )
        object.__setattr__(self, "action_model", model)


@dataclass(frozen=True)
class PathPilot:
    """Fly the polyline ``points_m`` ((m, 2) x, y metres, m ≥ 2) by carrot chasing (module doc).

    Attributes:
        points_m: the waypoints; the last one should be the goal cell's centre.
        airspeeds_mps: (m − 1,) airspeed on each leg, or None for the vehicle's airspeed.
        lookahead_m: carrot distance ahead on the leg, metres; None: twice the minimum turn
            radius (a cross-track settling distance the turn-rate limit can follow).
    """

    points_m: np.ndarray
    airspeeds_mps: np.ndarray | None = field(default=None)
    lookahead_m: float | None = None

    def __post_init__(self) -> None:
        points = np.asarray(self.points_m, dtype=np.float64)
        if points.ndim != 2 or points.shape[1] != 2 or len(points) < 1 or not np.all(np.isfinite(points)):
            raise InvalidParameterError(
                f"points_m must be a finite (m, 2) array of x, y metres, got shape {points.shape}"
            )
        if len(points) == 1:
            points = np.repeat(points, 2, axis=0)
        # repeated waypoints make zero-length legs with no direction; drop them
        keep = np.concatenate([[True], np.any(np.diff(points, axis=0) != 0, axis=1)])
        if keep.sum() < 2:
            keep[-1] = True
        speeds = self.airspeeds_mps
        if speeds is not None:
            speeds = np.asarray(speeds, dtype=np.float64)
            if speeds.shape != (len(points) - 1,) or not np.all(np.isfinite(speeds) & (speeds > 0)):
                raise InvalidParameterError(
                    f"airspeeds_mps must hold one positive speed per leg ({len(points) - 1}), got {speeds.shape}"
                )
            speeds = speeds[keep[1:]]
        if self.lookahead_m is not None and not (math.isfinite(self.lookahead_m) and self.lookahead_m > 0):
            raise InvalidParameterError(f"lookahead_m must be a positive number, got {self.lookahead_m}")
        object.__setattr__(self, "points_m", points[keep])
        object.__setattr__(self, "airspeeds_mps", speeds)
