"""windpath against pymdptoolbox's ValueIteration on the same MDP (exported by to_sparse).

Two comparisons on the paper objective (γ = 0.95), both measured in the same run:

* ``converged`` (the headline, 512² by default): windpath's default solver (``solve(mdp)``, the
  method :func:`windpath.solvers.choose_method` picks) against ``ValueIteration.run()`` to the
  same stopping threshold — pymdptoolbox stops when the span of a sweep's change is below
  ``epsilon·(1 − γ)/γ``, so ``epsilon = tolerance·γ/(1 − γ)`` makes that threshold windpath's
  tolerance.  The ratio is windpath's seconds over pymdptoolbox's; the values must agree.
* ``per_sweep`` (the smaller sizes): the same number of Jacobi sweeps from zero in both, windpath's
  plain value iteration, so the comparison is per sweep.

pymdptoolbox's constructor checks its input with dense S × S temporaries and bounds its iteration
count by a loop over the states; both are impossible at 512² (262,144 states), so the benchmark
skips them (it checks the export's rows sum to 1 itself) and times ``run()`` only.

``--busy`` repeats the converged comparison with a CPU-burning process pinned to one core: the
solver then counts that core as taken (``Solution.threads``) where a thread on it would hold up
every parallel sweep.

    python benchmarks/vs_pymdptoolbox.py --converged 512 --sizes 20 64 128 [--busy]
"""

from __future__ import annotations

import argparse
import contextlib
import json
import multiprocessing
import os
import time
import warnings
from unittest import mock

import numpy as np
import scipy.sparse as sp

from problems import paper_mdp, scenario
from windpath.mdp.grid import to_sparse
from windpath.solvers import choose_threads, solve, value_iteration
from windpath.solvers.threads import available_cores

TOLERANCE = 1e-6


def _toolbox():
    import mdptoolbox.mdp

    return mdptoolbox.mdp


def _blocks(mdp) -> tuple[list, np.ndarray, float]:
    """pymdptoolbox's input: one (S, S) CSR block per action, R as (S, A); and the export's seconds."""
    t0 = time.perf_counter()
    p, r = to_sparse(mdp)
    export_s = time.perf_counter() - t0
    if not np.allclose(np.asarray(p.sum(axis=1)).ravel(), 1.0, rtol=0, atol=1e-12):
        raise AssertionError("exported transition rows do not sum to 1")
    n = mdp.n_states
    return [sp.csr_matrix(p[a * n:(a + 1) * n]) for a in range(mdp.n_actions)], r.T.copy(), export_s


def _value_iteration(blocks, rewards, discount, epsilon, max_iter):
    """pymdptoolbox's ValueIteration, built without its O(S²) input check and iteration bound."""
    toolbox = _toolbox()

    class _ValueIteration(toolbox.ValueIteration):
        def _boundIter(self, epsilon):  # noqa: N802 - pymdptoolbox's name
            pass  # keeps the max_iter given

    with warnings.catch_warnings(), mock.patch.object(toolbox._util, "check", lambda *_: None):
        warnings.simplefilter("ignore")
        return _ValueIteration(blocks, rewards, discount, epsilon=epsilon, max_iter=max_iter)


def jacobi_ms_per_sweep(mdp, threads: int, sweeps: int = 20) -> float:
    """Milliseconds per parallel Jacobi sweep on ``threads`` threads (best of two runs)."""
    return 1000 * min(
        value_iteration(mdp, tolerance=1e-300, max_iter=sweeps, threads=threads).solve_s for _ in range(2)
    ) / sweeps


def converged(n: int, repeats: int = 1) -> dict:
    """windpath's default solve against pymdptoolbox ValueIteration.run() to the same threshold."""
    sc = scenario(n)
    mdp = paper_mdp(sc.wind, sc.goal)
    blocks, rewards, export_s = _blocks(mdp)
    solve(mdp, max_iter=1)  # load the compiled kernels outside the timings
    ours = None
    for _ in range(repeats):
        sol = solve(mdp, tolerance=TOLERANCE)
        ours = sol if ours is None or sol.solve_s < ours.solve_s else ours
    epsilon = TOLERANCE * mdp.discount / (1.0 - mdp.discount)
    theirs_s = np.inf
    for _ in range(repeats):
        vi = _value_iteration(blocks, rewards, mdp.discount, epsilon, max_iter=100_000)
        t0 = time.perf_counter()
        vi.run()
        theirs_s = min(theirs_s, time.perf_counter() - t0)
    theirs = np.asarray(vi.V).reshape(mdp.shape)
    free = ~mdp.terminal_mask()
    # what the thread choice is worth to the parallel kernel: every core against the cores free now
    chosen = choose_threads()
    return {
        "comparison": "converged",
        "n": n,
        "states": mdp.n_states,
        "method": ours.method,
        "start": ours.start,
        "threads": ours.threads,
        "full_sweeps": ours.iterations,
        "evaluation_sweeps": ours.evaluation_sweeps,
        "windpath_s": ours.solve_s,
        "pymdptoolbox_sweeps": int(vi.iter),
        "pymdptoolbox_s": theirs_s,
        "ratio": ours.solve_s / theirs_s,
        "speedup": theirs_s / ours.solve_s,
        "export_s": export_s,
        "max_abs_diff": float(np.abs(ours.values[free] - theirs[free]).max()),
        "same_policy_share": float(np.mean(ours.policy[free] == np.asarray(vi.policy).reshape(mdp.shape)[free])),
        "load_avg_1min": os.getloadavg()[0],
        "jacobi_threads_chosen": chosen,
        "jacobi_ms_per_sweep_chosen": jacobi_ms_per_sweep(mdp, chosen),
        "jacobi_threads_all": available_cores(),
        "jacobi_ms_per_sweep_all": jacobi_ms_per_sweep(mdp, available_cores()),
    }


def measure(n: int, sweeps: int = 100, repeats: int = 3) -> dict:
    """The same number of Jacobi sweeps from zero in both libraries (best of ``repeats``)."""
    sc = scenario(n)
    mdp = paper_mdp(sc.wind, sc.goal)
    blocks, rewards, export_s = _blocks(mdp)
    value_iteration(mdp, max_iter=1)  # load the compiled kernel
    ours_s, theirs_s = np.inf, np.inf
    for _ in range(repeats):
        ours = value_iteration(mdp, tolerance=1e-300, max_iter=sweeps)
        ours_s = min(ours_s, ours.solve_s)
        vi = _value_iteration(blocks, rewards, mdp.discount, 1e-12, max_iter=sweeps)
        vi.thresh = -1.0  # exactly `sweeps` sweeps: no early stop
        t0 = time.perf_counter()
        vi.run()
        theirs_s = min(theirs_s, time.perf_counter() - t0)
    theirs = np.asarray(vi.V).reshape(mdp.shape)
    free = ~mdp.terminal_mask()
    return {
        "comparison": "per_sweep",
        "n": n,
        "states": mdp.n_states,
        "sweeps": sweeps,
        "threads": ours.threads,
        "windpath_s": ours_s,
        "pymdptoolbox_s": theirs_s,
        "speedup": theirs_s / ours_s,
        "export_s": export_s,
        "max_abs_diff": float(np.abs(ours.values[free] - theirs[free]).max()),
    }


def _burn(core: int) -> None:
    os.sched_setaffinity(0, {core})
    while True:
        pass


@contextlib.contextmanager
def busy_core(core: int):
    """A process spinning on ``core`` for the duration of the block."""
    proc = multiprocessing.get_context("spawn").Process(target=_burn, args=(core,), daemon=True)
    proc.start()
    time.sleep(0.5)  # let it reach the core
    try:
        yield proc.pid
    finally:
        proc.terminate()
        proc.join()


def main(argv=None) -> list[dict]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="*", default=[20, 64, 128, 256],
                        help="grids of the per-sweep comparison")
    parser.add_argument("--sweeps", type=int, default=100)
    parser.add_argument("--converged", type=int, nargs="*", default=[512],
                        help="grids of the converged comparison (windpath default solve vs ValueIteration.run())")
    parser.add_argument("--busy", action="store_true", help="repeat the converged comparison with one core kept busy")
    args = parser.parse_args(argv)
    rows = [measure(n, args.sweeps) for n in args.sizes]
    rows += [converged(n) for n in args.converged]
    if args.busy and args.converged:
        core = sorted(os.sched_getaffinity(0))[-1]
        with busy_core(core):
            for n in args.converged:
                row = converged(n)
                row["comparison"] = "converged, one core busy"
                row["busy_core"] = core
                rows.append(row)
    for row in rows:
        print(json.dumps(row))
    for row in rows:
        if row["comparison"].startswith("converged"):
            print(f"{row['comparison']}: {row['n']}² paper objective, windpath {row['method']} "
                  f"({row['full_sweeps']} full + {row['evaluation_sweeps']} evaluation sweeps, {row['threads']} threads) "
                  f"{row['windpath_s']:.3f} s vs pymdptoolbox ValueIteration.run() ({row['pymdptoolbox_sweeps']} sweeps) "
                  f"{row['pymdptoolbox_s']:.2f} s: ratio {row['ratio']:.4f}; a parallel Jacobi sweep "
                  f"{row['jacobi_ms_per_sweep_chosen']:.1f} ms on the {row['jacobi_threads_chosen']} threads chosen, "
                  f"{row['jacobi_ms_per_sweep_all']:.1f} ms on all {row['jacobi_threads_all']} cores")
    return rows


if __name__ == "__main__":
    main()
