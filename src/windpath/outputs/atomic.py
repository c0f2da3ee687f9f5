"""Writing files so that a reader never sees a half-written one.

A single file is written to a temporary file in the same folder and moved over the target with
:func:`os.replace` (atomic on one file system).  A set of files is written into a temporary
folder beside the target folder and moved in only when every file has been written
(:func:`staged_folder`); on any failure the temporary folder is removed and nothing is left.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
from pathlib import Path

from ..errors import DataError

__all__ = ["write_text_atomic", "write_bytes_atomic", "staged_folder"]


def _os_error(action: str, path: Path, err: OSError) -> DataError:
    reason = err.strerror or type(err).__name__
    return DataError(f"cannot {action} {str(path)!r}: {reason}; choose a writable output folder")


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_bytes_atomic(path, data: bytes) -> Path:
    """Write ``data`` to ``path`` through a temporary file in the same folder."""
    path = Path(path)
    tmp = None
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
        os.fchmod(fd, 0o666 & ~_umask())  # mkstemp makes 0600; give the file the usual mode
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        os.replace(tmp, path)
    except OSError as err:
        if tmp is not None:
            with contextlib.suppress(OSError):
                os.unlink(tmp)
        raise _os_error("write", path, err) from err
    return path


def write_text_atomic(path, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` through a temporary file in the same folder."""
    return write_bytes_atomic(path, text.encode("utf-8"))


@contextlib.contextmanager
def staged_folder(out_dir):
    """Yield a temporary folder; on success move every file in it into ``out_dir``.

    ``out_dir`` may already exist (files of the same name are replaced, others kept).  If the
    body raises, the temporary folder — and ``out_dir`` itself when this call created it — is
    removed, so a failed run leaves nothing behind.
    """
    out_dir = Path(out_dir)
    created = not out_dir.exists()
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
        stage = Path(tempfile.mkdtemp(prefix=".windpath-", dir=out_dir))
    except OSError as err:
        raise _os_error("create the output folder", out_dir, err) from err
    try:
        yield stage
        for item in sorted(stage.iterdir()):
            try:
                os.replace(item, out_dir / item.name)
            except OSError as err:
                raise _os_error("move a finished file into", out_dir / item.name, err) from err
    except BaseException:
        shutil.rmtree(stage, ignore_errors=True)
        if created:
            shutil.rmtree(out_dir, ignore_errors=True)
        raise
    shutil.rmtree(stage, ignore_errors=True)
