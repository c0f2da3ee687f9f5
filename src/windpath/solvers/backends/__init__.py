"""Array backends that run value iteration's Jacobi sweeps.

Every backend offers ``value_iteration_loop(mdp, values, tolerance, max_iter) ->
(values, policy, iterations, residual)`` on the same stencil arrays and returns the same answer
within floating-point tolerance:

* ``"numba"`` (default) — the fused, multi-threaded CPU kernel of :mod:`windpath.solvers.kernels`;
* ``"numpy"`` — plain array expressions, one Q array per sweep: a readable reference;
* ``"jax"`` — the same sweep through JAX, compiled by XLA for the GPU (or CPU) JAX finds.  It needs
  the optional extra ``pip install windpath[jax]`` (and a CUDA build of jaxlib for a GPU).
"""

from __future__ import annotations

import importlib
from types import ModuleType

from windpath.errors import InvalidParameterError

__all__ = ["BACKENDS", "get_backend", "jax_available"]

BACKENDS = ("numba", "numpy", "jax")


def jax_available() -> bool:
    """True when JAX can be imported."""
    try:
        importlib.import_module("jax")
    except ImportError:
        return False
    return True


def get_backend(name: str) -> ModuleType:
    """The module implementing backend ``name``; a clear error when unknown or not installed."""
    if name not in BACKENDS:
        raise InvalidParameterError(f"backend must be one of {', '.join(BACKENDS)}; got {name!r}")
    if name == "jax" and not jax_available():
        raise InvalidParameterError(
            "backend 'jax' needs JAX: install it with `pip install windpath[jax]` "
            "(or choose backend='numba')"
        )
    return importlib.import_module(f"windpath.solvers.backends.{name}_backend")
