"""Campaign summary with support curves: every file's kbar(f), eta(f), the median file's bands, and
L_k at one-third-octave centres in summary.csv and the control chart (no cluster needed)."""

from __future__ import annotations

import csv
import io
import json

import numpy as np
import pytest

from ematk.beam import Beam
from ematk.beam.laws import FractionalLaw
from ematk.campaign.report import (
    curves_figure,
    find_outliers,
    lk_names,
    median_curve_index,
    summary_csv_text,
    summary_html,
)
from ematk.campaign.results import LK_CENTRES_HZ, flat_row, iso_levels, lk_key
from ematk.update.curves import iso10846_rows, support_curve

BEAM = Beam.paper()
S = BEAM.flexural_stiffness_scale
NAMES = ["k0", "d", "tau", "alpha"]


def _row(i, kbar0, rng):
    law = FractionalLaw(k0=kbar0 * S, d=2.5 * (1 + 0.01 * rng.standard_normal()), tau=3e-4, alpha=0.4)
    sd = np.array([0.01 * law.k0, 0.02, 0.02 * law.tau, 0.005])
    cov = np.diag(sd**2)
    rec = {"file": f"f{i}.uff", "path": f"/lot/f{i}.uff", "status": "ok", "band_hz": [20.0, 3500.0],
           "params": {n: {"value": float(v), "stderr": float(s)} for n, v, s in zip(NAMES[:2], law.to_vector(), sd)},
           "support_law": law.to_dict(), "beam_theory": "timoshenko", "chi2_reduced": 1.02,
           "support_curve": support_curve(law, cov, NAMES, BEAM, band=(20.0, 3500.0), n_points=40),
           "iso10846": iso10846_rows(law, cov, NAMES, BEAM, 20.0, 3500.0)}
    return json.loads(json.dumps(rec))


@pytest.fixture(scope="module")
def rows():
    rng = np.random.default_rng(4)
    kbars = [40.0, 40.3, 39.8, 40.1, 39.9, 56.0]  # the last file: +3 dB stiffer
    out = [_row(i, k, rng) for i, k in enumerate(kbars)]
    out.append({"file": "old.uff", "path": "/lot/old.uff", "status": "ok", "band_hz": [100.0, 400.0],
                "params": {"kbar": {"value": 40.0, "stderr": 0.4}, "gamma": {"value": 0.12, "stderr": 1e-3}}})
    out.append({"file": "bad.uff", "path": "/lot/bad.uff", "status": "error", "error": "cannot read"})
    return out


def test_levels_at_the_chosen_centres_in_summary_csv(rows):
    cols = lk_names(rows)
    assert cols == [lk_key(c) for c in LK_CENTRES_HZ] and cols[0] == "L_k_63Hz_db"
    assert lk_key(31.5) == "L_k_31.5Hz_db"
    table = list(csv.DictReader(io.StringIO(summary_csv_text(rows))))
    assert [t["file"] for t in table] == [r["file"] for r in rows]
    r0 = rows[0]
    band = {r["f_nominal_hz"]: r for r in r0["iso10846"]}[1000.0]
    assert float(table[0]["L_k_1000Hz_db"]) == pytest.approx(band["L_k_db"], abs=1e-12)
    half = 0.5 * (band["L_k_ci95"][1] - band["L_k_ci95"][0])
    assert float(table[0]["L_k_1000Hz_db_stderr"]) == pytest.approx(half / 1.959963984540054, rel=1e-9)
    # |k| ~ k0 at fixed shape: the stiff file's level is 20 lg(56/40) = 2.92 dB above
    d = float(table[5]["L_k_1000Hz_db"]) - float(table[0]["L_k_1000Hz_db"])
    assert d == pytest.approx(20 * np.log10(56.0 / 40.0), abs=0.1)
    assert "L_k_1000Hz_db" in table[5]["outlier"] and "k0" in table[5]["outlier"]
    assert table[6]["L_k_1000Hz_db"] == "" and table[6]["kbar"] == "40.0" and table[7]["error"] == "cannot read"
    assert table[0]["support_law"] == "fractional" and table[0]["beam_theory"] == "timoshenko"
    # the flat row is the CSV's column source
    assert list(flat_row(rows[0], ["k0"], cols))[:9] == ["file", "status", "success", "fit_ok", "adequate", "k0",
                                                          "k0_stderr", cols[0], cols[0] + "_stderr"]
    assert iso_levels(rows[6]) == {}


def test_outliers_include_the_levels(rows):
    out = find_outliers(rows)
    assert set(out) == {5}
    assert {lk_key(c) for c in LK_CENTRES_HZ} <= set(out[5])


def test_curve_overlay_and_the_median_files_bands(rows):
    med = median_curve_index(rows)
    kmed = [np.median(rows[i]["support_curve"]["kbar"]) for i in range(6)]
    assert med == int(np.argsort(kmed)[2])  # lower median of six
    fig = curves_figure(rows)
    ax_k, ax_e = fig.axes
    assert len(ax_k.get_lines()) == 7  # six curves + the old file's flat line
    assert len(ax_k.collections) == 1 and len(ax_e.collections) == 1
    v = ax_k.collections[0].get_paths()[0].vertices
    band = np.array(rows[med]["support_curve"]["kbar_ci95"])
    assert v[:, 1].min() == pytest.approx(band[:, 0].min()) and v[:, 1].max() == pytest.approx(band[:, 1].max())
    page = summary_html(rows)
    assert page.count("data:image/png;base64,") == 2 and "http://" not in page and "https://" not in page
    assert "median file" in page and "outlier: L_k_1000Hz_db" in page and "L_k_&lt;f&gt;Hz_db" in page
