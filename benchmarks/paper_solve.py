"""Paper-objective plan of a large grid: build the stencil, solve, extract the path.

Prints a table of wall-clock seconds per stage.  The kernel is compiled (or loaded from numba's
cache) by a warm-up solve on a small grid first, so the times are of the work itself.  The solve
is ``solve(mdp)`` — the method :func:`windpath.solvers.choose_method` picks — unless
``--method`` names one (e.g. ``value_iteration``, what the paper describes).

    python benchmarks/paper_solve.py [--sizes 128 256 512] [--method auto]
"""

from __future__ import annotations

import argparse
import os
import time

from windpath.objectives import PaperObjective, build_paper_mdp
from windpath.paths.walk import most_likely_path
from windpath.solvers import METHOD_CHOICES, solve
from windpath.vehicle.model import PAPER_VEHICLE
from windpath.wind.scenarios import get_scenario


def plan(size: int, method: str = "auto") -> dict:
    sc = get_scenario("paper-case2").with_grid(size, size)
    t0 = time.perf_counter()
    mdp = build_paper_mdp(sc.wind, PAPER_VEHICLE, sc.goal, PaperObjective())
    t1 = time.perf_counter()
    sol = solve(mdp, method)
    t2 = time.perf_counter()
    path = most_likely_path(mdp, sol, sc.start)
    t3 = time.perf_counter()
    return {
        "size": size, "build_s": t1 - t0, "solve_s": t2 - t1, "path_s": t3 - t2, "total_s": t3 - t0,
        "method": sol.method, "threads": sol.threads, "sweeps": sol.iterations,
        "evaluation_sweeps": sol.evaluation_sweeps, "ms_per_sweep": 1000 * (t2 - t1) / sol.iterations,
        "converged": sol.converged, "reached": path.reached,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[128, 256, 512])
    parser.add_argument("--method", choices=METHOD_CHOICES, default="auto")
    args = parser.parse_args()
    plan(16, args.method)  # warm-up: compile or load the kernels
    print(f"paper objective (Case 2 field rebuilt on n x n cells), {os.cpu_count()} CPUs\n")
    print("| grid | build (s) | method | threads | solve (s) | sweeps (full + eval) | solve ms per full sweep | path (s) "
          "| total (s) | converged | reached |")
    print("|---:|---:|:---|---:|---:|---:|---:|---:|---:|:---:|:---:|")
    for size in args.sizes:
        r = plan(size, args.method)
        print(
            f"| {size}² | {r['build_s']:.2f} | {r['method']} | {r['threads']} | {r['solve_s']:.3f} | "
            f"{r['sweeps']} + {r['evaluation_sweeps']} | {r['ms_per_sweep']:.1f} | "
            f"{r['path_s']:.3f} | {r['total_s']:.2f} | {r['converged']} | {r['reached']} |"
        )


if __name__ == "__main__":
    main()
