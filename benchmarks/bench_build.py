"""Build time and peak memory of the time-objective MDP: the compiled builder against the numpy reference.

Each (builder, size) runs in a fresh process, so ``ru_maxrss`` is that build's own peak.  "cold" is
the first build in the process (it includes loading the compiled kernels from numba's cache),
"warm" a second build of the same MDP (compiled builder only).  "peak extra" is the peak resident
memory minus the resident memory just before the first build, "MDP" the size of the result.

    python benchmarks/bench_build.py                          # compiled 256² and 1024², reference 256²
    python benchmarks/bench_build.py --reference-sizes 256 1024   # the reference at 1024² takes > 1 min, 3.4 GB
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))


def _rss_mb() -> float:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20


def run_one(n: int, builder: str) -> dict:
    import numpy as np

    from problems import VEHICLE, scenario
    from windpath.objectives.cost_mdp import build_cost_mdp_reference
    from windpath.objectives.time import build_time_mdp

    sc = scenario(n)
    before_mb = _rss_mb()

    def build():
        if builder == "compiled":
            return build_time_mdp(sc.wind, VEHICLE, sc.goal)
        return build_cost_mdp_reference(
            sc.wind, VEHICLE, sc.goal, airspeeds_mps=np.array([VEHICLE.airspeed_mps]), action_model="track",
            sigma_source="wind", sigma_omega_deg=20.0, leg_cost=lambda speed, legs: legs, fail_cost=None,
            discount=1.0, blocked=None, objective="time",
        )

    start = time.perf_counter()
    mdp = build()
    cold_s = time.perf_counter() - start
    warm_s = None
    if builder == "compiled":
        del mdp
        start = time.perf_counter()
        mdp = build()
        warm_s = time.perf_counter() - start
    from problems import peak_rss_mb

    peak_mb = peak_rss_mb()
    return {
        "n": n,
        "builder": builder,
        "cold_s": cold_s,
        "warm_s": warm_s,
        "mdp_mb": (mdp.transitions.nbytes + mdp.rewards.nbytes) / 2**20,
        "rss_before_mb": before_mb,
        "peak_rss_mb": peak_mb,
        "peak_extra_mb": peak_mb - before_mb,
    }


def run_in_subprocess(n: int, builder: str, timeout_s: float = 3600) -> dict:
    out = subprocess.run(
        [sys.executable, os.path.join(HERE, "bench_build.py"), "--one", str(n), "--builder", builder],
        capture_output=True, text=True, timeout=timeout_s, cwd=HERE, check=False,
    )
    if out.returncode != 0:
        error = out.stderr.strip().splitlines()[-1] if out.stderr.strip() else f"exit {out.returncode}"
        return {"n": n, "builder": builder, "error": error}
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv=None) -> list[dict]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="*", default=[256, 1024], help="sizes for the compiled builder")
    parser.add_argument("--reference-sizes", type=int, nargs="*", default=[256], help="sizes for the numpy reference")
    parser.add_argument("--one", type=int, help="run one size in this process and print JSON")
    parser.add_argument("--builder", choices=["compiled", "reference"], default="compiled")
    args = parser.parse_args(argv)
    if args.one:
        print(json.dumps(run_one(args.one, args.builder)))
        return []
    rows = [run_in_subprocess(n, "reference") for n in args.reference_sizes]
    rows += [run_in_subprocess(n, "compiled") for n in args.sizes]
    for row in rows:
        print(json.dumps(row))
    return rows


if __name__ == "__main__":
    main()
