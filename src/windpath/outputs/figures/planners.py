"""Figure: the planners' paths and one simulated flight each, over the wind.

Axes in kilometres (x east, y north).  Matplotlib is imported with the Agg backend, so the
figure is drawn without a display.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402
from matplotlib.transforms import offset_copy  # noqa: E402

from windpath.errors import InvalidParameterError  # noqa: E402
from windpath.outputs.figures.paper import draw_region_outline, new_figure, save_png  # noqa: E402
from windpath.outputs.figures.style import KM, POINT_STYLES, WIND_CMAP, planner_style  # noqa: E402
from windpath.wind.field import WindField  # noqa: E402

__all__ = ["planners_figure", "save_planners_figure"]

def planners_figure(wind: WindField, results: dict, start, goal, *, blocked=None, title: str | None = None, region=None):
    """Planned paths (solid) and the first simulated flight of each planner (dotted) on the wind arrows.

    Args:
        wind: the field whose mean arrows are drawn.
        results: planner name → :class:`~windpath.workflows.compare.PlannerResult` (skipped ones are left out).
        start, goal: (row, col) cells, drawn as a triangle and a circle.
        blocked: (rows, cols) obstacle cells, shaded.
        title: the figure's title.
        region: (label, (rows, cols) bool) cells to outline (Case 2's reversed disc), or None.

    Returns:
        the matplotlib Figure.
    """
    km = KM
    x, y = wind.cell_centres_m()
    title = title or "Planned paths (solid) and simulated flights (dotted)"
    fig, ax = new_figure((8, 7.5), title=title)
    if blocked is not None and np.any(blocked):
        h = wind.cell_size_m * km
        ax.imshow(
            np.where(np.asarray(blocked, bool), 1.0, np.nan),
            origin="lower",
            cmap="Greys",
            vmin=0,
            vmax=1.5,
            extent=(x.min() * km - h / 2, x.max() * km + h / 2, y.min() * km - h / 2, y.max() * km + h / 2),
        )
    arrows = ax.quiver(
        x * km, y * km, wind.u_mps, wind.v_mps, wind.speed_mps, cmap=WIND_CMAP, alpha=0.55, angles="xy", pivot="middle"
    )
    fig.colorbar(arrows, ax=ax, label="mean wind speed (m/s)", shrink=0.8)
    if region is not None:
        draw_region_outline(ax, wind, region[1], region[0])
    shown = [(name, r) for name, r in results.items() if not r.skipped]
    n = len(shown)
    for i, (name, r) in enumerate(shown):
        style = planner_style(name)
        extra = ""
        if r.mc is not None:
            extra = f" — MC arrival {r.mc_arrival_probability:.0%}"
        planned = r.points_m if len(r.points_m) else wind.cell_centre_m(r.cells)
        # shifted a point or two on the screen: planners that agree still show every line
        shift = (i - (n - 1) / 2) * 1.5
        transform = offset_copy(ax.transData, fig=fig, x=shift, y=-shift, units="points")
        ax.plot(planned[:, 0] * km, planned[:, 1] * km, transform=transform, zorder=4 + 0.01 * i,
                **style.kwargs(label=f"{style.label}{extra}", marker="", markevery=None))
        if r.mc is not None and r.mc.trajectories:
            traj = r.mc.trajectories[0]
            ax.plot(traj[:, 1] * km, traj[:, 2] * km, ":", color=style.color, lw=1.2, zorder=3.9)
    sx, sy = wind.cell_centre_m(start)
    gx, gy = wind.cell_centre_m(goal)
    ax.plot(sx * km, sy * km, **POINT_STYLES["start"], zorder=6)
    ax.plot(gx * km, gy * km, **POINT_STYLES["goal"], zorder=6)
    ax.plot([], [], ":", color="grey", label="one simulated flight (dotted)")
    h = wind.cell_size_m * km
    ax.set_xlim(x.min() * km - h / 2, x.max() * km + h / 2)
    ax.set_ylim(y.min() * km - h / 2, y.max() * km + h / 2)
    ax.set_aspect("equal")
    ax.set_xlabel("x east (km)")
    ax.set_ylabel("y north (km)")
    ax.set_title(title)
    ax.legend(loc="upper left", fontsize=8, framealpha=0.85)
    return fig


def save_planners_figure(path, wind: WindField, results: dict, start, goal, *, blocked=None, title=None, region=None) -> Path:
    """Draw :func:`planners_figure` and write it as a PNG to ``path``; returns the path."""
    path = Path(path)
    if path.suffix.lower() != ".png":
        raise InvalidParameterError(f"the planners figure is written as PNG; give a .png file name, got {path.name}")
    if not path.parent.exists():
        raise InvalidParameterError(f"the folder {path.parent} does not exist; create it first")
    fig = planners_figure(wind, results, start, goal, blocked=blocked, title=title, region=region)
    return save_png(fig, path)
