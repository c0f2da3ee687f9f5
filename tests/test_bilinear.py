"""Bilinear resampling of a file's fields, against scipy's interpolator."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.interpolate import RegularGridInterpolator

from windpath.inputs.geo import bilinear, bilinear_mesh


def test_bilinear_matches_scipys_regular_grid_interpolator_with_nans_and_edges():
    rng = np.random.default_rng(7)
    for trial in range(50):
        ny, nx = (int(n) for n in rng.integers(2, 8, 2))
        y = np.cumsum(rng.uniform(0.1, 2.0, ny))
        x = np.cumsum(rng.uniform(0.1, 2.0, nx)) - 3.0
        values = rng.normal(size=(ny, nx))
        if trial % 2:
            values[rng.integers(ny), rng.integers(nx)] = np.nan  # NaN reaches every cell it touches
        yy, xx = np.meshgrid(y, x, indexing="ij")  # the nodes themselves, including the far edges
        py = np.concatenate([rng.uniform(y[0] - 1.0, y[-1] + 1.0, 60), yy.ravel(), [np.nan]])
        px = np.concatenate([rng.uniform(x[0] - 1.0, x[-1] + 1.0, 60), xx.ravel(), [0.0]])
        expected = RegularGridInterpolator((y, x), values, bounds_error=False, fill_value=np.nan)(np.stack([py, px], -1))
        got = bilinear(y, x, [values, 2.0 * values], py, px)
        np.testing.assert_allclose(got[0], expected, rtol=0, atol=1e-12, equal_nan=True)
        np.testing.assert_allclose(got[1], 2.0 * expected, rtol=0, atol=1e-12, equal_nan=True)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_bilinear_on_a_mesh_of_axes_equals_bilinear_at_every_point_bit_for_bit(seed):
    rng = np.random.default_rng(seed)
    y_axis = np.cumsum(rng.uniform(0.5, 2.0, 23))
    x_axis = np.cumsum(rng.uniform(0.5, 2.0, 31))
    values = rng.normal(size=(23, 31))
    values[rng.random(values.shape) < 0.05] = np.nan  # missing data spreads to the four cells around
    # points inside, on both edges and outside the axes
    py = np.concatenate([rng.uniform(y_axis[0] - 1, y_axis[-1] + 1, 40), y_axis[[0, -1]]])
    px = np.concatenate([rng.uniform(x_axis[0] - 1, x_axis[-1] + 1, 50), x_axis[[0, -1]]])
    (got,) = bilinear_mesh(y_axis, x_axis, [values], py, px)
    mx, my = np.meshgrid(px, py)
    (want,) = bilinear(y_axis, x_axis, [values], my, mx)
    assert got.shape == (py.size, px.size)
    np.testing.assert_array_equal(got, want)  # NaNs in the same places, every other value equal
    assert np.isnan(got).any() and np.isfinite(got).any()


def test_the_compiled_mesh_kernel_gives_the_numpy_mesh_values_bit_for_bit(monkeypatch):
    import windpath.inputs.geo as geo

    rng = np.random.default_rng(3)
    y_axis, x_axis = np.cumsum(rng.uniform(0.5, 2.0, 40)), np.cumsum(rng.uniform(0.5, 2.0, 45))
    values = rng.normal(size=(40, 45))
    values[rng.random(values.shape) < 0.05] = np.nan
    py = rng.uniform(y_axis[0] - 1, y_axis[-1] + 1, 300)
    px = rng.uniform(x_axis[0] - 1, x_axis[-1] + 1, 310)
    (numpy_values,) = bilinear_mesh(y_axis, x_axis, [values], py, px)
    monkeypatch.setattr(geo, "MESH_KERNEL_POINTS", 0)  # as for a mesh of millions of points
    (kernel_values,) = bilinear_mesh(y_axis, x_axis, [values], py, px)
    np.testing.assert_array_equal(kernel_values, numpy_values)
