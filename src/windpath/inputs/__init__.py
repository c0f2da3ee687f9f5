"""What the user hands windpath: wind and current files (CF NetCDF, GRIB), the local planning grid and its projections, no-fly zones, and the mission file's schema."""
