"""A route's spread across ensemble members: percentiles with failures, arrival, battery margin."""

import math

import numpy as np
import pytest

from windpath.errors import InvalidParameterError
from windpath.evaluation.ensemble import percentile, spread_of_flights


@pytest.mark.parametrize("q", [0.0, 5.0, 37.5, 50.0, 95.0, 100.0])
def test_percentiles_of_finite_values_are_numpys(q):
    values = np.random.default_rng(4).normal(1000.0, 80.0, 23)
    assert percentile(values, q) == pytest.approx(np.percentile(values, q), rel=1e-12)


def test_a_percentile_reaching_a_failed_member_is_infinite_and_one_below_it_is_not():
    values = [100.0, 200.0, 300.0, math.inf]  # positions 0..3; q = 50 lies at 1.5
    assert percentile(values, 50.0) == 250.0
    assert percentile(values, 66.0) == pytest.approx(200.0 + 0.98 * 100.0)
    assert math.isinf(percentile(values, 67.0))  # 2.01: between 300 and inf
    assert math.isinf(percentile([math.inf, math.inf], 50.0))
    with pytest.raises(InvalidParameterError):
        percentile([], 50.0)


def test_spread_counts_arrivals_against_the_battery_and_gives_the_worst_margin():
    # 4 members: the third needs 60 Wh of a 50 Wh battery, the fourth cannot fly the route
    spread = spread_of_flights([100.0, 120.0, 130.0, math.inf], [40.0, 45.0, 60.0, math.inf], 50.0)
    assert spread.arrived.tolist() == [True, True, False, False] and spread.arrival_share == 0.5
    assert spread.time_s["p5"] == pytest.approx(100.0 + 0.15 * 20.0) and math.isinf(spread.time_s["p95"])
    assert math.isinf(spread.worst_battery_margin_wh) and spread.worst_battery_margin_wh < 0
    flyable = spread_of_flights([100.0, 120.0], [40.0, 60.0], 50.0)
    assert flyable.worst_battery_margin_wh == -10.0 and flyable.energy_wh["worst"] == 60.0
    assert math.isinf(flyable.time_s["mean"])  # the second member runs out of battery: no arrival
    unlimited = spread_of_flights([100.0, 100.0], [40.0, 40.0], math.inf)
    assert unlimited.time_spread_s == 0.0 and unlimited.worst_battery_margin_wh == math.inf
