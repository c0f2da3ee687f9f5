"""windpath: energy- and time-optimal routes through uncertain wind (or current) with grid MDPs.

The data flow, one package per stage::

    inputs → wind → vehicle → mdp, objectives → solvers → paths → evaluation → workflows → outputs → cli

The one plan step, :func:`plan`, takes a :class:`Problem` (wind, vehicle, exact start and goal,
obstacles) and :class:`PlanSettings` (objective, solver, route stages) and returns a
:class:`Plan`; every command goes through it.  The names below are loaded on first use, so
``import windpath`` stays cheap.
"""

from __future__ import annotations

import importlib

from windpath._version import __version__ as __version__  # re-exported

#: public name → module that defines it
_API = {
    "EnergyObjective": "windpath.objectives",
    "GridMDP": "windpath.mdp.grid",
    "Mission": "windpath.inputs.mission",
    "PaperObjective": "windpath.objectives",
    "Plan": "windpath.workflows.plan",
    "PlanSettings": "windpath.workflows.plan",
    "Problem": "windpath.workflows.plan",
    "Solution": "windpath.solvers",
    "TimeObjective": "windpath.objectives",
    "Vehicle": "windpath.vehicle.model",
    "WindField": "windpath.wind.field",
    "WindpathError": "windpath.errors",
    "build_mdp": "windpath.objectives",
    "compare_planners": "windpath.workflows.compare",
    "get_preset": "windpath.vehicle.presets",
    "get_scenario": "windpath.wind.scenarios",
    "load_mission": "windpath.inputs.mission",
    "load_wind": "windpath.inputs.windfile",
    "plan": "windpath.workflows.plan",
    "plan_mission": "windpath.workflows.mission",
    "run_case": "windpath.workflows.paper",
    "simulate_flights": "windpath.evaluation.simulation",
    "solve": "windpath.solvers",
}

__all__ = sorted([*_API, "__version__"])


def __getattr__(name: str):
    try:
        module = _API[name]
    except KeyError:
        raise AttributeError(f"module 'windpath' has no attribute {name!r}") from None
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value  # later look-ups skip this function
    return value


def __dir__() -> list[str]:
    return __all__
