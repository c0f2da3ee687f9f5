"""The mission TOML file: its tables and keys, checked, and the settings they hold.

:func:`windpath.inputs.mission.load_mission` reads a mission with these; this module knows the file's
shape (which tables, which keys, what each must be) and nothing of wind grids.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, replace
from pathlib import Path

from windpath.errors import DataError, InvalidParameterError
from windpath.objectives.paper import PaperObjective
from windpath.vehicle.model import Vehicle
from windpath.vehicle.presets import get_preset

__all__ = [
    "ALLOWED_KEYS",
    "OBJECTIVES",
    "PlannerSettings",
    "planner_settings",
    "point_setting",
    "read_mission_toml",
    "resolve_path",
    "vehicle_settings",
    "wind_options",
]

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
        action_model: "track" (the autopilot holds the leg to the next cell) or "heading" (hold a
            heading and drift, the paper's model) for the time and energy objectives; None: the
            objective's default ("track").  The paper objective always uses "heading".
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
    action_model: str | None = None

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
        if self.action_model is not None and self.action_model not in ("track", "heading"):
            raise InvalidParameterError(f"action_model must be \"track\" or \"heading\", got {self.action_model!r}")
        if self.action_model == "track" and self.objective == "paper":
            raise InvalidParameterError('the paper objective flies the "heading" model only: drop action_model or use time/energy')

    @property
    def discount(self) -> float:
        """γ in use: the one set, else 0.95 for the paper objective and 1 for time or energy."""
        if self.gamma is not None:
            return self.gamma
        return 0.95 if self.objective == "paper" else 1.0

    def paper_objective(self):
        """The settings as a :class:`windpath.objectives.paper.PaperObjective` (γ = 0.95 unless set)."""
        return PaperObjective(
            reward_weight=self.reward_weight,
            max_wind_mps=self.max_wind_mps,
            discount=0.95 if self.gamma is None else self.gamma,
            goal_reward=self.goal_reward,
            sigma_omega_deg=self.sigma_omega_deg,
        )


# ---- parsing -----------------------------------------------------------------------------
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


def point_setting(mission: dict, key: str):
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


def resolve_path(base: Path, value, what: str) -> Path:
    if not isinstance(value, str) or not value.strip():
        raise DataError(f"{what} must be a file name (a string)")
    p = Path(value).expanduser()
    return p if p.is_absolute() else base / p


def vehicle_settings(table: dict) -> Vehicle:
    overrides = {k: v for k, v in table.items() if k != "preset"}
    try:
        base = get_preset(table["preset"]) if "preset" in table else None
        for k, v in overrides.items():
            if k == "name":
                if not isinstance(v, str):
                    raise InvalidParameterError("[vehicle] name must be a string")
            else:
                _number(f"[vehicle] {k}", v)
        if base is None:
            if "airspeed_mps" not in overrides:
                raise InvalidParameterError('[vehicle] needs preset = "..." or airspeed_mps')
            overrides.setdefault("name", "custom")
            return Vehicle(**overrides)
        return replace(base, **overrides)
    except InvalidParameterError as exc:
        raise DataError(f"[vehicle]: {exc}") from exc


def planner_settings(table: dict) -> PlannerSettings:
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
    except UnicodeDecodeError as exc:
        raise DataError(f"mission file {path} is not UTF-8 text (byte {exc.start})") from exc
    except OSError as exc:
        raise DataError(f"cannot read mission file {path}: {exc}") from exc


def wind_options(wind_t: dict, base: Path):
    """(wind file, load_wind keyword arguments, {sigma key: constant}) from the [wind] table."""
    if "file" not in wind_t:
        raise DataError('[wind] needs file = "..." (a NetCDF or GRIB file, relative to the mission file)')
    wind_file = resolve_path(base, wind_t["file"], "[wind] file")
    for quantity, unit in (("speed", "mps"), ("direction", "deg")):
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
    options = {
        "u": wind_t.get("u"),
        "v": wind_t.get("v"),
        "sigma_speed": wind_t.get("sigma_speed"),
        "sigma_direction": wind_t.get("sigma_direction"),
        "level": level,
        "ensemble": wind_t.get("ensemble", "spread"),
        "units": wind_t.get("units"),
    }
    return wind_file, options, sigma_values


def read_mission_toml(path: Path) -> dict:
    """The four tables of a mission file, checked for unknown tables and keys.

    Returns {"wind": ..., "vehicle": ..., "mission": ..., "planner": ...} (planner may be empty).
    """
    doc = _read_toml(path)
    _check_keys(doc, tuple(ALLOWED_KEYS), "the mission file (tables)")
    return {
        "wind": _table(doc, "wind", True),
        "vehicle": _table(doc, "vehicle", True),
        "mission": _table(doc, "mission", True),
        "planner": _table(doc, "planner", False),
    }
