"""The vertical profile of a route over levels: altitude against distance flown, each leg coloured
by the wind along its track (tailwind positive), level changes marked."""

from __future__ import annotations

import numpy as np

from windpath.outputs.figures.png import DPI, figure_png_bytes

__all__ = ["profile_figure", "profile_png_bytes"]


def profile_figure(distance_m, altitude_m, along_track_wind_mps, level_altitudes_m=(), title: str = ""):
    """A matplotlib Figure (no pyplot): ``distance_m`` and ``altitude_m`` (n,) at the waypoints,
    ``along_track_wind_mps`` (n − 1,) per leg; the file's levels as faint horizontal lines."""
    from matplotlib.collections import LineCollection
    from matplotlib.colors import TwoSlopeNorm
    from matplotlib.figure import Figure

    d = np.asarray(distance_m, float) / 1000.0
    z = np.asarray(altitude_m, float)
    wind = np.asarray(along_track_wind_mps, float)
    fig = Figure(figsize=(9.0, 4.0), dpi=DPI, layout="constrained")
    ax = fig.add_subplot()
    for level in level_altitudes_m:
        ax.axhline(float(level), color="0.85", lw=0.8, zorder=0)
    segments = np.stack([np.column_stack([d[:-1], z[:-1]]), np.column_stack([d[1:], z[1:]])], axis=1)
    changes = np.flatnonzero(np.diff(z) != 0)
    level = np.diff(z) == 0
    limit = max(float(np.max(np.abs(wind[level]))) if np.any(level) else 0.0, 0.1)
    lines = LineCollection(segments[level], cmap="coolwarm_r", norm=TwoSlopeNorm(0.0, -limit, limit), linewidths=3)
    lines.set_array(wind[level])
    ax.add_collection(lines)
    for i in changes:  # climbs and descents over a cell: black, whatever the wind
        ax.plot(d[i:i + 2], z[i:i + 2], color="k", lw=1.5, zorder=2)
    ax.scatter(d[changes + 1], z[changes + 1], marker="^", color="k", s=25, zorder=3, label="level change")
    ax.plot(d[[0, -1]], z[[0, -1]], "o", color="k", ms=5, zorder=3)
    span = float(np.ptp(np.concatenate([z, np.asarray(level_altitudes_m, float)]))) or 100.0
    ax.set_xlim(float(d.min()), float(d.max()) if d.max() > d.min() else float(d.min()) + 1.0)
    ax.set_ylim(float(min(z.min(), *level_altitudes_m) if len(level_altitudes_m) else z.min()) - 0.1 * span,
                float(max(z.max(), *level_altitudes_m) if len(level_altitudes_m) else z.max()) + 0.1 * span)
    ax.set_xlabel("distance flown (km)")
    ax.set_ylabel("altitude (m)")
    fig.colorbar(lines, ax=ax, label="wind along the track (m/s, + tailwind)")
    if len(changes):
        ax.legend(loc="best", fontsize="small")
    if title:
        ax.set_title(title, fontsize="medium")
    return fig


def profile_png_bytes(*args, dpi: int = DPI, **kwargs) -> bytes:
    """:func:`profile_figure` as PNG bytes (:func:`~windpath.outputs.figures.png.figure_png_bytes`)."""
    return figure_png_bytes(profile_figure(*args, **kwargs), dpi)
