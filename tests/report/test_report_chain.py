"""End to end: ``ematk report`` on the measurement set in measurements/.

The files are the virtual Fig. 4 hammer test (``scripts/make_measurements.py``; the
truth is in ``measurements/truth.json``): an independent continuous Timoshenko-beam
solver with fractional-derivative mounts 1.6 and 1.2 mm off the declared positions,
so the identification model is not the one that made the data.  The chain (import, or
FRF estimation from the raw impacts, PolyMAX, the identification of ``ematk update``
with its defaults: Timoshenko, law chosen by BIC, positions fitted; comparison,
HTML/PDF) must land a report that a browser renders completely, with the identified
law, positions and support curve matching the truth: the true kbar(f) and eta(f) inside
the reported 95 % bands at most one-third-octave centres and within 4 band half-widths
everywhere, every law parameter and R and the positions within 3 standard errors.  The
model carries the file's exponential window and the 4 g roving accelerometer (from the
file: ID line 4 of the FRF datasets, or of the response records of
``beam_fig4_time.uff``).
"""

from __future__ import annotations

import base64
import contextlib
import io
import json
import re
from pathlib import Path

import pytest

from ematk.cli import main

from ._browser import probe_html, require_chromium

MEAS = Path(__file__).resolve().parents[2] / "measurements"
TRUTH = json.loads((MEAS / "truth.json").read_text())["supports"]
ACC_MASS = json.loads((MEAS / "truth.json").read_text())["accelerometer_mass_kg"]

EXPECTED_TABLES = ["test_description", "geometry", "coherence_summary", "test_modes", "modal_comparison",
                   "model_modes", "parameters", "correlation", "fit_summary", "residuals",
                   "isolator_model", "chi2_bands", "isolator_params", "law_scores", "iso10846"]
FILES = ["beam_fig4_frf.uff", "beam_fig4_time.uff"]
EXPECTED_FIGURES = ["coherence", "stabilization", "frf_realimag", "frf_magphase", "frf_channels", "residuals",
                    "mode_shapes", "complex_plane", "support_curve", "support_magnitude"]


@pytest.fixture(scope="module", params=FILES)
def chain(request, tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    buf = io.StringIO()
    args = ["report", str(MEAS / request.param), "--window-tau", "0.2", "--out", str(out), "--pdf", "--json"]
    with contextlib.redirect_stdout(buf):
        rc = main(args)
    # no timing assertion here (issue 16): the report's run time is measured by the benchmarks
    return rc, json.loads(buf.getvalue()), out, request.param


def test_cli_json_and_files(chain):
    rc, js, out, _ = chain
    assert rc == 0
    assert js["report"] == str(out / "report.html") and js["pdf"] == str(out / "report.pdf")
    assert sorted(p.rsplit("/", 1)[1] for p in js["pngs"]) == sorted(f"{n}.png" for n in EXPECTED_FIGURES)
    assert (out / "report.pdf").read_bytes()[:5] == b"%PDF-"
    # the identified support stiffness at the reference frequency (100 Hz) within 1 % of the truth
    import numpy as np

    sc = js["isolator"]["support_curve"]
    kbar_ref = np.interp(np.log(TRUTH["reference_f_hz"]), np.log(sc["f_hz"]), sc["kbar"])
    assert abs(kbar_ref - TRUTH["kbar"]) / TRUTH["kbar"] < 0.01, (kbar_ref, TRUTH["kbar"])
    assert all(v["stderr"] > 0 for v in js["isolator"]["params"].values())
    # the paired modes below 1 kHz (where the supports act) agree with the updated model
    low = [m for m in js["modes"] if m["f_test_hz"] < 1000]
    assert len(low) >= 4
    # the true structure (truth.json) has a close, heavily damped pair at 73.7 / 77.9 Hz (eta 0.05 /
    # 0.16) that the test's modal fit sees as one mode: its shape mixes both, so no MAC check there
    f_true = np.asarray(json.loads((MEAS / "truth.json").read_text())["modes_bare_structure"]["f_hz"])
    for m in low:
        assert abs(m["f_model_hz"] - m["f_test_hz"]) / m["f_test_hz"] < 0.01
        near = np.sum(np.abs(f_true - m["f_test_hz"]) < 0.1 * m["f_test_hz"])
        if near == 1:
            assert m["mac"] > 0.9, m


def test_standard_errors_cover_the_truth(chain):
    """The identified law, positions and curve hold the truth: the reported uncertainty is not overconfident."""
    import numpy as np

    _, js, _, name = chain
    assert js["accelerometer_mass_kg"] == ACC_MASS
    assert js["accelerometer_mass_source"] == "file"
    assert js["success"] is True and js["fit_ok"] is True
    iso = js["isolator"]
    assert iso["beam_theory"] == "timoshenko" and iso["support_law"] == "fractional"
    assert iso["adequate"] is True, iso["adequacy"]
    # law parameters (kbar here is the law's static stiffness k0 L^3/EI), R and positions: |z| <= 3
    law = TRUTH["law"]
    scale = TRUTH["kbar"] / TRUTH["k_t_N_per_m"]  # kbar per N/m (L^3 / EI)
    truth = {"kbar": law["k0"] * scale, "d": law["d"], "tau": law["tau"], "alpha": law["alpha"],
             "R": TRUTH["R"], "x1": TRUTH["x_supports_m"][0], "x2": TRUTH["x_supports_m"][1]}
    for p, t in truth.items():
        got = iso["params"][p]
        z = (got["value"] - t) / got["stderr"]
        assert abs(z) <= 3.0, (p, got, t, z)
    # the curve users read, at the one-third-octave centres of truth.json
    sc, tc = iso["support_curve"], TRUTH["curve"]
    f_id = np.asarray(sc["f_hz"])
    f_t = np.asarray(tc["f_hz"])
    inside = (f_t >= f_id[0]) & (f_t <= f_id[-1])
    assert inside.sum() >= 15
    for key in ("kbar", "eta"):
        lo, hi = np.asarray(sc[f"{key}_ci95"]).T
        val = np.interp(np.log(f_t[inside]), np.log(f_id), np.asarray(sc[key]))
        lo_t = np.interp(np.log(f_t[inside]), np.log(f_id), lo)
        hi_t = np.interp(np.log(f_t[inside]), np.log(f_id), hi)
        truth_v = np.asarray(tc[key])[inside]
        covered = (truth_v >= lo_t) & (truth_v <= hi_t)
        assert covered.mean() >= 0.8, (key, covered)
        half = 0.5 * (hi_t - lo_t)
        assert np.all(np.abs(val - truth_v) <= 4 * half), (key, val, truth_v, half)


def _expected_tables(name):
    if name.endswith("_time.uff"):  # FRFs estimated from the raw impacts: rejected impacts are known
        return EXPECTED_TABLES[:3] + ["rejected_impacts"] + EXPECTED_TABLES[3:]
    return EXPECTED_TABLES


def test_html_tables_images(chain):
    _, js, out, name = chain
    text = (out / "report.html").read_text(encoding="utf-8")
    assert re.findall(r'data-table="([^"]+)"', text) == _expected_tables(name)
    assert re.findall(r'data-figure="([^"]+)"', text) == EXPECTED_FIGURES
    srcs = re.findall(r'<img src="([^"]+)"', text)
    assert len(srcs) == len(EXPECTED_FIGURES)
    for src, name in zip(srcs, EXPECTED_FIGURES):
        assert src.startswith("data:image/png;base64,")
        raw = base64.b64decode(src.split(",", 1)[1], validate=True)
        assert raw == (out / f"{name}.png").read_bytes()
    assert "http://" not in text and "https://" not in text and "<script" not in text
    # identified values appear in the parameters table with the JSON's numbers
    assert f"{js['params']['kbar']['value']:.5g}" in text


def test_report_in_browser(chain):
    exe = require_chromium()
    _, _, out, name = chain
    seen = probe_html(out / "report.html", exe)
    assert len(seen["images"]) == len(EXPECTED_FIGURES)
    assert all(im["loaded"] and im["w"] > 200 and im["h"] > 100 for im in seen["images"]), seen["images"]
    assert [t["name"] for t in seen["tables"]] == _expected_tables(name)
    assert all(t["rows"] >= 2 for t in seen["tables"])


def test_bad_input_is_a_clean_error(tmp_path, capsys):
    bad = tmp_path / "missing.unv"
    assert main(["report", str(bad), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "missing.unv" in err and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []


def test_time_file_without_window_names_the_flag(capsys, tmp_path):
    """The raw impacts of the simulated test do not decay within the record: without an
    exponential window every impact is rejected, and the message says which flag to give."""
    rc = main(["report", str(MEAS / "beam_fig4_time.uff"), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert rc == 2
    assert "all 10 impacts were rejected" in err and "--window-tau 0.2" in err
    assert not (tmp_path / "out").exists()
