"""``windpath plan`` over levels timed as users run it: a whole process, start-up included.

For each grid size a projected NetCDF file with 8 pressure levels (1000 to 650 hPa, 0.1 to 3.6
km by the ISA; each level the field of ``plan_process.py`` turned by 10° and scaled by 0.6 + 0.1
per level, so the levels differ) and a time-objective mission over all of them are written;
``windpath plan`` then runs as a child: once untimed (numba's cache and the OS file cache warm),
then N timed runs.  Wall and CPU seconds and peak memory (the child's VmHWM) as in
``plan_process.py``; the stage split is report.json's.

    python benchmarks/levels_process.py                 # 512² × 8 levels, 1 timed run
    python benchmarks/levels_process.py --sizes 128 256 --runs 3

Target (issue 12): 512² × 8 levels in ≤ 15 s and ≤ 3 GB, the whole process.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from plan_process import CELL_M, CRS_PROJ4, ROW_BLOCK, axis_m, run_plan, wind_rows  # noqa: E402

LEVELS_HPA = np.arange(1000.0, 649.0, -50.0)  # 8 levels
TARGET_S, TARGET_GB = 15.0, 3.0

MISSION = """\
# {n} x {n} x {levels}-level time-objective benchmark mission (written by benchmarks/levels_process.py)
[wind]
file = "{wind}"
u = "u"
v = "v"
sigma_speed_mps = 1.0
sigma_direction_deg = 10.0

[vehicle]
preset = "paper"

[mission]
name = "bench-levels-{n}"
start = {{ x_m = {start}, y_m = {start} }}
goal = {{ x_m = {goal}, y_m = {goal} }}
altitude_min_m = 0.0
altitude_max_m = 4000.0

[planner]
objective = "time"
cell_size_m = {cell}
margin_m = {margin}
"""


def write_level_file(path: Path, n: int) -> Path:
    import netCDF4
    import pyproj

    axis = axis_m(n)
    with netCDF4.Dataset(path, "w", format="NETCDF4") as ds:
        crs = ds.createVariable("crs", "i4")
        crs.crs_wkt = pyproj.CRS.from_proj4(CRS_PROJ4).to_wkt()
        ds.createDimension("level", LEVELS_HPA.size)
        ds.createDimension("y", n)
        ds.createDimension("x", n)
        lev = ds.createVariable("level", "f8", ("level",))
        lev.units, lev.standard_name = "hPa", "air_pressure"
        lev[:] = LEVELS_HPA
        for name in ("y", "x"):
            var = ds.createVariable(name, "f8", (name,))
            var.standard_name, var.units = f"projection_{name}_coordinate", "m"
            var[:] = axis
        u = ds.createVariable("u", "f4", ("level", "y", "x"))
        v = ds.createVariable("v", "f4", ("level", "y", "x"))
        for var, std in ((u, "eastward_wind"), (v, "northward_wind")):
            var.standard_name, var.units, var.grid_mapping = std, "m s-1", "crs"
        for r0 in range(0, n, ROW_BLOCK):
            rows = slice(r0, min(r0 + ROW_BLOCK, n))
            u0, v0 = wind_rows(n, rows)
            for k in range(LEVELS_HPA.size):
                turn, scale = np.radians(10.0 * k), 0.6 + 0.1 * k
                u[k, rows, :] = scale * (np.cos(turn) * u0 + np.sin(turn) * v0)
                v[k, rows, :] = scale * (-np.sin(turn) * u0 + np.cos(turn) * v0)
    return path


def write_problem(folder: Path, n: int) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    wind = write_level_file(folder / f"levels_{n}.nc", n)
    mission = folder / f"mission_levels_{n}.toml"
    mission.write_text(MISSION.format(n=n, levels=LEVELS_HPA.size, wind=wind.name, start=axis_m(n)[2],
                                      goal=axis_m(n)[n - 3], cell=CELL_M, margin=2 * CELL_M), encoding="utf-8")
    return mission


def bench(n: int, runs: int, workdir: Path) -> dict:
    mission = write_problem(workdir, n)
    out = workdir / f"out_{n}"
    run_plan(mission, out)  # warm-up
    timed = [run_plan(mission, out) for _ in range(runs)]
    for r in timed:
        if "error" in r:
            raise SystemExit(f"{n}²: windpath plan failed: {r['error']}")
    report = timed[-1]["report"]
    return {
        "n": n,
        "wall_s": statistics.median(r["wall_s"] for r in timed),
        "cpu_s": statistics.median(r["cpu_s"] for r in timed),
        "peak_mb": max(r["peak_rss_mb"] or 0.0 for r in timed),
        "build_s": report["timings_s"].get("build"),
        "solve_s": report["timings_s"].get("solve"),
        "solves": report["solver"]["solves"],
        "sweeps": report["solver"]["sweeps"],
        "level_changes": report["level_changes"],
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[512])
    parser.add_argument("--runs", type=int, default=1)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        rows = [bench(n, args.runs, Path(tmp)) for n in args.sizes]
    print(f"| grid | levels | wall s | CPU s | peak MB | build s | solve s | solves | sweeps | level changes | ≤ {TARGET_S:g} s, ≤ {TARGET_GB:g} GB |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for r in rows:
        ok = r["wall_s"] <= TARGET_S and r["peak_mb"] <= TARGET_GB * 1024
        print(f"| {r['n']}² | {LEVELS_HPA.size} | {r['wall_s']:.1f} | {r['cpu_s']:.1f} | {r['peak_mb']:.0f} | "
              f"{r['build_s']:.1f} | {r['solve_s']:.1f} | {r['solves']} | {r['sweeps']} | {r['level_changes']} | "
              f"{'yes' if ok else 'no'} |")


if __name__ == "__main__":
    main()
