"""How windpath recognises vector components and axes in a wind or current file.

Components are found first by CF ``standard_name``, then by the names that common products use
(ERA5 ``u10``/``v10``, CMEMS ``uo``/``vo``, HYCOM ``water_u``/``water_v``, GFS ``UGRD``/``VGRD`` ...).
Axes are found by ``standard_name``/``axis`` attributes and by their usual names.
"""

from __future__ import annotations

#: (eastward, northward) CF standard names, in order of preference.
STANDARD_NAME_PAIRS: tuple[tuple[str, str], ...] = (
    ("eastward_wind", "northward_wind"),
    ("eastward_sea_water_velocity", "northward_sea_water_velocity"),
    ("surface_eastward_sea_water_velocity", "surface_northward_sea_water_velocity"),
    ("x_wind", "y_wind"),
    ("sea_water_x_velocity", "sea_water_y_velocity"),
)

#: (eastward, northward) variable names, matched without regard to case, in order of preference.
NAME_PAIRS: tuple[tuple[str, str], ...] = (
    ("u", "v"),
    ("u10", "v10"),
    ("u100", "v100"),
    ("10u", "10v"),
    ("100u", "100v"),
    ("uo", "vo"),
    ("water_u", "water_v"),
    ("uas", "vas"),
    ("ua", "va"),
    ("ugrd", "vgrd"),
    ("uwnd", "vwnd"),
    ("u_wind", "v_wind"),
    ("u_current", "v_current"),
    ("eastward_wind", "northward_wind"),
)

LATITUDE_NAMES = ("latitude", "lat", "nav_lat", "y_lat")
LONGITUDE_NAMES = ("longitude", "lon", "nav_lon", "x_lon")
PROJECTED_X_NAMES = ("x", "projection_x_coordinate", "easting", "x_m")
PROJECTED_Y_NAMES = ("y", "projection_y_coordinate", "northing", "y_m")
TIME_NAMES = ("valid_time", "time", "t", "step", "forecast_time", "times")
LEVEL_NAMES = (
    "level",
    "pressure_level",
    "isobaricinhpa",
    "plev",
    "lev",
    "depth",
    "height",
    "heightaboveground",
    "altitude",
    "z",
    "deptht",
)
ENSEMBLE_NAMES = ("number", "member", "realization", "ensemble", "ens", "member_id", "ensemble_member")

LATITUDE_UNITS = ("degrees_north", "degree_north", "degree_n", "degrees_n", "degreen", "degreesn")
LONGITUDE_UNITS = ("degrees_east", "degree_east", "degree_e", "degrees_e", "degreee", "degreese")
METRE_UNITS = {"m": 1.0, "metre": 1.0, "metres": 1.0, "meter": 1.0, "meters": 1.0, "km": 1000.0}
DEGREE_UNITS = ("degree", "degrees", "deg", "degrees_true", "°")
