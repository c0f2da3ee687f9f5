"""Named vehicles for missions in ocean currents, and the paper's aircraft.

Numbers come from published specifications (sources and uncertain values in docs/missions.md).
``airspeed_mps`` is the speed through the water.  A vehicle slower than the current in a cell
cannot hold some tracks there; the planner sees those legs as not flyable (NaN ground speed).
"""

from __future__ import annotations

from .errors import InvalidParameterError
from .vehicle import PAPER_VEHICLE, Vehicle

__all__ = ["MARINE_PRESETS", "SLOCUM_GLIDER", "SMALL_AUV", "preset_names", "vehicle_from_preset"]

#: A Slocum-class buoyancy glider (Teledyne Webb Research): ~0.35 m/s horizontal (maker's maximum;
#: 0.25-0.4 m/s reported in service).  Mean power ~1 W (buoyancy pump + hotel, sensors light) and a
#: ~4 kWh lithium primary pack are estimates consistent with the published 600-6000 km range
#: (4000 Wh / 1 W × 0.35 m/s ≈ 5000 km): uncertain.  Turn radius: uncertain, order of 10 m.
SLOCUM_GLIDER = Vehicle(
    airspeed_mps=0.35,
    min_turn_radius_m=10.0,
    cruise_power_w=1.0,
    battery_wh=4000.0,
    name="slocum-glider",
)

#: A small propeller AUV of the REMUS 100 class: 1.5 m/s (3 kn) cruise, ~1 kWh Li-ion battery; about
#: 10 h at cruise gives ~100 W mean power (endurance figures vary with payload: uncertain).
#: Turn radius: uncertain, order of 10 m.
SMALL_AUV = Vehicle(
    airspeed_mps=1.5,
    min_turn_radius_m=10.0,
    cruise_power_w=100.0,
    battery_wh=1000.0,
    name="small-auv",
)

MARINE_PRESETS: dict[str, Vehicle] = {
    "paper": PAPER_VEHICLE,
    "slocum-glider": SLOCUM_GLIDER,
    "glider": SLOCUM_GLIDER,
    "small-auv": SMALL_AUV,
    "auv": SMALL_AUV,
}


def preset_names() -> tuple[str, ...]:
    """Every preset name this module knows, sorted."""
    return tuple(sorted(MARINE_PRESETS))


def vehicle_from_preset(name: str) -> Vehicle:
    """The preset vehicle called ``name`` (case-insensitive); InvalidParameterError listing the names."""
    key = str(name).strip().lower()
    if key not in MARINE_PRESETS:
        raise InvalidParameterError(f"unknown vehicle preset {name!r}; known presets: {', '.join(preset_names())}")
    return MARINE_PRESETS[key]
