"""Every entry point runs the one plan step, and what it writes names the solver that ran."""

import json

import numpy as np
import pytest

from windpath.cli.main import main
from windpath.outputs.mdp_export import read_mdp_npz
from windpath.solvers import METHODS, choose_method
from windpath.vehicle.model import PAPER_VEHICLE
from windpath.wind.scenarios import get_scenario
from windpath.workflows import plan as plan_module
from windpath.workflows.distributed import PlanningProblem, plan_problem
from windpath.workflows.paper import plan_paper, run_case

CASE = get_scenario("paper-case1").with_grid(12, 12)


@pytest.fixture
def plan_calls(monkeypatch):
    """The problems the plan step was called with, by every caller in this process."""
    calls = []
    real = plan_module.plan

    def recording(problem, settings=plan_module.PlanSettings(), **kwargs):
        calls.append(settings)
        return real(problem, settings, **kwargs)

    for module in ("windpath.workflows.paper", "windpath.workflows.compare", "windpath.workflows.distributed",
                   "windpath.workflows.time_axis", "windpath.workflows.validate", "windpath.cli.export"):
        monkeypatch.setattr(f"{module}.plan", recording)
    return calls


def test_run_names_the_method_the_plan_step_chose_and_honours_the_command_line(tmp_path, capsys):
    assert main(["run", "paper-case1", "--grid", "12x12", "--out", str(tmp_path / "auto"), "--quiet"]) == 0
    auto = json.loads((tmp_path / "auto" / "report.json").read_text())["cases"]["case"]["solver"]
    mdp = plan_paper(CASE.wind, PAPER_VEHICLE, CASE.start, CASE.goal).mdp
    assert auto["method"] == choose_method(mdp).method
    assert main(["run", "paper-case1", "--grid", "12x12", "--method", "gauss_seidel",
                 "--out", str(tmp_path / "gs"), "--quiet"]) == 0
    chosen = json.loads((tmp_path / "gs" / "report.json").read_text())["cases"]["case"]["solver"]
    assert chosen["method"] == "gauss_seidel" and chosen["converged"]


def test_paper_cases_and_their_planner_comparison_go_through_the_plan_step(plan_calls):
    result = run_case(CASE, n_flights=2, rng=np.random.default_rng(0))
    objectives = [s.objective.name for s in plan_calls]
    assert objectives[0] == "paper" and {"time", "energy"} <= set(objectives)
    assert result.plan.solution.method in METHODS


def test_export_mdp_stores_the_solver_of_the_plan_step(tmp_path, plan_calls):
    out = tmp_path / "case1.npz"
    assert main(["export-mdp", "paper-case1", str(out), "--grid", "10x10"]) == 0
    _, arrays = read_mdp_npz(out)
    assert str(arrays["solver_method"]) in METHODS
    assert len(plan_calls) == 1 and plan_calls[0].refine is False


def test_dask_tasks_run_the_plan_step_and_report_its_method(plan_calls):
    result = plan_problem(PlanningProblem(CASE.wind, PAPER_VEHICLE, CASE.start, CASE.goal, method="gauss_seidel"))
    assert result.method == "gauss_seidel" and result.path.reached
    assert len(plan_calls) == 1
