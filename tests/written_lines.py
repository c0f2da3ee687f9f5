"""Waiting for a file that a child process writes: the file exists, empty, before its line is in."""

import time


def wait_for_line(path, seconds: float = 20.0) -> None:
    """Return once ``path`` holds a whole line (ends with a newline), or after ``seconds``."""
    deadline = time.monotonic() + seconds
    while not (path.exists() and path.read_text().endswith("\n")) and time.monotonic() < deadline:
        time.sleep(0.01)
