"""End to end: ``ematk report`` on a lab-like UFF file (synthetic, known truth).

The file is made by the exact beam model at known support values with 1 %
noise and written through ematk.io; the chain (import, PolyMAX, update,
comparison, HTML/PDF) must land a report that a browser renders completely,
with the identified values and the paired modes matching the truth.  (The
update's own accuracy against a different, non-inverse-crime model is tested
in tests/update; here the truth checks that the chain wires the right data
through.)
"""

from __future__ import annotations

import base64
import io
import json
import re

import numpy as np
import pytest

from ematk.cli import main

from ._browser import probe_html, require_chromium
from .conftest import TRUTH

EXPECTED_TABLES = ["test_description", "geometry", "coherence_summary", "test_modes", "modal_comparison",
                   "model_modes", "parameters", "correlation", "fit_summary", "residuals"]
EXPECTED_FIGURES = ["coherence", "stabilization", "frf_realimag", "frf_magphase", "residuals", "mode_shapes",
                    "complex_plane"]


@pytest.fixture(scope="module")
def chain(lab_file, tmp_path_factory, capsys_module=None):
    out = tmp_path_factory.mktemp("report")
    import contextlib

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        rc = main(["report", str(lab_file), "--out", str(out), "--pdf", "--json"])
    return rc, json.loads(buf.getvalue()), out


def test_cli_json_and_files(chain):
    rc, js, out = chain
    assert rc == 0
    assert js["report"] == str(out / "report.html") and js["pdf"] == str(out / "report.pdf")
    assert sorted(p.rsplit("/", 1)[1] for p in js["pngs"]) == sorted(f"{n}.png" for n in EXPECTED_FIGURES)
    assert (out / "report.pdf").read_bytes()[:5] == b"%PDF-"
    for name, true in TRUTH.items():
        got = js["params"][name]["value"]
        assert abs(got - true) / true < 0.01, (name, got, true)
        assert js["params"][name]["stderr"] > 0
    # the synthetic data hold 5 modes in 4..1000 Hz visible at the measured points
    assert len(js["modes"]) >= 4
    for m in js["modes"]:
        assert abs(m["f_model_hz"] - m["f_test_hz"]) / m["f_test_hz"] < 0.01
        assert m["mac"] > 0.9


def test_html_tables_images(chain):
    _, js, out = chain
    text = (out / "report.html").read_text(encoding="utf-8")
    assert re.findall(r'data-table="([^"]+)"', text) == EXPECTED_TABLES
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
    _, _, out = chain
    seen = probe_html(out / "report.html", exe)
    assert len(seen["images"]) == len(EXPECTED_FIGURES)
    assert all(im["loaded"] and im["w"] > 200 and im["h"] > 100 for im in seen["images"]), seen["images"]
    assert [t["name"] for t in seen["tables"]] == EXPECTED_TABLES
    assert all(t["rows"] >= 2 for t in seen["tables"])


def test_bad_input_is_a_clean_error(tmp_path, capsys):
    bad = tmp_path / "missing.unv"
    assert main(["report", str(bad), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "missing.unv" in err and "Traceback" not in err
    np.testing.assert_equal(list(tmp_path.iterdir()), [])
