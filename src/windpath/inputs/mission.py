"""A mission file (TOML): which wind, which vehicle, from where to where, and how to plan.

Example::

    [wind]
    file = "wind.nc"            # relative to this file
    u = "u10"                   # optional: found by standard_name or common names
    sigma_speed_mps = 1.5       # optional: σ instead of (or where there is no) ensemble spread

    [vehicle]
    preset = "paper"            # or airspeed_mps = 20.0, cruise_power_w = ..., ...

    [mission]
    start = { lat = -27.47, lon = 153.02 }
    goal = { lat = -27.90, lon = 153.40 }
    no_fly = "zones.geojson"
    departure = 2026-12-14T06:00:00Z

    [planner]
    objective = "time"
    cell_size_m = 1000.0

:func:`load_mission` reads the file, loads and resamples the wind onto a local metric grid
(see :mod:`windpath.inputs.geo`) and returns a :class:`Mission` ready to plan.
"""

from __future__ import annotations

import datetime as _dt
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import shapely

from windpath.angles import N_DIRECTIONS
from windpath.errors import DataError, InvalidParameterError
from windpath.inputs.forecast_steps import (
    MissionForecast,
    check_window_covered,
    departure_window,
    load_forecast_steps,
)
from windpath.inputs.geo import (
    PROJECTION_STRETCH_WARNING,
    LocalGrid,
    lonlat_box,
    mission_grid,
    projection_scales,
    resample_wind,
)
from windpath.inputs.levels import LevelMissionSettings, level_mission_keys
from windpath.inputs.nofly import (
    NoFlyZone,
    load_no_fly_zones,
    no_fly_mask,
    wrapped_to_180,
    zone_containing,
    zones_in_local,
)
from windpath.inputs.schema import (
    ALLOWED_KEYS,
    OBJECTIVES,
    PlannerSettings,
    arrival_radius,
    mission_name,
    mission_vertical,
    planner_settings,
    point_setting,
    read_mission_toml,
    resolve_path,
    vehicle_settings,
    wind_options,
)
from windpath.inputs.windfile.loader import load_wind, load_wind_members, parse_time
from windpath.inputs.windfile.memory import check_fits
from windpath.inputs.windfile.times import DepartureOutsideTimes
from windpath.inputs.windfile.winddata import WindData
from windpath.objectives.energy import EnergyObjective, energy_airspeeds_mps
from windpath.vehicle.model import Vehicle
from windpath.wind.field import WindField

__all__ = ["ALLOWED_KEYS", "OBJECTIVES", "Mission", "PlannerSettings", "WindSource", "load_mission"]


@dataclass(frozen=True)
class WindSource:
    """Where a mission's wind came from (for reports).

    Attributes:
        file: the wind file's path; u_name, v_name: the variables used; units: u's units.
        members: ensemble members reduced (1 without ensemble); member_used: the one picked, or None.
        level, level_name: the vertical level used, or None.
        time_used: ISO UTC time of the step used, or None; n_times: steps in the file.
        sigma_speed, sigma_direction: where σ came from: "ensemble", a variable name,
            "mission" (a value in the mission file) or "none".
        projection: a description of the local frame.
        depth_average_m: (shallowest, deepest) depth, m, the current was averaged over (a glider's
            ``[mission] dive_depth_m``), or None.
        level_units, level_kind, level_label: the level used as the file stores it (its axis's
            units), its kind (pressure, height, depth, model) and in words ("850 hPa",
            "10 m above ground"), or None without a level.
        vector_frame: "east_north" or "grid" (components along the projected grid's x / y);
            grid_layout: "geographic", "projected" or "curvilinear" (resampled).
        select, grib_filter: the [wind] select and grib_filter tables used (empty when none).
        notes: what the loader did or doubted (a resampled grid, 2-D latitude / longitude that
            disagree with the grid mapping ...).
        read_shape, read_extent: the part of the file read, in its own coordinates: (ny, nx)
            points and (x first, x last, y first, y last) (degrees on a geographic file), or None.
    """

    file: str
    u_name: str
    v_name: str
    units: str
    members: int
    member_used: int | None
    level: float | None
    level_name: str | None
    time_used: str | None
    n_times: int
    sigma_speed: str
    sigma_direction: str
    projection: str
    level_units: str | None = None
    level_kind: str | None = None
    level_label: str | None = None
    vector_frame: str = "east_north"
    grid_layout: str = "geographic"
    select: dict = field(default_factory=dict)
    grib_filter: dict = field(default_factory=dict)
    notes: tuple[str, ...] = field(default=())
    depth_average_m: tuple[float, float] | None = None
    read_shape: tuple[int, int] | None = None
    read_extent: tuple[float, float, float, float] | None = None


@dataclass(frozen=True)
class Mission:
    """A mission ready to plan, on a local metric grid.

    Attributes:
        path: the mission file; name: its label (the file's stem unless [mission] name is set).
        wind: WindField (rows, cols) on the local grid; cells with no data hold zero wind.
        blocked: (rows, cols) obstacle cells = blocked_no_data | blocked_outside | blocked_no_fly.
        blocked_no_data: cells touching missing values in the file (land in a current file).
        blocked_outside: cells whose centre lies outside the file's extent.
        blocked_no_fly: cells whose square intersects a no-fly zone.
        start_cell, goal_cell: (row, col).
        start_xy_m, goal_xy_m: exact local positions, metres (the start is a cell centre).
        start_lonlat, goal_lonlat: (lon, lat) degrees, or None on a projected grid without CRS.
        grid: the LocalGrid (to_lonlat / from_lonlat / to_source / from_source).
        is_geographic: True when the wind file is a latitude/longitude grid.
        vehicle: the Vehicle; planner: the PlannerSettings.
        no_fly: no-fly zones as 2-D shapely geometries in lon/lat, cut at ±180° into
            -180 .. 180 (file x/y on a projected grid without CRS), for drawing; no_fly_files:
            the file of each; no_fly_names: how messages name each (``"name"`` or ``feature 3``).
        departure: ISO UTC departure time, or None.
        departure_window: (earliest, latest) ISO UTC times to choose the departure from, or None.
        forecast: the wind of every forecast step from the departure on, on the planning grid
            (:class:`~windpath.inputs.forecast_steps.MissionForecast`), or None for a file with
            one step.
        altitude_m, depth_m: [mission] altitude above home (aircraft) and depth below the surface
            (underwater vehicles), metres, or None where the file gives none.
        arrival_radius_m: [mission] arrival_radius_m: the flight has arrived once this close to
            the goal, metres (default: the vehicle kind's,
            :data:`~windpath.vehicle.model.DEFAULT_ARRIVAL_RADIUS_M`).
        wind_time_used: ISO UTC time of the wind step used, or None.
        wind_source: a WindSource.
        levels: the [mission] altitude keys of a plan over levels (:mod:`windpath.inputs.levels`).
        member_winds: with ``[wind] ensemble = "members"``, each member's field on the local
            grid (σ from the mission's sigma_*_mps values or the file's σ variables, else zero:
            a member is one outcome); empty otherwise.  ``wind`` is then the members' mean with
            their spread as σ.
        warnings: what whoever flies the mission should know of its reading, one sentence each
            (a projection far from true scale along a mission given in its metres).
    """

    path: str
    name: str
    wind: WindField
    blocked: np.ndarray
    blocked_no_data: np.ndarray
    blocked_outside: np.ndarray
    blocked_no_fly: np.ndarray
    start_cell: tuple[int, int]
    goal_cell: tuple[int, int]
    start_xy_m: tuple[float, float]
    goal_xy_m: tuple[float, float]
    start_lonlat: tuple[float, float] | None
    goal_lonlat: tuple[float, float] | None
    grid: LocalGrid
    is_geographic: bool
    vehicle: Vehicle
    planner: PlannerSettings
    no_fly: tuple = field(default=())
    no_fly_files: tuple[str, ...] = field(default=())
    no_fly_names: tuple[str, ...] = field(default=())
    departure: str | None = None
    altitude_m: float | None = None
    depth_m: float | None = None
    wind_time_used: str | None = None
    wind_source: WindSource | None = None
    departure_window: tuple[str, str] | None = None
    forecast: MissionForecast | None = field(default=None, repr=False)
    member_winds: tuple[WindField, ...] = field(default=(), repr=False)
    levels: LevelMissionSettings = field(default_factory=LevelMissionSettings)
    arrival_radius_m: float = 0.0
    warnings: tuple[str, ...] = ()

    @property
    def shape(self) -> tuple[int, int]:
        return self.wind.shape

    def no_fly_m(self) -> tuple:
        """The no-fly zones as shapely polygons in the local frame's metres (edges densified before
        projection on a geographic frame; the file's own x / y on a projected grid without a CRS)."""
        if not self.no_fly:
            return ()
        if self.grid.is_geographic or self.grid.has_lonlat:
            return tuple(zones_in_local(self.no_fly, self.grid))

        def to_local(xy: np.ndarray) -> np.ndarray:
            x, y = self.grid.from_source(xy[:, 0], xy[:, 1])
            return np.stack([np.asarray(x, float), np.asarray(y, float)], axis=1)

        return tuple(shapely.transform(zone, to_local) for zone in self.no_fly)

    def cell_lonlat(self, cells):
        """(lon, lat) degrees of cell centres given as (n, 2) (row, col) (geographic or CRS grids)."""
        xy = self.wind.cell_centre_m(np.asarray(cells))
        return self.grid.to_lonlat(xy[..., 0], xy[..., 1])


def _default_margin(cell_size_m: float, start_m, goal_m) -> float:
    distance = float(np.hypot(*(np.asarray(goal_m) - np.asarray(start_m))))
    return max(10.0 * cell_size_m, 0.25 * distance)


def _no_fly_paths(mission_t: dict, base: Path) -> list[Path]:
    """The files of [mission] no_fly, checked as names (read once the grid is known)."""
    raw = mission_t.get("no_fly", [])
    paths = [raw] if isinstance(raw, str) else raw
    if not isinstance(paths, list):
        raise DataError("[mission] no_fly must be a file name or a list of file names")
    return [resolve_path(base, item, "[mission] no_fly") for item in paths]


def _no_fly_zones(paths, lonlat: bool) -> list[NoFlyZone]:
    zones: list[NoFlyZone] = []
    for zone_path in paths:
        zones.extend(load_no_fly_zones(zone_path, lonlat=lonlat))
    return zones


def plan_actions(planner: PlannerSettings, vehicle: Vehicle) -> int:
    """Actions per cell of the mission's MDP: 8 headings, times the airspeeds the energy objective offers."""
    if planner.objective == "energy":
        return N_DIRECTIONS * len(energy_airspeeds_mps(vehicle, EnergyObjective()))
    return N_DIRECTIONS


def _endpoint_cell(name, xy, wind, local, no_fly, zones, grid) -> tuple[int, int]:
    """The (row, col) of the start or goal; DataError when it cannot be planned from or to."""
    x, y = xy
    row, col = (int(a) for a in wind.cell_of(x, y))
    if not wind.contains((row, col)) or local.outside[row, col]:
        raise DataError(f"{name} falls outside the planning grid's data; move it inside the wind file's extent")
    hit = zone_containing(zones, grid, x, y)
    if hit is not None:
        raise DataError(f"{name} is inside {zones[hit].description}: move the {name} out of the zone or edit the zone")
    if no_fly[row, col]:
        raise DataError(
            f"{name} cell {(row, col)} touches a no-fly zone: move the {name} away from it or use a smaller cell_size_m"
        )
    if local.no_data[row, col]:
        raise DataError(
            f"{name} lies on cell {(row, col)} with no wind/current data in the file (land or missing values, or within one data spacing of them)"
        )
    return row, col


# ---- the loader ----------------------------------------------------------------------------------
def load_mission(path) -> Mission:
    """Read a mission TOML file and build its planning grid.

    Raises DataError for a missing or malformed file, an unknown key, a wind file windpath
    cannot use, and a start or goal that is outside the data, on a cell without data (land), in
    a no-fly zone or on a cell a no-fly zone touches.
    """
    path = Path(path)
    tables = read_mission_toml(path)
    wind_t, vehicle_t, mission_t, planner_t = (tables[k] for k in ("wind", "vehicle", "mission", "planner"))
    base = path.parent

    wind_file, load_options, sigma_values = wind_options(wind_t, base)
    vehicle = vehicle_settings(vehicle_t)
    planner = planner_settings(planner_t)
    name = mission_name(mission_t, path.stem)
    levels = level_mission_keys(mission_t)
    if planner.heading_in_state and not levels.over_levels:
        raise DataError("[planner] heading_in_state plans over the wind's levels: set [mission] altitude_min_m "
                        "and altitude_max_m, or drop heading_in_state")
    if levels.over_levels and "arrival_radius_m" in mission_t:
        raise DataError("[mission] arrival_radius_m is not taken by a plan over levels, which flies to the goal point "
                        "itself: drop arrival_radius_m, or plan at one level")
    # over levels the route ends at the goal point; elsewhere within the arrival radius
    arrival = 0.0 if levels.over_levels else arrival_radius(mission_t, vehicle)
    no_fly_paths = _no_fly_paths(mission_t, base)
    start_kind, start_raw = point_setting(mission_t, "start")
    goal_kind, goal_raw = point_setting(mission_t, "goal")
    if start_kind != goal_kind:
        raise DataError("[mission] start and goal must both use lat/lon or both x_m/y_m")
    departure = mission_t.get("departure")
    if departure is not None and not isinstance(departure, (str, _dt.datetime, _dt.date)):
        raise DataError(f"[mission] departure must be a date-time such as 2026-12-14T06:00:00Z, got {departure!r}")
    window = departure_window(mission_t)
    vertical = mission_vertical(mission_t, vehicle)
    departure_iso = None
    warnings: list[str] = []
    if window is not None:
        departure = window[0]  # the steps are read from the earliest departure on
    elif departure is not None:
        departure_iso = str(np.datetime_as_string(parse_time(departure), unit="s")) + "Z"

    # The local frame and the grid's reach are known before the file is read, so only the
    # region the mission needs is read (a global forecast is hundreds of megabytes).
    cell = planner.cell_size_m
    if start_kind == "lonlat":
        grid = LocalGrid.centred_between(start_raw, goal_raw)
        start_m = tuple(float(c) for c in grid.from_lonlat(*start_raw))
        goal_m = tuple(float(c) for c in grid.from_lonlat(*goal_raw))
    else:
        start_m, goal_m = tuple(start_raw), tuple(goal_raw)
    margin = planner.margin_m if planner.margin_m is not None else _default_margin(cell, start_m, goal_m)
    reach = margin + 2.0 * cell
    xy = np.array([start_m, goal_m])
    region_xy = (xy[:, 0].min() - reach, xy[:, 0].max() + reach, xy[:, 1].min() - reach, xy[:, 1].max() + reach)
    region_lonlat = lonlat_box(grid, region_xy, start_raw[0]) if start_kind == "lonlat" else None

    read_region = dict(
        centre_lon=start_raw[0] if start_kind == "lonlat" else None,
        region_lonlat=region_lonlat,
        region_xy=region_xy if start_kind == "xy" else None,
    )
    member_data: tuple[WindData, ...] = ()
    try:
        if load_options.get("ensemble") == "members":
            options = {k: v for k, v in load_options.items() if k != "ensemble"}
            data, member_data = load_wind_members(wind_file, **options, departure=departure, **read_region)
        else:
            data = load_wind(wind_file, **load_options, departure=departure, **read_region)
    except DepartureOutsideTimes as err:
        if window is None:
            raise
        # the steps are read from the window's earliest departure: name the setting given
        raise DataError(f"[mission] departure_window.earliest {window[0]} is outside the file's times {err.span}") from None
    if window is not None:
        check_window_covered(data, window)

    # ---- frame and positions
    x0, x1, y0, y1 = data.file_extent
    if data.is_geographic:
        if start_kind != "lonlat":
            raise DataError(
                "the wind file is a latitude/longitude grid: give start and goal as { lat = ..., lon = ... }"
            )
        for which, (lon, lat) in (("start", start_raw), ("goal", goal_raw)):
            if not data.contains(lon, lat):
                raise DataError(
                    f"{which} (lat {lat}, lon {lon}) is outside the wind data "
                    f"(lat {y0:g} .. {y1:g}, lon {x0:g} .. {x1:g})"
                )
    elif start_kind == "lonlat":
        if data.crs_wkt is None:
            raise DataError(
                "the wind file is a projected grid with no named CRS: give start and goal as { x_m = ..., y_m = ... }"
            )
        # planned in true metres, the equidistant frame above, reading the file through its CRS:
        # the file's own metres are stretched away from its projection's standard lines
        grid = LocalGrid.centred_between(start_raw, goal_raw, source_crs_wkt=data.crs_wkt)
        for which, (lon, lat), point_m in (("start", start_raw, start_m), ("goal", goal_raw, goal_m)):
            fx, fy = (float(c) for c in grid.to_source(*point_m))
            if not data.contains(fx, fy):
                raise DataError(
                    f"{which} (lat {lat}, lon {lon}) is at x {fx:.6g} m, y {fy:.6g} m of the file's grid, outside "
                    f"its data (x {x0:g} .. {x1:g}, y {y0:g} .. {y1:g})"
                )
    else:
        grid = LocalGrid.projected(data.crs_wkt)
        for which, (x, y) in (("start", start_m), ("goal", goal_m)):
            if not data.contains(x, y):
                raise DataError(
                    f"{which} (x {x:g} m, y {y:g} m) is outside the wind data (x {x0:g} .. {x1:g}, y {y0:g} .. {y1:g})"
                )
        if data.crs_wkt is not None:
            warnings.extend(_stretch_warning(data.crs_wkt, start_m, goal_m))
    distance = float(np.hypot(goal_m[0] - start_m[0], goal_m[1] - start_m[1]))
    if arrival > 0 and distance <= arrival:
        raise DataError(
            f"[mission] arrival_radius_m = {arrival:g} m reaches the start, {distance:.4g} m from the goal: there is "
            "nothing to plan; use a smaller arrival_radius_m"
        )

    try:
        origin_x, origin_y, shape = mission_grid(
            data, grid, [start_m, goal_m], cell, margin, n_actions=plan_actions(planner, vehicle)
        )
    except InvalidParameterError as exc:
        raise DataError(f"[planner]: {exc}") from exc
    local = resample_wind(data, grid, origin_x_m=origin_x, origin_y_m=origin_y, shape=shape, cell_size_m=cell)
    wind = local.wind
    sources = {
        "speed": data.sigma_speed_source or "none",
        "direction": data.sigma_direction_source or "none",
    }
    if sigma_values:
        wind = wind.with_sigma(
            sigma_values.get("sigma_speed_mps", wind.sigma_speed_mps),
            sigma_values.get("sigma_direction_deg", wind.sigma_direction_deg),
        )
        if "sigma_speed_mps" in sigma_values:
            sources["speed"] = "mission"
        if "sigma_direction_deg" in sigma_values:
            sources["direction"] = "mission"

    forecast = load_forecast_steps(
        data, wind, local.no_data, wind_file, load_options, read_region, grid,
        departure=departure, sigma_values=sigma_values,
    )
    member_winds = _member_winds(member_data, grid, origin_x, origin_y, shape, cell, sigma_values)

    # ---- no-fly zones
    zones = _no_fly_zones(no_fly_paths, lonlat=grid.is_geographic or grid.has_lonlat)
    no_fly = no_fly_mask(zones, grid, shape=shape, cell_size_m=cell, origin_x_m=origin_x, origin_y_m=origin_y)

    # ---- start and goal cells
    cells = {
        which: _endpoint_cell(which, xy, wind, local, no_fly, zones, grid)
        for which, xy in (("start", start_m), ("goal", goal_m))
    }
    if cells["start"] == cells["goal"]:
        if np.allclose(start_m, goal_m, rtol=0.0, atol=1e-6):
            raise DataError("[mission] start and goal are the same point: there is nothing to plan")
        raise DataError(f"start and goal fall in the same cell {cells['start']}; use a smaller cell_size_m")

    lonlat_zones = grid.is_geographic or grid.has_lonlat
    blocked = local.no_data | local.outside | no_fly
    for arr in (blocked, no_fly):
        arr.flags.writeable = False
    lonlat = {}
    for which, xy, raw in (("start", start_m, start_raw), ("goal", goal_m, goal_raw)):
        if start_kind == "lonlat":
            lonlat[which] = (float((raw[0] + 180.0) % 360.0 - 180.0), float(raw[1]))
        elif grid.has_lonlat:
            lon, lat = grid.to_lonlat(*xy)
            lonlat[which] = (float(lon), float(lat))
        else:
            lonlat[which] = None
    # the level used, or the one level of a field without a level axis (a GRIB 10 m wind)
    level_info = data.level_info if data.level_info is not None else (data.single_level or (None, None))[1]
    source = WindSource(
        file=str(wind_file),
        u_name=data.u_name,
        v_name=data.v_name,
        units=data.units,
        members=data.members,
        member_used=data.member_used,
        level=data.level,
        level_name=data.level_name,
        time_used=data.time_used,
        n_times=data.n_times,
        sigma_speed=sources["speed"],
        sigma_direction=sources["direction"],
        projection=grid.description,
        level_units=None if level_info is None else level_info.units,
        level_kind=None if level_info is None else level_info.kind,
        level_label=None if level_info is None else level_info.label,
        vector_frame=data.vector_frame,
        grid_layout=data.grid_layout,
        select=dict(data.selected),
        grib_filter=dict(data.grib_filter),
        notes=data.notes,
        read_shape=(int(data.y.size), int(data.x.size)),
        read_extent=(float(data.x[0]), float(data.x[-1]), float(data.y[0]), float(data.y[-1])),
    )
    return Mission(
        path=str(path),
        name=name,
        wind=wind,
        blocked=blocked,
        blocked_no_data=local.no_data,
        blocked_outside=local.outside,
        blocked_no_fly=no_fly,
        start_cell=cells["start"],
        goal_cell=cells["goal"],
        start_xy_m=start_m,
        goal_xy_m=goal_m,
        start_lonlat=lonlat["start"],
        goal_lonlat=lonlat["goal"],
        grid=grid,
        is_geographic=data.is_geographic,
        vehicle=vehicle,
        planner=planner,
        no_fly=tuple(wrapped_to_180(z.geometry) if lonlat_zones else z.geometry for z in zones),
        no_fly_files=tuple(z.file for z in zones),
        no_fly_names=tuple(z.label for z in zones),
        departure=departure_iso,
        **vertical,
        wind_time_used=data.time_used,
        wind_source=source,
        levels=levels,
        departure_window=window,
        forecast=forecast,
        member_winds=member_winds,
        arrival_radius_m=arrival,
        warnings=tuple(warnings),
    )


def _stretch_warning(crs_wkt: str, start_m, goal_m) -> list[str]:
    """A warning when the file's projected metres are not true metres along the mission's line
    (planned in them, as given in x/y), or none."""
    t = np.linspace(0.0, 1.0, 9)[:, None]
    line = np.asarray(start_m) + t * (np.asarray(goal_m) - np.asarray(start_m))
    low, high = projection_scales(crs_wkt, line[:, 0], line[:, 1])
    off = max(1.0 - low, high - 1.0)
    if off <= PROJECTION_STRETCH_WARNING:
        return []
    return [
        f"the file's projection is up to {off * 100:.2g} % off true distances along the mission (its scale factors "
        f"there run from {low:.4f} to {high:.4f}), whose x_m/y_m positions plan in its metres: times, distances and "
        "energy are off by up to that much; give start and goal as lat/lon to plan in true metres"
    ]


#: bytes a planning cell of one member holds (u, v and the two σ of its WindField, float64)
MEMBER_BYTES_PER_CELL = 4 * 8


def _member_winds(member_data, grid, origin_x, origin_y, shape, cell, sigma_values) -> tuple[WindField, ...]:
    """Each member resampled onto the planning grid, with the mission's constant σ (zero where
    the mission gives none: a member is one outcome, not a distribution)."""
    if not member_data:
        return ()
    check_fits(
        len(member_data) * shape[0] * shape[1] * MEMBER_BYTES_PER_CELL,
        f"holding {len(member_data)} ensemble members on a {shape[0]} x {shape[1]} planning grid",
        "use a larger cell_size_m or a smaller margin_m, or ensemble = \"spread\"",
    )
    sigma = (sigma_values.get("sigma_speed_mps", 0.0), sigma_values.get("sigma_direction_deg", 0.0))
    winds = []
    for data in member_data:
        wind = resample_wind(data, grid, origin_x_m=origin_x, origin_y_m=origin_y, shape=shape, cell_size_m=cell).wind
        winds.append(wind.with_sigma(*sigma) if any(sigma) else wind)
    return tuple(winds)
