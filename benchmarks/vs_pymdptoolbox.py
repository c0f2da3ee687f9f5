"""windpath against pymdptoolbox's ValueIteration on the same MDP (exported by to_sparse).

Both run the same number of Jacobi sweeps from zero on the paper objective (γ = 0.95), so the
comparison is per sweep and the values must agree; each library's own stopping rule would stop
them at different points.  Each is timed as the best of ``repeats`` runs.

    python benchmarks/vs_pymdptoolbox.py --sizes 20 64 128
"""

from __future__ import annotations

import argparse
import json
import time
import warnings

import numpy as np
from problems import paper_mdp, scenario

from windpath.mdp.grid import to_sparse
from windpath.solvers import value_iteration


def measure(n: int, sweeps: int = 100, repeats: int = 3) -> dict:
    import mdptoolbox.mdp

    sc = scenario(n)
    mdp = paper_mdp(sc.wind, sc.goal)
    t0 = time.perf_counter()
    p, r = to_sparse(mdp)
    export_s = time.perf_counter() - t0
    n_states = mdp.n_states
    p_list = [p[a * n_states : (a + 1) * n_states].tocsr() for a in range(mdp.n_actions)]
    value_iteration(mdp, max_iter=1)  # load the compiled kernel
    ours_s, theirs_s = np.inf, np.inf
    for _ in range(repeats):
        ours = value_iteration(mdp, tolerance=1e-300, max_iter=sweeps)
        ours_s = min(ours_s, ours.solve_s)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            vi = mdptoolbox.mdp.ValueIteration(p_list, r.T.copy(), mdp.discount, epsilon=1e-12)
        vi.max_iter = sweeps  # exactly `sweeps` sweeps: no early stop
        vi.thresh = -1.0
        t0 = time.perf_counter()
        vi.run()
        theirs_s = min(theirs_s, time.perf_counter() - t0)
    theirs = np.asarray(vi.V).reshape(mdp.shape)
    free = ~mdp.terminal_mask()
    return {
        "n": n,
        "states": n_states,
        "sweeps": sweeps,
        "windpath_s": ours_s,
        "pymdptoolbox_s": theirs_s,
        "speedup": theirs_s / ours_s,
        "export_s": export_s,
        "max_abs_diff": float(np.abs(ours.values[free] - theirs[free]).max()),
    }


def main(argv=None) -> list[dict]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[20, 64, 128, 256])
    parser.add_argument("--sweeps", type=int, default=100)
    args = parser.parse_args(argv)
    rows = [measure(n, args.sweeps) for n in args.sizes]
    for row in rows:
        print(json.dumps(row))
    return rows


if __name__ == "__main__":
    main()
