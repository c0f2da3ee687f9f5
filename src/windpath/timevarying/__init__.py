"""Planning through a wind forecast with a time axis: the time-expanded MDP."""

from .expanded import WAIT_ACTION, TimeExpandedSolution, min_leg_time_s, solve_time_expanded
from .forecast import WindForecast
from .plan import TimedPath, best_departure, plan_time_varying, timed_path
from .slices import slice_mdp, track_slice

__all__ = [
    "TimeExpandedSolution",
    "TimedPath",
    "WAIT_ACTION",
    "WindForecast",
    "best_departure",
    "min_leg_time_s",
    "plan_time_varying",
    "solve_time_expanded",
    "timed_path",
    "slice_mdp",
    "track_slice",
]
