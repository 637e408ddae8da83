"""End to end: ``ematk report`` on the measurement set in measurements/.

The files are the virtual Fig. 4 hammer test (``ematk simulate``; the true
support values are in ``measurements/truth.json``).  The chain (import, or
FRF estimation from the raw impacts, PolyMAX, window-aware update,
comparison, HTML/PDF) must land a report that a browser renders completely,
with the identified support values matching the truth: kbar and R within
1 %, gamma within 2 % (measured: 0.02 %, 0.01 %, 0.07 %), and the truth
inside 3 standard errors of each (measured z = (value - truth) / stderr:
kbar -1.38, R +0.93, gamma +1.94).  The model carries the file's exponential
window and the 4 g roving accelerometer (from the file: ID line 4 of the FRF
datasets, or of the response records of ``beam_fig4_time.uff``).  Without the mass the fit is overconfident:
kbar -4.8 and gamma +6.4 standard errors off.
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
TOL = {"kbar": 0.01, "R": 0.01, "gamma": 0.02}
ACC_MASS = json.loads((MEAS / "truth.json").read_text())["accelerometer_mass_kg"]

EXPECTED_TABLES = ["test_description", "geometry", "coherence_summary", "test_modes", "modal_comparison",
                   "model_modes", "parameters", "correlation", "fit_summary", "residuals"]
FILES = ["beam_fig4_frf.uff", "beam_fig4_time.uff"]
EXPECTED_FIGURES = ["coherence", "stabilization", "frf_realimag", "frf_magphase", "frf_channels", "residuals",
                    "mode_shapes", "complex_plane"]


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
    for name, tol in TOL.items():
        got, true = js["params"][name]["value"], TRUTH[name]
        assert abs(got - true) / true < tol, (name, got, true)
        assert js["params"][name]["stderr"] > 0
    # the paired modes below 1 kHz (where the supports act) agree with the updated model
    low = [m for m in js["modes"] if m["f_test_hz"] < 1000]
    assert len(low) >= 4
    for m in low:
        assert abs(m["f_model_hz"] - m["f_test_hz"]) / m["f_test_hz"] < 0.01
        assert m["mac"] > 0.9


def test_standard_errors_cover_the_truth(chain):
    """|value - truth| <= 3 standard errors: the reported uncertainty is not overconfident."""
    _, js, _, name = chain
    assert js["accelerometer_mass_kg"] == ACC_MASS
    assert js["accelerometer_mass_source"] == "file"
    assert js["success"] is True and js["fit_ok"] is True and js["frac"] > 0.9999
    for p in ("kbar", "R", "gamma"):
        got = js["params"][p]
        z = (got["value"] - TRUTH[p]) / got["stderr"]
        assert abs(z) <= 3.0, (p, got, TRUTH[p], z)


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
