"""Choose how to fly a policy by rehearsing it in the mean wind.

The two aim-point rules of :mod:`windpath.evaluation.simulation.lookahead` fail in different places: the
value-based aim inherits the grid's bias toward the 8 directions, the walk-based aim cannot leave
the policy's own walk.  Before flying, the planner flies each once in the *mean* wind (no gusts:
what it knows, nothing it does not) and keeps the cheaper one — in time for the time objective,
in energy for the energy objective.  The Monte-Carlo flights then judge the choice under gusts.
"""

from __future__ import annotations

import numpy as np

from windpath.evaluation.simulation.flights import SimulationSettings, simulate_flights
from windpath.evaluation.simulation.pilots import PolicyPilot
from windpath.mdp.grid import GridMDP
from windpath.solvers.result import Solution
from windpath.vehicle.model import Vehicle
from windpath.wind.field import WindField

__all__ = ["rehearsed_aim_pilot"]


def rehearsed_aim_pilot(
    mdp: GridMDP,
    solution: Solution,
    wind: WindField,
    vehicle: Vehicle,
    start,
    *,
    blocked: np.ndarray | None = None,
    settings: SimulationSettings = SimulationSettings(),
) -> tuple[PolicyPilot, str]:
    """The aim pilot (value- or walk-based) that flies ``start`` → goal cheaper in the mean wind.

    Returns the pilot and the name of the rule chosen ("values" or "walk").  A rehearsal that does
    not arrive counts as infinitely expensive.
    """
    calm = wind.with_sigma(0.0, 0.0)
    candidates = {
        "values": PolicyPilot.with_value_lookahead(mdp, solution, wind, vehicle),
        "walk": PolicyPilot.with_walk_lookahead(mdp, solution, wind, vehicle.airspeed_mps),
    }
    cost = {}
    for name, pilot in candidates.items():
        flight = simulate_flights(
            calm, vehicle, pilot, start, mdp.goal, n_flights=1, rng=np.random.default_rng(0),
            blocked=blocked, settings=settings,
        )
        spent = flight.energy_wh if mdp.objective == "energy" else flight.time_s
        cost[name] = float(spent[0]) if flight.arrival_probability == 1.0 else np.inf
    chosen = min(cost, key=cost.get)
    return candidates[chosen], chosen
