"""The grid MDP in stencil form.

Every state is a grid cell and every transition goes to one of the cell's 8 neighbours, so the
transition model is a dense array ``transitions[row, action, k, col]`` — the probability that
action ``a`` taken in cell ``[row, col]`` enters neighbour ``k`` (numbered like the actions,
N..NW).  The column axis is contiguous, which is what the solver's sweep reads.  No S×S matrix is
ever built for solving; :func:`to_sparse` gives the generic (A·S) × S form for other toolkits.

Terminal states and the edge rule:
    * the goal cell is absorbing and worth ``goal_value`` (the goal reward), and so is every
      other *arrival* cell: those within a mission's arrival radius of the goal point, as a
      ground station accepts a waypoint once within its acceptance radius;
    * mass that would enter a neighbour off the grid, or an obstacle cell, *leaves the domain*:
      the flight ends there as a failure worth ``fail_value``.  Paths that do this are reported
      as not reaching the goal, never silently clipped to the grid.
    * an action with reward ``-inf`` is not available in that cell (the time and energy
      objectives use this for moves the aircraft cannot make against the wind).

The solver maximises value; cost objectives (time, energy) store rewards as negative costs.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from windpath.angles import N_DIRECTIONS, NEIGHBOUR_OFFSETS
from windpath.errors import InvalidParameterError

__all__ = ["GridMDP", "arrival_mask", "remember_reachable", "to_sparse", "neighbour_cell"]


def _check_cell(name: str, cell, shape) -> tuple[int, int]:
    try:
        row, col = (int(c) for c in cell)
    except (TypeError, ValueError):
        raise InvalidParameterError(f"{name} must be a (row, col) pair, got {cell!r}") from None
    rows, cols = shape
    if not (0 <= row < rows and 0 <= col < cols):
        raise InvalidParameterError(
            f"{name} [row, col] = [{row}, {col}] is outside the {rows} x {cols} grid "
            f"(rows 0..{rows - 1}, cols 0..{cols - 1})"
        )
    return row, col


@dataclass(frozen=True)
class GridMDP:
    """A Markov decision process on a grid, stored as a stencil.

    Attributes:
        transitions: (rows, A, 8, cols) float32, P(enter neighbour k | cell, action a);
            sums to 1 over k for every available action.
        rewards: (rows, A, cols) float32 or float64 (other dtypes are converted to float64),
            expected immediate reward of action a in the cell; ``-inf`` marks an action that is
            not available there.  The cost objectives store float32, the masses' precision
            (7 digits, finer than any forecast; the solvers sum in float64), which saves 512 MB
            on a 4096² grid; level stacks keep float64, as their level-change rewards carry
            values that an iteration refines to the solver's tolerance.
        discount: γ in (0, 1]; γ = 1 only for cost objectives where every policy that matters
            reaches a terminal state.
        goal: (row, col) of the absorbing goal cell (the cell of the goal point).
        goal_value: value of being at the goal (the terminal reward).
        fail_value: value of leaving the grid or entering an obstacle.
        blocked: (rows, cols) bool, obstacle cells (no-fly zones, land for an AUV).
        objective: name of the objective that built it ("paper", "time", "energy").
        action_speeds_mps: the airspeed flown by each action, shape (A,) — for reports.
        value_floor: no cell's value falls below this: −inf (the paper's MDP: no option but to fly
            on), or the fail value for a cost objective — a plan is never worth less than giving up.
            Without it, a cell whose only way out is a transition of tiny probability (a glider
            against a current that outruns it) has an expected cost of 10¹¹ s or more, which
            value iteration approaches by ever-smaller steps and no stopping rule reaches.
        arrival: (rows, cols) bool, the absorbing cells worth ``goal_value``: the goal cell and,
            with an arrival radius, the other free cells whose centres lie within it (default:
            the goal cell alone).
    """

    transitions: np.ndarray
    rewards: np.ndarray
    discount: float
    goal: tuple[int, int]
    goal_value: float
    fail_value: float
    blocked: np.ndarray = field(default=None)  # type: ignore[assignment]
    objective: str = "paper"
    action_speeds_mps: np.ndarray = field(default=None)  # type: ignore[assignment]
    value_floor: float = -np.inf
    arrival: np.ndarray = field(default=None)  # type: ignore[assignment]
    #: (rows, cols) bool cells that reach an arrival cell, when the builder found them on the way
    #: (:func:`remember_reachable`); not an init field, so ``dataclasses.replace`` (new rewards or
    #: transitions) drops it and :func:`~windpath.mdp.reachability.reachable_mask` searches afresh
    reachable_cells: np.ndarray | None = field(default=None, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        t = self.transitions
        if t.ndim != 4 or t.shape[2] != N_DIRECTIONS or t.dtype != np.float32:
            raise InvalidParameterError(
                f"transitions must be float32 of shape (rows, A, 8, cols), got {t.dtype} {t.shape}"
            )
        rows, n_actions, _, cols = t.shape
        rewards = np.asarray(self.rewards)
        if rewards.dtype not in (np.float32, np.float64):
            rewards = rewards.astype(np.float64)
        if rewards.shape != (rows, n_actions, cols):
            raise InvalidParameterError(
                f"rewards must have shape {(rows, n_actions, cols)}, got {rewards.shape}"
            )
        object.__setattr__(self, "rewards", rewards)
        if not (0.0 < self.discount <= 1.0):
            raise InvalidParameterError(f"discount gamma must be in (0, 1], got {self.discount}")
        object.__setattr__(self, "goal", _check_cell("goal", self.goal, (rows, cols)))
        blocked = np.zeros((rows, cols), bool) if self.blocked is None else np.asarray(self.blocked, bool)
        if blocked.shape != (rows, cols):
            raise InvalidParameterError(f"blocked must have shape {(rows, cols)}, got {blocked.shape}")
        if blocked[self.goal]:
            raise InvalidParameterError(f"the goal {list(self.goal)} lies in an obstacle cell")
        object.__setattr__(self, "blocked", blocked)
        if self.arrival is None:
            arrival = arrival_mask((rows, cols), self.goal)
        else:
            arrival = np.asarray(self.arrival, bool)
            if arrival.shape != (rows, cols):
                raise InvalidParameterError(f"arrival must have shape {(rows, cols)}, got {arrival.shape}")
            if not arrival[self.goal]:
                raise InvalidParameterError(f"the arrival cells must include the goal cell {list(self.goal)}")
            if np.any(arrival & blocked):
                raise InvalidParameterError("no arrival cell may lie in an obstacle cell")
        object.__setattr__(self, "arrival", arrival)
        speeds = (
            np.full(n_actions, np.nan) if self.action_speeds_mps is None else np.asarray(self.action_speeds_mps, float)
        )
        object.__setattr__(self, "action_speeds_mps", speeds)
        for name in ("goal_value", "fail_value"):
            if not np.isfinite(getattr(self, name)):
                raise InvalidParameterError(f"{name} must be finite")
        if not (self.value_floor == -np.inf or self.value_floor <= self.fail_value):
            raise InvalidParameterError("value_floor must be -inf or at most the fail value")

    @property
    def shape(self) -> tuple[int, int]:
        return self.transitions.shape[0], self.transitions.shape[3]

    @property
    def n_actions(self) -> int:
        return self.transitions.shape[1]

    @property
    def n_states(self) -> int:
        rows, cols = self.shape
        return rows * cols

    @property
    def heading_of_action(self) -> np.ndarray:
        """Compass direction index (0..7) of each action; actions repeat the 8 headings per speed."""
        return np.arange(self.n_actions) % N_DIRECTIONS

    def check_cell(self, name: str, cell) -> tuple[int, int]:
        """Validate a (row, col) against this grid and its obstacles."""
        row, col = _check_cell(name, cell, self.shape)
        if self.blocked[row, col]:
            raise InvalidParameterError(f"{name} [row, col] = [{row}, {col}] lies in an obstacle cell")
        return row, col

    def terminal_mask(self) -> np.ndarray:
        """(rows, cols) bool: cells whose value is fixed (arrival cells and obstacles)."""
        return self.blocked | self.arrival

    def arrived(self, cell) -> bool:
        """True when ``cell`` (row, col) is one of the arrival cells."""
        return bool(self.arrival[int(cell[0]), int(cell[1])])


def remember_reachable(mdp: GridMDP, reachable: np.ndarray) -> GridMDP:
    """``mdp`` holding ``reachable`` ((rows, cols) bool, arrival cells included) as the cells that
    reach an arrival cell: the builder's own search, which the plan's start check then reuses."""
    reachable = np.asarray(reachable, bool)
    if reachable.shape != mdp.shape or not np.all(reachable[mdp.arrival]):
        raise InvalidParameterError("reachable must be a (rows, cols) mask that holds every arrival cell")
    reachable.flags.writeable = False
    object.__setattr__(mdp, "reachable_cells", reachable)
    return mdp


def arrival_mask(shape, goal, arrival=None, blocked=None) -> np.ndarray:
    """(rows, cols) bool arrival cells: ``arrival`` (cells that count as arriving) with the goal
    cell always among them and obstacle cells never; just the goal cell when ``arrival`` is None."""
    mask = np.zeros(shape, bool) if arrival is None else np.array(arrival, bool)
    if mask.shape != tuple(shape):
        raise InvalidParameterError(f"arrival must have shape {tuple(shape)}, got {mask.shape}")
    if blocked is not None:
        mask &= ~np.asarray(blocked, bool)
    mask[int(goal[0]), int(goal[1])] = True
    return mask


def neighbour_cell(cell, k: int) -> tuple[int, int]:
    """The (row, col) of neighbour k of ``cell`` (may lie off the grid)."""
    d_row, d_col = NEIGHBOUR_OFFSETS[k]
    return int(cell[0] + d_row), int(cell[1] + d_col)


def to_sparse(mdp: GridMDP) -> tuple[sp.csr_matrix, np.ndarray]:
    """The MDP in the generic form other toolkits read: (P, R).

    P is the (A·S) × S CSR matrix with row ``a·S + s`` for state ``s = row·cols + col``; R is
    (A, S).  To keep P square and stochastic without extra states, every terminal value is folded
    into the reward of the transitions that reach it, and the goal becomes an absorbing state of
    value 0:

        R[a, s] = r(s, a) + γ·(Σ_{k→arrival} P_k·goal_value + Σ_{k→off grid or obstacle} P_k·fail_value)

    and the mass of those transitions is redirected to the goal state.  Obstacle and arrival cells
    self-loop with reward 0; an unavailable action self-loops with reward ``fail_value·(1−γ)``…
    scaled so that taking it forever is worth exactly ``fail_value``.  Value iteration on (P, R)
    then gives windpath's values on every cell that is neither an arrival cell nor an obstacle.
    """
    rows, n_actions, _, cols = mdp.transitions.shape
    n_states = rows * cols
    goal_state = mdp.goal[0] * cols + mdp.goal[1]
    terminal = mdp.terminal_mask().ravel()
    row_idx, col_idx = np.meshgrid(np.arange(rows), np.arange(cols), indexing="ij")
    state = (row_idx * cols + col_idx).ravel()

    rewards = np.zeros((n_actions, n_states))
    p_rows, p_cols, p_vals = [], [], []
    for a in range(n_actions):
        r_a = mdp.rewards[:, a, :].ravel().copy()
        available = np.isfinite(r_a)
        extra = np.zeros(n_states)
        for k in range(N_DIRECTIONS):
            d_row, d_col = NEIGHBOUR_OFFSETS[k]
            nr, nc = (row_idx + d_row).ravel(), (col_idx + d_col).ravel()
            mass = mdp.transitions[:, a, k, :].ravel().astype(np.float64)
            inside = (nr >= 0) & (nr < rows) & (nc >= 0) & (nc < cols)
            target = np.where(inside, nr * cols + nc, goal_state)
            target_blocked = np.ones(n_states, bool)
            target_blocked[inside] = mdp.blocked[nr[inside], nc[inside]]
            to_goal = np.zeros(n_states, bool)
            to_goal[inside] = mdp.arrival[nr[inside], nc[inside]]
            target = np.where(to_goal, goal_state, target)
            extra += np.where(to_goal, mass * mdp.goal_value, 0.0)
            extra += np.where(target_blocked, mass * mdp.fail_value, 0.0)
            target = np.where(target_blocked, goal_state, target)
            keep = available & ~terminal & (mass > 0)
            p_rows.append(a * n_states + state[keep])
            p_cols.append(target[keep])
            p_vals.append(mass[keep])
        reward = np.where(available, r_a + mdp.discount * extra, mdp.fail_value * (1.0 - mdp.discount))
        # unavailable actions and terminal cells self-loop
        loop = ~available | terminal
        reward[terminal] = 0.0
        p_rows.append(a * n_states + state[loop])
        p_cols.append(state[loop])
        p_vals.append(np.ones(int(loop.sum())))
        rewards[a] = reward
    matrix = sp.csr_matrix(
        (np.concatenate(p_vals), (np.concatenate(p_rows), np.concatenate(p_cols))),
        shape=(n_actions * n_states, n_states),
    )
    matrix.sum_duplicates()
    # re-normalise float32 rounding so each row is a probability distribution to float64 precision
    row_sums = np.asarray(matrix.sum(axis=1)).ravel()
    matrix = sp.diags(1.0 / row_sums) @ matrix
    return matrix.tocsr(), rewards
