"""Marine vehicle presets."""

from __future__ import annotations

import pytest

from windpath.errors import InvalidParameterError
from windpath.vehicle.model import PAPER_VEHICLE
from windpath.vehicle.presets import SLOCUM_GLIDER, SMALL_AUV, get_preset, preset_names


def test_presets_resolve_by_name_and_alias():
    assert get_preset("paper") is PAPER_VEHICLE
    assert get_preset("Glider") is SLOCUM_GLIDER
    assert get_preset("auv") is SMALL_AUV


def test_marine_speeds_lie_in_the_through_water_range():
    for vehicle in (SLOCUM_GLIDER, SMALL_AUV):
        assert 0.3 <= vehicle.airspeed_mps <= 2.0


def test_glider_range_matches_the_published_order_of_magnitude():
    # Published Slocum range 600-6000 km: battery / power × speed must land inside it.
    range_km = SLOCUM_GLIDER.battery_wh / SLOCUM_GLIDER.cruise_power_w * 3600 * SLOCUM_GLIDER.airspeed_mps / 1000
    assert 600 <= range_km <= 6000


def test_unknown_preset_lists_the_names():
    with pytest.raises(InvalidParameterError, match="slocum-glider"):
        get_preset("submarine")
    assert "small-auv" in preset_names()
