"""Assembling a cost MDP (time, energy) from leg costs and an action model.

Both cost objectives share one construction.  For each airspeed V of the action set and each
compass direction, an *action model* gives the probability of entering each of the 8 neighbours:

* ``"track"`` — the autopilot crabs to hold the track toward neighbour a (as it flies legs between
  waypoints).  In the mean wind it enters neighbour a; the wind's own σ spreads the arrival cell
  through the ground-track bearing (:func:`~windpath.objectives.uncertainty.track_sigma_omega`,
  or a fixed σ_ω).  An action whose intended leg cannot be flown in the mean wind (cross-wind or
  headwind too strong for V) is not offered (reward −inf).
* ``"heading"`` — the paper's model: the aircraft holds heading a and drifts (Eq. 9–12), with σ_ω
  fixed (the paper) or derived from the wind's σ.

The cost of entering neighbour k is the cost of the leg toward k at V (half of it in each cell, as
:func:`windpath.costs.neighbour_leg_times`).  **Mass that the spread puts on a neighbour whose leg
cannot be flown is dropped and the rest renormalised**: the spread is a small-noise model around
a flyable leg, and a leg the mean wind forbids has no finite cost to charge.  An action left
without any flyable mass is not offered.  Mass toward a neighbour off the grid or in an obstacle
is kept and ends the flight at the fail value (:mod:`windpath.mdp`).

Cells from which no sequence of offered actions can reach the goal get no action at all, so their
value is the fail value and value iteration with γ = 1 cannot run away on them.
"""

from __future__ import annotations

import math
from typing import Callable

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import breadth_first_order

from ..angles import DIRECTION_BEARINGS_RAD, N_DIRECTIONS, NEIGHBOUR_OFFSETS
from ..costs import neighbour_leg_times
from ..errors import InvalidParameterError, UnreachableGoalError
from ..mdp import GridMDP
from ..transitions import heading_transitions, sector_masses
from ..vehicle import Vehicle
from ..wind import WindField
from .uncertainty import SIGMA_FLOOR_RAD, derived_heading_transitions, track_sigma_omega

__all__ = [
    "ACTION_MODELS",
    "SIGMA_SOURCES",
    "FAIL_COST_FACTOR",
    "action_masses",
    "expected_leg_cost",
    "goal_reachable",
    "build_cost_mdp",
    "check_action_model",
    "check_airspeeds",
    "too_strong_wind_cells",
]

ACTION_MODELS = ("track", "heading")
SIGMA_SOURCES = ("wind", "fixed")
#: default fail cost = FAIL_COST_FACTOR × (number of cells) × (dearest single leg): more than any
#: route that visits every cell once at the worst leg, so reaching the goal by any route beats failing
FAIL_COST_FACTOR = 2.0


def check_action_model(action_model: str, sigma_source: str, sigma_omega_deg: float) -> None:
    """Validate the shared settings of the cost objectives."""
    if action_model not in ACTION_MODELS:
        raise InvalidParameterError(f"action_model must be one of {ACTION_MODELS}, got {action_model!r}")
    if sigma_source not in SIGMA_SOURCES:
        raise InvalidParameterError(f"sigma_source must be one of {SIGMA_SOURCES}, got {sigma_source!r}")
    if not (math.isfinite(sigma_omega_deg) and sigma_omega_deg > 0):
        raise InvalidParameterError(f"sigma_omega_deg must be a positive angle, got {sigma_omega_deg}")


def check_airspeeds(airspeeds_mps, vehicle: Vehicle) -> np.ndarray:
    """(n,) sorted distinct positive airspeeds; the vehicle's own when ``airspeeds_mps`` is None."""
    if airspeeds_mps is None:
        return np.array([vehicle.airspeed_mps])
    speeds = np.atleast_1d(np.asarray(airspeeds_mps, dtype=np.float64))
    if speeds.ndim != 1 or speeds.size == 0:
        raise InvalidParameterError("airspeeds_mps must be a non-empty sequence of speeds")
    if not np.all(np.isfinite(speeds) & (speeds > 0)):
        raise InvalidParameterError(f"airspeeds_mps must all be positive numbers, got {speeds.tolist()}")
    if len(np.unique(speeds)) != len(speeds):
        raise InvalidParameterError(f"airspeeds_mps must be distinct, got {speeds.tolist()}")
    return speeds


def action_masses(
    wind: WindField,
    airspeed_mps: float,
    action_model: str,
    sigma_source: str,
    sigma_omega_deg: float,
    vehicle: Vehicle,
) -> tuple[np.ndarray, np.ndarray]:
    """P(enter neighbour k | cell, direction a) at one airspeed, before any mass is dropped.

    Returns ``(masses, offered)``: masses (rows, 8, 8, cols) float64 [row, a, k, col]; offered
    (rows, 8, cols) bool — for the track model, where the intended leg can be flown.
    """
    rows, cols = wind.shape
    if action_model == "heading":
        if sigma_source == "wind":
            masses = derived_heading_transitions(wind, vehicle, airspeed_mps=airspeed_mps)
        else:
            masses = heading_transitions(wind.u_mps, wind.v_mps, airspeed_mps, math.radians(sigma_omega_deg))
        return masses.astype(np.float64), np.ones((rows, N_DIRECTIONS, cols), bool)
    legs = neighbour_leg_times(wind, airspeed_mps)
    offered = np.isfinite(legs)
    if sigma_source == "wind":
        sigma = np.maximum(np.nan_to_num(track_sigma_omega(wind, airspeed_mps), nan=SIGMA_FLOOR_RAD), SIGMA_FLOOR_RAD)
    else:
        sigma = np.full((rows, N_DIRECTIONS, cols), math.radians(sigma_omega_deg))
    mean = np.broadcast_to(DIRECTION_BEARINGS_RAD[None, :, None], sigma.shape)
    masses = sector_masses(mean, sigma).transpose(0, 1, 3, 2)  # (rows, a, cols, k) -> (rows, a, k, cols)
    return np.ascontiguousarray(masses), offered


def expected_leg_cost(masses: np.ndarray, offered: np.ndarray, leg_cost: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Drop mass on unflyable legs, renormalise, and take the expected leg cost.

    Args:
        masses: (rows, A, 8, cols) P(enter k | cell, a).
        offered: (rows, A, cols) bool, actions allowed before looking at the masses.
        leg_cost: (rows, 8, cols) cost of the leg toward each neighbour, ``inf`` where unflyable.

    Returns:
        (transitions float32 (rows, A, 8, cols), rewards float64 (rows, A, cols) = −expected cost,
        −inf where the action is not offered).  Rows of unavailable actions put all mass on the
        intended neighbour so that every action's masses still sum to 1.
    """
    flyable = np.isfinite(leg_cost)[:, None, :, :]  # (rows, 1, k, cols)
    kept = np.where(flyable, masses, 0.0)
    total = kept.sum(axis=2)  # (rows, A, cols)
    available = offered & (total > 0)
    with np.errstate(invalid="ignore", divide="ignore"):
        kept = kept / np.where(available, total, 1.0)[:, :, None, :]
        cost = np.sum(kept * np.where(flyable, leg_cost[:, None, :, :], 0.0), axis=2)
    n_actions = masses.shape[1]
    intended = np.zeros_like(kept)
    for a in range(n_actions):
        intended[:, a, a % N_DIRECTIONS, :] = 1.0
    transitions = np.where(available[:, :, None, :], kept, intended)
    rewards = np.where(available, -cost, -np.inf)
    return transitions.astype(np.float32), rewards


def goal_reachable(transitions: np.ndarray, rewards: np.ndarray, goal, blocked: np.ndarray) -> np.ndarray:
    """(rows, cols) bool: cells from which some sequence of available actions can reach the goal."""
    rows, n_actions, _, cols = transitions.shape
    can_enter = np.any((transitions > 0) & np.isfinite(rewards)[:, :, None, :], axis=1)  # (rows, k, cols)
    r_idx, c_idx = np.meshgrid(np.arange(rows), np.arange(cols), indexing="ij")
    src, dst = [], []
    for k in range(N_DIRECTIONS):
        nr, nc = r_idx + NEIGHBOUR_OFFSETS[k, 0], c_idx + NEIGHBOUR_OFFSETS[k, 1]
        inside = (nr >= 0) & (nr < rows) & (nc >= 0) & (nc < cols)
        ok = can_enter[:, k, :] & inside & ~blocked
        ok[inside] &= ~blocked[nr[inside], nc[inside]]
        # reversed edge: neighbour -> cell, so a search from the goal finds cells that reach it
        src.append((nr * cols + nc)[ok])
        dst.append((r_idx * cols + c_idx)[ok])
    n = rows * cols
    src_all, dst_all = np.concatenate(src), np.concatenate(dst)
    graph = sp.csr_matrix((np.ones(src_all.size), (src_all, dst_all)), shape=(n, n))
    order = breadth_first_order(graph, goal[0] * cols + goal[1], directed=True, return_predecessors=False)
    mask = np.zeros(n, bool)
    mask[order] = True
    return mask.reshape(rows, cols)


def too_strong_wind_cells(wind: WindField, airspeed_mps: float, limit: int = 5) -> list[list[int]]:
    """Up to ``limit`` cells where the wind speed is not below ``airspeed_mps`` (strongest first)."""
    speed = wind.speed_mps
    idx = np.argwhere(speed >= airspeed_mps)
    order = np.argsort(-speed[idx[:, 0], idx[:, 1]], kind="stable")
    return idx[order][:limit].tolist()


def build_cost_mdp(
    wind: WindField,
    vehicle: Vehicle,
    goal,
    *,
    airspeeds_mps: np.ndarray,
    action_model: str,
    sigma_source: str,
    sigma_omega_deg: float,
    leg_cost: Callable[[float, np.ndarray], np.ndarray],
    fail_cost: float | None,
    discount: float,
    blocked: np.ndarray | None,
    objective: str,
) -> GridMDP:
    """A :class:`GridMDP` with A = 8·len(airspeeds) actions whose rewards are −expected leg cost.

    ``leg_cost(V, leg_times_s)`` turns the (rows, 8, cols) leg times at airspeed V into leg costs.
    Raises :class:`UnreachableGoalError` when no cell can reach the goal.
    """
    rows, cols = wind.shape
    if not (0 <= int(goal[0]) < rows and 0 <= int(goal[1]) < cols):
        raise InvalidParameterError(f"goal [row, col] = {list(goal)} is outside the {rows} x {cols} grid")
    goal = (int(goal[0]), int(goal[1]))
    blocked_arr = np.zeros((rows, cols), bool) if blocked is None else np.asarray(blocked, bool)
    if blocked_arr.shape != (rows, cols):
        raise InvalidParameterError(f"blocked must have shape {(rows, cols)}, got {blocked_arr.shape}")
    n_speeds = len(airspeeds_mps)
    transitions = np.empty((rows, N_DIRECTIONS * n_speeds, N_DIRECTIONS, cols), np.float32)
    rewards = np.empty((rows, N_DIRECTIONS * n_speeds, cols))
    worst_leg = 0.0
    for i, speed in enumerate(airspeeds_mps):
        masses, offered = action_masses(wind, float(speed), action_model, sigma_source, sigma_omega_deg, vehicle)
        cost = leg_cost(float(speed), neighbour_leg_times(wind, float(speed)))
        finite = cost[np.isfinite(cost)]
        worst_leg = max(worst_leg, float(finite.max()) if finite.size else 0.0)
        block = slice(i * N_DIRECTIONS, (i + 1) * N_DIRECTIONS)
        transitions[:, block], rewards[:, block] = expected_leg_cost(masses, offered, cost)
    reach = goal_reachable(transitions, rewards, goal, blocked_arr)
    others = reach.copy()
    others[goal] = False
    if not others.any():
        strong = too_strong_wind_cells(wind, float(np.max(airspeeds_mps)))
        hint = f"; the wind is not below the airspeed in cells {strong}" if strong else ""
        raise UnreachableGoalError(
            f"no cell can reach the goal {list(goal)} at airspeed(s) {np.round(airspeeds_mps, 2).tolist()} m/s"
            f"{hint}: fly faster, move the goal, or use a weaker wind"
        )
    reach[goal] = True
    rewards[~np.broadcast_to(reach[:, None, :], rewards.shape)] = -np.inf
    if fail_cost is None:
        fail_cost = FAIL_COST_FACTOR * rows * cols * max(worst_leg, 1e-9)
    return GridMDP(
        transitions=transitions,
        rewards=rewards,
        discount=discount,
        goal=goal,
        goal_value=0.0,
        fail_value=-float(fail_cost),
        blocked=blocked_arr,
        objective=objective,
        action_speeds_mps=np.repeat(np.asarray(airspeeds_mps, float), N_DIRECTIONS),
    )

