"""What every plot function shares: :class:`PlotResult`, axes creation, PNG rendering, styles."""

from __future__ import annotations

import io as _io
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ...errors import DataError

__all__ = ["PlotResult", "figure_png"]

#: Line styles cycled over traces: test data first (markers, as the paper's
#: "+" for the experiment), models as lines.
_COLORS = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#17becf")
_DASHES = ("-", "--", "-.", ":")


@dataclass
class PlotResult:
    """What a plot function drew.

    Attributes
    ----------
    figure : matplotlib.figure.Figure
        The figure holding the axes.
    axes : tuple of matplotlib.axes.Axes
        The axes drawn into, in a fixed order documented by each function.
    lines : tuple of tuple of matplotlib.lines.Line2D
        ``lines[i]`` are the lines drawn in ``axes[i]``, in trace order.
    artists : dict
        Other artists by name (e.g. ``"colorbar"``, ``"legend"``).
    """

    figure: Any
    axes: tuple
    lines: tuple
    artists: dict = field(default_factory=dict)


def _new_axes(n: int, ax: Any, figsize: tuple[float, float], sharex: bool = True) -> tuple:
    """Return (figure, axes tuple of length n), creating a Figure if ax is None."""
    if ax is None:
        from matplotlib.figure import Figure

        fig = Figure(figsize=figsize, layout="constrained")
        axs = fig.subplots(n, 1, sharex=sharex, squeeze=False)[:, 0]
        return fig, tuple(axs)
    if hasattr(ax, "plot"):
        axs = (ax,)
    else:
        axs = tuple(np.ravel(np.asarray(ax, dtype=object)))
    if len(axs) != n:
        raise DataError(f"this plot needs {n} axes, got {len(axs)}")
    return axs[0].figure, axs


def figure_png(figure: Any, dpi: int = 100) -> bytes:
    """Render a matplotlib figure to PNG bytes (no file is written).

    Parameters
    ----------
    figure : matplotlib.figure.Figure
        Figure to render (rendered with the Agg canvas).
    dpi : int
        Resolution [dots per inch].

    Returns
    -------
    bytes
        The PNG file content (starts with ``b"\\x89PNG"``).
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    if figure.canvas is None or not isinstance(figure.canvas, FigureCanvasAgg):
        FigureCanvasAgg(figure)
    buf = _io.BytesIO()
    figure.savefig(buf, format="png", dpi=dpi)
    return buf.getvalue()


def _label_frequency_axes(a: Any, ylabel: str, f_range: tuple[float, float] | None, title: str | None) -> None:
    """Label, grid and limit a single axes with frequency on x.

    Parameters
    ----------
    a : Axes
        Axes to finish.
    ylabel : str
        Label of the y axis.
    f_range : (float, float) or None
        Frequency limits [Hz]; ``None`` keeps the automatic limits.
    title : str or None
        Axes title; empty or ``None`` sets none.
    """
    a.set_xlabel("frequency f [Hz]")
    a.set_ylabel(ylabel)
    a.grid(True, alpha=0.3)
    if f_range is not None:
        a.set_xlim(*f_range)
    if title:
        a.set_title(title)


def _get(obj: Any, *names: str) -> Any:
    for name in names:
        if isinstance(obj, Mapping) and name in obj:
            return obj[name]
        if hasattr(obj, name):
            return getattr(obj, name)
    return None
