"""Speed of building and solving the cost objectives (time, energy, heading in the state).

Run: python benchmarks/bench_objectives.py [n]   (grid n x n, default 200)
"""

from __future__ import annotations

import sys
import time

from windpath.objectives import (
    EnergyObjective,
    TimeObjective,
    build_energy_mdp,
    build_time_mdp,
)
from windpath.objectives.heading import build_heading_mdp, heading_value_iteration
from windpath.solvers import value_iteration
from windpath.vehicle.presets import get_preset
from windpath.wind.scenarios import paper_case2_wind


def _timed(label, fn):
    t0 = time.perf_counter()
    out = fn()
    print(f"{label:<52} {time.perf_counter() - t0:8.2f} s")
    return out


def main(n: int = 200) -> None:
    wind = paper_case2_wind((n, n), 20_000.0 / n)
    x8 = get_preset("skywalker-x8")
    goal = (int(0.85 * n), int(0.8 * n))
    value_iteration(build_time_mdp(paper_case2_wind((8, 8)), x8, (6, 6)))  # compile the kernel first
    for model in ("track", "heading"):
        mdp = _timed(
            f"build time MDP {n}x{n}, {model}, 1 airspeed",
            lambda: build_time_mdp(wind, x8, goal, TimeObjective(action_model=model)),
        )
        sol = _timed("  value iteration", lambda: value_iteration(mdp))
        print(f"  {sol.iterations} sweeps, converged {sol.converged}")
    mdp = _timed(
        f"build energy MDP {n}x{n}, track, 5 airspeeds", lambda: build_energy_mdp(wind, x8, goal, EnergyObjective())
    )
    sol = _timed("  value iteration", lambda: value_iteration(mdp))
    print(f"  {sol.iterations} sweeps, converged {sol.converged}")
    m = max(n // 4, 8)
    small = paper_case2_wind((m, m), 20_000.0 / m)
    base = build_time_mdp(small, x8, (int(0.85 * m), int(0.8 * m)))
    hmdp = build_heading_mdp(base, x8, small.cell_size_m)
    sol = _timed(f"heading-in-state value iteration {m}x8x{m}", lambda: heading_value_iteration(hmdp))
    print(f"  {sol.iterations} sweeps, converged {sol.converged}")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 200)
