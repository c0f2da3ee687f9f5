"""Named vehicles: the paper's aircraft, real small airframes with published aerodynamics, and
two vehicles for ocean currents (an underwater glider and a small AUV).

Each fixed-wing preset takes mass, wing area, span, zero-lift drag coefficient and span efficiency
from a published model (sources and the honest uncertainty of each number in docs/objectives.md).
What those sources do not give is an assumption, named here:

* propulsive efficiency η (motor × controller × propeller): 0.5 for all, a typical value for small
  electric airframes (real values run from about 0.35 to 0.65);
* battery energy: a typical pack for the airframe class;
* airspeed range: the cruise airspeed of the source's trim or of common practice, a lower bound
  well above stall (C_L ≲ 0.9) and an upper bound of common practice;
* minimum turn radius: a 30° bank turn at the cruise airspeed, R = V² / (g tan 30°), as the paper's
  default vehicle.

All fly at sea level (ISA, ρ = 1.225 kg/m³) unless replaced with ``dataclasses.replace`` on the
power model (``altitude_m``).

The marine vehicles fly at constant power; their ``airspeed_mps`` is the speed through the water.
Where a current is faster than the vehicle some tracks cannot be held in that cell, and the cost
builders see those legs as not flyable (sources and uncertain numbers in docs/missions.md).
"""

from __future__ import annotations

import math

from windpath.errors import InvalidParameterError
from windpath.vehicle.model import PAPER_VEHICLE, Vehicle
from windpath.vehicle.power import STANDARD_GRAVITY_MPS2, FixedWingPowerModel

__all__ = ["PRESETS", "ALIASES", "SLOCUM_GLIDER", "SMALL_AUV", "get_preset", "preset_names", "PROPULSIVE_EFFICIENCY"]

#: assumed overall propulsive efficiency of every fixed-wing preset (not in the sources)
PROPULSIVE_EFFICIENCY = 0.5


def _turn_radius_m(airspeed_mps: float, bank_deg: float = 30.0) -> float:
    return airspeed_mps**2 / (STANDARD_GRAVITY_MPS2 * math.tan(math.radians(bank_deg)))


#: vertical rates of the fixed-wing presets, m/s: ArduPlane's defaults TECS_CLMB_MAX (5 m/s) and
#: TECS_SINK_MIN (2 m/s), the rates its autopilot flies unless tuned (the airframe sources give none)
FIXED_WING_CLIMB_MPS = 5.0
FIXED_WING_SINK_MPS = 2.0


def _fixed_wing(name, model: FixedWingPowerModel, cruise, low, high, battery_wh) -> Vehicle:
    return Vehicle(
        climb_rate_mps=FIXED_WING_CLIMB_MPS,
        sink_rate_mps=FIXED_WING_SINK_MPS,
        airspeed_mps=cruise,
        min_turn_radius_m=_turn_radius_m(cruise),
        battery_wh=battery_wh,
        name=name,
        power_model=model,
        min_airspeed_mps=low,
        max_airspeed_mps=high,
    )


#: A Slocum-class buoyancy glider (Teledyne Webb Research): ~0.35 m/s horizontal (maker's maximum;
#: 0.25-0.4 m/s reported in service).  Mean power ~1 W (buoyancy pump + hotel, sensors light) and a
#: ~4 kWh lithium primary pack are estimates consistent with the published 600-6000 km range
#: (4000 Wh / 1 W × 0.35 m/s ≈ 5000 km): uncertain.  Turn radius: uncertain, order of 10 m.
#: Vertical speed ~0.17 m/s both ways: 0.35 m/s along a 26° glide path (Webb et al. 2001, IEEE J.
#: Oceanic Eng. 26(4): glide angles of about 25–35°, vertical speeds of 0.1–0.25 m/s); uncertain.
#: No mass: buoyancy changes, not lift, move it (the pump's energy is in the mean power).
SLOCUM_GLIDER = Vehicle(
    climb_rate_mps=0.17,
    sink_rate_mps=0.17,
    airspeed_mps=0.35,
    min_turn_radius_m=10.0,
    cruise_power_w=1.0,
    battery_wh=4000.0,
    name="slocum-glider",
    kind="glider",
)

#: A small propeller AUV of the REMUS 100 class: 1.5 m/s (3 kn) cruise, ~1 kWh Li-ion battery; about
#: 10 h at cruise gives ~100 W mean power (endurance figures vary with payload: uncertain).
#: Turn radius: uncertain, order of 10 m.  Dive and climb 0.5 m/s: 1.5 m/s at a ~20° pitch, an
#: assumption of the class (its makers publish no rate).  No mass: neutrally buoyant.
SMALL_AUV = Vehicle(
    climb_rate_mps=0.5,
    sink_rate_mps=0.5,
    airspeed_mps=1.5,
    min_turn_radius_m=10.0,
    cruise_power_w=100.0,
    battery_wh=1000.0,
    name="small-auv",
    kind="auv",
)

PRESETS: dict[str, Vehicle] = {
    # Al-Sabban et al. 2012: constant throttle, V_min = 20 m/s (power and turn radius assumed)
    "paper": PAPER_VEHICLE,
    "slocum-glider": SLOCUM_GLIDER,
    "small-auv": SMALL_AUV,
    # Beard & McLain, Small Unmanned Aircraft (2012), App. E, Aerosonde: m 13.5 kg, S 0.55 m²,
    # b 2.8956 m, C_D,p 0.0437, e 0.9.  (The real Aerosonde has a piston engine: an electric
    # airframe of its class.)
    "aerosonde": _fixed_wing(
        "aerosonde",
        FixedWingPowerModel(13.5, 0.55, 2.8956, 0.0437, 0.9, PROPULSIVE_EFFICIENCY),
        cruise=25.0,
        low=20.0,
        high=35.0,
        battery_wh=350.0,
    ),
    # Beard & McLain (2012), App. E, Zagi flying wing: m 1.56 kg, S 0.2589 m², b 1.4224 m,
    # C_D,p 0.0254, e 0.9
    "zagi": _fixed_wing(
        "zagi",
        FixedWingPowerModel(1.56, 0.2589, 1.4224, 0.0254, 0.9, PROPULSIVE_EFFICIENCY),
        cruise=12.0,
        low=10.0,
        high=20.0,
        battery_wh=24.4,  # 3S 2200 mAh
    ),
    # Gryte et al., ICUAS 2018, Skywalker X8: m 3.364 kg, S 0.75 m², b 2.1 m; their drag
    # C_D(α) = 0.0197 + 0.0791 α + 1.0555 α² with C_L = 0.0867 + 4.020 α, fitted here to
    # C_D0 + K C_L² over C_L 0.2–0.9: C_D0 0.0205, e 0.745 (within 3 % of their curve)
    "skywalker-x8": _fixed_wing(
        "skywalker-x8",
        FixedWingPowerModel(3.364, 0.75, 2.1, 0.0205, 0.745, PROPULSIVE_EFFICIENCY),
        cruise=18.0,
        low=13.0,
        high=28.0,
        battery_wh=148.0,  # 4S 10 Ah
    ),
}


#: other names people use for the presets
ALIASES = {"glider": "slocum-glider", "auv": "small-auv", "x8": "skywalker-x8"}


def preset_names() -> list[str]:
    return sorted(PRESETS)


def get_preset(name: str) -> Vehicle:
    """The vehicle called ``name`` (case-insensitive, aliases allowed); a clear error otherwise."""
    if not isinstance(name, str):
        raise InvalidParameterError(f"a vehicle preset is a name (a string), got {name!r}")
    key = name.strip().lower()
    key = ALIASES.get(key, key)
    try:
        return PRESETS[key]
    except KeyError:
        raise InvalidParameterError(f"unknown vehicle {name!r}; choose one of: {', '.join(preset_names())}") from None
