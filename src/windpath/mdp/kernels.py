"""Compiled kernels that build a cost MDP's stencil a block of rows at a time.

They compute, cell by cell and with no array temporaries, exactly what the numpy reference
functions of :mod:`windpath.mdp.legs`, :mod:`windpath.mdp.transitions`,
:mod:`windpath.mdp.uncertainty` and :mod:`windpath.objectives.cost_mdp` compute over the
whole grid at once: leg times along the 8 tracks, σ_ω of the ground-track bearing by the same
Gauss–Hermite quadrature, the wrapped-normal sector masses, the dropping of mass on unflyable legs
and the expected leg cost.  They write float32 transitions and rewards straight into
(views of) the final arrays, so memory beyond the MDP itself stays at a block of leg times.

The normal CDF is ``erfc`` (accurate in both tails); a sector whose two edges lie more than
:data:`TAIL_Z` standard deviations on the same side of the mean gets mass 0 without evaluating
it (the CDF there differs from 0 or 1 by less than 1e-23).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from windpath.angles import DIRECTION_BEARINGS_RAD, NEIGHBOUR_OFFSETS
from windpath.mdp.legs import leg_lengths_m

__all__ = ["TAIL_Z", "atan2_poly32", "sector_masses_one", "centred_sector_masses", "heading_rows", "leg_times", "leg_times_rows", "fill_cost_rows", "reachable_from_goal"]

#: beyond this many σ a normal tail holds < 1e-23: such sector edges are not evaluated
TAIL_Z = 10.0
_TWO_PI = 2.0 * math.pi
_HALF_SECTOR = math.pi / 8.0
_SQRT_HALF = math.sqrt(0.5)
_DEG_PER_RAD = 180.0 / math.pi  # numpy's degrees() and radians() factors
_RAD_PER_DEG = math.pi / 180.0


@njit(cache=True, inline="always")
def _ground_speed(u, v, te, tn, airspeed):
    """Ground speed along track (te, tn); NaN where it cannot be held (as wind_triangle)."""
    along = u * te + v * tn
    cross = u * tn - v * te
    d = airspeed * airspeed - cross * cross
    if d < 0.0:
        return math.nan
    g = along + math.sqrt(d)
    if not (g > 0.0) or not math.isfinite(g):
        return math.nan
    return g


@njit(parallel=True, cache=True)
def leg_times_rows(u, v, r0, r1, airspeed, te, tn, d_row, d_col, lengths, out):
    """Leg times of rows r0..r1 into ``out`` (r1 − r0, 8, cols), as :func:`windpath.mdp.legs.neighbour_leg_times`."""
    rows, cols = u.shape
    for i in prange(r1 - r0):
        r = r0 + i
        for k in range(8):
            nr = r + d_row[k]
            for c in range(cols):
                nc = c + d_col[k]
                if nr < 0 or nr >= rows or nc < 0 or nc >= cols:
                    un, vn = u[r, c], v[r, c]  # off the grid: the cell's own wind
                else:
                    un, vn = u[nr, nc], v[nr, nc]
                g_here = _ground_speed(u[r, c], v[r, c], te[k], tn[k], airspeed)
                g_there = _ground_speed(un, vn, te[k], tn[k], airspeed)
                t = 0.5 * lengths[k] / g_here + 0.5 * lengths[k] / g_there
                out[i, k, c] = t if math.isfinite(t) else math.inf


def leg_times(wind, airspeed_mps: float, r0: int = 0, r1: int | None = None, out: np.ndarray | None = None) -> np.ndarray:
    """(r1 − r0, 8, cols) leg times (s) of rows r0..r1, inf where unflyable: :func:`windpath.mdp.legs.neighbour_leg_times` compiled.

    Legs of the block's edge rows read their neighbours' wind from the whole field, so blocks fit
    together exactly.  ``out``, when given, receives the result.
    """
    rows, cols = wind.shape
    r1 = rows if r1 is None else r1
    if out is None:
        out = np.empty((r1 - r0, 8, cols))
    leg_times_rows(
        np.ascontiguousarray(wind.u_mps, dtype=np.float64), np.ascontiguousarray(wind.v_mps, dtype=np.float64),
        r0, r1, float(airspeed_mps), np.sin(DIRECTION_BEARINGS_RAD), np.cos(DIRECTION_BEARINGS_RAD),
        np.ascontiguousarray(NEIGHBOUR_OFFSETS[:, 0]), np.ascontiguousarray(NEIGHBOUR_OFFSETS[:, 1]),
        leg_lengths_m(wind.cell_size_m), out,
    )
    return out


@njit(cache=True, inline="always")
def _wrap_pi(x):
    """x wrapped to [−π, π) for x in [−3π, 3π) (a difference of two bearings), without a modulo."""
    x += math.pi
    if x >= _TWO_PI:
        x -= _TWO_PI
    elif x < 0.0:
        x += _TWO_PI
    return x - math.pi


@njit(cache=True, inline="always")
def _bearing(x, y):
    """Bearing in [0, 2π) of (x east, y north), as angles.bearing_rad."""
    b = math.atan2(x, y)
    return b + _TWO_PI if b < 0.0 else b


@njit(cache=True, inline="always")
def _ndtr(x):
    return 0.5 * math.erfc(-x * _SQRT_HALF)


#: atan(t) = t·Σ c_i t^(2i) on |t| ≤ tan(π/8): a Chebyshev fit whose error (6e-10) is below
#: float32 rounding, so that :func:`atan2_poly32` is as accurate as float32 allows (tests check it)
_ATAN_COEFFS = tuple(np.float32(c) for c in (
    0.9999999993921002,
    -0.3333330749342943,
    0.1999821079755585,
    -0.1423998291858929,
    0.10572814474668625,
    -0.06033241699099386,
))
# float32 constants: a float literal would make numba compute in float64
_F32_ZERO, _F32_ONE = np.float32(0.0), np.float32(1.0)
_F32_TAN_PI_8 = np.float32(math.tan(math.pi / 8.0))
_F32_QUARTER_PI, _F32_HALF_PI, _F32_PI = np.float32(0.25 * math.pi), np.float32(0.5 * math.pi), np.float32(math.pi)


@njit(cache=True, inline="always")
def atan2_poly32(y, x):
    """atan2(y, x) in [−π, π] of float32 ``y``, ``x`` in float32, to a few units in the last place,
    without a library call, so that loops of it vectorise 8 lanes wide.

    The octant reduction and the polynomial are branch-free (selects); atan2(0, 0) = 0.
    """
    ay, ax = abs(y), abs(x)
    swap = ay > ax
    num = ax if swap else ay
    den = ay if swap else ax
    big = num > _F32_TAN_PI_8 * den  # reduce t > tan(π/8) by atan t = π/4 + atan((t − 1)/(t + 1))
    n2 = num - den if big else num
    d2 = num + den if big else den
    d2 = d2 if d2 > _F32_ZERO else _F32_ONE
    t = n2 / d2
    t2 = t * t
    p = _ATAN_COEFFS[5]
    p = p * t2 + _ATAN_COEFFS[4]
    p = p * t2 + _ATAN_COEFFS[3]
    p = p * t2 + _ATAN_COEFFS[2]
    p = p * t2 + _ATAN_COEFFS[1]
    p = p * t2 + _ATAN_COEFFS[0]
    r = t * p + (_F32_QUARTER_PI if big else _F32_ZERO)
    r = _F32_HALF_PI - r if swap else r
    r = _F32_PI - r if x < _F32_ZERO else r
    return -r if y < _F32_ZERO else r


@njit(cache=True, fastmath={"reassoc", "contract", "nsz"})
def _spread(mx, my, m_dot_m, dx, dy, weights):
    """RMS wrapped deviation of bearing(F) about bearing(M), as uncertainty.ground_bearing_spread.

    F = M + (dx[q], dy[q]) over the quadrature points q: ``dx``/``dy`` hold the sampled wind
    minus the mean wind (shared by every heading and airspeed), ``weights`` the product weights.
    Written in terms of the deviation F − M, the bearing difference's sine and cosine parts
    (M × F = M × δ and M·F = M·M + M·δ) keep their precision in float32, which runs this loop
    twice as wide as float64.  ``m_dot_m`` is M·M, computed in float64 by the caller; with M = 0
    the caller passes M = north and M·M = 0 (the reference measures deviations from north).
    All arguments float32; σ to about 1e-7 relative.
    """
    total = _F32_ZERO
    for q in range(dx.shape[0]):
        cross = dx[q] * my - dy[q] * mx
        dot = m_dot_m + (dx[q] * mx + dy[q] * my)
        dev = atan2_poly32(cross, dot)
        total += weights[q] * dev * dev
    return math.sqrt(total)


@njit(cache=True, inline="always")
def _cdf(z):
    """Standard normal CDF; exactly 0 or 1 beyond ±TAIL_Z, where erfc is not worth calling."""
    if z < -TAIL_Z:
        return 0.0
    if z > TAIL_Z:
        return 1.0
    return 0.5 * math.erfc(-z * _SQRT_HALF)


@njit(cache=True)
def sector_masses_one(mean, sigma, bearings, out):
    """Wrapped-normal masses of the 8 sectors into ``out`` (8,), as transitions.sector_masses.

    The sectors' offsets from the mean, wrapped to [−π, π), are 8 consecutive steps of π/4, so
    neighbouring sectors share an edge: 9 CDF values per image instead of 16.
    """
    first, lowest = 0, math.inf
    for k in range(8):
        offset = _wrap_pi(bearings[k] - mean)
        if offset < lowest:
            first, lowest = k, offset
    edge0 = lowest - _HALF_SECTOR
    n_images = int(math.floor((8.5 * sigma + math.pi + _HALF_SECTOR) / _TWO_PI))
    for k in range(8):
        out[k] = 0.0
    for m in range(-n_images, n_images + 1):
        below = _cdf((edge0 + _TWO_PI * m) / sigma)
        for j in range(8):
            above = _cdf((edge0 + (j + 1) * (2.0 * _HALF_SECTOR) + _TWO_PI * m) / sigma)
            out[(first + j) % 8] += above - below
            below = above
    total = 0.0
    for k in range(8):
        total += out[k]
    for k in range(8):
        out[k] /= total


@njit(cache=True)
def centred_sector_masses(sigma, out):
    """Wrapped-normal masses into ``out`` (5,) of a sector whose centre lies j·π/4 from the mean,
    j = 0..4 (sectors j and 8 − j are mirror images and hold the same mass).

    The track model's mean is a sector's own centre, so these 5 numbers give all 8 masses, and
    the normal's symmetry halves the work: unwrapped sector i ≥ 1 (centred i·π/4, between the
    edges (2i ∓ 1)·π/8) and its mirror −i land on offsets ±i (mod 8), so each is the difference
    of two upper-tail probabilities at positive edges, one ``erfc`` per edge within
    :data:`TAIL_Z` σ (a single one for σ below 2°).  The same masses as
    :func:`sector_masses_one` at a sector's centre, normalised over the 8 sectors alike.
    """
    scale = _SQRT_HALF / sigma
    limit = TAIL_Z * sigma
    for j in range(5):
        out[j] = 0.0
    tail = 0.5 * math.erfc(_HALF_SECTOR * scale) if _HALF_SECTOR <= limit else 0.0  # P(X > π/8)
    out[0] = 1.0 - 2.0 * tail  # the central sector, [−π/8, π/8]
    i = 1
    while tail > 0.0:
        edge = (2 * i + 1) * _HALF_SECTOR
        beyond = 0.5 * math.erfc(edge * scale) if edge <= limit else 0.0
        d = i & 7
        if d == 0 or d == 4:
            out[d] += 2.0 * (tail - beyond)  # sector i and its mirror −i share offset 0 or 4
        else:
            out[d if d < 4 else 8 - d] += tail - beyond  # one to offset d, one to 8 − d
        tail = beyond
        i += 1
    total = out[0] + out[4] + 2.0 * (out[1] + out[2] + out[3])
    for j in range(5):
        out[j] /= total


@njit(parallel=True, cache=True)
def heading_rows(u, v, airspeed, sigma, te, tn, bearings, out):
    """The paper's heading transitions (Eq. 9–12) into ``out`` (rows, 8, 8, cols) float32, as transitions.heading_transitions_reference."""
    rows, cols = u.shape
    for r in prange(rows):
        mass = np.empty(8)
        for c in range(cols):
            for a in range(8):
                mean = _bearing(airspeed * te[a] + u[r, c], airspeed * tn[a] + v[r, c])
                sector_masses_one(mean, sigma, bearings, mass)
                for k in range(8):
                    out[r, a, k, c] = mass[k]


@njit(parallel=True, cache=True)
def fill_cost_rows(
    heading_model,
    sigma_from_wind,
    sigma_fixed,
    floor,
    u,
    v,
    sigma_speed,
    sigma_direction_deg,
    r0,
    airspeed,
    te,
    tn,
    bearings,
    nodes,
    weights2,
    min_mass,
    times,
    cost,
    transitions,
    rewards,
):
    """Transitions (nb, 8, 8, cols) float32 and rewards (nb, 8, cols) of rows r0..r0+nb at one airspeed.

    ``u, v, sigma_speed, sigma_direction_deg``: the whole grid's (rows, cols) wind, as in
    :class:`~windpath.wind.field.WindField`, each σ either (rows, cols) or (1, 1), one value for
    every cell (read as numpy broadcasts it); ``times``/``cost``: (nb, 8, cols) leg times and leg
    costs of the block (inf where unflyable).  ``heading_model``: the paper's model (hold heading
    a and drift) instead of the track model; ``sigma_from_wind``: σ_ω from the wind's σ by the
    quadrature (with ``floor``; ``weights2`` the (n²,) float32 product weights), else ``sigma_fixed``.
    An action with flyable mass not above ``min_mass`` is not offered.  Follows cost_mdp.expected_leg_cost.
    """
    nb, _, cols = times.shape
    n = nodes.shape[0]
    speed_cols, direction_cols = sigma_speed.shape[1], sigma_direction_deg.shape[1]
    for i in prange(nb):
        r = r0 + i
        sigma_speed_row = sigma_speed[r if sigma_speed.shape[0] > 1 else 0]
        sigma_direction_row = sigma_direction_deg[r if sigma_direction_deg.shape[0] > 1 else 0]
        sin_dir = np.empty(n)
        cos_dir = np.empty(n)
        dx = np.empty(n * n, np.float32)
        dy = np.empty(n * n, np.float32)
        mass = np.empty(8)
        centred = np.empty(5)
        cos_node = np.empty(n)
        sin_node = np.empty(n)
        last_s_dir = math.nan
        if not heading_model and not sigma_from_wind:
            centred_sector_masses(sigma_fixed, centred)  # one σ: the same 8 masses, turned, for every action
        for c in range(cols):
            # the wind's speed and direction exactly as WindField.speed_mps / radians(direction_deg)
            speed = math.hypot(u[r, c], v[r, c])
            direction = (_bearing(u[r, c], v[r, c]) * _DEG_PER_RAD) * _RAD_PER_DEG
            if sigma_from_wind:
                s_dir = sigma_direction_row[c if direction_cols > 1 else 0] * _RAD_PER_DEG
                if s_dir != last_s_dir:  # a σ of direction shared by many cells needs its turns once
                    for j in range(n):
                        cos_node[j] = math.cos(s_dir * nodes[j])
                        sin_node[j] = math.sin(s_dir * nodes[j])
                    last_s_dir = s_dir
                sin_d, cos_d = math.sin(direction), math.cos(direction)
                for j in range(n):  # sin and cos of direction + s_dir·node_j by the angle-sum rule
                    sin_dir[j] = sin_d * cos_node[j] + cos_d * sin_node[j]
                    cos_dir[j] = cos_d * cos_node[j] - sin_d * sin_node[j]
            wx = speed * math.sin(direction)
            wy = speed * math.cos(direction)
            if sigma_from_wind:
                s_speed = sigma_speed_row[c if speed_cols > 1 else 0]
                for q in range(n * n):  # point q = (speed node q // n, direction node q % n), less the mean
                    s = speed + s_speed * nodes[q // n]
                    dx[q] = s * sin_dir[q % n] - wx
                    dy[q] = s * cos_dir[q % n] - wy
            for a in range(8):
                offered = True
                holdable = True
                if heading_model:
                    ax, ay = airspeed * te[a], airspeed * tn[a]
                    mean = _bearing(ax + u[r, c], ay + v[r, c])
                else:
                    offered = math.isfinite(times[i, a, c])
                    mean = bearings[a]
                    ax = ay = 0.0
                    if sigma_from_wind:
                        # the crab angle that holds track a in the mean wind (wind_triangle.heading_for_track)
                        holdable = math.isfinite(_ground_speed(u[r, c], v[r, c], te[a], tn[a], airspeed))
                        if holdable:
                            # heading ψ = θ_a − asin(t), t = cross / V: sin ψ and cos ψ by the
                            # angle-difference rule, with cos(asin t) = √(1 − t²)
                            t = (u[r, c] * tn[a] - v[r, c] * te[a]) / airspeed
                            along = math.sqrt(max(0.0, 1.0 - t * t))
                            ax = airspeed * (te[a] * along - tn[a] * t)
                            ay = airspeed * (tn[a] * along + te[a] * t)
                if not sigma_from_wind:
                    sigma = sigma_fixed
                elif holdable:
                    mx, my = ax + wx, ay + wy
                    m_dot_m = mx * mx + my * my
                    if m_dot_m == 0.0:
                        my = 1.0  # bearing(0, 0) is 0 in the reference: measure deviations from north
                    sigma = _spread(np.float32(mx), np.float32(my), np.float32(m_dot_m), dx, dy, weights2)
                    if not (sigma >= floor):
                        sigma = floor
                else:
                    sigma = floor  # the track cannot be held: σ is NaN in the reference, then floored
                if heading_model:
                    sector_masses_one(mean, sigma, bearings, mass)
                else:
                    # the mean is sector a's centre: sector k lies |k − a| (mod 8) sectors from it
                    if sigma_from_wind:
                        centred_sector_masses(sigma, centred)
                    for k in range(8):
                        d = (k - a) & 7
                        mass[k] = centred[d if d <= 4 else 8 - d]
                total = 0.0
                for k in range(8):
                    if math.isfinite(cost[i, k, c]):
                        total += mass[k]
                    else:
                        mass[k] = 0.0
                if offered and total > min_mass:
                    expected = 0.0
                    for k in range(8):
                        p = mass[k] / total
                        transitions[i, a, k, c] = p
                        if p != 0.0:
                            expected += p * cost[i, k, c]
                    rewards[i, a, c] = -expected
                else:
                    for k in range(8):
                        transitions[i, a, k, c] = 1.0 if k == a else 0.0
                    rewards[i, a, c] = -math.inf


@njit(cache=True)
def reachable_from_goal(transitions, rewards, arrival, blocked, d_row, d_col):
    """(rows, cols) bool: cells from which available actions can reach an arrival cell (as
    cost_mdp.goal_reachable).

    A breadth-first search backwards from the arrival cells (``arrival``: (rows, cols) bool) over
    the stencil: cell s is a predecessor of cell t = s + offset_k when some available action of s
    puts mass on neighbour k and neither cell is blocked.
    """
    rows, n_actions, _, cols = transitions.shape
    reach = np.zeros((rows, cols), np.bool_)
    queue = np.empty(rows * cols, np.int32)  # half the memory of int64 (the stencil caps a grid far below 2³¹ cells)
    tail = 0
    for r in range(rows):
        for c in range(cols):
            if arrival[r, c]:
                reach[r, c] = True
                queue[tail] = r * cols + c
                tail += 1
    head = 0
    while head < tail:
        t = queue[head]
        head += 1
        tr, tc = t // cols, t % cols
        if blocked[tr, tc]:
            continue
        for k in range(8):
            sr, sc = tr - d_row[k], tc - d_col[k]
            if sr < 0 or sr >= rows or sc < 0 or sc >= cols or reach[sr, sc] or blocked[sr, sc]:
                continue
            for a in range(n_actions):
                if transitions[sr, a, k, sc] > 0 and math.isfinite(rewards[sr, a, sc]):
                    reach[sr, sc] = True
                    queue[tail] = sr * cols + sc
                    tail += 1
                    break
    return reach
