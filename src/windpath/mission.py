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
(see :mod:`windpath.geo`) and returns a :class:`Mission` ready to plan.
"""

from __future__ import annotations

import datetime as _dt
import importlib
import math
import tomllib
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from .errors import DataError, InvalidParameterError
from .geo import LocalGrid, mission_grid, resample_wind
from .io.loader import load_wind, parse_time
from .io.winddata import WindData
from .nofly import load_no_fly, no_fly_mask, zone_containing
from .presets_marine import preset_names, vehicle_from_preset
from .vehicle import Vehicle
from .wind import WindField

__all__ = ["Mission", "PlannerSettings", "WindSource", "load_mission", "OBJECTIVES", "ALLOWED_KEYS"]

OBJECTIVES = ("paper", "time", "energy")

ALLOWED_KEYS: dict[str, tuple[str, ...]] = {
    "wind": (
        "file",
        "u",
        "v",
        "units",
        "level",
        "ensemble",
        "sigma_speed",
        "sigma_direction",
        "sigma_speed_mps",
        "sigma_direction_deg",
    ),
    "vehicle": ("preset", "name", "airspeed_mps", "min_turn_radius_m", "cruise_power_w", "battery_wh"),
    "mission": ("name", "start", "goal", "no_fly", "departure"),
    "planner": (
        "objective",
        "cell_size_m",
        "margin_m",
        "gamma",
        "goal_reward",
        "sigma_omega_deg",
        "reward_weight",
        "max_wind_mps",
        "tolerance",
        "max_iter",
        "action_model",
    ),
}
_POINT_KEYS = (("lat", "lon"), ("x_m", "y_m"))


# ---- settings ---------------------------------------------------------------------------------
@dataclass(frozen=True)
class PlannerSettings:
    """How to plan a mission.

    Attributes:
        objective: "paper" (Eq. 13 reward), "time" or "energy" (expected cost).
        cell_size_m: side of a planning cell, metres.
        margin_m: distance the grid extends beyond start and goal, metres (None: the larger of
            10 cells and a quarter of the start-goal distance).
        gamma: discount (None: the objective's own default, 0.95 for paper, 1 for time/energy).
        goal_reward, sigma_omega_deg, reward_weight, max_wind_mps: the paper objective's goal
            reward, σ_ω (degrees), C and W_max (m/s).
        tolerance, max_iter: value-iteration stopping rule.
        action_model: how actions map to transitions, passed to the planner ("paper" unless set).
    """

    objective: str = "paper"
    cell_size_m: float = 1000.0
    margin_m: float | None = None
    gamma: float | None = None
    goal_reward: float = 1000.0
    sigma_omega_deg: float = 20.0
    reward_weight: float = 30.0
    max_wind_mps: float = 15.0
    tolerance: float = 1e-6
    max_iter: int = 10_000
    action_model: str = "paper"

    def __post_init__(self) -> None:
        if self.objective not in OBJECTIVES:
            raise InvalidParameterError(f"objective must be one of {', '.join(OBJECTIVES)}, got {self.objective!r}")
        for name in ("cell_size_m", "goal_reward", "sigma_omega_deg", "reward_weight", "max_wind_mps", "tolerance"):
            value = _number(name, getattr(self, name))
            if not value > 0:
                raise InvalidParameterError(f"{name} must be positive, got {value}")
            object.__setattr__(self, name, value)
        if self.margin_m is not None:
            margin = _number("margin_m", self.margin_m)
            if margin < 0:
                raise InvalidParameterError(f"margin_m must be non-negative, got {margin}")
            object.__setattr__(self, "margin_m", margin)
        if self.gamma is not None:
            gamma = _number("gamma", self.gamma)
            if not 0.0 < gamma <= 1.0:
                raise InvalidParameterError(f"gamma must lie in (0, 1], got {gamma}")
            if self.objective == "paper" and gamma == 1.0:
                raise InvalidParameterError("the paper objective needs gamma < 1")
            object.__setattr__(self, "gamma", gamma)
        if isinstance(self.max_iter, bool) or not isinstance(self.max_iter, int) or self.max_iter < 1:
            raise InvalidParameterError(f"max_iter must be a positive integer, got {self.max_iter!r}")
        if not isinstance(self.action_model, str) or not self.action_model.strip():
            raise InvalidParameterError(f"action_model must be a non-empty string, got {self.action_model!r}")

    @property
    def discount(self) -> float:
        """γ in use: the one set, else 0.95 for the paper objective and 1 for time or energy."""
        if self.gamma is not None:
            return self.gamma
        return 0.95 if self.objective == "paper" else 1.0

    def paper_objective(self):
        """The settings as a :class:`windpath.objectives.paper.PaperObjective` (γ = 0.95 unless set)."""
        from .objectives.paper import PaperObjective

        return PaperObjective(
            reward_weight=self.reward_weight,
            max_wind_mps=self.max_wind_mps,
            discount=0.95 if self.gamma is None else self.gamma,
            goal_reward=self.goal_reward,
            sigma_omega_deg=self.sigma_omega_deg,
        )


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
        no_fly: no-fly zones as shapely geometries in lon/lat (file x/y on a projected grid
            without CRS), for drawing; no_fly_files: their files.
        departure: ISO UTC departure time, or None.
        wind_time_used: ISO UTC time of the wind step used, or None.
        wind_source: a WindSource.
        wind_data: the field as read, on the file's own grid (for maps).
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
    departure: str | None = None
    wind_time_used: str | None = None
    wind_source: WindSource | None = None
    wind_data: WindData | None = field(default=None, repr=False)

    @property
    def shape(self) -> tuple[int, int]:
        return self.wind.shape

    def cell_lonlat(self, cells):
        """(lon, lat) degrees of cell centres given as (n, 2) (row, col) (geographic or CRS grids)."""
        xy = self.wind.cell_centre_m(np.asarray(cells))
        return self.grid.to_lonlat(xy[..., 0], xy[..., 1])


# ---- parsing helpers -----------------------------------------------------------------------------
def _number(name: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InvalidParameterError(f"{name} must be a number, got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise InvalidParameterError(f"{name} must be finite, got {value}")
    return value


def _check_keys(table: dict, allowed, where: str) -> None:
    for key in table:
        if key not in allowed:
            raise DataError(f"unknown key {key!r} in {where}; allowed keys: {', '.join(allowed)}")


def _table(doc: dict, name: str, required: bool) -> dict:
    value = doc.get(name)
    if value is None:
        if required:
            raise DataError(f"the mission file has no [{name}] table")
        return {}
    if not isinstance(value, dict):
        raise DataError(f"[{name}] must be a table")
    _check_keys(value, ALLOWED_KEYS[name], f"[{name}]")
    return value


def _point(mission: dict, key: str):
    """('lonlat', (lon, lat)) or ('xy', (x, y)) of the [mission] start or goal."""
    if key not in mission:
        raise DataError(f"[mission] needs {key} = {{ lat = ..., lon = ... }} (or {{ x_m = ..., y_m = ... }})")
    value = mission[key]
    if not isinstance(value, dict):
        raise DataError(f"[mission] {key} must be a table such as {{ lat = -27.5, lon = 153.0 }}")
    keys = set(value)
    for pair in _POINT_KEYS:
        if keys == set(pair):
            try:
                a, b = (_number(f"{key}.{k}", value[k]) for k in pair)
            except InvalidParameterError as exc:
                raise DataError(str(exc)) from exc
            if pair == ("lat", "lon"):
                if not -90.0 <= a <= 90.0:
                    raise DataError(f"{key}.lat must lie in [-90, 90], got {a}")
                return "lonlat", (b, a)
            return "xy", (a, b)
    raise DataError(f"[mission] {key} has keys {sorted(keys)}; allowed: lat and lon, or x_m and y_m")


def _resolve(base: Path, value, what: str) -> Path:
    if not isinstance(value, str) or not value.strip():
        raise DataError(f"{what} must be a file name (a string)")
    p = Path(value).expanduser()
    return p if p.is_absolute() else base / p


def _preset(name) -> Vehicle:
    """A preset from the marine registry, else from the aircraft registry ``windpath.presets``
    when that module is installed."""
    if not isinstance(name, str):
        raise InvalidParameterError(f"preset must be a name (a string), got {name!r}")
    try:
        return vehicle_from_preset(name)
    except InvalidParameterError as marine_error:
        try:
            aircraft = importlib.import_module("windpath.presets")
        except ModuleNotFoundError:
            raise marine_error from None
        try:
            return aircraft.vehicle_from_preset(name)
        except InvalidParameterError as exc:
            raise InvalidParameterError(f"{exc}; marine presets: {', '.join(preset_names())}") from None


def _vehicle(table: dict) -> Vehicle:
    overrides = {k: v for k, v in table.items() if k != "preset"}
    try:
        base = _preset(table["preset"]) if "preset" in table else None
        for k, v in overrides.items():
            if k == "name":
                if not isinstance(v, str):
                    raise InvalidParameterError("[vehicle] name must be a string")
            else:
                _number(f"[vehicle] {k}", v)
        if base is None:
            if "airspeed_mps" not in overrides:
                raise InvalidParameterError("[vehicle] needs preset = \"...\" or airspeed_mps")
            overrides.setdefault("name", "custom")
            return Vehicle(**overrides)
        return replace(base, **overrides)
    except InvalidParameterError as exc:
        raise DataError(f"[vehicle]: {exc}") from exc


def _planner(table: dict) -> PlannerSettings:
    try:
        return PlannerSettings(**table)
    except (InvalidParameterError, TypeError) as exc:
        raise DataError(f"[planner]: {exc}") from exc


def _read_toml(path: Path) -> dict:
    if not path.is_file():
        raise DataError(f"mission file not found: {path}")
    try:
        with path.open("rb") as fh:
            return tomllib.load(fh)
    except tomllib.TOMLDecodeError as exc:
        # tomllib's message carries "(at line L, column C)".
        raise DataError(f"mission file {path} is not valid TOML: {exc}") from exc
    except OSError as exc:
        raise DataError(f"cannot read mission file {path}: {exc}") from exc


def _default_margin(cell_size_m: float, start_m, goal_m) -> float:
    distance = float(np.hypot(*(np.asarray(goal_m) - np.asarray(start_m))))
    return max(10.0 * cell_size_m, 0.25 * distance)


def _lonlat_box(grid: LocalGrid, box_m, lon_ref: float):
    """(lon_min, lon_max, lat_min, lat_max) covering a local rectangle, longitudes kept
    continuous near ``lon_ref`` (so a box across the antimeridian is not the whole world)."""
    x0, x1, y0, y1 = box_m
    t = np.linspace(0.0, 1.0, 33)
    xs = np.concatenate([x0 + (x1 - x0) * t, np.full(t.size, x1), x1 - (x1 - x0) * t, np.full(t.size, x0)])
    ys = np.concatenate([np.full(t.size, y0), y0 + (y1 - y0) * t, np.full(t.size, y1), y1 - (y1 - y0) * t])
    lon, lat = grid.to_lonlat(xs, ys)
    lon = lon_ref + (np.mod(lon - lon_ref + 180.0, 360.0) - 180.0)
    lat_min, lat_max = float(lat.min()), float(lat.max())
    # A box around a pole holds every longitude.
    x_origin, y_origin = grid.from_lonlat(0.0, 90.0 if lat_max > 0 else -90.0)
    if x0 <= float(x_origin) <= x1 and y0 <= float(y_origin) <= y1:
        return (-180.0, 540.0, lat_min if lat_max > 0 else -90.0, 90.0 if lat_max > 0 else lat_max)
    return (float(lon.min()), float(lon.max()), lat_min, lat_max)


# ---- the loader ----------------------------------------------------------------------------------
def load_mission(path) -> Mission:
    """Read a mission TOML file and build its planning grid.

    Raises DataError for a missing or malformed file, an unknown key, a wind file windpath
    cannot use, and a start or goal that is outside the data, on a cell without data (land), in
    a no-fly zone or on a cell a no-fly zone touches.
    """
    path = Path(path)
    doc = _read_toml(path)
    _check_keys(doc, tuple(ALLOWED_KEYS), "the mission file (tables)")
    wind_t = _table(doc, "wind", True)
    vehicle_t = _table(doc, "vehicle", True)
    mission_t = _table(doc, "mission", True)
    planner_t = _table(doc, "planner", False)
    base = path.parent

    if "file" not in wind_t:
        raise DataError("[wind] needs file = \"...\" (a NetCDF or GRIB file, relative to the mission file)")
    wind_file = _resolve(base, wind_t["file"], "[wind] file")
    for quantity in ("speed", "direction"):
        unit = "mps" if quantity == "speed" else "deg"
        if f"sigma_{quantity}" in wind_t and f"sigma_{quantity}_{unit}" in wind_t:
            raise DataError(
                f"[wind] gives both sigma_{quantity} (a variable) and sigma_{quantity}_{unit} (a value); keep one"
            )
    sigma_values = {}
    for key in ("sigma_speed_mps", "sigma_direction_deg"):
        if key in wind_t:
            try:
                value = _number(f"[wind] {key}", wind_t[key])
            except InvalidParameterError as exc:
                raise DataError(str(exc)) from exc
            if value < 0:
                raise DataError(f"[wind] {key} must be non-negative, got {value}")
            sigma_values[key] = value
    for key in ("u", "v", "units", "sigma_speed", "sigma_direction"):
        if key in wind_t and not isinstance(wind_t[key], str):
            raise DataError(f"[wind] {key} must be a string")
    level = wind_t.get("level")
    if level is not None and (isinstance(level, bool) or not isinstance(level, (int, float))):
        raise DataError(f"[wind] level must be a number (the level's value), got {level!r}")
    ensemble = wind_t.get("ensemble", "spread")

    vehicle = _vehicle(vehicle_t)
    planner = _planner(planner_t)
    if "name" in mission_t and not isinstance(mission_t["name"], str):
        raise DataError("[mission] name must be a string")
    start_kind, start_raw = _point(mission_t, "start")
    goal_kind, goal_raw = _point(mission_t, "goal")
    if start_kind != goal_kind:
        raise DataError("[mission] start and goal must both use lat/lon or both x_m/y_m")
    departure = mission_t.get("departure")
    if departure is not None and not isinstance(departure, (str, _dt.datetime, _dt.date)):
        raise DataError(f"[mission] departure must be a date-time such as 2026-12-14T06:00:00Z, got {departure!r}")
    departure_iso = None
    if departure is not None:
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
    region_lonlat = _lonlat_box(grid, region_xy, start_raw[0]) if start_kind == "lonlat" else None

    data = load_wind(
        wind_file,
        u=wind_t.get("u"),
        v=wind_t.get("v"),
        sigma_speed=wind_t.get("sigma_speed"),
        sigma_direction=wind_t.get("sigma_direction"),
        level=level,
        departure=departure,
        ensemble=ensemble,
        units=wind_t.get("units"),
        centre_lon=start_raw[0] if start_kind == "lonlat" else None,
        region_lonlat=region_lonlat,
        region_xy=region_xy if start_kind == "xy" else None,
    )

    # ---- frame and positions
    x0, x1, y0, y1 = data.file_extent
    if data.is_geographic:
        if start_kind != "lonlat":
            raise DataError("the wind file is a latitude/longitude grid: give start and goal as { lat = ..., lon = ... }")
        for name, (lon, lat) in (("start", start_raw), ("goal", goal_raw)):
            if not data.contains(lon, lat):
                raise DataError(
                    f"{name} (lat {lat}, lon {lon}) is outside the wind data (lat {y0:g} .. {y1:g}, lon {x0:g} .. {x1:g})"
                )
    else:
        grid = LocalGrid.projected(data.crs_wkt)
        if start_kind == "lonlat":
            if not grid.has_lonlat:
                raise DataError(
                    "the wind file is a projected grid with no named CRS: give start and goal as { x_m = ..., y_m = ... }"
                )
            start_m = tuple(float(c) for c in grid.from_lonlat(*start_raw))
            goal_m = tuple(float(c) for c in grid.from_lonlat(*goal_raw))
            margin = planner.margin_m if planner.margin_m is not None else _default_margin(cell, start_m, goal_m)
        for name, (x, y) in (("start", start_m), ("goal", goal_m)):
            if not data.contains(x, y):
                raise DataError(
                    f"{name} (x {x:g} m, y {y:g} m) is outside the wind data (x {x0:g} .. {x1:g}, y {y0:g} .. {y1:g})"
                )

    try:
        origin_x, origin_y, shape = mission_grid(data, grid, [start_m, goal_m], cell, margin)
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

    # ---- no-fly zones
    raw_no_fly = mission_t.get("no_fly", [])
    no_fly_paths = [raw_no_fly] if isinstance(raw_no_fly, str) else raw_no_fly
    if not isinstance(no_fly_paths, list):
        raise DataError("[mission] no_fly must be a file name or a list of file names")
    zones: list = []
    zone_files: list[str] = []
    for item in no_fly_paths:
        zone_path = _resolve(base, item, "[mission] no_fly")
        loaded = load_no_fly(zone_path)
        zones.extend(loaded)
        zone_files.extend([str(zone_path)] * len(loaded))
    no_fly = no_fly_mask(zones, grid, shape=shape, cell_size_m=cell, origin_x_m=origin_x, origin_y_m=origin_y)

    # ---- start and goal cells
    cells = {}
    for name, (x, y) in (("start", start_m), ("goal", goal_m)):
        row, col = (int(a) for a in wind.cell_of(x, y))
        if not wind.contains((row, col)) or local.outside[row, col]:
            raise DataError(f"{name} falls outside the planning grid's data; move it inside the wind file's extent")
        hit = zone_containing(zones, grid, x, y)
        if hit is not None:
            raise DataError(f"{name} is inside no-fly zone {hit} of {zone_files[hit]}")
        if no_fly[row, col]:
            raise DataError(
                f"{name} cell {(row, col)} touches a no-fly zone: move the {name} away from it or use a smaller cell_size_m"
            )
        if local.no_data[row, col]:
            raise DataError(
                f"{name} lies on cell {(row, col)} with no wind/current data in the file (land or missing values)"
            )
        cells[name] = (row, col)
    if cells["start"] == cells["goal"]:
        raise DataError(f"start and goal fall in the same cell {cells['start']}; use a smaller cell_size_m")

    blocked = local.no_data | local.outside | no_fly
    for arr in (blocked, no_fly):
        arr.flags.writeable = False
    lonlat = {}
    for name, xy, raw in (("start", start_m, start_raw), ("goal", goal_m, goal_raw)):
        if start_kind == "lonlat":
            lonlat[name] = (float((raw[0] + 180.0) % 360.0 - 180.0), float(raw[1]))
        elif grid.has_lonlat:
            lon, lat = grid.to_lonlat(*xy)
            lonlat[name] = (float(lon), float(lat))
        else:
            lonlat[name] = None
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
    )
    return Mission(
        path=str(path),
        name=mission_t.get("name", path.stem),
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
        no_fly=tuple(zones),
        no_fly_files=tuple(zone_files),
        departure=departure_iso,
        wind_time_used=data.time_used,
        wind_source=source,
        wind_data=data,
    )
