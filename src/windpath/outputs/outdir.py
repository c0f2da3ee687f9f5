"""Writing outputs so that nobody sees a half-written file or folder.

A single file is written to a temporary file in the same folder and moved over the target with
:func:`os.replace` (atomic on one file system).  A set of files is written into a temporary folder
inside the destination and moved in only when every file has been written
(:func:`staged_output_dir`); on any failure the temporary folder is removed — and the destination
too when this call created it — so a failed command leaves nothing behind.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
from pathlib import Path

from windpath.errors import OutputError

__all__ = ["check_writable_dir", "staged_output_dir", "staged_file", "write_bytes_atomic", "write_text_atomic"]


def _os_error(action: str, path: Path, err: OSError) -> OutputError:
    return OutputError(f"cannot {action} {path}: {err.strerror or type(err).__name__}; choose a writable output folder")


def check_writable_dir(out_dir) -> Path:
    """The absolute output folder, or an :class:`OutputError` saying why it cannot be written."""
    out_dir = Path(out_dir).expanduser().absolute()
    if out_dir.exists() and not out_dir.is_dir():
        raise OutputError(f"output folder {out_dir} exists and is not a folder")
    parent = out_dir if out_dir.exists() else out_dir.parent
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir():
        raise OutputError(f"cannot create output folder {out_dir}: {parent} is a file")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise OutputError(f"cannot write to output folder {out_dir}: permission denied")
    return out_dir


@contextlib.contextmanager
def staged_output_dir(out_dir):
    """Yield a temporary folder; on success move every file in it into ``out_dir``.

    ``out_dir`` may already exist (files of the same name are replaced, others kept).
    """
    out_dir = check_writable_dir(out_dir)
    created = not out_dir.exists()
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
        stage = Path(tempfile.mkdtemp(prefix=".windpath-", dir=out_dir))
    except OSError as err:
        raise _os_error("write to output folder", out_dir, err) from None
    try:
        yield stage
        for item in sorted(stage.iterdir()):
            try:
                os.replace(item, out_dir / item.name)
            except OSError as err:
                raise _os_error("move a finished file into", out_dir / item.name, err) from None
    except BaseException:
        shutil.rmtree(stage, ignore_errors=True)
        if created:
            shutil.rmtree(out_dir, ignore_errors=True)
        raise
    shutil.rmtree(stage, ignore_errors=True)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextlib.contextmanager
def staged_file(path):
    """Yield a temporary path beside ``path``; move it onto ``path`` only on success."""
    path = Path(path).expanduser().absolute()
    if path.is_dir():
        raise OutputError(f"cannot write {path}: it is a folder")
    check_writable_dir(path.parent)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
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
