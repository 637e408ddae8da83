"""Test-versus-model reports and the plot functions of ematk.

This is the only package of ematk that uses matplotlib, and it imports it
lazily inside the functions: ``import ematk.report`` does not load
matplotlib.  Figures are :class:`matplotlib.figure.Figure` objects made
directly (Agg canvas, no pyplot, no change of global rc settings).

Plot functions (each takes ``ax=`` and returns a :class:`PlotResult`):
:func:`plot_frf_overlay`, :func:`plot_coherence`, :func:`plot_stabilization`,
:func:`plot_mode_shapes`, :func:`plot_complex_plane`, :func:`plot_sweep`,
:func:`plot_residuals`.

Reports: :func:`build_report` (HTML, optional PDF) from a
:class:`ReportData`, and :func:`run_report` for the whole chain on a lab file
(import, modal fit, model update, comparison).
"""

from __future__ import annotations

from typing import Any

from .plots import (
    PlotResult,
    figure_png,
    frf_trace,
    plot_coherence,
    plot_complex_plane,
    plot_frf_overlay,
    plot_mode_shapes,
    plot_residuals,
    plot_stabilization,
    plot_sweep,
)

__all__ = [
    "PlotResult",
    "figure_png",
    "frf_trace",
    "plot_coherence",
    "plot_complex_plane",
    "plot_frf_overlay",
    "plot_mode_shapes",
    "plot_residuals",
    "plot_stabilization",
    "plot_sweep",
    "ReportData",
    "ReportFiles",
    "build_report",
    "render_html",
    "run_report",
    "pair_modes",
]

_LAZY = {
    "ReportData": ".html",
    "ReportFiles": ".html",
    "build_report": ".html",
    "render_html": ".html",
    "pair_modes": ".compare",
    "run_report": ".pipeline",
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name], __name__), name)
    raise AttributeError(f"module 'ematk.report' has no attribute {name!r}")
