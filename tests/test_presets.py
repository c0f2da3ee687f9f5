"""The named vehicles carry their sources' numbers and fly sensibly."""

import pytest

from windpath.errors import InvalidParameterError
from windpath.vehicle.presets import PRESETS, get_preset, preset_names


def test_paper_preset_is_the_default_constant_throttle_vehicle():
    paper = get_preset("paper")
    assert paper.power_model is None and paper.airspeed_mps == 20.0
    assert paper.power_w(10.0) == paper.power_w(30.0)


@pytest.mark.parametrize("name", ["aerosonde", "zagi", "skywalker-x8"])
def test_fixed_wing_presets_cruise_within_their_airspeed_range_and_battery(name):
    vehicle = get_preset(name)
    model = vehicle.power_model
    assert vehicle.min_airspeed_mps <= vehicle.airspeed_mps <= vehicle.max_airspeed_mps
    # lift coefficient at the lowest airspeed stays below a small airframe's C_L,max (~1.0-1.2)
    cl = 2 * model.weight_n / (model.air_density_kgpm3 * model.wing_area_m2 * vehicle.min_airspeed_mps**2)
    assert cl < 1.0
    # power rises with speed above the minimum-power speed, and endurance is tens of minutes to hours
    assert model.power_w(vehicle.max_airspeed_mps) > model.power_w(vehicle.airspeed_mps)
    endurance_h = vehicle.battery_wh / vehicle.power_w()
    assert 0.3 < endurance_h < 5.0


def test_published_geometry_is_kept():
    assert PRESETS["aerosonde"].power_model.mass_kg == 13.5
    assert PRESETS["aerosonde"].power_model.wing_span_m == pytest.approx(2.8956)
    assert PRESETS["zagi"].power_model.wing_area_m2 == pytest.approx(0.2589)
    assert PRESETS["skywalker-x8"].power_model.aspect_ratio == pytest.approx(2.1**2 / 0.75)


def test_unknown_preset_lists_the_known_ones():
    with pytest.raises(InvalidParameterError, match="aerosonde.*paper.*skywalker-x8.*zagi"):
        get_preset("cessna")
    assert preset_names() == sorted(PRESETS)
