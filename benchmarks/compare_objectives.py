"""Time against energy: each objective's plan measured in both currencies, on the paper's winds.

Reproduces the comparison table of docs/objectives.md.  For the Skywalker X8 preset on the
paper's Case 1 and Case 2 winds (reconstructions), it plans with the time and the energy objective
(airspeed free among 7 values, or held at cruise) and evaluates every policy exactly
(:func:`windpath.objectives.evaluate_policy`) in both the time and the energy MDP built on the
same action set, so each plan's expected time and expected energy come from one model.

Run: python benchmarks/compare_objectives.py
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np

from windpath.evaluation.timing import straight_line
from windpath.objectives import (
    EnergyObjective,
    TimeObjective,
    build_energy_mdp,
    build_time_mdp,
    evaluate_policy,
)
from windpath.solvers import value_iteration
from windpath.vehicle.presets import get_preset
from windpath.wind.scenarios import get_scenario

SPEEDS = (13.0, 15.5, 18.0, 20.5, 23.0, 25.5, 28.0)
CRUISE_INDEX = SPEEDS.index(18.0)


def main() -> None:
    x8 = get_preset("skywalker-x8")
    print(f"vehicle {x8.name}: airspeeds {SPEEDS} m/s, cruise 18 m/s, P(18) = {x8.power_w(18.0):.1f} W")
    header = f"{'scenario':<12} {'plan':<28} {'E[time] s':>10} {'E[energy] Wh':>13} {'airspeed*':>10}"
    print(header)
    print("-" * len(header))
    print("* airspeed: the policy's airspeed averaged over all cells, m/s")
    for name in ("paper-case1", "paper-case2"):
        sc = get_scenario(name)
        t0 = time.perf_counter()
        time_mdp = build_time_mdp(sc.wind, x8, sc.goal, TimeObjective(airspeeds_mps=SPEEDS))
        energy_mdp = build_energy_mdp(sc.wind, x8, sc.goal, EnergyObjective(airspeeds_mps=SPEEDS))
        plans = {}
        for label, mdp, fixed in (
            ("time, airspeed free", time_mdp, False),
            ("time, cruise airspeed", time_mdp, True),
            ("energy, airspeed free", energy_mdp, False),
            ("energy, cruise airspeed", energy_mdp, True),
        ):
            if fixed:
                # only the cruise-speed actions: the others made unavailable
                rewards = np.full_like(mdp.rewards, -np.inf)
                block = slice(8 * CRUISE_INDEX, 8 * CRUISE_INDEX + 8)
                rewards[:, block] = mdp.rewards[:, block]
                mdp = dataclasses.replace(mdp, rewards=rewards)
            plans[label] = value_iteration(mdp, tolerance=1e-9).policy
        for label, policy in plans.items():
            t = -evaluate_policy(time_mdp, policy)[sc.start]
            e = -evaluate_policy(energy_mdp, policy)[sc.start]
            used = policy[policy >= 0]
            speed = float(np.mean(np.asarray(SPEEDS)[used // 8]))
            print(f"{name:<12} {label:<28} {t:>10.1f} {e:>13.2f} {speed:>10.1f}")
        sl = straight_line(sc.wind, x8, sc.start, sc.goal)
        sl_wh = x8.power_w(18.0) * sl.time_s / 3600
        print(f"{name:<12} {'straight line, cruise':<28} {sl.time_s:>10.1f} {sl_wh:>13.2f} {18.0:>10.1f}")
        print(f"{'':<12} (built and solved in {time.perf_counter() - t0:.1f} s)")


if __name__ == "__main__":
    main()
