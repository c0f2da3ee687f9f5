"""Vertical levels: what a level axis measures, in which units, and picking one by value.

A level axis is one of four kinds, told from its CF attributes (``standard_name``, ``units``,
``positive``) and, failing those, its name:

- ``pressure``: isobaric levels; values kept in the file's units, compared in hPa;
- ``height``: height above the ground (or altitude) in metres, up;
- ``depth``: depth below the sea surface in metres, down;
- ``model``: anything else (sigma, hybrid, s-coordinate, numbered levels), by raw value.

A ``level`` asked for is in hPa for pressure and metres for heights and depths, so
``level = 850`` finds 850 hPa on an axis stored in Pa, and ``level = 10`` finds 10 m on an axis
in km or cm.  Without one the near-surface level is used: the level nearest 10 m above the
ground, the highest pressure (never a stratospheric level), the shallowest depth, or the
top of a model axis that is ``positive = up`` (the surface of a ROMS s-coordinate).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from windpath.errors import DataError

__all__ = [
    "LEVEL_MATCH_TOLERANCE", "NEAR_SURFACE_HEIGHT_M", "Level", "default_level_index", "level_axis", "listing", "match_level",
]

#: The height of a near-surface wind (the WMO standard anemometer height), metres.
NEAR_SURFACE_HEIGHT_M = 10.0

_PRESSURE_TO_HPA = {
    "pa": 0.01, "pascal": 0.01, "hpa": 1.0, "hectopascal": 1.0, "mbar": 1.0, "mb": 1.0, "millibar": 1.0,
    "kpa": 10.0, "kilopascal": 10.0, "bar": 1000.0,
}
_LENGTH_TO_M = {
    "m": 1.0, "metre": 1.0, "meter": 1.0, "km": 1000.0, "kilometre": 1000.0, "kilometer": 1000.0,
    "cm": 0.01, "centimetre": 0.01, "centimeter": 0.01, "ft": 0.3048, "foot": 0.3048, "feet": 0.3048,
}
#: how near a ``level`` asked for must be to a file's level to pick it, relative (and absolute, in
#: hPa or m): a listing's 6 significant digits, or a product's catalogue value (CMEMS calls its
#: first depth 0.494 m, the file holds 0.494025), find the level; neighbouring levels lie far wider apart
LEVEL_MATCH_TOLERANCE = 1e-3
_PRESSURE_NAMES = ("isobaric", "pressure", "plev", "isobaricinhpa", "isobaricinpa", "pressure_level", "level_pressure")
_DEPTH_NAMES = ("depth", "deptht", "depthu", "depthv", "depth_below_sea")
_HEIGHT_NAMES = ("height", "heightaboveground", "height_above_ground", "altitude", "altitude_above_msl", "height_above_msl")


@dataclass(frozen=True)
class Level:
    """One vertical level of a file.

    Attributes:
        index: its position along the level axis.
        value: the value as stored in the file, in ``units``.
        units: the axis's units attribute ('' when absent).
        kind: "pressure", "height", "depth" or "model".
        canonical: the value in hPa (pressure), metres (height and depth) or as stored (model):
            what a ``level`` setting is compared with.
        canonical_units: "hPa", "m" or the axis's units.
    """

    index: int
    value: float
    units: str
    kind: str
    canonical: float
    canonical_units: str

    @property
    def label(self) -> str:
        """``850 hPa``, ``10 m above ground``, ``5 m depth``, ``model level -0.983``."""
        if self.kind == "pressure":
            return f"{self.canonical:g} hPa"
        if self.kind == "height":
            return f"{self.canonical:g} m above ground"
        if self.kind == "depth":
            return f"{self.canonical:g} m depth"
        return f"model level {self.value:g}" + (f" {self.units}" if self.units else "")


def _kind_and_factor(name: str, attrs: dict) -> tuple[str, float, str]:
    """(kind, factor to canonical units, canonical units) of a level axis."""
    units = str(attrs.get("units", "")).strip()
    low_units = _unit_word(units)
    std = str(attrs.get("standard_name", "")).strip().lower()
    positive = str(attrs.get("positive", "")).strip().lower()
    low_name = name.lower()
    pressure_name = low_name in _PRESSURE_NAMES or "isobaric" in low_name or "pressure" in low_name  # isobaric1, ...
    if low_units in _PRESSURE_TO_HPA or std in ("air_pressure", "pressure") or pressure_name:
        factor = _PRESSURE_TO_HPA.get(low_units)
        if factor is None:  # a pressure axis without units: hPa when the values say so
            factor = 1.0
        return "pressure", factor, "hPa"
    if "sigma" in std or "hybrid" in std or "ocean_s_coordinate" in std or low_name in ("s_rho", "s_w", "sigma", "hybrid"):
        return "model", 1.0, units
    if low_units in _LENGTH_TO_M:
        factor = _LENGTH_TO_M[low_units]
        if std == "depth" or positive == "down" or low_name in _DEPTH_NAMES:
            return "depth", factor, "m"
        return "height", factor, "m"
    if std == "depth" or low_name in _DEPTH_NAMES:
        return "depth", 1.0, "m"
    if std in ("height", "altitude") or low_name in _HEIGHT_NAMES or positive == "up":
        return "height", 1.0, "m"
    return "model", 1.0, units


def _unit_word(units: str) -> str:
    """A units attribute as a key of the tables above: lower case, no spaces, singular
    (``millibars`` as ``millibar``, ``Pascals`` as ``pascal``)."""
    word = units.lower().replace(" ", "")
    if word.endswith("s") and word[:-1] in _PRESSURE_TO_HPA | _LENGTH_TO_M:
        return word[:-1]
    return word


def level_axis(name: str, values, attrs: dict) -> tuple[Level, ...]:
    """Every level of an axis, in the file's order, with its kind and units.

    Args:
        name: the axis (dimension) name; values: its coordinate values; attrs: its attributes.
    """
    values = np.asarray(values, dtype=np.float64).reshape(-1)
    kind, factor, canonical_units = _kind_and_factor(str(name), dict(attrs))
    units = str(attrs.get("units", "")).strip()
    if kind == "pressure" and not units and values.size and np.nanmax(np.abs(values)) > 2000.0:
        factor = 0.01  # no units and values up to 100000: Pa
    return tuple(
        Level(index=i, value=float(v), units=units, kind=kind, canonical=float(v) * factor, canonical_units=canonical_units)
        for i, v in enumerate(values)
    )


def default_level_index(levels: tuple[Level, ...], positive: str = "") -> int:
    """The near-surface level: nearest 10 m above ground, the highest pressure, the shallowest
    depth, or the top of a model axis (its largest value when ``positive`` is up, else its first)."""
    if not levels:
        raise DataError("a level axis with no levels")
    values = np.array([lev.canonical for lev in levels])
    kind = levels[0].kind
    if kind == "pressure":
        return int(np.argmax(values))
    if kind == "height":
        return int(np.argmin(np.abs(values - NEAR_SURFACE_HEIGHT_M)))
    if kind == "depth":
        return int(np.argmin(np.abs(values)))
    if positive.strip().lower() == "up":
        return int(np.argmax(values))
    if positive.strip().lower() == "down":
        return int(np.argmin(values))
    return 0


def listing(levels: tuple[Level, ...]) -> str:
    """Every level, comma-separated, in the user's units (``1000, 850, 500 hPa``)."""
    if not levels:
        return "none"
    unit = levels[0].canonical_units
    numbers = ", ".join(f"{lev.canonical:g}" for lev in levels)
    return f"{numbers} {unit}".strip()


def match_level(levels: tuple[Level, ...], level: float, what: str) -> int:
    """Index of the level nearest ``level`` (hPa, m or raw) within :data:`LEVEL_MATCH_TOLERANCE`;
    DataError listing every level when none is."""
    wanted = float(level)
    tol = LEVEL_MATCH_TOLERANCE
    # a number given in the file's own units (850 00 Pa) is accepted too
    for values in ([lev.canonical for lev in levels], [lev.value for lev in levels]):
        gaps = np.abs(np.asarray(values, dtype=np.float64) - wanted)
        if gaps.size and np.nanmin(gaps) <= tol * max(abs(wanted), 1.0):
            return levels[int(np.nanargmin(gaps))].index
    kind = levels[0].kind if levels else "level"
    raise DataError(f"level {wanted:g} is not among the {len(levels)} {kind} levels of {what}: {listing(levels)}")
