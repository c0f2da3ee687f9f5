"""validate runs the plan step, and the plan step's route reaches Zermelo's optimum."""

import pytest

from windpath.workflows.validate import SHEAR_CASES, UNIFORM_CASES, validation_table

#: the issue's accuracy target for the route ``windpath plan`` flies
TARGET_PCT = 0.01


def _by_case(rows):
    out = {}
    for row in rows:
        out.setdefault(row.case, []).append(row)
    return out


def test_route_stages_are_never_slower_than_the_stage_before():
    rows = validation_table((1000.0, 500.0), uniform_cases=UNIFORM_CASES[:1], shear_cases=SHEAR_CASES[1:2])
    for row in rows:
        assert row.planner_s <= row.shortcut_s * (1 + 1e-12) <= row.grid_path_s * (1 + 2e-12)
        assert row.true_wind_s >= row.analytic_s * (1 - 1e-9)  # nothing beats the optimum in the true wind
    uniform = _by_case(rows)[UNIFORM_CASES[0][0]]
    assert uniform[0].grid_path_s > 1.05 * uniform[0].analytic_s  # the 8-connected path alone is far off


@pytest.mark.parametrize("case", UNIFORM_CASES, ids=lambda c: c[0])
def test_uniform_wind_route_is_within_target_of_the_straight_line_optimum(case):
    (row,) = validation_table((500.0,), uniform_cases=(case,), shear_cases=())
    assert abs(row.error_pct) <= TARGET_PCT


def test_shear_route_flown_in_the_exact_field_is_within_target_of_zermelo():
    case = SHEAR_CASES[-1]  # the 60 km problem of the hj_reachability benchmark, at 250 m (241 x 241)
    (row,) = validation_table((250.0,), uniform_cases=(), shear_cases=(case,))
    assert (row.true_wind_s - row.analytic_s) / row.analytic_s * 100 <= TARGET_PCT
    assert row.grid_path_s > 1.01 * row.analytic_s  # the grid metric's bias is real; the route removes it
