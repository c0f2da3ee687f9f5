"""Writers for mission and map formats, each from a :class:`Route` in latitude / longitude.

Every writer writes through a temporary file and :func:`os.replace`, so a target file is either
the old one or the complete new one.  :func:`windpath.outdir.staged_output_dir` does the
same for a whole set of files.
"""

from .geojson import geojson_document, write_geojson
from .gpx import gpx_tree, write_gpx
from .kml import kml_tree, write_kml
from .qgc_plan import plan_document, write_qgc_plan
from .qgc_wpl import wpl_text, write_qgc_wpl
from .route import Route, project_to_lonlat

__all__ = [
    "Route",
    "geojson_document",
    "gpx_tree",
    "kml_tree",
    "plan_document",
    "project_to_lonlat",
    "wpl_text",
    "write_geojson",
    "write_gpx",
    "write_kml",
    "write_qgc_plan",
    "write_qgc_wpl",
]
