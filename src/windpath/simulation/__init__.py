"""Closed-loop 3-DOF flight simulation through sampled wind (Monte Carlo)."""

from .flights import OUTCOMES, FlightResults, SimulationSettings, simulate_flights
from .kinematics import constant_turn_closed_form, step_kinematics, turn_command
from .pilots import ACTION_MODELS, PathPilot, PolicyPilot, crab_heading

__all__ = [
    "ACTION_MODELS",
    "FlightResults",
    "OUTCOMES",
    "PathPilot",
    "PolicyPilot",
    "SimulationSettings",
    "constant_turn_closed_form",
    "crab_heading",
    "simulate_flights",
    "step_kinematics",
    "turn_command",
]
