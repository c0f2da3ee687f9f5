import numpy as np
import pytest

from windpath.errors import InvalidParameterError
from windpath.objectives import (
    OBJECTIVES,
    EnergyObjective,
    TimeObjective,
    build_mdp,
    objective_settings_class,
)
from windpath.vehicle.model import Vehicle
from windpath.wind.field import WindField

WIND = WindField.uniform((6, 7), 8.0, 60.0, sigma_speed_mps=1.0, sigma_direction_deg=8.0)


@pytest.mark.parametrize("name", sorted(OBJECTIVES))
def test_a_name_builds_the_objective_with_its_default_settings(name):
    settings_cls, builder = OBJECTIVES[name]
    by_name = build_mdp(WIND, Vehicle(), (4, 5), name)
    direct = builder(WIND, Vehicle(), (4, 5), settings_cls(), None)
    assert by_name.objective == name
    np.testing.assert_array_equal(by_name.transitions, direct.transitions)
    np.testing.assert_array_equal(by_name.rewards, direct.rewards)


def test_settings_pick_their_builder():
    assert build_mdp(WIND, Vehicle(), (4, 5), TimeObjective(action_model="heading")).objective == "time"
    assert build_mdp(WIND, Vehicle(), (4, 5), EnergyObjective()).objective == "energy"
    assert build_mdp(WIND, Vehicle(), (4, 5)).objective == "paper"


def test_unknown_objectives_are_refused_with_the_known_names():
    with pytest.raises(InvalidParameterError, match="unknown objective 'speed'.*paper, time, energy"):
        objective_settings_class("speed")
    with pytest.raises(InvalidParameterError, match="no MDP builder"):
        build_mdp(WIND, Vehicle(), (4, 5), object())
