"""A matplotlib Figure as PNG bytes, laid out once and drawn once.

``savefig`` draws a figure that still has a layout engine twice (once to lay it out), and a
figure made at another dpi than it is written at measures its text twice; zlib level 1 writes
a PNG about twice as fast as level 6, for files ~10 % larger.
"""

from __future__ import annotations

import io

__all__ = ["DPI", "PNG_OPTIONS", "figure_png_bytes"]

#: resolution of every PNG windpath writes, dots per inch (figures are made at it)
DPI = 120
#: PIL's options for those PNGs
PNG_OPTIONS = {"compress_level": 1}


def figure_png_bytes(fig, dpi: int = DPI) -> bytes:
    """``fig`` (a matplotlib Figure) as PNG bytes at ``dpi``: laid out at that dpi, then drawn once."""
    fig.set_dpi(dpi)
    engine = fig.get_layout_engine()
    if engine is not None:
        engine.execute(fig)
        fig.set_layout_engine(None)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, pil_kwargs=PNG_OPTIONS)
    return buf.getvalue()
