"""Time reading a global ERA5-sized ensemble for one mission: the region read against the whole file.

    python benchmarks/bench_load_mission.py [--members 5] [--cell 1000]

Writes a synthetic global 0.25° file (1440 x 721 points, float32) to a temporary folder, then
times ``load_wind`` on the whole file and ``load_mission`` for a 200 km mission (which reads
only its region), and prints the numbers.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd
import xarray as xr

from windpath.inputs.mission import load_mission
from windpath.inputs.windfile import load_wind


def write_global(path: Path, members: int, steps: int, seed: int = 0) -> None:
    rng = np.random.default_rng(seed)
    lat = np.arange(90.0, -90.01, -0.25)
    lon = np.arange(0.0, 359.99, 0.25)
    shape = (steps, members, lat.size, lon.size)
    base = 8.0 * np.cos(np.radians(lat))[:, None] * np.ones(lon.size)
    u = (base + rng.normal(0.0, 1.0, shape)).astype(np.float32)
    v = rng.normal(0.0, 1.0, shape).astype(np.float32)
    dims = ("valid_time", "number", "latitude", "longitude")
    xr.Dataset(
        {"u10": (dims, u, {"units": "m s**-1"}), "v10": (dims, v, {"units": "m s**-1"})},
        coords={
            "valid_time": pd.date_range("2026-12-14", periods=steps, freq="6h"),
            "number": np.arange(members),
            "latitude": ("latitude", lat, {"units": "degrees_north"}),
            "longitude": ("longitude", lon, {"units": "degrees_east"}),
        },
    ).to_netcdf(path)


MISSION = """
[wind]
file = "global.nc"
[vehicle]
preset = "paper"
[mission]
start = {{ lat = -27.47, lon = 153.02 }}
goal = {{ lat = -27.56, lon = 151.00 }}
departure = 2026-12-14T06:00:00Z
[planner]
objective = "time"
cell_size_m = {cell}
"""


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--members", type=int, default=5)
    parser.add_argument("--steps", type=int, default=2)
    parser.add_argument("--cell", type=float, default=1000.0)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        t0 = time.perf_counter()
        write_global(tmp / "global.nc", args.members, args.steps)
        size_mb = (tmp / "global.nc").stat().st_size / 1e6
        print(f"wrote global file: {size_mb:.0f} MB in {time.perf_counter() - t0:.1f} s")
        (tmp / "m.toml").write_text(MISSION.format(cell=args.cell))
        for label, run in (
            ("load_wind, whole file", lambda: load_wind(tmp / "global.nc", departure="2026-12-14T06:00:00Z")),
            ("load_mission, region only", lambda: load_mission(tmp / "m.toml")),
        ):
            times = []
            for _ in range(args.repeats):
                t0 = time.perf_counter()
                result = run()
                times.append(time.perf_counter() - t0)
            shape = result.shape if hasattr(result, "shape") else None
            print(f"{label}: best {min(times):.3f} s of {args.repeats} (result grid {shape})")


if __name__ == "__main__":
    main()
