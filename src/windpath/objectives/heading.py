"""Heading in the state: turns limited by the turn radius, with a cost for turning.

The paper names this as future work.  A state is (cell, heading h), h ∈ 0..7 the compass direction
of the leg just flown into the cell.  From it the aircraft may fly toward direction a only when the
turn |a − h| (in 45° steps, the short way round) is at most ``max_turn_steps``; the neighbour it
enters, k, becomes its new heading.  Transition masses and leg costs are those of a cell
:class:`~windpath.mdp.grid.GridMDP` (time or energy, track model: the direction flown is the leg's),
so the heading MDP is that MDP plus two (8, A) tables: which actions each heading allows, and the
cost of each turn.

Turn limit.  At a waypoint the aircraft turns through Δ on an arc of radius R that starts
R·tan(Δ/2) before the waypoint and ends as far after it.  The arc must fit within half of the
shorter leg (a cell side h) so that consecutive turns do not overlap: R·tan(Δ/2) ≤ h/2, i.e.
Δ ≤ 2·atan(h / (2R)).  The allowed number of 45° steps is the largest whole number below that
bound, capped by ``max_turn_deg`` (default 90°; None: no limit, any turn, as in the cell MDP —
for comparisons).

Turn cost.  Holding a turn of radius R at airspeed V needs the bank tan φ = V²/(gR), which raises
the load factor n to 1/cos φ and the induced drag by n²; a turn through Δ lasts R·Δ/V.  For a
vehicle with a power model the extra energy is therefore (n² − 1)·P_induced(V)·R·Δ/V / 3600 Wh,
with P_induced the induced part of the battery power in level flight.  A constant-throttle
vehicle spends nothing extra; its turn cost is zero unless ``turn_cost_per_rad`` sets one (in the
objective's units: s or Wh per radian).  The geometric shortening of the path by the arc (a few
metres) is neglected.

Solver: synchronous value iteration, vectorised in numpy over (rows, 8 headings, cols).  States
from which no allowed sequence of actions reaches the goal get the fail value (as in the cell MDP).

Over the forecast's levels the same pieces (turn table, Q of the legs, reachability, value
iteration, walk) run on the stacked level MDP: :mod:`windpath.objectives.heading_levels`.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import breadth_first_order

from windpath.angles import N_DIRECTIONS, NEIGHBOUR_OFFSETS
from windpath.errors import InvalidParameterError, UnreachableGoalError
from windpath.mdp.grid import GridMDP
from windpath.vehicle.model import Vehicle
from windpath.vehicle.power import STANDARD_GRAVITY_MPS2

__all__ = [
    "HeadingMDP",
    "HeadingSolution",
    "HeadingPath",
    "max_turn_steps",
    "turn_energy_wh",
    "build_heading_mdp",
    "check_heading_objective",
    "heading_q_values",
    "heading_reachable",
    "heading_state_index",
    "heading_value_iteration",
    "heading_most_likely_path",
    "iterate_heading_values",
    "turn_table",
    "walk_heading_policy",
]


def max_turn_steps(cell_size_m: float, min_turn_radius_m: float, max_turn_deg: float | None = 90.0) -> int:
    """Largest heading change per cell, in 45° steps, that the turn radius allows (see module doc).

    ``max_turn_deg`` None lifts the limit altogether (4 steps: any turn, the cell MDP's freedom).
    """
    for name, value in (("cell_size_m", cell_size_m), ("min_turn_radius_m", min_turn_radius_m)):
        if not (math.isfinite(value) and value > 0):
            raise InvalidParameterError(f"{name} must be a positive number, got {value}")
    if max_turn_deg is None:
        return N_DIRECTIONS // 2
    if not (45.0 <= max_turn_deg <= 180.0):
        raise InvalidParameterError(f"max_turn_deg must lie in [45, 180], got {max_turn_deg}")
    bound_deg = math.degrees(2.0 * math.atan(cell_size_m / (2.0 * min_turn_radius_m)))
    steps = min(int(math.floor(bound_deg / 45.0 + 1e-12)), int(math.floor(max_turn_deg / 45.0 + 1e-12)))
    if steps < 1:
        need = 2.0 * min_turn_radius_m * math.tan(math.radians(22.5))
        raise InvalidParameterError(
            f"cells of {cell_size_m:g} m are too small for a turn radius of {min_turn_radius_m:g} m: a 45° turn "
            f"needs cells of at least {need:.4g} m; use larger cells or a vehicle that turns tighter"
        )
    return steps


def turn_energy_wh(vehicle: Vehicle, airspeed_mps: float, turn_rad: float) -> float:
    """Extra battery energy (Wh) of turning through ``turn_rad`` at the minimum turn radius."""
    model = vehicle.power_model
    if model is None or turn_rad == 0:
        return 0.0
    radius = vehicle.min_turn_radius_m
    tan_bank = airspeed_mps**2 / (STANDARD_GRAVITY_MPS2 * radius)
    rho = model.air_density_kgpm3
    induced_w = (
        2.0
        * model.weight_n**2
        / (rho * airspeed_mps * model.wing_area_m2 * math.pi * model.oswald_efficiency * model.aspect_ratio)
    )
    extra_w = tan_bank**2 * induced_w / model.propulsive_efficiency  # n² − 1 = tan² φ
    return extra_w * radius * abs(turn_rad) / airspeed_mps / 3600.0


@dataclass(frozen=True)
class HeadingMDP:
    """A cell MDP with the heading of the last leg in the state.

    Attributes:
        base: the cell :class:`GridMDP` (transitions, leg rewards, goal, fail value, speeds).
        allowed: (8, A) bool, whether heading h may take action a.
        turn_costs: (8, A) float64 ≥ 0, the cost (objective units) of turning from h to action a,
            or (rows, 8, A): one table per row (the levels of a stack, each at its own air density).
        max_turn_steps: the turn limit in 45° steps.
    """

    base: GridMDP
    allowed: np.ndarray
    turn_costs: np.ndarray
    max_turn_steps: int

    def __post_init__(self) -> None:
        shape = (N_DIRECTIONS, self.base.n_actions)
        costs = np.asarray(self.turn_costs, dtype=np.float64)
        if np.shape(self.allowed) != shape or costs.shape not in (shape, (self.base.shape[0], *shape)):
            raise InvalidParameterError(
                f"allowed must have shape {shape} and turn_costs {shape} or {(self.base.shape[0], *shape)}"
            )
        if np.any(~np.isfinite(costs)) or np.any(costs < 0):
            raise InvalidParameterError("turn costs must be finite and non-negative")
        object.__setattr__(self, "turn_costs", costs)

    @property
    def shape(self) -> tuple[int, int, int]:
        """(rows, 8, cols) of the state space."""
        rows, cols = self.base.shape
        return rows, N_DIRECTIONS, cols


@dataclass(frozen=True)
class HeadingSolution:
    """Values and greedy policy over (rows, 8, cols) states; −1 where no action is taken."""

    values: np.ndarray
    policy: np.ndarray
    iterations: int
    residual: float
    converged: bool
    solve_s: float
    method: str = "heading_value_iteration"


@dataclass(frozen=True)
class HeadingPath:
    """A walk over (cell, heading) states: cells (n, 2), headings (n,), actions (n − 1,)."""

    cells: np.ndarray
    headings: np.ndarray
    actions: np.ndarray
    reached: bool
    reason: str


def turn_table(
    base: GridMDP,
    vehicle: Vehicle,
    steps: int,
    turn_cost_per_rad: float | None = None,
    n_horizontal: int | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """(allowed, turn_costs), each (8, A), of the first ``n_horizontal`` actions of ``base`` (default
    all: legs toward direction a mod 8) under a limit of ``steps`` 45° steps (module doc); the actions
    after them are not legs (a level change): not allowed here, cost 0."""
    if turn_cost_per_rad is not None and not (math.isfinite(turn_cost_per_rad) and turn_cost_per_rad >= 0):
        raise InvalidParameterError(f"turn_cost_per_rad must be a non-negative number, got {turn_cost_per_rad}")
    n_actions = base.n_actions
    legs = n_actions if n_horizontal is None else int(n_horizontal)
    direction = np.arange(legs) % N_DIRECTIONS
    turn = np.abs((direction[None, :] - np.arange(N_DIRECTIONS)[:, None] + 4) % N_DIRECTIONS - 4)  # (8, legs) steps
    allowed = np.zeros((N_DIRECTIONS, n_actions), bool)
    costs = np.zeros((N_DIRECTIONS, n_actions))
    allowed[:, :legs] = turn <= steps
    turn_rad = turn * (math.pi / 4)
    if turn_cost_per_rad is not None:
        costs[:, :legs] = turn_cost_per_rad * turn_rad
    elif base.objective == "energy":
        speeds = base.action_speeds_mps
        for h in range(N_DIRECTIONS):
            for a in range(legs):
                costs[h, a] = turn_energy_wh(vehicle, float(speeds[a]), float(turn_rad[h, a]))
    return allowed, costs


def build_heading_mdp(
    base: GridMDP,
    vehicle: Vehicle,
    cell_size_m: float,
    *,
    max_turn_deg: float | None = 90.0,
    turn_cost_per_rad: float | None = None,
) -> HeadingMDP:
    """Add the heading to ``base`` (a time or energy MDP): turn limit and turn cost (module doc)."""
    check_heading_objective(base)
    steps = max_turn_steps(cell_size_m, vehicle.min_turn_radius_m, max_turn_deg)
    allowed, costs = turn_table(base, vehicle, steps, turn_cost_per_rad)
    return HeadingMDP(base=base, allowed=allowed, turn_costs=costs, max_turn_steps=steps)


def check_heading_objective(base: GridMDP) -> None:
    """Raise unless ``base`` is a time or energy MDP (the objectives a heading state is built on)."""
    if base.objective not in ("time", "energy"):
        raise InvalidParameterError(f"heading in the state needs a time or energy MDP, got {base.objective!r}")


def heading_state_index(mdp: HeadingMDP, row, heading, col):
    """Flat index of (row, heading, col) states in a C-ordered (rows, 8, cols) array."""
    return (np.asarray(row) * N_DIRECTIONS + np.asarray(heading)) * mdp.base.shape[1] + np.asarray(col)


def _arrival_cells(base) -> list[tuple[int, int]]:
    """The (row, col) of every arrival cell of the 2-D MDP ``base`` (its goal's among them)."""
    return [(int(r), int(c)) for r, c in np.argwhere(base.arrival)]


def heading_reachable(mdp: HeadingMDP, goal_cells=None, extra_edges=None) -> np.ndarray:
    """(rows, 8, cols) bool: states from which an allowed action sequence can reach the goal.

    ``goal_cells``: the cells reached in every heading (default: the base MDP's arrival cells); ``extra_edges``:
    (from, to) flat state indices (:func:`heading_state_index`) of moves other than legs.
    """
    base = mdp.base
    rows, n_actions, _, cols = base.transitions.shape
    enter = (base.transitions > 0) & np.isfinite(base.rewards)[:, :, None, :]  # (rows, A, k, cols)
    can = np.einsum("ha,rakc->rhkc", mdp.allowed.astype(np.int64), enter.astype(np.int64)) > 0
    r_idx, h_idx, c_idx = np.meshgrid(np.arange(rows), np.arange(N_DIRECTIONS), np.arange(cols), indexing="ij")
    src, dst = [], []
    for k in range(N_DIRECTIONS):
        nr, nc = r_idx + NEIGHBOUR_OFFSETS[k, 0], c_idx + NEIGHBOUR_OFFSETS[k, 1]
        inside = (nr >= 0) & (nr < rows) & (nc >= 0) & (nc < cols)
        ok = can[:, :, k, :] & inside & ~base.blocked[:, None, :]
        ok[inside] &= ~base.blocked[nr[inside], nc[inside]]
        src.append(heading_state_index(mdp, nr, k, nc)[ok])  # reversed edges
        dst.append(heading_state_index(mdp, r_idx, h_idx, c_idx)[ok])
    if extra_edges is not None:
        src.append(np.asarray(extra_edges[1], np.int64))
        dst.append(np.asarray(extra_edges[0], np.int64))
    n = rows * N_DIRECTIONS * cols
    s, d = np.concatenate(src), np.concatenate(dst)
    goals = _arrival_cells(base) if goal_cells is None else list(goal_cells)
    goal_states = [int(heading_state_index(mdp, r, h, c)) for r, c in goals for h in range(N_DIRECTIONS)]
    # a virtual root joined to every goal heading
    graph = sp.csr_matrix(
        (
            np.ones(s.size + len(goal_states)),
            (np.concatenate([s, np.full(len(goal_states), n)]), np.concatenate([d, goal_states])),
        ),
        shape=(n + 1, n + 1),
    )
    order = breadth_first_order(graph, n, directed=True, return_predecessors=False)
    mask = np.zeros(n + 1, bool)
    mask[order] = True
    return mask[:n].reshape(rows, N_DIRECTIONS, cols)


def _neighbour_values(values: np.ndarray, fail_value: float) -> np.ndarray:
    """W[r, k, c] = V[r + dr_k, k, c + dc_k]: the value of entering neighbour k with heading k."""
    rows, _, cols = values.shape
    pad = np.full((rows + 2, N_DIRECTIONS, cols + 2), fail_value)
    pad[1:-1, :, 1:-1] = values
    out = np.empty((rows, N_DIRECTIONS, cols))
    for k in range(N_DIRECTIONS):
        dr, dc = NEIGHBOUR_OFFSETS[k]
        out[:, k, :] = pad[1 + dr : 1 + dr + rows, k, 1 + dc : 1 + dc + cols]
    return out


def heading_q_values(mdp: HeadingMDP, values: np.ndarray) -> np.ndarray:
    """Q[r, h, a, c] for every state and action; −inf where the action is not allowed or available."""
    base = mdp.base
    neighbour = _neighbour_values(values, base.fail_value)
    expected = np.einsum("rakc,rkc->rac", base.transitions.astype(np.float64), neighbour)
    q_cell = base.rewards + base.discount * expected  # (rows, A, cols); −inf stays −inf
    costs = mdp.turn_costs if mdp.turn_costs.ndim == 3 else mdp.turn_costs[None]
    q = q_cell[:, None, :, :] - costs[:, :, :, None]
    return np.where(mdp.allowed[None, :, :, None], q, -np.inf)


def heading_value_iteration(mdp: HeadingMDP, *, tolerance: float = 1e-6, max_iter: int = 10_000) -> HeadingSolution:
    """Synchronous value iteration over (cell, heading) states.

    Raises:
        UnreachableGoalError: no state but the goal's can reach the goal.
    """
    return iterate_heading_values(
        mdp, lambda values: heading_q_values(mdp, values), heading_reachable(mdp), _arrival_cells(mdp.base),
        tolerance=tolerance, max_iter=max_iter,
    )


def iterate_heading_values(
    mdp: HeadingMDP, q_values, reach: np.ndarray, goal_cells, *, tolerance: float, max_iter: int,
    method: str = "heading_value_iteration",
) -> HeadingSolution:
    """Synchronous value iteration over (rows, 8, cols) states from zero (above the optimum of a cost).

    ``q_values(values)`` gives Q (rows, 8, A, cols); ``reach`` the states that can reach the goal
    (the others, and obstacles, hold the fail value); ``goal_cells`` the cells worth the goal value
    in every heading.
    """
    if not (np.isfinite(tolerance) and tolerance > 0):
        raise InvalidParameterError(f"tolerance must be a positive number, got {tolerance}")
    if int(max_iter) != max_iter or max_iter < 1:
        raise InvalidParameterError(f"max_iter must be a positive integer, got {max_iter}")
    base = mdp.base
    blocked = np.broadcast_to(base.blocked[:, None, :], mdp.shape)
    fixed = blocked.copy()
    for r, c in goal_cells:
        fixed[r, :, c] = True
    live = reach & ~fixed
    if not live.any():
        raise UnreachableGoalError(
            f"no (cell, heading) state can reach the goal {list(base.goal)} within the turn limit"
        )
    values = np.zeros(mdp.shape)
    values[~reach | blocked] = base.fail_value
    for r, c in goal_cells:
        values[r, :, c] = base.goal_value
    start = time.perf_counter()
    residual, iterations = np.inf, 0
    while iterations < max_iter:
        best = q_values(values).max(axis=2)
        new = np.where(live, best, values)
        residual = float(np.max(np.abs(new - values)))
        values = new
        iterations += 1
        if residual <= tolerance:
            break
    policy = np.where(live, np.argmax(q_values(values), axis=2), -1).astype(np.int64)
    return HeadingSolution(
        values=values,
        policy=policy,
        iterations=iterations,
        residual=residual,
        converged=bool(residual <= tolerance),
        solve_s=time.perf_counter() - start,
        method=method,
    )


def heading_most_likely_path(
    mdp: HeadingMDP, solution: HeadingSolution, start, start_heading: int | None = None
) -> HeadingPath:
    """Follow the policy from (start, heading), each step to the most probable neighbour.

    ``start_heading`` None starts with the best heading at the start cell (free initial heading).
    """
    start = mdp.base.check_cell("start", start)
    return walk_heading_policy(mdp, solution, start, start_heading, _arrival_cells(mdp.base))


def walk_heading_policy(
    mdp: HeadingMDP, solution: HeadingSolution, start: tuple[int, int], start_heading: int | None, goal_cells,
    other_move=None,
) -> HeadingPath:
    """The walk of :func:`heading_most_likely_path` from ``start`` until it enters one of ``goal_cells``.

    ``other_move(cell, heading, action)`` gives the next cell of an action that is not a leg (the
    heading kept), or None where there is none; without it every action is a leg.
    """
    base = mdp.base
    if start_heading is None:
        start_heading = int(np.argmax(solution.values[start[0], :, start[1]]))
    if not (0 <= int(start_heading) < N_DIRECTIONS):
        raise InvalidParameterError(f"start_heading must be a direction index 0..7, got {start_heading}")
    rows, cols = base.shape
    goals = {tuple(int(x) for x in g) for g in goal_cells}
    cell, heading = start, int(start_heading)
    cells, headings, actions = [cell], [heading], []
    seen = {(cell, heading)}
    reason = "goal" if cell in goals else ""
    while not reason:
        a = int(solution.policy[cell[0], heading, cell[1]])
        if a < 0:
            reason = "no available action"
            break
        actions.append(a)
        k = heading
        nxt = None if other_move is None else other_move(cell, heading, a)
        if nxt is None:
            if not np.any(base.transitions[cell[0], a, :, cell[1]]):
                reason = "no available action"
                break
            k = int(np.argmax(base.transitions[cell[0], a, :, cell[1]]))
            nxt = (cell[0] + int(NEIGHBOUR_OFFSETS[k, 0]), cell[1] + int(NEIGHBOUR_OFFSETS[k, 1]))
        if not (0 <= nxt[0] < rows and 0 <= nxt[1] < cols):
            reason = "left the grid"
            break
        if base.blocked[nxt]:
            reason = "entered an obstacle"
            break
        if (nxt, k) in seen:
            reason = "policy cycles"
            break
        cell, heading = nxt, k
        cells.append(cell)
        headings.append(heading)
        seen.add((cell, heading))
        if cell in goals:
            reason = "goal"
    return HeadingPath(
        cells=np.array(cells, dtype=np.int64).reshape(-1, 2),
        headings=np.array(headings, dtype=np.int64),
        actions=np.array(actions, dtype=np.int64),
        reached=reason == "goal",
        reason=reason,
    )
