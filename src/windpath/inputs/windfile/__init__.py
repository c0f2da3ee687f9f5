"""Wind and current files in: NetCDF (and GRIB, with the ``grib`` extra) through xarray."""

from windpath.inputs.windfile.ensemble import ensemble_mean_and_spread
from windpath.inputs.windfile.levels import Level
from windpath.inputs.windfile.loader import (
    load_wind,
    open_wind_dataset,
    parse_time,
    wind_from_dataset,
    wind_levels,
)
from windpath.inputs.windfile.units import speed_factor_to_mps
from windpath.inputs.windfile.winddata import WindData

__all__ = [
    "Level",
    "WindData",
    "ensemble_mean_and_spread",
    "load_wind",
    "open_wind_dataset",
    "parse_time",
    "speed_factor_to_mps",
    "wind_from_dataset",
    "wind_levels",
]
