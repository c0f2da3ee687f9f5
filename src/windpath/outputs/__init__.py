"""Writers for mission and map formats, each from a :class:`Route` in latitude / longitude.

Every writer writes through a temporary file and :func:`os.replace`, so a target file is either
the old one or the complete new one.  :func:`windpath.outputs.outdir.staged_output_dir` does the
same for a whole set of files.
"""

from windpath.outputs.geojson import geojson_document, write_geojson
from windpath.outputs.gpx import gpx_tree, write_gpx
from windpath.outputs.kml import kml_tree, write_kml
from windpath.outputs.qgc_plan import plan_document, write_qgc_plan
from windpath.outputs.qgc_wpl import wpl_text, write_qgc_wpl
from windpath.outputs.route import Route, project_to_lonlat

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
