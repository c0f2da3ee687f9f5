"""Start values for the iterative solvers, and the padded frame the kernels read.

Any start converges to the same fixed point; a good one saves sweeps.  ``"zero"`` is the plain
value-iteration start; ``"fail"`` starts every free cell at the fail value — pessimistic, so an
in-place sweep carries the goal's value outward as far as the sweep order allows, where an
optimistic start (zero, for a cost) is only worn down one leg per sweep; ``"shortest_path"``
starts from the deterministic shortest paths on expected costs (cost objectives only; see
:func:`~windpath.solvers.shortest_path.shortest_path_values`);
``"auto"`` picks ``"shortest_path"`` where it applies, else ``"zero"``.
"""

from __future__ import annotations

import numpy as np

from windpath.errors import InvalidParameterError
from windpath.mdp.grid import GridMDP
from windpath.solvers.shortest_path import shortest_path_values, supports_shortest_path

__all__ = ["START_CHOICES", "initial_values", "padded_start", "padded_values", "resolve_start", "start_values"]

START_CHOICES = ("auto", "zero", "fail", "shortest_path")


def initial_values(mdp: GridMDP, initial: np.ndarray | None = None) -> np.ndarray:
    """(rows, cols) start values with the terminal cells set to their fixed values."""
    values = np.zeros(mdp.shape) if initial is None else np.array(initial, dtype=np.float64)
    if values.shape != mdp.shape:
        raise InvalidParameterError(f"initial values must have shape {mdp.shape}, got {values.shape}")
    if not np.all(np.isfinite(values)):
        raise InvalidParameterError("initial values must be finite")
    values[mdp.blocked] = mdp.fail_value
    values[mdp.arrival] = mdp.goal_value
    return values


def padded_values(mdp: GridMDP, values: np.ndarray) -> np.ndarray:
    """``values`` framed by a one-cell border at the fail value (what lies off the grid)."""
    rows, cols = mdp.shape
    vpad = np.full((rows + 2, cols + 2), mdp.fail_value)
    vpad[1:-1, 1:-1] = values
    return vpad


def padded_start(mdp: GridMDP, initial: np.ndarray | None, start: str) -> np.ndarray:
    """``padded_values(mdp, start_values(mdp, initial, start))``, the frame a solver sweeps.

    The shortest-path start's sweeps already run on such a frame (fail value on the border), so
    it is taken as it is instead of copied: one (rows + 2, cols + 2) array less at the solver's
    start (128 MB on a 4096² grid).
    """
    resolved = resolve_start(mdp, initial, start)
    values = _resolved_values(mdp, initial, resolved)
    frame = values.base
    rows, cols = mdp.shape
    if (
        resolved == "shortest_path"  # values of our own making, never a caller's
        and isinstance(frame, np.ndarray)
        and frame.shape == (rows + 2, cols + 2)
        and np.shares_memory(frame[1:-1, 1:-1], values)
        and frame.dtype == np.float64
    ):
        return frame
    return padded_values(mdp, values)


def resolve_start(mdp: GridMDP, initial: np.ndarray | None, start: str) -> str:
    """The start that :func:`start_values` uses: "initial" (given), "zero", "fail" or "shortest_path"."""
    if start not in START_CHOICES:
        raise InvalidParameterError(f"start must be one of {', '.join(START_CHOICES)}; got {start!r}")
    if initial is not None:
        return "initial"
    if start == "auto":
        return "shortest_path" if supports_shortest_path(mdp) else "zero"
    return start


def start_values(mdp: GridMDP, initial: np.ndarray | None, start: str) -> np.ndarray:
    """The (rows, cols) values a solver starts from: ``initial`` if given, else by ``start``."""
    return _resolved_values(mdp, initial, resolve_start(mdp, initial, start))


def _resolved_values(mdp: GridMDP, initial: np.ndarray | None, resolved: str) -> np.ndarray:
    """The start values of a start :func:`resolve_start` has already named."""
    if resolved == "initial":
        return initial_values(mdp, initial)
    if resolved == "shortest_path":
        return shortest_path_values(mdp)
    if resolved == "fail":
        return initial_values(mdp, np.full(mdp.shape, mdp.fail_value))
    return initial_values(mdp)
