"""How fast the machine runs while a benchmark runs: one number to print beside its table.

This project's 2-core machine is shared: the same command took 2.3 s in one hour and 3.8 s in
another.  The seconds that pure Python takes for ``sum(range(10**8))`` (1.6 s to 3.5 s there)
say which kind of hour a table comes from; only tables of the same hour compare.
"""

from __future__ import annotations

import time

__all__ = ["speed_index_s", "speed_note"]


def speed_index_s() -> float:
    """Seconds that ``sum(range(10**8))`` takes in this process now (lower is faster)."""
    start = time.perf_counter()
    sum(range(10**8))
    return time.perf_counter() - start


def speed_note(before_s: float, after_s: float) -> str:
    """The line printed under a table: the speed index before and after it was measured."""
    return f"Machine speed: `sum(range(10**8))` took {before_s:.2f} s before these runs and {after_s:.2f} s after."
