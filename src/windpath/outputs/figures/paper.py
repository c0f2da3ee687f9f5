"""Figures in the spirit of the paper's Figs. 6–11 (matplotlib, written to PNG files).

Axes are in km (x east, y north), times in seconds; the start is a triangle and the target a
circle, as in the paper.  Colours, line styles and markers come from
:mod:`windpath.outputs.figures.style`, the same in every figure.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only: never open a window
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import BoundaryNorm  # noqa: E402
from matplotlib.ticker import MaxNLocator  # noqa: E402
from matplotlib.transforms import offset_copy  # noqa: E402

from windpath.evaluation.timing import PathTiming  # noqa: E402
from windpath.outputs.figures.png import DPI, PNG_OPTIONS  # noqa: E402
from windpath.outputs.figures.style import (  # noqa: E402
    COUNT_CMAP,
    FAILURE_STYLE,
    KM,
    PERTURBED_STYLE,
    POINT_STYLES,
    REVERSED_REGION_STYLE,
    WIND_CMAP,
    planner_style,
)
from windpath.wind.field import WindField  # noqa: E402

__all__ = [
    "DPI", "draw_wind", "new_figure", "plot_displacement", "plot_visit_counts", "plot_wind_and_path", "save_png",
    "draw_paths", "draw_region_outline",
]

_KM = KM

#: margins (inches: left, right, bottom, top) around a map's axes, its colour bar inside them,
#: and around a plot's; a title of n lines adds (n − 1) · TITLE_LINE_IN on top.  Fixed, not
#: measured by a layout engine: laying a figure out cost 40 % of drawing it (0.6 s of a paper run's CPU)
MAP_MARGINS_IN = (0.8, 0.15, 0.45, 0.25)
PLOT_MARGINS_IN = (0.8, 0.15, 0.6, 0.4)
TITLE_LINE_IN = 0.22


def new_figure(figsize: tuple[float, float], *, margins_in: tuple[float, float, float, float] = MAP_MARGINS_IN,
               title: str = ""):
    """``plt.subplots`` at the PNGs' resolution (:data:`DPI`) with the axes ``margins_in`` (inches)
    from the edges, room made for ``title``'s lines; returns (figure, axes)."""
    fig, ax = plt.subplots(figsize=figsize, dpi=DPI)
    left, right, bottom, top = margins_in
    top += TITLE_LINE_IN * title.count("\n")
    width, height = figsize
    fig.subplots_adjust(left=left / width, right=1 - right / width, bottom=bottom / height, top=1 - top / height)
    return fig, ax


def save_png(fig, out_png: Path) -> Path:
    """Write ``fig`` (laid out by :func:`new_figure`'s margins) as a PNG and close it."""
    try:
        fig.savefig(out_png, dpi=DPI, pil_kwargs=PNG_OPTIONS)
    finally:
        plt.close(fig)
    return out_png


def draw_wind(ax, wind: WindField, *, stride: int | None = None) -> None:
    """Wind arrows (length ∝ speed) with a colour bar of speed, on ``ax`` in km."""
    rows, cols = wind.shape
    stride = stride or max(1, int(np.ceil(max(rows, cols) / 30)))
    x, y = wind.cell_centres_m()
    sl = (slice(None, None, stride), slice(None, None, stride))
    speed = wind.speed_mps
    q = ax.quiver(
        x[sl] * _KM, y[sl] * _KM, wind.u_mps[sl], wind.v_mps[sl], speed[sl],
        cmap=WIND_CMAP, angles="xy", scale_units="xy",
        scale=float(max(speed.max(), 1e-9)) / (0.9 * stride * wind.cell_size_m * _KM),
        width=0.004, zorder=1,
    )
    ax.figure.colorbar(q, ax=ax, shrink=0.8, label="wind speed (m/s)")


def _frame(ax, wind: WindField, title: str) -> None:
    rows, cols = wind.shape
    h = wind.cell_size_m * _KM
    ax.set_xlim((wind.origin_x_m * _KM) - h / 2, (wind.origin_x_m * _KM) + (cols - 0.5) * h)
    ax.set_ylim((wind.origin_y_m * _KM) - h / 2, (wind.origin_y_m * _KM) + (rows - 0.5) * h)
    ax.set_aspect("equal")
    ax.set_xlabel("x, east (km)")
    ax.set_ylabel("y, north (km)")
    ax.set_title(title)


def _endpoints(ax, wind: WindField, start, goal) -> None:
    s, g = wind.cell_centre_m(start) * _KM, wind.cell_centre_m(goal) * _KM
    ax.plot(*s, **POINT_STYLES["start"], zorder=6)
    ax.plot(*g, **POINT_STYLES["goal"], zorder=6)


def draw_region_outline(ax, wind: WindField, mask: np.ndarray, label: str) -> None:
    """Outline the cells of ``mask`` ((rows, cols) bool), e.g. Case 2's reversed-wind disc."""
    if not np.any(mask):
        return
    x, y = wind.cell_centres_m()
    ax.contour(x * _KM, y * _KM, np.asarray(mask, float), levels=[0.5], zorder=3, **REVERSED_REGION_STYLE)
    ax.plot([], [], color=REVERSED_REGION_STYLE["colors"], ls="--", lw=REVERSED_REGION_STYLE["linewidths"], label=label)


def draw_paths(ax, wind: WindField, paths: dict[str, np.ndarray], *, points_m: dict | None = None) -> None:
    """Planners' paths in their styles; ``paths`` maps a planner key (:data:`PLANNER_STYLES`) to
    (n, 2) [row, col] cells, ``points_m`` to (n, 2) x, y metres instead.  Each is shifted on the
    screen by a point or two, so paths on the same cells stay apart and every colour shows."""
    items = [(k, wind.cell_centre_m(np.asarray(c))) for k, c in paths.items()]
    items += list((points_m or {}).items())
    n = len(items)
    for i, (key, pts) in enumerate(items):
        style = planner_style(key)
        shift = (i - (n - 1) / 2) * 1.5  # points
        transform = offset_copy(ax.transData, fig=ax.figure, x=shift, y=-shift, units="points")
        ax.plot(pts[:, 0] * _KM, pts[:, 1] * _KM, transform=transform, zorder=4 + i * 0.01, **style.kwargs())


def _draw_failure(ax, wind: WindField, cells) -> None:
    pts = wind.cell_centre_m(np.asarray(cells)) * _KM
    ax.plot(pts[:, 0], pts[:, 1], zorder=5, **FAILURE_STYLE.kwargs())
    ax.plot(*pts[-1], marker="X", ms=12, color=FAILURE_STYLE.color, mec="k", ls="none", zorder=6, label="failure")


def _finish(fig, ax, wind: WindField, start, goal, title: str, out_png: Path) -> Path:
    """Start and target markers, axes, legend; write the PNG and close the figure."""
    _endpoints(ax, wind, start, goal)
    _frame(ax, wind, title)
    ax.legend(loc="upper left", fontsize=8, framealpha=0.9)
    return save_png(fig, out_png)


def plot_wind_and_path(
    wind: WindField,
    start,
    goal,
    out_png: Path,
    *,
    paths: dict[str, np.ndarray] | None = None,
    title: str = "",
    failure=None,
    perturbed=(),
    region=None,
) -> Path:
    """Figs. 6–9: the wind field as arrows, with paths in their planners' styles.

    Args:
        paths: planner key (``"paper_mdp"``, ``"straight_line"``, ``"robust"``, ...) → (n, 2) [row, col].
        failure: (n, 2) [row, col] of a policy's walk that does not reach the goal (drawn as a
            failure, never as a path), or None.
        perturbed: [row, col] paths drawn thin and grey under the others (Case 3's 21 plans).
        region: (label, (rows, cols) bool) cells to outline (Case 2's reversed disc), or None.
    """
    fig, ax = new_figure((7.5, 6.5), title=title)
    draw_wind(ax, wind)
    if region is not None:
        draw_region_outline(ax, wind, region[1], region[0])
    for k, cells in enumerate(perturbed):
        pts = wind.cell_centre_m(np.asarray(cells)) * _KM
        ax.plot(pts[:, 0], pts[:, 1], zorder=3.5, alpha=0.7, **PERTURBED_STYLE.kwargs(label=PERTURBED_STYLE.label if k == 0 else None))
    draw_paths(ax, wind, paths or {})
    if failure is not None:
        _draw_failure(ax, wind, failure)
    return _finish(fig, ax, wind, start, goal, title, out_png)


def plot_visit_counts(
    wind: WindField, counts: np.ndarray, robust_cells: np.ndarray, start, goal, out_png: Path, *, title: str = ""
) -> Path:
    """Fig. 10: how many perturbed plans visit each cell, with the robust path in red."""
    fig, ax = new_figure((7.5, 6.5), title=title)
    rows, cols = counts.shape
    h = wind.cell_size_m * _KM
    x0, y0 = wind.origin_x_m * _KM - h / 2, wind.origin_y_m * _KM - h / 2
    shown = np.ma.masked_equal(counts, 0)
    top = max(int(counts.max()), 1)
    # one colour per whole count, ticks on whole numbers only
    norm = BoundaryNorm(np.arange(0.5, top + 1.5), plt.get_cmap(COUNT_CMAP).N)
    im = ax.imshow(
        shown, origin="lower", cmap=COUNT_CMAP, norm=norm, extent=(x0, x0 + cols * h, y0, y0 + rows * h), zorder=0,
    )
    bar = fig.colorbar(im, ax=ax, shrink=0.8, label="plans visiting the cell")
    bar.locator = MaxNLocator(integer=True)
    bar.update_ticks()
    draw_paths(ax, wind, {"robust": np.asarray(robust_cells)})
    return _finish(fig, ax, wind, start, goal, title, out_png)


def plot_displacement(timings: dict[str, PathTiming], out_png: Path, *, title: str = "") -> Path:
    """Fig. 11: distance flown along each path (km) against time (s); keys are planner keys
    (``"paper_mdp"``, ``"straight_line"``, ``"robust"``) drawn in their styles."""
    fig, ax = new_figure((7, 4.5), margins_in=PLOT_MARGINS_IN, title=title)
    for key, timing in timings.items():
        style = planner_style(key)
        ax.plot(timing.cumulative_time_s, timing.cumulative_distance_m * _KM,
                **style.kwargs(label=f"{style.label}: {timing.time_s:.1f} s, {timing.distance_m * _KM:.2f} km",
                               marker="", lw=min(style.lw, 3.0)))
    ax.set_xlabel("time (s)")
    ax.set_ylabel("distance flown along the path (km)")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=9)
    return save_png(fig, out_png)
