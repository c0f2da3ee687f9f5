"""A stand-in for ``windpath.inputs.mission.Mission`` (the loader is built separately): the same
attribute names, on the paper's Case 1 field placed near Brisbane by a local tangent-plane grid."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
from shapely.geometry import Polygon

from windpath.vehicle.model import Vehicle
from windpath.wind.field import WindField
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


@dataclass(frozen=True)
class LocalGrid:
    """A grid with no geographic reference (a projected mission without a CRS)."""

    def to_lonlat(self, x_m, y_m):
        from windpath.errors import DataError

        raise DataError("this grid has no geographic reference")

    def from_lonlat(self, lon, lat):
        from windpath.errors import DataError

        raise DataError("this grid has no geographic reference")

    def from_source(self, x, y):
        """The file's own x / y are the local metres."""
        return np.asarray(x, float), np.asarray(y, float)


@dataclass(frozen=True)
class PlannerStandin:
    """Like the loader's PlannerSettings: gamma None means the objective's own default."""

    objective: str = "paper"
    cell_size_m: float = 1000.0
    gamma: float | None = None
    goal_reward: float = 1000.0
    sigma_omega_deg: float = 20.0
    tolerance: float = 1e-6
    max_iter: int = 10_000
    action_model: str | None = None

    @property
    def discount(self) -> float:
        if self.gamma is not None:
            return self.gamma
        return 0.95 if self.objective == "paper" else 1.0


@dataclass(frozen=True)
class MissionStandin:
    path: str
    wind: WindField
    blocked: np.ndarray
    start_cell: tuple[int, int]
    goal_cell: tuple[int, int]
    start_lonlat: tuple[float, float] | None
    goal_lonlat: tuple[float, float] | None
    grid: object
    is_geographic: bool
    vehicle: Vehicle
    planner: PlannerStandin = field(default_factory=PlannerStandin)
    no_fly: tuple = ()
    wind_time_used: str = "2026-12-14T06:00:00Z"
    wind_source: str = "scenario paper-case1 (test stand-in)"
    altitude_m: float = 120.0


def standin_mission(*, shape=(12, 12), no_fly_zone=True, objective="paper", geographic=True) -> MissionStandin:
    """Case 1 on a small grid; optionally a no-fly square in the middle, blocked in the grid."""
    scenario = get_scenario("paper-case1").with_grid(*shape)
    wind = scenario.wind
    grid = TangentPlaneGrid()
    blocked = np.zeros(wind.shape, bool)
    zones = ()
    if no_fly_zone:
        rows, cols = wind.shape
        r0, r1, c0, c1 = rows // 2 - 1, rows // 2 + 1, cols // 2 - 1, cols // 2 + 1
        blocked[r0 : r1 + 1, c0 : c1 + 1] = True
        h = wind.cell_size_m
        xs = (c0 - 0.5) * h, (c1 + 0.5) * h
        ys = (r0 - 0.5) * h, (r1 + 0.5) * h
        lon, lat = grid.to_lonlat([xs[0], xs[1], xs[1], xs[0]], [ys[0], ys[0], ys[1], ys[1]])
        zones = (Polygon(zip(lon, lat)),)
    start_ll = tuple(float(v) for v in grid.to_lonlat(*wind.cell_centre_m(scenario.start)))
    goal_ll = tuple(float(v) for v in grid.to_lonlat(*wind.cell_centre_m(scenario.goal)))
    mission = MissionStandin(
        path="mission.toml",
        wind=wind,
        blocked=blocked,
        start_cell=scenario.start,
        goal_cell=scenario.goal,
        start_lonlat=start_ll,
        goal_lonlat=goal_ll,
        grid=grid,
        is_geographic=True,
        vehicle=Vehicle(),
        planner=PlannerStandin(objective=objective),
        no_fly=zones,
    )
    if not geographic:
        # on a grid without CRS the zones are given in the file's x / y metres
        zones_m = tuple(Polygon(zip(*grid.from_lonlat(*np.asarray(z.exterior.coords).T))) for z in zones)
        mission = replace(mission, grid=LocalGrid(), is_geographic=False, start_lonlat=None, goal_lonlat=None,
                          no_fly=zones_m)
    return mission
