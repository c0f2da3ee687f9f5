"""Progress bars for long work (loading, solving, simulating, writing), shown only to a person.

The library reports progress through a small interface — ``progress.stage(description, total)``
is a context manager yielding a handle with ``advance(n)`` and ``note(text)`` — and never prints.  The command line
picks the implementation: :class:`RichProgress` (rich bars on stderr) when stderr is a terminal,
:class:`NullProgress` otherwise or with ``--quiet``, so logs and pipes stay clean.
"""

from __future__ import annotations

import contextlib
import sys
from typing import Iterator, Protocol, TextIO

__all__ = ["Progress", "StageHandle", "NullProgress", "RichProgress", "progress_for"]


class StageHandle(Protocol):
    def advance(self, n: float = 1) -> None: ...

    def note(self, text: str) -> None:
        """Show ``text`` after the stage's description (replacing the last note), e.g. a solver's sweeps."""


class Progress(Protocol):
    """What long-running library functions accept as ``progress=``."""

    def stage(self, description: str, total: float | None = None) -> contextlib.AbstractContextManager[StageHandle]:
        ...


class _NullStage:
    def advance(self, n: float = 1) -> None:
        pass

    def note(self, text: str) -> None:
        pass


class NullProgress:
    """Reports nothing."""

    enabled = False

    @contextlib.contextmanager
    def stage(self, description: str, total: float | None = None) -> Iterator[StageHandle]:
        yield _NullStage()

    def __enter__(self) -> "NullProgress":
        return self

    def __exit__(self, *exc) -> None:
        return None


class _RichStage:
    def __init__(self, bar, task, description: str) -> None:
        self._bar, self._task, self._description = bar, task, description

    def advance(self, n: float = 1) -> None:
        self._bar.advance(self._task, n)

    def note(self, text: str) -> None:
        self._bar.update(self._task, description=f"{self._description}: {text}" if text else self._description)


class RichProgress:
    """rich progress bars on ``stream``: one line per stage, with a spinner and elapsed time.

    Use as a context manager (``with RichProgress() as p:``); a stage without ``total`` shows a
    pulsing bar, one with ``total`` counts its steps.
    """

    enabled = True

    def __init__(self, stream: TextIO | None = None, *, force_terminal: bool | None = None) -> None:
        from rich.console import Console
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            SpinnerColumn,
            TextColumn,
            TimeElapsedColumn,
        )

        console = Console(file=stream if stream is not None else sys.stderr, force_terminal=force_terminal)
        self._bar = Progress(
            SpinnerColumn(),
            TextColumn("[progress.description]{task.description}"),
            BarColumn(),
            MofNCompleteColumn(),
            TimeElapsedColumn(),
            console=console,
        )

    @contextlib.contextmanager
    def stage(self, description: str, total: float | None = None) -> Iterator[StageHandle]:
        task = self._bar.add_task(description, total=total)
        try:
            yield _RichStage(self._bar, task, description)
        finally:
            done = total if total is not None else 1
            self._bar.update(task, total=done, completed=done)

    def __enter__(self) -> "RichProgress":
        self._bar.start()
        return self

    def __exit__(self, *exc) -> None:
        self._bar.stop()


def progress_for(*, quiet: bool = False, stream: TextIO | None = None, force_terminal: bool | None = None):
    """Rich bars when ``stream`` (default stderr) is a terminal and not ``quiet``; else nothing."""
    stream = stream if stream is not None else sys.stderr
    is_terminal = force_terminal if force_terminal is not None else bool(getattr(stream, "isatty", lambda: False)())
    if quiet or not is_terminal:
        return NullProgress()
    return RichProgress(stream, force_terminal=True)
