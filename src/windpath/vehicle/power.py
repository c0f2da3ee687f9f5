"""Electrical power of a fixed-wing aircraft in steady level flight.

The drag of a wing with the parabolic polar C_D = C_D0 + K·C_L², K = 1/(π e AR), in level flight
(lift = weight W) at true airspeed V gives the aerodynamic power

    P_aero(V) = D·V = ½ ρ V³ S C_D0 + 2 W² / (ρ V S π e AR),

and the battery supplies P(V) = P_aero(V) / η + P_avionics, with η the overall propulsive
efficiency (motor × controller × propeller).  Air density ρ comes from the International
Standard Atmosphere troposphere (0–11 km).

Two airspeeds have closed forms (P_avionics = 0):
    * minimum drag (best range in still air, least energy per metre):
      V_md = (2W / (ρ S))^½ · (K / C_D0)^¼;
    * minimum power (best endurance): V_mp = V_md / 3^¼.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from windpath.errors import InvalidParameterError, require_positive

__all__ = ["FixedWingPowerModel", "isa_density_kgpm3", "STANDARD_GRAVITY_MPS2"]

STANDARD_GRAVITY_MPS2 = 9.80665
_SEA_LEVEL_TEMPERATURE_K = 288.15
_SEA_LEVEL_PRESSURE_PA = 101_325.0
_LAPSE_RATE_KPM = 0.0065
_GAS_CONSTANT_JPKGK = 287.05287  # specific gas constant of dry air
_TROPOPAUSE_M = 11_000.0


def isa_density_kgpm3(altitude_m: float) -> float:
    """Air density (kg/m³) of the ISA troposphere at geopotential altitude ``altitude_m`` (0–11 km)."""
    altitude = float(altitude_m)
    if not (math.isfinite(altitude) and -500.0 <= altitude <= _TROPOPAUSE_M):
        raise InvalidParameterError(f"altitude_m must lie in the troposphere, -500 to 11000 m, got {altitude_m}")
    temperature = _SEA_LEVEL_TEMPERATURE_K - _LAPSE_RATE_KPM * altitude
    exponent = STANDARD_GRAVITY_MPS2 / (_GAS_CONSTANT_JPKGK * _LAPSE_RATE_KPM)
    pressure = _SEA_LEVEL_PRESSURE_PA * (temperature / _SEA_LEVEL_TEMPERATURE_K) ** exponent
    return pressure / (_GAS_CONSTANT_JPKGK * temperature)


@dataclass(frozen=True)
class FixedWingPowerModel:
    """Level-flight power of a fixed-wing aircraft with a parabolic drag polar.

    Attributes:
        mass_kg: flying mass, kg.
        wing_area_m2: reference wing area S, m².
        wing_span_m: span b, m (aspect ratio AR = b² / S).
        cd0: zero-lift (parasitic) drag coefficient C_D0.
        oswald_efficiency: span efficiency e, in (0, 1].
        propulsive_efficiency: η, battery power to thrust power, in (0, 1].
        altitude_m: flight altitude for the ISA density, m.
        avionics_power_w: constant electrical load besides propulsion, W (≥ 0).
    """

    mass_kg: float
    wing_area_m2: float
    wing_span_m: float
    cd0: float
    oswald_efficiency: float
    propulsive_efficiency: float
    altitude_m: float = 0.0
    avionics_power_w: float = 0.0

    def __post_init__(self) -> None:
        for name in ("mass_kg", "wing_area_m2", "wing_span_m", "cd0", "oswald_efficiency", "propulsive_efficiency"):
            object.__setattr__(self, name, require_positive(name, getattr(self, name)))
        for name in ("oswald_efficiency", "propulsive_efficiency"):
            if getattr(self, name) > 1.0:
                raise InvalidParameterError(f"{name} must lie in (0, 1], got {getattr(self, name)}")
        isa_density_kgpm3(self.altitude_m)  # validates the altitude
        object.__setattr__(self, "altitude_m", float(self.altitude_m))
        avionics = float(self.avionics_power_w)
        if not (math.isfinite(avionics) and avionics >= 0):
            raise InvalidParameterError(f"avionics_power_w must be a non-negative number, got {self.avionics_power_w}")
        object.__setattr__(self, "avionics_power_w", avionics)

    @property
    def aspect_ratio(self) -> float:
        return self.wing_span_m**2 / self.wing_area_m2

    @property
    def induced_drag_factor(self) -> float:
        """K = 1 / (π e AR) of C_D = C_D0 + K C_L²."""
        return 1.0 / (math.pi * self.oswald_efficiency * self.aspect_ratio)

    @property
    def air_density_kgpm3(self) -> float:
        return isa_density_kgpm3(self.altitude_m)

    @property
    def weight_n(self) -> float:
        return self.mass_kg * STANDARD_GRAVITY_MPS2

    def drag_n(self, airspeed_mps):
        """Drag (N) in level flight at true airspeed ``airspeed_mps`` (scalar or array)."""
        v = np.asarray(airspeed_mps, dtype=np.float64)
        rho, s = self.air_density_kgpm3, self.wing_area_m2
        parasitic = 0.5 * rho * v**2 * s * self.cd0
        with np.errstate(divide="ignore"):
            induced = 2.0 * self.weight_n**2 / (rho * v**2 * s * math.pi * self.oswald_efficiency * self.aspect_ratio)
        return parasitic + induced

    def power_w(self, airspeed_mps):
        """Battery power (W) in level flight at ``airspeed_mps``: D·V / η + avionics."""
        v = np.asarray(airspeed_mps, dtype=np.float64)
        out = self.drag_n(v) * v / self.propulsive_efficiency + self.avionics_power_w
        return float(out) if out.ndim == 0 else out

    @property
    def min_drag_airspeed_mps(self) -> float:
        """V_md = (2W / (ρ S))^½ (K / C_D0)^¼: the least energy per metre in still air (no avionics)."""
        return (
            math.sqrt(2 * self.weight_n / (self.air_density_kgpm3 * self.wing_area_m2))
            * (self.induced_drag_factor / self.cd0) ** 0.25
        )

    @property
    def min_power_airspeed_mps(self) -> float:
        """V_mp = V_md / 3^¼: the least power (longest endurance)."""
        return self.min_drag_airspeed_mps / 3**0.25
