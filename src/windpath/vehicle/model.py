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

__all__ = ["Vehicle", "PAPER_VEHICLE", "DEFAULT_PROPULSIVE_EFFICIENCY", "VEHICLE_KINDS"]

#: η of a vehicle without a power model (motor × controller × propeller; typical of small electric
#: airframes, 0.35–0.65 in practice)
DEFAULT_PROPULSIVE_EFFICIENCY = 0.5

#: each vehicle kind and the medium it moves through
VEHICLE_KINDS = {"fixed-wing": "air", "auv": "water", "glider": "water"}

#: the distance from the goal at which a mission of each kind has arrived when it names none,
#: metres: a glider fixes its position only when it surfaces, every few hundred metres, and
#: counts a waypoint reached within 100 m (Slocum's usual ``list_when_wpt_dist``); an aircraft
#: or a propelled AUV flies to the point itself
DEFAULT_ARRIVAL_RADIUS_M = {"fixed-wing": 0.0, "auv": 0.0, "glider": 100.0}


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
        mass_kg: flying mass, kg, for the energy of a climb m·g·Δh / η (None: the power model's
            mass, or no potential-energy term — a neutrally buoyant underwater vehicle).
        climb_rate_mps, sink_rate_mps: vertical speed through the air (water) when climbing and
            descending between levels, m/s (a dive for an underwater vehicle is a descent); None:
            the vehicle cannot change level.
        propulsive_efficiency: η, battery power to thrust power (None: the power model's, else
            :data:`DEFAULT_PROPULSIVE_EFFICIENCY`).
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
    mass_kg: float | None = None
    climb_rate_mps: float | None = None
    sink_rate_mps: float | None = None
    propulsive_efficiency: float | None = None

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
        for name in ("mass_kg", "climb_rate_mps", "sink_rate_mps", "propulsive_efficiency"):
            if getattr(self, name) is not None:
                object.__setattr__(self, name, require_positive(name, getattr(self, name)))
        if self.propulsive_efficiency is not None and self.propulsive_efficiency > 1.0:
            raise InvalidParameterError(f"propulsive_efficiency must lie in (0, 1], got {self.propulsive_efficiency}")

    @property
    def flying_mass_kg(self) -> float | None:
        """The mass a climb lifts, kg (``mass_kg``, else the power model's, else None)."""
        if self.mass_kg is not None:
            return self.mass_kg
        return None if self.power_model is None else float(self.power_model.mass_kg)

    @property
    def efficiency(self) -> float:
        """η of a climb's potential energy (``propulsive_efficiency``, the power model's, or the default)."""
        if self.propulsive_efficiency is not None:
            return self.propulsive_efficiency
        if self.power_model is not None:
            return float(self.power_model.propulsive_efficiency)
        return DEFAULT_PROPULSIVE_EFFICIENCY

    @property
    def default_arrival_radius_m(self) -> float:
        """The arrival radius of this kind of vehicle when a mission names none, metres
        (:data:`DEFAULT_ARRIVAL_RADIUS_M`)."""
        return DEFAULT_ARRIVAL_RADIUS_M[self.kind]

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


#: The paper's aircraft.  The paper gives neither mass nor vertical rates: 5 kg is an assumption of
#: its class; climb 5 m/s and sink 2 m/s are ArduPlane's default TECS_CLMB_MAX and TECS_SINK_MIN,
#: the rates an untuned autopilot flies.
PAPER_VEHICLE = Vehicle(mass_kg=5.0, climb_rate_mps=5.0, sink_rate_mps=2.0)
