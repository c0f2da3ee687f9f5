"""Paper-objective plan of a large grid: build the stencil, solve, extract the path.

Prints a table of wall-clock seconds per stage.  The kernel is compiled (or loaded from numba's
cache) by a warm-up solve on a small grid first, so the times are of the work itself.

    python benchmarks/paper_solve.py [--sizes 128 256 512]
"""

from __future__ import annotations

import argparse
import os
import time

from windpath.objectives import PaperObjective, build_paper_mdp
from windpath.paths.walk import most_likely_path
from windpath.solvers import value_iteration
from windpath.vehicle.model import PAPER_VEHICLE
from windpath.wind.scenarios import get_scenario


def plan(size: int) -> dict:
    sc = get_scenario("paper-case2").with_grid(size, size)
    t0 = time.perf_counter()
    mdp = build_paper_mdp(sc.wind, PAPER_VEHICLE, sc.goal, PaperObjective())
    t1 = time.perf_counter()
    sol = value_iteration(mdp)
    t2 = time.perf_counter()
    path = most_likely_path(mdp, sol, sc.start)
    t3 = time.perf_counter()
    return {
        "size": size, "build_s": t1 - t0, "solve_s": t2 - t1, "path_s": t3 - t2, "total_s": t3 - t0,
        "sweeps": sol.iterations, "ms_per_sweep": 1000 * (t2 - t1) / sol.iterations,
        "converged": sol.converged, "reached": path.reached,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[128, 256, 512])
    args = parser.parse_args()
    plan(16)  # warm-up: compile or load the kernels
    print(f"paper objective (Case 2 field rebuilt on n x n cells), {os.cpu_count()} CPUs\n")
    print("| grid | build (s) | solve (s) | sweeps | ms/sweep | path (s) | total (s) | converged | reached |")
    print("|---:|---:|---:|---:|---:|---:|---:|:---:|:---:|")
    for size in args.sizes:
        r = plan(size)
        print(
            f"| {size}² | {r['build_s']:.2f} | {r['solve_s']:.2f} | {r['sweeps']} | {r['ms_per_sweep']:.1f} | "
            f"{r['path_s']:.3f} | {r['total_s']:.2f} | {r['converged']} | {r['reached']} |"
        )


if __name__ == "__main__":
    main()
