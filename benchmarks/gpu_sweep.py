"""Value-iteration sweeps through the JAX backend against the numba CPU kernel.

Runs on whatever device JAX finds (a GPU with a CUDA jaxlib, else the CPU), on the same MDP, a
fixed number of sweeps each (best of three runs), and checks that the values agree.

    python benchmarks/gpu_sweep.py --sizes 256 512
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from problems import paper_mdp, scenario
from windpath.solvers import value_iteration
from windpath.solvers.backends import jax_available


def measure(n: int, sweeps: int = 50) -> dict:
    from windpath.solvers.backends.jax_backend import device_name

    sc = scenario(n)
    mdp = paper_mdp(sc.wind, sc.goal)
    value_iteration(mdp, max_iter=1)
    value_iteration(mdp, max_iter=sweeps, tolerance=1e-300, backend="jax")  # compile for these shapes
    cpu = min((value_iteration(mdp, max_iter=sweeps, tolerance=1e-300) for _ in range(3)), key=lambda s: s.solve_s)
    jax_sol = min(
        (value_iteration(mdp, max_iter=sweeps, tolerance=1e-300, backend="jax") for _ in range(3)),
        key=lambda s: s.solve_s,
    )
    return {
        "n": n,
        "device": device_name(),
        "sweeps": sweeps,
        "numba_ms_per_sweep": cpu.solve_s / sweeps * 1e3,
        "jax_ms_per_sweep": jax_sol.solve_s / sweeps * 1e3,  # includes the host-device copies
        "max_abs_diff": float(np.abs(cpu.values - jax_sol.values).max()),
    }


def main(argv=None) -> list[dict]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[256, 512, 1024])
    parser.add_argument("--sweeps", type=int, default=50)
    args = parser.parse_args(argv)
    if not jax_available():
        print(json.dumps({"skipped": "JAX is not installed (pip install windpath[jax])"}))
        return []
    rows = [measure(n, args.sweeps) for n in args.sizes]
    for row in rows:
        print(json.dumps(row))
    return rows


if __name__ == "__main__":
    main()
