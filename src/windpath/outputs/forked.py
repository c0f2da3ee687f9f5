"""Write a run's files, the slow figures in child processes beside the rest.

After the plan, most of what ``windpath plan`` spends is drawing ``map.png`` and ``map.html``:
importing matplotlib and folium and rendering (0.9 s of a 2 s plan of a 121² file).  Each of
these writers is independent of the others and only reads the plan, so :func:`write_files` runs
each in a child process (at most one per core at a time) while this process writes the small
files; every child is awaited before the stage is published.  A child comes from one of two places:

* the command's figure helper (:mod:`windpath.outputs.figure_server`), which imported the
  figure libraries while the plan ran, for a writer that pickles and whose data is not large;
* else a fork of this process: the child shares the plan's memory copy-on-write (nothing is
  pickled), writes its file into the stage and leaves with :func:`os._exit` (no ``atexit``
  handler of this process runs twice).

A child's exception comes back pickled and is raised here (with the child's traceback as a
note), so a failure reads as if the writer had run in this process.  A child killed by a signal
is an :class:`~windpath.errors.OutputError`, or :class:`~windpath.outputs.outdir.Interrupted`
for SIGINT / SIGTERM / SIGHUP (Ctrl-C reaches the whole process group).  On any exit before all
children finished, those left are killed and reaped.

Where this process may not fork (:func:`~windpath.outputs.fork_safety.can_fork`) the writers
run in order here, unless a helper forked before the reason arose (JAX loaded by the plan) takes
them.  The files are the same bytes either way (a test checks).
"""

from __future__ import annotations

import contextlib
import os
import pickle
import signal
from collections.abc import Callable, Collection, Iterator, Mapping, Sequence
from pathlib import Path

from windpath.errors import OutputError
from windpath.outputs.figure_server import current_server
from windpath.outputs.fork_safety import NO_FORK_VARIABLE, can_fork, send_exception
from windpath.outputs.outdir import SIGNALS, Interrupted
from windpath.progress import StageHandle
from windpath.solvers.threads import available_cores

__all__ = ["NO_FORK_VARIABLE", "Writes", "background_writes", "can_fork", "write_files"]


def write_files(
    writers: Mapping[str, Callable[[Path], object]],
    folder: Path,
    names: Sequence[str],
    *,
    forked: Collection[str] = (),
    bar: StageHandle | None = None,
) -> None:
    """Call ``writers[name](folder / name)`` for each of ``names``; those in ``forked`` in child
    processes (the command's figure helper where it takes them, else forked here where
    :func:`can_fork`), started first.  ``bar.advance()`` after each file.  Returns when all are
    written.

    Raises what a writer raised, :class:`OutputError` if a child died, :class:`Interrupted` if
    a signal stopped it.
    """
    writes = Writes(bar)
    try:
        writes.start(writers, folder, names, forked=forked)
        writes.wait()
    finally:
        writes.cancel()  # left by an exception or a signal: stop the children still writing


@contextlib.contextmanager
def background_writes() -> Iterator[Writes]:
    """A :class:`Writes` for files that may still be written while the block goes on (a case's
    figures while the next case plans); on leaving the block they are awaited, or, if it raised,
    stopped."""
    writes = Writes()
    try:
        yield writes
        writes.wait()
    finally:
        writes.cancel()


class Writes:
    """Files being written by child processes: :meth:`start` more, :meth:`wait` for them all,
    :meth:`cancel` to stop those left."""

    def __init__(self, bar: StageHandle | None = None):
        self._bar = bar
        self._server = current_server()
        self._served: list[tuple[str, int]] = []  # (file name, job id) of the writers the helper took
        self._queue: list[tuple[str, Callable[[Path], object], Path]] = []  # to fork here, as slots free
        self._running: dict[int, tuple[str, int]] = {}  # pid -> (file name, read end of its result pipe)
        self._slots = available_cores()

    def start(
        self, writers: Mapping[str, Callable[[Path], object]], folder: Path, names: Sequence[str], *,
        forked: Collection[str] = (),
    ) -> None:
        """Start ``writers[name](folder / name)`` for those of ``names`` in ``forked`` in child
        processes; call the others here, before returning."""
        folder = Path(folder)
        children = [name for name in names if name in forked]
        served = self._serve(children, writers, folder)
        here = []
        for name in names:
            if name in served:
                self._served.append((name, served[name]))
            elif name in forked and can_fork():
                self._queue.append((name, writers[name], folder / name))
            else:
                here.append(name)
        self._fork_queued()
        for name in here:
            writers[name](folder / name)
            self._advance()

    def _serve(self, names: Sequence[str], writers: Mapping[str, Callable[[Path], object]], folder: Path) -> dict[str, int]:
        """Job ids of those of ``names`` that the helper took: all in one message where they pickle
        together (the maps share the wind), else each that pickles alone."""
        if self._server is None or not names:
            return {}
        jobs = [(writers[name], folder / name) for name in names]
        ids = self._server.submit_all(jobs)
        if ids is None:
            ids = [self._server.submit(*job) for job in jobs]
        return {name: job for name, job in zip(names, ids) if job is not None}

    def wait(self) -> None:
        """Return once every file started is written; raise what the first failure raised."""
        while self._served:
            name, job = self._served[0]
            _raise_for(name, *self._server.wait(job))
            self._served.pop(0)
            self._advance()
        while self._running:
            pid = next(iter(self._running))
            _finish(pid, *self._running.pop(pid))  # popped first: a reaped pid is never killed below
            self._advance()
            self._fork_queued()

    def cancel(self) -> None:
        """Stop the children still writing (none once :meth:`wait` returned)."""
        self._queue.clear()
        if self._served:  # stop the helper's workers with the helper
            self._served.clear()
            self._server.close()
        for pid, (_, fd) in self._running.items():  # and the children forked here
            try:
                os.kill(pid, signal.SIGKILL)
                os.waitpid(pid, 0)
            except OSError:
                pass
            os.close(fd)
        self._running.clear()

    def _fork_queued(self) -> None:
        while self._queue and len(self._running) < self._slots:
            name, writer, path = self._queue.pop(0)
            self._running.update([_start(writer, path, name)])

    def _advance(self) -> None:
        if self._bar is not None:
            self._bar.advance()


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
            send_exception(write_fd, err)
        finally:
            os._exit(status)
    os.close(write_fd)
    return pid, (name, read_fd)


def _finish(pid: int, name: str, fd: int) -> None:
    """Wait for the child ``pid`` writing ``name``; raise what it raised."""
    chunks = []
    try:
        while chunk := os.read(fd, 1 << 16):
            chunks.append(chunk)
    finally:
        os.close(fd)
    _, status = os.waitpid(pid, 0)
    _raise_for(name, status, b"".join(chunks))


def _raise_for(name: str, status: int, payload: bytes) -> None:
    """Raise what the child writing ``name`` ended with: its wait ``status`` and the pickled
    (exception, traceback text) it sent (``payload``, empty if none)."""
    if os.WIFSIGNALED(status):
        signum = os.WTERMSIG(status)
        if signum in SIGNALS:
            raise Interrupted(signum)
        raise OutputError(f"the process writing {name} was killed by {signal.Signals(signum).name}")
    if os.waitstatus_to_exitcode(status) == 0:
        return
    if not payload:
        raise OutputError(f"the process writing {name} stopped with exit status {os.waitstatus_to_exitcode(status)}")
    err, text = pickle.loads(payload)
    err.add_note(f"raised in the child process writing {name}:\n{text}")
    raise err
