"""Campaign building blocks without a cluster: robust control limits, status, the results log, CSV, HTML."""

from __future__ import annotations

import argparse
import csv
import io
import json
import os

import numpy as np
import pytest

from ematk import DataError
from ematk.campaign import (
    ResultsLog,
    control_limits,
    default_options,
    expand_inputs,
    find_outliers,
    fit_status,
    normalise_options,
    options_sha256,
    read_results,
    summary_csv_text,
    summary_html,
)
from ematk.campaign.report import support_curve
from ematk.commands import update as update_cmd


def _row(name, kbar, gamma=0.12, status="ok", **kw):
    return {"file": name, "path": f"/x/{name}", "status": status,
            "params": {"kbar": {"value": kbar, "stderr": 0.01 * kbar}, "gamma": {"value": gamma, "stderr": 1e-4}},
            "band_hz": [100.0, 400.0], "frac_min": 0.999, "nfev": 10, **kw}


# ------------------------------------------------------------------------------ control limits
def test_control_limits_are_median_and_scaled_mad():
    v = [10.0, 10.2, 9.9, 10.1, 9.7, 30.0]
    centre, sigma, lo, hi = control_limits(v)
    # by hand: sorted 9.7 9.9 10.0 10.1 10.2 30 -> median 10.05; |dev| 0.35 .15 .05 .05 .15 19.95 -> MAD 0.15
    assert centre == pytest.approx(10.05)
    assert sigma == pytest.approx(1.4826 * 0.15, rel=1e-4)
    assert (lo, hi) == pytest.approx((10.05 - 3 * sigma, 10.05 + 3 * sigma))
    assert control_limits([1.0, 2.0]) is None  # too few values


def test_one_outlier_cannot_hide_itself():
    rows = [_row(f"f{i}", k) for i, k in enumerate([45.0, 45.2, 44.9, 45.1, 44.8, 60.0])]
    kbar = np.array([r["params"]["kbar"]["value"] for r in rows])
    # mean +- 3 std (not robust) would keep 60 inside its limits: the outlier widens them
    assert abs(60.0 - kbar.mean()) < 3 * kbar.std(ddof=1)
    assert find_outliers(rows) == {5: ["kbar"]}
    # identical files: no scatter, no outlier
    assert find_outliers([_row(f"f{i}", 45.0) for i in range(4)]) == {}
    # error rows take no part
    rows.append({"file": "bad", "path": "/x/bad", "status": "error", "error": "boom"})
    assert find_outliers(rows) == {5: ["kbar"]}


def test_fit_status_reads_every_adequacy_key():
    assert fit_status({"fit_ok": True, "poor_fit": False}) == "ok"
    assert fit_status({"fit_ok": False, "poor_fit": True}) == "inadequate"
    assert fit_status({"poor_fit": True}) == "inadequate"
    assert fit_status({"fit_ok": True, "poor_fit": False, "adequate": False}) == "inadequate"
    assert fit_status({"fit_ok": True, "poor_fit": False, "adequate": True}) == "ok"


# --------------------------------------------------------------------------------- options
def test_default_options_are_the_update_parsers():
    p = argparse.ArgumentParser()
    update_cmd.add_arguments(p)
    ref = vars(p.parse_args(["f.uff"]))
    d = default_options()
    assert d == {k: v for k, v in ref.items() if k not in ("file", "json", "progress", "no_progress")}
    assert normalise_options({"band": (1.0, 2.0)})["band"] == [1.0, 2.0]
    with pytest.raises(DataError, match="unknown update option 'bandd'"):
        normalise_options({"bandd": [1, 2]})
    assert options_sha256(normalise_options({"band": (1.0, 2.0)})) == options_sha256(
        normalise_options({"band": [1.0, 2.0]}))
    assert options_sha256(default_options()) != options_sha256(normalise_options({"vary": "kbar"}))


def test_expand_inputs_order_duplicates_and_unmatched(tmp_path):
    for n in ("b.uff", "a.uff", "c.csv"):
        (tmp_path / n).write_text("x")
    files, unmatched = expand_inputs([str(tmp_path / "*.uff"), str(tmp_path / "a.uff"), str(tmp_path / "c.csv"),
                                      str(tmp_path / "*.h5"), str(tmp_path / "missing.uff")])
    assert [os.path.basename(p) for _, p in files] == ["a.uff", "b.uff", "c.csv", "missing.uff"]
    assert all(os.path.isabs(p) for _, p in files)
    assert unmatched == [str(tmp_path / "*.h5")]


# ------------------------------------------------------------------------------ results log
def test_results_log_tolerates_a_torn_line_and_compacts(tmp_path):
    log = ResultsLog(tmp_path)
    log.compact()
    log.append(_row("a", 45.0))
    log.append(_row("b", 46.0))
    log.append(_row("a", 47.0))  # supersedes the first row of a
    with open(log.path, "ab") as fh:  # a crash in the middle of the next append
        fh.write(b'{"file": "c", "path": "/x/c", "sta')
    rows = read_results(log.path)
    assert [r["file"] for r in rows] == ["a", "b", "a"]
    again = ResultsLog(tmp_path)
    assert again.rows["/x/a"]["params"]["kbar"]["value"] == 47.0
    again.compact(order=["/x/b"])
    lines = log.path.read_text().splitlines()
    assert [json.loads(x)["file"] for x in lines] == ["b", "a"]
    again.append(_row("c", 44.0))
    assert [r["file"] for r in read_results(log.path)] == ["b", "a", "c"]


# ----------------------------------------------------------------------------------- CSV/HTML
def test_summary_csv_is_one_flat_row_per_file():
    rows = [_row("a", 45.0), _row("b", 46.0, status="inadequate"),
            {"file": "bad", "path": "/x/bad", "status": "error", "error": "cannot read 'bad': no"}]
    table = list(csv.DictReader(io.StringIO(summary_csv_text(rows))))
    assert [t["file"] for t in table] == ["a", "b", "bad"]
    assert float(table[1]["kbar"]) == 46.0 and float(table[1]["kbar_stderr"]) == pytest.approx(0.46)
    assert float(table[0]["gamma"]) == 0.12 and table[1]["status"] == "inadequate"
    assert table[2]["kbar"] == "" and table[2]["error"] == "cannot read 'bad': no"
    assert float(table[0]["band_min_hz"]) == 100.0 and float(table[0]["band_max_hz"]) == 400.0


def test_support_curve_flat_today_and_the_curve_when_given():
    f, kb, eta = support_curve(_row("a", 45.0, gamma=0.12))
    np.testing.assert_array_equal(f, [100.0, 400.0])
    np.testing.assert_array_equal(kb, [45.0, 45.0])
    np.testing.assert_array_equal(eta, [0.12, 0.12])
    sc = {"f_hz": [10.0, 100.0, 1000.0], "kbar": [40.0, 45.0, 52.0], "eta": [0.1, 0.12, 0.15]}
    f, kb, eta = support_curve(_row("a", 45.0, support_curve=sc))
    np.testing.assert_array_equal(f, sc["f_hz"])
    np.testing.assert_array_equal(kb, sc["kbar"])
    np.testing.assert_array_equal(eta, sc["eta"])


def test_summary_html_escapes_and_flags_outliers():
    rows = [_row(f"f{i}", k) for i, k in enumerate([45.0, 45.2, 44.9, 45.1, 44.8])]
    rows.append(_row("<script>alert('x')</script>", 60.0))
    rows.append({"file": "<b>bad</b>", "path": "/x/bad", "status": "error", "error": "<img src=x onerror=y>"})
    page = summary_html(rows)
    assert "<script" not in page and "<b>bad" not in page and "<img src=x" not in page
    assert "&lt;script&gt;alert(&#x27;x&#x27;)&lt;/script&gt;" in page and "&lt;b&gt;bad&lt;/b&gt;" in page
    assert page.count("&#9888; outlier") == 1
    assert "http://" not in page and "https://" not in page
