"""The comparison document built from plain inputs: every section, table and figure."""

from __future__ import annotations

import numpy as np

from ematk.report.compare import band_metrics
from ematk.report.content import ComparisonInputs, ModeSet, ParameterRow, comparison_document, fmt
from ematk.report.html import FigureBlock, Table, build_report

from ._browser import probe_html, require_chromium


def _inputs(synthetic_frfs):
    test, model, modes = synthetic_frfs
    x = np.linspace(0, 0.9144, 50)
    n_model = 4
    W = np.stack([np.sin((r + 1) * np.pi * x / x[-1]) * (1 + 0.05j * r) for r in range(n_model)], 1)
    U = 0.1 * np.stack([np.cos((r + 1) * np.pi * x / x[-1]) for r in range(n_model)], 1)
    test_modes = ModeSet([62.2, 239.0, 531.0], [0.031, 0.021, 0.016], f_std=[0.1, 0.2, 0.3],
                         eta_std=[1e-3, 1e-3, 2e-3], label="test")
    model_modes = ModeSet([61.0, 243.0, 525.0, 900.0], [0.03, 0.02, 0.015, 0.01], label="model")
    mac = np.array([[0.99, 0.1, 0.0, 0.0], [0.1, 0.97, 0.0, 0.1], [0.0, 0.1, 0.95, 0.2]])
    bands = [("5–200 Hz", *band_metrics(test.f, test.data[:, 0, 0], model.f, 1.3 * model.data[:, 0, 0],
                                        [(5, 200)]),
              band_metrics(test.f, test.data[:, 0, 0], model.f, model.data[:, 0, 0], [(5, 200)])[0])]
    stab = {"order": np.array([2, 4, 4]), "f_hz": np.array([62.0, 62.1, 240.0]), "status": np.array([0, 3, 1])}
    return ComparisonInputs(
        test=test, source="synthetic.unv", channel=("3Z+", "1Z+"), initial=model.replace(data=1.3 * model.data),
        updated=model, test_modes=test_modes, model_modes=model_modes, initial_modes=model_modes, mac=mac,
        params=[ParameterRow("kbar", 34.2, 0.3, initial=10.0, ci=(33.6, 34.8), ci_level=0.95, truth=34.0),
                ParameterRow("R", 7.1, 0.1, initial=5.0), ParameterRow("theta", 45.0, None, vary=False, unit="deg")],
        correlation=(["kbar", "R"], np.array([[1.0, 0.4], [0.4, 1.0]])), bands=bands, stabilization=stab,
        shape_x=x, shape_u=U, shape_w=W, rejected_impacts=[{"point": 3, "impact": 4, "reason": "double hit"}],
        method="PolyMAX", model_description="paper beam", warnings=["R and kbar correlated"],
        fit_summary=[("nfev", "42")], notes=["Simulated data."],
    )


def test_document_has_every_table_and_figure(synthetic_frfs, tmp_path):
    doc = comparison_document(_inputs(synthetic_frfs))
    names = [t.name for t in doc.tables()]
    for expected in ("test_description", "coherence_summary", "rejected_impacts", "test_modes",
                     "modal_comparison", "model_modes", "parameters", "correlation", "fit_summary", "residuals"):
        assert expected in names
    figs = [f.name for f in doc.figures()]
    assert figs == ["coherence", "stabilization", "frf_realimag", "frf_magphase", "residuals", "mode_shapes",
                    "complex_plane"]
    comp = next(t for t in doc.tables() if t.name == "modal_comparison")
    assert [r[0] for r in comp.rows] == ["1 ↔ 1", "2 ↔ 2", "3 ↔ 3"]
    # % difference computed from the inputs: (61 - 62.2) / 62.2
    assert comp.rows[0][3] == f"{100 * (61.0 - 62.2) / 62.2:+.2f} %"
    params = next(t for t in doc.tables() if t.name == "parameters")
    assert params.rows[0][6] == "[33.6, 34.8]" and params.columns[6] == "95 % CI"
    assert params.rows[2][0] == "theta (fixed)"
    # overlay figure holds test, initial and updated traces
    frf_fig = next(f for f in doc.figures() if f.name == "frf_realimag").figure
    assert len(frf_fig.axes[0].get_lines()) == 3
    files = build_report(doc, tmp_path)
    assert len(files.pngs) == 7


def test_document_in_browser(synthetic_frfs, tmp_path):
    exe = require_chromium()
    doc = comparison_document(_inputs(synthetic_frfs))
    files = build_report(doc, tmp_path)
    seen = probe_html(files.html, exe)
    assert len(seen["images"]) == len(doc.figures())
    assert all(im["loaded"] for im in seen["images"])
    assert [t["name"] for t in seen["tables"]] == [t.name for t in doc.tables()]


def test_fmt():
    assert fmt(np.nan) == "–" and fmt(None) == "–"
    assert fmt(3) == "3" and fmt(62.123456, 5) == "62.123"
    assert fmt(1.5, percent=True) == "+1.50 %"
    assert fmt(1.23e-5) == "1.230e-05"
    assert isinstance(FigureBlock, type) and isinstance(Table, type)
