"""The Slocum glider's waypoint list: a ``goto_lNN.ma`` file for the ``goto_list`` behaviour.

The glider's mission (``.mi``) names the list by number (``b_arg: args_from_file(enum) 10``
reads ``goto_l10.ma``).  The file holds the behaviour's arguments between ``<start:b_arg>`` and
``<end:b_arg>`` and one waypoint a line between ``<start:waypoints>`` and ``<end:waypoints>``:
**longitude first**, then latitude, each in the glider's DDMM.MMMM form (degrees × 100 plus
decimal minutes, the sign of the hemisphere in front: 153° 45.5' E is ``15345.5000``, 27° 30' S
is ``-2730.0000``).  Four decimals of a minute are about 0.2 m.

The list holds the route's waypoints after the start (the glider is deployed there), the goal
last, run once (``num_legs_to_run`` -2) from the first (``initial_wpt`` 0); a waypoint counts as
reached within ``list_when_wpt_dist`` metres (``list_stop_when`` 7, BAW_WHEN_WPT_DIST).  The
start is kept as a comment line.
"""

from __future__ import annotations

from windpath.errors import InvalidParameterError
from windpath.outputs.outdir import write_text_atomic
from windpath.outputs.route import Route
from windpath.vehicle.model import DEFAULT_ARRIVAL_RADIUS_M

__all__ = ["GOTO_LIST_NUMBER", "DEFAULT_WAYPOINT_RADIUS_M", "ddmm", "goto_list_text", "goto_list_name", "write_goto_list"]

#: the list's number: ``goto_l10.ma``, the number glider missions conventionally read
GOTO_LIST_NUMBER = 10
#: distance at which a glider counts a waypoint reached when the route gives none, metres (a glider
#: surfaces and fixes its position only every few hundred metres)
DEFAULT_WAYPOINT_RADIUS_M = DEFAULT_ARRIVAL_RADIUS_M["glider"]
_TENTHOUSANDTHS = 10_000  # of a minute


def ddmm(degrees: float) -> str:
    """``degrees`` as the glider's DDMM.MMMM (``-27.5`` → ``-2730.0000``; ``153.7625`` → ``15345.7500``)."""
    units = round(abs(float(degrees)) * 60 * _TENTHOUSANDTHS)  # whole 1e-4 minutes: no 60.0000 minutes
    whole, rest = divmod(units, 60 * _TENTHOUSANDTHS)
    minutes, fraction = divmod(rest, _TENTHOUSANDTHS)
    sign = "-" if degrees < 0 and units else ""
    return f"{sign}{whole * 100 + minutes}.{fraction:04d}"


def _lon180(lon: float) -> float:
    """Longitude in [-180, 180): a glider reads no other (a route continued across 180° may run past it)."""
    return (float(lon) + 180.0) % 360.0 - 180.0


def goto_list_name(number: int = GOTO_LIST_NUMBER) -> str:
    """``goto_lNN.ma`` for list ``number`` (0..99)."""
    if not 0 <= int(number) <= 99:
        raise InvalidParameterError(f"a goto list number is 0 to 99, got {number}")
    return f"goto_l{int(number):02d}.ma"


def goto_list_text(route: Route, *, number: int = GOTO_LIST_NUMBER) -> str:
    """The ``goto_lNN.ma`` text of ``route`` (waypoints after the start, the goal last)."""
    radius = route.acceptance_radius_m or DEFAULT_WAYPOINT_RADIUS_M
    n = len(route) - 1
    lines = [
        "behavior_name=goto_list",
        f"# {goto_list_name(number)}: {_comment(route.name)}",
        f"# written by windpath: {n} waypoints of the planned route, the goal last;",
        "# longitude then latitude, DDMM.MMMM (degrees x 100 + decimal minutes)",
        f"# start (deployment point): {ddmm(_lon180(route.lon_deg[0]))} {ddmm(route.lat_deg[0])}",
        "<start:b_arg>",
        "    b_arg: num_legs_to_run(nodim)  -2    # traverse the list once, stop at the last",
        "    b_arg: start_when(enum)         0    # BAW_IMMEDIATELY",
        "    b_arg: list_stop_when(enum)     7    # BAW_WHEN_WPT_DIST",
        f"    b_arg: list_when_wpt_dist(m)   {radius:g}",
        "    b_arg: initial_wpt(enum)        0    # the first in the list",
        f"    b_arg: num_waypoints(nodim)     {n}",
        "<end:b_arg>",
        "<start:waypoints>",
        "#  LON          LAT",
    ]
    for k in range(1, len(route)):
        label = "goal" if k == n else f"waypoint {k}"
        lines.append(f"{ddmm(_lon180(route.lon_deg[k]))}  {ddmm(route.lat_deg[k])}  # {label}")
    lines.append("<end:waypoints>")
    return "\n".join(lines) + "\n"


def _comment(text: str) -> str:
    # one printable line: a name with a newline would end the comment early
    return " ".join(str(text).split())


def write_goto_list(route: Route, path, *, number: int = GOTO_LIST_NUMBER):
    """Write ``route`` as a Slocum ``goto_lNN.ma`` file; returns the path."""
    return write_text_atomic(path, goto_list_text(route, number=number))
