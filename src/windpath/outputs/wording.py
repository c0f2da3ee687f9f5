"""The words and units of a vehicle's outputs: airspeed or water speed, wind or current,
altitude or depth (one place, so reports, maps and mission files say the same).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from windpath.vehicle.model import VEHICLE_KINDS

__all__ = ["Wording", "wording_for", "format_speed", "comparison_text"]


@dataclass(frozen=True)
class Wording:
    """How the outputs of one vehicle kind name things.

    Attributes:
        kind: the vehicle kind; medium: ``"air"`` or ``"water"``.
        vehicle: what flies ("aircraft", "underwater vehicle", "underwater glider").
        speed: the speed through the medium ("airspeed" / "water speed").
        flow: what carries the vehicle ("wind" / "current").
        vertical: the height it travels at ("altitude above home" / "depth").
        travel: the verb for a trip ("flight" / "transit").
    """

    kind: str
    medium: str
    vehicle: str
    speed: str
    flow: str
    vertical: str
    travel: str


_WORDINGS = {
    "fixed-wing": Wording("fixed-wing", "air", "aircraft", "airspeed", "wind", "altitude above home", "flight"),
    "auv": Wording("auv", "water", "underwater vehicle", "water speed", "current", "depth", "transit"),
    "glider": Wording("glider", "water", "underwater glider", "water speed", "current", "depth", "transit"),
}
assert set(_WORDINGS) == set(VEHICLE_KINDS)


def wording_for(kind: str) -> Wording:
    """The :class:`Wording` of a vehicle kind (``Vehicle.kind``)."""
    return _WORDINGS[kind]


def format_speed(speed_mps) -> str:
    """A speed in m/s with at least two significant digits (``0.35 m/s``, ``1.50 m/s``, ``20.0 m/s``)."""
    try:
        v = float(speed_mps)
    except (TypeError, ValueError):
        return "n/a"
    if not math.isfinite(v):
        return "n/a"
    digits = 1 if abs(v) >= 10 else 2 if abs(v) >= 0.1 or v == 0 else 3
    return f"{v:.{digits}f} m/s"


def comparison_text(efficiency_pct, *, crosses: str = "", flyable: bool = True) -> str:
    """How the route compares with the straight line, in words.

    ``efficiency_pct`` is Eq. 17, (T_SL − T_route) / T_SL × 100: positive when the route is
    faster; ``crosses`` names what the straight line crosses ("a no-fly zone"), if anything.
    Returns e.g. "4.3 % slower than the straight line (which crosses a no-fly zone)".
    """
    try:
        eff = float(efficiency_pct)
    except (TypeError, ValueError):
        eff = math.nan
    if not flyable or not math.isfinite(eff):
        return "the straight line cannot be travelled in this field, so no comparison"
    note = f" (which crosses {crosses})" if crosses else ""
    if round(eff, 1) == 0:
        return f"as fast as the straight line{note}"
    word = "faster" if eff > 0 else "slower"
    return f"{abs(eff):.1f} % {word} than the straight line{note}"
