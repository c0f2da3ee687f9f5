"""The ensemble part of report.json and report.md, and its two figures.

:func:`ensemble_report` gives the keys report.json gains when a mission is planned member by
member (:class:`~windpath.workflows.ensemble.EnsemblePlan`):

* ``members``: one entry per member — its own route's time and energy in its own field, the
  robust route's and the route written's time and energy in that member, and whether each arrives;
* ``ensemble_summary``: one entry per candidate route (robust, mean-field, each member's own) —
  arrival share, mean, 5th / 50th / 95th percentile and worst time and energy across the members,
  the battery margin in the worst member, and which earlier candidate it is the same route as;
* ``ensemble_choice``: the statistic chosen by, the candidate written, and why.
"""

from __future__ import annotations

import numpy as np

from windpath.outputs.figures.png import DPI, figure_png_bytes
from windpath.outputs.report import format_value, jsonable

__all__ = ["ENSEMBLE_FIGURES", "ensemble_report", "ensemble_markdown", "ensemble_figures", "visits_png_bytes", "times_png_bytes"]

#: the figures written beside map.png for an ensemble plan
ENSEMBLE_FIGURES = ("ensemble_visits.png", "ensemble_times.png")
_KM = 1e-3


def _arrives(time_s: float, energy_wh: float, battery_wh: float) -> bool:
    return bool(np.isfinite(time_s) and np.isfinite(energy_wh) and energy_wh <= battery_wh)


def ensemble_report(ensemble, battery_wh: float) -> dict:
    """``members``, ``ensemble_summary`` and ``ensemble_choice`` of report.json (plain JSON values)."""
    robust, chosen = ensemble.candidate("robust"), ensemble.candidate(ensemble.chosen)
    members = []
    for k, member in enumerate(ensemble.members):
        own = member.timing
        entry = {
            "member": k,
            "reached": member.reached,
            "own_time_s": own.time_s if own is not None else None,
            "own_energy_wh": own.energy_wh if own is not None else None,
            "robust_time_s": robust.times_s[k],
            "robust_energy_wh": robust.energies_wh[k],
            "robust_arrives": _arrives(robust.times_s[k], robust.energies_wh[k], battery_wh),
            "chosen_time_s": chosen.times_s[k],
            "chosen_energy_wh": chosen.energies_wh[k],
            "chosen_arrives": _arrives(chosen.times_s[k], chosen.energies_wh[k], battery_wh),
        }
        if not member.reached:
            entry["failure"] = member.failure
        members.append(entry)
    summary = {
        c.name: {
            "label": c.label,
            "same_route_as": c.same_as,
            "waypoints": len(c.route.points_m),
            "arrival_share": c.spread.arrival_share,
            "time_s": c.spread.time_s,
            "energy_wh": c.spread.energy_wh,
            "time_spread_s": c.spread.time_spread_s,
            "battery_margin_worst_member_wh": c.spread.worst_battery_margin_wh,
        }
        for c in ensemble.candidates
    }
    return jsonable({
        "members": members,
        "ensemble_summary": summary,
        "ensemble_choice": {
            "statistic": ensemble.choice,
            "quantity": ensemble.quantity,
            "chosen": ensemble.chosen,
            "chosen_label": chosen.label,
            "why": ensemble.why,
            "n_members": len(ensemble.members),
            "n_members_reached": sum(m.reached for m in ensemble.members),
            "n_distinct_routes": ensemble.n_distinct_routes,
        },
    })


def ensemble_markdown(report: dict) -> str:
    """The ensemble section of report.md, from report.json's ensemble keys."""
    choice, summary = report["ensemble_choice"], report["ensemble_summary"]
    lines = [
        "## Ensemble",
        "",
        f"{choice['n_members']} members planned one by one ({choice['n_members_reached']} reach the goal), "
        f"{choice['n_distinct_routes']} distinct candidate routes, each flown in every member.",
        "",
        f"Route written: **{choice['chosen_label']}**, chosen by `ensemble_choice = \"{choice['statistic']}\"`: "
        f"{choice['why']}.",
        "",
        "| candidate | arrives | mean (s) | p5 (s) | p50 (s) | p95 (s) | worst (s) | worst energy (Wh) | battery margin, worst member (Wh) |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for name, entry in summary.items():
        if entry["same_route_as"] != name:
            continue  # the same route as a candidate above: the same numbers
        t = entry["time_s"]
        lines.append(
            f"| {entry['label']}{' (written)' if name == choice['chosen'] else ''} | "
            f"{100 * entry['arrival_share']:.0f} % | "
            + " | ".join(format_value(t[k], digits=0) for k in ("mean", "p5", "p50", "p95", "worst"))
            + f" | {format_value(entry['energy_wh']['worst'], digits=1)} | "
            f"{format_value(entry['battery_margin_worst_member_wh'], digits=1)} |"
        )
    same = [f"{entry['label']} = {summary[entry['same_route_as']]['label']}"
            for name, entry in summary.items() if entry["same_route_as"] != name]
    if same:
        lines += ["", "Same routes: " + "; ".join(same) + "."]
    lines += ["", "| member | reaches | own route (s) | robust route (s) | route written (s) |", "| --- | --- | --- | --- | --- |"]
    for m in report["members"]:
        lines.append(
            f"| {m['member']} | {'yes' if m['reached'] else 'no'} | {format_value(m['own_time_s'], digits=0)} | "
            f"{format_value(m['robust_time_s'], digits=0)} | {format_value(m['chosen_time_s'], digits=0)} |"
        )
    return "\n".join(lines) + "\n"


def _figure(width_in: float, height_in: float):
    """A matplotlib Figure and its axes (no pyplot: nothing global, no display needed)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width_in, height_in), dpi=DPI, layout="constrained")
    return fig, fig.add_subplot()


def visits_png_bytes(ensemble) -> bytes:
    """How many members' paths pass through each cell, with the robust path (the paper's Fig. 10)."""
    problem = ensemble.mean_plan.problem
    wind, counts = problem.wind, ensemble.visit_counts
    rows, cols = counts.shape
    fig, ax = _figure(8.0, float(np.clip(7.0 * rows / cols, 3.0, 9.0)) + 1.0)
    h = wind.cell_size_m * _KM
    x0, y0 = wind.origin_x_m * _KM - h / 2, wind.origin_y_m * _KM - h / 2
    im = ax.imshow(np.ma.masked_equal(counts, 0), origin="lower", cmap="Blues", interpolation="nearest",
                   extent=(x0, x0 + cols * h, y0, y0 + rows * h), vmin=0, vmax=max(int(counts.max()), 1))
    fig.colorbar(im, ax=ax, shrink=0.85, label="members' paths through the cell")
    robust = wind.cell_centre_m(ensemble.robust_path.cells) * _KM
    ax.plot(robust[:, 0], robust[:, 1], color="red", lw=2.0, label="robust path (most visited cells)")
    start, goal = np.asarray(problem.start_m) * _KM, np.asarray(problem.goal_m) * _KM
    ax.plot(*start, "^", color="tab:green", ms=11, mec="black", ls="none", label="start")
    ax.plot(*goal, "*", color="tab:red", ms=15, mec="black", ls="none", label="goal")
    ax.set_aspect("equal")
    ax.set_xlabel("x east (km)")
    ax.set_ylabel("y north (km)")
    ax.set_title(f"Members' paths through each cell ({len(ensemble.members)} members)", fontsize=10)
    ax.legend(loc="upper left", fontsize=8, framealpha=0.9)
    return figure_png_bytes(fig)


def times_png_bytes(ensemble) -> bytes:
    """Each distinct candidate's flight time in every member: a box, with the members as dots."""
    shown = [c for c in ensemble.candidates if c.same_as == c.name]
    written = ensemble.candidate(ensemble.chosen).same_as
    fig, ax = _figure(8.0, float(np.clip(0.35 * len(shown) + 1.8, 3.0, 16.0)))
    rng = np.random.default_rng(0)  # fixed jitter: the same plan draws the same figure
    data, labels = [], []
    for k, c in enumerate(shown):
        times = c.times_s[np.isfinite(c.times_s)]
        data.append(times)
        labels.append(c.label + (" (written)" if c.name == written else ""))
        ax.plot(times, k + 1 + rng.uniform(-0.15, 0.15, times.size), "o", ms=3, alpha=0.6,
                color="tab:red" if c.name == "robust" else "tab:blue", zorder=3)
    ax.boxplot(data, orientation="horizontal", widths=0.6, showfliers=False, zorder=2)
    ax.set_yticks(np.arange(1, len(shown) + 1), labels, fontsize=8)
    ax.invert_yaxis()
    ax.set_xlabel("flight time in each member (s)")
    ax.set_title(f"Candidate routes across {len(ensemble.members)} members (dots: members)", fontsize=10)
    ax.grid(axis="x", alpha=0.3)
    return figure_png_bytes(fig)


def ensemble_figures(ensemble) -> dict:
    """File name → a function of no arguments giving its PNG bytes: ensemble_visits.png (visit
    counts and the robust path, like Case 3's) and ensemble_times.png (each candidate's time
    across the members)."""
    return {
        ENSEMBLE_FIGURES[0]: lambda: visits_png_bytes(ensemble),
        ENSEMBLE_FIGURES[1]: lambda: times_png_bytes(ensemble),
    }
