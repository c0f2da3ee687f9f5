"""Level-flight power against hand calculations and the analytic best-range airspeed."""

import math

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from windpath.errors import InvalidParameterError
from windpath.vehicle.model import Vehicle
from windpath.vehicle.power import FixedWingPowerModel, isa_density_kgpm3

MODEL = FixedWingPowerModel(
    mass_kg=2.0, wing_area_m2=0.5, wing_span_m=2.0, cd0=0.02, oswald_efficiency=0.8, propulsive_efficiency=0.5
)


def test_isa_density_matches_the_standard_table():
    # ICAO standard atmosphere table, by geopotential altitude
    assert isa_density_kgpm3(0.0) == pytest.approx(1.2250, abs=1e-4)
    assert isa_density_kgpm3(1000.0) == pytest.approx(1.1117, abs=1e-4)
    assert isa_density_kgpm3(5000.0) == pytest.approx(0.7361, abs=1e-4)
    assert isa_density_kgpm3(11000.0) == pytest.approx(0.3639, abs=1e-4)


def test_power_matches_a_hand_calculation():
    # AR = 4 / 0.5 = 8; W = 2 × 9.80665 N; at V = 15 m/s, rho = 1.225:
    # parasitic 0.5 × 1.225 × 15³ × 0.5 × 0.02 = 20.671875 W
    # induced   2 × 19.6133² / (1.225 × 15 × 0.5 × π × 0.8 × 8) = 4.16488 W
    # battery   (20.671875 + 4.16488) / 0.5 = 49.6735 W
    assert MODEL.power_w(15.0) == pytest.approx(49.6735, abs=1e-3)
    assert MODEL.aspect_ratio == pytest.approx(8.0)


def test_power_is_vectorised_and_adds_avionics():
    speeds = np.array([10.0, 15.0, 20.0])
    base = MODEL.power_w(speeds)
    assert base.shape == (3,) and base[1] == pytest.approx(MODEL.power_w(15.0))
    loaded = FixedWingPowerModel(2.0, 0.5, 2.0, 0.02, 0.8, 0.5, avionics_power_w=7.0)
    np.testing.assert_allclose(loaded.power_w(speeds), base + 7.0)


@pytest.mark.parametrize("altitude_m", [0.0, 2500.0])
def test_best_range_airspeed_is_the_analytic_minimum_drag_speed(altitude_m):
    model = FixedWingPowerModel(3.364, 0.75, 2.1, 0.0205, 0.745, 0.5, altitude_m=altitude_m)
    best = minimize_scalar(
        lambda v: model.power_w(v) / v, bounds=(3.0, 60.0), method="bounded", options={"xatol": 1e-8}
    )
    rho, w = isa_density_kgpm3(altitude_m), 3.364 * 9.80665
    k = 1.0 / (math.pi * 0.745 * 2.1**2 / 0.75)
    v_md = math.sqrt(2 * w / (rho * 0.75)) * (k / 0.0205) ** 0.25
    assert best.x == pytest.approx(v_md, rel=1e-5)
    assert model.min_drag_airspeed_mps == pytest.approx(v_md, rel=1e-12)
    endurance = minimize_scalar(model.power_w, bounds=(3.0, 60.0), method="bounded", options={"xatol": 1e-8})
    assert endurance.x == pytest.approx(model.min_power_airspeed_mps, rel=1e-5)


def test_thin_air_needs_more_power_at_the_same_airspeed_near_best_range():
    high = FixedWingPowerModel(2.0, 0.5, 2.0, 0.02, 0.8, 0.5, altitude_m=4000.0)
    assert high.min_drag_airspeed_mps > MODEL.min_drag_airspeed_mps
    assert high.power_w(MODEL.min_power_airspeed_mps) > MODEL.power_w(MODEL.min_power_airspeed_mps)


@pytest.mark.parametrize(
    "field", ["mass_kg", "wing_area_m2", "wing_span_m", "cd0", "oswald_efficiency", "propulsive_efficiency"]
)
@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan")])
def test_non_positive_parameters_are_rejected_by_name(field, bad):
    kwargs = dict(
        mass_kg=2.0, wing_area_m2=0.5, wing_span_m=2.0, cd0=0.02, oswald_efficiency=0.8, propulsive_efficiency=0.5
    )
    kwargs[field] = bad
    with pytest.raises(InvalidParameterError, match=field):
        FixedWingPowerModel(**kwargs)


def test_efficiencies_above_one_and_altitude_outside_troposphere_are_rejected():
    with pytest.raises(InvalidParameterError, match="propulsive_efficiency"):
        FixedWingPowerModel(2.0, 0.5, 2.0, 0.02, 0.8, 1.5)
    with pytest.raises(InvalidParameterError, match="altitude_m"):
        FixedWingPowerModel(2.0, 0.5, 2.0, 0.02, 0.8, 0.5, altitude_m=20_000.0)


def test_vehicle_with_power_model_dispatches_and_constant_throttle_still_works():
    paper = Vehicle()
    assert paper.power_w() == 200.0 and paper.power_w(30.0) == 200.0
    assert paper.energy_wh(3600.0) == pytest.approx(200.0)
    plane = Vehicle(airspeed_mps=15.0, power_model=MODEL, min_airspeed_mps=10.0, max_airspeed_mps=25.0)
    assert plane.power_w() == pytest.approx(49.6735, abs=1e-3)
    assert plane.cruise_power_w == pytest.approx(plane.power_w())
    assert plane.power_w(20.0) == pytest.approx(MODEL.power_w(20.0))
    np.testing.assert_allclose(plane.airspeed_choices_mps(3), [10.0, 17.5, 25.0])
    np.testing.assert_allclose(paper.airspeed_choices_mps(4), [20.0])


@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"airspeed_mps": 0.0}, "airspeed_mps"),
        ({"airspeed_mps": -5.0}, "airspeed_mps"),
        ({"min_turn_radius_m": 0.0}, "min_turn_radius_m"),
        ({"cruise_power_w": -1.0}, "cruise_power_w"),
        ({"battery_wh": 0.0}, "battery_wh"),
        ({"min_airspeed_mps": 10.0}, "max_airspeed_mps"),
        ({"min_airspeed_mps": 25.0, "max_airspeed_mps": 30.0}, "min_airspeed_mps <= airspeed_mps"),
        ({"min_airspeed_mps": -1.0, "max_airspeed_mps": 30.0}, "min_airspeed_mps"),
    ],
)
def test_bad_vehicle_parameters_are_named(kwargs, name):
    with pytest.raises(InvalidParameterError, match=name):
        Vehicle(**kwargs)
