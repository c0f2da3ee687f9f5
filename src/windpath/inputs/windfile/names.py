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
    ("barotropic_eastward_sea_water_velocity", "barotropic_northward_sea_water_velocity"),
    ("x_wind", "y_wind"),
    ("grid_eastward_wind", "grid_northward_wind"),
    ("sea_water_x_velocity", "sea_water_y_velocity"),
    ("x_sea_water_velocity", "y_sea_water_velocity"),
    ("surface_sea_water_x_velocity", "surface_sea_water_y_velocity"),
    ("barotropic_sea_water_x_velocity", "barotropic_sea_water_y_velocity"),
)

#: Standard names of components along a projected or curvilinear grid's own x / y axes (not
#: true east / north): turned to east / north where a geographic frame needs them.
GRID_RELATIVE_STANDARD_NAMES = frozenset(
    name
    for pair in STANDARD_NAME_PAIRS
    if pair[0].startswith(("x_", "grid_")) or "_x_" in pair[0]
    for name in pair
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
    ("u_eastward", "v_northward"),
    ("ubar_eastward", "vbar_northward"),
    ("ubar", "vbar"),
    ("ucur", "vcur"),
    ("uogrd", "vogrd"),
    ("x_wind", "y_wind"),
    ("x_wind_10m", "y_wind_10m"),
    ("wind_speed_x", "wind_speed_y"),
)

#: (eastward, northward) GRIB parameter abbreviations, as THREDDS writes them in an
#: ``abbreviation`` attribute and cfgrib in ``GRIB_shortName`` / ``GRIB_cfVarName``.
GRIB_PAIRS: tuple[tuple[str, str], ...] = (
    ("10u", "10v"),
    ("u10", "v10"),
    ("100u", "100v"),
    ("u100", "v100"),
    ("ugrd", "vgrd"),
    ("u", "v"),
    ("uogrd", "vogrd"),
    ("ucurr", "vcurr"),
    ("ocu", "ocv"),
)
GRIB_NAME_ATTRS = ("abbreviation", "GRIB_shortName", "GRIB_cfVarName")

#: Substrings of variable names that mark the eastward member of a pair, with their northward
#: form: NCEP / THREDDS ``u-component_of_wind_height_above_ground`` and the like.
NAME_PARTS: tuple[tuple[str, str], ...] = (
    ("u-component_of_", "v-component_of_"),
    ("u_component_of_", "v_component_of_"),
    ("eastward_", "northward_"),
    ("_eastward", "_northward"),
    ("x_wind", "y_wind"),
    ("x_sea_water", "y_sea_water"),
    ("sea_water_x", "sea_water_y"),
)

#: Words in a variable's name or its level axis's name that mark a level no default should
#: pick (the jet's maximum, the tropopause, layer means, storm motion): they rank last.
ALOFT_WORDS = (
    "tropopause",
    "max_wind",
    "maximum_wind",
    "potential_vorticity",
    "planetary_boundary",
    "storm_motion",
    "pressure_difference_layer",
    "layer",
    "isothermal",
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
    "isobaric",
    "height_above_ground",
    "altitude_above_msl",
    "sigma",
    "s_rho",
    "s_w",
)
PRESSURE_UNITS = ("pa", "hpa", "mbar", "mb", "millibar", "kpa")
ENSEMBLE_NAMES = ("number", "member", "realization", "ensemble", "ens", "member_id", "ensemble_member")

LATITUDE_UNITS = ("degrees_north", "degree_north", "degree_n", "degrees_n", "degreen", "degreesn")
LONGITUDE_UNITS = ("degrees_east", "degree_east", "degree_e", "degrees_e", "degreee", "degreese")
METRE_UNITS = {"m": 1.0, "metre": 1.0, "metres": 1.0, "meter": 1.0, "meters": 1.0, "km": 1000.0}
DEGREE_UNITS = ("degree", "degrees", "deg", "degrees_true", "°")
