"""Wind and current files in: NetCDF (and GRIB, with the ``grib`` extra) through xarray."""

from .ensemble import ensemble_mean_and_spread
from .loader import load_wind, open_wind_dataset, parse_time, wind_from_dataset
from .units import speed_factor_to_mps
from .winddata import WindData

__all__ = [
    "WindData",
    "ensemble_mean_and_spread",
    "load_wind",
    "open_wind_dataset",
    "parse_time",
    "speed_factor_to_mps",
    "wind_from_dataset",
]
