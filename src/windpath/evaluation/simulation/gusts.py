"""The wind a simulated flight meets: each cell's Gaussian, correlated in time.

Every flight has its own realisation of every cell's wind: speed = mean + σ_speed·z_s (clipped at
0) and direction = mean + σ_direction·z_d, where z_s and z_d are independent standard
Ornstein–Uhlenbeck (first-order Gauss–Markov) processes with correlation time τ, one pair per
flight per cell, independent between cells.  Only the cell a flight is in is ever looked at, so a
process is advanced lazily, exactly, over the time since the flight last sampled it:

    z(t) = φ z(t₀) + sqrt(1 − φ²) n,   φ = exp(−(t − t₀)/τ),   n ~ N(0, 1),

and first drawn from its stationary law N(0, 1).  τ = ∞ freezes one draw per flight per cell;
τ → 0 makes every step's wind independent.  The wind is constant over a cell (no interpolation),
as in the planners and the evaluation.
"""

from __future__ import annotations

import numpy as np

from windpath.wind.field import WindField

__all__ = ["CellGusts", "gust_tables"]


def gust_tables(wind: WindField) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Per flat cell (rows·cols,): mean speed (m/s), mean direction (rad), σ speed (m/s), σ direction (rad)."""
    return (
        np.ascontiguousarray(wind.speed_mps.ravel(), dtype=np.float64),
        np.ascontiguousarray(np.radians(wind.direction_deg.ravel()), dtype=np.float64),
        np.ascontiguousarray(wind.sigma_speed_mps.ravel(), dtype=np.float64),
        np.ascontiguousarray(np.radians(wind.sigma_direction_deg.ravel()), dtype=np.float64),
    )


class CellGusts:
    """Lazily advanced per-flight, per-cell wind processes (mutable state of one batch of flights)."""

    def __init__(self, wind: WindField, n_flights: int, correlation_time_s: float, rng: np.random.Generator):
        self.n_cells = wind.u_mps.size
        self._speed, self._direction, self._sigma_speed, self._sigma_direction = gust_tables(wind)
        self._tau = float(correlation_time_s)
        self._rng = rng
        self._z_speed = np.zeros(n_flights * self.n_cells)
        self._z_direction = np.zeros(n_flights * self.n_cells)
        self._last_s = np.full(n_flights * self.n_cells, -np.inf)

    def sample(self, flight: np.ndarray, cell: np.ndarray, t_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(u, v) m/s for flights ``flight`` (batch-local index) in flat cells ``cell`` at times ``t_s``."""
        k = flight * self.n_cells + cell
        last = self._last_s[k]
        fresh = np.isneginf(last)
        with np.errstate(invalid="ignore"):
            phi = np.where(fresh, 0.0, np.exp(-(t_s - last) / self._tau))
        noise = self._rng.standard_normal((2, len(k)))
        keep, add = phi, np.sqrt(1.0 - phi * phi)
        zs = keep * self._z_speed[k] + add * noise[0]
        zd = keep * self._z_direction[k] + add * noise[1]
        self._z_speed[k], self._z_direction[k], self._last_s[k] = zs, zd, t_s
        speed = np.maximum(self._speed[cell] + self._sigma_speed[cell] * zs, 0.0)
        direction = self._direction[cell] + self._sigma_direction[cell] * zd
        return speed * np.sin(direction), speed * np.cos(direction)
