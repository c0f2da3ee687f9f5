"""numba kernels of the Bellman update over the stencil.

Values live in a padded array ``vpad`` of shape (rows + 2, cols + 2): the border holds the fail
value, so a neighbour off the grid needs no branch.  Every kernel reads each transition mass
(float32, laid out (row, action, neighbour, col), column contiguous) once, never builds a Q array,
accumulates in float64 and takes the max over actions on the fly.

The eight neighbour terms of one action are summed in one expression over the column, so the
inner loop streams eight contiguous float32 rows against three rows of values that stay in L1; the
max over actions is a branch-free select, so the loop vectorises.  A sweep is then limited by the
memory bandwidth needed to read the masses (see ``docs/performance.md``).

The fast-math flags allow reassociation and fused multiply-adds only: ``-inf`` rewards (an action
not available) must keep their meaning, so "no infinities / no NaNs" is not assumed.
"""

from __future__ import annotations

import functools

import numpy as np
from numba import njit, prange

from windpath.angles import NEIGHBOUR_OFFSETS

_D_ROW = NEIGHBOUR_OFFSETS[:, 0].copy()
_D_COL = NEIGHBOUR_OFFSETS[:, 1].copy()
#: reassociation and contraction (FMA) only; inf stays inf
FASTMATH = {"reassoc", "contract", "nsz", "arcp"}

# Neighbour k of cell [r, c] in the padded frame is vpad[r + 1 + dr_k, c + 1 + dc_k].  The
# kernels spell the 8 terms out (N, NE, E, SE, S, SW, W, NW) against the rows above (vN), at (vC)
# and below (vS); this is checked against NEIGHBOUR_OFFSETS here, once, at import.
assert NEIGHBOUR_OFFSETS.tolist() == [[1, 0], [1, 1], [0, 1], [-1, 1], [-1, 0], [-1, -1], [0, -1], [1, -1]]


@njit(inline="always", fastmath=FASTMATH)
def _expected_next(t, vN, vC, vS, c):
    """Σ_k P_k V(neighbour k) for padded column c + 1 (t is one (8, cols) action slice)."""
    return (
        t[0, c] * vN[c + 1]
        + t[1, c] * vN[c + 2]
        + t[2, c] * vC[c + 2]
        + t[3, c] * vS[c + 2]
        + t[4, c] * vS[c + 1]
        + t[5, c] * vS[c]
        + t[6, c] * vC[c]
        + t[7, c] * vN[c]
    )


@njit(inline="always", fastmath=FASTMATH)
def _without_west(t, vN, vC, vS, tc, vc):
    """:func:`_expected_next` less the west term (k = 6), masses at column tc, values framed at vc."""
    return (
        t[0, tc] * vN[vc + 1]
        + t[1, tc] * vN[vc + 2]
        + t[2, tc] * vC[vc + 2]
        + t[3, tc] * vS[vc + 2]
        + t[4, tc] * vS[vc + 1]
        + t[5, tc] * vS[vc]
        + t[7, tc] * vN[vc]
    )


@njit(inline="always", fastmath=FASTMATH)
def _without_east(t, vN, vC, vS, tc, vc):
    """:func:`_expected_next` less the east term (k = 2), masses at column tc, values framed at vc."""
    return (
        t[0, tc] * vN[vc + 1]
        + t[1, tc] * vN[vc + 2]
        + t[3, tc] * vS[vc + 2]
        + t[4, tc] * vS[vc + 1]
        + t[5, tc] * vS[vc]
        + t[6, tc] * vC[vc]
        + t[7, tc] * vN[vc]
    )


@njit(inline="always", fastmath=FASTMATH)
def _row_best(r, transitions, rewards, vpad, discount, best, best_a):
    """The largest Q of each cell of row r into ``best`` (cols,) and its action into ``best_a`` (−1: none)."""
    _, n_actions, _, cols = transitions.shape
    vN = vpad[r + 2]
    vC = vpad[r + 1]
    vS = vpad[r]
    for c in range(cols):
        best[c] = -np.inf
        best_a[c] = -1
    for a in range(n_actions):
        t = transitions[r, a]
        rw = rewards[r, a]
        for c in range(cols):
            q = rw[c] + discount * _expected_next(t, vN, vC, vS, c)
            better = q > best[c]
            best[c] = q if better else best[c]
            best_a[c] = a if better else best_a[c]


@njit(inline="always", fastmath=FASTMATH)
def _row_terms(out, rw, t, vN, vC, vS, discount, col_step, c0, c1):
    """out[c] = rw[c] + γ · (the seven neighbour terms that this row's in-place updates do not
    touch) for columns c0..c1−1, one action's masses ``t`` (8, cols): all but the west term when
    the sweep runs east (``col_step`` > 0), all but the east term when it runs west."""
    if col_step > 0:
        for c in range(c0, c1):
            out[c] = rw[c] + discount * _without_west(t, vN, vC, vS, c, c)
    else:
        for c in range(c0, c1):
            out[c] = rw[c] + discount * _without_east(t, vN, vC, vS, c, c)


@njit(inline="always", fastmath=FASTMATH)
def _policy_pass(partial, t_prev, vC, held, discount, fail_value, floor, col_step, residual):
    """The sequential pass of a one-action sweep over a row: each value is ``partial`` plus the
    term of the neighbour just updated (mass ``t_prev``); held cells keep theirs.  Returns the
    larger of ``residual`` and the row's max |ΔV|."""
    cols = partial.shape[0]
    for j in range(cols):
        c = j if col_step > 0 else cols - 1 - j
        old = vC[c + 1]
        new = partial[c] + discount * t_prev[c] * vC[c + 1 - col_step]
        new = fail_value if new == -np.inf else (new if new > floor else floor)
        new = old if held[c] else new
        vC[c + 1] = new
        change = abs(new - old)
        residual = change if change > residual else residual
    return residual


@njit(inline="always", fastmath=FASTMATH)
def _bellman_row(r, transitions, rewards, vpad, discount, fixed, fail_value, floor, vpad_out, policy):
    """Update row r into vpad_out and policy; returns the row's max |ΔV|."""
    cols = transitions.shape[3]
    best = np.empty(cols)
    best_a = np.empty(cols, np.int64)
    _row_best(r, transitions, rewards, vpad, discount, best, best_a)
    vC = vpad[r + 1]
    res = 0.0
    for c in range(cols):
        old = vC[c + 1]
        if fixed[r, c]:
            new = old
            policy[r, c] = -1
        elif best_a[c] < 0:  # no action available: the flight cannot continue from here
            new = fail_value
            policy[r, c] = -1
        else:
            new = best[c] if best[c] > floor else floor  # never worth less than giving up
            policy[r, c] = best_a[c]
        vpad_out[r + 1, c + 1] = new
        res = max(res, abs(new - old))
    return res


#: below this many cells a sweep runs on one thread: starting threads would cost more than it saves
PARALLEL_MIN_CELLS = 128 * 128


@njit(parallel=True, cache=True, fastmath=FASTMATH)
def _bellman_sweep_parallel(transitions, rewards, vpad, discount, fixed, fail_value, floor, vpad_out, policy):
    rows = transitions.shape[0]
    row_residual = np.zeros(rows)
    for r in prange(rows):
        row_residual[r] = _bellman_row(r, transitions, rewards, vpad, discount, fixed, fail_value, floor, vpad_out, policy)
    return row_residual.max()


@njit(cache=True, fastmath=FASTMATH)
def _bellman_sweep_serial(transitions, rewards, vpad, discount, fixed, fail_value, floor, vpad_out, policy):
    residual = 0.0
    for r in range(transitions.shape[0]):
        residual = max(
            residual, _bellman_row(r, transitions, rewards, vpad, discount, fixed, fail_value, floor, vpad_out, policy)
        )
    return residual


def bellman_sweep(transitions, rewards, vpad, discount, fixed, fail_value, vpad_out, policy, floor=-np.inf):
    """One Jacobi sweep: vpad_out ← max_a [r + γ Σ_k P_k V(neighbour k)]; returns max |ΔV|.

    transitions (rows, A, 8, cols) float32; rewards (rows, A, cols) float32 or float64; vpad, vpad_out
    (rows+2, cols+2) float64; fixed (rows, cols) bool — cells whose value is held (goal,
    obstacles); policy (rows, cols) int64 is written.  Rows are independent and run in parallel
    (on one thread for small grids), so the result does not depend on the number of threads.
    ``floor``: no value falls below it (:attr:`windpath.mdp.grid.GridMDP.value_floor`).
    """
    rows, _, _, cols = transitions.shape
    kernel = _bellman_sweep_parallel if rows * cols >= PARALLEL_MIN_CELLS else _bellman_sweep_serial
    return kernel(transitions, rewards, vpad, discount, fixed, fail_value, float(floor), vpad_out, policy)


@njit(parallel=True, cache=True, fastmath=FASTMATH)
def _greedy_policy_parallel(transitions, rewards, vpad, discount, fixed, policy):
    rows, _, _, cols = transitions.shape
    for r in prange(rows):
        best = np.empty(cols)
        best_a = np.empty(cols, np.int64)
        _row_best(r, transitions, rewards, vpad, discount, best, best_a)
        for c in range(cols):
            policy[r, c] = -1 if fixed[r, c] else best_a[c]


@njit(cache=True, fastmath=FASTMATH)
def _greedy_policy_serial(transitions, rewards, vpad, discount, fixed, policy):
    rows, _, _, cols = transitions.shape
    best = np.empty(cols)
    best_a = np.empty(cols, np.int64)
    for r in range(rows):
        _row_best(r, transitions, rewards, vpad, discount, best, best_a)
        for c in range(cols):
            policy[r, c] = -1 if fixed[r, c] else best_a[c]


def greedy_policy(transitions, rewards, vpad, discount, fixed, policy) -> None:
    """The policy of :func:`bellman_sweep` for the values ``vpad`` into ``policy`` (rows, cols) int64,
    without the sweep's second frame of values: the Q maximiser of each cell (first on ties), −1
    where the cell is fixed or has no action."""
    rows, _, _, cols = transitions.shape
    kernel = _greedy_policy_parallel if rows * cols >= PARALLEL_MIN_CELLS else _greedy_policy_serial
    kernel(transitions, rewards, vpad, discount, fixed, policy)


#: rows of the grid are split into this many blocks for the in-place sweeps (on grids of at least
#: PARALLEL_MIN_CELLS cells): a fixed count, so the answer does not depend on the threads
SWEEP_BLOCKS = 2


def sweep_blocks(rows: int, cols: int) -> np.ndarray:
    """Row bounds (n_blocks + 1,) int64 of the blocks an in-place sweep updates side by side."""
    return np.array(_sweep_bounds(rows, cols), np.int64)


@functools.lru_cache(maxsize=64)
def _sweep_bounds(rows: int, cols: int) -> tuple[int, ...]:
    # remembered: a policy iteration on a small grid runs thousands of sweeps of a few µs each,
    # and linspace cost as much as a sweep
    n_blocks = SWEEP_BLOCKS if rows * cols >= PARALLEL_MIN_CELLS and rows >= 2 * SWEEP_BLOCKS else 1
    return tuple(int(b) for b in np.linspace(0, rows, n_blocks + 1).round())


@njit(cache=True, fastmath=FASTMATH)
def _block_edges(v, bounds):
    """Copies of the padded value rows just south and just north of each block, before a sweep."""
    n_blocks = bounds.size - 1
    south = np.empty((n_blocks, v.shape[1]))
    north = np.empty((n_blocks, v.shape[1]))
    for b in range(n_blocks):
        south[b] = v[bounds[b]]
        north[b] = v[bounds[b + 1] + 1]
    return south, north


@njit(inline="always")
def _block_row(v, i, lo, hi, row_step, south, north):
    """The ``i``-th row r of block lo..hi−1 in the sweep's order, and its padded value rows north,
    centre and south (those beyond the block from the copies ``south``, ``north``)."""
    r = lo + i if row_step > 0 else hi - 1 - i
    vN = north if r == hi - 1 else v[r + 2]
    vS = south if r == lo else v[r]
    return r, vN, v[r + 1], vS


@njit(inline="always", fastmath=FASTMATH)
def _gauss_seidel_block(transitions, rewards, v, discount, fixed, fail_value, floor, row_step, col_step, policy,
                        gather, p_out, r_out, lo, hi, south, north):
    """Rows lo..hi−1 of :func:`gauss_seidel_sweep`; the rows beyond the block are read from the
    copies ``south``, ``north`` taken before the sweep.  Returns the block's max |ΔV|."""
    _, n_actions, n_nb, cols = transitions.shape
    partial = np.empty((n_actions, cols))
    # neighbour index of the cell updated just before, in the same row: W when going east, E when west
    k_prev = 6 if col_step > 0 else 2
    residual = 0.0
    for i in range(hi - lo):
        r, vN, vC, vS = _block_row(v, i, lo, hi, row_step, south, north)
        # the seven terms that do not depend on this row's updates, for the whole row (vectorised)
        for a in range(n_actions):
            _row_terms(partial[a], rewards[r, a], transitions[r, a], vN, vC, vS, discount, col_step, 0, cols)
        # the sequential pass adds the term of the neighbour just updated
        for j in range(cols):
            c = j if col_step > 0 else cols - 1 - j
            if fixed[r, c]:
                policy[r, c] = -1
                continue
            old = vC[c + 1]
            prev = vC[c + 1 - col_step]
            best = -np.inf
            best_a = -1
            for a in range(n_actions):
                q = partial[a, c] + discount * transitions[r, a, k_prev, c] * prev
                if q > best:
                    best = q
                    best_a = a
            new = (best if best > floor else floor) if best_a >= 0 else fail_value
            policy[r, c] = best_a
            vC[c + 1] = new
            residual = max(residual, abs(new - old))
            if gather:  # the policy's own stencil, for the evaluation sweeps that follow
                if best_a < 0:
                    for k in range(n_nb):
                        p_out[r, 0, k, c] = 0.0
                    r_out[r, 0, c] = -np.inf
                else:
                    for k in range(n_nb):
                        p_out[r, 0, k, c] = transitions[r, best_a, k, c]
                    r_out[r, 0, c] = rewards[r, best_a, c]
    return residual


@njit(parallel=True, cache=True, fastmath=FASTMATH)
def _gauss_seidel_blocks(transitions, rewards, v, discount, fixed, fail_value, floor, row_step, col_step, policy,
                         gather, p_out, r_out, bounds):
    south, north = _block_edges(v, bounds)
    n_blocks = bounds.size - 1
    residual = np.zeros(n_blocks)
    for b in prange(n_blocks):
        residual[b] = _gauss_seidel_block(
            transitions, rewards, v, discount, fixed, fail_value, floor, row_step, col_step, policy, gather, p_out,
            r_out, bounds[b], bounds[b + 1], south[b], north[b],
        )
    return residual.max()


def gauss_seidel_sweep(transitions, rewards, vpad, discount, fixed, fail_value, row_step, col_step, policy,
                       p_out=None, r_out=None, floor=-np.inf):
    """One in-place (Gauss-Seidel) sweep in the order given by ``row_step``, ``col_step`` = ±1.

    Each cell's update already sees the new values of the cells visited before it in this sweep,
    so a value travels across the whole grid in one sweep when the flow runs along the sweep
    order; alternating the four orders covers every direction (the fast-sweeping idea).  Returns
    max |ΔV|.  The seven neighbour terms that do not depend on this row's updates are computed for
    the whole row first (vectorised); only the term of the neighbour just updated in the same row
    is added in a sequential pass.

    On a large grid the rows form :data:`SWEEP_BLOCKS` blocks (:func:`sweep_blocks`), swept side by
    side on the threads numba has (one after the other on one thread); a block reads its
    neighbours' edge rows as they were before the sweep, so the answer is the same whatever the
    number of threads, and deterministic.

    ``policy`` (rows, cols) int64 receives each update's maximising action (−1 where none or
    fixed).  When ``p_out`` (rows, 1, 8, cols) float32 and ``r_out`` (rows, 1, cols) are given,
    the masses and reward of that action are copied into them on the way (the policy's stencil).
    """
    rows, _, n_nb, cols = transitions.shape
    bounds = sweep_blocks(rows, cols)
    if p_out is None:
        return _gauss_seidel_blocks(transitions, rewards, vpad, discount, fixed, fail_value, float(floor), row_step,
                                    col_step, policy, False, np.empty((1, 1, n_nb, 1), np.float32),
                                    np.empty((1, 1, 1)), bounds)
    return _gauss_seidel_blocks(transitions, rewards, vpad, discount, fixed, fail_value, float(floor), row_step,
                                col_step, policy, True, p_out, r_out, bounds)


@njit(inline="always", fastmath=FASTMATH)
def _evaluation_block(p_policy, r_policy, vpad, discount, fixed, fail_value, floor, row_step, col_step, lo, hi,
                      south, north):
    """Rows lo..hi−1 of :func:`evaluation_sweep` (edge rows beyond the block from ``south``, ``north``)."""
    cols = p_policy.shape[3]
    partial = np.empty(cols)
    k_prev = 6 if col_step > 0 else 2
    residual = 0.0
    for i in range(hi - lo):
        r, vN, vC, vS = _block_row(vpad, i, lo, hi, row_step, south, north)
        t = p_policy[r, 0]
        _row_terms(partial, r_policy[r, 0], t, vN, vC, vS, discount, col_step, 0, cols)
        residual = _policy_pass(partial, t[k_prev], vC, fixed[r], discount, fail_value, floor, col_step, residual)
    return residual


@njit(parallel=True, cache=True, fastmath=FASTMATH)
def _evaluation_blocks(p_policy, r_policy, vpad, discount, fixed, fail_value, floor, row_step, col_step, bounds):
    south, north = _block_edges(vpad, bounds)
    n_blocks = bounds.size - 1
    residual = np.zeros(n_blocks)
    for b in prange(n_blocks):
        residual[b] = _evaluation_block(p_policy, r_policy, vpad, discount, fixed, fail_value, floor, row_step,
                                        col_step, bounds[b], bounds[b + 1], south[b], north[b])
    return residual.max()


def evaluation_sweep(p_policy, r_policy, vpad, discount, fixed, fail_value, row_step, col_step, floor=-np.inf):
    """One in-place sweep of a fixed policy's values, in the order ``row_step``, ``col_step`` = ±1.

    ``p_policy`` (rows, 1, 8, cols) float32 and ``r_policy`` (rows, 1, cols) hold the policy's
    masses and rewards (see :func:`policy_stencil`; reward −inf: no action, the cell fails).
    The same update as :func:`gauss_seidel_sweep` on that one-action stencil (and the same row
    blocks), without its max over actions: each value is the previous one in the row times one
    mass plus a term computed for the whole row beforehand, a chain of one multiply-add per cell
    with no branch.  Returns max |ΔV|.
    """
    bounds = sweep_blocks(p_policy.shape[0], p_policy.shape[3])
    return _evaluation_blocks(p_policy, r_policy, vpad, discount, fixed, fail_value, float(floor), row_step, col_step,
                              bounds)


@njit(inline="always", fastmath=FASTMATH)
def _indexed_block(transitions, rewards, policy, vpad, discount, fixed, fail_value, floor, row_step, col_step, lo, hi,
                   south, north):
    """Rows lo..hi−1 of :func:`indexed_evaluation_sweep` (edge rows beyond the block from ``south``, ``north``)."""
    cols = transitions.shape[3]
    partial = np.empty(cols)
    t_prev = np.empty(cols)
    k_prev = 6 if col_step > 0 else 2
    residual = 0.0
    for i in range(hi - lo):
        r, vN, vC, vS = _block_row(vpad, i, lo, hi, row_step, south, north)
        act = policy[r]
        # a greedy policy keeps one action over long runs of a row: each run is one vectorised
        # loop over contiguous masses, as the gathered sweep's whole row is
        c0 = 0
        while c0 < cols:
            a = act[c0]
            c1 = c0 + 1
            while c1 < cols and act[c1] == a:
                c1 += 1
            if a < 0:  # no action: fixed or failed (the sequential pass tells which)
                for c in range(c0, c1):
                    partial[c] = -np.inf
                    t_prev[c] = 0.0
            else:
                t = transitions[r, a]
                _row_terms(partial, rewards[r, a], t, vN, vC, vS, discount, col_step, c0, c1)
                for c in range(c0, c1):
                    t_prev[c] = t[k_prev, c]
            c0 = c1
        residual = _policy_pass(partial, t_prev, vC, fixed[r], discount, fail_value, floor, col_step, residual)
    return residual


@njit(parallel=True, cache=True, fastmath=FASTMATH)
def _indexed_blocks(transitions, rewards, policy, vpad, discount, fixed, fail_value, floor, row_step, col_step, bounds):
    south, north = _block_edges(vpad, bounds)
    n_blocks = bounds.size - 1
    residual = np.zeros(n_blocks)
    for b in prange(n_blocks):
        residual[b] = _indexed_block(transitions, rewards, policy, vpad, discount, fixed, fail_value, floor, row_step,
                                     col_step, bounds[b], bounds[b + 1], south[b], north[b])
    return residual.max()


def indexed_evaluation_sweep(transitions, rewards, policy, vpad, discount, fixed, fail_value, row_step, col_step,
                             floor=-np.inf):
    """:func:`evaluation_sweep` of ``policy`` (rows, cols) read straight from the full stencil.

    The same update, in the same order and row blocks, as the sweep of the gathered stencil
    (:func:`policy_stencil`), so the values agree to the last bit of the summation order; it
    needs no copy of the policy's masses (rows · 8 · cols float32: 512 MB on a 4096² grid) and
    reads each cell's masses where its action left them.
    """
    rows, _, _, cols = transitions.shape
    bounds = sweep_blocks(rows, cols)
    return _indexed_blocks(transitions, rewards, policy, vpad, discount, fixed, fail_value, float(floor), row_step,
                           col_step, bounds)


@njit(parallel=True, cache=True)
def policy_stencil(transitions, rewards, policy, p_out, r_out):
    """Gather the masses and rewards of one action per cell: p_out (rows, 1, 8, cols), r_out (rows, 1, cols).

    Cells with policy −1 get zero masses and reward −inf (evaluated as fixed or failed cells).
    """
    rows, _, n_nb, cols = transitions.shape
    for r in prange(rows):
        for c in range(cols):
            a = policy[r, c]
            if a < 0:
                for k in range(n_nb):
                    p_out[r, 0, k, c] = 0.0
                r_out[r, 0, c] = -np.inf
            else:
                for k in range(n_nb):
                    p_out[r, 0, k, c] = transitions[r, a, k, c]
                r_out[r, 0, c] = rewards[r, a, c]


@njit(parallel=True, cache=True, fastmath=FASTMATH)
def q_values(transitions, rewards, vpad, discount):
    """Q[row, a, col] = r + γ Σ_k P_k V(neighbour k), for reports and policy checks."""
    rows, n_actions, _, cols = transitions.shape
    q = np.empty((rows, n_actions, cols))
    for r in prange(rows):
        vN = vpad[r + 2]
        vC = vpad[r + 1]
        vS = vpad[r]
        for a in range(n_actions):
            t = transitions[r, a]
            for c in range(cols):
                q[r, a, c] = rewards[r, a, c] + discount * _expected_next(t, vN, vC, vS, c)
    return q


@njit(parallel=True, cache=True, fastmath=FASTMATH)
def stream_sum(x):
    """Σ x over a flat float32 array, read once: the bandwidth bound a sweep is measured against."""
    n = x.shape[0]
    n_chunks = 64
    chunk = (n + n_chunks - 1) // n_chunks
    partial = np.zeros(n_chunks)
    for i in prange(n_chunks):
        acc = np.float32(0.0)
        for j in range(i * chunk, min(n, (i + 1) * chunk)):
            acc += x[j]
        partial[i] = acc
    return partial.sum()


@functools.cache
def load_kernels(rewards_dtype=np.float64) -> None:
    """Compile every kernel (or load it from numba's cache) once per process and rewards dtype
    (float32 or float64, :class:`~windpath.mdp.grid.GridMDP`), outside any timing, with the
    argument types the solvers pass (the gathered policy's rewards are float64 whatever the MDP's).
    The indexed evaluation, which only grids too large to gather use, loads on its first call."""
    t = np.zeros((1, 1, 8, 1), np.float32)
    r = np.zeros((1, 1, 1), rewards_dtype)
    r_policy = np.zeros((1, 1, 1))
    v = np.zeros((3, 3))
    fixed = np.zeros((1, 1), np.bool_)
    policy = np.zeros((1, 1), np.int64)
    _bellman_sweep_parallel(t, r, v, 0.5, fixed, 0.0, -np.inf, v.copy(), policy)
    _bellman_sweep_serial(t, r, v, 0.5, fixed, 0.0, -np.inf, v.copy(), policy)
    _greedy_policy_parallel(t, r, v, 0.5, fixed, policy)
    _greedy_policy_serial(t, r, v, 0.5, fixed, policy)
    gauss_seidel_sweep(t, r, v, 0.5, fixed, 0.0, 1, 1, policy)
    gauss_seidel_sweep(t, r, v, 0.5, fixed, 0.0, 1, 1, policy, t.copy(), r_policy.copy())
    policy_stencil(t, r, policy, t.copy(), r_policy.copy())
    evaluation_sweep(t, r_policy, v, 0.5, fixed, 0.0, 1, 1)
