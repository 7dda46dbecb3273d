"""The Agg canvas: matplotlib imported on demand, figures written atomically."""

from __future__ import annotations

import os
import uuid
from pathlib import Path

MISSING_MATPLOTLIB = 'plotting needs matplotlib, which is not installed; pip install "terramech[plot]"'


def _matplotlib():
    """``(Figure, FigureCanvasAgg)``, or an ImportError that says how to install matplotlib."""
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError as error:
        raise ImportError(MISSING_MATPLOTLIB, name=error.name) from error
    return Figure, FigureCanvasAgg


def save_figure(figure, path) -> Path:
    """Write ``figure`` to ``path`` atomically and return the path.

    The image is written to a hidden temporary file beside ``path`` and moved over
    it with :func:`os.replace`, so a reader never sees a half-written file.  The
    format follows the suffix (``.png``, ``.svg``, ``.pdf``, ...).

    Raises
    ------
    ValueError
        The suffix is not a format matplotlib can write.
    OSError
        The file cannot be written (missing directory, no permission).
    """
    _, FigureCanvasAgg = _matplotlib()
    path = Path(path)
    canvas = FigureCanvasAgg(figure)
    fmt = path.suffix.lstrip(".").lower()
    supported = canvas.get_supported_filetypes()
    if fmt not in supported:
        raise ValueError(f"{str(path)!r}: cannot write a plot as {fmt or 'a file without a suffix'!r}; "
                         f"use one of {', '.join('.' + s for s in sorted(supported))}")
    temporary = path.with_name(f".{path.name}.{uuid.uuid4().hex}.tmp")
    try:
        with open(temporary, "xb") as stream:  # "x": never clobber; mode follows the umask
            figure.savefig(stream, format=fmt)
        os.replace(temporary, path)
    except BaseException:
        temporary.unlink(missing_ok=True)
        raise
    return path
