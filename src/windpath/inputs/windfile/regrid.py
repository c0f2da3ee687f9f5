"""A curvilinear grid (2-D latitude / longitude, no usable projection) onto a regular one.

The file's points are put in a KD-tree (scipy's cKDTree, on unit-sphere coordinates so that
distances are chords whatever the latitude or longitude convention) and each node of a regular
latitude / longitude grid takes the value of its nearest point.  Nearest rather than an
average, so a missing value (land in an ocean model) stays missing and keeps its outline; a
node farther than one and a half of the file's spacings from every point is missing too (outside
the domain).  The regular grid's spacing is the file's median point spacing, so the planner's
bilinear resampling that follows sees about the file's own resolution.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from windpath.errors import DataError

__all__ = ["LatLonTarget", "grid_angle_rad", "nearest_onto", "regular_target"]

EARTH_RADIUS_M = 6_371_000.0


def _xyz(lat_deg, lon_deg) -> np.ndarray:
    lat, lon = np.radians(lat_deg), np.radians(lon_deg)
    return np.stack([np.cos(lat) * np.cos(lon), np.cos(lat) * np.sin(lon), np.sin(lat)], axis=-1)


@dataclass(frozen=True)
class LatLonTarget:
    """A regular grid and, for each node, the index of its nearest file point (-1: none).

    Attributes:
        lat, lon: (ny,), (nx,) increasing node coordinates, degrees (lon continuous).
        source_index: (ny, nx) flat index into the file's (eta, xi) points, -1 beyond reach.
        spacing_m: the file's median point spacing, metres.
    """

    lat: np.ndarray
    lon: np.ndarray
    source_index: np.ndarray
    spacing_m: float


def regular_target(lat2d: np.ndarray, lon2d: np.ndarray, region=None) -> LatLonTarget:
    """The regular grid covering a curvilinear grid's points (or ``region`` = (lon_min, lon_max,
    lat_min, lat_max) of them) at the file's median spacing, and each node's nearest point."""
    from scipy.spatial import cKDTree

    lat2d = np.asarray(lat2d, dtype=np.float64)
    lon2d = np.asarray(lon2d, dtype=np.float64)
    ok = np.isfinite(lat2d) & np.isfinite(lon2d)
    if ok.sum() < 4:
        raise DataError("the curvilinear grid's latitude/longitude hold fewer than 4 finite points")
    # one continuous longitude range around the grid's median (a grid across 180° stays whole)
    ref = float(np.nanmedian(lon2d[ok]))
    lon_c = ref + np.mod(lon2d - ref + 180.0, 360.0) - 180.0
    points = _xyz(lat2d[ok], lon_c[ok])
    tree = cKDTree(points)
    # median spacing: distance from each point to its nearest neighbour (a sample, for speed)
    sample = points[:: max(1, points.shape[0] // 4000)]
    dist, _ = tree.query(sample, k=2)
    spacing_m = float(np.median(dist[:, 1])) * EARTH_RADIUS_M
    if not spacing_m > 0:
        raise DataError("the curvilinear grid's points coincide: its latitude/longitude give no spacing")
    lat_lo, lat_hi = float(lat2d[ok].min()), float(lat2d[ok].max())
    lon_lo, lon_hi = float(lon_c[ok].min()), float(lon_c[ok].max())
    if region is not None:
        r_lon0, r_lon1, r_lat0, r_lat1 = (float(v) for v in region)
        turns = np.round(((lon_lo + lon_hi) - (r_lon0 + r_lon1)) / 720.0)
        r_lon0, r_lon1 = r_lon0 + 360.0 * turns, r_lon1 + 360.0 * turns
        lat_lo, lat_hi = max(lat_lo, r_lat0), min(lat_hi, r_lat1)
        lon_lo, lon_hi = max(lon_lo, r_lon0), min(lon_hi, r_lon1)
        if lat_lo >= lat_hi or lon_lo >= lon_hi:
            raise DataError(f"the region {tuple(region)} does not overlap the curvilinear grid")
    dlat = np.degrees(spacing_m / EARTH_RADIUS_M)
    mid = np.radians(0.5 * (lat_lo + lat_hi))
    dlon = dlat / max(np.cos(mid), 0.05)
    ny = int(np.floor((lat_hi - lat_lo) / dlat)) + 2
    nx = int(np.floor((lon_hi - lon_lo) / dlon)) + 2
    if ny * nx > 64_000_000:
        raise DataError(f"resampling the curvilinear grid would need {ny} x {nx} nodes; select a region")
    lat = lat_lo + dlat * np.arange(ny)
    lon = lon_lo + dlon * np.arange(nx)
    la, lo = np.meshgrid(lat, lon, indexing="ij")
    dist, nearest = tree.query(_xyz(la, lo).reshape(-1, 3), distance_upper_bound=1.5 * spacing_m / EARTH_RADIUS_M)
    flat_ok = np.flatnonzero(ok.reshape(-1))
    index = np.full(nearest.shape, -1, dtype=np.int64)
    found = np.isfinite(dist)
    index[found] = flat_ok[nearest[found]]
    return LatLonTarget(lat=lat, lon=lon, source_index=index.reshape(ny, nx), spacing_m=spacing_m)


def nearest_onto(values: np.ndarray, target: LatLonTarget) -> np.ndarray:
    """(ny, nx) values of a (eta, xi) field at the target's nodes: NaN where none is in reach."""
    flat = np.asarray(values, dtype=np.float64).reshape(-1)
    out = np.full(target.source_index.shape, np.nan)
    hit = target.source_index >= 0
    out[hit] = flat[target.source_index[hit]]
    return out


def grid_angle_rad(lat2d: np.ndarray, lon2d: np.ndarray) -> np.ndarray:
    """(eta, xi) angle from true east to the grid's xi axis, radians counter-clockwise (ROMS
    ``angle``), from the 2-D latitude / longitude by centred differences along xi."""
    lat = np.radians(np.asarray(lat2d, dtype=np.float64))
    lon = np.unwrap(np.asarray(lon2d, dtype=np.float64), period=360.0, axis=1)
    dlon = np.radians(np.gradient(lon, axis=1)) * np.cos(lat)
    dlat = np.gradient(lat, axis=1)
    return np.arctan2(dlat, dlon)
