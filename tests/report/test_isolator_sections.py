"""Isolator sections of the report, rendered from an ``ematk update --json``-like object built with
ematk.update.curves (and from an older object without the new keys)."""

from __future__ import annotations

import json

import numpy as np

from ematk.beam import Beam
from ematk.beam.laws import FractionalLaw, eta_curve, kbar_curve, third_octave_centres
from ematk.report.content import ISOLATOR_KEYS, isolator_sections
from ematk.report.html import FigureBlock, ReportData, Table, render_html
from ematk.update.curves import iso10846_rows, support_curve

BEAM = Beam.paper()
S = BEAM.flexural_stiffness_scale


def _law():
    return FractionalLaw(k0=40.0 * S, d=2.5, tau=3e-4, alpha=0.4)


def _result():
    law = _law()
    sd = np.array([0.01 * law.k0, 0.02, 0.02 * law.tau, 0.005])
    cov = np.diag(sd**2)
    names = ["k0", "d", "tau", "alpha", "R"]
    cov5 = np.zeros((5, 5))
    cov5[:4, :4] = cov
    cov5[4, 4] = 0.04
    curve = support_curve(law, cov5, names, BEAM, band=(20.0, 3500.0), n_points=120, R=7.0)
    iso = iso10846_rows(law, cov5, names, BEAM, 20.0, 3500.0)
    result = {
        "success": True, "beam_theory": "timoshenko", "support_law": "fractional", "law": law.to_dict(),
        "adequate": False, "stderr_kind": "sandwich (cluster-robust)",
        "x_supports_m": [0.0512, 0.8631], "params": {"k0": {"value": law.k0, "stderr": sd[0]},
                                                      "R": {"value": 7.0, "stderr": 0.2}},
        "chi2_reduced": 3.21, "chi2_dof": 4000, "noise_source": "coherence",
        "chi2_bands": [{"frf": 0, "f_min": 20.0, "f_max": 400.0, "chi2": 410.0, "dof": 400, "chi2_reduced": 1.025,
                        "limit": 447.0, "ok": True},
                       {"frf": 0, "f_min": 400.0, "f_max": 3500.0, "chi2": 9000.0, "dof": 1500, "chi2_reduced": 6.0,
                        "limit": 1600.0, "ok": False}],
        "adequacy": {"adequate": False, "reasons": ["model inadequate: chi-square above the noise floor in 1 of 2 bands"]},
        "law_scores": [{"law": "hysteretic", "n_params": 2, "chi2": 15000.0, "chi2_reduced": 3.75, "bic": 15020.0,
                        "chosen": False},
                       {"law": "fractional", "n_params": 4, "chi2": 9410.0, "chi2_reduced": 2.35, "bic": 9445.5,
                        "chosen": True}],
        "support_curve": curve, "iso10846": iso,
    }
    return json.loads(json.dumps(result))  # exactly what the JSON would hold


def _doc(sections):
    return ReportData("isolator", sections)


def test_sections_render_every_table_and_figure_with_the_values():
    result = _result()
    secs = isolator_sections(result)
    doc = _doc(secs)
    names = [t.name for t in doc.tables()]
    assert names == ["isolator_model", "chi2_bands", "isolator_params", "law_scores", "iso10846"]
    assert [f.name for f in doc.figures()] == ["support_curve", "support_magnitude"]
    html = render_html(doc)
    iso = next(t for t in doc.tables() if t.name == "iso10846")
    rows = result["iso10846"]
    assert len(iso.rows) == len(rows) and rows
    for r, cells in zip(rows, iso.rows):
        assert cells[2] == f"{r['L_k_db']:.2f}" and f"{r['L_k_db']:.2f}" in html
        assert cells[3] == f"[{r['L_k_ci95'][0]:.2f}, {r['L_k_ci95'][1]:.2f}]"
    # 25 Hz band (22.4-28.2 Hz) is the first fully inside 20-3500 Hz, 3150 Hz (2818-3548) is not
    assert iso.rows[0][0] == "25" and iso.rows[-1][0] == "2500"
    scores = next(t for t in doc.tables() if t.name == "law_scores")
    assert scores.rows[1][-1] == "chosen" and scores.rows[0][5] == "5574.5" and scores.rows[1][5] == "0"
    assert scores.rows[0][3] == "3.75"
    chi = next(t for t in doc.tables() if t.name == "chi2_bands")
    assert chi.rows[1][2] == "6" and chi.rows[1][5] == "ABOVE the floor" and chi.rows[0][5] == "ok"
    assert "NOT adequate" in html and "chi-square above the noise floor in 1 of 2 bands" in html
    assert "x1 = 0.0512 m, x2 = 0.8631 m" in html and "timoshenko" in html and "fractional (k0 = " in html
    assert "sandwich (cluster-robust)" in html
    # the figure draws the curve and its band from the JSON
    fig = next(f for f in doc.figures() if f.name == "support_curve")
    ax_k = fig.figure.axes[0]
    np.testing.assert_allclose(ax_k.get_lines()[0].get_ydata(), result["support_curve"]["kbar"])
    band = ax_k.collections[0].get_paths()[0].vertices[:, 1]
    lo = np.array(result["support_curve"]["kbar_ci95"])[:, 0]
    assert np.isclose(band.min(), lo.min()) and np.all(lo < np.array(result["support_curve"]["kbar"]))
    assert "Not in this result" not in html


def test_truth_overlay_from_a_law_and_from_a_curve():
    result = _result()
    law = _law()
    truth = {"supports": {"law": law.to_dict()}, "beam": {"E_Pa": BEAM.E, "rho_kg_m3": BEAM.rho, "L_m": BEAM.L,
                                                          "A_m2": BEAM.A, "I_m4": BEAM.I}}
    doc = _doc(isolator_sections(result, truth=truth))
    tab = next(t for t in doc.tables() if t.name == "truth_comparison")
    c = third_octave_centres(20.0, 3500.0)
    assert len(tab.rows) == c.size
    # identified = truth here: every truth value lies in its band, and the truth column is the law's
    assert all(r[4] == "yes" and r[8] == "yes" for r in tab.rows)
    np.testing.assert_allclose([float(r[3]) for r in tab.rows], kbar_curve(law, c, BEAM), rtol=1e-3)
    fig = next(f for f in doc.figures() if f.name == "support_curve").figure
    np.testing.assert_allclose(fig.axes[1].get_lines()[1].get_ydata(), eta_curve(law, c))
    # a curve at the centres, shifted by 20 %: outside the band
    curve = {"f_hz": c.tolist(), "kbar": (1.2 * kbar_curve(law, c, BEAM)).tolist(), "eta": eta_curve(law, c).tolist()}
    tab = next(t for t in _doc(isolator_sections(result, truth={"curve": curve})).tables()
               if t.name == "truth_comparison")
    assert all(r[4] == "NO" and r[8] == "yes" for r in tab.rows)
    # an unreadable truth is said, not raised
    html = render_html(_doc(isolator_sections(result, truth={"note": "nothing"})))
    assert "Truth not shown" in html


def test_older_json_without_the_new_keys_says_what_is_missing():
    old = {"success": True, "params": {"kbar": {"value": 45.1, "stderr": 0.1}}, "frac": 0.99,
           "x_supports_m": [0.05, 0.8644]}
    secs = isolator_sections(old)
    html = render_html(_doc(secs))
    for key in ("beam_theory", "support_law", "law_scores", "support_curve", "iso10846", "chi2_reduced"):
        assert key in html
    assert html.count("Not in this result") >= 4
    assert not any(isinstance(b, FigureBlock) for s in secs for b in s.blocks)
    params = next(b for s in secs for b in s.blocks if isinstance(b, Table) and b.name == "isolator_params")
    assert params.rows == [["kbar", "45.1", "0.1", "0.22 %"]]
    assert set(ISOLATOR_KEYS) >= {"support_curve", "iso10846", "law_scores"}
    # a partial curve (no bands), None entries (JSON NaN) and an empty ISO list render too
    part = dict(old, support_curve={"f_hz": [10.0, 100.0, 1000.0], "kbar": [40.0, None, 44.0]}, iso10846=[])
    html = render_html(_doc(isolator_sections(part)))
    assert "support_curve.eta" in html and "No one-third-octave band lies fully inside" in html
    assert "No ematk update result" in render_html(_doc(isolator_sections(None)))
