"""Finding the eastward and northward components of a wind or current in a dataset.

A pair is found, in this order, by CF ``standard_name`` (:data:`names.STANDARD_NAME_PAIRS`), by
the names common products use (:data:`names.NAME_PAIRS`), by GRIB abbreviations in the
``abbreviation`` / ``GRIB_shortName`` / ``GRIB_cfVarName`` attributes, and by the parts of
NCEP / THREDDS names (``u-component_of_wind_isobaric`` pairs with
``v-component_of_wind_isobaric``).  The two members of a pair have the same dimensions (or,
from GRIB, the same kinds of dimension on different level sets); one file may hold many.
"""

from __future__ import annotations

from windpath.errors import DataError
from windpath.inputs.windfile import names as N

__all__ = ["data_vars", "find_pairs", "is_grid_relative", "partner_of", "pick_components"]


def data_vars(ds):
    return {str(name): ds[name] for name in ds.data_vars if ds[name].ndim >= 2}


def _std(var) -> str:
    return str(var.attrs.get("standard_name", "")).strip().lower()


def _grib_names(var) -> set[str]:
    return {str(var.attrs[key]).strip().lower() for key in N.GRIB_NAME_ATTRS if key in var.attrs}


def _compatible(a, b) -> bool:
    """Same dimensions, or the same number of them with only the level (or time) axes differing
    in name (cfgrib renames the level axis of a variable on its own set of levels)."""
    if a.dims == b.dims:
        return True
    if a.ndim != b.ndim or a.dims[-2:] != b.dims[-2:]:
        return False
    return all(da == db or da.split("__")[0] == db.split("__")[0] for da, db in zip(a.dims, b.dims))


def _north_candidates(ds, name: str, var) -> list[str]:
    """Names of the variables that would be the northward partner of ``name``, best first."""
    variables = data_vars(ds)
    out: list[str] = []
    std = _std(var)
    for east, north in N.STANDARD_NAME_PAIRS:
        if std == east:
            out += [n for n, v in variables.items() if _std(v) == north]
    lowered = name.lower()
    for east, north in N.NAME_PAIRS:
        if lowered == east:
            out += [n for n in variables if n.lower() == north]
    for east, north in N.NAME_PARTS:
        if east in lowered:
            guess = lowered.replace(east, north, 1)
            out += [n for n in variables if n.lower() == guess]
    grib = _grib_names(var)
    for east, north in N.GRIB_PAIRS:
        if east in grib:
            out += [n for n, v in variables.items() if north in _grib_names(v)]
    for i in [lowered.find("u"), lowered.rfind("u")]:
        if i >= 0:
            guess = name[:i] + ("V" if name[i] == "U" else "v") + name[i + 1 :]
            if guess in variables:
                out.append(guess)
    unique = [n for n in dict.fromkeys(out) if n != name]
    named = {n.lower() for n in _name_guesses(name)}
    # a partner on the same grid first, and of those one whose name matches (x_wind_10m with
    # y_wind_10m, not with y_wind_gust_10m of the same standard name); one on another grid is
    # kept so that the mismatch is named
    return sorted(unique, key=lambda n: (not _compatible(variables[n], var), n.lower() not in named))


def _name_guesses(name: str) -> list[str]:
    """Names the northward partner of ``name`` would have by the name tables and parts."""
    lowered = name.lower()
    out = [north for east, north in N.NAME_PAIRS if lowered == east]
    out += [lowered.replace(east, north, 1) for east, north in N.NAME_PARTS if east in lowered]
    for i in [lowered.find("u"), lowered.rfind("u"), lowered.find("x"), lowered.rfind("x")]:
        if i >= 0:
            out.append(lowered[:i] + ("v" if lowered[i] == "u" else "y") + lowered[i + 1 :])
    return out


def _is_east(name: str, var) -> int | None:
    """The rank of the way ``var`` is known as an eastward component (lower is surer), or None."""
    std = _std(var)
    if any(std == east for east, _ in N.STANDARD_NAME_PAIRS):
        return 0
    lowered = name.lower()
    if any(lowered == east for east, _ in N.NAME_PAIRS):
        return 1
    if any(east in _grib_names(var) for east, _ in N.GRIB_PAIRS):
        return 2
    if any(east in lowered for east, _ in N.NAME_PARTS):
        return 3
    return None


def find_pairs(ds) -> list[tuple[str, str]]:
    """Every (eastward, northward) pair in the file, in order of how they were recognised
    (standard names, common names, GRIB abbreviations, NCEP name parts), then file order."""
    variables = data_vars(ds)
    found = []
    for order, (name, var) in enumerate(variables.items()):
        rank = _is_east(name, var)
        if rank is None:
            continue
        partners = _north_candidates(ds, name, var)
        if partners:
            found.append((rank, _table_order(name, var), order, (name, partners[0])))
    found.sort(key=lambda item: item[:3])
    pairs: list[tuple[str, str]] = []
    used: set[str] = set()
    for *_, pair in found:
        if pair[0] in used or pair[1] in used:
            continue
        pairs.append(pair)
        used.update(pair)
    return pairs


def _table_order(name: str, var) -> int:
    """Position of the variable's standard name or name in its table (the products' preference)."""
    std = _std(var)
    for i, (east, _) in enumerate(N.STANDARD_NAME_PAIRS):
        if std == east:
            return i
    for i, (east, _) in enumerate(N.NAME_PAIRS):
        if name.lower() == east:
            return i
    return 0


def partner_of(ds, u_name: str) -> str | None:
    """The northward partner of the variable ``u_name``, or None."""
    partners = _north_candidates(ds, u_name, ds[u_name])
    return partners[0] if partners else None


def is_grid_relative(ds, u_name: str) -> bool | None:
    """True when the standard name (or name) says the components are along the grid's own
    x / y, False when it says true east / north, None when it says neither."""
    var = ds[u_name]
    std = _std(var)
    if std in N.GRID_RELATIVE_STANDARD_NAMES:
        return True
    if std.startswith(("eastward", "surface_eastward", "barotropic_eastward")):
        return False
    lowered = u_name.lower()
    if lowered.startswith(("x_", "grid_")) or "_x_" in lowered:
        return True
    if "eastward" in lowered:
        return False
    return None


def pick_components(ds, u_name, v_name):
    """(u name, v name, the other pairs) from the names given (either may be None)."""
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
        if u_name == v_name:
            raise DataError(f"u and v both name the variable {u_name!r}; name the eastward and the northward component")
        others = [p for p in find_pairs(ds) if p != (u_name, v_name)]
        return u_name, v_name, others
    if v_name is not None:
        raise DataError('v is named but u is not; name both components (u = "...", v = "...")')
    pairs = find_pairs(ds)
    if not pairs:
        raise DataError(
            "no wind or current variables found: expected standard_name eastward_wind/northward_wind, "
            "x_wind/y_wind or eastward_sea_water_velocity/northward_sea_water_velocity, or names such as "
            "u/v, u10/v10, uo/vo, water_u/water_v, u-component_of_wind_*; the file has: "
            f'{listing}. Name them with u = "..." and v = "..."'
        )
    return pairs[0][0], pairs[0][1], pairs[1:]
