"""Speed units found in wind and current files, converted to m/s at the edge."""

from __future__ import annotations

import re

from windpath.errors import DataError

__all__ = ["speed_factor_to_mps"]

KNOT_MPS = 1852.0 / 3600.0

# Spellings seen in CF/UDUNITS files, ERA5 (``m s**-1``), GRIB (``m s**-1``) and ocean products.
_FACTORS = {
    "m/s": 1.0,
    "ms-1": 1.0,
    "ms^-1": 1.0,
    "ms**-1": 1.0,
    "m.s-1": 1.0,
    "meter/second": 1.0,
    "meters/second": 1.0,
    "metre/second": 1.0,
    "metres/second": 1.0,
    "meterssecond-1": 1.0,
    "metersecond-1": 1.0,
    "meterspersecond": 1.0,
    "metrespersecond": 1.0,
    "cm/s": 0.01,
    "cms-1": 0.01,
    "cms**-1": 0.01,
    "cms^-1": 0.01,
    "km/h": 1000.0 / 3600.0,
    "kmh-1": 1000.0 / 3600.0,
    "km/hr": 1000.0 / 3600.0,
    "kph": 1000.0 / 3600.0,
    "knot": KNOT_MPS,
    "knots": KNOT_MPS,
    "kt": KNOT_MPS,
    "kts": KNOT_MPS,
    "kn": KNOT_MPS,
}


def _normalise(units: str) -> str:
    text = units.strip().lower()
    text = text.replace("per ", "/")
    # "m s-1", "m  s**-1", "m.s-1" all collapse to one spelling.
    text = re.sub(r"\s+", "", text)
    return text


def speed_factor_to_mps(units: str | None, variable: str) -> float:
    """Factor that turns values in ``units`` into m/s; DataError for a unit that is not a speed."""
    if units is None or not str(units).strip():
        raise DataError(
            f"variable {variable!r} has no 'units' attribute; set units = \"m/s\" (or knots, cm/s, km/h) "
            "in the [wind] table if you know them"
        )
    key = _normalise(str(units))
    if key not in _FACTORS:
        raise DataError(
            f"variable {variable!r} has units {units!r}, which windpath does not know as a speed; "
            "expected m/s (m s-1, m s**-1), cm/s, km/h or knots"
        )
    return _FACTORS[key]
