"""Figures through matplotlib's object API: no pyplot, so no backend to select before the
imports and no global figure state to close.  Every figure of the project is made by
:func:`subplots` and written by :func:`save_png` (one owner of the PNG settings)."""

from __future__ import annotations

from pathlib import Path

import matplotlib
from matplotlib.figure import Figure

__all__ = ["subplots", "save_png", "colormap", "PNG_DPI"]

#: Resolution of the report figures, dots per inch.
PNG_DPI = 110


def subplots(
    nrows: int = 1, ncols: int = 1, *, figsize: tuple[float, float], constrained_layout: bool = False, **kwargs
):
    """A new figure (``figsize`` in inches) and its axes, as ``pyplot.subplots`` returns them:
    one Axes for 1 x 1, else an array of Axes (``kwargs`` go to ``Figure.subplots``)."""
    fig = Figure(figsize=figsize, layout="constrained" if constrained_layout else None)
    return fig, fig.subplots(nrows, ncols, **kwargs)


def save_png(fig: Figure, path: str | Path, *, dpi: int = PNG_DPI, **kwargs) -> None:
    """Write ``fig`` as a PNG without the software tag (the bytes depend on the figure only)."""
    fig.savefig(path, dpi=dpi, metadata={"Software": None}, **kwargs)


def colormap(name: str):
    """The registered colormap ``name`` (e.g. "viridis")."""
    return matplotlib.colormaps[name]
