"""Plot functions of ematk (matplotlib, imported lazily).

Modules: :mod:`~ematk.report.plots.frf` (FRF overlays, coherence, residuals),
:mod:`~ematk.report.plots.modes` (stabilisation, mode shapes, complex plane),
:mod:`~ematk.report.plots.sweep` (parameter sweeps), :mod:`~ematk.report.plots.support` (support curves
kbar(f), eta(f), |k_t|(f) with bands); every name is re-exported here.

Every function follows the style of python-control's ``ctrlplot``: it takes
an optional ``ax=`` (one :class:`matplotlib.axes.Axes` or a sequence of them,
as many as the plot needs), draws into it, and returns a small
:class:`PlotResult` holding the figure, the axes and the drawn lines, so that
callers (and tests) can restyle or check the data.

Without ``ax`` a new :class:`matplotlib.figure.Figure` is created directly
(no ``pyplot``, no global state, no GUI backend): the figure can be saved
with :func:`figure_png` or shown in a notebook by evaluating
``result.figure``.

The functions accept the shared contracts (:class:`ematk.FRF`) and plain
numpy arrays, so they do not depend on the modal or beam packages.

Examples
--------
>>> import numpy as np
>>> from ematk.report.plots import plot_frf_overlay
>>> f = np.linspace(1.0, 100.0, 50)
>>> H = 1.0 / (1e4 * (1 + 0.05j) - (2 * np.pi * f) ** 2)
>>> res = plot_frf_overlay([(f, H)], ["model"], style="magphase")
>>> len(res.axes), len(res.lines[0])
(2, 1)
"""

from __future__ import annotations

from ._base import _COLORS, _DASHES, PlotResult, _get, _label_frequency_axes, _new_axes, figure_png  # noqa: F401
from .frf import _ylabel, frf_trace, plot_coherence, plot_frf_channels, plot_frf_overlay, plot_residuals  # noqa: F401
from .modes import (  # noqa: F401
    _shape_arrays,
    _stab_long_format,
    _status_codes,
    plot_complex_plane,
    plot_mode_shapes,
    plot_stabilization,
)
from .support import curve_arrays, plot_stiffness_magnitude, plot_support_curve
from .sweep import plot_sweep, plot_sweep_panels

__all__ = [
    "PlotResult",
    "figure_png",
    "frf_trace",
    "plot_frf_overlay",
    "plot_coherence",
    "plot_frf_channels",
    "plot_stabilization",
    "plot_mode_shapes",
    "plot_complex_plane",
    "plot_sweep",
    "plot_sweep_panels",
    "plot_residuals",
    "plot_support_curve",
    "plot_stiffness_magnitude",
    "curve_arrays",
]
