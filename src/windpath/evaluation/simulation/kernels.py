"""Compiled flight loop: every step of every flight of a batch, in one numba kernel.

The same model, step by step and operation by operation, as the numpy reference
(:func:`windpath.evaluation.simulation.flights._fly_reference`): pilot command, per-cell
Ornstein–Uhlenbeck gust update, turn-rate-limited heading loop, exact step of Eq. 1–3, energy,
and the outcome bookkeeping.  Flights advance step-major (all active flights one step, then the
next step), so the random numbers are used in the reference's order: at each step
2·n_active standard normals, the first n_active for the gusts' speed processes and the next
n_active for their direction processes, one per active flight in flight order.  The normals are
drawn by numpy in blocks and handed in (``noise``); the kernel never draws, so results depend on
the generator and its seed only.  Results differ from the reference only where numpy's vectorised
``exp``/``arcsin``/``arctan2`` round differently from the C library's (a unit in the last place).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["PILOT_KINDS", "fly_steps"]

#: pilot kinds understood by the kernel (policy action models, then the path pilot)
PILOT_KINDS = ("heading", "track", "aim", "path")
_HEADING, _TRACK, _AIM, _PATH = range(4)
_ARRIVED, _BATTERY, _DOMAIN, _OBSTACLE, _TIMEOUT = range(5)
_TWO_PI = 2.0 * math.pi
_EPS = float(np.finfo(np.float64).eps)


@njit(cache=True, inline="always")
def _clip(v, lo, hi):
    """``np.clip`` of one value (NaN stays NaN)."""
    if v < lo:
        return lo
    if v > hi:
        return hi
    return v


@njit(cache=True, inline="always")
def _crab(u, v, track, airspeed):
    """:func:`~windpath.evaluation.simulation.pilots.crab_heading` of one flight."""
    cross = u * math.cos(track) - v * math.sin(track)
    return track - math.asin(_clip(cross / airspeed, -1.0, 1.0))


@njit(cache=True, inline="always")
def _wrap(angle):
    """``angle % 2π`` as numpy computes it; angles already in (0, 2π) (nearly all) skip the fmod."""
    if 0.0 < angle < _TWO_PI:
        return angle
    return angle % _TWO_PI


@njit(cache=True, error_model="numpy", inline="always")
def _step_flights(
    n_active, used, n_log, n_logged, kind, scalars, ints, tables, offsets, gust_tables, blocked, policy,
    flights, flight_ints, in_goal, outcome, gusts, active, codes, noise, log_id, log,
):
    """One step of the ``n_active`` active flights (``_fly_reference``'s loop body, flight by flight).

    The j-th active flight reads normals ``used + j`` (speed) and ``used + n_active + j``
    (direction), writes its outcome code (−1 while still flying) into ``codes[j]`` and, when
    ``j < n_logged``, its log row ``n_log + j``.  A flight starts (t = 0) heading as its pilot
    commands, trimmed on course.

    The pilot's command is written out here rather than called: a function taking the arrays
    would count references to each of them at every flight step, which cost as much as the rest.
    """
    dt, radius, battery, max_time = scalars[0], scalars[1], scalars[2], scalars[3]
    goal_x, goal_y, tau, h, lookahead = scalars[4], scalars[5], scalars[6], scalars[7], scalars[8]
    origin_x, origin_y = scalars[9], scalars[10]
    rows, cols, goal_flat, n_legs = ints[0], ints[1], ints[2], ints[3]
    (mean_u, mean_v, action_speed, aim_x, aim_y, centre_x, centre_y, leg_start_x, leg_start_y,
     leg_ux, leg_uy, leg_len, leg_speed, leg_end_x, leg_end_y, power_table) = tables
    w_speed, w_direction, sigma_speed, sigma_direction = gust_tables
    x, y, psi, t, e, approach_x, approach_y, t_end, e_end = flights
    cell, action, decided, leg = flight_ints
    z_speed, z_direction, last_s = gusts
    log_t, log_x, log_y = log
    n_cells = rows * cols
    for j in range(n_active):
        i = active[j]
        xi, yi, ti, ei, psi_i, c = x[i], y[i], t[i], e[i], psi[i], cell[i]

        # the pilot's command (_Batch.command): heading and airspeed
        mu, mv = mean_u[c], mean_v[c]
        if kind == _PATH:
            k = leg[i]
            p0x, p0y, ux, uy = leg_start_x[k], leg_start_y[k], leg_ux[k], leg_uy[k]
            along = (xi - p0x) * ux + (yi - p0y) * uy
            s = _clip(along + lookahead, 0.0, leg_len[k])
            speed = leg_speed[k]
            psi_cmd = _crab(mu, mv, math.atan2(p0x + s * ux - xi, p0y + s * uy - yi), speed)
        else:
            a = action[i]
            heading = a % 8
            speed = action_speed[a]
            if kind == _HEADING:
                psi_cmd = heading * (math.pi / 4)
            elif kind == _AIM:
                d = decided[i]
                psi_cmd = _crab(mu, mv, math.atan2(aim_x[d] - xi, aim_y[d] - yi), speed)
            else:
                d = decided[i]
                tx = centre_x[d] + offsets[heading, 1] * h
                ty = centre_y[d] + offsets[heading, 0] * h
                psi_cmd = _crab(mu, mv, math.atan2(tx - xi, ty - yi), speed)
        if in_goal[i]:
            psi_cmd = _crab(mu, mv, math.atan2(goal_x - xi, goal_y - yi), speed)
        if ti == 0.0:  # the first step: the flight starts on the commanded heading (U = 0)
            psi_i = psi_cmd

        # gusts: the flight's processes in its cell, advanced exactly since they were last sampled
        k = i * n_cells + c
        last = last_s[k]
        phi = 0.0 if last == -np.inf else math.exp(-(ti - last) / tau)
        add = math.sqrt(1.0 - phi * phi)
        zs = phi * z_speed[k] + add * noise[used + j]
        zd = phi * z_direction[k] + add * noise[used + n_active + j]
        z_speed[k], z_direction[k], last_s[k] = zs, zd, ti
        wind_speed = max(w_speed[c] + sigma_speed[c] * zs, 0.0)
        wind_direction = w_direction[c] + sigma_direction[c] * zd
        u = wind_speed * math.sin(wind_direction)
        v = wind_speed * math.cos(wind_direction)

        # turn command and one exact step of Eq. 1-3 (chord form, numpy's sinc)
        error = _wrap(psi_cmd - psi_i + math.pi) - math.pi
        turn = _clip(error * radius / (speed * dt), -1.0, 1.0)
        omega = speed / radius * turn
        half = 0.5 * omega * dt
        arg = math.pi * (half / math.pi)
        if arg == 0.0:
            arg = _EPS
        chord = speed * dt * (math.sin(arg) / arg)
        mid = psi_i + half
        x1 = xi + chord * math.sin(mid) + u * dt
        y1 = yi + chord * math.cos(mid) + v * dt
        psi1 = _wrap(psi_i + omega * dt)

        power = power_table[leg[i]] if kind == _PATH else power_table[action[i]]
        e1 = ei + power * dt / 3600.0
        t1 = ti + dt
        col = np.floor((x1 - origin_x) / h + 0.5)
        row = np.floor((y1 - origin_y) / h + 0.5)
        inside = row >= 0 and row < rows and col >= 0 and col < cols
        cell1 = int(row) * cols + int(col) if inside else 0
        now_in_goal = inside and cell1 == goal_flat

        # arrival: the perpendicular through the goal centre crossed inside the goal cell
        if now_in_goal and not in_goal[i]:
            dx, dy = goal_x - xi, goal_y - yi
            norm = math.hypot(dx, dy)
            if not norm > 0:
                norm = 1.0
            approach_x[i], approach_y[i] = dx / norm, dy / norm
        s1 = (x1 - goal_x) * approach_x[i] + (y1 - goal_y) * approach_y[i]
        crossed = now_in_goal and s1 >= 0.0
        frac = 1.0
        if crossed:
            s0 = (xi - goal_x) * approach_x[i] + (yi - goal_y) * approach_y[i]
            frac = _clip(-s0 / (s1 - s0), 0.0, 1.0)
            if not math.isfinite(frac):
                frac = 1.0
        e_at = ei + frac * power * dt / 3600.0
        t_at = ti + frac * dt

        code = -1
        if crossed:
            code = _ARRIVED
        if not inside:
            code = _DOMAIN
        elif code < 0 and blocked[cell1]:
            code = _OBSTACLE
        if e_at > battery:  # before the crossing, or anywhere in a step without one (frac = 1)
            code = _BATTERY
        if code < 0 and t1 >= max_time:
            code = _TIMEOUT
        if code == _ARRIVED:
            end_t, end_e, f_end = t_at, e_at, frac
        elif code == _BATTERY:
            f_end = _clip((battery - ei) / (power * dt / 3600.0), 0.0, 1.0)
            end_t, end_e = ti + f_end * dt, min(e1, battery)
        else:
            end_t, end_e, f_end = t1, e1, 1.0
        if j < n_logged:  # where the flight ends within the step (close to straight over one step)
            r = n_log + j
            log_id[r], log_t[r], log_x[r], log_y[r] = i, end_t, xi + f_end * (x1 - xi), yi + f_end * (y1 - yi)
        codes[j] = code
        if code >= 0:
            outcome[i], t_end[i], e_end[i] = code, end_t, end_e
            continue

        moved = cell1 != c  # still flying: inside the grid
        x[i], y[i], psi[i], t[i], e[i], cell[i], in_goal[i] = x1, y1, psi1, t1, e1, cell1, now_in_goal
        if kind == _PATH:
            for _ in range(2):  # a leg shorter than one step is passed in the same step as the one before
                k = leg[i]
                if k < n_legs - 1 and (x1 - leg_end_x[k]) * leg_ux[k] + (y1 - leg_end_y[k]) * leg_uy[k] >= 0:
                    leg[i] = k + 1
        elif moved and not now_in_goal and policy[cell1] >= 0:
            action[i], decided[i] = policy[cell1], cell1


@njit(cache=True, inline="always")
def _logged_prefix(active, n_active, n_keep):
    """How many active flights log this step: those with index < n_keep lead the ascending list."""
    n = 0
    while n < n_active and active[n] < n_keep:
        n += 1
    return n


@njit(cache=True, inline="always")
def _compact(active, n_active, codes):
    """Drop the flights that ended (code ≥ 0) from ``active``, keeping the order; returns the count left."""
    n_next = 0
    for j in range(n_active):
        if codes[j] < 0:
            active[n_next] = active[j]
            n_next += 1
    return n_next


@njit(cache=True, error_model="numpy", nogil=True)  # flights of several planners fly in threads
def fly_steps(
    kind, scalars, ints, tables, offsets, gust_tables, blocked, policy, flights, flight_ints, in_goal, outcome,
    gusts, active, n_active, codes, noise, max_steps, n_keep, log_id, log,
):
    """Advance the active flights by up to ``max_steps`` steps of ``dt``, in place.

    Args:
        kind: index into :data:`PILOT_KINDS`.
        scalars: (11,) dt (s), turn radius (m), battery (Wh), time limit (s), goal centre x, y (m),
            τ (s), cell size (m), carrot distance (m), grid origin x, y (m).
        ints: (4,) rows, cols, flat goal cell, number of legs.
        tables: 16 lookup arrays: per cell mean u, v (m/s); per action airspeed (m/s); per cell aim
            x, y and centre x, y (m); per leg start x, y, unit vector x, y, length, airspeed, end
            x, y; power (W) per action or leg.
        offsets: (8, 2) [row, col] offsets of the 8 neighbours.
        gust_tables: 4 × (cells,) mean wind speed, direction (rad), σ speed, σ direction (rad).
        blocked, policy: (cells,) obstacle flags and the policy's action per cell (path pilot: unused).
        flights: 9 × (n,) x, y (m), ψ (rad), t (s), energy (Wh), approach direction x, y into the
            goal, and the end time and energy of the flights that ended.
        flight_ints: 4 × (n,) flat cell, action, cell where it was decided, leg.
        in_goal, outcome: (n,) in the goal cell; outcome code (written when a flight ends).
        gusts: 3 × (n·cells,) the gust processes (speed, direction) and when each was last sampled.
        active: flight indices still flying, ascending, first ``n_active`` valid (compacted in place).
        codes: (≥ n_active,) scratch for each active flight's outcome code of a step.
        noise: standard normals, used from the start, 2·n_active per step.
        n_keep: flights with index below it log (index; t, x, y) each step into ``log_id``, ``log``
            (room for ``n_keep·max_steps`` rows).

    Returns:
        (flights still active, steps flown, normals used, log rows written).  It stops early when
        every flight has ended or ``noise`` cannot feed another step.
    """
    used, steps, n_log = 0, 0, 0
    while n_active > 0 and steps < max_steps and used + 2 * n_active <= len(noise):
        n_logged = _logged_prefix(active, n_active, n_keep)
        _step_flights(
            n_active, used, n_log, n_logged, kind, scalars, ints, tables, offsets, gust_tables,
            blocked, policy, flights, flight_ints, in_goal, outcome, gusts, active, codes, noise, log_id, log,
        )
        used += 2 * n_active
        n_log += n_logged
        n_active = _compact(active, n_active, codes)
        steps += 1
    return n_active, steps, used, n_log
