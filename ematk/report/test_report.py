"""The test-side report: modal identification of any FRF file, no beam model needed.

:func:`run_test_report` is what ``ematk report FILE`` runs with
``--model none``, or when the file has no beam geometry
(:func:`beam_layout_problem` says why):

1. import the FRFs and the file's geometry (:func:`ematk.io.read_frf_and_geometry`:
   nodes 15/2411 through their coordinate systems, trace lines 82, elements
   2412), or the geometry of a second file (``geometry=``);
2. fit the modes: PolyMAX with automatic pole selection and the
   maximum-likelihood update (standard deviations, modal SNR, close-pair
   flags), or global RFP; the exponential window is corrected for;
3. write a self-contained HTML report (and PDF): data summary with units and
   coherence, stabilisation diagram, mode table with uncertainties, AutoMAC,
   measured against synthesised FRFs per channel, the shapes in the complex
   plane and, on a geometry, an animated 3-D view of every mode (drag to
   rotate; :mod:`ematk.report.geometry3d`).

The result (:class:`ModalReportRun`) holds the paths, the FRF, the modal
table and the geometry.
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import DataError
from .html import (
    FigureBlock,
    Paragraph,
    ReportData,
    ReportFiles,
    Section,
    Table,
    build_report,
    check_report_outputs,
)

__all__ = ["ModalReportRun", "run_test_report", "beam_layout_problem", "TEST_FIGURE_STEMS", "MAX_OVERLAY_CHANNELS"]

#: Figure names (PNG stems) of the test-side report.
TEST_FIGURE_STEMS = ("stabilisation", "automac", "synthesis", "coherence", "mode_shapes_3d")
#: At most this many channels are drawn in the synthesis and coherence figures (all are in the tables).
MAX_OVERLAY_CHANNELS = 8
_METHODS = ("polymax", "rfp", "grfp")
#: Beam length of the paper's Fig. 4 test [m] and the tolerance of a "beam layout".
_BEAM_L = 0.9144
_BEAM_OFF_AXIS = 0.03


def beam_layout_problem(frf: Any) -> str | None:
    """Why a file cannot feed the paper's beam model (None when it can).

    The beam model (:class:`ematk.update.PaperBeamBuilder`) needs every
    measured DOF on a node with coordinates, the nodes on one line along X
    (within 0.03 m of the axis, x from 0 to the paper beam's 0.914 m, the
    Fig. 4 layout) and directions Z (transverse), X (axial) or RY (slope).

    Parameters
    ----------
    frf : ematk.FRF
        Measured FRFs with ``metadata["nodes"]`` ({node: [x, y, z]} [m]).

    Returns
    -------
    str or None
        The first reason found, in words, or None.
    """
    nodes = {int(k): v for k, v in ((frf.metadata or {}).get("nodes") or {}).items()}
    dofs = list(frf.response) + list(frf.reference)
    if not nodes:
        return "the file has no node coordinates (UFF 15/2411)"
    lacking = sorted({d.node for d in dofs if d.node not in nodes})
    if lacking:
        return (f"nodes {', '.join(map(str, lacking[:6]))}{' ...' if len(lacking) > 6 else ''} of the measured DOFs "
                "have no coordinates")
    bad_dir = sorted({str(d) for d in dofs if d.direction not in ("X", "Z", "RY")})
    if bad_dir:
        return (f"DOFs {', '.join(bad_dir[:6])}{' ...' if len(bad_dir) > 6 else ''} are not along the beam model's "
                "Z (transverse), X (axial) or RY (slope)")
    xyz = np.array([nodes[d.node] for d in dofs], dtype=float).reshape(-1, 3)
    off = float(np.max(np.abs(xyz[:, 1:]))) if xyz.size else 0.0
    if off > _BEAM_OFF_AXIS:
        return (f"the measured nodes are not on a beam axis along X (up to {off:.3g} m off it; the beam model "
                f"takes {_BEAM_OFF_AXIS:g} m)")
    if xyz[:, 0].min() < -_BEAM_OFF_AXIS or xyz[:, 0].max() > _BEAM_L + _BEAM_OFF_AXIS:
        return (f"the measured nodes span x = {xyz[:, 0].min():.3g} .. {xyz[:, 0].max():.3g} m, not the paper's "
                f"beam (0 .. {_BEAM_L:g} m, Fig. 4 layout)")
    return None


@dataclass
class ModalReportRun:
    """Outcome of :func:`run_test_report`.

    Attributes
    ----------
    files : ReportFiles
        Paths written (HTML, PNGs, optional PDF).
    frf : ematk.FRF
        The FRFs in the fitted band.
    table : ematk.modal.ModalTable
        Identified modes (window-corrected when a window was known).
    diagram : object or None
        PolyMAX stabilisation diagram.
    geometry : ematk.io.Geometry or None
        Nodes and lines the shapes were drawn on.
    source : str
        The FRF file.
    method : str
        Estimator.
    band : (float, float)
        Fitted band [Hz].
    window_tau : float or None
        Exponential window corrected for [s].
    notes : list of str
        What the reader of the report should know (also in the HTML).
    timings : dict
        Wall time of each stage [s].
    reason : str or None
        Why the test-side report was chosen (the first note; not repeated by :meth:`summary`).
    """

    files: ReportFiles
    frf: Any
    table: Any
    diagram: Any
    geometry: Any
    source: str
    method: str
    band: tuple
    window_tau: float | None = None
    notes: list = field(default_factory=list)
    timings: dict = field(default_factory=dict)
    reason: str | None = None

    def to_dict(self) -> dict:
        """JSON-friendly summary (NaN -> None)."""
        def num(x):
            try:
                v = float(x)
            except (TypeError, ValueError):
                return None
            return v if math.isfinite(v) else None

        t = self.table
        snr, pair = t.extra.get("snr"), t.extra.get("pair")
        modes = []
        for r in range(t.n_modes):
            modes.append({
                "f_hz": num(t.f_hz[r]), "f_std": num(t.f_std[r]), "eta": num(t.eta[r]),
                "eta_std": num(t.eta_std[r]), "zeta": num(t.zeta[r]), "mpc": num(t.mpc[r]),
                "snr": None if snr is None else num(np.asarray(snr)[r]),
                "pair": None if pair is None else bool(np.asarray(pair)[r]),
            })
        g = self.geometry
        return {
            "report": str(self.files.html),
            "pdf": None if self.files.pdf is None else str(self.files.pdf),
            "pngs": [str(p) for p in self.files.pngs],
            "kind": "test",
            "test_file": self.source,
            "method": self.method,
            "estimator": t.method,
            "band": [num(self.band[0]), num(self.band[1])],
            "window_tau_s": num(self.window_tau),
            "n_channels": int(self.frf.n_out * self.frf.n_in),
            "synthesis_error": num(t.synthesis_error),
            "geometry": None if g is None else {"n_nodes": g.n_nodes, "n_lines": g.n_lines, "source": g.source},
            "modes": modes,
            "notes": list(self.notes),
            "timings_s": {k: num(v) for k, v in self.timings.items()},
        }

    def summary(self) -> str:
        """Human-readable summary (returned, not printed)."""
        lines = [f"report: {self.files.html}"]
        if self.files.pdf is not None:
            lines.append(f"pdf:    {self.files.pdf}")
        lines.append(f"pngs:   {len(self.files.pngs)} figures in {self.files.html.parent}")
        lines.append(f"  test-side modal report ({self.method}, {self.band[0]:.1f} - {self.band[1]:.1f} Hz, "
                     f"{self.frf.n_out * self.frf.n_in} FRFs): {self.table.n_modes} modes")
        for r in range(self.table.n_modes):
            fs = self.table.f_std[r]
            lines.append(f"  {r + 1:3d}  f = {self.table.f_hz[r]:10.4f} Hz"
                         + (f" +- {fs:.3g}" if math.isfinite(fs) else "")
                         + f"  eta = {self.table.eta[r]:.4g}")
        if self.geometry is not None:
            lines.append(f"  mode shapes drawn on {self.geometry.n_nodes} nodes, {self.geometry.n_lines} lines")
        for n in self.notes:
            if n != self.reason:
                lines.append(f"  note: {n}")
        lines.append(f"  total time {sum(self.timings.values()):.1f} s")
        return "\n".join(lines)


def _fmt(x: Any, spec: str = ".4g") -> str:
    try:
        v = float(x)
    except (TypeError, ValueError):
        return "–"
    return format(v, spec) if math.isfinite(v) else "–"


def _fmt_c(z: complex) -> str:
    z = complex(z)
    if not (math.isfinite(z.real) and math.isfinite(z.imag)):
        return "–"
    deg = round(math.degrees(math.atan2(z.imag, z.real)))
    deg = 180 if deg == -180 else deg + 0  # (-180, 180], no "-0"
    return f"{abs(z):.3g}\u00a0∠\u00a0{deg:d}°"


def _fit(test: Any, band: tuple[float, float], method: str, refine: bool, n_modes: int | None):
    from ..modal.estimate import estimate_modes

    table = estimate_modes(test, method, band, n_modes, refine=refine)
    # polymax: the stabilisation diagram travels with the table
    return table, (getattr(table, "diagram", None) if method == "polymax" else None)


def _channel_errors(test: Any, synth: Any) -> np.ndarray:
    """Relative RMS synthesis error per channel (n_out, n_in) [-]."""
    h = np.asarray(test.data)
    s = np.asarray(synth.data)
    ok = np.isfinite(h) & np.isfinite(s)
    num = np.sqrt(np.sum(np.where(ok, np.abs(s - h) ** 2, 0.0), axis=0))
    den = np.sqrt(np.sum(np.where(ok, np.abs(h) ** 2, 0.0), axis=0))
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(den > 0, num / den, np.nan)


def _plot_mac(mac: np.ndarray, labels: list[str]):
    from matplotlib.figure import Figure

    n = mac.shape[0]
    fig = Figure(figsize=(min(2.0 + 0.45 * n, 9.0), min(1.6 + 0.45 * n, 8.0)), layout="constrained")
    ax = fig.subplots()
    im = ax.imshow(mac, vmin=0.0, vmax=1.0, cmap="viridis", origin="upper")
    ax.set_xticks(range(n), labels, rotation=90, fontsize="small")
    ax.set_yticks(range(n), labels, fontsize="small")
    if n <= 16:
        for i in range(n):
            for j in range(n):
                ax.text(j, i, f"{mac[i, j]:.2f}", ha="center", va="center", fontsize=7,
                        color="black" if mac[i, j] > 0.6 else "white")
    fig.colorbar(im, ax=ax, label="MAC [-]")
    ax.set_title("AutoMAC of the identified modes")
    return fig


def _plot_synthesis(meas: Any, syn: Any, f_range: tuple[float, float]):
    """|H| measured (grey) and synthesised (dashed) per channel of two FRFs with the same channels.

    A light figure (no layout engine: a dozen log axes with constrained
    layout take seconds to render).
    """
    from matplotlib.figure import Figure

    from .plots import _ylabel

    chans = [(o, i) for o in range(meas.n_out) for i in range(meas.n_in)]
    n = len(chans)
    ncol = 1 if n == 1 else 2
    nrow = -(-n // ncol)
    fig = Figure(figsize=(9.0, 1.7 * nrow + 0.9))
    axs = fig.subplots(nrow, ncol, squeeze=False, sharex=True).ravel()
    f = np.asarray(meas.f)
    for k, (o, i) in enumerate(chans):
        a = axs[k]
        a.plot(f, np.abs(meas.data[:, o, i]), color="0.45", linewidth=1.4, label="measured")
        a.plot(f, np.abs(syn.data[:, o, i]), color="#d62728", linewidth=1.0, linestyle="--", label="synthesised")
        a.set_yscale("log")
        a.set_xlim(*f_range)
        a.text(0.01, 0.97, f"{meas.response[o]}/{meas.reference[i]}", transform=a.transAxes, va="top",
               fontsize="small")
        a.grid(True, alpha=0.3)
    for a in axs[n:]:
        a.set_visible(False)
    for a in axs[max(0, n - ncol):n]:
        a.set_xlabel("frequency f [Hz]")
        a.xaxis.set_tick_params(labelbottom=True)
    axs[0].set_ylabel(f"|{_ylabel(meas.kind)}|")
    axs[0].legend(loc="lower right", fontsize="x-small")
    fig.subplots_adjust(left=0.08, right=0.98, bottom=0.6 / (1.7 * nrow + 0.9), top=1 - 0.3 / (1.7 * nrow + 0.9),
                        hspace=0.25, wspace=0.18)
    return fig


def _pick_channels(test: Any, k: int) -> tuple[list, list]:
    """A block of at most ``k`` channels to draw: ``(responses, references)``.

    All references up to 3 (the first ones), then responses at a driving
    point first, then those with the largest RMS over the band.
    """
    refs = list(test.reference[: min(test.n_in, 3)])
    n_resp = max(1, k // len(refs))
    h = np.asarray(test.data)[:, :, : len(refs)]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        rms = np.nan_to_num(np.sqrt(np.nanmean(np.abs(h) ** 2, axis=(0, 2))))
    ref_nodes = {(d.node, d.direction) for d in refs}
    order = sorted(range(test.n_out), key=lambda o: ((test.response[o].node, test.response[o].direction)
                                                     not in ref_nodes, -rms[o]))
    resp = [test.response[o] for o in sorted(order[:n_resp])]
    return resp, refs


def run_test_report(
    path: str | Path,
    out_dir: str | Path | None = None,
    *,
    method: str = "polymax",
    band: tuple[float, float] | None = None,
    refine: bool = True,
    n_modes: int | None = None,
    pdf: bool = False,
    name: str = "report",
    geometry: str | Path | None = None,
    window_tau: float | None = None,
    read_options: dict | None = None,
    reason: str | None = None,
    frf: Any = None,
    file_geometry: Any = None,
) -> ModalReportRun:
    """Modal identification report of any FRF file (no beam model).

    Parameters
    ----------
    path : str or Path
        FRF file (UFF 58, CSV/text, MAT, HDF5 store).
    out_dir : str or Path, optional
        Output directory; default ``./ematk-report-<file stem>``.
    method : {"polymax", "rfp", "grfp"}
        PolyMAX with automatic selection (stabilisation diagram), or global
        RFP ("rfp" and "grfp" are the same here: common poles of all FRFs).
    band : (float, float), optional
        Band [Hz]; default every line above 0 Hz.
    refine : bool
        Maximum-likelihood update of the poles (default): standard
        deviations, modal SNR and close-pair flags; False keeps the linear
        poles (standard deviations only where the estimator gives them for
        linear poles).
    n_modes : int, optional
        At most this many modes.
    pdf : bool
        Also write the PDF (figures and tables; the animated 3-D view is HTML
        only, the PDF and a PNG get the first 6 shapes as static wireframes).
    name : str
        File stem of the HTML/PDF.
    geometry : str or Path, optional
        A second file (e.g. a UFF geometry export with 15/2411, 18, 82, 2412)
        whose geometry replaces the FRF file's.
    window_tau : float, optional
        Exponential window time constant [s] the FRFs were estimated with
        (default: the file's metadata); the loss factors are corrected for it.
    read_options : dict, optional
        ``strict``, ``max_bytes`` for the readers.
    reason : str, optional
        Why the test-side report was chosen (shown at the top).
    frf, file_geometry : optional
        The FRF (and its file's :class:`~ematk.io.Geometry`) when already
        read (e.g. from a pipe); ``path`` then only names them.

    Returns
    -------
    ModalReportRun

    Raises
    ------
    DataError
        Bad input, a band outside the data, or an output that is an input.
    FitError
        No mode found.
    """
    from ..io import read_frf_and_geometry, read_geometry
    from ..modal.window import correct_table, window_tau_from_metadata
    from .geometry3d import mode_view, nodal_shapes, plot_mode_shapes_3d
    from .plots import plot_coherence, plot_stabilization

    if method not in _METHODS:
        raise DataError(f"unknown modal method {method!r}; choose from {_METHODS}")
    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    path = Path(path)
    out = Path(out_dir) if out_dir is not None else Path.cwd() / f"ematk-report-{path.stem}"
    inputs = [path] + ([Path(geometry)] if geometry is not None else [])
    check_report_outputs(out, name=name, pdf=pdf, stems=TEST_FIGURE_STEMS, inputs=inputs)
    opts = dict(read_options or {})
    notes: list[str] = [reason] if reason else []
    if frf is None:
        frf, file_geometry = read_frf_and_geometry(path, **opts)
    geom = file_geometry
    if geometry is not None:
        geom = read_geometry(geometry, strict=opts.get("strict", True), max_bytes=opts.get("max_bytes"))
    if frf.n_f < 10:
        raise DataError(f"{path}: only {frf.n_f} frequency lines; a modal fit needs at least 10")
    timings["import"] = time.perf_counter() - t0

    from .pipeline import fit_band

    f = np.asarray(frf.f)
    fband, test = fit_band(frf, band)

    t1 = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        table, diagram = _fit(test, fband, method, refine, n_modes)
    for text in dict.fromkeys(str(w.message) for w in caught):
        notes.append(f"modal fit: {text}")
    tau = window_tau if window_tau is not None else window_tau_from_metadata(frf.metadata or {})
    table_fit = table
    if tau is not None:
        with np.errstate(invalid="ignore"):
            table = correct_table(table, tau)
        bad = ~(np.isfinite(table.f_hz) & (table.eta >= 0))
        if table.n_modes and bad.any():
            where = "--window-tau" if window_tau is not None else "the file's window metadata"
            raise DataError(f"{path}: the exponential window tau = {tau:g} s ({where}) removes more damping than "
                            f"the fit found in {int(bad.sum())} of {table.n_modes} modes (corrected loss factor "
                            "< 0): these FRFs cannot have been estimated with that window")
        notes.append(f"exponential window tau = {tau:g} s: the loss factors in the table are corrected for its "
                     "added damping 2 / (omega tau); the synthesis uses the fitted (windowed) modes")
    timings["modal fit"] = time.perf_counter() - t1

    t2 = time.perf_counter()
    labels = [f"{r + 1}: {table.f_hz[r]:.2f} Hz" for r in range(table.n_modes)]
    sections: list[Section] = []
    # -------- data summary
    units = frf.units or {}
    orig = units.get("original") or {}
    n_ch = test.n_out * test.n_in
    df = np.diff(f)
    rows = [
        ("file", str(path)),
        ("FRF kind", f"{frf.kind} [{units.get('data', '')}]"),
        ("unit labels in the file", ", ".join(f"{k}: {v}" for k, v in orig.items() if v) or "–"),
        ("responses", f"{test.n_out}: " + ", ".join(map(str, test.response[:20]))
         + (" ..." if test.n_out > 20 else "")),
        ("references", f"{test.n_in}: " + ", ".join(map(str, test.reference))),
        ("channels (FRFs)", str(n_ch)),
        ("frequency lines", f"{frf.n_f} from {f[0]:g} to {f[-1]:g} Hz"
         + (f", spacing {df.mean():.4g} Hz" if df.size else "")),
        ("fitted band", f"{fband[0]:.2f} – {fband[1]:.2f} Hz ({test.n_f} lines)"),
        ("exponential window", "none known" if tau is None else f"tau = {tau:g} s"),
        ("coherence", "in the file" if test.coherence is not None else "not in the file"),
    ]
    missing = (frf.metadata or {}).get("missing")
    if missing:
        rows.append(("missing channels", f"{len(missing)}: " + ", ".join(map(str, missing[:10]))))
    if geom is not None:
        rows.append(("geometry", f"{geom.n_nodes} nodes, {geom.n_lines} lines (from {geom.source or path})"))
    else:
        rows.append(("geometry", "none (no UFF 15/2411 nodes)"))
    blocks: list = [Table(["item", "value"], rows, caption="Data", name="data_summary")]
    pick_resp, pick_ref = _pick_channels(test, MAX_OVERLAY_CHANNELS)
    n_pick = len(pick_resp) * len(pick_ref)
    chans = [(o, i) for o in range(test.n_out) for i in range(test.n_in)]
    t_syn = table_fit.synthesize(test.f, kind=test.kind, response=[str(d) for d in test.response],
                                 reference=[str(d) for d in test.reference])
    errs = _channel_errors(test, t_syn)
    coh = None if test.coherence is None else np.asarray(test.coherence, float)
    ch_rows = []
    for o, i in chans:
        row = [str(test.response[o]), str(test.reference[i]), _fmt(100 * errs[o, i], ".2f")]
        if coh is not None:
            c = coh[:, o, i]
            row += [_fmt(np.nanmean(c), ".3f"), _fmt(np.nanmin(c), ".3f"), _fmt(100 * np.mean(c < 0.9), ".1f")]
        ch_rows.append(row)
    cols = ["response", "reference", "synthesis error [%]"]
    if coh is not None:
        cols += ["mean coherence", "min coherence", "lines < 0.9 [%]"]
    blocks.append(Table(cols, ch_rows, caption="Channels: synthesis error ||H_syn - H|| / ||H|| over the band"
                        + (" and coherence" if coh is not None else ""), name="channels"))
    figures = []
    if coh is not None:
        res = plot_coherence(test.select(pick_resp, pick_ref), f_range=fband)
        figures.append(FigureBlock("coherence", res.figure, caption="Coherence of "
                                   + (f"{n_pick} of the {n_ch}" if n_pick < n_ch else "every")
                                   + " channel" + ("s" if n_pick > 1 else "")))
        blocks += figures
    sections.append(Section("Data", blocks))

    # -------- stabilisation
    if diagram is not None:
        res = plot_stabilization(diagram, frf=test, selected_f_hz=table_fit.f_hz, f_range=fband)
        sections.append(Section("Stabilisation diagram", [
            FigureBlock("stabilisation", res.figure, caption="PolyMAX stabilisation diagram with the mean |FRF|; "
                        "vertical lines: the selected modes"),
            Paragraph("Poles are marked stable in frequency (1 %), damping (10 %) and vector (MAC 0.98) "
                      "against the next lower order; the physical poles are the medoids of the clusters of stable "
                      "poles" + (", updated by maximum likelihood over all FRFs" if refine else "") + "."),
        ]))
    else:
        sections.append(Section("Stabilisation diagram", [Paragraph(
            "Global RFP: the number of modes follows the CMIF peaks; there is no stabilisation diagram.",
            "note")]))

    # -------- mode table
    snr, pair = table.extra.get("snr"), table.extra.get("pair")
    found = table.extra.get("found_by")
    mrows = []
    for r in range(table.n_modes):
        fs, es = table.f_std[r], table.eta_std[r]
        ci = f"{table.f_hz[r] - 1.96 * fs:.3f} – {table.f_hz[r] + 1.96 * fs:.3f}" if math.isfinite(fs) else "–"
        mrows.append([
            str(r + 1), _fmt(table.f_hz[r], ".4f"), _fmt(fs, ".3g"), ci, _fmt(table.eta[r], ".5f"),
            _fmt(es, ".3g"), _fmt(table.zeta[r], ".5f"), _fmt(table.mpc[r], ".3f"),
            "–" if snr is None else _fmt(np.asarray(snr)[r], ".1f"),
            "–" if pair is None else ("yes" if bool(np.asarray(pair)[r]) else "–"),
            "–" if found is None else str(np.asarray(found)[r]),
        ])
    mblocks: list = [Table(["mode", "f [Hz]", "f_std [Hz]", "95 % interval [Hz]", "eta [-]", "eta_std [-]",
                            "zeta [-]", "MPC [-]", "SNR", "close pair", "found by"], mrows,
                           caption=f"Identified modes ({table.method}, {table.damping} damping)", name="modes")]
    if not np.any(np.isfinite(table.f_std)):
        mblocks.append(Paragraph("The estimator gave no standard deviations for these poles (they come with "
                                 "the maximum-likelihood update; --no-refine turns it off).", "note"))
    if pair is not None and np.any(np.asarray(pair, bool)):
        mblocks.append(Paragraph("close pair: two modes within 3 half-power bandwidths (or a split the data "
                                 "support): check them with more references or finer lines.", "warn"))
    if math.isfinite(table_fit.synthesis_error):
        mblocks.append(Paragraph(f"Synthesis error over all FRFs: {100 * table_fit.synthesis_error:.2f} %."))
    sections.append(Section("Modes", mblocks))

    # -------- AutoMAC
    n_dof = 0 if table.shapes is None else len(table.dofs)
    if table.shapes is not None and table.n_modes and n_dof < 2:
        sections.append(Section("AutoMAC", [Paragraph(
            f"The shapes have {n_dof} DOF: a MAC between them is 1 by construction, so no AutoMAC is shown "
            "(it needs shapes at two or more DOFs).", "note")]))
    elif table.shapes is not None and table.n_modes:
        mac = np.asarray(table.mac())
        off = mac - np.diag(np.diag(mac))
        worst = np.unravel_index(int(np.argmax(off)), off.shape) if table.n_modes > 1 else (0, 0)
        sections.append(Section("AutoMAC", [
            FigureBlock("automac", _plot_mac(mac, labels), caption="AutoMAC of the identified shapes"),
            Table(["mode"] + [str(r + 1) for r in range(table.n_modes)],
                  [[str(i + 1)] + [f"{mac[i, j]:.3f}" for j in range(table.n_modes)] for i in range(table.n_modes)],
                  caption="AutoMAC", name="automac"),
            Paragraph(f"Largest off-diagonal value: {off[worst]:.3f} (modes {worst[0] + 1} and {worst[1] + 1}); "
                      f"the shapes are {n_dof} DOFs long"
                      + (f", fewer than the {table.n_modes} modes: they cannot all be independent, large "
                         "off-diagonal values are then expected" if n_dof < table.n_modes else "") + "."
                      if table.n_modes > 1 else "One mode."),
        ]))

    # -------- synthesis overlay
    fig = _plot_synthesis(test.select(pick_resp, pick_ref), t_syn.select(pick_resp, pick_ref), fband)
    sections.append(Section("Measured and synthesised FRFs", [
        FigureBlock("synthesis", fig, caption=f"|FRF| measured (grey) and synthesised from the mode table "
                    f"(with residual terms), {n_pick} of {n_ch} channels (driving points first, then the "
                    "largest); every channel's error is in the Data table"),
    ]))

    # -------- shapes
    sblocks: list = []
    if geom is not None and table.shapes is not None and table.n_modes:
        vec, measured, gnotes = nodal_shapes(geom, table.shapes, list(table.dofs))
        notes += gnotes + list(geom.notes)
        if measured.any():
            sblocks.append(mode_view(
                geom, vec, measured,
                [f"mode {r + 1}: {table.f_hz[r]:.2f} Hz, eta {table.eta[r]:.4f}" for r in range(table.n_modes)],
                name="mode-shapes",
                caption=f"Mode shapes on the geometry ({geom.n_nodes} nodes, {geom.n_lines} lines; red: the "
                        f"{int(measured.sum())} measured nodes, grey nodes have no measured DOF and stay still)."))
            if pdf:  # the PDF cannot animate: the first modes as static wireframes
                k = min(table.n_modes, 6)
                sblocks.append(FigureBlock("mode_shapes_3d", plot_mode_shapes_3d(
                    geom, vec, measured, labels), caption=f"The first {k} mode shapes on the geometry "
                    "(largest real deflection; the HTML report animates every mode)"))
        else:
            notes.append("no measured DOF is on a node of the geometry: the 3-D view is left out")
    else:
        sblocks.append(Paragraph("The file has no node geometry (UFF 15/2411): the shapes are listed per DOF "
                                 "only (give --geometry FILE for a 3-D view).", "note"))
    if table.shapes is not None and table.n_modes:
        srows = [[str(d)] + [_fmt_c(table.shapes[j, r]) for r in range(table.n_modes)]
                 for j, d in enumerate(table.dofs)]
        sblocks.append(Table(["DOF"] + [str(r + 1) for r in range(table.n_modes)], srows,
                             caption="Shape coefficients (magnitude ∠ phase in degrees) per DOF and mode",
                             name="shapes"))
    sections.append(Section("Mode shapes", sblocks))
    if notes:
        sections.insert(0, Section("Notes", [Paragraph(n, "warn" if n == reason else "note") for n in notes]))
    doc = ReportData("Modal identification report", sections,
                     subtitle=f"{path.name} – {method}, {fband[0]:.1f} – {fband[1]:.1f} Hz")
    timings["content"] = time.perf_counter() - t2
    t3 = time.perf_counter()
    files = build_report(doc, out, name=name, pdf=pdf, inputs=inputs)
    timings["write"] = time.perf_counter() - t3
    return ModalReportRun(files=files, frf=test, table=table, diagram=diagram, geometry=geom, source=str(path),
                          method=method, band=fband, window_tau=tau, notes=notes, timings=timings,
                          reason=reason)
