"""The paper figures share one style: one colour per planner everywhere, km and seconds, counts in
whole numbers, Case 2's reversed disc outlined, a failing policy drawn as a failure."""

import pickle
import subprocess
import sys

import numpy as np
import pytest
from matplotlib.colors import to_rgba

from windpath.evaluation.timing import time_along_cells
from windpath.outputs.figures import paper as figures
from windpath.outputs.figures.deferred import FigureCall
from windpath.outputs.figures.style import FAILURE_STYLE, PLANNER_STYLES, POINT_STYLES
from windpath.outputs.paper_report import _reversed_region
from windpath.vehicle.model import Vehicle
from windpath.wind.scenarios import get_scenario


@pytest.fixture
def drawn(monkeypatch):
    """The figures the plot functions would write, kept open instead."""
    kept = []
    monkeypatch.setattr(figures, "save_png", lambda fig, out_png: kept.append(fig) or out_png)
    return kept


def _lines(fig):
    return {line.get_label(): line for ax in fig.axes for line in ax.get_lines()}


def test_every_planner_and_point_has_its_own_colour():
    colours = [to_rgba(s.color) for s in PLANNER_STYLES.values()] + [to_rgba(p["color"]) for p in POINT_STYLES.values()]
    assert len(set(colours)) == len(colours)


def test_the_mdp_path_and_straight_line_look_the_same_in_the_wind_and_displacement_figures(drawn, tmp_path):
    sc = get_scenario("paper-case1").with_grid(8, 8)
    cells = np.array([sc.start, (3, 3), (4, 4), (5, 5), sc.goal])
    straight = np.array([sc.start, sc.goal])
    figures.plot_wind_and_path(sc.wind, sc.start, sc.goal, tmp_path / "a.png",
                               paths={"straight_line": straight, "paper_mdp": cells})
    timings = {k: time_along_cells(sc.wind, Vehicle(), c) for k, c in (("paper_mdp", cells), ("straight_line", straight))}
    figures.plot_displacement(timings, tmp_path / "b.png")
    wind_fig, disp_fig = drawn
    wind_lines = _lines(wind_fig)
    disp_lines = {label.split(":")[0]: line for label, line in _lines(disp_fig).items()}
    for key in ("paper_mdp", "straight_line"):
        style = PLANNER_STYLES[key]
        assert to_rgba(wind_lines[style.label].get_color()) == to_rgba(disp_lines[style.label].get_color()) == to_rgba(style.color)
    ax = disp_fig.axes[0]
    assert ax.get_xlabel() == "time (s)" and "(km)" in ax.get_ylabel()
    # the displacement's end is the path's length in km and its time in s
    line = disp_lines[PLANNER_STYLES["paper_mdp"].label]
    assert line.get_xdata()[-1] == pytest.approx(timings["paper_mdp"].time_s)
    assert line.get_ydata()[-1] == pytest.approx(timings["paper_mdp"].distance_m / 1000)


def test_a_failing_policy_is_drawn_as_its_walk_and_labelled_as_failure(drawn, tmp_path):
    sc = get_scenario("paper-case1").with_grid(8, 8)
    walk = np.array([sc.start, (3, 3), (3, 4), (3, 3)])
    figures.plot_wind_and_path(sc.wind, sc.start, sc.goal, tmp_path / "a.png",
                               paths={"straight_line": np.array([sc.start, sc.goal])}, failure=walk)
    lines = _lines(drawn[0])
    assert FAILURE_STYLE.label in lines and "failure" in lines
    assert PLANNER_STYLES["paper_mdp"].label not in lines
    np.testing.assert_allclose(lines[FAILURE_STYLE.label].get_xydata(), sc.wind.cell_centre_m(walk) / 1000)


def test_visit_counts_have_whole_number_ticks(drawn, tmp_path):
    sc = get_scenario("paper-case1").with_grid(8, 8)
    counts = np.zeros((8, 8), int)
    counts[2, 2:6] = [21, 7, 3, 1]
    figures.plot_visit_counts(sc.wind, counts, np.array([sc.start, sc.goal]), sc.start, sc.goal, tmp_path / "v.png")
    bar = drawn[0].axes[1]
    ticks = [t for t in bar.get_yticks() if 0 < t <= 21]
    assert ticks and all(float(t).is_integer() for t in ticks)


def test_case_2_outlines_exactly_its_reversed_disc():
    label, mask = _reversed_region(get_scenario("paper-case2"))
    rows, cols = np.mgrid[0:20, 0:20]
    disc = np.hypot(rows - 9.5, cols - 9.5) <= 4.0  # the scenario's definition: radius 4 cells about the centre
    np.testing.assert_array_equal(mask, disc)
    assert "reversed" in label
    assert _reversed_region(get_scenario("paper-case1")) is None


def test_case_3_draws_its_perturbed_plans_under_the_robust_path(drawn, tmp_path):
    sc = get_scenario("paper-case1").with_grid(8, 8)
    plans = [np.array([sc.start, (3, 3 + k % 2), sc.goal]) for k in range(21)]
    figures.plot_wind_and_path(sc.wind, sc.start, sc.goal, tmp_path / "a.png",
                               paths={"robust": plans[0]}, perturbed=plans)
    ax = drawn[0].axes[0]
    grey = [line for line in ax.get_lines() if to_rgba(line.get_color()) == to_rgba(figures.PERTURBED_STYLE.color)]
    robust = [line for line in ax.get_lines() if line.get_label() == PLANNER_STYLES["robust"].label]
    assert len(grey) == 21 and len(robust) == 1
    assert all(g.get_zorder() < robust[0].get_zorder() for g in grey)


def test_planners_on_the_same_cells_are_drawn_apart(drawn, tmp_path):
    sc = get_scenario("paper-case1").with_grid(8, 8)
    cells = np.array([sc.start, (3, 3), sc.goal])
    figures.plot_wind_and_path(sc.wind, sc.start, sc.goal, tmp_path / "a.png",
                               paths={"paper_mdp": cells, "time_mdp": cells, "energy_mdp": cells})
    fig = drawn[0]
    fig.canvas.draw()
    lines = _lines(fig)
    on_screen = [lines[PLANNER_STYLES[k].label] for k in ("paper_mdp", "time_mdp", "energy_mdp")]
    pixels = [line.get_transform().transform(line.get_xydata())[0] for line in on_screen]
    assert min(np.hypot(*(a - b)) for i, a in enumerate(pixels) for b in pixels[i + 1:]) > 1.0
    assert len({line.get_linewidth() for line in on_screen}) == 3  # wide under narrow: every colour shows


def test_a_figure_call_pickles_by_name_and_draws_its_figure_when_called(tmp_path):
    timing = time_along_cells(get_scenario("paper-case1").wind, Vehicle(), np.array([[0, 0], [0, 1], [1, 2]]))
    call = pickle.loads(pickle.dumps(FigureCall("windpath.outputs.figures.paper", "plot_displacement",
                                                ({"straight_line": timing},), {"title": "t"})))
    out = call(tmp_path / "a.png")
    figures.plot_displacement({"straight_line": timing}, tmp_path / "b.png", title="t")
    assert out == tmp_path / "a.png"
    assert (tmp_path / "a.png").read_bytes() == (tmp_path / "b.png").read_bytes()


def test_a_figure_call_names_only_windpath_figure_writers():
    with pytest.raises(ValueError, match="not a windpath figure writer"):
        FigureCall("os", "system", ("echo hi",))


def test_the_paper_command_imports_no_matplotlib_until_it_draws():
    code = "import sys, windpath.cli.paper; print('matplotlib' in sys.modules)"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.strip() == "False"
