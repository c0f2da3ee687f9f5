"""Whether this process may fork children that write files, and how a child's exception comes back.

Forking needs :func:`os.fork` and a process whose other threads (numba's pool, a progress bar)
hold nothing the child uses: so only on Linux (macOS system libraries are not safe to use in a
forked child) and not once JAX is loaded; elsewhere, or with ``WINDPATH_NO_FORK=1``, writers run
in order in the process itself.
"""

from __future__ import annotations

import os
import pickle
import sys
import traceback

from windpath.errors import OutputError

__all__ = ["NO_FORK_VARIABLE", "FORK_UNSAFE_MODULES", "can_fork", "send_exception", "write_all"]

#: set to a non-empty value other than "0" to run every writer in this process
NO_FORK_VARIABLE = "WINDPATH_NO_FORK"
#: libraries whose threads make a forked child unsafe (JAX's runtime warns of deadlocks): once one
#: is loaded (``--backend jax``), the writers run here
FORK_UNSAFE_MODULES = ("jax",)


def can_fork() -> bool:
    """Whether writers may run in forked children here: Linux, ``os.fork`` present, not switched
    off, no library of :data:`FORK_UNSAFE_MODULES` loaded."""
    off = os.environ.get(NO_FORK_VARIABLE, "").strip() not in ("", "0")
    unsafe = any(name in sys.modules for name in FORK_UNSAFE_MODULES)
    return sys.platform.startswith("linux") and hasattr(os, "fork") and not off and not unsafe


def send_exception(fd: int, err: BaseException) -> None:
    """Write ``err`` and its traceback text, pickled, to the pipe ``fd`` (a child's last words)."""
    text = "".join(traceback.format_exception(err))
    try:
        data = pickle.dumps((err, text))
    except Exception:  # noqa: BLE001 - an exception that does not pickle goes back as its text
        data = pickle.dumps((OutputError(f"{type(err).__name__}: {err}"), text))
    write_all(fd, [data])


def write_all(fd: int, parts) -> None:
    """Write each of ``parts`` (bytes-like) to the pipe ``fd`` whole, however little each write takes."""
    for part in parts:
        view = memoryview(part).cast("B")
        while view:
            view = view[os.write(fd, view):]
