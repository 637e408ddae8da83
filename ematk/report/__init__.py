"""Test-versus-model reports and the plot functions of ematk.

This is the only package of ematk that uses matplotlib, and it imports it
lazily inside the functions: ``import ematk.report`` does not load
matplotlib.  Figures are :class:`matplotlib.figure.Figure` objects made
directly (Agg canvas, no pyplot, no change of global rc settings).

Plot functions (each takes ``ax=`` and returns a :class:`PlotResult`):
:func:`plot_frf_overlay`, :func:`plot_coherence`, :func:`plot_stabilization`,
:func:`plot_mode_shapes`, :func:`plot_complex_plane`, :func:`plot_sweep`, :func:`plot_sweep_panels`,
:func:`plot_residuals`.

Reports: :func:`build_report` (HTML, optional PDF) from a
:class:`ReportData`; :func:`comparison_document` makes the test-versus-model
report's content from a :class:`ComparisonInputs` (plain arrays, FRFs and
parameter rows, whatever produced them); :func:`run_report` runs the whole
chain on a lab file (import, modal fit, model update, comparison) and is what
``ematk report`` calls.  Exponentially windowed test FRFs are compared with
the model seen through the same window
(:class:`ematk.update.PaperBeamBuilder` ``window_tau``, taken from the file).

Example
-------
>>> from ematk.report import run_report                      # doctest: +SKIP
>>> run = run_report("measurements/beam_fig4_frf.uff", out_dir="report")
>>> print(run.summary())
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
    plot_sweep_panels,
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
    "plot_sweep_panels",
    "ReportData",
    "ReportFiles",
    "build_report",
    "render_html",
    "run_report",
    "ReportRun",
    "run_test_report",
    "ModalReportRun",
    "isolator_sections",
    "pair_modes",
    "ComparisonInputs",
    "ModeSet",
    "ParameterRow",
    "comparison_document",
]

_LAZY = {
    "ReportData": ".html",
    "ReportFiles": ".html",
    "build_report": ".html",
    "render_html": ".html",
    "pair_modes": ".compare",
    "run_report": ".pipeline",
    "ReportRun": ".pipeline",
    "run_test_report": ".test_report",
    "ModalReportRun": ".test_report",
    "isolator_sections": ".content",
    "ComparisonInputs": ".content",
    "ModeSet": ".content",
    "ParameterRow": ".content",
    "comparison_document": ".content",
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name], __name__), name)
    raise AttributeError(f"module 'ematk.report' has no attribute {name!r}")
