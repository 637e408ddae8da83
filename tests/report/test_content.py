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
    W = np.stack([np.sin((r + 1) * np.pi * x / x[-1]) * (1 + 0.05j * r) for r in range(n_model)])  # (n_model, n_x)
    U = 0.1 * np.stack([np.cos((r + 1) * np.pi * x / x[-1]) for r in range(n_model)])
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


def _paragraphs(doc):
    from ematk.report.html import Paragraph

    return [b.text for s in doc.sections for b in s.blocks if isinstance(b, Paragraph)]


def _description_rows(doc):
    return {r[0]: r[1] for r in next(t for t in doc.tables() if t.name == "test_description").rows}


def test_rejected_impact_count_without_details_and_blank_fields(synthetic_frfs):
    inp = _inputs(synthetic_frfs)
    # as read from a UFF processing line "... rejected=10": only the count is known
    meta = {"name": "bar test", "date": "NONE", "operator": "  ", "n_rejected_impacts": 10}
    inp.test = inp.test.replace(metadata=meta)
    inp.rejected_impacts = []
    doc = comparison_document(inp)
    paras = _paragraphs(doc)
    assert "10 impacts were rejected during acquisition (details not in the FRF file)." in paras
    assert not any("none recorded" in p for p in paras)
    assert "rejected_impacts" not in [t.name for t in doc.tables()]
    rows = _description_rows(doc)
    assert "date" not in rows and "operator" not in rows  # "NONE" / blank values are omitted
    assert rows["name"] == "bar test" and rows["n_rejected_impacts"] == "10"
    # one impact, zero impacts, and no information at all
    for n, text in [(1, "1 impact was rejected during acquisition (details not in the FRF file)."),
                    (0, "No impacts were rejected during acquisition (count recorded in the FRF file)."),
                    (None, "Rejected impacts: none recorded in the file's metadata (neither a list nor a count).")]:
        inp.test = inp.test.replace(metadata={} if n is None else {"n_rejected_impacts": n})
        assert text in _paragraphs(comparison_document(inp))
    # an itemised list still gives the table
    inp.rejected_impacts = [{"point": 3, "impact": 4, "reason": "double hit"}]
    assert "rejected_impacts" in [t.name for t in comparison_document(inp).tables()]


def test_test_modes_zeta_consistent_with_window_corrected_eta(synthetic_frfs):
    from ematk.modal.poles import f_eta_from_lambda2, lambda2_from_omega_pole, omega_pole_from_fn_zeta

    inp = _inputs(synthetic_frfs)
    # fitted (windowed) viscous modes: eta and zeta of the same apparent pole
    zeta_fit = np.array([0.02, 0.015, 0.012])
    f_fit, eta_fit = f_eta_from_lambda2(lambda2_from_omega_pole(omega_pole_from_fn_zeta([62.3, 239.1, 531.0],
                                                                                        zeta_fit)))
    eta_corr = eta_fit - np.array([0.004, 0.003, 0.002])  # as the chain's window correction leaves it
    inp.test_modes = ModeSet(f_fit, eta_corr, zeta=zeta_fit, label="test")
    inp.window_tau = 0.5
    table = next(t for t in comparison_document(inp).tables() if t.name == "test_modes")
    zeta_col = table.columns.index("ζ [-]")
    shown = np.array([float(r[zeta_col]) for r in table.rows])
    # independent reference: viscous ratio of lambda^2 = omega^2 (1 + i eta) is Im sqrt / |sqrt|
    lam = (2 * np.pi * f_fit) ** 2 * (1 + 1j * eta_corr)
    ref = np.sqrt(lam).imag / np.abs(np.sqrt(lam))
    np.testing.assert_allclose(shown, ref, rtol=2e-3)  # 3 significant digits
    assert np.all(np.abs(shown - zeta_fit) > 8e-4)  # not the uncorrected fitted zeta
    assert "corrected" in table.caption and "ζ" in table.caption
    # without a window the fitted zeta is shown as is
    inp.window_tau = None
    table = next(t for t in comparison_document(inp).tables() if t.name == "test_modes")
    assert [r[zeta_col] for r in table.rows] == [fmt(z, 3) for z in zeta_fit]
    assert "no exponential-window correction" in table.caption


def test_test_modes_missing_std_shown_as_na_with_footnote(synthetic_frfs):
    inp = _inputs(synthetic_frfs)
    inp.test_modes = ModeSet([62.2, 239.0], [0.031, 0.021], f_std=[0.1, np.nan], eta_std=[np.nan, np.nan],
                             zeta=[0.0155, 0.0105], mpc=[0.99, 0.98], label="test")
    inp.mac = None  # the fixture's MAC is for its three test modes
    doc = comparison_document(inp)
    table = next(t for t in doc.tables() if t.name == "test_modes")
    cols = table.columns
    assert table.rows[0][cols.index("σ(f) [Hz]")] == "0.1"
    assert table.rows[1][cols.index("σ(f) [Hz]")] == "n/a"
    assert [r[cols.index("σ(η) [-]")] for r in table.rows] == ["n/a", "n/a"]
    assert not any("–" in str(c) for r in table.rows for c in r)
    notes = [p for p in _paragraphs(doc) if p.startswith("n/a in")]
    assert len(notes) == 1 and "σ(f) and σ(η)" in notes[0] and "standard deviation" in notes[0]
    # all uncertainties present: no footnote
    inp.test_modes = ModeSet([62.2], [0.031], f_std=[0.1], eta_std=[1e-3], zeta=[0.0155], mpc=[0.99])
    assert not any(p.startswith("n/a") for p in _paragraphs(comparison_document(inp)))


def test_mode_sets_and_model_shapes_are_rows_with_the_old_layout_recognised():
    """ModeSet.shapes (n, n_dof) and ComparisonInputs.shape_u/shape_w (n_model, n_x): rows are modes."""
    import pytest

    from ematk.modal import ModalTable, lambda2_from_f_eta

    phi = np.array([[1.0, 0.3], [0.5, -1.0], [0.2, 0.8]])  # a table's (n_dof = 3, n_modes = 2)
    t = ModalTable(lambda2=lambda2_from_f_eta([10.0, 30.0], 0.01), shapes=phi, dofs=["1Z+", "2Z+", "3Z+"])
    ms = ModeSet.from_table(t)
    np.testing.assert_array_equal(ms.shapes, phi.T)
    np.testing.assert_array_equal(ModeSet([10.0, 30.0], [0.01, 0.01], shapes=phi.T).shapes, phi.T)
    with pytest.warns(DeprecationWarning):  # (3, 2) for 2 modes: only the old layout fits
        np.testing.assert_array_equal(ModeSet([10.0, 30.0], [0.01, 0.01], shapes=phi).shapes, phi.T)
    x = np.linspace(0.0, 1.0, 9)
    W = np.stack([np.sin((r + 1) * np.pi * x) for r in range(2)])  # (2, 9)
    with pytest.warns(DeprecationWarning):
        inp = ComparisonInputs(test=None, shape_x=x, shape_u=0.1 * W.T, shape_w=W.T)
    np.testing.assert_array_equal(inp.shape_w, W)
    inp = ComparisonInputs(test=None, shape_x=x, shape_u=0.1 * W, shape_w=W)
    np.testing.assert_array_equal(inp.shape_u, 0.1 * W)
