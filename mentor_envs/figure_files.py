"""Figure files, for every figure the project draws (the envs' and the trainer's): a
figure on its own Agg canvas, and PNG files written through a temporary file renamed into
place, so that a half-written figure never stands under its name.

Figures are built with :class:`matplotlib.figure.Figure` on an Agg canvas, never through
``pyplot``: nothing needs a display, no global backend is changed, and figures are freed
when they go out of scope (no ``plt.close`` needed). matplotlib is imported on first use.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure

__all__ = ["SAVE_DPI", "new_figure", "save_figure", "save_frame"]

SAVE_DPI = 120


def new_figure(figsize: tuple[float, float] = (6.4, 4.8)) -> Figure:
    """A figure on its own Agg canvas (no pyplot, no display, no global state)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def save_figure(fig: Figure, path: str | Path | None) -> None:
    """Write ``fig`` to ``path`` (format from its suffix; ``None``: nothing), through a
    temporary file in the same folder renamed into place."""
    if path is not None:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        temporary = path.with_name(f".{path.stem}.partial{path.suffix}")
        try:
            fig.savefig(temporary, dpi=SAVE_DPI)
            os.replace(temporary, path)
        finally:
            temporary.unlink(missing_ok=True)


def save_frame(frame: Any, path: str | Path) -> Path:
    """Write an ``(H, W, 3)`` uint8 frame as PNG at ``path``, through a temporary file
    renamed into place; returns the path."""
    from matplotlib.image import imsave

    frame = np.asarray(frame)
    if frame.ndim != 3 or frame.shape[2] != 3 or frame.dtype != np.uint8:
        raise ValueError(f"frame must be an (H, W, 3) uint8 array, got {frame.dtype} {frame.shape}")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    temporary = path.with_name(f".{path.stem}.partial{path.suffix}")
    try:
        imsave(temporary, frame, format="png")
        os.replace(temporary, path)
    finally:
        temporary.unlink(missing_ok=True)
    return path
