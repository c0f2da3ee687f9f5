"""Write a run's files, the slow figures in forked child processes beside the rest.

After the plan, most of what ``windpath plan`` spends is drawing ``map.png`` and ``map.html``:
importing matplotlib and folium and rendering (0.9 s of a 2 s plan of a 121² file).  Each of
these writers is independent of the others and only reads the plan, so :func:`write_files` forks
a child for each (at most one per core at a time): the child shares the plan's memory copy-on-
write (nothing is pickled), writes its file into the stage and leaves with :func:`os._exit`
(no ``atexit`` handler of this process runs twice), while this process writes the small files;
every child is awaited before the stage is published.

A child's exception comes back pickled and is raised here (with the child's traceback as a
note), so a failure reads as if the writer had run in this process.  A child killed by a signal
is an :class:`~windpath.errors.OutputError`, or :class:`~windpath.outputs.outdir.Interrupted`
for SIGINT / SIGTERM / SIGHUP (Ctrl-C reaches the whole process group).  On any exit before all
children finished, those left are killed and reaped.

Forking needs :func:`os.fork` and a process whose other threads (numba's pool, a progress bar)
hold nothing the child uses: so only on Linux (macOS system libraries are not safe to use in a
forked child) and not once JAX is loaded; elsewhere, or with ``WINDPATH_NO_FORK=1``, the writers
run in order here.  The
files are the same bytes either way (a test checks).
"""

from __future__ import annotations

import os
import pickle
import signal
import sys
import traceback
from collections.abc import Callable, Collection, Mapping, Sequence
from pathlib import Path

from windpath.errors import OutputError
from windpath.outputs.outdir import SIGNALS, Interrupted
from windpath.progress import StageHandle
from windpath.solvers.threads import available_cores

__all__ = ["can_fork", "write_files"]

#: set to a non-empty value other than "0" to run every writer in this process
NO_FORK_VARIABLE = "WINDPATH_NO_FORK"
#: libraries whose threads make a forked child unsafe (JAX's runtime warns of deadlocks): once one
#: is loaded (``--backend jax``), the writers run here
FORK_UNSAFE_MODULES = ("jax",)


def can_fork() -> bool:
    """Whether :func:`write_files` may fork here: Linux, ``os.fork`` present, not switched off,
    no library of :data:`FORK_UNSAFE_MODULES` loaded."""
    off = os.environ.get(NO_FORK_VARIABLE, "").strip() not in ("", "0")
    unsafe = any(name in sys.modules for name in FORK_UNSAFE_MODULES)
    return sys.platform.startswith("linux") and hasattr(os, "fork") and not off and not unsafe


def write_files(
    writers: Mapping[str, Callable[[Path], object]],
    folder: Path,
    names: Sequence[str],
    *,
    forked: Collection[str] = (),
    bar: StageHandle | None = None,
) -> None:
    """Call ``writers[name](folder / name)`` for each of ``names``; those in ``forked`` in child
    processes (where :func:`can_fork`), started first.  ``advance()`` after each file.

    Raises what a writer raised, :class:`OutputError` if a child died, :class:`Interrupted` if
    a signal stopped it.
    """
    def advance() -> None:
        if bar is not None:
            bar.advance()

    folder = Path(folder)
    queue = [name for name in names if name in forked] if can_fork() else []
    here = [name for name in names if name not in queue]
    running: dict[int, tuple[str, int]] = {}  # pid -> (file name, read end of its result pipe)
    slots = available_cores()
    try:
        while queue and len(running) < slots:
            name = queue.pop(0)
            running.update([_start(writers[name], folder / name, name)])
        for name in here:
            writers[name](folder / name)
            advance()
        while running:
            pid = next(iter(running))
            _finish(pid, *running.pop(pid))  # popped first: a reaped pid is never killed below
            advance()
            if queue:
                name = queue.pop(0)
                running.update([_start(writers[name], folder / name, name)])
    finally:
        for pid, (_, fd) in running.items():  # left by an exception or a signal: stop them
            try:
                os.kill(pid, signal.SIGKILL)
                os.waitpid(pid, 0)
            except OSError:
                pass
            os.close(fd)


def _start(writer: Callable[[Path], object], path: Path, name: str) -> tuple[int, tuple[str, int]]:
    read_fd, write_fd = os.pipe()
    try:
        pid = os.fork()
    except OSError as err:
        os.close(read_fd)
        os.close(write_fd)
        raise OutputError(f"cannot start a process to write {name}: {err.strerror or err}") from None
    if pid == 0:  # the child: write, report, leave without running this process's clean-ups
        status = 1
        try:
            os.close(read_fd)
            for sig in SIGNALS:  # die of a signal at once (ignored ones stay ignored, as nohup wants)
                if signal.getsignal(sig) is not signal.SIG_IGN:
                    signal.signal(sig, signal.SIG_DFL)
            writer(path)
            status = 0
        except BaseException as err:  # noqa: BLE001 - everything goes back to the parent
            _send(write_fd, err)
        finally:
            os._exit(status)
    os.close(write_fd)
    return pid, (name, read_fd)


def _send(fd: int, err: BaseException) -> None:
    text = "".join(traceback.format_exception(err))
    try:
        data = pickle.dumps((err, text))
    except Exception:  # noqa: BLE001 - an exception that does not pickle goes back as its text
        data = pickle.dumps((OutputError(f"{type(err).__name__}: {err}"), text))
    view = memoryview(data)
    while view:
        view = view[os.write(fd, view):]


def _finish(pid: int, name: str, fd: int) -> None:
    """Wait for the child ``pid`` writing ``name``; raise what it raised."""
    chunks = []
    try:
        while chunk := os.read(fd, 1 << 16):
            chunks.append(chunk)
    finally:
        os.close(fd)
    _, status = os.waitpid(pid, 0)
    if os.WIFSIGNALED(status):
        signum = os.WTERMSIG(status)
        if signum in SIGNALS:
            raise Interrupted(signum)
        raise OutputError(f"the process writing {name} was killed by {signal.Signals(signum).name}")
    if os.waitstatus_to_exitcode(status) == 0:
        return
    if not chunks:
        raise OutputError(f"the process writing {name} stopped with exit status {os.waitstatus_to_exitcode(status)}")
    err, text = pickle.loads(b"".join(chunks))
    err.add_note(f"raised in the child process writing {name}:\n{text}")
    raise err
