"""Small ensemble forecasts and their missions, written by the tests (x / y in metres, 1 km points).

The straight line runs east along y = 0 from x = 2 km to x = 17 km.  A *headwind* member blows
against it (u = −HEADWIND_MPS) within BAND_HALF_WIDTH_M of the line and is calm beyond; a calm
member is calm everywhere.  At AIRSPEED_MPS the straight line takes 1000 s in a calm member and
3000 s in a headwind member; going round the band (about 8.5 km north, along, and back) takes
about 2100 s in a calm member and 2500 s in a headwind member: in the ensemble of both, the
straight line has the better mean and the detour the better 95th percentile and worst member.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

AIRSPEED_MPS = 15.0
HEADWIND_MPS = 10.0
BAND_HALF_WIDTH_M = 8000.0
START_M = (2000.0, 0.0)
GOAL_M = (17000.0, 0.0)
#: the file's points: x −4 .. 24 km, y −6 .. 14 km, 1 km apart
X_M = np.arange(-4000.0, 24001.0, 1000.0)
Y_M = np.arange(-6000.0, 14001.0, 1000.0)


def headwind_member() -> tuple[np.ndarray, np.ndarray]:
    """(u, v) (ny, nx) of a member with the headwind band over the straight line."""
    yy, _ = np.meshgrid(Y_M, X_M, indexing="ij")
    u = np.where(np.abs(yy) <= BAND_HALF_WIDTH_M, -HEADWIND_MPS, 0.0)
    return u, np.zeros_like(u)


def calm_member() -> tuple[np.ndarray, np.ndarray]:
    shape = (Y_M.size, X_M.size)
    return np.zeros(shape), np.zeros(shape)


def uniform_member(u_mps: float, v_mps: float) -> tuple[np.ndarray, np.ndarray]:
    shape = (Y_M.size, X_M.size)
    return np.full(shape, u_mps), np.full(shape, v_mps)


#: a projection for files that should give longitudes and latitudes (equal-area, near Brisbane)
CRS_PROJ4 = "+proj=laea +lat_0=-27.5 +lon_0=153.0 +datum=WGS84 +units=m +no_defs"


def write_ensemble(path, members, *, member_dim: str = "number", crs: bool = False) -> str:
    """A NetCDF file holding ``members`` (a list of (u, v)) along ``member_dim``; with ``crs`` a CF
    grid mapping, so that plans get longitudes and latitudes (and every mission file)."""
    u = np.stack([m[0] for m in members])
    v = np.stack([m[1] for m in members])
    dims = (member_dim, "y", "x")
    attrs = {"units": "m s-1"}
    extra = {}
    if crs:
        import pyproj

        attrs["grid_mapping"] = "crs"
        extra["crs"] = ((), 0, {"crs_wkt": pyproj.CRS.from_proj4(CRS_PROJ4).to_wkt()})
    ds = xr.Dataset(
        {
            "u": (dims, u, {**attrs, "standard_name": "eastward_wind"}),
            "v": (dims, v, {**attrs, "standard_name": "northward_wind"}),
            **extra,
        },
        coords={
            member_dim: (member_dim, np.arange(len(members))),
            "y": ("y", Y_M, {"units": "m", "standard_name": "projection_y_coordinate"}),
            "x": ("x", X_M, {"units": "m", "standard_name": "projection_x_coordinate"}),
        },
    )
    ds.to_netcdf(path)
    return str(path)


def write_mission(folder, members, *, choice: str | None = None, ensemble: str = "members",
                  objective: str = "time", extra_planner: str = "", crs: bool = False, extra_mission: str = "") -> str:
    """An ensemble file and a mission planning it member by member in ``folder``; the mission's path."""
    wind = write_ensemble(folder / "ensemble.nc", members, crs=crs)
    planner = f'objective = "{objective}"\ncell_size_m = 1000.0\nmargin_m = 12000.0\n'
    if choice is not None:
        planner += f'ensemble_choice = "{choice}"\n'
    text = (
        f'[wind]\nfile = "{wind}"\nensemble = "{ensemble}"\n\n'
        f"[vehicle]\nairspeed_mps = {AIRSPEED_MPS}\n\n"
        f"[mission]\nstart = {{ x_m = {START_M[0]}, y_m = {START_M[1]} }}\n"
        f"goal = {{ x_m = {GOAL_M[0]}, y_m = {GOAL_M[1]} }}\n{extra_mission}\n"
        f"[planner]\n{planner}{extra_planner}"
    )
    path = folder / "mission.toml"
    path.write_text(text)
    return str(path)
