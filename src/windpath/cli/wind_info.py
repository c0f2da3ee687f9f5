"""``windpath wind info FILE``: what windpath sees in a wind or current file."""

from __future__ import annotations

import json

import click
import numpy as np

from windpath.errors import WindpathError
from windpath.inputs.geo import plan_memory_bytes
from windpath.inputs.windfile import load_wind
from windpath.inputs.windfile.memory import format_bytes, machine_memory

__all__ = ["wind", "describe_wind", "wind_summary"]


class _UserError(click.ClickException):
    """A user error raised inside this group: one line, exit status 2 (as the main entry point)."""

    exit_code = 2

    def show(self, file=None) -> None:
        click.echo(f"windpath: error: {self.format_message()}", err=True)


def _range(values: np.ndarray, unit: str) -> str:
    finite = values[np.isfinite(values)]
    if finite.size == 0:
        return "no values"
    return f"{finite.min():.3g} .. {finite.max():.3g} {unit} (mean {finite.mean():.3g})"


def _stats(values) -> dict | None:
    if values is None:
        return None
    finite = values[np.isfinite(values)]
    if finite.size == 0:
        return None
    return {"min": float(finite.min()), "max": float(finite.max()), "mean": float(finite.mean())}


def _plan_at_file_resolution(data) -> dict:
    """What planning on the file's own grid (one cell a point, 8 actions) would need."""
    memory = machine_memory()
    need = plan_memory_bytes(data.shape)
    return {
        "shape": list(data.shape),
        "bytes": need,
        "available_bytes": memory.available,
        "total_bytes": memory.total,
        "fits": bool(need <= memory.available),
    }


def _level_dict(data) -> dict | None:
    info = data.level_info if data.level_info is not None else (data.single_level or (None, None))[1]
    if info is None:
        return None
    return {"value": info.value, "units": info.units, "kind": info.kind, "label": info.label}


def wind_summary(data) -> dict:
    """A JSON-ready summary of a :class:`windpath.inputs.windfile.WindData`."""
    x0, x1, y0, y1 = data.extent
    return {
        "file": data.path,
        "u": data.u_name,
        "v": data.v_name,
        "units": data.units,
        "other_pairs": [list(p) for p in data.alternatives],
        "geographic": data.is_geographic,
        "shape": list(data.shape),
        "extent": {"x_min": x0, "x_max": x1, "y_min": y0, "y_max": y1},
        "global_longitude": data.global_longitude,
        "crs_wkt": data.crs_wkt,
        "times": list(data.times),
        "time_used": data.time_used,
        "level_name": data.level_name,
        "levels": list(data.levels),
        "level_used": data.level,
        "members": data.members,
        "member_used": data.member_used,
        "speed_mps": _stats(data.speed_mps),
        "sigma_speed_mps": _stats(data.sigma_speed_mps),
        "sigma_speed_source": data.sigma_speed_source,
        "sigma_direction_deg": _stats(data.sigma_direction_deg),
        "sigma_direction_source": data.sigma_direction_source,
        "nan_share": float(data.nan_mask.mean()),
        "plan_at_file_resolution": _plan_at_file_resolution(data),
        "level": _level_dict(data),
        "vector_frame": data.vector_frame,
        "grid_layout": data.grid_layout,
        "crs_source": data.crs_source,
        "select": dict(data.selected),
        "grib_filter": dict(data.grib_filter),
        "notes": list(data.notes),
    }


def describe_wind(data) -> list[str]:
    """Lines describing a :class:`windpath.inputs.windfile.WindData` for people."""
    lines = [f"file: {data.path}"]
    frame = "grid-relative (along the grid's x/y)" if data.vector_frame == "grid" else "true east/north"
    lines.append(
        f"variables: u = {data.u_name}, v = {data.v_name} (units {data.units!r}, converted to m/s; {frame})"
    )
    if data.alternatives:
        lines.append("other vector pairs: " + ", ".join(f"{u}/{v}" for u, v in data.alternatives))
    ny, nx = data.shape
    dy = float(np.median(np.diff(data.y)))
    dx = float(np.median(np.diff(data.x)))
    x0, x1, y0, y1 = data.extent
    if data.is_geographic:
        wrap = ", global in longitude" if data.global_longitude else ""
        lines.append(f"grid: latitude/longitude, {ny} x {nx} points, spacing {dy:g}° lat x {dx:g}° lon{wrap}")
        lines.append(f"extent: lat {y0:g} .. {y1:g}, lon {x0:g} .. {x1:g}")
    else:
        crs = f"CRS from {data.crs_source}" if data.crs_source else "CRS named in the file" if data.crs_wkt else "no CRS named"
        lines.append(f"grid: projected x/y, {ny} x {nx} points, spacing {dy:g} m x {dx:g} m ({crs})")
        lines.append(f"extent: x {x0:g} .. {x1:g} m, y {y0:g} .. {y1:g} m")
    if data.n_times == 0:
        lines.append("time: none")
    else:
        # ISO UTC strings of one format sort as the times do (a file may store them in any order)
        lines.append(f"time: {data.n_times} steps, {min(data.times)} .. {max(data.times)}; used {data.time_used}")
    if data.level_name is None and data.single_level is not None:
        lines.append(f"level: {data.single_level[0]} = {data.single_level[1].label} (one level, no level axis)")
    elif data.level_name is None:
        lines.append("level: none")
    else:
        label = data.level_info.label if data.level_info is not None else f"{data.level:g}"
        kind = "model levels, " if data.level_info is not None and data.level_info.kind == "model" else ""
        lines.append(
            f"level: {data.level_name} = {label} ({kind}{len(data.levels)} levels: "
            + ", ".join(f"{x:g}" for x in data.levels[:8])
            + (" ..." if len(data.levels) > 8 else "")
            + ")"
        )
    if data.selected:
        lines.append("selected: " + ", ".join(f"{k} = {v}" for k, v in data.selected))
    if data.grib_filter:
        lines.append("GRIB filter: " + ", ".join(f"{k} = {v}" for k, v in data.grib_filter))
    if data.members > 1:
        how = f"member {data.member_used} used" if data.member_used is not None else "reduced to mean vector"
        lines.append(f"ensemble: {data.members} members, {how}")
    else:
        lines.append("ensemble: none")
    lines.append("speed: " + _range(data.speed_mps, "m/s"))
    if data.sigma_speed_mps is not None:
        lines.append(f"sigma speed ({data.sigma_speed_source}): " + _range(data.sigma_speed_mps, "m/s"))
    if data.sigma_direction_deg is not None:
        lines.append(f"sigma direction ({data.sigma_direction_source}): " + _range(data.sigma_direction_deg, "deg"))
    if data.sigma_speed_mps is None and data.sigma_direction_deg is None:
        lines.append("uncertainty: none in the file (give sigma_speed_mps / sigma_direction_deg in the mission)")
    for note in data.notes:
        lines.append(f"note: {note}")
    nan_share = float(data.nan_mask.mean())
    lines.append(f"missing values (NaN, land): {100.0 * nan_share:.1f} % of points")
    plan = _plan_at_file_resolution(data)
    verdict = "fits" if plan["fits"] else "does not fit: plan on larger cells"
    lines.append(
        f"planning at the file's resolution ({ny} x {nx} cells, 8 actions): about {format_bytes(plan['bytes'])}; "
        f"this machine has {format_bytes(plan['available_bytes'])} available of {format_bytes(plan['total_bytes'])} ({verdict})"
    )
    return lines


@click.group("wind")
def wind() -> None:
    """Inspect wind and current files."""


@wind.command("info")
@click.argument("file", type=click.Path(dir_okay=False, path_type=str))
@click.option("--u", "u_name", default=None, help="eastward variable (default: found by name)")
@click.option("--v", "v_name", default=None, help="northward variable (default: u's partner)")
@click.option("--level", type=float, default=None,
              help="vertical level in hPa (pressure) or m (height, depth) (default: near the surface)")
@click.option("--time", "departure", default=None, help="ISO time; the nearest step is shown (default: the first)")
@click.option("--member", type=int, default=None, help="one ensemble member instead of mean and spread")
@click.option("--units", default=None, help="units of u and v when the file's are missing or wrong")
@click.option("--select", "select", multiple=True, metavar="DIM=VALUE",
              help="one value along a dimension windpath does not know, e.g. month=7 (repeatable)")
@click.option("--grib-filter", "grib_filter", multiple=True, metavar="KEY=VALUE",
              help="read only the GRIB messages with this ecCodes key, e.g. typeOfLevel=isobaricInhPa (repeatable)")
@click.option("--json", "as_json", is_flag=True, help="print a JSON object instead of text")
def info(file, u_name, v_name, level, departure, member, units, select, grib_filter, as_json) -> None:
    """Print the variables, grid, extent, times, ensemble, speed range and NaN share of FILE."""
    try:
        data = load_wind(
            file,
            u=u_name,
            v=v_name,
            level=level,
            departure=departure,
            ensemble="spread" if member is None else member,
            units=units,
            select=_pairs("--select", select),
            grib_filter=_pairs("--grib-filter", grib_filter),
        )
    except WindpathError as err:
        raise _UserError(str(err).replace("\n", " ")) from err
    if as_json:
        click.echo(json.dumps(wind_summary(data), indent=2))
        return
    for line in describe_wind(data):
        click.echo(line)


def _number_or_text(text: str):
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def _pairs(option: str, items) -> dict | None:
    """{KEY: VALUE} of repeated KEY=VALUE options (numbers as numbers), None when none."""
    out = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise _UserError(f"{option} takes KEY=VALUE, got {item!r}")
        out[key.strip()] = _number_or_text(value.strip())
    return out or None

