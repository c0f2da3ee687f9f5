"""Compiled kernels that resample a large planning mesh in one pass per output value.

The numpy forms in :mod:`windpath.inputs.geo` (:func:`~windpath.inputs.geo.bilinear_mesh`, and
the lattice interpolation of the east / north directions followed by the rotation into the local
frame) make a dozen full-size temporaries each; on a 4096² grid they took 1.9 s and 3.3 s.  These
kernels do the same operations in the same order per value, without fast-math, so their results
are the numpy forms' bit for bit (the tests compare them), and take a small fraction of the time.
The geo module calls them only for meshes of more than :data:`MESH_KERNEL_POINTS` points, so a
small plan never loads them.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

__all__ = ["MESH_KERNEL_POINTS", "bilinear_mesh_rows", "rotate_on_lattice"]

#: meshes of more points than this are resampled by these kernels.  Below it numpy is as fast
#: (a 256² mission's resampling: 0.044-0.05 s either way, warm); above it numpy's temporaries
#: cost more than loading the two kernels from the cache (1024²: 0.26-0.30 s in numpy, 0.09 s
#: compiled; numba's own set-up, which every plan pays anyway, then comes at the load instead)
MESH_KERNEL_POINTS = 1 << 18


@njit(parallel=True, cache=True)
def bilinear_mesh_rows(values, iy, ty, ix, tx, outside_y, outside_x, out):
    """``out`` (R, C) = values bilinear at the mesh of rows (iy, ty) x columns (ix, tx), as bilinear_mesh.

    ``iy``/``ix``: the node at or below each row / column; ``ty``/``tx``: the weights toward the
    next node; ``outside_y``/``outside_x``: rows / columns outside the axes, NaN there.
    """
    n_rows, n_cols = out.shape
    for r in prange(n_rows):
        i = iy[r]
        wy = ty[r]
        for c in range(n_cols):
            if outside_y[r] or outside_x[c]:
                out[r, c] = math.nan
                continue
            j = ix[c]
            wx = tx[c]
            below = values[i, j] * (1.0 - wx) + values[i, j + 1] * wx
            above = values[i + 1, j] * (1.0 - wx) + values[i + 1, j + 1] * wx
            out[r, c] = below * (1.0 - wy) + above * wy


@njit(parallel=True, cache=True)
def rotate_on_lattice(u, v, coarse, cy, wy, cx, wx, out_u, out_v):
    """East / north components (u, v) (R, C) turned into the local frame, keeping each speed.

    ``coarse`` (4, ny, nx): east_x, east_y, north_x, north_y at the lattice's nodes; row r lies
    between lattice rows cy[r] and cy[r] + 1 with weight wy[r] toward the second, column c
    likewise (cx, wx).  Per value, as geo's numpy form: the bilinear directions renormalised,
    then u·east + v·north, scaled back to the speed of (u, v) (where the result is not zero).
    """
    n_rows, n_cols = u.shape
    nx = coarse.shape[2]
    for r in prange(n_rows):
        k = cy[r]
        w = wy[r]
        rows = np.empty((4, nx))  # the lattice's directions along row r
        for a in range(4):
            for j in range(nx):
                rows[a, j] = coarse[a, k, j] * (1.0 - w) + coarse[a, k + 1, j] * w
        d = np.empty(4)
        for c in range(n_cols):
            j = cx[c]
            t = wx[c]
            for a in range(4):
                full = rows[a, j] * (1.0 - t)
                full += rows[a, j + 1] * t
                d[a] = full
            east = math.hypot(d[0], d[1])
            north = math.hypot(d[2], d[3])
            ex, ey, nx_, ny_ = d[0] / east, d[1] / east, d[2] / north, d[3] / north
            ul = u[r, c] * ex + v[r, c] * nx_
            vl = u[r, c] * ey + v[r, c] * ny_
            length = math.hypot(ul, vl)
            scale = math.hypot(u[r, c], v[r, c]) / length if length > 0 else 1.0
            out_u[r, c] = ul * scale
            out_v[r, c] = vl * scale
