"""Sweeps and seconds each solver needs on the same MDP (and the answers' agreement).

The γ = 1 time objective by default, the paper's discounted objective (γ = 0.95) with
``--objective paper``.  The last row is what ``solve(mdp)`` runs by itself (the method
:func:`windpath.solvers.choose_method` picks).

    python benchmarks/sweeps_to_converge.py --sizes 128 256 [--objective paper]
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from problems import paper_mdp, scenario, time_mdp
from windpath.solvers import solve

#: (label, method, keywords); value iteration from zero is the reference
ALGORITHMS = [
    ("value iteration (Jacobi, zero start)", "value_iteration", {}),
    ("Gauss-Seidel, 4 orders, zero start", "gauss_seidel", {"start": "zero"}),
    ("Gauss-Seidel, 4 orders, fail-value start", "gauss_seidel", {"start": "fail"}),
    ("Gauss-Seidel, 4 orders, Dijkstra start", "gauss_seidel", {"start": "shortest_path"}),
    ("modified policy iteration, Dijkstra start", "policy_iteration", {"start": "shortest_path"}),
    ("default: solve(mdp), method chosen by choose_method", "auto", {}),
]

#: the discounted paper objective has no Dijkstra start (positive rewards)
PAPER_ALGORITHMS = [
    ("value iteration (Jacobi, zero start)", "value_iteration", {}),
    ("Gauss-Seidel, 4 orders, zero start", "gauss_seidel", {"start": "zero"}),
    ("Gauss-Seidel, 4 orders, fail-value start", "gauss_seidel", {"start": "fail"}),
    ("modified policy iteration, zero start", "policy_iteration", {"start": "zero"}),
    ("default: solve(mdp), method chosen by choose_method", "auto", {}),
]


def measure(n: int, tolerance: float = 1e-6, max_iter: int = 100_000, skip_vi_above: int = 512,
            objective: str = "time") -> list[dict]:
    sc = scenario(n)
    mdp = (paper_mdp if objective == "paper" else time_mdp)(sc.wind, sc.goal)
    solve(mdp, "gauss_seidel", max_iter=1)  # compile / load the kernels outside the timings
    solve(mdp, "policy_iteration", max_iter=1)
    rows, reference = [], None
    for label, method, kw in PAPER_ALGORITHMS if objective == "paper" else ALGORITHMS:
        if method == "value_iteration" and n > skip_vi_above:
            continue
        sol = solve(mdp, method, tolerance=tolerance, max_iter=max_iter, **kw)
        if reference is None:
            reference = sol
        rows.append({
            "n": n,
            "objective": objective,
            "algorithm": label,
            "method": sol.method,
            "start": sol.start,
            "threads": sol.threads,
            "full_sweeps": sol.iterations,
            "evaluation_sweeps": sol.evaluation_sweeps,
            "solve_s": sol.solve_s,
            "converged": sol.converged,
            "max_abs_diff_vs_first_s": float(np.abs(sol.values - reference.values).max()),
        })
    return rows


def main(argv=None) -> list[dict]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[128, 256, 512])
    parser.add_argument("--tolerance", type=float, default=1e-6)
    parser.add_argument("--objective", choices=["time", "paper"], default="time")
    args = parser.parse_args(argv)
    rows = [r for n in args.sizes for r in measure(n, args.tolerance, objective=args.objective)]
    for row in rows:
        print(json.dumps(row))
    return rows


if __name__ == "__main__":
    main()
