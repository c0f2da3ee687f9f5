"""One look for every paper figure: a colour, line style and marker per planner and per point,
the colour maps, and the units (km on the axes, seconds for times).

Every figure module draws through these, so the MDP path is the same orange in the wind
figures, the displacement plots and the planner comparison, and the straight line is always the
black dashed line.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = [
    "KM", "LineStyle", "PLANNER_STYLES", "POINT_STYLES", "WIND_CMAP", "COUNT_CMAP", "planner_style",
    "FAILURE_STYLE", "PERTURBED_STYLE", "REVERSED_REGION_STYLE",
]

#: metres to kilometres: every axis is in km
KM = 1e-3
#: colour map of wind speed in every figure
WIND_CMAP = "viridis"
#: colour map of counts (plans visiting a cell)
COUNT_CMAP = "Blues"


@dataclass(frozen=True)
class LineStyle:
    """How one planner's path is drawn: label, colour, dash pattern, marker and line width."""

    label: str
    color: str
    ls: object
    marker: str
    lw: float

    def kwargs(self, **extra) -> dict:
        """Keyword arguments for ``Axes.plot``."""
        return {"color": self.color, "ls": self.ls, "marker": self.marker, "lw": self.lw, "label": self.label,
                "ms": 4, **extra}


#: one style per planner, by the keys of :mod:`windpath.workflows.compare` (and the paper's
#: MDP path, the robust path of Case 3); widths fall in drawing order so that paths on top of
#: each other still show every colour
PLANNER_STYLES: dict[str, LineStyle] = {
    "straight_line": LineStyle("straight line", "black", (0, (6, 3)), "", 1.8),
    "paper_mdp": LineStyle("paper MDP", "tab:orange", "-", "o", 4.5),
    "time_mdp": LineStyle("time MDP", "tab:blue", "-", "s", 3.2),
    "energy_mdp": LineStyle("energy MDP", "tab:cyan", (0, (4, 2)), "D", 2.2),
    "shortest_path": LineStyle("shortest path (mean wind)", "tab:purple", (0, (1, 1.5)), "v", 1.8),
    "robust": LineStyle("robust path (most visited cells)", "tab:red", "-", "o", 2.8),
}
#: Case 3's perturbed plans: thin, grey, under everything else
PERTURBED_STYLE = LineStyle("plans on the perturbed fields (ζσ)", "0.45", "-", "", 0.9)
#: a walk of a policy that fails: never drawn as a path
FAILURE_STYLE = LineStyle("policy walk until failure (goal NOT reached)", "tab:brown", (0, (2, 2)), "x", 1.8)
#: outline of Case 2's reversed-wind disc
REVERSED_REGION_STYLE = {"colors": "magenta", "linewidths": 2.0, "linestyles": "--"}
#: the points: start a green triangle, goal (the paper's target) a gold circle
POINT_STYLES = {
    "start": {"marker": "^", "ms": 12, "color": "tab:green", "mec": "k", "ls": "none", "label": "start"},
    "goal": {"marker": "o", "ms": 12, "color": "gold", "mec": "k", "ls": "none", "label": "goal"},
}


def planner_style(name: str) -> LineStyle:
    """The style of planner ``name`` (a grey solid line for one without its own)."""
    return PLANNER_STYLES.get(name, LineStyle(name, "0.3", "-", "", 1.5))
