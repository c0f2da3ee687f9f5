"""The MDPs the benchmarks solve: the Case-2 field of the paper scaled to n x n cells.

The time objective (expected seconds, γ = 1) is :func:`windpath.objectives.time.build_time_mdp`
with its defaults (track action model, σ_ω of the arrival cell derived from the wind's σ), built
block by block straight into the solver's (row, action, neighbour, col) layout.
"""

from __future__ import annotations

import time

from windpath.objectives import PaperObjective, build_paper_mdp
from windpath.objectives.time import build_time_mdp
from windpath.vehicle.model import Vehicle
from windpath.wind.scenarios import get_scenario

VEHICLE = Vehicle()


def scenario(n: int):
    """The Case-2 scenario (adverse disc in the middle) on an n x n grid of 1 km cells."""
    return get_scenario("paper-case2").with_grid(n, n)


#: what the end-to-end benchmark reports as its MDP builder
TIME_OBJECTIVE_NAME = "time objective (windpath.objectives.time.build_time_mdp)"


def time_mdp(wind, goal):
    """The γ = 1 expected-time MDP of ``wind`` with the goal ``goal`` (the time objective's defaults)."""
    return build_time_mdp(wind, VEHICLE, goal)


def paper_mdp(wind, goal):
    return build_paper_mdp(wind, VEHICLE, goal, PaperObjective())


def timed(fn, *args, **kwargs):
    """(result, seconds) of one call."""
    start = time.perf_counter()
    out = fn(*args, **kwargs)
    return out, time.perf_counter() - start


def best_of(fn, repeats: int, *args) -> float:
    """Shortest wall time of ``repeats`` calls (after one warm-up call), seconds."""
    fn(*args)
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        fn(*args)
        best = min(best, time.perf_counter() - start)
    return best


def peak_rss_mb() -> float:
    """This process's peak resident memory, MB.

    Linux's ``ru_maxrss`` survives ``fork`` + ``exec``, so a child started by a large parent reports
    at least the parent's peak; ``VmHWM`` in /proc belongs to the process's own address space.
    """
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) / 1024  # kB
    except OSError:
        pass
    import resource

    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
