"""How many threads the parallel numba kernels get: the cores that are free now, not all of them.

A parallel sweep splits its rows evenly over its threads and waits for the slowest.  When another
process keeps one of the cores busy, the thread that shares that core runs at a fraction of the
speed and the whole sweep waits for it: on a 2-core machine with one core taken, a two-thread
Jacobi sweep was measured at 2.4× the time of the one-thread sweep.  So the thread count is the
cores this process may run on (``os.sched_getaffinity``) less the threads of *other* processes
that are runnable right now (``procs_running`` in ``/proc/stat`` minus this process's own running
threads, the median of a few samples), never more than numba's pool and never below one.  Where
``/proc`` is not readable the 1-minute load average stands in for the runnable count.  A count
is reused for :data:`REUSE_S` seconds, so a loop of small solves does not sample each time, and a
grid too small for the parallel sweep (:data:`~windpath.solvers.kernels.PARALLEL_MIN_CELLS`) gets
one thread without sampling.

The in-place sweeps run their two fixed row blocks side by side when two threads are given, one
after the other on one; no answer depends on this number.
"""

from __future__ import annotations

import contextlib
import os
import statistics
import time
from collections.abc import Iterator

import numba

from windpath.errors import InvalidParameterError
from windpath.solvers.kernels import PARALLEL_MIN_CELLS

__all__ = ["available_cores", "busy_cores", "choose_threads", "check_threads", "numba_threads"]

#: samples of the runnable count, and the pause between them (s): a median over a few
#: milliseconds ignores a short burst (e.g. a thread pool still spinning after its last task)
_SAMPLES = 5
_SAMPLE_PAUSE_S = 0.001
#: seconds a measured thread count is reused
REUSE_S = 1.0
_last: list[tuple[float, int]] = []  # (time.monotonic(), threads) of the last measurement


def available_cores() -> int:
    """CPUs this process may run on (its affinity mask; ``os.cpu_count()`` where there is none)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


def _procs_running() -> int | None:
    """Runnable threads system-wide (this one included), from /proc/stat; None if unreadable."""
    try:
        with open("/proc/stat") as fh:
            for line in fh:
                if line.startswith("procs_running"):
                    return int(line.split()[1])
    except (OSError, ValueError):
        return None
    return None


def _own_running_threads() -> int:
    """Threads of this process in state R (running or runnable), this one included."""
    count = 0
    try:
        tasks = os.listdir("/proc/self/task")
    except OSError:
        return 1
    for tid in tasks:
        try:
            with open(f"/proc/self/task/{tid}/stat") as fh:
                # the state follows the command name, which is in parentheses and may hold spaces
                state = fh.read().rpartition(")")[2].split()[0]
        except (OSError, IndexError):
            continue
        count += state == "R"
    return max(count, 1)


def busy_cores() -> float:
    """How many cores other processes are keeping busy now (≥ 0)."""
    samples = []
    for i in range(_SAMPLES):
        running = _procs_running()
        if running is None:
            break
        samples.append(max(running - _own_running_threads(), 0))
        if i + 1 < _SAMPLES:
            time.sleep(_SAMPLE_PAUSE_S)
    if samples:
        return float(statistics.median(samples))
    try:
        return max(os.getloadavg()[0], 0.0)
    except (AttributeError, OSError):
        return 0.0


def choose_threads(cells: int | None = None) -> int:
    """Threads for the parallel kernels: free cores now, within 1 .. numba's pool size.

    ``cells``: the grid's size, if known; below the parallel sweep's threshold the answer is 1.
    """
    if cells is not None and cells < PARALLEL_MIN_CELLS:
        return 1
    now = time.monotonic()
    if _last and now - _last[0][0] < REUSE_S:
        return _last[0][1]
    free = available_cores() - int(round(busy_cores()))
    threads = max(1, min(free, numba.config.NUMBA_NUM_THREADS))
    _last[:] = [(time.monotonic(), threads)]
    return threads


def check_threads(threads: int | None, cells: int | None = None) -> int:
    """``threads`` validated (None: :func:`choose_threads` for a grid of ``cells``); at most numba's pool."""
    if threads is None:
        return choose_threads(cells)
    if isinstance(threads, bool) or int(threads) != threads or threads < 1:
        raise InvalidParameterError(f"threads must be a positive integer, got {threads!r}")
    limit = numba.config.NUMBA_NUM_THREADS
    if threads > limit:
        raise InvalidParameterError(
            f"threads = {threads} exceeds numba's thread pool of {limit} (set NUMBA_NUM_THREADS to raise it)"
        )
    return int(threads)


@contextlib.contextmanager
def numba_threads(threads: int) -> Iterator[int]:
    """Run the block with numba's parallel kernels on ``threads`` threads, then restore the count."""
    before = numba.get_num_threads()
    numba.set_num_threads(threads)
    try:
        yield threads
    finally:
        numba.set_num_threads(before)
