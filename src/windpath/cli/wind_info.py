"""``windpath wind info FILE``: what windpath sees in a wind or current file."""

from __future__ import annotations

import click
import numpy as np

from windpath.errors import WindpathError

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
    }


def describe_wind(data) -> list[str]:
    """Lines describing a :class:`windpath.inputs.windfile.WindData` for people."""
    lines = [f"file: {data.path}"]
    lines.append(f"variables: u = {data.u_name}, v = {data.v_name} (units {data.units!r}, converted to m/s)")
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
        crs = "CRS named in the file" if data.crs_wkt else "no CRS named"
        lines.append(f"grid: projected x/y, {ny} x {nx} points, spacing {dy:g} m x {dx:g} m ({crs})")
        lines.append(f"extent: x {x0:g} .. {x1:g} m, y {y0:g} .. {y1:g} m")
    if data.n_times == 0:
        lines.append("time: none")
    else:
        lines.append(f"time: {data.n_times} steps, {data.times[0]} .. {data.times[-1]}; used {data.time_used}")
    if data.level_name is None:
        lines.append("level: none")
    else:
        lines.append(
            f"level: {data.level_name} = {data.level:g} ({len(data.levels)} levels: "
            + ", ".join(f"{x:g}" for x in data.levels[:8])
            + (" ..." if len(data.levels) > 8 else "")
            + ")"
        )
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
    nan_share = float(data.nan_mask.mean())
    lines.append(f"missing values (NaN, land): {100.0 * nan_share:.1f} % of points")
    return lines


@click.group("wind")
def wind() -> None:
    """Inspect wind and current files."""


@wind.command("info")
@click.argument("file", type=click.Path(dir_okay=False, path_type=str))
@click.option("--u", "u_name", default=None, help="eastward variable (default: found by name)")
@click.option("--v", "v_name", default=None, help="northward variable (default: u's partner)")
@click.option("--level", type=float, default=None, help="vertical level value (default: the first)")
@click.option("--time", "departure", default=None, help="ISO time; the nearest step is shown (default: the first)")
@click.option("--member", type=int, default=None, help="one ensemble member instead of mean and spread")
@click.option("--units", default=None, help="units of u and v when the file's are missing or wrong")
@click.option("--json", "as_json", is_flag=True, help="print a JSON object instead of text")
def info(file, u_name, v_name, level, departure, member, units, as_json) -> None:
    """Print the variables, grid, extent, times, ensemble, speed range and NaN share of FILE."""
    from windpath.inputs.windfile import load_wind

    try:
        data = load_wind(
            file,
            u=u_name,
            v=v_name,
            level=level,
            departure=departure,
            ensemble="spread" if member is None else member,
            units=units,
        )
    except WindpathError as err:
        raise _UserError(str(err).replace("\n", " ")) from err
    if as_json:
        import json

        click.echo(json.dumps(wind_summary(data), indent=2))
        return
    for line in describe_wind(data):
        click.echo(line)
