"""Monte-Carlo closed-loop flights: many aircraft at once, through sampled wind, to an outcome.

Each flight starts at the centre of the start cell, heading as its pilot first commands (trimmed
on course), and is integrated with a fixed step ``dt_s`` (default 0.5 s): every step the pilot
gives a commanded heading (:mod:`~windpath.evaluation.simulation.pilots`), the turn command U follows it within
the turn-rate limit (:func:`~windpath.evaluation.simulation.kinematics.turn_command`), and Eq. 1–3 are
integrated exactly over the step in the wind of the cell the aircraft is in
(:mod:`~windpath.evaluation.simulation.gusts`).  The battery drains by ``vehicle.power_w(airspeed)·dt``.

A flight ends, and is counted, as exactly one of

    * ``arrived``: inside the goal cell it homes on the goal centre and crosses the line through
      that centre perpendicular to its approach (the direction from where it was just before
      entering the goal cell to the centre) — the waypoint-switching rule applied to the goal;
      time and energy are interpolated to the crossing within the step;
    * ``out_of_battery``: the energy used exceeds ``vehicle.battery_wh`` before arriving;
    * ``out_of_domain``: the aircraft leaves the grid;
    * ``hit_obstacle``: it enters a blocked cell;
    * ``timeout``: it is still flying after ``max_time_s``.

All flights of a batch advance together, step by step; flights that have ended drop out.  The
per-cell wind processes take memory per flight and per cell, so flights run in batches that keep
them under ``max_state_mb``.  Everything random comes from the ``rng`` passed in: the same
generator state gives the same flights, and leaves the generator in the same state.

Two engines fly the same model on the same random numbers: ``"compiled"`` (the default), the
numba kernel of :mod:`~windpath.evaluation.simulation.kernels` fed with normals drawn by numpy in
blocks, and ``"numpy"``, the reference, a Python loop over the steps vectorised over the flights
(:func:`_fly_reference`).  They agree to rounding (numpy's vectorised ``exp``, ``arcsin`` and
``arctan2`` may differ from the C library's in the last place).
"""

from __future__ import annotations

import math
import time
from collections import deque
from dataclasses import dataclass

import numpy as np

from windpath.angles import NEIGHBOUR_OFFSETS
from windpath.errors import InvalidParameterError, UnreachableGoalError
from windpath.evaluation.simulation.gusts import CellGusts, gust_tables
from windpath.evaluation.simulation.kernels import PILOT_KINDS, fly_steps
from windpath.evaluation.simulation.kinematics import step_kinematics, turn_command
from windpath.evaluation.simulation.pilots import PathPilot, PolicyPilot, crab_heading
from windpath.vehicle.model import Vehicle
from windpath.wind.field import WindField

__all__ = ["ENGINES", "OUTCOMES", "FlightResults", "SimulationSettings", "simulate_flights"]

OUTCOMES = ("arrived", "out_of_battery", "out_of_domain", "hit_obstacle", "timeout")
_ARRIVED, _BATTERY, _DOMAIN, _OBSTACLE, _TIMEOUT = range(len(OUTCOMES))

#: the simulation engines: the compiled kernel and the numpy reference (module doc)
ENGINES = ("compiled", "numpy")

#: normals drawn per block for the compiled engine (2 MB): few draws, little waste at the end
_NOISE_BLOCK = 1 << 18
#: bounds on the steps of one kernel call (the trajectory log holds n_keep rows per step)
_MIN_STEPS, _MAX_STEPS = 16, 8192


@dataclass(frozen=True)
class SimulationSettings:
    """How flights are simulated.

    Attributes:
        dt_s: integration step, seconds.
        correlation_time_s: τ of the per-cell wind processes, seconds (``inf``: one draw per flight
            per cell, frozen).
        max_time_s: flights still airborne then are timed out; None: 2·(rows + cols)·cell / V,
            twice the time to fly round half the grid's edge.
        keep_trajectories: how many flights (the first ones) keep their trajectory for plots.
        max_state_mb: memory for the per-cell wind processes of one batch of flights, MB.
    """

    dt_s: float = 0.5
    correlation_time_s: float = 300.0
    max_time_s: float | None = None
    keep_trajectories: int = 3
    max_state_mb: float = 64.0

    def __post_init__(self) -> None:
        for name in ("dt_s", "max_state_mb"):
            value = float(getattr(self, name))
            if not (math.isfinite(value) and value > 0):
                raise InvalidParameterError(f"{name} must be a positive number, got {value}")
        tau = float(self.correlation_time_s)
        if math.isnan(tau) or tau <= 0:
            raise InvalidParameterError(f"correlation_time_s must be positive (inf allowed), got {tau}")
        if self.max_time_s is not None and not (math.isfinite(self.max_time_s) and self.max_time_s > 0):
            raise InvalidParameterError(f"max_time_s must be a positive number, got {self.max_time_s}")
        if int(self.keep_trajectories) != self.keep_trajectories or self.keep_trajectories < 0:
            raise InvalidParameterError(f"keep_trajectories must be a whole number ≥ 0, got {self.keep_trajectories}")


@dataclass(frozen=True)
class FlightResults:
    """Outcomes of ``n_flights`` simulated flights.

    Attributes:
        outcome: (n,) int8, index into :data:`OUTCOMES` of each flight's outcome.
        time_s: (n,) seconds from the start to the end of each flight (its outcome).
        energy_wh: (n,) battery energy used by then, Wh.
        trajectories: for the first ``keep_trajectories`` flights, (k, 3) arrays of t (s), x, y (m).
        settings: the settings used.
        wall_s: wall-clock seconds the simulation took.
    """

    outcome: np.ndarray
    time_s: np.ndarray
    energy_wh: np.ndarray
    trajectories: tuple[np.ndarray, ...]
    settings: SimulationSettings
    wall_s: float

    @property
    def n_flights(self) -> int:
        return len(self.outcome)

    @property
    def counts(self) -> dict[str, int]:
        """Number of flights per outcome (every outcome listed, zeros included)."""
        tally = np.bincount(self.outcome, minlength=len(OUTCOMES))
        return {name: int(n) for name, n in zip(OUTCOMES, tally)}

    @property
    def arrived(self) -> np.ndarray:
        return self.outcome == _ARRIVED

    @property
    def arrival_probability(self) -> float:
        return float(self.arrived.mean()) if self.n_flights else float("nan")

    def _stats(self, values: np.ndarray) -> tuple[float, tuple[float, float, float]]:
        got = values[self.arrived]
        if len(got) == 0:
            return float("nan"), (float("nan"),) * 3
        p5, p50, p95 = np.percentile(got, [5, 50, 95])
        return float(got.mean()), (float(p5), float(p50), float(p95))

    @property
    def mean_time_s(self) -> float:
        """Mean flight time of the flights that arrived, s (NaN when none did)."""
        return self._stats(self.time_s)[0]

    @property
    def time_percentiles_s(self) -> tuple[float, float, float]:
        """5th, 50th, 95th percentile of the arrived flights' times, s."""
        return self._stats(self.time_s)[1]

    @property
    def mean_energy_wh(self) -> float:
        """Mean energy of the flights that arrived, Wh."""
        return self._stats(self.energy_wh)[0]

    @property
    def energy_percentiles_wh(self) -> tuple[float, float, float]:
        """5th, 50th, 95th percentile of the arrived flights' energies, Wh."""
        return self._stats(self.energy_wh)[1]

    def summary(self) -> dict:
        """Plain numbers for reports (JSON-ready)."""
        return {
            "n_flights": self.n_flights,
            "arrival_probability": self.arrival_probability,
            "counts": self.counts,
            "mean_time_s": self.mean_time_s,
            "time_p5_p50_p95_s": list(self.time_percentiles_s),
            "mean_energy_wh": self.mean_energy_wh,
            "energy_p5_p50_p95_wh": list(self.energy_percentiles_wh),
            "dt_s": self.settings.dt_s,
            "correlation_time_s": self.settings.correlation_time_s,
        }


def _check_cell(name: str, cell, wind: WindField, blocked: np.ndarray) -> tuple[int, int]:
    try:
        row, col = (int(v) for v in cell)
    except (TypeError, ValueError):
        raise InvalidParameterError(f"{name} must be a (row, col) pair, got {cell!r}") from None
    rows, cols = wind.shape
    if not wind.contains((row, col)):
        raise InvalidParameterError(f"{name} [row, col] = [{row}, {col}] is outside the {rows} x {cols} grid")
    if blocked[row, col]:
        raise InvalidParameterError(f"{name} [row, col] = [{row}, {col}] lies in an obstacle cell")
    return row, col


class _Batch:
    """State of the flights of one batch still in the air (arrays of shape (n_active,))."""

    def __init__(self, sim: "_Simulation", n: int, rng: np.random.Generator):
        self.sim = sim
        self.ids = np.arange(n)
        self.gusts = CellGusts(sim.wind, n, sim.settings.correlation_time_s, rng)
        x0, y0 = sim.wind.cell_centre_m(sim.start)
        self.x, self.y = np.full(n, x0), np.full(n, y0)
        self.t, self.e = np.zeros(n), np.zeros(n)
        self.cell = np.full(n, sim.flat(sim.start))
        self.in_goal = self.cell == sim.goal_flat
        self.approach = np.zeros((2, n))
        if isinstance(sim.pilot, PolicyPilot):
            self.action = np.full(n, int(sim.policy[self.cell[0]]))
            self.decided = self.cell.copy()
        else:
            self.leg = np.zeros(n, np.int64)
        self.psi = np.zeros(n)
        self.psi, self.speed = self.command()

    def keep(self, mask: np.ndarray) -> None:
        for name in ("ids", "x", "y", "t", "e", "cell", "in_goal", "psi", "speed", "action", "decided", "leg"):
            if hasattr(self, name):
                setattr(self, name, getattr(self, name)[mask])
        self.approach = self.approach[:, mask]

    def command(self) -> tuple[np.ndarray, np.ndarray]:
        """Commanded heading (rad) and airspeed (m/s) of every active flight."""
        sim = self.sim
        mu, mv = sim.mean_u[self.cell], sim.mean_v[self.cell]
        if isinstance(sim.pilot, PolicyPilot):
            heading = self.action % 8
            speed = sim.action_speed[self.action]
            if sim.pilot.action_model == "heading":
                psi_cmd = heading * (np.pi / 4)
            elif sim.pilot.action_model == "aim":
                tx, ty = sim.aim_x[self.decided], sim.aim_y[self.decided]
                psi_cmd = crab_heading(mu, mv, np.arctan2(tx - self.x, ty - self.y), speed)
            else:
                tx = sim.centre_x[self.decided] + NEIGHBOUR_OFFSETS[heading, 1] * sim.h
                ty = sim.centre_y[self.decided] + NEIGHBOUR_OFFSETS[heading, 0] * sim.h
                psi_cmd = crab_heading(mu, mv, np.arctan2(tx - self.x, ty - self.y), speed)
        else:
            p0, ux, uy, length = (
                sim.leg_start[self.leg],
                sim.leg_ux[self.leg],
                sim.leg_uy[self.leg],
                sim.leg_len[self.leg],
            )
            along = (self.x - p0[:, 0]) * ux + (self.y - p0[:, 1]) * uy
            s = np.clip(along + sim.lookahead_m, 0.0, length)
            tx, ty = p0[:, 0] + s * ux, p0[:, 1] + s * uy
            speed = sim.leg_speed[self.leg]
            psi_cmd = crab_heading(mu, mv, np.arctan2(tx - self.x, ty - self.y), speed)
        if self.in_goal.any():
            g = self.in_goal
            track = np.arctan2(sim.goal_x - self.x[g], sim.goal_y - self.y[g])
            psi_cmd = np.where(g, 0.0, psi_cmd)
            psi_cmd[g] = crab_heading(mu[g], mv[g], track, speed[g])
        return psi_cmd, speed


class _Simulation:
    """Fixed inputs of a simulation, flattened for array lookups."""

    def __init__(self, wind, vehicle, pilot, start, goal, blocked, settings):
        self.wind, self.vehicle, self.pilot, self.settings = wind, vehicle, pilot, settings
        rows, cols = wind.shape
        self.rows, self.cols, self.h = rows, cols, wind.cell_size_m
        self.blocked = blocked.ravel()
        self.start, self.goal = start, goal
        self.goal_flat = self.flat(goal)
        self.goal_x, self.goal_y = wind.cell_centre_m(goal)
        self.mean_u, self.mean_v = wind.u_mps.ravel(), wind.v_mps.ravel()
        cx, cy = wind.cell_centres_m()
        self.centre_x, self.centre_y = cx.ravel(), cy.ravel()
        if isinstance(pilot, PolicyPilot):
            self.policy = pilot.solution.policy.ravel()
            speeds = np.asarray(pilot.mdp.action_speeds_mps, float)
            self.action_speed = np.where(np.isfinite(speeds), speeds, vehicle.airspeed_mps)
            self.power_table = self._power_table(self.action_speed)
            if pilot.aim_points_m is not None:
                self.aim_x, self.aim_y = pilot.aim_points_m[:, 0], pilot.aim_points_m[:, 1]
        else:
            pts = pilot.points_m
            d = np.diff(pts, axis=0)
            self.leg_len = np.hypot(d[:, 0], d[:, 1])
            self.leg_start = pts[:-1]
            self.leg_end = pts[1:]
            safe = np.where(self.leg_len > 0, self.leg_len, 1.0)  # a lone point (start = goal) has one empty leg
            self.leg_ux, self.leg_uy = d[:, 0] / safe, d[:, 1] / safe
            self.n_legs = len(d)
            self.leg_speed = (
                np.full(self.n_legs, vehicle.airspeed_mps) if pilot.airspeeds_mps is None else pilot.airspeeds_mps
            )
            self.power_table = self._power_table(self.leg_speed)
            self.lookahead_m = 2.0 * vehicle.min_turn_radius_m if pilot.lookahead_m is None else pilot.lookahead_m
        self.max_time_s = (
            2.0 * (rows + cols) * self.h / vehicle.airspeed_mps if settings.max_time_s is None else settings.max_time_s
        )

    def flat(self, cell) -> int:
        return int(cell[0]) * self.cols + int(cell[1])

    def _power_table(self, speeds: np.ndarray) -> np.ndarray:
        """Power (W) at each of the few airspeeds flown, asked of the vehicle once each."""
        power = np.array([float(self.vehicle.power_w(float(v))) for v in speeds])
        if not np.all(np.isfinite(power) & (power >= 0)):
            raise InvalidParameterError(f"vehicle.power_w must be finite and non-negative, got {power.tolist()} W")
        return power

    def power_w(self, batch: "_Batch") -> np.ndarray:
        """(n_active,) power drawn by each flight, W (its action's or leg's airspeed)."""
        return self.power_table[batch.action if isinstance(self.pilot, PolicyPilot) else batch.leg]


def _fly_reference(sim: _Simulation, n: int, rng: np.random.Generator, n_keep: int):
    """Fly one batch of ``n`` flights with numpy; returns (outcome, time, energy, trajectories).

    The reference engine: the model as array operations over the active flights, one Python
    iteration per step.
    """
    dt, radius, battery = sim.settings.dt_s, sim.vehicle.min_turn_radius_m, sim.vehicle.battery_wh
    outcome = np.full(n, -1, np.int8)
    t_end, e_end = np.zeros(n), np.zeros(n)
    b = _Batch(sim, n, rng)
    log = [(b.ids[b.ids < n_keep], b.t[b.ids < n_keep], b.x[b.ids < n_keep], b.y[b.ids < n_keep])]
    if sim.flat(sim.start) == sim.goal_flat:
        outcome[:] = _ARRIVED
        b.keep(np.zeros(n, bool))
    while len(b.ids):
        psi_cmd, b.speed = b.command()
        u, v = b.gusts.sample(b.ids, b.cell, b.t)
        turn = turn_command(b.psi, psi_cmd, b.speed, radius, dt)
        x1, y1, psi1 = step_kinematics(b.x, b.y, b.psi, b.speed, turn, u, v, dt, radius)
        power = sim.power_w(b)
        e1 = b.e + power * dt / 3600.0
        t1 = b.t + dt
        row, col = sim.wind.cell_of(x1, y1)
        inside = (row >= 0) & (row < sim.rows) & (col >= 0) & (col < sim.cols)
        cell1 = np.where(inside, row * sim.cols + col, 0)
        now_in_goal = inside & (cell1 == sim.goal_flat)

        # arrival: the perpendicular through the goal centre is crossed inside the goal cell
        entering = now_in_goal & ~b.in_goal
        if entering.any():
            dx, dy = sim.goal_x - b.x[entering], sim.goal_y - b.y[entering]
            norm = np.hypot(dx, dy)
            b.approach[:, entering] = np.stack([dx, dy]) / np.where(norm > 0, norm, 1.0)
        s0 = (b.x - sim.goal_x) * b.approach[0] + (b.y - sim.goal_y) * b.approach[1]
        s1 = (x1 - sim.goal_x) * b.approach[0] + (y1 - sim.goal_y) * b.approach[1]
        crossed = now_in_goal & (s1 >= 0.0)
        with np.errstate(invalid="ignore", divide="ignore"):
            frac = np.where(crossed, np.clip(-s0 / (s1 - s0), 0.0, 1.0), 1.0)
        frac = np.where(np.isfinite(frac), frac, 1.0)
        e_at = b.e + frac * power * dt / 3600.0
        t_at = b.t + frac * dt

        code = np.full(len(b.ids), -1, np.int8)
        empty = e_at > battery  # before the crossing, or anywhere in a step without one (frac = 1)
        with np.errstate(invalid="ignore", divide="ignore"):
            frac_empty = np.clip((battery - b.e) / (power * dt / 3600.0), 0.0, 1.0)
        t_empty = b.t + frac_empty * dt
        code[crossed] = _ARRIVED
        code[~inside] = _DOMAIN
        code[inside & (code < 0) & sim.blocked[cell1]] = _OBSTACLE
        code[empty] = _BATTERY
        code[(code < 0) & (t1 >= sim.max_time_s)] = _TIMEOUT
        end_t = np.where(code == _ARRIVED, t_at, np.where(code == _BATTERY, t_empty, t1))
        end_e = np.where(code == _ARRIVED, e_at, np.where(code == _BATTERY, np.minimum(e1, battery), e1))
        # where the flight ends within the step (the kinematics are close to straight over one step)
        f_end = np.where(code == _ARRIVED, frac, np.where(code == _BATTERY, frac_empty, 1.0))
        xa, ya = b.x + f_end * (x1 - b.x), b.y + f_end * (y1 - b.y)
        kept = b.ids < n_keep
        if kept.any():
            log.append((b.ids[kept], np.where(code >= 0, end_t, t1)[kept], xa[kept], ya[kept]))

        done = code >= 0
        if done.any():
            outcome[b.ids[done]] = code[done]
            t_end[b.ids[done]] = end_t[done]
            e_end[b.ids[done]] = end_e[done]
        moved = inside & (cell1 != b.cell)
        b.x, b.y, b.psi, b.t, b.e = x1, y1, psi1, t1, e1
        b.cell = np.where(inside, cell1, b.cell)
        b.in_goal = now_in_goal
        if isinstance(sim.pilot, PolicyPilot):
            new_action = sim.policy[b.cell]
            redecide = moved & ~now_in_goal & (new_action >= 0)
            b.action = np.where(redecide, new_action, b.action)
            b.decided = np.where(redecide, b.cell, b.decided)
        else:
            for _ in range(2):  # a leg shorter than one step is passed in the same step as the one before
                last = b.leg >= sim.n_legs - 1
                end = sim.leg_end[b.leg]
                passed = ~last & ((b.x - end[:, 0]) * sim.leg_ux[b.leg] + (b.y - end[:, 1]) * sim.leg_uy[b.leg] >= 0)
                b.leg = b.leg + passed
        if done.any():
            b.keep(~done)

    return outcome, t_end, e_end, _trajectories(log, n, n_keep)


def _trajectories(log: list, n: int, n_keep: int) -> list[np.ndarray]:
    """(k, 3) t, x, y of each of the first ``n_keep`` flights from log entries (ids, t, x, y)."""
    ids = np.concatenate([entry[0] for entry in log])
    rows = np.stack([np.concatenate([entry[k] for entry in log]) for k in (1, 2, 3)], axis=1)
    return [rows[ids == i] for i in range(min(n_keep, n))]


def _kernel_tables(sim: _Simulation) -> dict:
    """The fixed inputs of :func:`~windpath.evaluation.simulation.kernels.fly_steps` for ``sim``."""

    def flat(a):  # a writeable contiguous copy: one compiled signature whatever the inputs' flags
        return np.array(a, dtype=np.float64, order="C")

    empty = np.zeros(1)
    if isinstance(sim.pilot, PolicyPilot):
        kind = PILOT_KINDS.index(sim.pilot.action_model)
        aims = sim.pilot.aim_points_m
        aim_x, aim_y = (flat(aims[:, 0]), flat(aims[:, 1])) if aims is not None else (empty, empty)
        action_speed, policy = flat(sim.action_speed), np.array(sim.policy, dtype=np.int64, order="C")
        legs = (empty,) * 8
        lookahead, n_legs = 0.0, 1
    else:
        kind = PILOT_KINDS.index("path")
        aim_x = aim_y = action_speed = empty
        policy = np.zeros(1, np.int64)
        legs = (
            flat(sim.leg_start[:, 0]), flat(sim.leg_start[:, 1]), flat(sim.leg_ux), flat(sim.leg_uy),
            flat(sim.leg_len), flat(sim.leg_speed), flat(sim.leg_end[:, 0]), flat(sim.leg_end[:, 1]),
        )
        lookahead, n_legs = float(sim.lookahead_m), sim.n_legs
    tables = (
        flat(sim.mean_u), flat(sim.mean_v), action_speed, aim_x, aim_y, flat(sim.centre_x), flat(sim.centre_y),
        *legs, flat(sim.power_table),
    )
    scalars = np.array([
        sim.settings.dt_s, sim.vehicle.min_turn_radius_m, sim.vehicle.battery_wh, sim.max_time_s,
        sim.goal_x, sim.goal_y, sim.settings.correlation_time_s, sim.h, lookahead,
        sim.wind.origin_x_m, sim.wind.origin_y_m,
    ], dtype=np.float64)
    return {
        "kind": kind,
        "scalars": scalars,
        "ints": np.array([sim.rows, sim.cols, sim.goal_flat, n_legs], dtype=np.int64),
        "tables": tables,
        "offsets": np.array(NEIGHBOUR_OFFSETS, dtype=np.int64, order="C"),
        "gust_tables": tuple(flat(table) for table in gust_tables(sim.wind)),
        "blocked": np.array(sim.blocked, dtype=np.bool_, order="C"),
        "policy": policy,
    }


def _fly_compiled(sim: _Simulation, n: int, rng: np.random.Generator, n_keep: int):
    """Fly one batch of ``n`` flights with the compiled kernel; returns what :func:`_fly_reference` does.

    The kernel takes the standard normals the reference would draw, in its order; they are drawn
    here in blocks.  The generator is left where the reference leaves it: normals drawn past the
    last step are given back by restoring the generator's state before their block and drawing
    only the ones used (numpy's normals are a plain sequence: drawing a + b of them in one call or
    in two gives the same numbers and the same final state).
    """
    fixed = _kernel_tables(sim)
    x0, y0 = sim.wind.cell_centre_m(sim.start)
    x, y = np.full(n, float(x0)), np.full(n, float(y0))
    flights = (x, y, *(np.zeros(n) for _ in range(7)))  # x, y, psi, t, e, approach x, y, end t, e
    cell = np.full(n, sim.flat(sim.start), np.int64)
    first_action = int(sim.policy[cell[0]]) if isinstance(sim.pilot, PolicyPilot) else 0
    flight_ints = (cell, np.full(n, first_action, np.int64), cell.copy(), np.zeros(n, np.int64))
    in_goal = cell == sim.goal_flat
    outcome = np.full(n, -1, np.int8)
    n_cells = sim.rows * sim.cols
    gusts = (np.zeros(n * n_cells), np.zeros(n * n_cells), np.full(n * n_cells, -np.inf))
    n_keep = min(max(n_keep, 0), n)
    log = [(np.arange(n_keep), np.zeros(n_keep), x[:n_keep].copy(), y[:n_keep].copy())]
    t_end, e_end = flights[7], flights[8]
    if sim.flat(sim.start) == sim.goal_flat:
        outcome[:] = _ARRIVED
        return outcome, t_end, e_end, _trajectories(log, n, n_keep)
    kind, scalars, tables, offsets = fixed["kind"], fixed["scalars"], fixed["tables"], fixed["offsets"]
    active, n_active, codes = np.arange(n, dtype=np.int64), n, np.zeros(n, np.int64)
    noise = np.zeros(0)
    draws: deque = deque()  # (generator state before, index of its first normal, count) of blocks not used up
    drawn = consumed = 0
    while n_active:
        steps = min(max(_NOISE_BLOCK // (2 * n_active), _MIN_STEPS), _MAX_STEPS)
        need = 2 * n_active * steps
        if len(noise) < need:
            draws.append((rng.bit_generator.state, drawn, need - len(noise)))
            noise = np.concatenate([noise, rng.standard_normal(need - len(noise))])
            drawn += draws[-1][2]
        rows = n_keep * steps
        log_id, log_rows = np.empty(rows, np.int64), (np.empty(rows), np.empty(rows), np.empty(rows))
        n_active, _, used, n_log = fly_steps(
            kind, scalars, fixed["ints"], tables, offsets, fixed["gust_tables"], fixed["blocked"], fixed["policy"],
            flights, flight_ints, in_goal, outcome, gusts, active, n_active, codes, noise, steps, n_keep,
            log_id, log_rows,
        )
        if n_log:
            log.append((log_id[:n_log], *(column[:n_log] for column in log_rows)))
        noise = noise[used:]
        consumed += used
        while draws and draws[0][1] + draws[0][2] <= consumed:
            draws.popleft()
    if draws:  # normals drawn that no step used: draw only the used ones of their first block instead
        before, first, _ = draws[0]
        rng.bit_generator.state = before
        rng.standard_normal(consumed - first)
    return outcome, t_end, e_end, _trajectories(log, n, n_keep)


def simulate_flights(
    wind: WindField,
    vehicle: Vehicle,
    pilot: PolicyPilot | PathPilot,
    start,
    goal=None,
    *,
    n_flights: int,
    rng: np.random.Generator,
    blocked: np.ndarray | None = None,
    settings: SimulationSettings = SimulationSettings(),
    engine: str = "compiled",
) -> FlightResults:
    """Fly ``n_flights`` closed-loop flights from ``start`` to ``goal`` (module doc).

    Args:
        wind: the field flown through: mean and σ per cell.
        vehicle: airspeed (for a path), turn radius, power model and battery.
        pilot: a :class:`PolicyPilot` (its MDP's goal and obstacles are used) or a :class:`PathPilot`.
        start: (row, col); the flights start at its centre.
        goal: (row, col); required for a path pilot, must match the MDP's goal for a policy pilot.
        n_flights: number of flights (≥ 1).
        rng: the source of every random number (e.g. ``np.random.default_rng(seed)``).
        blocked: (rows, cols) obstacle cells (default: the MDP's, or none).
        settings: step, wind correlation time, time limit, trajectories kept.
        engine: "compiled" (numba) or "numpy" (the reference); the same flights to rounding.
    """
    if engine not in ENGINES:
        raise InvalidParameterError(f"engine must be one of {', '.join(ENGINES)}, got {engine!r}")
    if not isinstance(rng, np.random.Generator):
        raise InvalidParameterError("rng must be a numpy.random.Generator, e.g. numpy.random.default_rng(seed)")
    if int(n_flights) != n_flights or n_flights < 1:
        raise InvalidParameterError(f"n_flights must be a positive whole number, got {n_flights}")
    n_flights = int(n_flights)
    if isinstance(pilot, PolicyPilot):
        if pilot.mdp.shape != wind.shape:
            raise InvalidParameterError(f"the MDP grid {pilot.mdp.shape} differs from the wind grid {wind.shape}")
        if goal is not None and tuple(int(g) for g in goal) != pilot.mdp.goal:
            raise InvalidParameterError(f"goal {list(goal)} differs from the MDP's goal {list(pilot.mdp.goal)}")
        goal = pilot.mdp.goal
        blocked = pilot.mdp.blocked if blocked is None else blocked
    elif isinstance(pilot, PathPilot):
        if goal is None:
            raise InvalidParameterError("a path pilot needs the goal cell: pass goal=(row, col)")
    else:
        raise InvalidParameterError(f"pilot must be a PolicyPilot or a PathPilot, got {type(pilot).__name__}")
    blocked = np.zeros(wind.shape, bool) if blocked is None else np.asarray(blocked, bool)
    if blocked.shape != wind.shape:
        raise InvalidParameterError(f"blocked must have shape {wind.shape}, got {blocked.shape}")
    start = _check_cell("start", start, wind, blocked)
    goal = _check_cell("goal", goal, wind, blocked)
    sim = _Simulation(wind, vehicle, pilot, start, goal, blocked, settings)
    if isinstance(pilot, PolicyPilot) and start != goal and sim.policy[sim.flat(start)] < 0:
        raise UnreachableGoalError(f"the policy has no action at the start cell {list(start)}; no flight can leave it")

    began = time.perf_counter()
    per_flight_bytes = 3 * 8 * wind.u_mps.size
    batch = max(1, int(settings.max_state_mb * 1e6 // per_flight_bytes))
    outcome, t_end, e_end, trajectories = [], [], [], []
    n_keep = int(settings.keep_trajectories)
    for first in range(0, n_flights, batch):
        n = min(batch, n_flights - first)
        if engine == "compiled":
            o, t, e, tr = _fly_compiled(sim, n, rng, max(0, n_keep - first))
        else:
            o, t, e, tr = _fly_reference(sim, n, rng, max(0, n_keep - first))
        outcome.append(o), t_end.append(t), e_end.append(e), trajectories.extend(tr)
    return FlightResults(
        outcome=np.concatenate(outcome),
        time_s=np.concatenate(t_end),
        energy_wh=np.concatenate(e_end),
        trajectories=tuple(trajectories),
        settings=settings,
        wall_s=time.perf_counter() - began,
    )
