"""Obstacles on the maps: the outline of map.html and the blocks of map.png cover exactly the
blocked cells."""

from __future__ import annotations

import numpy as np
import shapely
from shapely.ops import unary_union

from windpath.outputs.figures.maps import MapLayers, _blocked_outline_m, _blocks_any, _cell_corners_m
from windpath.wind.field import WindField


def _wind(rows, cols, h=250.0):
    return WindField(np.ones((rows, cols)), np.zeros((rows, cols)), cell_size_m=h, origin_x_m=-300.0, origin_y_m=1200.0)


def test_the_html_obstacle_outline_covers_exactly_the_blocked_cells(rng):
    wind = _wind(23, 31)
    blocked = rng.random(wind.shape) < 0.35
    blocked[5:15, 8:20] = True  # a solid region, with open cells around it
    blocked[9:11, 12:14] = False  # and a hole in it
    layers = MapLayers(wind=wind, path_m=np.zeros((1, 2)), waypoints_m=np.zeros((1, 2)), blocked=blocked)
    outline = unary_union(_blocked_outline_m(layers))
    h = wind.cell_size_m
    assert abs(outline.area - blocked.sum() * h * h) < 1e-6 * h * h
    centres = wind.cell_centre_m(np.argwhere(np.ones(wind.shape, bool)))
    inside = shapely.contains_xy(outline, centres[:, 0], centres[:, 1]).reshape(wind.shape)
    np.testing.assert_array_equal(inside, blocked)


def test_png_obstacle_blocks_hold_any_blocked_cell_and_their_corners_bound_the_grid(rng):
    wind = _wind(10, 7)
    blocked = rng.random(wind.shape) < 0.1
    for step in (1, 3, 4, 10):
        shown = _blocks_any(blocked, step)
        expected = np.array(
            [[blocked[r : r + step, c : c + step].any() for c in range(0, 7, step)] for r in range(0, 10, step)]
        )
        np.testing.assert_array_equal(shown, expected)
        cx, cy = _cell_corners_m(wind, step)
        assert cx.shape == cy.shape == (shown.shape[0] + 1, shown.shape[1] + 1)
        full_x, full_y = _cell_corners_m(wind)
        assert (cx.min(), cx.max(), cy.min(), cy.max()) == (full_x.min(), full_x.max(), full_y.min(), full_y.max())
