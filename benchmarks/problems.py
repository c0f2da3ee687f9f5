"""The MDPs the benchmarks solve: the Case-2 field of the paper scaled to n x n cells.

The time objective (expected seconds, γ = 1) comes from ``windpath.objectives.time`` when that
module is installed, otherwise from the track model of :mod:`windpath.timevarying.slices` (the
same leg times, a lighter action model).  Transitions are built straight into the solver's
(row, action, neighbour, col) layout.
"""

from __future__ import annotations

import time

from windpath.objectives import PaperObjective, build_paper_mdp
from windpath.scenarios import get_scenario
from windpath.timevarying import track_time_mdp
from windpath.vehicle import Vehicle

VEHICLE = Vehicle()
#: spread of the track model: 10 % of the mass to the two neighbours beside the intended one
TRACK_SPREAD = 0.1


def scenario(n: int):
    """The Case-2 scenario (adverse disc in the middle) on an n x n grid of 1 km cells."""
    return get_scenario("paper-case2").with_grid(n, n)


#: the two builders of a γ = 1 time MDP the benchmarks can use
BUILDERS = ("time", "track")


def _has_time_objective() -> bool:
    try:
        import windpath.objectives.time  # noqa: F401
    except ImportError:
        return False
    return True


def time_objective_name(builder: str = "time") -> str:
    if builder == "time" and _has_time_objective():
        return "time objective (windpath.objectives.time.build_time_mdp)"
    return "track-model time (windpath.timevarying.track_time_mdp, spread 0.1)"


def time_mdp(wind, goal, builder: str = "time"):
    """The γ = 1 expected-time MDP of ``wind`` with the goal ``goal``.

    ``builder`` "time": the time objective (σ of the arrival cell derived from the wind's σ);
    "track": the lighter track model with a fixed spread (same leg times).
    """
    if builder == "time" and _has_time_objective():
        from windpath.objectives.time import build_time_mdp

        return build_time_mdp(wind, VEHICLE, goal)
    return track_time_mdp(wind, VEHICLE.airspeed_mps, goal, spread=TRACK_SPREAD, fail_cost_s=1e7)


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
