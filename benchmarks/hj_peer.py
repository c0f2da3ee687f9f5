"""The hj_reachability peer: Zermelo's problem in the shear u = s*y by multi-time reachability.

Set up as OceanPlatformControl's HJ planner (``HJPlannerBase``, direction
"multi-time-reach-back") sets up its 2-D platform:

* the initial set is a small disc around the goal (radius r = ``radius_cells`` cells; the
  planner's own note asks for a radius above the grid spacing), the initial value
  max(|x - goal| - r, 0), the planner's multi-time initial value, here divided by the airspeed
  (see :class:`Peer`);
* the HJ PDE is solved backwards over the horizon with WENO3 and TVD-RK3 (accuracy "high", the
  planner's default), local-local Lax-Friedrichs dissipation and the value kept at
  ``n_times + 1`` times (the planner's 199 intervals);
* the multi-time Hamiltonian post-processor pins dV/dt inside the initial set, so that V(x, 0)
  + horizon is the earliest arrival time T(x) at the disc from every x at once;
* the optimal control u* = -V grad T / |grad T| (the gradient from WENO3 one-sided
  derivatives, averaged, bilinearly interpolated, as the planner's ``get_opt_ctrl_from_values``
  does) is flown forward from the start with RK4 until the track enters the disc; a last
  straight leg then joins the disc to the goal.

Differences from the ocean planner, none of which change the answer: the PDE is solved in metres
and seconds (the ocean planner non-dimensionalises space and time first), and the wind is the
analytic shear rather than an interpolated current file; the platform's control is a disc of
radius V (the planner parametrises it by magnitude and angle, with the same extreme point).

Run as a script (so the benchmark can use any interpreter that has hj_reachability):

    python benchmarks/hj_peer.py --n 121 --horizon-s 3500

prints one JSON object: the warm solve-and-extract seconds, the cold (compiling) seconds, the
flown track (metres) and T(start), the time to the disc read off the value function.  JAX runs on the CPU
unless JAX_PLATFORMS says otherwise.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time

os.environ.setdefault("JAX_PLATFORMS", "cpu")

import hj_reachability as hj
import jax
import jax.numpy as jnp
import numpy as np
from hj_reachability.finite_differences import upwind_first


class ShearPlatform(hj.ControlAndDisturbanceAffineDynamics):
    """dx/dt = (s*y, 0) + u, |u| <= V: a vehicle of airspeed V in the shear u = s*y."""

    def __init__(self, shear_per_s: float, airspeed_mps: float):
        self.shear_per_s = float(shear_per_s)
        self.airspeed_mps = float(airspeed_mps)
        super().__init__(
            control_mode="min",  # reach the goal as early as possible: descend the value
            disturbance_mode="max",
            control_space=hj.sets.Ball(jnp.zeros(2), self.airspeed_mps),
            disturbance_space=hj.sets.Ball(jnp.zeros(2), 0.0),  # no disturbance (d_max = 0)
        )

    def open_loop_dynamics(self, state, time):
        return jnp.array([self.shear_per_s * state[1], 0.0])

    def control_jacobian(self, state, time):
        return jnp.eye(2)

    def disturbance_jacobian(self, state, time):
        return jnp.eye(2)


def multi_time_postprocessor(target_mask):
    """The multi-time reach-back post-processor: inside the target, V falls 1 s per second back.

    hj_reachability applies it to time_direction * H; the solver's dV/dt is minus it, so -1
    makes V decrease by |dt| per backward step inside the initial set and the value keeps the
    earliest arrival time everywhere else (OceanPlatformControl's ``multi_reach_step``).
    """

    def postprocess(signed_hamiltonian):
        return jnp.where(target_mask, -1.0, signed_hamiltonian)

    return postprocess


class Peer:
    """One problem's compiled pieces; :meth:`solve_and_extract` is what the benchmark times.

    The dynamics and the solver settings are static arguments of hj.solve's jit: they are made
    once, so a second call reuses the compiled program (the warm run).
    """

    def __init__(self, n, domain_m, start_m, goal_m, shear_per_s, airspeed_mps, horizon_s,
                 *, n_times=199, radius_cells=2.0, dt_cells=0.25):
        self.n = int(n)
        self.start = np.asarray(start_m, float)
        self.goal = np.asarray(goal_m, float)
        self.horizon_s = float(horizon_s)
        self.n_times = int(n_times)
        self.dynamics = ShearPlatform(shear_per_s, airspeed_mps)
        self.grid = hj.Grid.from_lattice_parameters_and_boundary_conditions(
            hj.sets.Box(jnp.zeros(2), jnp.asarray(domain_m, dtype=jnp.float32)), (self.n, self.n)
        )
        spacing = float(self.grid.spacings[0])
        self.radius_m = radius_cells * spacing
        # The ocean planner's multi-time initial value is max(signed distance, 0): flat inside the
        # disc, so its interior (where V only falls with time) has no slope to leak out of it.
        # It solves in non-dimensional space and time, which makes the distance outside and the
        # time levels that leave the disc commensurate; here the distance is counted in seconds
        # of still-air flight for the same effect.
        distance = jnp.linalg.norm(self.grid.states - jnp.asarray(self.goal), axis=-1) - self.radius_m
        self.initial_values = jnp.maximum(distance, 0.0) / airspeed_mps
        self.settings = hj.SolverSettings.with_accuracy(
            "high",
            artificial_dissipation_scheme=hj.artificial_dissipation.local_local_lax_friedrichs,
            hamiltonian_postprocessor=multi_time_postprocessor(self.initial_values <= 0),
        )
        max_speed = airspeed_mps + abs(shear_per_s) * float(np.max(domain_m))
        self.dt_s = dt_cells * spacing / max_speed
        self.max_steps = math.ceil(2.0 * self.horizon_s / self.dt_s)
        self._fly = jax.jit(self._fly_impl)

    def _fly_impl(self, grad_t, x0):
        """RK4 from x0 under u* = -V grad T / |grad T| until inside the disc; (track, steps)."""
        grid, dyn, goal = self.grid, self.dynamics, jnp.asarray(self.goal, dtype=jnp.float32)

        def velocity(x):
            g = grid.interpolate(grad_t, x)
            u = -dyn.airspeed_mps * g / jnp.maximum(jnp.linalg.norm(g), 1e-12)
            return dyn.open_loop_dynamics(x, 0.0) + u

        def rk4(x):
            h = self.dt_s
            k1 = velocity(x)
            k2 = velocity(x + 0.5 * h * k1)
            k3 = velocity(x + 0.5 * h * k2)
            k4 = velocity(x + h * k3)
            return x + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)

        def running(carry):
            k, x, _ = carry
            return (k < self.max_steps) & (jnp.linalg.norm(x - goal) > self.radius_m) & jnp.all(jnp.isfinite(x))

        def step(carry):
            k, x, track = carry
            x = rk4(x)
            return k + 1, x, track.at[k + 1].set(x)

        track = jnp.full((self.max_steps + 1, 2), jnp.nan, dtype=jnp.float32).at[0].set(x0)
        k, _, track = jax.lax.while_loop(running, step, (0, jnp.asarray(x0, dtype=jnp.float32), track))
        return track, k

    def solve_and_extract(self) -> dict:
        """Backward multi-time solve, T(x), grad T, the flight; the track ends at the goal."""
        t0 = time.perf_counter()
        times = jnp.linspace(0.0, -self.horizon_s, self.n_times + 1)
        values = hj.solve(self.settings, self.dynamics, self.grid, times, self.initial_values, progress_bar=False)
        arrival = values[-1] + self.horizon_s  # T(x): V at the earliest time, plus the horizon
        grad_t = self.grid.grad_values(arrival, upwind_scheme=upwind_first.WENO3)
        track, steps = self._fly(grad_t, jnp.asarray(self.start, dtype=jnp.float32))
        track = np.asarray(track, dtype=np.float64)[: int(steps) + 1]
        t_start = float(self.grid.interpolate(arrival, jnp.asarray(self.start, dtype=jnp.float32)))
        elapsed = time.perf_counter() - t0
        points, reached = _join_goal(track, self.goal, self.radius_m)
        return {
            "seconds": elapsed,
            "points_m": points.tolist(),
            "reached": reached,
            "steps": int(steps),
            "value_to_disc_s": t_start,
            "radius_m": self.radius_m,
        }


def _join_goal(track: np.ndarray, goal: np.ndarray, radius_m: float):
    """Cut the track where it first enters the disc and add the goal: ((m, 2) points, reached)."""
    track = track[np.all(np.isfinite(track), axis=1)]
    dist = np.hypot(*(track - goal).T)
    inside = np.flatnonzero(dist <= radius_m)
    if inside.size == 0 or inside[0] == 0:
        return track, bool(inside.size)
    k = inside[0]
    a, b = track[k - 1], track[k]
    # the point of the last step on the disc's edge: |a + s (b - a) - goal| = r, s in [0, 1]
    d, f = b - a, a - goal
    qa, qb, qc = d @ d, 2 * (f @ d), f @ f - radius_m**2
    s = (-qb - math.sqrt(max(qb * qb - 4 * qa * qc, 0.0))) / (2 * qa)
    edge = a + min(max(s, 0.0), 1.0) * d
    return np.vstack([track[:k], edge, goal]), True


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, required=True, help="grid nodes per side")
    ap.add_argument("--domain-m", type=float, nargs=2, default=(60_000.0, 60_000.0))
    ap.add_argument("--start-m", type=float, nargs=2, default=(50_000.0, 5_000.0))
    ap.add_argument("--goal-m", type=float, nargs=2, default=(20_000.0, 50_000.0))
    ap.add_argument("--shear", type=float, default=2e-4, help="s of u = s*y, 1/s")
    ap.add_argument("--airspeed", type=float, default=20.0)
    ap.add_argument("--horizon-s", type=float, required=True, help="reach-back horizon, s")
    ap.add_argument("--n-times", type=int, default=199, help="time intervals at which the value is kept")
    ap.add_argument("--radius-cells", type=float, default=2.0, help="radius of the goal disc, cells")
    args = ap.parse_args(argv)
    peer = Peer(args.n, args.domain_m, args.start_m, args.goal_m, args.shear, args.airspeed, args.horizon_s,
                n_times=args.n_times, radius_cells=args.radius_cells)
    t0 = time.perf_counter()
    peer.solve_and_extract()  # compiles hj.solve and the flight
    cold_s = time.perf_counter() - t0
    result = peer.solve_and_extract()
    result.update(cold_s=cold_s, n=args.n, n_times=args.n_times, horizon_s=args.horizon_s,
                  jax=jax.__version__, hj_reachability=hj.__version__, device=str(jax.devices()[0]))
    json.dump(result, sys.stdout)
    sys.stdout.write("\n")
    return result


if __name__ == "__main__":
    main()
