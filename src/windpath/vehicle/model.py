"""The aircraft (or glider, or AUV) as the planner sees it.

The paper's aircraft flies at a constant airspeed V_min = 20 m/s at constant throttle, so its
energy is proportional to flight time.  Its minimum turn radius and power are not printed in the
paper; the defaults below are stated assumptions (a 30° bank turn at 20 m/s; a nominal 200 W
cruise power for a small electric airframe) and scale the reported energy only.

A vehicle may instead carry a :class:`~windpath.vehicle.power.FixedWingPowerModel`: its power then
depends on airspeed (the energy objective uses this to choose the airspeed), and
``cruise_power_w`` is set to the model's power at ``airspeed_mps``.  ``min_airspeed_mps`` and
``max_airspeed_mps`` bound the airspeeds a planner may choose.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from windpath.errors import InvalidParameterError, require_positive
from windpath.vehicle.power import STANDARD_GRAVITY_MPS2, FixedWingPowerModel

__all__ = ["Vehicle", "PAPER_VEHICLE", "VEHICLE_KINDS"]


#: each vehicle kind and the medium it moves through
VEHICLE_KINDS = {"fixed-wing": "air", "auv": "water", "glider": "water"}


@dataclass(frozen=True)
class Vehicle:
    """Airspeed, turning and power of a vehicle (by default at constant throttle).

    Attributes:
        airspeed_mps: speed through the air (or water), m/s.
        min_turn_radius_m: smallest turn radius, metres (turn rate ≤ V / R_min).
        cruise_power_w: electrical power drawn at ``airspeed_mps``, watts.
        battery_wh: usable battery energy, watt-hours (``inf`` when not limiting).
        name: a label for reports.
        power_model: optional level-flight power model; None → constant ``cruise_power_w``.
        min_airspeed_mps, max_airspeed_mps: optional bounds of the airspeeds a planner may
            choose (both or neither; ``min ≤ airspeed_mps ≤ max``).
        kind: what flies: ``"fixed-wing"`` (an aircraft), ``"auv"`` (a propelled underwater
            vehicle) or ``"glider"`` (a buoyancy-driven underwater glider); it picks the mission
            files written and the words of the reports (:attr:`medium`).
    """

    airspeed_mps: float = 20.0
    min_turn_radius_m: float = 20.0**2 / (STANDARD_GRAVITY_MPS2 * math.tan(math.radians(30.0)))
    cruise_power_w: float = 200.0
    battery_wh: float = math.inf
    name: str = "paper"
    power_model: FixedWingPowerModel | None = None
    min_airspeed_mps: float | None = None
    max_airspeed_mps: float | None = None
    kind: str = "fixed-wing"

    def __post_init__(self) -> None:
        if self.kind not in VEHICLE_KINDS:
            raise InvalidParameterError(f"vehicle kind must be one of {', '.join(VEHICLE_KINDS)}; got {self.kind!r}")
        object.__setattr__(self, "airspeed_mps", require_positive("airspeed_mps", self.airspeed_mps))
        object.__setattr__(self, "min_turn_radius_m", require_positive("min_turn_radius_m", self.min_turn_radius_m))
        object.__setattr__(self, "cruise_power_w", require_positive("cruise_power_w", self.cruise_power_w))
        battery = float(self.battery_wh)
        if math.isnan(battery) or battery <= 0:
            raise InvalidParameterError(f"battery_wh must be a positive number, got {self.battery_wh}")
        object.__setattr__(self, "battery_wh", battery)
        if self.power_model is not None:
            if not isinstance(self.power_model, FixedWingPowerModel):
                raise InvalidParameterError("power_model must be a FixedWingPowerModel or None")
            object.__setattr__(self, "cruise_power_w", float(self.power_model.power_w(self.airspeed_mps)))
        if (self.min_airspeed_mps is None) != (self.max_airspeed_mps is None):
            raise InvalidParameterError("give both min_airspeed_mps and max_airspeed_mps, or neither")
        if self.min_airspeed_mps is not None:
            low = require_positive("min_airspeed_mps", self.min_airspeed_mps)
            high = require_positive("max_airspeed_mps", self.max_airspeed_mps)
            if not (low <= self.airspeed_mps <= high):
                raise InvalidParameterError(
                    f"need min_airspeed_mps <= airspeed_mps <= max_airspeed_mps, got {low} <= {self.airspeed_mps} <= {high}"
                )
            object.__setattr__(self, "min_airspeed_mps", low)
            object.__setattr__(self, "max_airspeed_mps", high)

    @property
    def medium(self) -> str:
        """``"air"`` or ``"water"``: what the vehicle moves through (``airspeed_mps`` is relative to it)."""
        return VEHICLE_KINDS[self.kind]

    @property
    def max_turn_rate_rad_s(self) -> float:
        """Largest turn rate V / R_min, rad/s (Eq. 3 with |U| = 1)."""
        return self.airspeed_mps / self.min_turn_radius_m

    def power_w(self, airspeed_mps=None):
        """Electrical power (W) drawn at ``airspeed_mps`` (default: the cruise airspeed).

        The paper's aircraft flies at constant throttle, so its power does not depend on airspeed;
        with a ``power_model`` the model gives it.
        """
        if self.power_model is not None:
            return self.power_model.power_w(self.airspeed_mps if airspeed_mps is None else airspeed_mps)
        if airspeed_mps is None:
            return self.cruise_power_w
        return self.cruise_power_w + 0.0 * airspeed_mps

    def airspeed_choices_mps(self, n: int) -> np.ndarray:
        """(n,) airspeeds evenly spread over [min, max]; just (airspeed_mps,) without bounds."""
        if int(n) != n or n < 1:
            raise InvalidParameterError(f"the number of airspeeds must be a positive integer, got {n}")
        if self.min_airspeed_mps is None or n == 1 or self.min_airspeed_mps == self.max_airspeed_mps:
            return np.array([self.airspeed_mps])
        return np.linspace(self.min_airspeed_mps, self.max_airspeed_mps, int(n))

    def energy_wh(self, time_s: float, airspeed_mps=None) -> float:
        """Battery energy spent flying ``time_s`` seconds at ``airspeed_mps``, Wh."""
        return self.power_w(airspeed_mps) * time_s / 3600.0


PAPER_VEHICLE = Vehicle()
