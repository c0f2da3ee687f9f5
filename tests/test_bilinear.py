"""Bilinear resampling of a file's fields, against scipy's interpolator."""

from __future__ import annotations

import numpy as np
from scipy.interpolate import RegularGridInterpolator

from windpath.inputs.geo import bilinear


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
