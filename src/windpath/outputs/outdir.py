"""Writing outputs so that no run ever loses data or leaves a half-written folder.

A single file is written to a temporary file in the same folder and moved over the target with
:func:`os.replace` (atomic on one file system): :func:`staged_file`, :func:`write_text_atomic`,
:func:`write_bytes_atomic`.

A command's output folder goes through :func:`output_folder`, a context manager the command
enters *before* any heavy work:

1. **Checked first.** :func:`check_output_folder` refuses, with one line, an empty path, a name
   component over 255 bytes, a path that is a file, or a folder that cannot be created or written.
2. **Locked.** An exclusive :func:`fcntl.flock` on ``.windpath-<key>.lock`` beside the stage is
   held for the whole run; a second run into the same folder is refused at once.
3. **Staged beside it.** Files are written into a fresh hidden stage
   ``.windpath-<key>.<pid>.<random>.stage`` in the output folder's *parent* (in the folder itself
   only when the parent cannot be written or is another file system).  Stages left by runs that
   died (their pid is gone) are removed by the next run into the same parent.
4. **Published whole, or not at all.** A new folder is published by renaming the stage onto it
   (one atomic step).  Into an existing folder every file is moved with :func:`os.replace`, after
   *all* of them were checked: no target is a folder, the folder is writable, and no file that
   windpath did not write would be overwritten.
5. **Interrupted cleanly.** SIGINT, SIGTERM and SIGHUP during the run raise :class:`Interrupted`:
   the stage is removed, ``--out`` holds exactly what it held before, and a command decorated with
   :func:`exit_on_signal` prints one line and exits 128 + the signal number (130, 143, 129).
   The few renames of the publication itself are never cut in half: a signal arriving then is
   acted on when they are done.

**A folder that already holds a run.**  Every command run writes a manifest, ``.windpath-run.json``
(the command, and each file it wrote with its SHA-256), into the folder.  A new run into a folder
with a manifest replaces the previous run as a whole: it removes the files the old manifest lists
that the new run does not write (a ``case_visits.png`` of an earlier scenario, say), but only while
they are unchanged, so the folder never mixes two runs.  Files the manifest does not list — notes
the user saved there — are never touched.  A file the new run writes whose name is taken by a file
windpath did not write, or by one changed since windpath wrote it, is refused (one line naming the
file) unless ``force=True`` (the commands' ``--force``).  A target that is a folder is always refused.
Nothing is ever deleted that the manifest does not list with the content it still has.

Library callers that write into a folder without a run manifest use :func:`staged_output_dir`
(files of the same name are replaced, others kept; no signal handlers installed).
"""

from __future__ import annotations

import contextlib
import errno
import functools
import hashlib
import json
import os
import re
import shutil
import signal
import stat
import sys
import tempfile
import threading
from collections.abc import Iterator
from pathlib import Path

try:
    import fcntl
except ImportError:  # pragma: no cover - not POSIX: runs are not locked
    fcntl = None

from windpath.errors import OutputError

__all__ = [
    "MANIFEST",
    "Interrupted",
    "check_output_file",
    "check_output_folder",
    "check_writable_dir",
    "exit_on_signal",
    "output_files",
    "output_folder",
    "read_manifest",
    "staged_file",
    "staged_output_dir",
    "write_bytes_atomic",
    "write_text_atomic",
]

#: the run manifest every command writes into its output folder
MANIFEST = ".windpath-run.json"
#: the longest file or folder name (bytes) common file systems take, and the longest path
NAME_MAX = 255
PATH_MAX = 4095
#: the signals that stop a run cleanly
SIGNALS = tuple(getattr(signal, name) for name in ("SIGINT", "SIGTERM", "SIGHUP") if hasattr(signal, name))

_PREFIX = ".windpath-"
_STAGE_RE = re.compile(r"^\.windpath-([0-9a-f]{16})\.(\d+)\.[a-z0-9_]+\.stage$")


# ---------------------------------------------------------------------------------------------
# errors and checks


def _os_error(action: str, path, err: OSError) -> OutputError:
    path = Path(path)
    if _STAGE_RE.match(path.parent.name):  # a file of the stage: the user knows it by its name
        path = Path(path.name)
    reason = err.strerror or type(err).__name__
    if err.errno in (errno.ENOSPC, getattr(errno, "EDQUOT", errno.ENOSPC)):
        return OutputError(f"cannot {action} {path}: {reason}; free some space, or choose an output folder on another disk")
    if err.errno == errno.EROFS:
        return OutputError(f"cannot {action} {path}: {reason}; choose an output folder on a writable disk")
    return OutputError(f"cannot {action} {path}: {reason}; choose a writable output folder")


def _require_writable(folder: Path, display, inside: Path | None = None) -> None:
    """OutputError unless ``folder`` may be written into, naming why not: a read-only file
    system, or its permissions (``inside``: the existing folder the output folder would go in)."""
    if os.access(folder, os.W_OK | os.X_OK):
        return
    reason = "permission denied"
    try:
        if os.statvfs(folder).f_flag & os.ST_RDONLY:
            reason = "it is on a read-only file system"
    except (OSError, AttributeError):  # no statvfs on this system
        pass
    where = "" if inside is None else f" in {_shown(str(inside))}"
    raise OutputError(f"cannot write to output folder {display}: {reason}{where}")


def _short(text: str, limit: int = 60) -> str:
    """``text`` cut in the middle to at most ``limit`` characters."""
    if len(text) <= limit:
        return text
    head = (limit - 1) // 2
    return text[:head] + "…" + text[len(text) - (limit - 1 - head):]


def _check_names(path: Path, display: str) -> None:
    for part in path.parts:
        size = len(os.fsencode(part))
        if size > NAME_MAX:
            raise OutputError(
                f"cannot write {_short(display)}: the name {_short(part, 24)!r} is {size} bytes long; "
                f"a file system takes at most {NAME_MAX} bytes per name"
            )
    if len(os.fsencode(str(path))) > PATH_MAX:
        raise OutputError(f"cannot write {_short(display)}: the path is longer than {PATH_MAX} bytes")


def _shown(text: str) -> str:
    """``text`` for a one-line message: control characters (a newline in a name) escaped."""
    return text if text.isprintable() else text.encode("unicode_escape").decode("ascii")


def _absolute(out, what: str, example: str) -> tuple[Path, str]:
    """(absolute path, the path as given, for messages), refusing the empty path and bad names."""
    if out is None:
        raise OutputError(f"no {what} given")
    text = os.fsdecode(os.fspath(out))
    if text == "":
        # Path("") is "." — the current folder — which is never what an empty --out meant
        raise OutputError(f"the {what} is the empty string; name one, e.g. {example}")
    display = _shown(text)
    if "\0" in text:
        raise OutputError(f"the {what} {display!r} holds a NUL character")
    path = Path(os.path.abspath(os.path.expanduser(text)))
    _check_names(path, display)
    return path, display


def _nearest_existing(path: Path) -> Path:
    while not os.path.lexists(path) and path != path.parent:
        path = path.parent
    return path


def _check_folder(out) -> tuple[Path, str]:
    path, display = _absolute(out, "output folder", "--out results")
    if os.path.islink(path) and not path.exists():
        raise OutputError(f"output folder {display} is a broken symbolic link")
    real = Path(os.path.realpath(path))
    _check_names(real, display)
    if os.path.lexists(real) and not real.is_dir():
        raise OutputError(f"output folder {display} exists and is not a folder")
    if real.is_dir():
        _require_writable(real, display)
        return real, display
    ancestor = _nearest_existing(real.parent)
    if not ancestor.is_dir():
        raise OutputError(f"cannot create output folder {display}: {_shown(str(ancestor))} is not a folder")
    _require_writable(ancestor, display, inside=ancestor)
    return real, display


def check_output_folder(out) -> Path:
    """The absolute (symlink-resolved) output folder, or an :class:`OutputError` saying why not.

    Refused: ``None`` or the empty string, a name component over 255 bytes, a path that exists and
    is not a folder, a folder that cannot be written, a missing folder whose nearest existing
    ancestor is a file or cannot be written.  Nothing is created.
    """
    return _check_folder(out)[0]


def _check_file(path) -> tuple[Path, Path, str]:
    """(the file, its resolved folder, the folder as given for messages)."""
    target, display = _absolute(path, "output file", "mdp.npz")
    if target.is_dir():
        raise OutputError(f"cannot write {display}: it is a folder")
    folder, _ = _check_folder(target.parent)
    return target, folder, _shown(str(Path(os.fsdecode(os.fspath(path))).parent))


def check_output_file(path) -> Path:
    """The absolute output file, or an :class:`OutputError` (empty path, a folder, a long name, ...)."""
    return _check_file(path)[0]


def check_writable_dir(out_dir) -> Path:
    """The absolute output folder, or an :class:`OutputError` saying why it cannot be written."""
    out_dir = Path(out_dir).expanduser().absolute()
    _check_names(out_dir, str(out_dir))
    if out_dir.exists() and not out_dir.is_dir():
        raise OutputError(f"output folder {out_dir} exists and is not a folder")
    parent = _nearest_existing(out_dir)
    if not parent.is_dir():
        raise OutputError(f"cannot create output folder {out_dir}: {parent} is a file")
    _require_writable(parent, out_dir)
    return out_dir


# ---------------------------------------------------------------------------------------------
# signals


class Interrupted(BaseException):
    """A run stopped by SIGINT, SIGTERM or SIGHUP, after its stage was removed.

    A :class:`BaseException` (as :class:`KeyboardInterrupt`) so that ``except Exception`` in the
    work being interrupted does not swallow it.  ``published`` is the output folder when the
    signal came while the finished outputs were being moved in (they were all moved), else None.
    """

    def __init__(self, signum: int, published: str | None = None) -> None:
        super().__init__(signum)
        self.signum = int(signum)
        self.published = published

    @property
    def exit_status(self) -> int:
        """The shell's status for a signal: 128 + its number (SIGINT 130, SIGTERM 143, SIGHUP 129)."""
        return 128 + self.signum

    def __str__(self) -> str:
        name = signal.Signals(self.signum).name
        if self.published is not None:
            return f"stopped by {name} after writing every output to {self.published}"
        return f"stopped by {name}; no output was written"


class _SignalGuard:
    """While entered, SIGINT / SIGTERM / SIGHUP raise :class:`Interrupted` in the main thread.

    Inside :meth:`held` a signal is only recorded, and raised when the block ends; after the first
    signal was raised, later ones are only recorded (the clean-up must finish).  Signals that were
    ignored when entering (``nohup``, a background job) stay ignored.  Off the main thread nothing
    is installed.

    A handler's exception surfaces in whatever Python code runs at that moment, and not every
    frame passes it on: Python drops one raised in a ``__del__`` (xarray's file manager closing a
    dataset), and a compiled numba function re-raises it as a ``SystemError``.  ``fired`` keeps
    the signal that was raised, so :func:`_staged_run` stops all the same (:meth:`raise_fired`).
    """

    def __init__(self, enabled: bool = True) -> None:
        self.enabled = enabled
        self.pending: int | None = None
        self.fired: int | None = None
        self._held = 0
        self._raised = False
        self._previous: dict[int, object] = {}
        self._unraisable = sys.unraisablehook

    def _handle(self, signum, frame) -> None:
        if self._held or self._raised:
            if self.pending is None:
                self.pending = signum
            return
        self._raised = True
        self.fired = signum
        raise Interrupted(signum)

    def __enter__(self) -> "_SignalGuard":
        if self.enabled and threading.current_thread() is threading.main_thread():
            for sig in SIGNALS:
                previous = signal.getsignal(sig)
                if previous is signal.SIG_IGN:
                    continue
                signal.signal(sig, self._handle)
                self._previous[sig] = signal.SIG_DFL if previous is None else previous
            if self._previous:
                self._unraisable = sys.unraisablehook
                sys.unraisablehook = self._drop_interrupted
        return self

    def _drop_interrupted(self, unraisable) -> None:
        """Say nothing of an :class:`Interrupted` that Python dropped (``fired`` keeps it); pass
        anything else on."""
        if not isinstance(unraisable.exc_value, Interrupted):
            self._unraisable(unraisable)

    def __exit__(self, *exc) -> None:
        for sig, previous in self._previous.items():
            signal.signal(sig, previous)
        if self._previous:
            sys.unraisablehook = self._unraisable
        self._previous.clear()

    def hold(self) -> None:
        """From now on only record signals (used by the clean-up)."""
        self._held += 1

    @contextlib.contextmanager
    def held(self) -> Iterator[None]:
        """Record signals while the block runs; raise the first one when it has finished."""
        self._held += 1
        try:
            yield
        finally:
            self._held -= 1
        self.raise_pending()

    def raise_pending(self) -> None:
        if not self._held and self.pending is not None and not self._raised:
            signum, self.pending = self.pending, None
            self._raised = True
            self.fired = signum
            raise Interrupted(signum)

    def raise_fired(self) -> None:
        """Raise :class:`Interrupted` again for a signal that was raised but dropped on its way
        (see the class); the run went on as if nothing had come."""
        if self.fired is not None:
            raise Interrupted(self.fired)


def exit_on_signal(command):
    """Decorate a command-line entry: an :class:`Interrupted` run prints one line on stderr and
    exits with status 128 + the signal number, without a traceback."""

    @functools.wraps(command)
    def wrapper(*args, **kwargs):
        try:
            return command(*args, **kwargs)
        except Interrupted as stop:
            print(f"windpath: {stop}", file=sys.stderr, flush=True)
            raise SystemExit(stop.exit_status) from None

    return wrapper


# ---------------------------------------------------------------------------------------------
# locks, stages and the manifest


def _key(name: str) -> str:
    return hashlib.sha256(os.fsencode(name)).hexdigest()[:16]


def _alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # someone else's live process
        return True
    except OSError:
        return True
    return True


def _lock(path: Path, display: str, command: str) -> int | None:
    """An open descriptor holding an exclusive flock on ``path``, or an OutputError at once."""
    if fcntl is None:  # pragma: no cover
        return None
    while True:
        try:
            fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o644)
        except OSError as err:
            raise _os_error("write to output folder", display, err) from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            try:
                holder = os.pread(fd, 200, 0).decode("utf-8", "replace").split()
            except OSError:
                holder = []
            os.close(fd)
            who = f" (pid {holder[0]}, {' '.join(holder[1:])})" if len(holder) >= 2 else ""
            raise OutputError(
                f"another windpath run{who} is writing to {display}; wait for it to finish or choose another output folder"
            ) from None
        except OSError:
            return fd  # a file system without flock: run unlocked rather than not at all
        # The previous holder unlinks the file when it finishes; a lock taken on an unlinked
        # file guards nothing, so make sure the path still names the file we locked.
        try:
            same = os.stat(path).st_ino == os.fstat(fd).st_ino
        except FileNotFoundError:
            same = False
        if same:
            with contextlib.suppress(OSError):
                os.ftruncate(fd, 0)
                os.pwrite(fd, f"{os.getpid()} {command}\n".encode(), 0)
            return fd
        os.close(fd)


def _sweep(home: Path, key: str) -> None:
    """Remove the stages of runs that are gone: ours (we hold the lock) and any whose pid is dead."""
    try:
        entries = list(os.scandir(home))
    except OSError:
        return
    for entry in entries:
        match = _STAGE_RE.match(entry.name)
        stale = match is not None and (match[1] == key or not _alive(int(match[2])))
        if stale and entry.is_dir(follow_symlinks=False):
            shutil.rmtree(entry.path, ignore_errors=True)


def _sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def _plain_name(name) -> bool:
    return (
        isinstance(name, str) and name not in ("", ".", "..") and "/" not in name and "\0" not in name
        and os.sep not in name and len(os.fsencode(name)) <= NAME_MAX
    )


def read_manifest(folder) -> dict[str, list[str]] | None:
    """{file name: [SHA-256 it may have]} from ``folder``'s run manifest, or None (none, unreadable)."""
    try:
        doc = json.loads((Path(folder) / MANIFEST).read_text(encoding="utf-8"))
        files = doc["files"]
    except (OSError, ValueError, TypeError, KeyError):
        return None
    if not isinstance(files, dict):
        return None
    manifest = {}
    for name, hashes in files.items():
        hashes = [hashes] if isinstance(hashes, str) else hashes
        if _plain_name(name) and isinstance(hashes, list) and all(isinstance(h, str) for h in hashes):
            manifest[name] = hashes
    return manifest


def _manifest_text(command: str, files: dict[str, list[str]], complete: bool) -> str:
    doc = {
        "windpath_run": 1,
        "command": command,
        "complete": complete,
        "files": {name: files[name] for name in sorted(files)},
    }
    return json.dumps(doc, indent=2) + "\n"


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


class _Run:
    """One staged run into ``out``: its lock, its stage, the folders it created."""

    def __init__(
        self, out: Path, display: str, command: str, *, manifest: bool, force: bool, file_name: str | None = None
    ) -> None:
        # file_name: the run writes named files into ``out`` (output_files), staged inside it
        self.out, self.display, self.command = out, display, command
        self.manifest, self.force, self.file_name = manifest, force, file_name
        self.created: list[Path] = []
        self.lock_path: Path | None = None
        self.lock_fd: int | None = None
        self.stage: Path | None = None
        self.published = False

    # -- opening ------------------------------------------------------------------------------

    def open(self) -> None:
        out = self.out
        if self.file_name is not None:
            home = out
            self._make_parents(home)
        elif out.is_dir():
            parent = out.parent
            # the parent must take the stage, and renames need one file system
            ok = parent != out and os.access(parent, os.W_OK | os.X_OK)
            home = parent if ok and os.stat(parent).st_dev == os.stat(out).st_dev else out
        else:
            home = out.parent
            self._make_parents(home)
        key = _key(self.file_name if self.file_name is not None else out.name or "/")
        self.lock_path = home / f"{_PREFIX}{key}.lock"
        self.lock_fd = _lock(self.lock_path, self.display, self.command)
        _sweep(home, key)
        try:
            self.stage = Path(tempfile.mkdtemp(prefix=f"{_PREFIX}{key}.{os.getpid()}.", suffix=".stage", dir=home))
            os.chmod(self.stage, 0o777 & ~_umask())  # the folder the stage becomes gets the usual mode
        except OSError as err:
            raise _os_error("write to output folder", self.display, err) from None

    def _make_parents(self, folder: Path) -> None:
        missing = []
        while not os.path.lexists(folder) and folder != folder.parent:
            missing.append(folder)
            folder = folder.parent
        for path in reversed(missing):
            try:
                os.mkdir(path)
            except FileExistsError:
                continue
            except OSError as err:
                raise _os_error("write to output folder", self.display, err) from None
            self.created.append(path)

    # -- publishing ---------------------------------------------------------------------------

    def _entries(self) -> dict[str, str]:
        """{name: SHA-256} of what the run wrote into the stage (plain files only)."""
        files = {}
        for name in sorted(os.listdir(self.stage)):
            path = self.stage / name
            if name == MANIFEST or not stat.S_ISREG(os.lstat(path).st_mode):
                raise OutputError(f"cannot publish {path.name}: windpath writes only plain files, and never {MANIFEST}")
            if not _plain_name(name):
                raise OutputError(f"cannot write {_short(name)!r} into {self.display}: not a valid file name")
            files[name] = _sha256(path) if self.manifest else ""
        return files

    def publish(self, guard: _SignalGuard) -> None:
        try:
            files = self._entries()
        except OSError as err:
            raise _os_error("read the finished files in", self.stage, err) from None
        if not os.path.lexists(self.out):
            if self.manifest:
                try:
                    self._stage_manifest(_manifest_text(self.command, {n: [h] for n, h in files.items()}, True))
                except OSError as err:
                    raise _os_error("write to output folder", self.display, err) from None
            with guard.held():
                try:
                    os.rename(self.stage, self.out)
                    self.published = True
                except OSError as err:
                    if err.errno not in (errno.EEXIST, errno.ENOTEMPTY):
                        raise _os_error("write to output folder", self.display, err) from None
                    # someone made the folder meanwhile: move the files in one by one
                    with contextlib.suppress(FileNotFoundError):
                        os.unlink(self.stage / MANIFEST)
            if self.published:
                return
        self._publish_into(files, guard)

    def _publish_into(self, files: dict[str, str], guard: _SignalGuard) -> None:
        out, shown = self.out, self.display.rstrip("/") or "/"
        if not out.is_dir():
            raise OutputError(f"output folder {self.display} exists and is not a folder")
        _require_writable(out, self.display)
        old = read_manifest(out) if self.manifest else None
        old = old or {}

        def current_hash(name: str) -> str | None:
            """The SHA-256 of ``out/name`` when windpath wrote it and it is unchanged, else None."""
            path = out / name
            try:
                if name not in old or not stat.S_ISREG(os.lstat(path).st_mode):
                    return None
                digest = _sha256(path)
            except OSError:  # unreadable or gone: not known to be ours
                return None
            return digest if digest in old[name] else None

        # every check before the first move: a refused run changes nothing
        for name in [*files, *([MANIFEST] if self.manifest else [])]:
            target = out / name
            try:
                mode = os.lstat(target).st_mode
            except FileNotFoundError:
                continue
            except OSError as err:
                raise _os_error("write", f"{shown}/{name}", err) from None
            if stat.S_ISDIR(mode):
                raise OutputError(f"cannot replace {shown}/{name}: it is a folder; move it away or choose another output folder")
            if name == MANIFEST or not self.manifest or self.force:
                continue
            if current_hash(name) is None:
                why = "was changed since windpath wrote it" if name in old else "was not written by windpath"
                raise OutputError(f"{shown}/{name} exists and {why}; move it away, or pass --force to replace it")
        stale = {}
        for name in old:
            if name not in files and os.path.lexists(out / name):
                digest = current_hash(name)
                if digest is not None:
                    stale[name] = digest
        with guard.held():
            try:
                if self.manifest:
                    # until the last step, the manifest also lists what this run has not replaced yet
                    pending = {n: [h, *old.get(n, [])] for n, h in files.items()}
                    pending.update({n: [h] for n, h in stale.items()})
                    self._move_manifest(_manifest_text(self.command, pending, False))
                for name in files:
                    os.replace(self.stage / name, out / name)
                for name in stale:
                    with contextlib.suppress(FileNotFoundError):
                        os.unlink(out / name)
                if self.manifest:
                    self._move_manifest(_manifest_text(self.command, {n: [h] for n, h in files.items()}, True))
            except OSError as err:
                raise _os_error("move a finished file into", self.display, err) from None
            self.published = True

    def _stage_manifest(self, text: str) -> Path:
        path = self.stage / MANIFEST
        path.write_text(text, encoding="utf-8")
        return path

    def _move_manifest(self, text: str) -> None:
        os.replace(self._stage_manifest(text), self.out / MANIFEST)

    # -- closing ------------------------------------------------------------------------------

    def discard(self) -> None:
        """Remove the stage: it holds only what this run wrote."""
        if self.stage is not None:
            shutil.rmtree(self.stage, ignore_errors=True)
            self.stage = None

    def release(self) -> None:
        """Drop the lock and, unless published, the folders made for the stage while empty."""
        if self.lock_fd is not None:
            with contextlib.suppress(OSError):
                os.unlink(self.lock_path)  # still ours: we hold the lock (see _lock)
            os.close(self.lock_fd)
            self.lock_fd = None
        if not self.published:
            for folder in reversed(self.created):
                try:
                    os.rmdir(folder)
                except OSError:
                    break  # something else is in it now: keep it
        self.created = []


@contextlib.contextmanager
def _staged_run(out: Path, display: str, command: str, *, signals: bool, **options) -> Iterator[Path]:
    with _SignalGuard(enabled=signals) as guard:
        run = _Run(out, display, command, **options)
        try:
            with guard.held():
                run.open()
            yield run.stage
            guard.raise_fired()  # a signal whose exception was dropped: the stage is not published
            run.publish(guard)
            guard.hold()  # from here on only clean-up: signals wait for it
            run.discard()
        except BaseException as exc:
            guard.hold()
            run.discard()
            if isinstance(exc, Interrupted):
                if run.published:
                    exc.published = display
                raise
            signum = guard.pending if guard.fired is None else guard.fired  # e.g. within a SystemError
            if signum is not None:
                raise Interrupted(signum, display if run.published else None) from None
            raise
        finally:
            guard.hold()
            run.discard()  # again, in case a signal came before the clean-up above began
            run.release()
        if guard.pending is not None:  # came during the clean-up of a run that was published
            raise Interrupted(guard.pending, display)


@contextlib.contextmanager
def output_folder(out, *, command: str, force: bool = False, signals: bool = True) -> Iterator[Path]:
    """Yield an empty stage folder to write a run's files into; publish it as ``out`` on success.

    ``out`` is checked (:func:`check_output_folder`) and locked on entry, so enter this before
    any heavy work.  On success the stage's files, with a run manifest (``.windpath-run.json``,
    ``command`` recorded), become ``out``: a new folder in one rename, an existing one file by
    file after every file was checked (see the module docstring for what replaces what and what
    ``force`` allows).  On any exception — an :class:`Interrupted` signal included — the stage is
    removed and ``out`` is left exactly as it was.  ``signals=False`` installs no signal handlers.

    Raises:
        OutputError: ``out`` cannot be used, another run holds it, or a file would be lost.
        Interrupted: SIGINT, SIGTERM or SIGHUP arrived (only with ``signals=True``).
    """
    real, display = _check_folder(out)
    with _staged_run(real, display, command, manifest=True, force=force, signals=signals) as stage:
        yield stage


@contextlib.contextmanager
def output_files(path, *, command: str, signals: bool = True) -> Iterator[Path]:
    """Yield an empty stage folder beside ``path``; on success each file written there replaces
    the file of that name in ``path``'s folder (all checked first), and nothing else changes.

    For commands that write named files (``export-mdp OUT.npz``): ``path`` is checked
    (:func:`check_output_file`) and locked on entry; no manifest is written and no other file in
    the folder is touched.  Failures and signals as for :func:`output_folder`.
    """
    target, folder, display = _check_file(path)
    with _staged_run(
        folder, display, command, manifest=False, force=True, signals=signals, file_name=target.name
    ) as stage:
        yield stage


@contextlib.contextmanager
def staged_output_dir(out_dir) -> Iterator[Path]:
    """Yield a temporary folder; on success move every file in it into ``out_dir``.

    For library callers: ``out_dir`` may already exist (files of the same names are replaced,
    others kept, no manifest is written); no signal handlers are installed.  Staged, locked and
    checked as :func:`output_folder`; a failure leaves ``out_dir`` as it was.
    """
    real, display = _check_folder(out_dir)
    with _staged_run(real, display, "library", manifest=False, force=True, signals=False) as stage:
        yield stage


# ---------------------------------------------------------------------------------------------
# single files


@contextlib.contextmanager
def staged_file(path):
    """Yield a temporary path beside ``path``; move it onto ``path`` only on success."""
    path = Path(path).expanduser().absolute()
    if path.is_dir():
        raise OutputError(f"cannot write {path}: it is a folder")
    check_writable_dir(path.parent)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        prefix = f".{path.name}." if len(os.fsencode(path.name)) <= 200 else ".windpath-file."
        fd, tmp = tempfile.mkstemp(prefix=prefix, suffix=".tmp", dir=path.parent)
        os.fchmod(fd, 0o666 & ~_umask())  # mkstemp makes 0600; give the file the usual mode
    except OSError as err:
        raise _os_error("write", path, err) from None
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        yield tmp_path
        try:
            os.replace(tmp_path, path)
        except OSError as err:
            raise _os_error("write", path, err) from None
    finally:
        tmp_path.unlink(missing_ok=True)


def write_bytes_atomic(path, data: bytes) -> Path:
    """Write ``data`` to ``path`` through a temporary file in the same folder."""
    with staged_file(path) as tmp:
        try:
            tmp.write_bytes(data)
        except OSError as err:
            raise _os_error("write", Path(path), err) from None
    return Path(path)


def write_text_atomic(path, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` through a temporary file in the same folder."""
    return write_bytes_atomic(path, text.encode("utf-8"))
