"""Checks of the planners against problems with known optimal answers (Zermelo's navigation problem)."""

from .relax import relax_path, resample_polyline
from .zermelo import (
    ConvergenceRow,
    ShearSolution,
    shear_convergence,
    shear_wind,
    uniform_convergence,
    validation_table,
    zermelo_shear,
    zermelo_uniform_time_s,
)

__all__ = [
    "ConvergenceRow",
    "ShearSolution",
    "relax_path",
    "resample_polyline",
    "shear_convergence",
    "shear_wind",
    "uniform_convergence",
    "validation_table",
    "zermelo_shear",
    "zermelo_uniform_time_s",
]
