"""3-DOF kinematics of the paper (Eq. 1–3) and its closed form for a constant turn (Eq. 7–8).

    ẋ = V sin ψ + W_x,   ẏ = V cos ψ + W_y,   ψ̇ = (V / R_min) · U,   |U| ≤ 1

(ψ a compass bearing, x east, y north).  The simulator holds the turn command U and the wind
constant over each time step (a zero-order hold, as a digital autopilot does) and integrates the
step *exactly* with the closed form, so the only discretisation error is the hold itself.
"""

from __future__ import annotations

import numpy as np

__all__ = ["constant_turn_closed_form", "step_kinematics", "turn_command"]


def constant_turn_closed_form(
    x0_m, y0_m, psi0_rad, turn_cmd, airspeed_mps, min_turn_radius_m, wind_u_mps, wind_v_mps, t_s
):
    """Position and heading after ``t_s`` seconds at constant U ≠ 0 in constant wind (Eq. 7–8).

    x = x0 − (R/U)(cos ψ(t) − cos ψ0) + W_x t,  y = y0 + (R/U)(sin ψ(t) − sin ψ0) + W_y t,
    ψ(t) = ψ0 + (V/R) U t.  (Eq. 7–8 with their integration constants written out.)
    """
    psi = psi0_rad + airspeed_mps / min_turn_radius_m * turn_cmd * t_s
    r_over_u = min_turn_radius_m / turn_cmd
    x = x0_m - r_over_u * (np.cos(psi) - np.cos(psi0_rad)) + wind_u_mps * t_s
    y = y0_m + r_over_u * (np.sin(psi) - np.sin(psi0_rad)) + wind_v_mps * t_s
    return x, y, psi


def step_kinematics(x_m, y_m, psi_rad, airspeed_mps, turn_cmd, wind_u_mps, wind_v_mps, dt_s, min_turn_radius_m):
    """One exact step of Eq. 1–3 with U and W held constant; arrays of shape (n,) or scalars.

    Written with the chord form  Δx = V·Δt·sinc(ωΔt/2)·sin(ψ + ωΔt/2)  (and cos for y), which
    is Eq. 7–8 over one step and stays exact as U → 0 (straight flight).
    """
    omega = airspeed_mps / min_turn_radius_m * turn_cmd
    half = 0.5 * omega * dt_s
    chord = airspeed_mps * dt_s * np.sinc(half / np.pi)  # numpy's sinc is sin(πx)/(πx)
    mid = psi_rad + half
    x = x_m + chord * np.sin(mid) + wind_u_mps * dt_s
    y = y_m + chord * np.cos(mid) + wind_v_mps * dt_s
    psi = (psi_rad + omega * dt_s) % (2 * np.pi)
    return x, y, psi


def turn_command(psi_rad, psi_cmd_rad, airspeed_mps, min_turn_radius_m, dt_s):
    """U in [−1, 1] that turns ψ to ψ_cmd within one step where the turn-rate limit allows.

    The shorter way round is taken; with the step integrated exactly this is a dead-beat heading
    loop, stable for any step.
    """
    error = (np.asarray(psi_cmd_rad) - psi_rad + np.pi) % (2 * np.pi) - np.pi
    return np.clip(error * min_turn_radius_m / (airspeed_mps * dt_s), -1.0, 1.0)
