"""``windpath plan`` on an ensemble forecast, member by member, timed as a whole process.

An n x n projected NetCDF file of M members (the field of :mod:`plan_process`, each member with
its own smooth perturbation of up to ±3 m/s and its vortex moved) and a time-objective mission
with ``[wind] ensemble = "members"`` are written; ``windpath plan MISSION --out DIR`` then runs
as a child process — start-up, imports, reading the members, the mean plan, every member's plan,
the robust route, every candidate flown in every member, and all files — once untimed (numba's
compile cache, the OS file cache), then timed, for each way of running the members.

    python benchmarks/ensemble_plan.py                       # 50 members of 512², two local workers
    python benchmarks/ensemble_plan.py --serial              # also in this process (no Dask)
    python benchmarks/ensemble_plan.py --members 10 --size 256 --workers 1 2

The target (issue 13): 50 members of a 512² mission in at most 60 s with two workers on the
2-core development machine.  On a shared machine the wall time mostly measures the other load:
the table prints the 1-minute load average before each run.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from plan_process import CELL_M, CRS_PROJ4, axis_m, child_env, wind_rows, windpath_command  # noqa: E402

TARGET_S = 60.0

MISSION = """\
# {n} x {n} ensemble benchmark mission, {members} members (written by benchmarks/ensemble_plan.py)
[wind]
file = "{wind}"
u = "u"
v = "v"
ensemble = "members"

[vehicle]
preset = "paper"

[mission]
name = "ensemble-bench-{n}"
start = {{ x_m = {start}, y_m = {start} }}
goal = {{ x_m = {goal}, y_m = {goal} }}

[planner]
objective = "time"
cell_size_m = {cell}
margin_m = {margin}
ensemble_choice = "p95"
"""


def write_ensemble_file(path: Path, n: int, members: int, seed: int = 13) -> Path:
    """An n x n x M projected NetCDF ensemble: the base field plus a smooth perturbation per member."""
    import netCDF4
    import pyproj

    axis = axis_m(n)
    u0, v0 = wind_rows(n, slice(0, n))
    y = (np.arange(n)[:, None] + 0.5) / n
    x = (np.arange(n)[None, :] + 0.5) / n
    rng = np.random.default_rng(seed)
    with netCDF4.Dataset(path, "w", format="NETCDF4") as ds:
        crs = ds.createVariable("crs", "i4")
        crs.crs_wkt = pyproj.CRS.from_proj4(CRS_PROJ4).to_wkt()
        ds.createDimension("number", members)
        ds.createDimension("y", n)
        ds.createDimension("x", n)
        number = ds.createVariable("number", "i4", ("number",))
        number.standard_name = "realization"
        number[:] = np.arange(members)
        for name, values in (("y", axis), ("x", axis)):
            var = ds.createVariable(name, "f8", (name,))
            var.standard_name = f"projection_{name}_coordinate"
            var.units = "m"
            var[:] = values
        u = ds.createVariable("u", "f4", ("number", "y", "x"))
        v = ds.createVariable("v", "f4", ("number", "y", "x"))
        for var, std in ((u, "eastward_wind"), (v, "northward_wind")):
            var.standard_name, var.units, var.grid_mapping = std, "m s-1", "crs"
        for k in range(members):
            a, b = rng.uniform(-3.0, 3.0, 2)
            kx, ky, phase = rng.uniform(0.5, 2.0), rng.uniform(0.5, 2.0), rng.uniform(0, 2 * np.pi)
            u[k] = u0 + a * np.sin(2 * np.pi * (kx * x + ky * y) + phase)
            v[k] = v0 + b * np.cos(2 * np.pi * (ky * x - kx * y) + phase)
    return path


def write_problem(folder: Path, n: int, members: int) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    wind = write_ensemble_file(folder / f"ensemble_{n}_{members}.nc", n, members)
    mission = folder / f"mission_{n}_{members}.toml"
    mission.write_text(
        MISSION.format(n=n, members=members, wind=wind.name, start=axis_m(n)[2], goal=axis_m(n)[n - 3],
                       cell=CELL_M, margin=2 * CELL_M),
        encoding="utf-8",
    )
    return mission


def run_plan(mission: Path, out_dir: Path, extra: list[str]) -> dict:
    """One ``windpath plan`` process: wall seconds and its report.json (or the error line)."""
    if out_dir.exists():
        shutil.rmtree(out_dir)
    cmd = [*windpath_command(), "plan", str(mission), "--out", str(out_dir), "--quiet", *extra]
    load = os.getloadavg()[0]
    started = time.perf_counter()
    done = subprocess.run(cmd, env=child_env(), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    wall = time.perf_counter() - started
    if done.returncode != 0:
        lines = done.stderr.strip().splitlines()
        return {"error": lines[-1] if lines else f"exit {done.returncode}", "wall_s": wall, "load": load}
    report = json.loads((out_dir / "report.json").read_text(encoding="utf-8"))
    return {"wall_s": wall, "load": load, "report": report}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=512)
    parser.add_argument("--members", type=int, default=50)
    parser.add_argument("--workers", type=int, nargs="+", default=[2], help="local cluster sizes to time")
    parser.add_argument("--serial", action="store_true", help="also time the members in the command's own process")
    args = parser.parse_args()

    with tempfile.TemporaryDirectory(prefix="windpath-ensemble-bench-") as tmp:
        work = Path(tmp)
        t0 = time.perf_counter()
        mission = write_problem(work, args.size, args.members)
        generate_s = time.perf_counter() - t0
        modes = [("in process", [])] if args.serial else []
        modes += [(f"LocalCluster, {w} worker{'s' if w > 1 else ''}", ["--scheduler", "local", "--workers", str(w)])
                  for w in args.workers]
        warm = run_plan(mission, work / "warm", modes[-1][1])  # untimed: numba's cache, the file cache
        if "error" in warm:
            raise SystemExit(f"the untimed run failed: {warm['error']}")
        rows = [(name, run_plan(mission, work / f"out{k}", extra)) for k, (name, extra) in enumerate(modes)]

    print(f"{platform.machine()}, {os.cpu_count()} logical CPUs, Python {platform.python_version()}; "
          f"{args.members} members of {args.size}² written in {generate_s:.1f} s")
    print()
    stages = ("mean", "members", "robust", "risk")
    head = ["members run", "load avg (1 min) before", "wall s (whole process)",
            *[f"{s} s" for s in stages], "route written", "distinct routes", f"<= {TARGET_S:g} s"]
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for name, r in rows:
        if "error" in r:
            print(f"| {name} | {r['load']:.2f} | {r['wall_s']:.1f} | {r['error']} |" + " |" * (len(head) - 4))
            continue
        rep = r["report"]
        t = rep["timings_s"]
        cells = [name, f"{r['load']:.2f}", f"{r['wall_s']:.1f}",
                 *[f"{t.get('ensemble_' + s, float('nan')):.2f}" for s in stages],
                 rep["ensemble_choice"]["chosen"], str(rep["ensemble_choice"]["n_distinct_routes"]),
                 "met" if r["wall_s"] <= TARGET_S else "not met"]
        print("| " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
