"""Closed-loop 3-DOF flight simulation through sampled wind (Monte Carlo)."""

from windpath.evaluation.simulation.flights import (
    ENGINES,
    OUTCOMES,
    FlightResults,
    SimulationSettings,
    simulate_flights,
)
from windpath.evaluation.simulation.kinematics import (
    constant_turn_closed_form,
    step_kinematics,
    turn_command,
)
from windpath.evaluation.simulation.pilots import (
    ACTION_MODELS,
    PathPilot,
    PolicyPilot,
    crab_heading,
)
from windpath.evaluation.simulation.rehearsal import rehearsed_aim_pilot

__all__ = [
    "ACTION_MODELS",
    "ENGINES",
    "FlightResults",
    "OUTCOMES",
    "PathPilot",
    "PolicyPilot",
    "SimulationSettings",
    "constant_turn_closed_form",
    "crab_heading",
    "simulate_flights",
    "step_kinematics",
    "rehearsed_aim_pilot",
    "turn_command",
]
