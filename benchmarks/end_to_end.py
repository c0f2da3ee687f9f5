"""A time-objective plan end to end — wind, MDP build, solve, path — with its peak memory.

The MDP is :func:`windpath.objectives.time.build_time_mdp` (defaults), solved by policy iteration,
and the path is :func:`windpath.paths.walk.most_likely_path`.  Each size runs in a fresh process so
that its peak resident memory (``ru_maxrss``) is its own; the peak is read after the build and
at the end.

    python benchmarks/end_to_end.py                     # 256² and 1024², each in a subprocess
    python benchmarks/end_to_end.py --large             # adds 4096² (about 6 GB of MDP)
    python benchmarks/end_to_end.py --one 1024          # the child: prints one JSON line
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
DEFAULT_SIZES = (256, 1024)
LARGE_SIZE = 4096


def _peak_mb() -> float:
    from problems import peak_rss_mb

    return peak_rss_mb()


def run_one(n: int, method: str) -> dict:
    started = time.perf_counter()
    from problems import TIME_OBJECTIVE_NAME, scenario, time_mdp, timed
    from windpath.paths.walk import most_likely_path
    from windpath.solvers import solve

    import_s = time.perf_counter() - started
    sc, wind_s = timed(scenario, n)
    mdp, build_s = timed(time_mdp, sc.wind, sc.goal)
    peak_after_build_mb = _peak_mb()
    sol, solve_s = timed(solve, mdp, method)
    path, path_s = timed(most_likely_path, mdp, sol, sc.start)
    return {
        "n": n,
        "method": method,
        "objective": TIME_OBJECTIVE_NAME,
        "import_s": import_s,
        "wind_s": wind_s,
        "build_s": build_s,
        "solve_s": solve_s,
        "path_s": path_s,
        "total_s": build_s + solve_s + path_s,
        "full_sweeps": sol.iterations,
        "evaluation_sweeps": sol.evaluation_sweeps,
        "converged": sol.converged,
        "reached": path.reached,
        "path_cells": len(path),
        "mdp_mb": (mdp.transitions.nbytes + mdp.rewards.nbytes) / 2**20,
        "peak_after_build_mb": peak_after_build_mb,
        "peak_rss_mb": _peak_mb(),
    }


def run_in_subprocess(n: int, method: str, timeout_s: float = 3600) -> dict:
    out = subprocess.run(
        [sys.executable, os.path.join(HERE, "end_to_end.py"), "--one", str(n), "--method", method],
        capture_output=True, text=True, timeout=timeout_s, cwd=HERE, check=False,
    )
    if out.returncode != 0:
        error = out.stderr.strip().splitlines()[-1] if out.stderr.strip() else f"exit {out.returncode}"
        return {"n": n, "method": method, "error": error}
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv=None) -> list[dict]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=list(DEFAULT_SIZES))
    parser.add_argument("--large", action="store_true", help=f"add the {LARGE_SIZE} x {LARGE_SIZE} plan")
    parser.add_argument("--method", default="policy_iteration")
    parser.add_argument("--one", type=int, help="run one size in this process and print JSON")
    args = parser.parse_args(argv)
    if args.one:
        print(json.dumps(run_one(args.one, args.method)))
        return []
    sizes = list(args.sizes) + ([LARGE_SIZE] if args.large and LARGE_SIZE not in args.sizes else [])
    rows = [run_in_subprocess(n, args.method) for n in sizes]
    for row in rows:
        print(json.dumps(row))
    return rows


if __name__ == "__main__":
    main()
