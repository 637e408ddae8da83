"""Self-contained HTML (and PDF) reports.

A report is a :class:`ReportData`: a title, and a list of :class:`Section`
objects holding :class:`Paragraph`, :class:`Table` and :class:`FigureBlock`
blocks.  :func:`render_html` turns it into one HTML string with inline CSS
and every figure embedded as a base64 PNG (no external asset: the file opens
from a USB stick); :func:`build_report` writes that HTML, each figure as a
PNG next to it and, optionally, a multi-page PDF of the same figures and
tables (matplotlib's ``PdfPages``).  Every text is HTML-escaped.

Examples
--------
>>> from ematk.report.html import ReportData, Section, Table, render_html
>>> doc = ReportData("Demo", [Section("Modes", [Table(["r", "f [Hz]"], [["1", "62.1"]])])])
>>> "<table" in render_html(doc)
True
"""

from __future__ import annotations

import base64
import datetime as _dt
import html as _html
import io as _io
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import DataError, EmatkError
from ..io import check_not_input, write_bytes, write_text
from .plots import figure_png

__all__ = [
    "Paragraph",
    "Table",
    "FigureBlock",
    "Widget",
    "Section",
    "ReportData",
    "ReportFiles",
    "render_html",
    "render_pdf",
    "build_report",
    "report_paths",
    "check_report_outputs",
]


@dataclass
class Paragraph:
    """A paragraph of plain text (escaped on output)."""

    text: str
    css_class: str = ""


@dataclass
class Table:
    """A table of already formatted cells.

    Attributes
    ----------
    columns : sequence of str
        Header cells.
    rows : sequence of sequence
        Body rows; each cell is converted with ``str``.
    caption : str
        Caption shown above the table.
    name : str
        Identifier (HTML ``id`` and ``data-table`` attribute).
    """

    columns: Sequence[str]
    rows: Sequence[Sequence[Any]]
    caption: str = ""
    name: str = ""

    def __post_init__(self) -> None:
        n = len(self.columns)
        for i, row in enumerate(self.rows):
            if len(row) != n:
                raise DataError(
                    f"table {self.name or self.caption!r}: row {i} has {len(row)} cells, expected {n}"
                )


@dataclass
class FigureBlock:
    """A matplotlib figure (or ready PNG bytes) with a file name and caption.

    Attributes
    ----------
    name : str
        File stem of the PNG written next to the HTML (sanitised to
        ``[A-Za-z0-9_-]``).
    figure : matplotlib.figure.Figure or None
        The figure; rendered once at ``dpi``.
    caption : str
        Caption under the image.
    png : bytes or None
        Ready PNG content (used instead of rendering ``figure``).
    dpi : int
        Resolution used to render [dots per inch].
    """

    name: str
    figure: Any = None
    caption: str = ""
    png: bytes | None = None
    dpi: int = 90

    def png_bytes(self) -> bytes:
        """PNG content (rendered and cached on first call)."""
        if self.png is None:
            if self.figure is None:
                raise DataError(f"figure block {self.name!r} has neither a figure nor PNG bytes")
            self.png = figure_png(self.figure, dpi=self.dpi)
        return self.png

    @property
    def stem(self) -> str:
        """Sanitised file stem."""
        return re.sub(r"[^A-Za-z0-9_-]+", "_", self.name).strip("_") or "figure"


@dataclass
class Widget:
    """An interactive block made by ematk itself (e.g. the 3-D mode-shape view of :mod:`.geometry3d`).

    Attributes
    ----------
    name : str
        Identifier (``data-widget``).
    html : str
        The block's HTML with its inline script and data.  It is inserted
        as it is: only ematk code makes it, and every text from a file in
        it is escaped by its maker (JSON data with ``</`` escaped).  No
        external resource may be referenced (:func:`render_html` refuses
        ``src=``/``href=`` to another document).
    caption : str
        Caption under the block (escaped).
    text : str
        What the PDF shows instead (escaped).
    """

    name: str
    html: str
    caption: str = ""
    text: str = ""

    def __post_init__(self) -> None:
        if re.search(r"""\b(?:src|href)\s*=\s*(?!["']?(?:#|data:))""", self.html, re.I):
            raise DataError(f"widget {self.name!r}: references an external resource")


@dataclass
class Section:
    """A titled section of blocks (Paragraph, Table, FigureBlock, Widget)."""

    title: str
    blocks: list = field(default_factory=list)


@dataclass
class ReportData:
    """The content of a report.

    Attributes
    ----------
    title : str
        Report title.
    sections : list of Section
        Content in order.
    subtitle : str
        Line under the title (e.g. the test file name).
    created : str
        Creation timestamp shown in the footer (UTC ISO format by default).
    """

    title: str
    sections: list = field(default_factory=list)
    subtitle: str = ""
    created: str = field(default_factory=lambda: _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d %H:%M UTC"))

    def figures(self) -> list[FigureBlock]:
        """Every FigureBlock in order."""
        return [b for s in self.sections for b in s.blocks if isinstance(b, FigureBlock)]

    def tables(self) -> list[Table]:
        """Every Table in order."""
        return [b for s in self.sections for b in s.blocks if isinstance(b, Table)]


@dataclass
class ReportFiles:
    """Paths written by :func:`build_report`.

    Attributes
    ----------
    html : pathlib.Path
        The self-contained HTML report.
    pngs : list of pathlib.Path
        One PNG per figure, next to the HTML.
    pdf : pathlib.Path or None
        The PDF, when requested.
    """

    html: Path
    pngs: list
    pdf: Path | None = None

    def to_dict(self) -> dict:
        """Plain dict of path strings."""
        return {
            "html": str(self.html),
            "pngs": [str(p) for p in self.pngs],
            "pdf": None if self.pdf is None else str(self.pdf),
        }


_CSS = """
body{font-family:-apple-system,"Segoe UI",Helvetica,Arial,sans-serif;margin:0;color:#222;background:#fafafa}
header{background:#1f3b57;color:#fff;padding:18px 32px}
header h1{margin:0;font-size:1.6em}
header p{margin:4px 0 0 0;opacity:.85}
main{max-width:1100px;margin:0 auto;padding:12px 32px 40px 32px}
nav{background:#fff;border:1px solid #ddd;padding:8px 16px;margin:16px 0}
nav ol{margin:4px 0;padding-left:20px}
section{background:#fff;border:1px solid #ddd;margin:18px 0;padding:6px 20px 16px 20px}
h2{color:#1f3b57;border-bottom:2px solid #1f3b57;padding-bottom:4px}
table{border-collapse:collapse;margin:10px 0 16px 0;font-size:.92em}
caption{caption-side:top;text-align:left;font-weight:600;padding:4px 0}
th,td{border:1px solid #ccc;padding:3px 9px;text-align:right}
th{background:#e8eef4}
td:first-child,th:first-child{text-align:left}
tr:nth-child(even) td{background:#f6f8fa}
figure{margin:12px 0}
figure img{max-width:100%;height:auto;border:1px solid #eee}
figcaption{font-size:.9em;color:#444;margin-top:4px}
p.warn{color:#8a4b00;background:#fff4e0;border-left:4px solid #f0a000;padding:6px 10px}
p.note{color:#555;font-size:.92em}
footer{color:#666;font-size:.85em;text-align:center;padding:12px}
.modeview{margin:12px 0}
.modeview canvas{border:1px solid #ccc;max-width:100%;touch-action:none;cursor:grab;background:#fff}
.mv-controls{margin:6px 0;font-size:.92em}
.mv-controls label{margin-right:14px}
.mv-hint{color:#666;font-size:.88em}
@media print{section{page-break-inside:avoid;border:none}nav{display:none}}
"""


def _esc(text: Any) -> str:
    return _html.escape(str(text), quote=True)


def _slug(text: str, i: int) -> str:
    s = re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-")
    return f"s{i + 1}-{s}" if s else f"s{i + 1}"


def _table_html(t: Table) -> str:
    name = t.name or re.sub(r"[^A-Za-z0-9_-]+", "_", t.caption)[:40]
    parts = [f'<table id="{_esc(name)}" data-table="{_esc(name)}">']
    if t.caption:
        parts.append(f"<caption>{_esc(t.caption)}</caption>")
    parts.append("<thead><tr>" + "".join(f"<th>{_esc(c)}</th>" for c in t.columns) + "</tr></thead>")
    parts.append("<tbody>")
    for row in t.rows:
        parts.append("<tr>" + "".join(f"<td>{_esc(c)}</td>" for c in row) + "</tr>")
    parts.append("</tbody></table>")
    return "".join(parts)


def _figure_html(b: FigureBlock) -> str:
    data = base64.b64encode(b.png_bytes()).decode("ascii")
    alt = b.caption or b.name
    return (
        f'<figure data-figure="{_esc(b.stem)}"><img src="data:image/png;base64,{data}" '
        f'alt="{_esc(alt)}">'
        + (f"<figcaption>{_esc(b.caption)}</figcaption>" if b.caption else "")
        + "</figure>"
    )


def render_html(doc: ReportData) -> str:
    """The report as one self-contained HTML5 string.

    Parameters
    ----------
    doc : ReportData
        Report content.

    Returns
    -------
    str
        HTML with inline CSS and base64-embedded PNG figures; no external
        link.  The only scripts are those of :class:`Widget` blocks (inline).
    """
    out = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f"<title>{_esc(doc.title)}</title>",
        f"<style>{_CSS}</style></head><body>",
        f"<header><h1>{_esc(doc.title)}</h1>",
    ]
    if doc.subtitle:
        out.append(f"<p>{_esc(doc.subtitle)}</p>")
    out.append("</header><main>")
    slugs = [_slug(s.title, i) for i, s in enumerate(doc.sections)]
    if len(doc.sections) > 1:
        out.append("<nav><strong>Contents</strong><ol>")
        out.extend(f'<li><a href="#{sl}">{_esc(s.title)}</a></li>' for s, sl in zip(doc.sections, slugs))
        out.append("</ol></nav>")
    for s, sl in zip(doc.sections, slugs):
        out.append(f'<section id="{sl}"><h2>{_esc(s.title)}</h2>')
        for b in s.blocks:
            if isinstance(b, Paragraph):
                cls = f' class="{_esc(b.css_class)}"' if b.css_class else ""
                out.append(f"<p{cls}>{_esc(b.text)}</p>")
            elif isinstance(b, Table):
                out.append(_table_html(b))
            elif isinstance(b, FigureBlock):
                out.append(_figure_html(b))
            elif isinstance(b, Widget):
                out.append(b.html)
                if b.caption:
                    out.append(f'<p class="note">{_esc(b.caption)}</p>')
            else:
                raise DataError(f"unknown report block {type(b).__name__}")
        out.append("</section>")
    out.append(f"</main><footer>Generated by ematk on {_esc(doc.created)}</footer></body></html>")
    return "\n".join(out)


def _table_text(t: Table) -> list[str]:
    """Table as fixed-width text lines (header, rule, rows)."""
    cells = [[str(c) for c in t.columns]] + [[str(c) for c in r] for r in t.rows]
    widths = [max(len(row[k]) for row in cells) for k in range(len(t.columns))]

    def line(row):
        return "  ".join(c.ljust(w) if k == 0 else c.rjust(w) for k, (c, w) in enumerate(zip(row, widths)))

    return [line(cells[0]), "-" * len(line(cells[0]))] + [line(r) for r in cells[1:]]


def _table_pages(t: Table, rows_per_page: int = 60):
    """A4 pages of a table drawn as monospaced text (fast, no layout engine)."""
    from matplotlib.figure import Figure

    lines = _table_text(t)
    head, body = lines[:2], lines[2:] or [""]
    width = max(len(s) for s in lines)
    size = min(9.0, max(4.0, 0.88 * 8.27 * 72 / (0.6 * max(width, 1))))
    for start in range(0, len(body), rows_per_page):
        fig = Figure(figsize=(8.27, 11.69))
        title = t.caption or t.name
        if start:
            title += " (continued)"
        fig.text(0.06, 0.95, title, fontsize=10, weight="bold", wrap=True)
        text = "\n".join(head + body[start:start + rows_per_page])
        fig.text(0.06, 0.92, text, family="monospace", fontsize=size, va="top")
        yield fig


def render_pdf(doc: ReportData) -> bytes:
    """The report's figures and tables as a multi-page PDF (bytes).

    One title page with the paragraphs, then, in document order, one page
    per figure and one (or more) per table.

    Parameters
    ----------
    doc : ReportData
        Report content.

    Returns
    -------
    bytes
        PDF file content.
    """
    import textwrap

    from matplotlib.backends.backend_pdf import PdfPages
    from matplotlib.figure import Figure

    buf = _io.BytesIO()
    with PdfPages(buf, metadata={"Title": doc.title, "Creator": "ematk"}) as pdf:
        title = Figure(figsize=(8.27, 11.69))
        lines = [doc.title, doc.subtitle, ""]
        for s in doc.sections:
            paras = [b.text for b in s.blocks if isinstance(b, (Paragraph, Widget)) and b.text]
            if paras:
                lines.append(s.title)
                for p in paras:
                    lines.extend(textwrap.wrap(p, 95) or [""])
                lines.append("")
        y = 0.95
        for i, ln in enumerate(lines[:70]):
            title.text(
                0.06,
                y,
                ln,
                fontsize=14 if i == 0 else 8.5,
                weight="bold" if i == 0 else "normal",
                family="sans-serif",
            )
            y -= 0.035 if i == 0 else 0.0125
        pdf.savefig(title)
        for s in doc.sections:
            for b in s.blocks:
                if isinstance(b, FigureBlock) and b.figure is not None:
                    pdf.savefig(b.figure)
                elif isinstance(b, Table):
                    for page in _table_pages(b):
                        pdf.savefig(page)
    return buf.getvalue()


def report_paths(out_dir: str | Path, *, name: str = "report", pdf: bool = False,
                 stems: Sequence[str] = ()) -> list[Path]:
    """Every path :func:`build_report` writes: ``<name>.html``, one ``<stem>.png`` per figure, ``<name>.pdf``.

    Parameters
    ----------
    out_dir : str or Path
        Output directory.
    name : str
        File stem of the HTML / PDF.
    pdf : bool
        Whether the PDF is written.
    stems : sequence of str
        Figure names (PNG file stems).
    """
    out = Path(out_dir)
    paths = [out / f"{name}.html", *(out / f"{s}.png" for s in stems)]
    if pdf:
        paths.append(out / f"{name}.pdf")
    return paths


def check_report_outputs(out_dir: str | Path, *, name: str = "report", pdf: bool = False,
                         stems: Sequence[str] = (), inputs: Sequence[str | Path] = ()) -> None:
    """Refuse (:class:`DataError`) when any path of :func:`report_paths` is one of ``inputs``.

    Uses :func:`ematk.io.check_not_input` for every output name, so that a
    report never overwrites the file it was made from.
    """
    inputs = [p for p in inputs if p is not None]
    if not inputs:
        return
    for p in report_paths(out_dir, name=name, pdf=pdf, stems=stems):
        check_not_input(p, inputs)


def build_report(
    doc: ReportData,
    out_dir: str | Path,
    *,
    name: str = "report",
    pdf: bool = False,
    png: bool = True,
    inputs: Sequence[str | Path] = (),
) -> ReportFiles:
    """Write the report: HTML, one PNG per figure, optional PDF.

    Parameters
    ----------
    doc : ReportData
        Report content.
    out_dir : str or Path
        Output directory (created if missing).
    name : str
        File stem of the HTML / PDF (``<name>.html``, ``<name>.pdf``).
    pdf : bool
        Also write the PDF.
    png : bool
        Also write each figure as ``<figure name>.png`` next to the HTML.
    inputs : sequence of path-like
        Files the report was made from: no output name may be one of them
        (checked for every output before anything is written).

    Returns
    -------
    ReportFiles
        What was written.  Every file is written atomically.

    Raises
    ------
    DataError
        An output path is one of ``inputs`` (nothing is written), or figure names repeat.
    """
    out = Path(out_dir)
    stems = [b.stem for b in doc.figures()]
    dup = {s for s in stems if stems.count(s) > 1}
    if dup:
        raise DataError(f"figure names must be unique, repeated: {sorted(dup)}")
    check_report_outputs(out, name=name, pdf=pdf, stems=stems if png else (), inputs=inputs)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise EmatkError(f"{out}: cannot create output directory ({exc.strerror})") from exc
    html_path = write_text(out / f"{name}.html", render_html(doc))
    pngs = []
    if png:
        for b in doc.figures():
            pngs.append(write_bytes(out / f"{b.stem}.png", b.png_bytes()))
    pdf_path = write_bytes(out / f"{name}.pdf", render_pdf(doc)) if pdf else None
    return ReportFiles(html=html_path, pngs=pngs, pdf=pdf_path)
