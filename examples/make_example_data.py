"""Write small example wind and current files for the example missions (no network needed).

    python examples/make_example_data.py [--out examples/data] [--seed 2026]

Files written (each well under 1 MB):
  seq_wind_era5.nc    shaped like an ERA5 ensemble download: u10/v10 (m s**-1) on
                      (valid_time, number, latitude, longitude), latitude north-to-south,
                      longitude in 0-360, over south-east Queensland, 0.25° spacing.
  moreton_currents.nc shaped like a CMEMS ocean current product: uo/vo (m s-1) on
                      (time, depth, latitude, longitude) off Moreton Bay, NaN over land,
                      with a southward East Australian Current jet offshore.
The fields are synthetic (smooth analytic patterns plus seeded ensemble noise), not forecasts.
The example no-fly zone (seq_nofly.geojson) and mission files are kept beside this script.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import pandas as pd
import xarray as xr

HERE = Path(__file__).resolve().parent


def _smooth_noise(rng: np.random.Generator, shape, scale_cells: float) -> np.ndarray:
    """Gaussian-smoothed white noise with unit standard deviation over the last two axes."""
    from scipy.ndimage import gaussian_filter

    noise = rng.standard_normal(shape)
    sigma = [0.0] * (len(shape) - 2) + [scale_cells, scale_cells]
    smooth = gaussian_filter(noise, sigma=sigma, mode="nearest")
    return smooth / smooth.std()


def era5_like_wind(seed: int = 2026, members: int = 10) -> xr.Dataset:
    """A 10 m wind ensemble over south-east Queensland, laid out like an ERA5 NetCDF download."""
    rng = np.random.default_rng(seed)
    lat = np.round(np.arange(-25.5, -29.51, -0.25), 2)  # north to south, as ERA5 stores it
    lon = np.round(np.arange(150.5, 155.01, 0.25), 2)  # 0-360 convention (east of Greenwich)
    times = pd.date_range("2026-12-14T00:00", periods=5, freq="3h")
    la, lo = np.meshgrid(lat, lon, indexing="ij")
    hours = np.arange(times.size)[:, None, None] * 3.0
    # A south-easterly trade wind that strengthens toward the coast and veers through the day.
    speed = 7.0 + 4.0 / (1.0 + np.exp(-(lo - 152.8) / 0.3)) + 1.5 * np.sin((la + 27.5) * 1.3)
    bearing_to = np.radians(300.0 + 12.0 * np.sin(hours / 12.0 * np.pi) + 8.0 * (la + 27.5))
    u_mean = speed * np.sin(bearing_to)
    v_mean = speed * np.cos(bearing_to)
    shape = (times.size, members, lat.size, lon.size)
    u = u_mean[:, None] + 1.2 * _smooth_noise(rng, shape, 2.0)
    v = v_mean[:, None] + 1.2 * _smooth_noise(rng, shape, 2.0)
    dims = ("valid_time", "number", "latitude", "longitude")
    ds = xr.Dataset(
        {
            "u10": (
                dims,
                u.astype(np.float32),
                {"long_name": "10 metre U wind component", "standard_name": "eastward_wind", "units": "m s**-1"},
            ),
            "v10": (
                dims,
                v.astype(np.float32),
                {"long_name": "10 metre V wind component", "standard_name": "northward_wind", "units": "m s**-1"},
            ),
        },
        coords={
            "valid_time": ("valid_time", times, {"standard_name": "time", "long_name": "time"}),
            "number": (
                "number",
                np.arange(members),
                {"long_name": "ensemble member numerical id", "standard_name": "realization"},
            ),
            "latitude": (
                "latitude",
                lat,
                {"units": "degrees_north", "standard_name": "latitude", "long_name": "latitude"},
            ),
            "longitude": (
                "longitude",
                lon,
                {"units": "degrees_east", "standard_name": "longitude", "long_name": "longitude"},
            ),
        },
        attrs={"Conventions": "CF-1.7", "title": "synthetic ERA5-shaped 10 m wind ensemble (windpath example)"},
    )
    return ds


def cmems_like_currents(seed: int = 2026) -> tuple[xr.Dataset, dict]:
    """Surface currents off Moreton Bay, laid out like a CMEMS product, NaN over land; and its encoding."""
    rng = np.random.default_rng(seed + 1)
    lat = np.round(np.arange(-28.2, -26.79, 1.0 / 30.0), 4)  # south to north, as CMEMS stores it
    lon = np.round(np.arange(153.0, 154.21, 1.0 / 30.0), 4)
    times = pd.date_range("2026-12-14T00:00", periods=3, freq="1D")
    depth = np.array([0.494, 9.82])
    la, lo = np.meshgrid(lat, lon, indexing="ij")
    # Rough outlines (a few km): the mainland shore of Moreton Bay near 153.17° E, the Gold Coast
    # shore near 153.42° E south of 27.85° S, and Moreton, North and South Stradbroke islands,
    # which close the bay on the east.  Moreton Bay itself is water, with weak currents.
    coast = np.where(la > -27.80, 153.17 + 0.03 * np.sin((la + 27.5) * 9.0), 153.42)
    land = lo < coast
    land |= (lo > 153.36) & (lo < 153.46) & (la > -27.40) & (la < -27.03)  # Moreton Island
    land |= (lo > 153.40) & (lo < 153.54) & (la > -27.74) & (la < -27.42)  # North Stradbroke Island
    land |= (lo > 153.40) & (lo < 153.44) & (la > -27.94) & (la < -27.76)  # South Stradbroke Island
    bay = (lo < 153.40) & (la > -27.80) & ~land
    # The East Australian Current: a southward jet centred ~0.4° offshore, up to ~1 m/s.
    jet = -1.0 * np.exp(-(((lo - 153.85) / 0.15) ** 2))
    u_t, v_t = [], []
    for k in range(times.size):
        wobble = 0.15 * _smooth_noise(rng, la.shape, 3.0)
        u_t.append(0.08 * np.sin((la + 27.5) * 8.0 + k) + 0.5 * wobble)
        v_t.append(jet * (1.0 + 0.1 * k) + wobble)
    u_t = [np.where(bay, 0.2 * u_k, u_k) for u_k in u_t]
    v_t = [np.where(bay, 0.2 * v_k, v_k) for v_k in v_t]
    u = np.stack(u_t)[:, None] * np.array([1.0, 0.85])[None, :, None, None]
    v = np.stack(v_t)[:, None] * np.array([1.0, 0.85])[None, :, None, None]
    u[:, :, land] = np.nan
    v[:, :, land] = np.nan
    dims = ("time", "depth", "latitude", "longitude")
    encoding = {name: {"_FillValue": np.float32(-32767.0), "dtype": "float32"} for name in ("uo", "vo")}
    ds = xr.Dataset(
        {
            "uo": (
                dims,
                u.astype(np.float32),
                {"standard_name": "eastward_sea_water_velocity", "units": "m s-1", "long_name": "Eastward velocity"},
            ),
            "vo": (
                dims,
                v.astype(np.float32),
                {"standard_name": "northward_sea_water_velocity", "units": "m s-1", "long_name": "Northward velocity"},
            ),
        },
        coords={
            "time": ("time", times, {"standard_name": "time", "axis": "T"}),
            "depth": ("depth", depth, {"standard_name": "depth", "units": "m", "positive": "down", "axis": "Z"}),
            "latitude": ("latitude", lat, {"standard_name": "latitude", "units": "degrees_north", "axis": "Y"}),
            "longitude": ("longitude", lon, {"standard_name": "longitude", "units": "degrees_east", "axis": "X"}),
        },
        attrs={"Conventions": "CF-1.6", "title": "synthetic CMEMS-shaped surface currents (windpath example)"},
    )
    return ds, encoding


def write_examples(out_dir: Path, seed: int = 2026) -> list[Path]:
    """Write the example data files into ``out_dir``; returns their paths."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    wind_path = out_dir / "seq_wind_era5.nc"
    era5_like_wind(seed).to_netcdf(wind_path, encoding={"u10": {"dtype": "float32"}, "v10": {"dtype": "float32"}})
    current, encoding = cmems_like_currents(seed)
    current_path = out_dir / "moreton_currents.nc"
    current.to_netcdf(current_path, encoding=encoding)
    return [wind_path, current_path]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=HERE / "data", help="folder for the data files")
    parser.add_argument("--seed", type=int, default=2026, help="seed of the ensemble noise")
    args = parser.parse_args(argv)
    for path in write_examples(args.out, args.seed):
        print(f"wrote {path} ({path.stat().st_size / 1024:.0f} KiB)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
