"""Figures in the spirit of the paper's Figs. 6–11 (matplotlib, written to PNG files).

Axes are in km (x east, y north); the start is a triangle and the target a circle, as in the paper.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only: never open a window
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from windpath.evaluation.timing import PathTiming  # noqa: E402
from windpath.wind.field import WindField  # noqa: E402

__all__ = ["DPI", "draw_wind", "new_figure", "plot_displacement", "plot_visit_counts", "plot_wind_and_path", "save_png"]

_KM = 1e-3
#: resolution of the PNGs, dots per inch; figures are made at it, so that laying them out and
#: rendering them measure the text once, at the same size
DPI = 120
#: zlib level of the PNGs: 1 encodes about twice as fast as PIL's default 6, for files ~10 % larger
_PNG_OPTIONS = {"compress_level": 1}


def new_figure(figsize: tuple[float, float], **kwargs):
    """``plt.subplots`` at the PNGs' resolution (:data:`DPI`); returns (figure, axes)."""
    return plt.subplots(figsize=figsize, dpi=DPI, **kwargs)


def save_png(fig, out_png: Path, *, tight: bool = True) -> Path:
    """Lay ``fig`` out (``tight``: once, with ``tight_layout``), write it as a PNG and close it."""
    if tight:
        fig.tight_layout()
        # tight_layout leaves a placeholder layout engine behind, and savefig draws a figure that
        # has one an extra time to lay it out again: the layout is done, drop the engine
        fig.set_layout_engine(None)
    try:
        fig.savefig(out_png, dpi=DPI, pil_kwargs=_PNG_OPTIONS)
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
        cmap="viridis", angles="xy", scale_units="xy",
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
    ax.plot(*s, marker="^", ms=12, color="tab:green", mec="k", ls="none", label="start", zorder=5)
    ax.plot(*g, marker="o", ms=12, color="tab:red", mec="k", ls="none", label="target", zorder=5)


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
) -> Path:
    """Figs. 6–9: the wind field as arrows, with labelled paths ((n, 2) [row, col] each)."""
    fig, ax = new_figure((7.5, 6.5))
    draw_wind(ax, wind)
    styles = [("tab:orange", "-"), ("k", "--"), ("tab:red", "-"), ("tab:blue", ":")]
    for (label, cells), (colour, ls) in zip((paths or {}).items(), styles):
        pts = wind.cell_centre_m(np.asarray(cells)) * _KM
        ax.plot(pts[:, 0], pts[:, 1], color=colour, ls=ls, lw=2.5, marker=".", label=label, zorder=4)
    return _finish(fig, ax, wind, start, goal, title, out_png)


def plot_visit_counts(
    wind: WindField, counts: np.ndarray, robust_cells: np.ndarray, start, goal, out_png: Path, *, title: str = ""
) -> Path:
    """Fig. 10: how many perturbed plans visit each cell, with the robust path in red."""
    fig, ax = new_figure((7.5, 6.5))
    rows, cols = counts.shape
    h = wind.cell_size_m * _KM
    x0, y0 = wind.origin_x_m * _KM - h / 2, wind.origin_y_m * _KM - h / 2
    shown = np.ma.masked_equal(counts, 0)
    im = ax.imshow(
        shown, origin="lower", cmap="Blues", extent=(x0, x0 + cols * h, y0, y0 + rows * h),
        vmin=0, vmax=max(int(counts.max()), 1), zorder=0,
    )
    fig.colorbar(im, ax=ax, shrink=0.8, label="plans visiting the cell")
    pts = wind.cell_centre_m(np.asarray(robust_cells)) * _KM
    ax.plot(pts[:, 0], pts[:, 1], color="red", lw=2.5, marker=".", label="robust path (most visited cells)", zorder=4)
    return _finish(fig, ax, wind, start, goal, title, out_png)


def plot_displacement(timings: dict[str, PathTiming], out_png: Path, *, title: str = "") -> Path:
    """Fig. 11: distance flown along each path (m) against time (minutes)."""
    fig, ax = new_figure((7, 4.5))
    for (label, timing), ls in zip(timings.items(), ("--", "-", ":", "-.")):
        ax.plot(timing.cumulative_time_s / 60.0, timing.cumulative_distance_m, ls=ls, lw=2,
                label=f"{label}: {timing.time_s:.1f} s, {timing.distance_m / 1000:.2f} km")
    ax.set_xlabel("time (min)")
    ax.set_ylabel("distance flown along the path (m)")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=9)
    return save_png(fig, out_png)
