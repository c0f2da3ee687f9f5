"""The JAX backend: value iteration as one XLA program (runs on a GPU when jaxlib has CUDA).

The whole loop is a ``lax.while_loop`` on the device, so nothing crosses to the host between
sweeps.  Masses stay float32 (the bandwidth-bound part); values and sums are float64, as on the
CPU, so the answer matches the numba backend to rounding.  64-bit mode is switched on only inside
this backend's calls (a context manager), never globally.
"""

from __future__ import annotations

import contextlib
from functools import partial

import jax
import jax.numpy as jnp
import numpy as np

from windpath.angles import NEIGHBOUR_OFFSETS
from windpath.mdp.grid import GridMDP
from windpath.solvers.start import padded_values

__all__ = ["load_kernels", "value_iteration_loop", "device_name"]


def _x64():
    """A context in which JAX computes in float64 (the API moved between JAX versions)."""
    if hasattr(jax, "enable_x64"):
        return jax.enable_x64(True)
    from jax.experimental import enable_x64  # older JAX

    return enable_x64()


def device_name() -> str:
    """The device JAX computes on, e.g. 'cpu:0' or 'cuda:0'."""
    dev = jax.devices()[0]
    return f"{dev.platform}:{dev.id}"


def _sweep(transitions, rewards, vpad, discount, fixed, fail_value, floor):
    rows, _, n_nb, cols = transitions.shape
    expected = jnp.zeros(rewards.shape, dtype=jnp.float64)
    for k in range(n_nb):
        d_row, d_col = (int(x) for x in NEIGHBOUR_OFFSETS[k])
        shifted = jax.lax.dynamic_slice(vpad, (1 + d_row, 1 + d_col), (rows, cols))
        expected = expected + transitions[:, :, k, :].astype(jnp.float64) * shifted[:, None, :]
    q = rewards + discount * expected
    best = q.max(axis=1)
    policy = jnp.argmax(q, axis=1)
    none_available = ~jnp.isfinite(best)
    old = vpad[1:-1, 1:-1]
    new = jnp.where(fixed, old, jnp.where(none_available, fail_value, jnp.maximum(best, floor)))
    policy = jnp.where(fixed | none_available, -1, policy)
    return vpad.at[1:-1, 1:-1].set(new), policy, jnp.max(jnp.abs(new - old))


@partial(jax.jit, static_argnames=("max_iter",))
def _loop(transitions, rewards, vpad, discount, fixed, fail_value, floor, tolerance, max_iter):
    def cond(state):
        _, residual, it = state
        return (it < max_iter) & (residual > tolerance)

    def body(state):
        v, _, it = state
        v_new, _, residual = _sweep(transitions, rewards, v, discount, fixed, fail_value, floor)
        return v_new, residual, it + 1

    vpad, residual, iterations = jax.lax.while_loop(cond, body, (vpad, jnp.inf, 0))
    _, policy, _ = _sweep(transitions, rewards, vpad, discount, fixed, fail_value, floor)
    return vpad, policy, iterations, residual


def load_kernels(rewards_dtype=None) -> None:
    """Nothing to prepare: this backend compiles on its first call."""


def value_iteration_loop(
    mdp: GridMDP, values: np.ndarray, tolerance: float, max_iter: int
) -> tuple[np.ndarray, np.ndarray, int, float]:
    """Jacobi sweeps on the JAX device until max |ΔV| ≤ tolerance or ``max_iter``."""
    with _x64() if not _x64_enabled() else contextlib.nullcontext():
        vpad, policy, iterations, residual = _loop(
            jnp.asarray(mdp.transitions),
            jnp.asarray(mdp.rewards, dtype=jnp.float64),
            jnp.asarray(padded_values(mdp, values), dtype=jnp.float64),
            float(mdp.discount),
            jnp.asarray(mdp.terminal_mask()),
            float(mdp.fail_value),
            float(mdp.value_floor),
            float(tolerance),
            int(max_iter),
        )
        vpad = np.asarray(vpad)
        return vpad[1:-1, 1:-1].copy(), np.asarray(policy, dtype=np.int64), int(iterations), float(residual)


def _x64_enabled() -> bool:
    return bool(jax.config.read("jax_enable_x64"))
