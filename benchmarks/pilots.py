"""How the way a plan is flown changes what it costs: simulated flights per pilot.

On the paper's Cases 1 and 2 (reconstructed fields, σ of wind speed 1.5 m/s and of direction
10°), 1000 closed-loop flights per pilot with common random numbers (the same seed for every
pilot).  Prints mean time and energy and the arrival probability.

    python benchmarks/pilots.py [--flights 1000] [--seed 0]
"""

from __future__ import annotations

import argparse

import numpy as np

from windpath.evaluation.simulation import (
    PathPilot,
    PolicyPilot,
    rehearsed_aim_pilot,
    simulate_flights,
)
from windpath.objectives import PaperObjective, build_paper_mdp
from windpath.objectives.time import build_time_mdp
from windpath.paths.baselines import shortest_path
from windpath.paths.smoothing import smooth_path
from windpath.solvers import value_iteration
from windpath.vehicle.model import PAPER_VEHICLE
from windpath.wind.scenarios import get_scenario


def pilots(sc):
    wind, v = sc.wind, PAPER_VEHICLE
    paper = build_paper_mdp(wind, v, sc.goal, PaperObjective())
    paper_sol = value_iteration(paper)
    time_mdp = build_time_mdp(wind, v, sc.goal)
    time_sol = value_iteration(time_mdp)
    best = shortest_path(wind, v, sc.start, sc.goal)
    yield "straight line (path pilot)", PathPilot(wind.cell_centre_m(np.array([sc.start, sc.goal])))
    yield "paper MDP, heading held (as published)", PolicyPilot(paper, paper_sol)
    yield "time MDP, track to next cell", PolicyPilot(time_mdp, time_sol, "track")
    yield "time MDP, aim by walk string pulling", PolicyPilot.with_walk_lookahead(time_mdp, time_sol, wind, v.airspeed_mps)
    yield "time MDP, aim on values", PolicyPilot.with_value_lookahead(time_mdp, time_sol, wind, v)
    pilot, rule = rehearsed_aim_pilot(time_mdp, time_sol, wind, v, sc.start)
    yield f"time MDP, aim rule rehearsed in the mean wind ({rule}; default)", pilot
    yield "shortest path, smoothed (path pilot)", PathPilot(smooth_path(wind, v, best.cells))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--flights", type=int, default=1000)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    print(f"{args.flights} flights per pilot, seed {args.seed} (common random numbers)\n")
    print("| case | pilot | arrival | mean time (s) | p5 / p50 / p95 time (s) | mean energy (Wh) |")
    print("|---|---|---:|---:|---:|---:|")
    for name in ("paper-case1", "paper-case2"):
        sc = get_scenario(name)
        for label, pilot in pilots(sc):
            r = simulate_flights(
                sc.wind, PAPER_VEHICLE, pilot, sc.start, sc.goal, n_flights=args.flights,
                rng=np.random.default_rng(args.seed),
            )
            p5, p50, p95 = r.time_percentiles_s
            print(
                f"| {name} | {label} | {r.arrival_probability:.3f} | {r.mean_time_s:.1f} | "
                f"{p5:.0f} / {p50:.0f} / {p95:.0f} | {r.mean_energy_wh:.2f} |"
            )


if __name__ == "__main__":
    main()
