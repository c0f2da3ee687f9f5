"""The aircraft (or glider, or AUV) as the planner sees it.

The paper's aircraft flies at a constant airspeed V_min = 20 m/s at constant throttle, so its
energy is proportional to flight time.  Its minimum turn radius and power are not printed in the
paper; the defaults below are stated assumptions (a 30° bank turn at 20 m/s; a nominal 200 W
cruise power for a small electric airframe) and scale the reported energy only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .errors import InvalidParameterError

__all__ = ["Vehicle", "PAPER_VEHICLE"]

STANDARD_GRAVITY_MPS2 = 9.80665


def _check_positive(name: str, value: float) -> float:
    value = float(value)
    if not (math.isfinite(value) and value > 0):
        raise InvalidParameterError(f"{name} must be a positive number, got {value}")
    return value


@dataclass(frozen=True)
class Vehicle:
    """Airspeed, turning and power of a vehicle flying at constant throttle.

    Attributes:
        airspeed_mps: speed through the air (or water), m/s.
        min_turn_radius_m: smallest turn radius, metres (turn rate ≤ V / R_min).
        cruise_power_w: electrical power drawn at ``airspeed_mps``, watts.
        battery_wh: usable battery energy, watt-hours (``inf`` when not limiting).
        name: a label for reports.
    """

    airspeed_mps: float = 20.0
    min_turn_radius_m: float = 20.0**2 / (STANDARD_GRAVITY_MPS2 * math.tan(math.radians(30.0)))
    cruise_power_w: float = 200.0
    battery_wh: float = math.inf
    name: str = "paper"

    def __post_init__(self) -> None:
        object.__setattr__(self, "airspeed_mps", _check_positive("airspeed_mps", self.airspeed_mps))
        object.__setattr__(self, "min_turn_radius_m", _check_positive("min_turn_radius_m", self.min_turn_radius_m))
        object.__setattr__(self, "cruise_power_w", _check_positive("cruise_power_w", self.cruise_power_w))
        battery = float(self.battery_wh)
        if math.isnan(battery) or battery <= 0:
            raise InvalidParameterError(f"battery_wh must be a positive number, got {self.battery_wh}")
        object.__setattr__(self, "battery_wh", battery)

    @property
    def max_turn_rate_rad_s(self) -> float:
        """Largest turn rate V / R_min, rad/s (Eq. 3 with |U| = 1)."""
        return self.airspeed_mps / self.min_turn_radius_m

    def power_w(self, airspeed_mps=None):
        """Electrical power (W) drawn at ``airspeed_mps`` (default: the cruise airspeed).

        The paper's aircraft flies at constant throttle, so its power does not depend on airspeed.
        """
        if airspeed_mps is None:
            return self.cruise_power_w
        return self.cruise_power_w + 0.0 * airspeed_mps

    def energy_wh(self, time_s: float, airspeed_mps=None) -> float:
        """Battery energy spent flying ``time_s`` seconds at ``airspeed_mps``, Wh."""
        return self.power_w(airspeed_mps) * time_s / 3600.0


PAPER_VEHICLE = Vehicle()
