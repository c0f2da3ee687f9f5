"""Per-cell Gaussian wind on a regular metric grid.

The wind in each cell is a Gaussian over speed and direction: a mean vector (u east, v north,
m/s, pointing where the air goes) with a standard deviation of speed (m/s) and of direction
(degrees).  Cells are squares of side ``cell_size_m``; cell ``[row, col]`` has its centre at
``x = origin_x_m + col·cell_size_m`` (east), ``y = origin_y_m + row·cell_size_m`` (north).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from windpath.angles import bearing_deg
from windpath.errors import InvalidParameterError

__all__ = ["WindField", "one_value_everywhere"]


def one_value_everywhere(arr: np.ndarray) -> bool:
    """True for a non-empty 2-D broadcast view of one value: how a :class:`WindField` keeps a
    field that is the same in every cell (a mission's σ), holding no memory of the grid's size."""
    return arr.ndim == 2 and arr.size > 0 and not any(arr.strides)


def _as_grid(name: str, value, shape: tuple[int, int] | None) -> np.ndarray:
    """A read-only float64 (rows, cols) array of ``value``, checked finite.

    A copy, so that the caller's array can change without changing the field, except where no
    copy is needed: one value for every cell (a scalar, or a broadcast one) stays a read-only
    broadcast view that holds no memory (a mission's σ over a 4096² grid would be 128 MB), and
    a read-only array that owns its memory (another field's) is shared.
    """
    arr = np.asarray(value, dtype=np.float64)
    if shape is not None and arr.ndim == 0:
        arr = np.broadcast_to(arr, shape)
    if one_value_everywhere(arr):
        if not np.isfinite(arr.flat[0]):
            raise InvalidParameterError(f"{name} is not finite at cell [row, col] = [0, 0]")
        if shape is not None and arr.shape != shape:
            raise InvalidParameterError(f"{name} has shape {arr.shape} but the wind grid is {shape}")
        return np.broadcast_to(np.array(arr.flat[0]), arr.shape)  # read-only, on a value of its own
    if arr.ndim != 2:
        raise InvalidParameterError(f"{name} must be a 2-D (rows, cols) array, got shape {arr.shape}")
    if shape is not None and arr.shape != shape:
        raise InvalidParameterError(f"{name} has shape {arr.shape} but the wind grid is {shape}")
    if not np.all(np.isfinite(arr)):
        bad = np.argwhere(~np.isfinite(arr))[0]
        raise InvalidParameterError(f"{name} is not finite at cell [row, col] = {bad.tolist()}")
    if arr.flags.owndata and not arr.flags.writeable:
        return arr  # frozen where it was made (by another field): nobody can change it under us
    arr = arr.copy()
    arr.flags.writeable = False
    return arr


@dataclass(frozen=True)
class WindField:
    """Gaussian wind per grid cell.

    Attributes:
        u_mps, v_mps: (rows, cols) mean eastward / northward wind, m/s ("to" vector).
        sigma_speed_mps: (rows, cols) standard deviation of the wind speed, m/s, ≥ 0.
        sigma_direction_deg: (rows, cols) standard deviation of the wind direction, degrees, ≥ 0.
        cell_size_m: side of a square cell, metres.
        origin_x_m, origin_y_m: position of the centre of cell [0, 0] (the south-west cell).
    """

    u_mps: np.ndarray
    v_mps: np.ndarray
    sigma_speed_mps: np.ndarray = field(default=None)  # type: ignore[assignment]
    sigma_direction_deg: np.ndarray = field(default=None)  # type: ignore[assignment]
    cell_size_m: float = 1000.0
    origin_x_m: float = 0.0
    origin_y_m: float = 0.0

    def __post_init__(self) -> None:
        u = _as_grid("u_mps", self.u_mps, None)
        shape = u.shape
        if min(shape) < 2:
            raise InvalidParameterError(f"the wind grid must be at least 2 x 2 cells, got {shape}")
        v = _as_grid("v_mps", self.v_mps, shape)
        s_speed = _as_grid("sigma_speed_mps", 0.0 if self.sigma_speed_mps is None else self.sigma_speed_mps, shape)
        s_dir = _as_grid(
            "sigma_direction_deg", 0.0 if self.sigma_direction_deg is None else self.sigma_direction_deg, shape
        )
        if np.any(s_speed < 0):
            raise InvalidParameterError("sigma_speed_mps must be non-negative")
        if np.any(s_dir < 0):
            raise InvalidParameterError("sigma_direction_deg must be non-negative")
        if not (np.isfinite(self.cell_size_m) and self.cell_size_m > 0):
            raise InvalidParameterError(f"cell_size_m must be a positive number, got {self.cell_size_m}")
        if not (np.isfinite(self.origin_x_m) and np.isfinite(self.origin_y_m)):
            raise InvalidParameterError("the grid origin must be finite")
        object.__setattr__(self, "u_mps", u)
        object.__setattr__(self, "v_mps", v)
        object.__setattr__(self, "sigma_speed_mps", s_speed)
        object.__setattr__(self, "sigma_direction_deg", s_dir)
        object.__setattr__(self, "cell_size_m", float(self.cell_size_m))

    # ---- named constructors -------------------------------------------------------------
    @classmethod
    def from_speed_direction(
        cls,
        speed_mps,
        direction_deg,
        sigma_speed_mps=0.0,
        sigma_direction_deg=0.0,
        *,
        cell_size_m: float = 1000.0,
        origin_x_m: float = 0.0,
        origin_y_m: float = 0.0,
    ) -> "WindField":
        """Wind from speed (m/s, ≥ 0) and the compass bearing the air moves toward (degrees)."""
        speed = np.asarray(speed_mps, dtype=np.float64)
        if np.any(speed < 0):
            raise InvalidParameterError("wind speed must be non-negative")
        direction = np.radians(np.asarray(direction_deg, dtype=np.float64))
        return cls(
            speed * np.sin(direction),
            speed * np.cos(direction),
            np.broadcast_to(np.asarray(sigma_speed_mps, dtype=np.float64), speed.shape),
            np.broadcast_to(np.asarray(sigma_direction_deg, dtype=np.float64), speed.shape),
            cell_size_m=cell_size_m,
            origin_x_m=origin_x_m,
            origin_y_m=origin_y_m,
        )

    @classmethod
    def uniform(
        cls,
        shape: tuple[int, int],
        speed_mps: float,
        direction_deg: float,
        sigma_speed_mps: float = 0.0,
        sigma_direction_deg: float = 0.0,
        *,
        cell_size_m: float = 1000.0,
    ) -> "WindField":
        """The same wind in every cell of a ``shape`` = (rows, cols) grid."""
        if len(shape) != 2 or min(shape) < 2:
            raise InvalidParameterError(f"grid shape must be (rows, cols) with both ≥ 2, got {shape}")
        return cls.from_speed_direction(
            np.full(shape, float(speed_mps)),
            np.full(shape, float(direction_deg)),
            sigma_speed_mps,
            sigma_direction_deg,
            cell_size_m=cell_size_m,
        )

    def perturbed(self, zeta: float) -> "WindField":
        """The field shifted by ζ standard deviations: speed + ζσ_w, direction + ζσ_θ (Case 3).

        A speed pushed below zero is clipped to zero.  The σ arrays are kept unchanged.
        """
        if not np.isfinite(zeta):
            raise InvalidParameterError(f"zeta must be finite, got {zeta}")
        speed = np.maximum(self.speed_mps + zeta * self.sigma_speed_mps, 0.0)
        direction = self.direction_deg + zeta * self.sigma_direction_deg
        return WindField.from_speed_direction(
            speed,
            direction,
            self.sigma_speed_mps,
            self.sigma_direction_deg,
            cell_size_m=self.cell_size_m,
            origin_x_m=self.origin_x_m,
            origin_y_m=self.origin_y_m,
        )

    def with_sigma(self, sigma_speed_mps, sigma_direction_deg) -> "WindField":
        """The same mean wind with other standard deviations (scalars or (rows, cols))."""
        return WindField(
            self.u_mps,
            self.v_mps,
            np.broadcast_to(np.asarray(sigma_speed_mps, dtype=np.float64), self.shape),
            np.broadcast_to(np.asarray(sigma_direction_deg, dtype=np.float64), self.shape),
            cell_size_m=self.cell_size_m,
            origin_x_m=self.origin_x_m,
            origin_y_m=self.origin_y_m,
        )

    # ---- derived quantities ------------------------------------------------------------
    @property
    def shape(self) -> tuple[int, int]:
        return self.u_mps.shape  # type: ignore[return-value]

    @property
    def speed_mps(self) -> np.ndarray:
        """(rows, cols) mean wind speed, m/s."""
        return np.hypot(self.u_mps, self.v_mps)

    @property
    def direction_deg(self) -> np.ndarray:
        """(rows, cols) compass bearing the air moves toward, degrees in [0, 360)."""
        return bearing_deg(self.u_mps, self.v_mps)

    @property
    def max_speed_mps(self) -> float:
        return float(self.speed_mps.max())

    def cell_centres_m(self) -> tuple[np.ndarray, np.ndarray]:
        """(x, y) of every cell centre, metres, each of shape (rows, cols)."""
        rows, cols = self.shape
        x = self.origin_x_m + np.arange(cols) * self.cell_size_m
        y = self.origin_y_m + np.arange(rows) * self.cell_size_m
        return np.meshgrid(x, y)

    def cell_centre_m(self, cell) -> np.ndarray:
        """(x, y) in metres of the centre of cell ``(row, col)`` (or an (n, 2) array of cells)."""
        cell = np.asarray(cell, dtype=np.float64)
        return np.stack(
            [self.origin_x_m + cell[..., 1] * self.cell_size_m, self.origin_y_m + cell[..., 0] * self.cell_size_m],
            axis=-1,
        )

    def cell_of(self, x_m, y_m):
        """(row, col) integer arrays of the cells that contain the points (x_m, y_m)."""
        col = np.floor((np.asarray(x_m) - self.origin_x_m) / self.cell_size_m + 0.5).astype(np.int64)
        row = np.floor((np.asarray(y_m) - self.origin_y_m) / self.cell_size_m + 0.5).astype(np.int64)
        return row, col

    def contains(self, cell) -> bool:
        row, col = cell
        rows, cols = self.shape
        return 0 <= row < rows and 0 <= col < cols
