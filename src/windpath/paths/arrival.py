"""Where a route arrives: the first point within the arrival radius of the goal.

A ground station counts a mission's last waypoint reached once the vehicle is within its
acceptance radius; a glider fixes its position only when it surfaces, so it cannot aim at a
point more closely than that.  With an arrival radius ``R`` a route ends where it first comes
within ``R`` of the goal point — the circle's crossing on the leg that enters it — and is flown
no further.  ``R = 0`` keeps the route as it is, ending at the goal itself.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["clip_at_arrival", "straight_to_arrival"]


def _entry(p: np.ndarray, q: np.ndarray, goal: np.ndarray, radius: float) -> np.ndarray | None:
    """The first point of the leg p → q within ``radius`` of ``goal`` (p outside), or None."""
    d, f = q - p, p - goal
    a, b, c = float(d @ d), 2.0 * float(f @ d), float(f @ f) - radius * radius
    if a == 0.0:
        return None
    disc = b * b - 4.0 * a * c
    if disc < 0.0:
        return None
    t = (-b - math.sqrt(disc)) / (2.0 * a)
    return p + t * d if 0.0 <= t <= 1.0 else None


def clip_at_arrival(points_m: np.ndarray, goal_m, radius_m: float) -> tuple[np.ndarray, int]:
    """``points_m`` ((n, 2) metres) up to where it first comes within ``radius_m`` of ``goal_m``.

    Returns (the clipped (m, 2) polyline, its number of legs m − 1): the vertices before the
    leg that enters the circle, then the point where that leg crosses it.  The polyline is
    returned whole when ``radius_m`` is 0 or it never comes that close; its first point is
    kept even when it already lies within the circle.
    """
    points = np.asarray(points_m, float)
    if radius_m <= 0 or len(points) < 2:
        return points, len(points) - 1
    goal = np.asarray(goal_m, float)
    inside = np.hypot(*(points - goal).T) <= radius_m
    if inside[0]:
        return points[:1], 0
    for i in range(len(points) - 1):
        entry = _entry(points[i], points[i + 1], goal, radius_m)
        if entry is None:
            continue
        if np.array_equal(entry, points[i]):  # the vertex lies on the circle: no empty last leg
            return points[: i + 1], i
        return np.vstack([points[: i + 1], entry]), i + 1
    return points, len(points) - 1


def straight_to_arrival(start_m, goal_m, radius_m: float) -> np.ndarray:
    """(2, 2) the straight line from ``start_m`` toward ``goal_m``, ending ``radius_m`` short of it
    (the line every route of the plan is compared with)."""
    line = np.array([start_m, goal_m], float)
    return clip_at_arrival(line, goal_m, radius_m)[0] if radius_m > 0 else line
