"""The mission TOML file: its tables and keys, checked, and the settings they hold.

:func:`windpath.inputs.mission.load_mission` reads a mission with these; this module knows the file's
shape (which tables, which keys, what each must be) and nothing of wind grids.
"""

from __future__ import annotations

import datetime as _dt
import math
import os
import tomllib
from dataclasses import dataclass, replace
from pathlib import Path

from windpath.errors import DataError, InvalidParameterError
from windpath.objectives import OBJECTIVES as OBJECTIVE_SETTINGS
from windpath.objectives.heading_levels import HeadingInState
from windpath.objectives.paper import PaperObjective
from windpath.solvers import BACKEND_CHOICES, METHOD_CHOICES
from windpath.vehicle.model import Vehicle
from windpath.vehicle.presets import get_preset

__all__ = [
    "ALLOWED_KEYS",
    "arrival_radius",
    "ENSEMBLE_CHOICES",
    "OBJECTIVES",
    "RANGES",
    "PlannerSettings",
    "check_range",
    "check_text",
    "mission_name",
    "planner_settings",
    "point_setting",
    "read_mission_toml",
    "resolve_path",
    "vehicle_settings",
    "wind_options",
]

OBJECTIVES = ("paper", "time", "energy")
#: the statistics across ensemble members by which [planner] ensemble_choice picks a route
ENSEMBLE_CHOICES = ("mean", "p95", "worst")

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
        "select",
        "grib_filter",
    ),
    "vehicle": ("preset", "name", "airspeed_mps", "min_turn_radius_m", "cruise_power_w", "battery_wh", "kind",
                "mass_kg", "climb_rate_mps", "sink_rate_mps"),
    "mission": ("name", "start", "goal", "no_fly", "departure", "departure_window", "altitude_m", "depth_m",
                "altitude_min_m", "altitude_max_m", "start_altitude_m", "dive_depth_m", "arrival_radius_m"),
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
        "method",
        "backend",
        "ensemble_choice",
        "heading_in_state",
        "max_turn_deg",
    ),
}
_POINT_KEYS = (("lat", "lon"), ("x_m", "y_m"))


@dataclass(frozen=True)
class Range:
    """Allowed values of a number: low < value (or <=, ``low_closed``) and value <= high, in ``unit``."""

    low: float
    high: float
    unit: str
    low_closed: bool = False

    def describe(self) -> str:
        low = f"{self.low:g} <= value" if self.low_closed else f"{self.low:g} < value"
        return f"{low} <= {self.high:g} ({self.unit})"

    def holds(self, value: float) -> bool:
        above = value >= self.low if self.low_closed else value > self.low
        return above and value <= self.high


#: The range of every number a mission file holds, checked before any arithmetic.  The bounds
#: are physical (no wind or aircraft beyond 150 / 300 m/s, a σ of direction within a half turn)
#: or far beyond any use, low enough that no later product of them overflows a float.
RANGES: dict[str, Range] = {
    "[wind] sigma_speed_mps": Range(0.0, 150.0, "m/s", low_closed=True),
    "[wind] sigma_direction_deg": Range(0.0, 180.0, "degrees", low_closed=True),
    "[wind] level": Range(-1e7, 1e7, "the file's level units", low_closed=True),
    "[vehicle] airspeed_mps": Range(0.0, 300.0, "m/s"),
    "[vehicle] min_turn_radius_m": Range(0.0, 1e6, "m"),
    "[vehicle] cruise_power_w": Range(0.0, 1e8, "W"),
    "[vehicle] battery_wh": Range(0.0, math.inf, "Wh; inf for no limit"),
    "[mission] altitude_m": Range(0.0, 1e5, "m above home"),
    "[mission] depth_m": Range(0.0, 11000.0, "m below the surface", low_closed=True),
    "[mission] arrival_radius_m": Range(0.0, 1e6, "m from the goal", low_closed=True),
    "[planner] cell_size_m": Range(0.01, 1e6, "m", low_closed=True),
    "[planner] margin_m": Range(0.0, 2e7, "m", low_closed=True),
    "[planner] gamma": Range(0.0, 1.0, "a discount, no unit"),
    "[planner] goal_reward": Range(0.0, 1e12, "reward units"),
    "[planner] sigma_omega_deg": Range(0.0, 180.0, "degrees"),
    "[planner] reward_weight": Range(0.0, 1e12, "reward units"),
    "[planner] max_wind_mps": Range(0.0, 150.0, "m/s"),
    "[planner] tolerance": Range(0.0, 1e12, "the objective's units"),
    "[planner] max_iter": Range(1.0, 1e9, "sweeps", low_closed=True),
    "[planner] max_turn_deg": Range(45.0, 180.0, "degrees", low_closed=True),
    "[vehicle] mass_kg": Range(0.0, 1e6, "kg"),
    "[vehicle] climb_rate_mps": Range(0.0, 300.0, "m/s"),
    "[vehicle] sink_rate_mps": Range(0.0, 300.0, "m/s"),
    "[mission] altitude_min_m": Range(-11000.0, 50000.0, "m (negative: a depth below the surface)", low_closed=True),
    "[mission] altitude_max_m": Range(-11000.0, 50000.0, "m (negative: a depth below the surface)", low_closed=True),
    "[mission] start_altitude_m": Range(-11000.0, 50000.0, "m (negative: a depth below the surface)", low_closed=True),
    "[mission] dive_depth_m": Range(0.0, 11000.0, "m below the surface"),
    "lat": Range(-90.0, 90.0, "degrees north", low_closed=True),
    "lon": Range(-540.0, 540.0, "degrees east", low_closed=True),
    "x_m": Range(-1e9, 1e9, "m", low_closed=True),
    "y_m": Range(-1e9, 1e9, "m", low_closed=True),
}
#: Longest text a mission gives (names, variable names), characters.
MAX_TEXT_CHARS = 200
#: Longest path component a file system allows (bytes; POSIX NAME_MAX on Linux and macOS).
NAME_MAX_BYTES = 255


def check_range(key: str, value, range_key: str | None = None, error=DataError) -> float:
    """``value`` as a float; ``error`` naming the key, the value, the allowed range and the unit
    unless it is a number within ``RANGES[range_key or key]``."""
    allowed = RANGES[range_key or key]
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise error(f"{key} must be a number, {allowed.describe()}; got {_short(value)}")
    number = float(value)
    if math.isnan(number) or not allowed.holds(number):
        raise error(f"{key} = {number:g} is out of range: allowed {allowed.describe()}")
    return number


def check_text(key: str, value) -> str:
    """``value`` unless it is not a string, empty, longer than MAX_TEXT_CHARS or holds a
    control character (a line break or tab would break a one-line message, a KML/GPX file or a
    folder name; such names are refused, not rewritten, so what the user wrote is what appears)."""
    if not isinstance(value, str):
        raise DataError(f"{key} must be a string, got {_short(value)}")
    if not value.strip():
        raise DataError(f"{key} must not be empty")
    if len(value) > MAX_TEXT_CHARS:
        raise DataError(f"{key} is {len(value)} characters long; keep it to {MAX_TEXT_CHARS}")
    for i, ch in enumerate(value):
        if not ch.isprintable():
            raise DataError(
                f"{key} holds the control character U+{ord(ch):04X} at position {i + 1}; "
                "use printable characters only (no line breaks or tabs)"
            )
    return value


def mission_name(mission: dict, default: str) -> str:
    """[mission] name (checked by :func:`check_text`), or ``default`` when not set."""
    if "name" not in mission:
        return default
    return check_text("[mission] name", mission["name"])


def _short(value, limit: int = 40) -> str:
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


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
        method, backend: the solver and its array backend ("auto": chosen by the MDP; see
            :func:`windpath.solvers.solve`).
        ensemble_choice: with ``[wind] ensemble = "members"``, the statistic across members by
            which the route written is chosen: "mean", "p95" (95th percentile) or "worst".
        heading_in_state: over levels, plan with the heading in the state: turns limited by the
            vehicle's turn radius and by ``max_turn_deg`` per cell, the energy of each turn counted
            (:mod:`windpath.objectives.heading_levels`; time or energy objective).
        max_turn_deg: the largest turn per cell with ``heading_in_state``, degrees in [45, 180].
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
    method: str = "auto"
    backend: str = "auto"
    ensemble_choice: str = "p95"
    heading_in_state: bool = False
    max_turn_deg: float = 90.0

    def __post_init__(self) -> None:
        if self.objective not in OBJECTIVES:
            raise InvalidParameterError(f"objective must be one of {', '.join(OBJECTIVES)}, got {_short(self.objective)}")
        for name in ("cell_size_m", "goal_reward", "sigma_omega_deg", "reward_weight", "max_wind_mps", "tolerance"):
            value = check_range(name, getattr(self, name), f"[planner] {name}", InvalidParameterError)
            object.__setattr__(self, name, value)
        if self.margin_m is not None:
            margin = check_range("margin_m", self.margin_m, "[planner] margin_m", InvalidParameterError)
            object.__setattr__(self, "margin_m", margin)
        if self.gamma is not None:
            gamma = check_range("gamma", self.gamma, "[planner] gamma", InvalidParameterError)
            if self.objective == "paper" and gamma == 1.0:
                raise InvalidParameterError("the paper objective needs gamma < 1")
            object.__setattr__(self, "gamma", gamma)
        if isinstance(self.max_iter, bool) or not isinstance(self.max_iter, int):
            raise InvalidParameterError(f"max_iter must be a positive integer, got {_short(self.max_iter)}")
        check_range("max_iter", self.max_iter, "[planner] max_iter", InvalidParameterError)
        for name, choices in (("method", METHOD_CHOICES), ("backend", BACKEND_CHOICES)):
            if getattr(self, name) not in choices:
                raise InvalidParameterError(f"{name} must be one of {', '.join(choices)}, got {_short(getattr(self, name))}")
        if self.ensemble_choice not in ENSEMBLE_CHOICES:
            raise InvalidParameterError(
                f"ensemble_choice must be one of {', '.join(ENSEMBLE_CHOICES)}, got {_short(self.ensemble_choice)}"
            )
        if self.action_model is not None and self.action_model not in ("track", "heading"):
            raise InvalidParameterError(f"action_model must be \"track\" or \"heading\", got {_short(self.action_model)}")
        if self.action_model == "track" and self.objective == "paper":
            raise InvalidParameterError('the paper objective flies the "heading" model only: drop action_model or use time/energy')
        if not isinstance(self.heading_in_state, bool):
            raise InvalidParameterError(f"heading_in_state must be true or false, got {_short(self.heading_in_state)}")
        if self.heading_in_state and self.objective == "paper":
            raise InvalidParameterError('heading_in_state takes the "time" or "energy" objective, not "paper"')
        turn = check_range("max_turn_deg", self.max_turn_deg, "[planner] max_turn_deg", InvalidParameterError)
        object.__setattr__(self, "max_turn_deg", turn)

    @property
    def discount(self) -> float:
        """γ in use: the one set, else 0.95 for the paper objective and 1 for time or energy."""
        if self.gamma is not None:
            return self.gamma
        return 0.95 if self.objective == "paper" else 1.0

    def objective_settings(self):
        """The objective's settings object (:data:`windpath.objectives.OBJECTIVES`) these settings name."""
        if self.objective == "paper":
            return self.paper_objective()
        model = {} if self.action_model is None else {"action_model": self.action_model}
        return OBJECTIVE_SETTINGS[self.objective](discount=self.discount, **model)

    def heading_settings(self) -> HeadingInState | None:
        """The heading in the state these settings ask for (:attr:`heading_in_state`), or None."""
        return HeadingInState(max_turn_deg=self.max_turn_deg) if self.heading_in_state else None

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
def _check_keys(table: dict, allowed, where: str) -> None:
    for key in table:
        if key not in allowed:
            raise DataError(f"unknown key {_short(key)} in {where}; allowed keys: {', '.join(allowed)}")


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
            a, b = (check_range(f"[mission] {key}.{k}", value[k], k) for k in pair)
            if pair == ("lat", "lon"):
                return "lonlat", (b, a)
            return "xy", (a, b)
    raise DataError(f"[mission] {key} has keys {_short(sorted(keys), 80)}; allowed: lat and lon, or x_m and y_m")


def resolve_path(base: Path, value, what: str) -> Path:
    """``value`` relative to ``base``; DataError for a non-string, an empty name, a control
    character or a path component longer than the file system allows (before any system call)."""
    if not isinstance(value, str) or not value.strip():
        raise DataError(f"{what} must be a file name (a string), got {_short(value)}")
    if "\x00" in value:
        raise DataError(f"{what} holds a NUL character; give a plain file name")
    try:
        p = Path(value).expanduser()
    except RuntimeError:  # "~user" of an unknown user
        p = Path(value)
    full = p if p.is_absolute() else base / p
    check_path(full, what)
    return full


def check_path(path: Path, what: str) -> None:
    """DataError when a component of ``path`` is longer than NAME_MAX_BYTES (ENAMETOOLONG)."""
    for part in Path(path).parts:
        size = len(os.fsencode(part))
        if size > NAME_MAX_BYTES:
            raise DataError(
                f"{what}: the path component {part[:24]!r}... is {size} bytes long, over the "
                f"{NAME_MAX_BYTES} a file name may have; shorten it"
            )


def vehicle_settings(table: dict) -> Vehicle:
    overrides = {k: v for k, v in table.items() if k != "preset"}
    for k, v in overrides.items():
        if k in ("name", "kind"):
            check_text(f"[vehicle] {k}", v)
        else:
            overrides[k] = check_range(f"[vehicle] {k}", v)
    if "preset" in table and not isinstance(table["preset"], str):
        raise DataError(f"[vehicle] preset must be a preset's name (a string), got {_short(table['preset'])}")
    try:
        base = get_preset(table["preset"]) if "preset" in table else None
        if base is None:
            if "airspeed_mps" not in overrides:
                raise DataError('[vehicle] needs preset = "..." or airspeed_mps')
            overrides.setdefault("name", "custom")
            return Vehicle(**overrides)
        return replace(base, **overrides)
    except InvalidParameterError as exc:
        raise DataError(f"[vehicle]: {exc}") from exc


def arrival_radius(mission: dict, vehicle) -> float:
    """[mission] arrival_radius_m, checked, or the vehicle kind's default
    (:data:`~windpath.vehicle.model.DEFAULT_ARRIVAL_RADIUS_M`)."""
    if "arrival_radius_m" not in mission:
        return vehicle.default_arrival_radius_m
    return check_range("[mission] arrival_radius_m", mission["arrival_radius_m"])


def mission_vertical(mission: dict, vehicle: Vehicle) -> dict:
    """{"altitude_m": ..., "depth_m": ...} of [mission] (each None when not set), checked; the one
    that does not apply to ``vehicle`` (a depth for an aircraft, an altitude for an underwater
    vehicle) is refused rather than dropped unseen."""
    wrong = "depth_m" if vehicle.medium == "air" else "altitude_m"
    if wrong in mission:
        right = "altitude_m (above home)" if vehicle.medium == "air" else "depth_m (below the surface)"
        raise DataError(
            f"[mission] {wrong} does not apply to {vehicle.name} (a {vehicle.kind} vehicle in the {vehicle.medium}): "
            f"use [mission] {right}"
        )
    return {k: (check_range(f"[mission] {k}", mission[k]) if k in mission else None) for k in ("altitude_m", "depth_m")}


def planner_settings(table: dict) -> PlannerSettings:
    for key, value in table.items():
        if f"[planner] {key}" in RANGES and key != "max_iter":
            check_range(f"[planner] {key}", value)
    if "max_iter" in table and (isinstance(table["max_iter"], bool) or not isinstance(table["max_iter"], int)):
        raise DataError(f"[planner] max_iter must be a whole number of sweeps, got {_short(table['max_iter'])}")
    if "max_iter" in table:
        check_range("[planner] max_iter", table["max_iter"])
    try:
        return PlannerSettings(**table)
    except (InvalidParameterError, TypeError) as exc:
        raise DataError(f"[planner]: {exc}") from exc


def _read_toml(path: Path) -> dict:
    check_path(path, "the mission file")
    try:
        if path.is_dir():
            raise DataError(f"mission file {path} is a folder; name the .toml file in it")
        if not path.is_file():
            raise DataError(f"mission file not found: {path}")
        with path.open("rb") as fh:
            return tomllib.load(fh)
    except tomllib.TOMLDecodeError as exc:
        # tomllib's message carries "(at line L, column C)".
        raise DataError(f"mission file {path} is not valid TOML: {str(exc).splitlines()[0]}") from None
    except UnicodeDecodeError as exc:
        raise DataError(f"mission file {path} is not UTF-8 text (byte {exc.start})") from None
    except RecursionError:
        raise DataError(f"mission file {path} nests arrays or tables too deeply to be a mission") from None
    except OSError as exc:
        raise DataError(f"cannot read mission file {path}: {exc.strerror or exc}") from None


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
            sigma_values[key] = check_range(f"[wind] {key}", wind_t[key])
    for key in ("u", "v", "units", "sigma_speed", "sigma_direction"):
        if key in wind_t:
            check_text(f"[wind] {key}", wind_t[key])
    named = {key: wind_t[key] for key in ("u", "v", "sigma_speed", "sigma_direction") if key in wind_t}
    for i, (key, value) in enumerate(named.items()):
        for other, other_value in list(named.items())[i + 1 :]:
            if value == other_value:
                raise DataError(f"[wind] {key} and {other} both name the variable {value!r}; each needs its own")
    level = wind_t.get("level")
    if level is not None:
        level = check_range("[wind] level", level)
    ensemble = wind_t.get("ensemble", "spread")
    if isinstance(ensemble, bool) or not (ensemble in ("spread", "mean", "members") or isinstance(ensemble, int)):
        raise DataError(
            f'[wind] ensemble must be "spread", "mean", "members" or a member number, got {_short(ensemble)}'
        )
    if isinstance(ensemble, int) and not 0 <= ensemble < 1_000_000:
        raise DataError(f"[wind] ensemble = {ensemble} is out of range: a member number is 0 or more")
    options = {
        "u": wind_t.get("u"),
        "v": wind_t.get("v"),
        "sigma_speed": wind_t.get("sigma_speed"),
        "sigma_direction": wind_t.get("sigma_direction"),
        "level": level,
        "ensemble": ensemble,
        "units": wind_t.get("units"),
    }
    for key, example in (("select", "{ month = 7 }"), ("grib_filter", '{ typeOfLevel = "isobaricInhPa" }')):
        if key not in wind_t:
            continue
        table = wind_t[key]
        if not isinstance(table, dict) or not table:
            raise DataError(f"[wind] {key} must be a table such as {key} = {example}, got {_short(table)}")
        for name, value in table.items():
            if isinstance(value, bool) or not isinstance(value, (str, int, float, _dt.datetime, _dt.date)):
                raise DataError(f"[wind] {key}.{name} must be a number, a text or a date, got {_short(value)}")
        options[key] = {name: _naive_iso(value) for name, value in table.items()}
    return wind_file, options, sigma_values


def _naive_iso(value):
    """A TOML date-time as naive UTC ISO text (other values as they are)."""
    if isinstance(value, _dt.datetime):
        if value.tzinfo is not None:
            value = value.astimezone(_dt.timezone.utc).replace(tzinfo=None)
        return value.isoformat()
    if isinstance(value, _dt.date):
        return value.isoformat()
    return value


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
