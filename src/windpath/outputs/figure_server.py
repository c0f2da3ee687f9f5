"""A helper process that imports the figure libraries while a command plans, then draws figures.

Drawing a small plan's ``map.png`` and ``map.html`` is mostly importing matplotlib and folium:
about 0.8 s of the 1.4 s that a 121² plan spends writing, after the plan, on the critical path.
:func:`figure_server` forks a helper as the command starts, after the command's own imports (which
the helper shares, so that unpickling a plan's data imports nothing); for ``windpath plan`` it
imports :data:`PLAN_FIGURE_MODULES` on the second core while this process reads and plans, and
then waits for work (``windpath paper`` has it import the paper's figure modules, which the command
itself never imports, and draw one case's figures while it plans the next).
:func:`~windpath.outputs.forked.write_files` hands it the figure writers that pickle (a
:func:`functools.partial` of a module-level function and its data), those of one write in one
message, so that the data they share is sent once; arrays travel out of band, without a copy on
this side.  The helper forks a worker for each (at most one a core at a time), which writes its
file into the stage and leaves; the worker's result — done, the writer's
exception, or the signal that killed it — comes back as from a child forked here, so a failure
reads the same either way.

The helper and its workers form a process group of their own: :meth:`FigureServer.close` kills
them all at once (no worker outlives its command; one killed mid-write leaves at most a temporary
file in the stage, which the stage's clean-up removes), and a helper whose command died finds
its job pipe closed and ends.  Terminal signals reach only this process, which stops the helper
on its way out.  A writer whose arrays hold more than :data:`MAX_JOB_BYTES` (a continental grid's
wind) is not sent: :func:`~windpath.outputs.forked.write_files` forks it from this process, where
it shares the data copy-on-write.
"""

from __future__ import annotations

import contextlib
import importlib
import io
import os
import pickle
import selectors
import signal
import struct
import sys
from collections import deque
from collections.abc import Callable, Iterator, Sequence
from contextvars import ContextVar
from pathlib import Path

from windpath.errors import OutputError
from windpath.outputs.fork_safety import can_fork, send_exception, write_all
from windpath.solvers.threads import available_cores

__all__ = ["MAX_JOB_BYTES", "PLAN_FIGURE_MODULES", "FigureServer", "current_server", "figure_server"]

#: what the helper of ``windpath plan`` imports ahead, beside the plan: the map module, matplotlib
#: (map.png) and folium (map.html; it imports pandas, which this process imports only on reading
#: the wind file, after the helper forks).  A map.html worker that imports folium itself takes
#: 0.5 s, most of it compiling folium's jinja2 templates, against 0.07 s.
PLAN_FIGURE_MODULES = (
    "windpath.outputs.figures.maps",
    "matplotlib.figure",
    "matplotlib.backends.backend_agg",
    "folium",
)
#: a job whose arrays hold more than this many bytes is written by a child forked from the command
MAX_JOB_BYTES = 64 << 20

# messages on both pipes: a header (first job id, jobs, pickle bytes, out-of-band buffers), the
# buffers' sizes, the pickle, the buffers.  A message of n jobs pickles a list of n (writer, path)
# pairs, so that the data they share (the maps' wind) is sent once; a result is a message of one.
_HEADER = struct.Struct("<QIQI")
_SIZE = struct.Struct("<Q")
_CHUNK = 1 << 16

_CURRENT: ContextVar[FigureServer | None] = ContextVar("windpath_figure_server", default=None)


def current_server() -> FigureServer | None:
    """The helper of the running command (:func:`figure_server`), or None."""
    server = _CURRENT.get()
    return server if server is not None and server.alive else None


@contextlib.contextmanager
def figure_server(modules: Sequence[str], *, enabled: bool = True) -> Iterator[FigureServer | None]:
    """Start a helper importing ``modules`` for the duration of the block; None where it cannot
    fork (:func:`~windpath.outputs.fork_safety.can_fork`) or not ``enabled``."""
    server = FigureServer.start(modules) if enabled and can_fork() else None
    token = _CURRENT.set(server)
    try:
        yield server
    finally:
        _CURRENT.reset(token)
        if server is not None:
            server.close()


class _TooLarge(Exception):
    pass


class _SizedPickler(pickle.Pickler):
    """Pickles out of band, refusing (with :class:`_TooLarge`) once the arrays met exceed a size
    (each array counted once, however many objects refer to it)."""

    def __init__(self, file, limit: int, buffers: list):
        super().__init__(file, protocol=5, buffer_callback=buffers.append)
        self.limit = limit
        self.array_bytes = 0
        self._counted: set[int] = set()  # ids of the arrays met, alive while the dump runs

    def persistent_id(self, obj):
        nbytes = getattr(obj, "nbytes", None)  # numpy arrays (counted before they are copied in band)
        if isinstance(nbytes, int) and hasattr(obj, "__array_interface__") and id(obj) not in self._counted:
            self._counted.add(id(obj))
            self.array_bytes += nbytes
            if self.array_bytes > self.limit:
                raise _TooLarge
        return None


def _encode(job_id: int, obj, limit: int | None = None, jobs: int = 1) -> list:
    """The parts of one message: header, buffer sizes, pickle, buffers (memoryviews)."""
    buffers: list[pickle.PickleBuffer] = []
    data = io.BytesIO()
    if limit is None:
        pickle.Pickler(data, protocol=5, buffer_callback=buffers.append).dump(obj)
    else:
        _SizedPickler(data, limit, buffers).dump(obj)
    raws = [b.raw() for b in buffers]
    head = _HEADER.pack(job_id, jobs, data.tell(), len(raws)) + b"".join(_SIZE.pack(r.nbytes) for r in raws)
    return [memoryview(head), data.getbuffer(), *raws]


def _read_exact(fd: int, n: int) -> bytearray | None:
    """``n`` bytes of ``fd``; None at the end of the file before the first byte."""
    out = bytearray(n)
    view, got = memoryview(out), 0
    while got < n:
        k = os.readv(fd, [view[got:]])
        if k == 0:
            if got == 0:
                return None
            raise EOFError("the pipe closed inside a message")
        got += k
    return out


def _read_message(fd: int) -> tuple[int, int, bytearray, list[bytearray]] | None:
    """(first job id, jobs, pickle, out-of-band buffers) of the next message; None at the end of the pipe."""
    head = _read_exact(fd, _HEADER.size)
    if head is None:
        return None
    job_id, jobs, size, n_buffers = _HEADER.unpack(head)
    sizes = [_SIZE.unpack_from(_read_exact(fd, _SIZE.size))[0] for _ in range(n_buffers)]
    data = _read_exact(fd, size) if size else bytearray()
    return job_id, jobs, data, [_read_exact(fd, s) if s else bytearray() for s in sizes]


class FigureServer:
    """This side of the helper process: submit writers, wait for their results, close."""

    def __init__(self, pid: int, jobs_fd: int, results_fd: int):
        self.pid = pid
        self._jobs_fd = jobs_fd
        self._results_fd = results_fd
        self._next_id = 0
        self._done: dict[int, tuple[int, bytes]] = {}  # results read while waiting for another job
        self.alive = True

    @classmethod
    def start(cls, modules: Sequence[str]) -> FigureServer:
        jobs_r, jobs_w = os.pipe()
        results_r, results_w = os.pipe()
        pid = os.fork()
        if pid == 0:  # the helper: never returns
            os.close(jobs_w)
            os.close(results_r)
            _helper(modules, jobs_r, results_w)
        os.close(jobs_r)
        os.close(results_w)
        with contextlib.suppress(OSError):  # also done by the helper: whichever runs first
            os.setpgid(pid, pid)
        return cls(pid, jobs_w, results_r)

    def submit(self, writer: Callable[[Path], object], path: Path) -> int | None:
        """Send ``writer(path)`` to the helper; its job id, or None if it does not pickle, its
        arrays exceed :data:`MAX_JOB_BYTES` or the helper is gone (then write it another way)."""
        ids = self.submit_all([(writer, path)])
        return None if ids is None else ids[0]

    def submit_all(self, jobs: Sequence[tuple[Callable[[Path], object], Path]]) -> list[int] | None:
        """Send each ``writer(path)`` of ``jobs`` to the helper in one message, the data they share
        once; their job ids, or None for all of them (as :meth:`submit`; the arrays are counted once)."""
        if not self.alive or not jobs:
            return None
        first = self._next_id
        try:
            parts = _encode(first, [(writer, Path(path)) for writer, path in jobs], MAX_JOB_BYTES, len(jobs))
        except (_TooLarge, pickle.PicklingError, TypeError, AttributeError, BufferError):
            return None
        try:
            write_all(self._jobs_fd, parts)
        except OSError:  # the helper died (a broken pipe)
            self.close()
            return None
        self._next_id += len(jobs)
        return list(range(first, first + len(jobs)))

    def wait(self, job_id: int) -> tuple[int, bytes]:
        """(wait status, pickled (exception, traceback text) or b"") of job ``job_id``."""
        while job_id not in self._done:
            message = _read_message(self._results_fd) if self.alive else None
            if message is None:
                self.close()
                raise OutputError("the process drawing the figures stopped unexpectedly")
            done_id, _, data, _ = message
            self._done[done_id] = pickle.loads(data)
        return self._done.pop(job_id)

    def close(self) -> None:
        """Kill the helper and its workers, and reap the helper.  Idempotent."""
        if not self.alive:
            return
        self.alive = False
        with contextlib.suppress(OSError):
            os.killpg(self.pid, signal.SIGKILL)
        with contextlib.suppress(OSError):
            os.kill(self.pid, signal.SIGKILL)  # should the group not have been formed yet
        with contextlib.suppress(ChildProcessError):
            os.waitpid(self.pid, 0)
        for fd in (self._jobs_fd, self._results_fd):
            with contextlib.suppress(OSError):
                os.close(fd)


# ---- the helper process ------------------------------------------------------------------------
def _helper(modules: Sequence[str], jobs_fd: int, results_fd: int) -> None:
    status = 1
    try:
        with contextlib.suppress(OSError):
            os.setpgid(0, 0)
        for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP, signal.SIGPIPE):
            signal.signal(sig, signal.SIG_DFL)
        for name in modules:
            # a module that fails to import fails again, with its message, in the worker that needs it
            with contextlib.suppress(Exception):
                importlib.import_module(name)
        _serve(jobs_fd, results_fd)
        status = 0
    finally:
        with contextlib.suppress(OSError):
            os.killpg(0, signal.SIGKILL)  # the workers still running, and this process
        os._exit(status)


def _serve(jobs_fd: int, results_fd: int) -> None:
    """Run jobs until the command closes the job pipe; results go out as the pipe takes them."""
    slots = available_cores()  # at most one worker a core, as forked.Writes
    os.set_blocking(results_fd, False)
    selector = selectors.DefaultSelector()
    selector.register(jobs_fd, selectors.EVENT_READ, "jobs")
    waiting: deque = deque()
    running: dict[int, tuple[int, int, list[bytes]]] = {}  # result fd -> (pid, job id, chunks)
    outgoing = bytearray()
    writing = False  # whether the selector watches the result pipe for room
    while True:
        for key, _ in selector.select():
            if key.data == "jobs":
                message = _read_message(jobs_fd)
                if message is None:  # the command is done (or gone)
                    return
                job_id, jobs, data, buffers = message
                waiting.extend((job_id + k, k, data, buffers) for k in range(jobs))
            elif key.data == "results":
                del outgoing[: os.write(results_fd, outgoing)]
            else:
                chunk = os.read(key.fd, _CHUNK)
                if chunk:
                    running[key.fd][2].append(chunk)
                    continue
                selector.unregister(key.fd)
                os.close(key.fd)
                pid, job_id, chunks = running.pop(key.fd)
                _, status = os.waitpid(pid, 0)
                outgoing += b"".join(bytes(p) for p in _encode(job_id, (status, b"".join(chunks))))
        while waiting and len(running) < slots:
            job_id, index, data, buffers = waiting.popleft()
            read_fd, pid = _fork_worker(data, buffers, index, jobs_fd, results_fd)
            running[read_fd] = (pid, job_id, [])
            selector.register(read_fd, selectors.EVENT_READ, "worker")
        if bool(outgoing) != writing:  # watch the result pipe only while there is something to send
            if outgoing:
                selector.register(results_fd, selectors.EVENT_WRITE, "results")
            else:
                selector.unregister(results_fd)
            writing = bool(outgoing)


def _fork_worker(data: bytearray, buffers: list[bytearray], index: int, jobs_fd: int, results_fd: int) -> tuple[int, int]:
    read_fd, write_fd = os.pipe()
    pid = os.fork()
    if pid == 0:  # the worker: write the file, report, leave
        status = 1
        try:
            os.close(read_fd)
            os.close(jobs_fd)
            os.close(results_fd)
            writer, path = pickle.loads(data, buffers=buffers)[index]
            writer(path)
            status = 0
        except BaseException as err:  # noqa: BLE001 - everything goes back to the command
            send_exception(write_fd, err)
        finally:
            sys.stdout.flush()
            os._exit(status)
    os.close(write_fd)
    return read_fd, pid
