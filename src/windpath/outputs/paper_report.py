"""Reports of the paper's experiments: a JSON document for programs and Markdown for people."""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from dataclasses import asdict
from pathlib import Path

import numpy as np

from windpath.evaluation.timing import PathTiming
from windpath.outputs.figures.deferred import FigureCall
from windpath.outputs.forked import Writes, write_files
from windpath.outputs.wording import comparison_text
from windpath.wind.scenarios import paper_case1_wind
from windpath.workflows.paper import PAPER_CASE2, CaseResult

#: the modules that draw the paper's figures, imported by the figure helper, not by the command
PAPER_FIGURE_MODULES = ("windpath.outputs.figures.paper", "windpath.outputs.figures.planners")
_PAPER, _PLANNERS = PAPER_FIGURE_MODULES

__all__ = ["case_figures", "case_markdown", "case_to_dict", "paper_markdown", "write_case_figures", "write_json"]


def _num(x: float | None, digits: int = 3):
    """A JSON-safe rounded float (None for NaN/inf)."""
    if x is None or not math.isfinite(x):
        return None
    return round(float(x), digits)


def _series(timing: PathTiming | None) -> dict | None:
    if timing is None:
        return None
    return {
        "time_s": [_num(t) for t in timing.cumulative_time_s],
        "distance_m": [_num(d) for d in timing.cumulative_distance_m],
    }


def case_to_dict(result: CaseResult) -> dict:
    """The JSON record of one experiment (see the README for the keys)."""
    sc, sol, path = result.scenario, result.plan.solution, result.plan.path
    timing, straight = result.path_timing, result.straight
    rows, cols = sc.wind.shape
    record = {
        "scenario": sc.name,
        "description": sc.description,
        "grid": {"rows": rows, "cols": cols, "cell_size_m": sc.wind.cell_size_m},
        "start": list(sc.start),
        "goal": list(sc.goal),
        "settings": {
            **asdict(result.objective),
            "airspeed_mps": result.vehicle.airspeed_mps,
            "cruise_power_w": result.vehicle.cruise_power_w,
            "edge_rule": "leaving the grid ends the flight as a failure worth -goal_reward",
        },
        "reached": path.reached,
        "reason": path.reason,
        # a walk that does not reach the goal is not a path: keep it apart, under its own name
        "path": path.as_list() if path.reached else [],
        "walk_until_failure": [] if path.reached else path.as_list(),
        "path_time_s": _num(timing.time_s) if timing else None,
        "path_distance_m": _num(timing.distance_m) if timing else None,
        "energy_wh": _num(timing.energy_wh) if timing else None,
        "straight_line_time_s": _num(straight.time_s),
        "straight_line_distance_m": _num(straight.distance_m),
        "straight_line_energy_wh": _num(straight.energy_wh),
        "efficiency_pct": _num(result.efficiency_pct),
        "comparison": comparison_text(result.efficiency_pct) if path.reached else None,
        "iterations": sol.iterations,
        "converged": sol.converged,
        "residual": _num(sol.residual, 17),
        "solve_s": _num(sol.solve_s, 6),
        "solver": {
            "method": sol.method,
            "backend": sol.backend,
            "iterations": sol.iterations,
            "evaluation_sweeps": sol.evaluation_sweeps,
            "residual": float(sol.residual),
            "converged": sol.converged,
        },
        "displacement": {"path": _series(timing), "straight_line": _series(straight)},
    }
    if result.planners is not None:
        record["planners"] = planners_to_dict(result.planners)
    if result.robust is not None:
        rb = result.robust
        record.update(
            {
                "zetas": [_num(z, 2) for z in rb.zetas],
                "perturbed_paths": [
                    {"zeta": _num(z, 2), "reached": p.reached, "path": p.as_list() if p.reached else []}
                    for z, p in zip(rb.zetas, rb.paths)
                ],
                "n_reached": rb.n_reached,
                "visit_counts": rb.visit_counts.tolist(),
                "robust_path": rb.robust.as_list(),
                "robust_path_time_s": _num(result.robust_timing.time_s) if result.robust_timing else None,
                "robust_path_distance_m": _num(result.robust_timing.distance_m) if result.robust_timing else None,
                "robust_path_energy_wh": _num(result.robust_timing.energy_wh) if result.robust_timing else None,
                "robust_path_efficiency_pct": _num(
                    (straight.time_s - result.robust_timing.time_s) / straight.time_s * 100
                )
                if result.robust_timing
                else None,
            }
        )
    return record


def planners_to_dict(results: dict) -> dict:
    """The ``planners`` mapping of a case: planner name → numbers (see the README)."""
    out = {}
    for name, r in results.items():
        mc = r.mc.summary() if r.mc is not None else None
        out[name] = {
            "reached": r.reached,
            "skipped": r.skipped,
            "note": r.note,
            "path": r.cells.tolist() if r.reached else [],
            "path_time_s": _num(r.path_time_s),
            "energy_wh": _num(r.energy_wh),
            "smoothed_time_s": _num(r.smoothed_time_s),
            "mc_arrival_probability": _num(r.mc_arrival_probability, 4),
            "mc_mean_time_s": _num(r.mc_mean_time_s),
            "mc_mean_energy_wh": _num(r.mc_mean_energy_wh),
            "mc_time_p5_p50_p95_s": [_num(v) for v in mc["time_p5_p50_p95_s"]] if mc else None,
            "mc_energy_p5_p50_p95_wh": [_num(v) for v in mc["energy_p5_p50_p95_wh"]] if mc else None,
            "mc_outcomes": mc["counts"] if mc else None,
            "mc_flights": mc["n_flights"] if mc else 0,
        }
    return out


def planners_markdown(planners: dict) -> list[str]:
    """The planners of one case as a Markdown table, best simulated mean time first marked."""
    times = {k: v["mc_mean_time_s"] for k, v in planners.items() if v["mc_mean_time_s"] is not None}
    best = min(times, key=times.get) if times else None
    n = max((v["mc_flights"] for v in planners.values()), default=0)
    lines = [
        f"Planners on the same wind. Grid path and smoothed path on the mean wind; Monte-Carlo: {n} closed-loop "
        "3-DOF flights each through gusty wind (the same random numbers for every planner).",
        "",
        "| planner | grid path (s) | smoothed (s) | energy (Wh) | MC arrival | MC mean time (s) | MC p5/p50/p95 (s) | MC mean energy (Wh) | note |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---|",
    ]
    for name, v in planners.items():
        pct = v["mc_time_p5_p50_p95_s"]
        mark = " **(best)**" if name == best else ""
        lines.append(
            f"| {name}{mark} | {_fmt(v['path_time_s'])} | {_fmt(v['smoothed_time_s'])} | {_fmt(v['energy_wh'], digits=2)} | "
            f"{_fmt(v['mc_arrival_probability'], digits=3)} | {_fmt(v['mc_mean_time_s'])} | "
            f"{'/'.join(_fmt(x, digits=0) for x in pct) if pct else '—'} | {_fmt(v['mc_mean_energy_wh'], digits=2)} | {v['note']} |"
        )
    lines.append("")
    return lines


def write_json(obj, path: Path) -> None:
    with open(path, "w", encoding="utf-8") as fh:
        json.dump(obj, fh, indent=1, allow_nan=False, default=_default)
        fh.write("\n")


def _default(obj):
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    raise TypeError(f"cannot write {type(obj).__name__} to JSON")


def _fmt(x, unit: str = "", digits: int = 1, *, scale: float = 1.0) -> str:
    """``x * scale`` with ``digits`` decimals and ``unit``; "—" for a missing value (None, NaN, inf)."""
    if x is None or not math.isfinite(x):
        return "—"
    return f"{x * scale:.{digits}f}{unit}"


def _sci(x) -> str:
    return "—" if x is None or not math.isfinite(x) else f"{x:.1e}"


def case_markdown(record: dict, figures: dict[str, str]) -> str:
    """One experiment as a Markdown section."""
    lines = [f"## {record['scenario']}", "", record["description"], ""]
    s = record["settings"]
    lines += [
        f"Grid {record['grid']['rows']} × {record['grid']['cols']} cells of {record['grid']['cell_size_m'] / 1000:g} km; "
        f"start [row, col] = {record['start']}, target = {record['goal']}; airspeed {s['airspeed_mps']:g} m/s, "
        f"C = {s['reward_weight']:g}, W_max = {s['max_wind_mps']:g} m/s, γ = {s['discount']:g}, "
        f"goal reward = {s['goal_reward']:g}, σ_ω = {s['sigma_omega_deg']:g}°.",
        "",
    ]
    if record["reached"]:
        lines.append(f"The policy reaches the target in {len(record['path']) - 1} moves.")
    else:
        lines.append(f"**The policy does not reach the target** ({record['reason']}).")
    lines += [
        "",
        "| | time (s) | distance (km) | energy at constant throttle (Wh) |",
        "|---|---:|---:|---:|",
        f"| MDP path | {_fmt(record['path_time_s'])} | {_fmt(record['path_distance_m'], digits=2, scale=1e-3)} | {_fmt(record['energy_wh'], digits=2)} |",
        f"| straight line | {_fmt(record['straight_line_time_s'])} | {_fmt(record['straight_line_distance_m'], digits=2, scale=1e-3)} | {_fmt(record['straight_line_energy_wh'], digits=2)} |",
    ]
    if "robust_path" in record:
        lines.append(
            f"| robust path | {_fmt(record['robust_path_time_s'])} | {_fmt(record['robust_path_distance_m'], digits=2, scale=1e-3)} "
            f"| {_fmt(record['robust_path_energy_wh'], digits=2)} |"
        )
    lines += [
        "",
        f"Efficiency (Eq. 17): **{_fmt(record['efficiency_pct'], ' %', 2)}**"
        f"{': the MDP path is ' + record['comparison'] if record.get('comparison') else ''}. "
        # no wall-clock time here: report.md is the same for the same inputs (solve_s is in report.json)
        f"Value iteration: {record['iterations']} sweeps, residual {_sci(record['residual'])}, "
        f"{'converged' if record['converged'] else 'NOT converged'}.",
        "",
    ]
    if "robust_path" in record:
        lines += [
            f"{record['n_reached']} of {len(record['zetas'])} perturbed fields (ζ = −1.0 … 1.0) give a path to the "
            "target. The robust path is the cheapest connected path through visited cells, where entering a "
            "cell costs (N + 1 − visits) per leg: it follows the most visited cells and is always connected.",
            "",
        ]
    if "planners" in record:
        lines += planners_markdown(record["planners"])
    lines += [f"![{name}]({fname})" for name, fname in figures.items()]
    lines.append("")
    return "\n".join(lines)


def paper_markdown(records: dict[str, dict], figures: dict[str, dict[str, str]], sensitivity_rows: list[dict]) -> str:
    """The report of ``windpath paper``."""
    c2 = records["case2"]
    lines = [
        "# windpath — the paper's experiments",
        "",
        "Al-Sabban, Gonzalez, Smith and Wyeth, *Wind-Energy based Path Planning for Electric UAVs Using Markov "
        "Decision Processes*, IROS 2012, reproduced. The paper does not print its wind fields: these are "
        "**reconstructions** from its description (1 km cells, 5–15 m/s, a regular flow; Case 2 reverses it in the "
        "middle of the grid), fixed in `windpath.wind.scenarios`. Numbers below are ours, computed on those fields.",
        "",
        "## Case 2 efficiency beside the paper's",
        "",
        "| | T_SL (s) | T_MDP (s) | efficiency (Eq. 17) |",
        "|---|---:|---:|---:|",
        f"| paper (its own field) | {PAPER_CASE2['straight_line_time_s']} | {PAPER_CASE2['mdp_time_s']} | {PAPER_CASE2['efficiency_pct']} % |",
        f"| windpath (reconstructed field) | {_fmt(c2['straight_line_time_s'])} | {_fmt(c2['path_time_s'])} | {_fmt(c2['efficiency_pct'], ' %', 2)} |",
        "",
        "The two fields differ, so the two numbers are not expected to agree. The paper also leaves the goal "
        "reward, γ and σ_ω unstated; the table below shows how strongly the Case 2 efficiency hangs on them.",
        "",
    ]
    lines += _sensitivity_markdown(sensitivity_rows)
    for key in ("case1", "case2", "case3"):
        lines.append(case_markdown(records[key], figures.get(key, {})))
    return "\n".join(lines)


def _sensitivity_markdown(rows: list[dict]) -> list[str]:
    gammas = sorted({r["gamma"] for r in rows})
    rewards = sorted({r["goal_reward"] for r in rows})
    sigmas = sorted({r["sigma_omega_deg"] for r in rows})
    out = []
    for sigma in sigmas:
        out += [
            f"Case 2 efficiency (%) at σ_ω = {sigma:g}° (“no path”: the policy does not reach the target):",
            "",
            "| goal reward | " + " | ".join(f"γ = {g:g}" for g in gammas) + " |",
            "|---:|" + "---:|" * len(gammas),
        ]
        for reward in rewards:
            cells = []
            for g in gammas:
                row = next(r for r in rows if r["gamma"] == g and r["goal_reward"] == reward and r["sigma_omega_deg"] == sigma)
                cells.append("no path" if not row["reached"] else _fmt(row["efficiency_pct"], digits=2))
            out.append(f"| {reward:g} | " + " | ".join(cells) + " |")
        out.append("")
    return out


def _reversed_region(sc):
    """("reversed wind", (rows, cols) bool) for Case 2: the cells whose wind Case 1 blows the other way."""
    if sc.name != "paper-case2":
        return None
    base = paper_case1_wind(sc.wind.shape, sc.wind.cell_size_m)
    dot = sc.wind.u_mps * base.u_mps + sc.wind.v_mps * base.v_mps
    return "wind reversed (Case 2's disc)", dot < 0


def case_figures(result: CaseResult, prefix: str) -> tuple[dict[str, str], dict[str, Callable[[Path], object]]]:
    """One experiment's PNGs: ({caption: file name}, {file name: a writer of that file at a path});
    the writers are independent of one another (see :func:`windpath.outputs.forked.write_files`)."""
    sc = result.scenario
    label = sc.name.replace("paper-", "Case ").replace("case", "")
    region = _reversed_region(sc)
    field = "\n(on Case 1's field, the mean of the perturbed fields)" if sc.robust else ""
    reached = result.plan.path.reached
    paths = {"straight_line": np.array([sc.start, sc.goal])}
    if reached:
        paths["paper_mdp"] = result.plan.path.cells
    perturbed = ()
    if result.robust is not None:
        perturbed = [p.cells for p in result.robust.paths if p.reached]
        paths["robust"] = result.robust.robust.cells
    figures, writers = {}, {}
    what = "MDP path" if result.robust is None else f"MDP path, {len(perturbed)} perturbed plans, robust path"
    title = (f"{label}: wind field and {what}{field}" if reached
             else f"{label}: the policy fails ({result.plan.path.reason}); its walk until failure")
    failure = None if reached else result.plan.path.cells
    # named by module and function: they pickle, so the figure helper draws them, and naming them imports nothing
    name = f"{prefix}_wind_path.png"
    writers[name] = FigureCall(_PAPER, "plot_wind_and_path", (sc.wind, sc.start, sc.goal), dict(
        paths=paths, failure=failure, perturbed=perturbed, region=region, title=title,
    ))
    figures[f"{label}: wind field and path"] = name
    if result.robust is not None:
        robust = result.robust
        name = f"{prefix}_visits.png"
        writers[name] = FigureCall(
            _PAPER, "plot_visit_counts", (sc.wind, robust.visit_counts, robust.robust.cells, sc.start, sc.goal),
            dict(title=f"{label}: cells visited by the {robust.n_reached} plans over ζσ perturbations"),
        )
        figures[f"{label}: visit counts and robust path"] = name
    timings = {"paper_mdp": result.path_timing} if result.path_timing is not None else {}
    timings["straight_line"] = result.straight
    if result.robust_timing is not None:
        timings["robust"] = result.robust_timing
    name = f"{prefix}_displacement.png"
    writers[name] = FigureCall(
        _PAPER, "plot_displacement", (timings,), dict(title=f"{label}: distance flown against time (cf. Fig. 11)")
    )
    figures[f"{label}: displacement against time"] = name
    if result.planners is not None:
        planners = result.planners
        name = f"{prefix}_planners.png"
        writers[name] = FigureCall(_PLANNERS, "save_planners_figure", (), dict(
            wind=sc.wind, results=planners, start=sc.start, goal=sc.goal, region=region,
            title=f"{label}: planners' paths and one simulated flight each{field}",
        ))
        figures[f"{label}: planners compared"] = name
    return figures, writers


def write_case_figures(result: CaseResult, folder: Path, prefix: str, writes: Writes | None = None) -> dict[str, str]:
    """Write one experiment's PNGs into ``folder`` (in child processes where
    :func:`~windpath.outputs.fork_safety.can_fork`); returns {caption: file name}.  With ``writes``
    (:func:`~windpath.outputs.forked.background_writes`) they are only started: the files are
    written when ``writes`` has been awaited."""
    figures, writers = case_figures(result, prefix)
    if writes is None:
        write_files(writers, Path(folder), list(writers), forked=tuple(writers))
    else:
        writes.start(writers, Path(folder), list(writers), forked=tuple(writers))
    return figures
