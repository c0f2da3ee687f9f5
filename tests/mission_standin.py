"""Missions for tests without the file loader: a real ``Mission`` on the paper's Case 1 field near
Brisbane, and a tangent-plane projection (an independent check of the local frame)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from shapely.geometry import Polygon

from windpath.inputs.geo import LocalGrid
from windpath.inputs.mission import Mission, PlannerSettings
from windpath.inputs.nofly import no_fly_mask
from windpath.vehicle.model import Vehicle
from windpath.wind.scenarios import get_scenario

EARTH_RADIUS_M = 6_371_008.8


@dataclass(frozen=True)
class TangentPlaneGrid:
    """Equirectangular projection about (lon0, lat0): exact enough over a few tens of km."""

    lon0_deg: float = 153.0
    lat0_deg: float = -27.5

    def to_lonlat(self, x_m, y_m):
        x, y = np.asarray(x_m, float), np.asarray(y_m, float)
        lat = self.lat0_deg + np.degrees(y / EARTH_RADIUS_M)
        lon = self.lon0_deg + np.degrees(x / (EARTH_RADIUS_M * math.cos(math.radians(self.lat0_deg))))
        return lon, lat

    def from_lonlat(self, lon, lat):
        lon, lat = np.asarray(lon, float), np.asarray(lat, float)
        y = np.radians(lat - self.lat0_deg) * EARTH_RADIUS_M
        x = np.radians(lon - self.lon0_deg) * EARTH_RADIUS_M * math.cos(math.radians(self.lat0_deg))
        return x, y


def standin_mission(*, shape=(12, 12), no_fly_zone=True, objective="paper", geographic=True, **planner) -> Mission:
    """A real :class:`Mission` on Case 1's field (a small grid) near Brisbane, without the file loader.

    Optionally a no-fly square in the middle, blocked in the grid.  ``planner`` keys go to
    :class:`PlannerSettings`.  ``geographic=False`` gives a projected grid without a CRS, whose
    no-fly zones are in the file's x / y metres.
    """
    scenario = get_scenario("paper-case1").with_grid(*shape)
    wind = scenario.wind
    grid = LocalGrid(is_geographic=True, lon0_deg=153.0, lat0_deg=-27.5) if geographic else LocalGrid.projected()
    zones = ()
    if no_fly_zone:
        rows, cols = wind.shape
        r0, r1, c0, c1 = rows // 2 - 1, rows // 2 + 1, cols // 2 - 1, cols // 2 + 1
        h = wind.cell_size_m
        xs = [(c0 - 0.5) * h, (c1 + 0.5) * h, (c1 + 0.5) * h, (c0 - 0.5) * h]
        ys = [(r0 - 0.5) * h, (r0 - 0.5) * h, (r1 + 0.5) * h, (r1 + 0.5) * h]
        corners = zip(*grid.to_lonlat(xs, ys)) if geographic else zip(xs, ys)
        zones = (Polygon(corners),)
    # as the loader does: every cell whose square touches a zone is blocked
    blocked = no_fly_mask(
        zones, grid, shape=wind.shape, cell_size_m=wind.cell_size_m, origin_x_m=wind.origin_x_m, origin_y_m=wind.origin_y_m
    )
    start_m = tuple(float(v) for v in wind.cell_centre_m(scenario.start))
    goal_m = tuple(float(v) for v in wind.cell_centre_m(scenario.goal))
    lonlat = {}
    for name, xy in (("start", start_m), ("goal", goal_m)):
        lonlat[name] = tuple(float(v) for v in grid.to_lonlat(*xy)) if geographic else None
    nothing = np.zeros(wind.shape, bool)
    return Mission(
        path="mission.toml",
        name="mission",
        wind=wind,
        blocked=blocked,
        blocked_no_data=nothing,
        blocked_outside=nothing,
        blocked_no_fly=blocked,
        start_cell=scenario.start,
        goal_cell=scenario.goal,
        start_xy_m=start_m,
        goal_xy_m=goal_m,
        start_lonlat=lonlat["start"],
        goal_lonlat=lonlat["goal"],
        grid=grid,
        is_geographic=geographic,
        vehicle=Vehicle(),
        planner=PlannerSettings(objective=objective, **planner),
        no_fly=zones,
        wind_time_used="2026-12-14T06:00:00Z",
    )
