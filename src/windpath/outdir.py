"""All-or-nothing output folders.

Files are written into a fresh temporary folder beside the destination; only when every file is
written are they moved into the destination (each by an atomic rename).  On any error the
temporary folder is removed, so a failed command leaves nothing half-written behind.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
from pathlib import Path

from .errors import InvalidParameterError

__all__ = ["staged_output_dir", "check_writable_dir", "staged_file"]


def check_writable_dir(out_dir: Path) -> Path:
    """The absolute output folder, or an error saying why it cannot be written."""
    out_dir = Path(out_dir).expanduser().absolute()
    if out_dir.exists() and not out_dir.is_dir():
        raise InvalidParameterError(f"output folder {out_dir} exists and is not a folder")
    parent = out_dir if out_dir.exists() else out_dir.parent
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir():
        raise InvalidParameterError(f"cannot create output folder {out_dir}: {parent} is a file")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise InvalidParameterError(f"cannot write to output folder {out_dir}: permission denied")
    return out_dir


@contextlib.contextmanager
def staged_output_dir(out_dir: Path):
    """Yield a temporary folder; on success move its files into ``out_dir`` (created if needed)."""
    out_dir = check_writable_dir(out_dir)
    base = out_dir.parent
    try:
        base.mkdir(parents=True, exist_ok=True)
        stage = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.", dir=base))
    except OSError as err:
        raise InvalidParameterError(f"cannot write to output folder {out_dir}: {err.strerror}") from None
    try:
        yield stage
        try:
            out_dir.mkdir(exist_ok=True)
            for item in sorted(stage.iterdir()):
                os.replace(item, out_dir / item.name)
        except OSError as err:
            raise InvalidParameterError(f"cannot write to output folder {out_dir}: {err.strerror}") from None
    finally:
        shutil.rmtree(stage, ignore_errors=True)


@contextlib.contextmanager
def staged_file(path: Path):
    """Yield a temporary path beside ``path``; rename it onto ``path`` only on success."""
    path = Path(path).expanduser().absolute()
    if path.is_dir():
        raise InvalidParameterError(f"cannot write {path}: it is a folder")
    check_writable_dir(path.parent)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    except OSError as err:
        raise InvalidParameterError(f"cannot write {path}: {err.strerror}") from None
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        yield tmp_path
        os.replace(tmp_path, path)
    finally:
        tmp_path.unlink(missing_ok=True)
