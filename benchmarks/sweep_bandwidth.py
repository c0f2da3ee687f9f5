"""Time of one value-iteration sweep against the time to stream its transition masses once.

The sweep reads rows x A x 8 x cols float32 masses once (everything else is ~1/8 of that and
mostly cached), so a sweep cannot beat the time to read those bytes at the machine's streaming
bandwidth.  The bandwidth is measured here, on the same array, as the faster of a multi-threaded
numba sum and numpy's sum.

    python benchmarks/sweep_bandwidth.py --sizes 256 512 1024
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from problems import best_of, paper_mdp, scenario
from windpath.solvers.kernels import bellman_sweep, stream_sum
from windpath.solvers.start import initial_values, padded_values


def measure(n: int, repeats: int = 20) -> dict:
    sc = scenario(n)
    mdp = paper_mdp(sc.wind, sc.goal)  # 8 actions; the sweep's cost does not depend on the objective
    flat = mdp.transitions.reshape(-1)
    read_s = min(best_of(stream_sum, repeats, flat), best_of(np.sum, repeats, flat))
    vpad = padded_values(mdp, initial_values(mdp))
    out = vpad.copy()
    policy = np.empty(mdp.shape, np.int64)
    fixed = mdp.terminal_mask()
    sweep_s = best_of(
        bellman_sweep, repeats, mdp.transitions, mdp.rewards, vpad, mdp.discount, fixed, mdp.fail_value, out, policy
    )
    return {
        "n": n,
        "actions": mdp.n_actions,
        "mass_mb": flat.nbytes / 1e6,
        "bandwidth_gbps": flat.nbytes / read_s / 1e9,
        "read_ms": read_s * 1e3,
        "sweep_ms": sweep_s * 1e3,
        "ratio": sweep_s / read_s,
    }


def main(argv=None) -> list[dict]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[256, 512, 1024])
    parser.add_argument("--repeats", type=int, default=20)
    args = parser.parse_args(argv)
    rows = [measure(n, args.repeats) for n in args.sizes]
    for row in rows:
        print(json.dumps(row))
    return rows


if __name__ == "__main__":
    main()
