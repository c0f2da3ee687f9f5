"""`windpath paper` as a whole process: wall time, and the report's own numbers per case.

Each run is a fresh ``python`` process running the command line ``windpath paper --out DIR
--quiet`` (interpreter start-up, imports, numba's cache loads, the three cases with their
Monte-Carlo flights, the figures and the sensitivity table).  One untimed run first warms the
caches (numba's compiled kernels, the OS's file cache); the timed runs follow.

    python benchmarks/paper_command.py                  # 3 timed runs, 500 flights per planner and case
    python benchmarks/paper_command.py --runs 5 --flights 200
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import tempfile
from pathlib import Path

from machine import speed_index_s, speed_note  # noqa: E402  (benchmarks/ is this script's folder)
from plan_process import SRC, run_windpath  # noqa: E402

CASES = ("case1", "case2", "case3")


def run_once(out_dir: str, flights: int, seed: int, src: Path = SRC) -> float:
    """Wall seconds of one ``windpath paper`` process (of the source tree ``src``) writing into ``out_dir``."""
    return run_windpath(["paper", "--out", out_dir, "--quiet", "--flights", str(flights), "--seed", str(seed)], src)


def _case_numbers(record: dict) -> dict:
    """The numbers of one case of report.json a reader checks first."""
    planners = record.get("planners") or {}
    timed = {name: p["mc_mean_time_s"] for name, p in planners.items() if p["mc_mean_time_s"] is not None}
    best = min(timed, key=timed.get) if timed else None
    return {
        "efficiency_pct": record["efficiency_pct"],
        "path_time_s": record["path_time_s"],
        "straight_line_time_s": record["straight_line_time_s"],
        "solve_s": record["solve_s"],
        "mc_flights": max((p["mc_flights"] for p in planners.values()), default=0),
        "mc_best": best,
        "mc_best_mean_time_s": timed.get(best),
    }


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3, help="timed runs after the warm-up (at least 1)")
    parser.add_argument("--flights", type=int, default=500, help="Monte-Carlo flights per planner and case")
    parser.add_argument("--seed", type=int, default=2012)
    args = parser.parse_args(argv)
    if args.runs < 1:
        parser.error("--runs must be at least 1")
    speed_before = speed_index_s()
    with tempfile.TemporaryDirectory(prefix="windpath-paper-") as tmp:
        run_once(os.path.join(tmp, "warm-up"), args.flights, args.seed)  # untimed
        walls = [run_once(os.path.join(tmp, f"run{k}"), args.flights, args.seed) for k in range(args.runs)]
        with open(os.path.join(tmp, "run0", "report.json"), encoding="utf-8") as fh:
            report = json.load(fh)
    result = {
        "flights": args.flights,
        "wall_s": walls,
        "cases": {key: _case_numbers(report["cases"][key]) for key in CASES},
        "speed_index_s": (speed_before, speed_index_s()),
    }
    print(markdown(result))
    return result


def _fmt(x, digits: int = 3) -> str:
    return "—" if x is None else f"{x:.{digits}f}"


def markdown(result: dict) -> str:
    """The result of :func:`main` as a Markdown section body."""
    walls = result["wall_s"]
    summary = (
        f"`windpath paper --quiet`, {result['flights']} Monte-Carlo flights per planner and case, as a whole "
        f"process after one untimed warm-up: best {min(walls):.2f} s, median {statistics.median(walls):.2f} s "
        f"of {len(walls)} runs ({', '.join(f'{w:.2f}' for w in walls)} s)."
    )
    lines = [
        summary,
        "",
        "| case | efficiency (Eq. 17) % | MDP path s | straight line s | solve s | MC flights | best MC mean time s |",
        "|---|---:|---:|---:|---:|---:|---|",
    ]
    for key, c in result["cases"].items():
        best = f"{_fmt(c['mc_best_mean_time_s'], 1)} ({c['mc_best']})" if c["mc_best"] else "—"
        lines.append(
            f"| {key} | {_fmt(c['efficiency_pct'])} | {_fmt(c['path_time_s'], 1)} | "
            f"{_fmt(c['straight_line_time_s'], 1)} | {_fmt(c['solve_s'], 4)} | {c['mc_flights']} | {best} |"
        )
    if "speed_index_s" in result:
        lines += ["", speed_note(*result["speed_index_s"])]
    return "\n".join(lines)


if __name__ == "__main__":
    main()
