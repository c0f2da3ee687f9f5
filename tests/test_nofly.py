"""No-fly zones from GeoJSON to blocked cells."""

from __future__ import annotations

import json

import numpy as np
import pytest

from windpath.errors import DataError
from windpath.inputs.geo import LocalGrid
from windpath.inputs.nofly import load_no_fly, no_fly_mask, zone_containing


def _write(tmp_path, obj, name="zones.geojson"):
    path = tmp_path / name
    path.write_text(json.dumps(obj))
    return path


def _square(x0, y0, x1, y1):
    return {"type": "Polygon", "coordinates": [[[x0, y0], [x1, y0], [x1, y1], [x0, y1], [x0, y0]]]}


def test_cells_whose_square_overlaps_a_rectangle_are_blocked(tmp_path):
    # Projected grid without CRS: zone coordinates are the grid's metres.  Cell c spans
    # [c·100 - 50, c·100 + 50]; the zone x ∈ [120, 330] overlaps cells 1..3, y ∈ [0, 40] rows 0..0.
    path = _write(tmp_path, {"type": "Feature", "properties": {}, "geometry": _square(120, 0, 330, 40)})
    zones = load_no_fly(path, lonlat=False)
    mask = no_fly_mask(zones, LocalGrid.projected(), shape=(4, 6), cell_size_m=100.0, origin_x_m=0.0, origin_y_m=0.0)
    expected = np.zeros((4, 6), dtype=bool)
    expected[0, 1:4] = True
    np.testing.assert_array_equal(mask, expected)


def test_a_zone_touching_a_cell_edge_blocks_that_cell(tmp_path):
    path = _write(tmp_path, _square(150, 150, 160, 160))  # touches the edge x = 150 of cells 1 and 2
    mask = no_fly_mask(
        load_no_fly(path, lonlat=False), LocalGrid.projected(), shape=(4, 4), cell_size_m=100.0, origin_x_m=0.0, origin_y_m=0.0
    )
    assert mask[1:3, 1:3].all() and mask.sum() == 4


def test_geographic_zone_blocks_the_cells_around_its_position(tmp_path):
    multi = {
        "type": "MultiPolygon",
        "coordinates": [
            _square(152.9, -27.6, 153.1, -27.4)["coordinates"],
            _square(154.0, -28.0, 154.01, -27.99)["coordinates"],
        ],
    }
    path = _write(
        tmp_path, {"type": "FeatureCollection", "features": [{"type": "Feature", "geometry": multi, "properties": {}}]}
    )
    zones = load_no_fly(path)
    grid = LocalGrid(is_geographic=True, lon0_deg=153.0, lat0_deg=-27.5)
    mask = no_fly_mask(zones, grid, shape=(41, 41), cell_size_m=1000.0, origin_x_m=-20e3, origin_y_m=-20e3)
    assert mask[20, 20]  # the centre lies inside
    # 0.2° of longitude at -27.5° ≈ 19.7 km, 0.2° of latitude ≈ 22.2 km: the blocked block's size.
    cols = np.flatnonzero(mask[20])
    rows = np.flatnonzero(mask[:, 20])
    assert 19 <= cols.size <= 21
    assert 22 <= rows.size <= 24
    assert not mask[0, 0] and not mask[40, 40]


def test_zone_containing_finds_the_zone_of_a_point(tmp_path):
    path = _write(
        tmp_path, {"type": "GeometryCollection", "geometries": [_square(0, 0, 10, 10), _square(20, 0, 30, 10)]}
    )
    zones = load_no_fly(path)
    grid = LocalGrid.projected()
    assert zone_containing(zones, grid, 25.0, 5.0) == 1
    assert zone_containing(zones, grid, 15.0, 5.0) is None


def test_points_and_lines_are_ignored_next_to_polygons(tmp_path):
    obj = {
        "type": "FeatureCollection",
        "features": [
            {"type": "Feature", "properties": {}, "geometry": {"type": "Point", "coordinates": [1, 1]}},
            {"type": "Feature", "properties": {}, "geometry": _square(0, 0, 1, 1)},
        ],
    }
    assert len(load_no_fly(_write(tmp_path, obj))) == 1


def test_geojson_without_polygons_is_a_data_error(tmp_path):
    obj = {
        "type": "FeatureCollection",
        "features": [
            {"type": "Feature", "properties": {}, "geometry": {"type": "LineString", "coordinates": [[0, 0], [1, 1]]}}
        ],
    }
    with pytest.raises(DataError, match="no Polygon or MultiPolygon"):
        load_no_fly(_write(tmp_path, obj))


def test_invalid_json_names_the_line(tmp_path):
    path = tmp_path / "bad.geojson"
    path.write_text('{"type": "FeatureCollection",\n "features": [ oops ]}')
    with pytest.raises(DataError, match="line 2"):
        load_no_fly(path)


def test_not_geojson_is_a_data_error(tmp_path):
    with pytest.raises(DataError, match="not a GeoJSON object"):
        load_no_fly(_write(tmp_path, {"hello": "world"}))


def test_missing_no_fly_file_names_the_path(tmp_path):
    with pytest.raises(DataError, match="not found: .*none.geojson"):
        load_no_fly(tmp_path / "none.geojson")


def test_a_no_fly_path_that_is_a_folder_says_so(tmp_path):
    with pytest.raises(DataError, match=r"no-fly file .*zones is a folder; name the GeoJSON file in it"):
        load_no_fly((tmp_path / "zones").mkdir() or tmp_path / "zones")


def test_a_self_intersecting_polygon_is_repaired(tmp_path):
    bowtie = {"type": "Polygon", "coordinates": [[[0, 0], [10, 10], [10, 0], [0, 10], [0, 0]]]}
    (zone,) = load_no_fly(_write(tmp_path, bowtie))
    assert zone.is_valid and zone.area == pytest.approx(50.0)
