"""Every level of a wind file a mission can fly, as altitudes, on the mission's planning grid.

A mission with ``[mission] altitude_min_m`` / ``altitude_max_m`` plans over the file's vertical
levels between them (:mod:`windpath.workflows.levels`).  The level axis becomes altitude by its
kind:

* **pressure** (units Pa, hPa, mbar; standard_name air_pressure): by the file's geopotential
  (``z`` in m² s⁻² divided by g₀, or a geopotential height in m), averaged over the region read,
  when the file holds it; else by the International Standard Atmosphere.  Altitudes above mean
  sea level.
* **height** (units m or km, positive up): the height as given (above the ground, or sea level:
  whatever the file's levels measure — the report says which).
* **depth** (standard_name depth, or positive = "down"): altitude = −depth (below the surface).

Vertical air where the file holds it: ``w`` (upward_air_velocity, m/s) as it is, or ``omega`` /
``wap`` (lagrangian_tendency_of_air_pressure, Pa/s) as w = −ω / (ρ g) with the ISA density ρ of
the level.  :func:`depth_averaged_current` gives the current a glider yo-ing between the surface
and a dive depth is carried by.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from windpath.errors import DataError
from windpath.inputs.geo import lonlat_box, resample_wind
from windpath.inputs.schema import check_range, read_mission_toml, wind_options
from windpath.inputs.windfile.axes import attr, classify, coord_of
from windpath.inputs.windfile.levels import level_axis
from windpath.inputs.windfile.loader import load_wind, open_wind_dataset, wind_from_dataset
from windpath.vehicle.power import STANDARD_GRAVITY_MPS2, isa_density_kgpm3
from windpath.wind.field import WindField

__all__ = ["LevelMissionSettings", "LevelWinds", "level_mission_keys", "isa_altitude_m", "level_altitudes", "load_level_winds", "depth_averaged_current"]

_W_NAMES = ("w", "wa", "upward_air_velocity")
_OMEGA_NAMES = ("omega", "wap", "lagrangian_tendency_of_air_pressure")
_GEOPOTENTIAL_NAMES = ("z", "geopotential", "zg", "gh", "geopotential_height", "hgt")


def isa_altitude_m(pressure_pa) -> np.ndarray:
    """Geopotential altitude (m) of ``pressure_pa`` in the ISA (troposphere, then the isothermal
    layer to 20 km)."""
    p = np.asarray(pressure_pa, dtype=np.float64)
    t0, lapse, p0, r = 288.15, 0.0065, 101_325.0, 287.05287
    exponent = r * lapse / STANDARD_GRAVITY_MPS2
    tropo = t0 / lapse * (1.0 - (p / p0) ** exponent)
    p11 = p0 * (1.0 - lapse * 11_000.0 / t0) ** (1.0 / exponent)
    strato = 11_000.0 + r * (t0 - lapse * 11_000.0) / STANDARD_GRAVITY_MPS2 * np.log(p11 / p)
    return np.where(p >= p11, tropo, strato)


@dataclass(frozen=True)
class LevelMissionSettings:
    """The [mission] keys of a plan over levels (None where not given)."""

    altitude_min_m: float | None = None
    altitude_max_m: float | None = None
    start_altitude_m: float | None = None
    dive_depth_m: float | None = None

    @property
    def over_levels(self) -> bool:
        return self.altitude_min_m is not None or self.altitude_max_m is not None


def level_mission_keys(mission_table: dict) -> LevelMissionSettings:
    """The altitude keys of a [mission] table, range-checked (DataError naming the key otherwise)."""
    values = {}
    for key in ("altitude_min_m", "altitude_max_m", "start_altitude_m", "dive_depth_m"):
        if key in mission_table:
            values[key] = check_range(f"[mission] {key}", mission_table[key])
    settings = LevelMissionSettings(**values)
    if settings.dive_depth_m is not None and settings.over_levels:
        raise DataError("[mission] dive_depth_m (a glider's depth-averaged current) and altitude_min_m / "
                        "altitude_max_m (planning over levels) exclude each other; give one")
    low, high = settings.altitude_min_m, settings.altitude_max_m
    if low is not None and high is not None and low > high:
        raise DataError(f"[mission] altitude_min_m ({low:g}) is above altitude_max_m ({high:g})")
    return settings


@dataclass(frozen=True)
class LevelWinds:
    """A mission's wind at each level it may fly.

    Attributes:
        winds: one WindField per level on the mission's grid, lowest altitude first.
        altitudes_m: (L,) altitude of each level (increasing; a depth is negative).
        level_values: (L,) the levels as the file gives them; level_name, level_units: its axis.
        kind: "pressure", "height" or "depth"; altitude_source: "geopotential", "ISA", "height" or "depth".
        no_data: (L, R, C) cells with no data at each level (below the sea floor, land).
        vertical_mps: (L, R, C) vertical air speed (m/s, up), or None when the file has none;
            vertical_source: the variable it came from, or None.
    """

    winds: tuple
    altitudes_m: np.ndarray
    level_values: np.ndarray
    level_name: str
    level_units: str
    kind: str
    altitude_source: str
    no_data: np.ndarray
    vertical_mps: np.ndarray | None = None
    vertical_source: str | None = None

    @property
    def altitude_reference(self) -> str:
        """What the altitudes are measured from: "msl" (pressure levels, depths) or "home" (heights)."""
        return "home" if self.kind == "height" else "msl"


def _geopotential_m(ds, var_dims, level_dim, by_kind) -> np.ndarray | None:
    """Mean geopotential altitude (m) of each level over the file's region, or None."""
    for name in ds.data_vars:
        v = ds[name]
        std = attr(v, "standard_name").lower()
        if not (name.lower() in _GEOPOTENTIAL_NAMES or std in ("geopotential", "geopotential_height")):
            continue
        if level_dim not in v.dims:
            continue
        other = [d for d in v.dims if d != level_dim]
        sel = {d: 0 for d in other if d in (by_kind.get("time"), by_kind.get("member"))}
        values = np.asarray(v.isel(sel).mean(dim=[d for d in other if d not in sel], skipna=True).values, float)
        units = attr(v, "units").lower().replace("**", "").replace("^", "")
        if std == "geopotential" or units in ("m2 s-2", "m2/s2", "m2s-2"):
            values = values / STANDARD_GRAVITY_MPS2
        return values
    return None


def level_altitudes(ds, u_name: str) -> tuple[str, str, str, np.ndarray, np.ndarray, str]:
    """(level name, units, kind, file values, altitudes m, altitude source) of ``u_name``'s level axis."""
    var = ds[u_name]
    by_kind, _ = classify(ds, var)
    dim = by_kind.get("level")
    if dim is None:
        raise DataError(
            f"[mission] altitude_min_m / altitude_max_m need a file with vertical levels; variable {u_name!r} has none"
        )
    coord = coord_of(ds, var, dim)
    values = np.asarray(coord.values if coord is not None else np.arange(var.sizes[dim]), dtype=np.float64)
    units = attr(coord, "units") if coord is not None else ""
    axis = level_axis(dim, values, coord.attrs if coord is not None else {})  # the loader's reading of the axis
    kind = axis[0].kind if axis else "model"
    canonical = np.array([lev.canonical for lev in axis])  # hPa for pressure, metres for heights and depths
    if kind == "pressure":
        geo = _geopotential_m(ds, var.dims, dim, by_kind)
        if geo is not None and np.all(np.isfinite(geo)):
            return dim, units, kind, values, geo, "geopotential"
        return dim, units, kind, values, isa_altitude_m(canonical * 100.0), "ISA"
    if kind == "depth":
        return dim, units, kind, values, 0.0 - np.abs(canonical), "depth"
    if kind == "height":
        return dim, units, kind, values, canonical, "height"
    raise DataError(
        f"the level axis {dim!r} has units {units!r}: windpath needs pressure (Pa, hPa), height (m, km) "
        "or depth (m) to turn levels into altitudes"
    )


def _vertical_name(ds) -> tuple[str | None, bool]:
    """(variable of vertical air, whether it is omega in Pa/s)."""
    for name in ds.data_vars:
        std = attr(ds[name], "standard_name").lower()
        if name.lower() in _W_NAMES or std == "upward_air_velocity":
            return name, False
    for name in ds.data_vars:
        std = attr(ds[name], "standard_name").lower()
        if name.lower() in _OMEGA_NAMES or std == "lagrangian_tendency_of_air_pressure":
            return name, True
    return None, False


def load_level_winds(mission, altitude_min_m: float | None, altitude_max_m: float | None) -> LevelWinds:
    """The mission's wind at every level of its file between the two altitudes (module docstring),
    resampled onto the mission's grid as its own wind was.

    Raises:
        DataError: the file has no level axis, no level lies in the range, or its levels cannot be
            turned into altitudes.
    """
    path = Path(mission.path)
    tables = read_mission_toml(path)
    wind_file, load_options, sigma_values = wind_options(tables["wind"], path.parent)
    load_options = {k: v for k, v in load_options.items() if k != "level"}
    ds = open_wind_dataset(wind_file)
    with ds:
        u_name = mission.wind_source.u_name if mission.wind_source else None
        name, units, kind, values, altitudes, source = level_altitudes(ds, u_name or list(ds.data_vars)[0])
        vertical_name, is_omega = _vertical_name(ds)
    low = -math.inf if altitude_min_m is None else float(altitude_min_m)
    high = math.inf if altitude_max_m is None else float(altitude_max_m)
    if low > high:
        raise DataError(f"[mission] altitude_min_m ({low:g}) is above altitude_max_m ({high:g})")
    chosen = np.flatnonzero((altitudes >= low) & (altitudes <= high))
    if chosen.size == 0:
        listing = ", ".join(f"{a:.0f}" for a in np.sort(altitudes))
        raise DataError(
            f"no level of the file lies between altitude_min_m = {low:g} and altitude_max_m = {high:g} m; "
            f"its levels are at {listing} m ({source})"
        )
    chosen = chosen[np.argsort(altitudes[chosen])]
    if np.any(np.diff(altitudes[chosen]) <= 0):
        raise DataError("two levels of the file have the same altitude; select a range that holds one of them")
    wind = mission.wind
    rows, cols = wind.shape
    cell = wind.cell_size_m
    origin_x = wind.origin_x_m - 0.5 * cell
    origin_y = wind.origin_y_m - 0.5 * cell
    reach = 2.0 * cell
    region_xy = (origin_x - reach, origin_x + cols * cell + reach, origin_y - reach, origin_y + rows * cell + reach)
    geographic = mission.is_geographic
    centre = mission.start_lonlat[0] if mission.start_lonlat else None
    if geographic:
        region = {"region_lonlat": lonlat_box(mission.grid, region_xy, centre), "centre_lon": centre}
    elif mission.grid.reads_projected_file:
        region = {}  # the local frame is not the file's: read it whole, as the mission's first read did
    else:
        region = {"region_xy": region_xy}

    def resampled(level_value, **extra):
        data = load_wind(wind_file, **{**load_options, **extra}, level=float(level_value),
                         departure=mission.departure, **region)
        return resample_wind(data, mission.grid, origin_x_m=wind.origin_x_m, origin_y_m=wind.origin_y_m,
                             shape=wind.shape, cell_size_m=cell)

    winds, no_data, vertical = [], [], []
    for index in chosen:
        local = resampled(values[index])
        level_wind = local.wind
        if sigma_values:
            level_wind = level_wind.with_sigma(
                sigma_values.get("sigma_speed_mps", level_wind.sigma_speed_mps),
                sigma_values.get("sigma_direction_deg", level_wind.sigma_direction_deg),
            )
        winds.append(level_wind)
        no_data.append(local.no_data | local.outside)
        if vertical_name is not None:
            w = _vertical_on_grid(mission, wind_file, vertical_name, float(values[index]), region)
            if is_omega:  # ω = −ρ g w  →  w = −ω / (ρ g), ISA density at the level
                rho = isa_density_kgpm3(min(max(float(altitudes[index]), -500.0), 11_000.0))
                w = -w / (rho * STANDARD_GRAVITY_MPS2)
            vertical.append(np.asarray(w, float))
    return LevelWinds(
        winds=tuple(winds),
        altitudes_m=altitudes[chosen],
        level_values=values[chosen],
        level_name=name,
        level_units=units,
        kind=kind,
        altitude_source=source,
        no_data=np.stack(no_data),
        vertical_mps=np.stack(vertical) if vertical else None,
        vertical_source=vertical_name,
    )


def _vertical_on_grid(mission, wind_file, name: str, level_value: float, region: dict) -> np.ndarray:
    """(R, C) the scalar ``name`` at one level on the mission's grid (resampled as the wind is).

    Read as the eastward component of a vector whose northward one is zero; the grid's rotation of
    east keeps its magnitude, so the value is the rotated vector's length with its sign."""
    ds = open_wind_dataset(wind_file)
    with ds:
        pair = ds[[name]].assign(**{f"{name}_zero_partner": 0.0 * ds[name]})
        data = wind_from_dataset(
            pair, source=str(wind_file), u=name, v=f"{name}_zero_partner", units="m/s", ensemble="mean",
            level=level_value, departure=mission.departure, **region,
        )
    wind = mission.wind
    local = resample_wind(data, mission.grid, origin_x_m=wind.origin_x_m, origin_y_m=wind.origin_y_m,
                          shape=wind.shape, cell_size_m=wind.cell_size_m).wind
    return np.sign(local.u_mps) * np.hypot(local.u_mps, local.v_mps)


def depth_averaged_current(levels: LevelWinds, dive_depth_m: float) -> tuple[WindField, np.ndarray, tuple[float, float]]:
    """The current averaged over depth from the surface to ``dive_depth_m`` (trapezoidal over the
    file's depth levels), what a glider yo-ing over that range is carried by.

    Per cell only the levels with data count, from the shallowest down to the first without
    (the sea floor): the mean is over the depth range those levels span; one level alone is its
    own mean; a cell with no data at the shallowest level is land.

    Returns (WindField, (R, C) bool cells with no data, (shallowest, deepest) depth used, m).
    """
    if levels.kind != "depth":
        raise DataError("[mission] dive_depth_m needs a current file with depth levels")
    depth = -levels.altitudes_m  # decreasing altitude ↔ increasing depth
    order = np.argsort(depth)
    keep = order[depth[order] <= float(dive_depth_m) + 1e-9]
    if keep.size == 0:
        raise DataError(f"no depth level of the file lies within dive_depth_m = {dive_depth_m:g} m")
    z = depth[keep]
    u = np.stack([levels.winds[i].u_mps for i in keep])
    v = np.stack([levels.winds[i].v_mps for i in keep])
    ss = np.stack([levels.winds[i].sigma_speed_mps for i in keep])
    sd = np.stack([levels.winds[i].sigma_direction_deg for i in keep])
    valid = ~levels.no_data[keep]
    # a level counts only while every level above it has data: the sea floor ends the column
    valid = np.cumprod(valid, axis=0).astype(bool)
    n_valid = valid.sum(axis=0)
    land = n_valid == 0

    def mean(values):
        if z.size == 1:
            return np.where(valid[0], values[0], 0.0)
        seg = np.diff(z)[:, None, None]
        both = valid[1:] & valid[:-1]
        area = (0.5 * (values[1:] + values[:-1]) * seg * both).sum(axis=0)
        span = (seg * both).sum(axis=0)
        single = values[0]
        with np.errstate(invalid="ignore", divide="ignore"):
            out = np.where(span > 0, area / np.where(span > 0, span, 1.0), single)
        return np.where(land, 0.0, out)

    first = levels.winds[keep[0]]
    field = replace(first, u_mps=mean(u), v_mps=mean(v), sigma_speed_mps=mean(ss), sigma_direction_deg=mean(sd))
    return field, land, (float(z[0]), float(z[-1]))
