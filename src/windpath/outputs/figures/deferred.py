"""A figure writer named by its module and function, so that naming it imports nothing.

``windpath paper`` hands its figures to the command's figure helper
(:mod:`windpath.outputs.figure_server`), which imports matplotlib while the command plans; a
:class:`FigureCall` lets the command build those writers without importing matplotlib itself
(about half a second of its start-up).  Where a figure is drawn in the command after all (no
fork), calling it imports the module then.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

__all__ = ["FigureCall"]


@dataclass(frozen=True)
class FigureCall:
    """``module.function(*args, path, **kwargs)`` when called with ``path``; pickles by name, as a
    :func:`functools.partial` of a module-level function would."""

    module: str
    function: str
    args: tuple = ()
    kwargs: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self):
        if not self.module.startswith("windpath.outputs.figures.") or not self.function.isidentifier():
            raise ValueError(f"not a windpath figure writer: {self.module}.{self.function}")

    def __call__(self, path: Path):
        return getattr(importlib.import_module(self.module), self.function)(*self.args, path, **self.kwargs)
