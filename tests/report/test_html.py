"""HTML/PDF report builder: self-contained, escaped, every table and image present."""

from __future__ import annotations

import base64
import io
import re
from html.parser import HTMLParser

import numpy as np
import pytest

from ematk import DataError
from ematk.report import plots
from ematk.report.html import FigureBlock, Paragraph, ReportData, Section, Table, build_report, render_html

from ._browser import probe_html, require_chromium


class _Collector(HTMLParser):
    def __init__(self):
        super().__init__()
        self.imgs, self.tables, self.cells, self.links, self.scripts = [], [], [], [], 0
        self._in_cell = False

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "img":
            self.imgs.append(a)
        elif tag == "table":
            self.tables.append(a.get("data-table"))
        elif tag in ("td", "th"):
            self._in_cell = True
            self.cells.append("")
        elif tag == "script":
            self.scripts += 1
        for k in ("href", "src"):
            if k in a:
                self.links.append(a[k])

    def handle_endtag(self, tag):
        if tag in ("td", "th"):
            self._in_cell = False

    def handle_data(self, data):
        if self._in_cell:
            self.cells[-1] += data


def _doc(synthetic_frfs):
    test, model, _ = synthetic_frfs
    return ReportData(
        "Report <b>of</b> test & model",
        [
            Section(
                "Test",
                [
                    Paragraph('File: a<b>.unv & "quoted"'),
                    Table(
                        ["quantity", "value"],
                        [["name", "<script>alert(1)</script>"]],
                        caption="Test description",
                        name="description",
                    ),
                ],
            ),
            Section(
                "FRF",
                [
                    FigureBlock("frf_realimag", plots.plot_frf_overlay([test, model]).figure, "Re/Im"),
                    FigureBlock("coherence", plots.plot_coherence(test).figure, "Coherence"),
                ],
            ),
            Section(
                "Modes",
                [
                    Table(
                        ["r", "f test [Hz]", "f model [Hz]"],
                        [[1, 62.0, 61.0], [2, 240.0, 243.0]],
                        caption="Modal table",
                        name="modal_table",
                    )
                ],
            ),
        ],
        subtitle="synthetic",
    )


def test_html_self_contained_escaped_with_valid_pngs(synthetic_frfs, tmp_path):
    from matplotlib.image import imread

    doc = _doc(synthetic_frfs)
    files = build_report(doc, tmp_path / "out", pdf=True)
    text = files.html.read_text(encoding="utf-8")
    p = _Collector()
    p.feed(text)
    assert p.tables == ["description", "modal_table"]
    assert p.scripts == 0  # the injected "<script>" text is escaped
    assert "&lt;script&gt;alert(1)&lt;/script&gt;" in text
    assert "<b>of</b>" not in text and "Report &lt;b&gt;of&lt;/b&gt; test &amp; model" in text
    assert "<script>alert(1)</script>" in p.cells
    assert len(p.imgs) == 2
    # no external asset: only data: URIs and in-page anchors
    assert all(link.startswith("data:image/png;base64,") or link.startswith("#") for link in p.links)
    for img, png_file in zip(p.imgs, files.pngs):
        raw = base64.b64decode(img["src"].split(",", 1)[1], validate=True)
        assert raw[:8] == b"\x89PNG\r\n\x1a\n"
        arr = imread(io.BytesIO(raw))
        assert arr.ndim == 3 and arr.shape[0] > 50
        assert png_file.read_bytes() == raw  # the PNG next to the HTML is the embedded one
    assert sorted(f.name for f in files.pngs) == ["coherence.png", "frf_realimag.png"]
    pdf = files.pdf.read_bytes()
    assert pdf[:5] == b"%PDF-"
    # title page + 2 figures + 2 tables
    assert len(re.findall(rb"/Type\s*/Page[^s]", pdf)) == 5
    # no temp file left behind
    assert not [f for f in (tmp_path / "out").iterdir() if f.name.endswith(".tmp")]


def test_table_row_length_checked():
    with pytest.raises(DataError):
        Table(["a", "b"], [[1]])


def test_duplicate_figure_names_rejected(tmp_path):
    png = b"\x89PNG"
    doc = ReportData("t", [Section("s", [FigureBlock("a", png=png), FigureBlock("a", png=png)])])
    with pytest.raises(DataError, match="unique"):
        build_report(doc, tmp_path)


def test_render_html_has_toc_and_sections(synthetic_frfs):
    text = render_html(_doc(synthetic_frfs))
    assert text.startswith("<!DOCTYPE html>")
    assert text.count("<section") == 3 and '<a href="#s2-frf">' in text


def test_browser_loads_every_image_and_table(synthetic_frfs, tmp_path):
    exe = require_chromium()
    files = build_report(_doc(synthetic_frfs), tmp_path)
    seen = probe_html(files.html, exe)
    assert len(seen["images"]) == 2
    assert all(im["loaded"] and im["w"] > 100 for im in seen["images"]), seen
    assert [t["name"] for t in seen["tables"]] == ["description", "modal_table"]
    assert [t["rows"] for t in seen["tables"]] == [2, 3]
    np.testing.assert_equal(len(seen["tables"]), 2)


def test_browser_probe_detects_a_broken_image(tmp_path):
    """Control: the probe really sees a PNG that does not decode."""
    exe = require_chromium()
    good = plots.figure_png(plots.plot_sweep([1.0, 2.0], [1.0, 2.0], logx=False).figure, dpi=40)
    doc = ReportData("t", [Section("s", [FigureBlock("good", png=good), FigureBlock("bad", png=good[:40])])])
    files = build_report(doc, tmp_path)
    seen = probe_html(files.html, exe)
    assert [im["loaded"] for im in seen["images"]] == [True, False]
