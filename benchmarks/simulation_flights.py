"""Flights per second of the closed-loop simulation on paper-case2.

Policy following (the paper MDP's policy, heading model) and path following (the smoothed
shortest path on the mean wind), for 100, 1000 and 10000 flights.  Run:

    python benchmarks/simulation_flights.py
"""

from __future__ import annotations

import time

import numpy as np

from windpath.evaluation.simulation import (
    PathPilot,
    PolicyPilot,
    SimulationSettings,
    simulate_flights,
)
from windpath.objectives.paper import build_paper_mdp
from windpath.paths.baselines import shortest_path
from windpath.paths.smoothing import smooth_path
from windpath.solvers import value_iteration
from windpath.vehicle.model import Vehicle
from windpath.wind.scenarios import get_scenario

SIZES = (100, 1000, 10000)


def main() -> None:
    scenario = get_scenario("paper-case2")
    vehicle = Vehicle()
    mdp = build_paper_mdp(scenario.wind, vehicle, scenario.goal)
    pilots = {
        "policy (paper MDP, heading)": PolicyPilot(mdp, value_iteration(mdp)),
        "path (smoothed shortest)": PathPilot(
            smooth_path(
                scenario.wind, vehicle, shortest_path(scenario.wind, vehicle, scenario.start, scenario.goal).cells
            )
        ),
    }
    settings = SimulationSettings(dt_s=0.5, keep_trajectories=0)
    print(f"paper-case2, dt = {settings.dt_s} s, tau = {settings.correlation_time_s} s")
    print(f"{'pilot':<30} {'flights':>8} {'wall s':>8} {'flights/s':>10} {'arrived':>8} {'mean time s':>12}")
    for name, pilot in pilots.items():
        simulate_flights(
            scenario.wind,
            vehicle,
            pilot,
            scenario.start,
            scenario.goal,
            n_flights=10,
            rng=np.random.default_rng(0),
            settings=settings,
        )  # warm caches
        for n in SIZES:
            began = time.perf_counter()
            result = simulate_flights(
                scenario.wind,
                vehicle,
                pilot,
                scenario.start,
                scenario.goal,
                n_flights=n,
                rng=np.random.default_rng(1),
                settings=settings,
            )
            wall = time.perf_counter() - began
            print(
                f"{name:<30} {n:>8} {wall:>8.2f} {n / wall:>10.0f} {result.arrival_probability:>8.3f} "
                f"{result.mean_time_s:>12.1f}"
            )


if __name__ == "__main__":
    main()
