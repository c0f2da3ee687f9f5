"""A time-objective plan end to end — wind, MDP build, solve, path — with its peak memory.

Each size runs in a fresh process so that its peak resident memory is its own.

    python benchmarks/end_to_end.py --sizes 256 1024          # each in a subprocess
    python benchmarks/end_to_end.py --one 1024                # the child: prints one JSON line
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))


def run_one(n: int, method: str, builder: str) -> dict:
    started = time.perf_counter()
    from windpath.paths import most_likely_path
    from windpath.solvers import solve

    from problems import scenario, time_mdp, time_objective_name, timed

    import_s = time.perf_counter() - started
    sc, wind_s = timed(scenario, n)
    mdp, build_s = timed(time_mdp, sc.wind, sc.goal, builder)
    sol, solve_s = timed(solve, mdp, method)
    path, path_s = timed(most_likely_path, mdp, sol, sc.start)
    return {
        "n": n,
        "method": method,
        "objective": time_objective_name(builder),
        "import_s": import_s,
        "wind_s": wind_s,
        "build_s": build_s,
        "solve_s": solve_s,
        "path_s": path_s,
        "total_s": wind_s + build_s + solve_s + path_s,
        "full_sweeps": sol.iterations,
        "evaluation_sweeps": sol.evaluation_sweeps,
        "converged": sol.converged,
        "reached": path.reached,
        "path_cells": len(path),
        "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
    }


def run_in_subprocess(n: int, method: str, builder: str, timeout_s: float = 3600) -> dict:
    out = subprocess.run(
        [sys.executable, os.path.join(HERE, "end_to_end.py"), "--one", str(n), "--method", method,
         "--builder", builder],
        capture_output=True, text=True, timeout=timeout_s, cwd=HERE, check=False,
    )
    if out.returncode != 0:
        return {"n": n, "method": method, "objective": builder, "error": out.stderr.strip().splitlines()[-1] if out.stderr else "failed"}
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv=None) -> list[dict]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[256, 1024])
    parser.add_argument("--method", default="policy_iteration")
    parser.add_argument("--builder", choices=["time", "track"], default="time",
                        help="time: the time objective's builder; track: the lighter track model")
    parser.add_argument("--one", type=int, help="run one size in this process and print JSON")
    args = parser.parse_args(argv)
    if args.one:
        print(json.dumps(run_one(args.one, args.method, args.builder)))
        return []
    rows = [run_in_subprocess(n, args.method, args.builder) for n in args.sizes]
    for row in rows:
        print(json.dumps(row))
    return rows


if __name__ == "__main__":
    main()
