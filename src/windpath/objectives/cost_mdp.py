"""Assembling a cost MDP (time, energy) from leg costs and an action model.

Both cost objectives share one construction.  For each airspeed V of the action set and each
compass direction, an *action model* gives the probability of entering each of the 8 neighbours:

* ``"track"`` — the autopilot crabs to hold the track toward neighbour a (as it flies legs between
  waypoints).  In the mean wind it enters neighbour a; the wind's own σ spreads the arrival cell
  through the ground-track bearing (:func:`~windpath.mdp.uncertainty.track_sigma_omega`,
  or a fixed σ_ω).  An action whose intended leg cannot be flown in the mean wind (cross-wind or
  headwind too strong for V) is not offered (reward −inf).
* ``"heading"`` — the paper's model: the aircraft holds heading a and drifts (Eq. 9–12), with σ_ω
  fixed (the paper) or derived from the wind's σ.

The cost of entering neighbour k is the cost of the leg toward k at V (half of it in each cell, as
:func:`windpath.mdp.legs.neighbour_leg_times`).  **Mass that the spread puts on a neighbour whose leg
cannot be flown is dropped and the rest renormalised**: the spread is a small-noise model around
a flyable leg, and a leg the mean wind forbids has no finite cost to charge.  An action left
without flyable mass (less than ``MIN_FLYABLE_MASS`` = 1e-12, far out in the spread's tail)
is not offered.  Mass toward a neighbour off the grid or in an obstacle
is kept and ends the flight at the fail value (:mod:`windpath.mdp.grid`).

Cells from which no sequence of offered actions can reach the goal get no action at all, so their
value is the fail value and value iteration with γ = 1 cannot run away on them.

:func:`build_cost_mdp` computes all this a block of rows at a time with the compiled kernels of
:mod:`windpath.mdp.kernels`, straight into the final arrays; :func:`build_cost_mdp_reference`
and the numpy functions it calls are the same model over the whole grid at once, kept as the
reference the compiled builder is tested against.
"""

from __future__ import annotations

import math
from typing import Callable

import numpy as np

from windpath.angles import DIRECTION_BEARINGS_RAD, N_DIRECTIONS, NEIGHBOUR_OFFSETS
from windpath.errors import InvalidParameterError, UnreachableGoalError
from windpath.mdp import kernels
from windpath.mdp.grid import GridMDP, arrival_mask, remember_reachable
from windpath.mdp.legs import neighbour_leg_times
from windpath.mdp.reachability import goal_reachable
from windpath.mdp.transitions import heading_transitions_reference, sector_masses
from windpath.mdp.uncertainty import (
    QUADRATURE_NODES,
    QUADRATURE_WEIGHTS,
    SIGMA_FLOOR_RAD,
    derived_heading_transitions,
    track_sigma_omega,
)
from windpath.vehicle.model import Vehicle
from windpath.wind.field import WindField, one_value_everywhere

__all__ = [
    "ACTION_MODELS",
    "SIGMA_SOURCES",
    "FAIL_COST_FACTOR",
    "MIN_FLYABLE_MASS",
    "action_masses",
    "expected_leg_cost",
    "build_cost_mdp",
    "build_cost_mdp_reference",
    "check_action_model",
    "check_airspeeds",
    "too_strong_wind_cells",
]

ACTION_MODELS = ("track", "heading")
SIGMA_SOURCES = ("wind", "fixed")
#: an action whose flyable mass is below this is not offered: mass that far out in the spread's
#: tail (≳ 7σ) is rounding noise, and renormalising it to 1 would send the aircraft where it cannot go
MIN_FLYABLE_MASS = 1e-12
#: default fail cost = FAIL_COST_FACTOR × (number of cells) × (the dearest diagonal leg in still air
#: over the offered airspeeds): more than a route that visits every cell once, each leg at its
#: still-air cost.  Not the dearest leg in the wind: a leg whose ground speed is near zero (a glider
#: against a current that almost outruns it) costs 10⁶ s and more, and a fail cost scaled by it
#: leaves values that no solver brings below any tolerance.  With the value floor
#: (:attr:`~windpath.mdp.grid.GridMDP.value_floor`) a plan whose expected cost exceeds the fail
#: cost is worth no more than failing.
FAIL_COST_FACTOR = 2.0


def still_air_leg_cost(leg_cost, airspeeds_mps, cell_size_m: float) -> float:
    """The cost of the dearest diagonal leg (√2 cells) in still air over ``airspeeds_mps``."""
    return max(
        float(np.max(leg_cost(float(v), np.full((1, N_DIRECTIONS, 1), math.sqrt(2.0) * cell_size_m / float(v)))))
        for v in airspeeds_mps
    )


def check_action_model(action_model: str, sigma_source: str, sigma_omega_deg: float) -> None:
    """Validate the shared settings of the cost objectives."""
    if action_model not in ACTION_MODELS:
        raise InvalidParameterError(f"action_model must be one of {ACTION_MODELS}, got {action_model!r}")
    if sigma_source not in SIGMA_SOURCES:
        raise InvalidParameterError(f"sigma_source must be one of {SIGMA_SOURCES}, got {sigma_source!r}")
    if not (math.isfinite(sigma_omega_deg) and sigma_omega_deg > 0):
        raise InvalidParameterError(f"sigma_omega_deg must be a positive angle, got {sigma_omega_deg}")


def check_airspeeds(airspeeds_mps, vehicle: Vehicle | None = None) -> np.ndarray:
    """(n,) distinct positive airspeeds; the vehicle's own when ``airspeeds_mps`` is None."""
    if airspeeds_mps is None:
        if vehicle is None:
            raise InvalidParameterError("no airspeeds given and no vehicle to take one from")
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
            masses = heading_transitions_reference(wind.u_mps, wind.v_mps, airspeed_mps, math.radians(sigma_omega_deg))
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
    available = offered & (total > MIN_FLYABLE_MASS)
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


def too_strong_wind_cells(wind: WindField, airspeed_mps: float, limit: int = 5) -> list[list[int]]:
    """Up to ``limit`` cells where the wind speed is not below ``airspeed_mps`` (strongest first)."""
    speed = wind.speed_mps
    idx = np.argwhere(speed >= airspeed_mps)
    order = np.argsort(-speed[idx[:, 0], idx[:, 1]], kind="stable")
    return idx[order][:limit].tolist()


def _check_goal_blocked(wind: WindField, goal, blocked, arrival=None) -> tuple[tuple[int, int], np.ndarray, np.ndarray]:
    """The goal cell, the (rows, cols) obstacle mask and the arrival mask, checked."""
    rows, cols = wind.shape
    if not (0 <= int(goal[0]) < rows and 0 <= int(goal[1]) < cols):
        raise InvalidParameterError(f"goal [row, col] = {list(goal)} is outside the {rows} x {cols} grid")
    goal = (int(goal[0]), int(goal[1]))
    blocked_arr = np.zeros((rows, cols), bool) if blocked is None else np.asarray(blocked, bool)
    if blocked_arr.shape != (rows, cols):
        raise InvalidParameterError(f"blocked must have shape {(rows, cols)}, got {blocked_arr.shape}")
    return goal, blocked_arr, arrival_mask((rows, cols), goal, arrival, blocked_arr)


def _require_reach(reach: np.ndarray, arrival: np.ndarray, goal, wind: WindField, airspeeds_mps: np.ndarray) -> None:
    if not np.any(reach & ~arrival):
        strong = too_strong_wind_cells(wind, float(np.max(airspeeds_mps)))
        hint = f"; the wind is not below the airspeed in cells {strong}" if strong else ""
        raise UnreachableGoalError(
            f"no cell can reach the goal {list(goal)} at airspeed(s) {[float(f'{a:.3g}') for a in airspeeds_mps]} m/s"
            f"{hint}: fly faster, move the goal, or use a weaker wind"
        )


def _finish(wind, transitions, rewards, reach, goal, arrival, blocked_arr, airspeeds_mps, still_leg, fail_cost,
            discount, objective, mask_unreachable=True) -> GridMDP:
    if mask_unreachable:
        _require_reach(reach, arrival, goal, wind, airspeeds_mps)
        reach |= arrival
        for a in range(rewards.shape[1]):  # one action at a time: no full-size mask
            rewards[:, a, :][~reach] = -np.inf
    if fail_cost is None:
        rows, cols = wind.shape
        fail_cost = FAIL_COST_FACTOR * rows * cols * max(still_leg, 1e-9)
    mdp = GridMDP(
        transitions=transitions,
        rewards=rewards,
        discount=discount,
        goal=goal,
        goal_value=0.0,
        fail_value=-float(fail_cost),
        blocked=blocked_arr,
        objective=objective,
        action_speeds_mps=np.repeat(np.asarray(airspeeds_mps, float), N_DIRECTIONS),
        value_floor=-float(fail_cost),  # a cost is never worth more than failing
        arrival=arrival,
    )
    return remember_reachable(mdp, reach) if mask_unreachable else mdp


def _kernel_grid(values: np.ndarray) -> np.ndarray:
    """A (rows, cols) field as :func:`kernels.fill_cost_rows` reads it: float64 and contiguous, or
    (1, 1) where one value stands for every cell (the broadcast view in which
    :class:`WindField` keeps a mission's σ) instead of a copy the grid's size (128 MB on 4096²)."""
    if one_value_everywhere(values):
        return np.array(values.flat[:1], dtype=np.float64).reshape(1, 1)
    return np.ascontiguousarray(values, dtype=np.float64)


#: cells per row block of the compiled builder (its leg-time temporaries are 2 × 64 B per cell)
BLOCK_CELLS = 1 << 16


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
    block_cells: int = BLOCK_CELLS,
    mask_unreachable: bool = True,
    arrival: np.ndarray | None = None,
) -> GridMDP:
    """A :class:`GridMDP` with A = 8·len(airspeeds) actions whose rewards are −expected leg cost.

    ``leg_cost(V, leg_times_s)`` turns the (rows', 8, cols) leg times at airspeed V of a block of
    rows into leg costs.  Built a block of about ``block_cells`` cells at a time by the compiled
    kernels of :mod:`windpath.mdp.kernels`, straight into the final float32 transitions and
    rewards; the same model as :func:`build_cost_mdp_reference` (to float32 rounding).
    Raises :class:`UnreachableGoalError` when no cell can reach the goal.  ``mask_unreachable``
    False keeps the actions of cells that cannot reach the goal on this grid (and raises nothing):
    one level of a stack, whose cells may reach the goal through another level.  ``arrival``:
    (rows, cols) bool cells that count as arriving besides the goal cell (an arrival radius), or None.
    """

    rows, cols = wind.shape
    goal, blocked_arr, arrival = _check_goal_blocked(wind, goal, blocked, arrival)
    if int(block_cells) != block_cells or block_cells < 1:
        raise InvalidParameterError(f"block_cells must be a positive integer, got {block_cells}")
    block_rows = min(rows, max(1, int(block_cells) // cols))
    n_speeds = len(airspeeds_mps)
    transitions = np.empty((rows, N_DIRECTIONS * n_speeds, N_DIRECTIONS, cols), np.float32)
    rewards = np.empty((rows, N_DIRECTIONS * n_speeds, cols), np.float32)
    u = np.ascontiguousarray(wind.u_mps, dtype=np.float64)
    v = np.ascontiguousarray(wind.v_mps, dtype=np.float64)
    sigma_speed = _kernel_grid(wind.sigma_speed_mps)
    sigma_direction_deg = _kernel_grid(wind.sigma_direction_deg)
    te, tn = np.sin(DIRECTION_BEARINGS_RAD), np.cos(DIRECTION_BEARINGS_RAD)
    d_row = np.ascontiguousarray(NEIGHBOUR_OFFSETS[:, 0])
    d_col = np.ascontiguousarray(NEIGHBOUR_OFFSETS[:, 1])
    weights2 = np.outer(QUADRATURE_WEIGHTS, QUADRATURE_WEIGHTS).ravel().astype(np.float32)  # the spread runs in float32
    times = np.empty((block_rows, N_DIRECTIONS, cols))
    for r0 in range(0, rows, block_rows):
        r1 = min(rows, r0 + block_rows)
        block_times = times[: r1 - r0]
        for i, speed_i in enumerate(airspeeds_mps):
            kernels.leg_times(wind, float(speed_i), r0, r1, block_times)
            cost = np.asarray(leg_cost(float(speed_i), block_times), dtype=np.float64)
            actions = slice(i * N_DIRECTIONS, (i + 1) * N_DIRECTIONS)
            kernels.fill_cost_rows(
                action_model == "heading",
                sigma_source == "wind",
                math.radians(sigma_omega_deg),
                float(SIGMA_FLOOR_RAD),
                u, v, sigma_speed, sigma_direction_deg,
                r0, float(speed_i), te, tn, DIRECTION_BEARINGS_RAD, QUADRATURE_NODES,
                weights2,
                MIN_FLYABLE_MASS, block_times, np.ascontiguousarray(cost),
                transitions[r0:r1, actions], rewards[r0:r1, actions],
            )
    reach = (
        kernels.reachable_from_goal(transitions, rewards, arrival, blocked_arr, d_row, d_col)
        if mask_unreachable else None
    )
    still_leg = still_air_leg_cost(leg_cost, airspeeds_mps, wind.cell_size_m)
    return _finish(wind, transitions, rewards, reach, goal, arrival, blocked_arr, airspeeds_mps, still_leg, fail_cost,
                   discount, objective, mask_unreachable)


def build_cost_mdp_reference(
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
    arrival: np.ndarray | None = None,
) -> GridMDP:
    """:func:`build_cost_mdp` in whole-grid numpy (float64 temporaries of the full stencil's size).

    The reference the compiled builder is tested against; ``leg_cost`` gets the whole grid's leg times.
    """
    rows, cols = wind.shape
    goal, blocked_arr, arrival = _check_goal_blocked(wind, goal, blocked, arrival)
    n_speeds = len(airspeeds_mps)
    transitions = np.empty((rows, N_DIRECTIONS * n_speeds, N_DIRECTIONS, cols), np.float32)
    rewards = np.empty((rows, N_DIRECTIONS * n_speeds, cols), np.float32)
    for i, speed in enumerate(airspeeds_mps):
        masses, offered = action_masses(wind, float(speed), action_model, sigma_source, sigma_omega_deg, vehicle)
        cost = leg_cost(float(speed), neighbour_leg_times(wind, float(speed)))
        block = slice(i * N_DIRECTIONS, (i + 1) * N_DIRECTIONS)
        transitions[:, block], rewards[:, block] = expected_leg_cost(masses, offered, cost)
    reach = goal_reachable(transitions, rewards, arrival, blocked_arr)
    still_leg = still_air_leg_cost(leg_cost, airspeeds_mps, wind.cell_size_m)
    return _finish(wind, transitions, rewards, reach, goal, arrival, blocked_arr, airspeeds_mps, still_leg, fail_cost,
                   discount, objective)
