"""Finding the eastward and northward components of a wind or current in a dataset."""

from __future__ import annotations

from windpath.errors import DataError
from windpath.inputs.windfile import names as N

__all__ = ["data_vars", "find_pairs", "partner_of", "pick_components"]


def data_vars(ds):
    return {str(name): ds[name] for name in ds.data_vars if ds[name].ndim >= 2}


def find_pairs(ds) -> list[tuple[str, str]]:
    variables = data_vars(ds)
    pairs: list[tuple[str, str]] = []
    by_std = {}
    for name, var in variables.items():
        std = str(var.attrs.get("standard_name", "")).strip().lower()
        if std:
            by_std.setdefault(std, name)
    for east, north in N.STANDARD_NAME_PAIRS:
        if east in by_std and north in by_std:
            pairs.append((by_std[east], by_std[north]))
    lower = {name.lower(): name for name in variables}
    for east, north in N.NAME_PAIRS:
        if east in lower and north in lower:
            pair = (lower[east], lower[north])
            if pair not in pairs:
                pairs.append(pair)
    return pairs


def partner_of(ds, u_name: str) -> str | None:
    variables = data_vars(ds)
    std = str(ds[u_name].attrs.get("standard_name", "")).lower()
    for east, north in N.STANDARD_NAME_PAIRS:
        if std == east:
            for name, var in variables.items():
                if str(var.attrs.get("standard_name", "")).lower() == north:
                    return name
    lowered = u_name.lower()
    for east, north in N.NAME_PAIRS:
        if lowered == east:
            for name in variables:
                if name.lower() == north:
                    return name
    for i in [lowered.find("u"), lowered.rfind("u")]:
        if i >= 0:
            guess = u_name[:i] + ("V" if u_name[i] == "U" else "v") + u_name[i + 1 :]
            if guess in variables:
                return guess
    return None


def pick_components(ds, u_name, v_name):
    variables = data_vars(ds)
    listing = ", ".join(sorted(variables)) or "none"
    if u_name is not None:
        if u_name not in ds.variables:
            raise DataError(f"variable {u_name!r} (u) is not in the file; its variables are: {listing}")
        if v_name is None:
            v_name = partner_of(ds, u_name)
            if v_name is None:
                raise DataError(f'found {u_name!r} but no matching northward variable; name it with v = "..."')
        elif v_name not in ds.variables:
            raise DataError(f"variable {v_name!r} (v) is not in the file; its variables are: {listing}")
        others = [p for p in find_pairs(ds) if p != (u_name, v_name)]
        return u_name, v_name, others
    if v_name is not None:
        raise DataError('v is named but u is not; name both components (u = "...", v = "...")')
    pairs = find_pairs(ds)
    if not pairs:
        raise DataError(
            "no wind or current variables found: expected standard_name eastward_wind/northward_wind or "
            "eastward_sea_water_velocity/northward_sea_water_velocity, or names such as u/v, u10/v10, uo/vo, "
            f'water_u/water_v; the file has: {listing}. Name them with u = "..." and v = "..."'
        )
    return pairs[0][0], pairs[0][1], pairs[1:]
