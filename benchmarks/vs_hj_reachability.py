"""`windpath plan` against hj_reachability on Zermelo's shear problem, each on its own ground.

The problem: the linear shear u = s*y, v = 0 (s = 2e-4 1/s) over a 60 km square, start
(50 km, 5 km), goal (20 km, 50 km), airspeed 20 m/s, on an n x n grid of nodes (cell centres)
spaced 60 km / (n - 1) (n = 241: 250 m).  Zermelo's least time comes from shooting on
Pontryagin's extremal (:func:`windpath.validation.zermelo.zermelo_shear`); every route is timed
in the exact field by :func:`~windpath.validation.zermelo.shear_polyline_time_s` (each leg's
track held, ds / ground speed integrated), so no method is judged by its own grid.

* ``windpath plan``: the whole command as a user runs it, in a fresh process (interpreter
  start-up, imports, reading the NetCDF file and the mission, planning, writing every output
  file), after one untimed run that warms numba's compile cache.  Its input is a projected
  NetCDF file of the shear at the grid's nodes (x / y in metres with a transverse Mercator grid
  mapping, so the lon/lat outputs are written too) and a mission TOML with the start and goal
  in the file's x_m / y_m; its route is read back from report.json's waypoints (metres).  A
  route whose first or last point is not the start or the goal is flagged with the gap.
* hj_reachability (benchmarks/hj_peer.py): OceanPlatformControl's multi-time reach-back set-up,
  WENO3 + TVD-RK3, the optimal control flown forward; warm solve-and-extract (a second run in
  the same process, after the one that compiles), JAX on the CPU.  The reach-back horizon is
  1.1 x the straight line's time, an upper bound of the optimum known before solving (the ocean
  planner's mission time-out).  It runs in ``--hj-python`` (default: this interpreter when it
  can import hj_reachability, else $WINDPATH_HJ_PYTHON).
* windpath in the library (``--library``, for reference): the one plan step as ``windpath
  validate`` runs it (:func:`~windpath.workflows.validate.planner_route`), timed in the process
  after a warm-up run, the wind field built in memory and no files written.

    python benchmarks/vs_hj_reachability.py                 # 121 and 241
    python benchmarks/vs_hj_reachability.py --sizes 61 121
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pyproj
import xarray as xr

from machine import speed_index_s, speed_note  # noqa: E402  (benchmarks/ is this script's folder)
from plan_process import run_windpath  # noqa: E402
from windpath.evaluation.zermelo import shear_polyline_time_s, shear_wind, zermelo_shear
from windpath.vehicle.model import Vehicle
from windpath.workflows.validate import planner_route

HERE = Path(__file__).resolve().parent

SHEAR_PER_S = 2e-4
SIDE_M = 60_000.0
START_M = (50_000.0, 5_000.0)
GOAL_M = (20_000.0, 50_000.0)
AIRSPEED_MPS = 20.0
HORIZON_FACTOR = 1.1
# an arbitrary transverse Mercator frame, so that windpath writes its lon/lat files as well
CRS = pyproj.CRS.from_proj4("+proj=tmerc +lat_0=-27.5 +lon_0=152.7 +k=1 +x_0=0 +y_0=0 +ellps=WGS84 +units=m")


def cell_size_m(n: int) -> float:
    return SIDE_M / (n - 1)


def write_shear_netcdf(path: Path, n: int, *, with_crs: bool = True) -> Path:
    """u = s*y, v = 0 at the n x n nodes x, y = 0 .. SIDE_M (CF projected coordinates, metres)."""
    xy = np.linspace(0.0, SIDE_M, n)
    u = np.broadcast_to((SHEAR_PER_S * xy)[:, None], (n, n)).astype(np.float64)
    attrs = {"units": "m s-1"}
    if with_crs:
        attrs["grid_mapping"] = "crs"
    ds = xr.Dataset(
        {
            # the shear is defined on the grid's axes: x_wind / y_wind, which windpath takes as
            # they are, where eastward / northward components would be turned onto the grid by the
            # meridian convergence (0.1-0.3 deg here), a field 0.05 % off the one the routes are timed in
            "u": (("y", "x"), u, {**attrs, "standard_name": "x_wind"}),
            "v": (("y", "x"), np.zeros((n, n)), {**attrs, "standard_name": "y_wind"}),
        },
        coords={
            "x": ("x", xy, {"standard_name": "projection_x_coordinate", "units": "m"}),
            "y": ("y", xy, {"standard_name": "projection_y_coordinate", "units": "m"}),
        },
    )
    if with_crs:
        ds["crs"] = ((), 0, {**CRS.to_cf(), "crs_wkt": CRS.to_wkt()})
    ds.to_netcdf(path)
    return path


def write_mission(path: Path, wind_file: Path, n: int) -> Path:
    """A time-objective mission over the whole file, start and goal in its x / y metres."""
    path.write_text(
        f"""# Zermelo's shear problem: u = {SHEAR_PER_S:g} * y, no uncertainty
[wind]
file = "{wind_file.name}"
sigma_speed_mps = 0.0
sigma_direction_deg = 0.0

[vehicle]
name = "zermelo"
airspeed_mps = {AIRSPEED_MPS}

[mission]
name = "zermelo-shear-{n}"
start = {{ x_m = {START_M[0]}, y_m = {START_M[1]} }}
goal = {{ x_m = {GOAL_M[0]}, y_m = {GOAL_M[1]} }}

[planner]
objective = "time"
cell_size_m = {cell_size_m(n)}
margin_m = {SIDE_M}              # the whole file: the grid is trimmed to the data
"""
    )
    return path


def _gap_m(point, target) -> float:
    return float(math.hypot(point[0] - target[0], point[1] - target[1]))


def _route_row(n: int, method: str, seconds: float, points, optimum_s: float) -> dict:
    """A table row for a route: its time in the exact field, its error and how far its ends are off."""
    route_s = shear_polyline_time_s(points, SHEAR_PER_S, AIRSPEED_MPS)
    return {
        "grid": n,
        "method": method,
        "seconds": seconds,
        "route_s": route_s,
        "error_pct": (route_s / optimum_s - 1.0) * 100.0,
        "start_gap_m": _gap_m(points[0], START_M),
        "goal_gap_m": _gap_m(points[-1], GOAL_M),
        "waypoints": len(points),
    }


def run_windpath_plan(n: int, work: Path, optimum_s: float, repeats: int = 1) -> dict:
    """``windpath plan`` as a whole process, best of ``repeats`` after one untimed run."""
    work.mkdir(parents=True, exist_ok=True)
    mission = write_mission(work / "mission.toml", write_shear_netcdf(work / "shear.nc", n), n)
    out = work / "out"
    best = math.inf
    for k in range(repeats + 1):
        shutil.rmtree(out, ignore_errors=True)
        elapsed = run_windpath(["plan", str(mission), "--out", str(out), "--quiet"])
        if k > 0:  # the first run fills numba's cache
            best = min(best, elapsed)
    report = json.loads((out / "report.json").read_text())
    points = np.array([[wp["x_m"], wp["y_m"]] for wp in report["waypoints"]], dtype=np.float64)
    return {
        **_route_row(n, "windpath plan (whole process)", best, points, optimum_s),
        "own_estimate_s": report.get("path_time_s"),
        "files": len(report.get("files", [])),
        "build_s": report["timings_s"]["build"],
        "solve_s": report["timings_s"]["solve"],
        "solver": report["solver"]["method"],
    }


def hj_python(explicit: str | None) -> str | None:
    """The interpreter that runs the peer: given, this one if it has hj_reachability, or the env's."""
    if explicit:
        return explicit
    if importlib.util.find_spec("hj_reachability") is not None:
        return sys.executable
    return os.environ.get("WINDPATH_HJ_PYTHON")


def run_hj(n: int, optimum_s: float, python: str, horizon_s: float, n_times: int) -> dict:
    """The peer's warm solve-and-extract, in its own process (JAX on the CPU)."""
    env = {**os.environ, "JAX_PLATFORMS": "cpu"}
    cmd = [python, str(HERE / "hj_peer.py"), "--n", str(n), "--horizon-s", repr(horizon_s),
           "--n-times", str(n_times), "--shear", repr(SHEAR_PER_S), "--airspeed", repr(AIRSPEED_MPS),
           "--domain-m", repr(SIDE_M), repr(SIDE_M), "--start-m", *map(repr, START_M),
           "--goal-m", *map(repr, GOAL_M)]
    done = subprocess.run(cmd, check=False, capture_output=True, text=True, env=env)
    if done.returncode != 0:
        raise RuntimeError(f"the hj_reachability peer failed ({done.returncode}): {done.stderr.strip()[-2000:]}")
    result = json.loads(done.stdout.strip().splitlines()[-1])
    points = np.asarray(result["points_m"], dtype=np.float64)
    route_s = shear_polyline_time_s(points, SHEAR_PER_S, AIRSPEED_MPS) if result["reached"] else math.inf
    return {
        "grid": n,
        "method": f"hj_reachability {result['hj_reachability']} (warm solve + extract)",
        "seconds": result["seconds"],
        "route_s": route_s,
        "error_pct": (route_s / optimum_s - 1.0) * 100.0,
        "start_gap_m": _gap_m(points[0], START_M),
        "goal_gap_m": _gap_m(points[-1], GOAL_M),
        "waypoints": len(points),
        "own_estimate_s": result["value_to_disc_s"],
        "cold_s": result["cold_s"],
        "horizon_s": horizon_s,
    }


def run_library(n: int, optimum_s: float) -> dict:
    """windpath's plan step in the library, as ``validate`` runs it (warm, no files)."""
    h = cell_size_m(n)
    wind = shear_wind((n, n), h, SHEAR_PER_S)
    vehicle = Vehicle(airspeed_mps=AIRSPEED_MPS)
    planner_route(wind, vehicle, START_M, GOAL_M)  # load the compiled kernels
    t0 = time.perf_counter()
    relaxed = planner_route(wind, vehicle, START_M, GOAL_M).route_m
    elapsed = time.perf_counter() - t0
    return _route_row(n, "windpath library (the plan step, in process)", elapsed, relaxed, optimum_s)


def _fmt(x, digits=4) -> str:
    if x is None:
        return "-"
    if isinstance(x, float):
        if not math.isfinite(x):
            return str(x)
        return f"{x:.{digits}g}"
    return str(x)


def markdown(rows: list[dict], optimum_s: float) -> str:
    lines = [
        f"Zermelo's optimum (shooting): {optimum_s:.3f} s.",
        "",
        "| grid | method | seconds (warm) | route time s (exact field) | error % vs optimum | end gap m | waypoints |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        gap = r["goal_gap_m"]
        gap_text = f"{gap:.0f} (not the goal)" if gap > 1e-6 else "0"
        lines.append(
            f"| {r['grid']}² | {r['method']} | {_fmt(r['seconds'], 3)} | {r['route_s']:.3f} | "
            f"{r['error_pct']:+.4f} | {gap_text} | {r['waypoints']} |"
        )
    lines.append("")
    for n in sorted({r["grid"] for r in rows}):
        by = {r["method"].split(" ")[0] + (" lib" if "library" in r["method"] else ""): r for r in rows if r["grid"] == n}
        plan, peer = by.get("windpath"), by.get("hj_reachability")
        if plan and peer:
            ratio = plan["seconds"] / peer["seconds"]
            lines.append(
                f"- {n}²: windpath plan takes {ratio:.3g} x hj_reachability's time (target <= 0.2: "
                f"{'met' if ratio <= 0.2 else 'not met'}); its route is {plan['error_pct']:+.4f} % against "
                f"hj_reachability's {peer['error_pct']:+.4f} % (target: no farther from the optimum: "
                f"{'met' if plan['error_pct'] <= peer['error_pct'] else 'not met'}; within 0.01 %: "
                f"{'met' if plan['error_pct'] <= 0.01 else 'not met'})."
            )
        if plan:
            if plan["goal_gap_m"] > 1e-6 or plan["start_gap_m"] > 1e-6:
                lines.append(
                    f"- {n}²: windpath plan's route starts {plan['start_gap_m']:.0f} m from the start and ends "
                    f"{plan['goal_gap_m']:.0f} m from the goal (at the goal's cell centre, not the goal)."
                )
            lines.append(
                f"- {n}²: windpath plan's own estimate of its route time: {plan['own_estimate_s']:.1f} s; "
                f"inside the process, MDP build {plan['build_s']:.3g} s and solve {plan['solve_s']:.3g} s ({plan['solver']}) "
                f"({plan['files']} files written)."
            )
        if peer:
            lines.append(
                f"- {n}²: hj_reachability compiled in {peer['cold_s']:.3g} s (first run); horizon "
                f"{peer['horizon_s']:.0f} s; T(start) to the goal disc from its value function "
                f"{peer['own_estimate_s']:.1f} s."
            )
    return "\n".join(lines)


def main(argv=None) -> list[dict]:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[121, 241], help="grid nodes per side")
    ap.add_argument("--repeats", type=int, default=1, help="timed runs of windpath plan (best kept)")
    ap.add_argument("--hj-python", default=None, help="interpreter with hj_reachability (default: see above)")
    ap.add_argument("--hj-times", type=int, default=199, help="time intervals the peer keeps the value at")
    ap.add_argument("--library", action="store_true",
                    help="add the in-library windpath row (the plan step without process start-up or files)")
    ap.add_argument("--no-hj", action="store_true", help="skip hj_reachability")
    args = ap.parse_args(argv)
    for n in args.sizes:
        if n < 11:
            ap.error(f"sizes must be at least 11 nodes per side, got {n}")
        h = cell_size_m(n)
        for p in (*START_M, *GOAL_M):
            if abs(p / h - round(p / h)) > 1e-9:
                ap.error(f"at {n} nodes the start and goal are not grid nodes (cell {h:g} m)")

    optimum_s = zermelo_shear(START_M, GOAL_M, SHEAR_PER_S, AIRSPEED_MPS).time_s
    horizon_s = HORIZON_FACTOR * shear_polyline_time_s([START_M, GOAL_M], SHEAR_PER_S, AIRSPEED_MPS)
    python = None if args.no_hj else hj_python(args.hj_python)
    if not args.no_hj and python is None:
        print("hj_reachability is not importable here: pass --hj-python or set WINDPATH_HJ_PYTHON "
              "(pip install -e '.[bench]'); its rows are skipped", file=sys.stderr)
    rows = []
    speed_before = speed_index_s()
    with tempfile.TemporaryDirectory(prefix="vs_hj_") as tmp:
        for n in args.sizes:
            rows.append(run_windpath_plan(n, Path(tmp) / f"n{n}", optimum_s, args.repeats))
            if args.library:
                rows.append(run_library(n, optimum_s))
            if python is not None:
                rows.append(run_hj(n, optimum_s, python, horizon_s, args.hj_times))
    print(markdown(rows, optimum_s))
    print(speed_note(speed_before, speed_index_s()))
    return rows


if __name__ == "__main__":
    main()
