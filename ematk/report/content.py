"""Content of the test-versus-model report, from plain inputs.

:class:`ComparisonInputs` gathers everything the report shows as plain
arrays, :class:`ematk.FRF` objects and small dicts, so that the report can
be built from any source (the :func:`ematk.report.run_report` chain, or a
user's own update).  :func:`comparison_document` turns it into a
:class:`~ematk.report.html.ReportData` (sections, tables and figures).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import plots
from .compare import BandMetrics, coherence_summary, pair_modes, percent_difference
from .html import FigureBlock, Paragraph, ReportData, Section, Table

__all__ = ["ModeSet", "ParameterRow", "ComparisonInputs", "comparison_document", "fmt", "FIGURE_STEMS"]

#: Names of every figure the comparison document can hold (the PNG file stems of the report).
FIGURE_STEMS: tuple[str, ...] = (
    "coherence", "stabilization", "frf_realimag", "frf_magphase", "frf_channels", "residuals",
    "mode_shapes", "complex_plane",
)


def fmt(x: Any, digits: int = 4, percent: bool = False) -> str:
    """Format a number for a table: ``digits`` significant digits, "–" for NaN/None."""
    if x is None:
        return "–"
    if isinstance(x, (bool, np.bool_)):
        return "yes" if x else "no"
    if isinstance(x, (int, np.integer)):
        return str(int(x))
    try:
        v = float(x)
    except (TypeError, ValueError):
        return str(x)
    if not math.isfinite(v):
        return "–"
    if percent:
        return f"{v:+.2f} %"
    if v != 0 and (abs(v) >= 1e6 or abs(v) < 1e-3):
        return f"{v:.{digits - 1}e}"
    return f"{v:.{digits}g}"


@dataclass
class ModeSet:
    """Modes as plain arrays (a test fit or a model).

    Attributes
    ----------
    f_hz : ndarray, shape (n,)
        Natural frequencies omega_r / 2 pi [Hz].
    eta : ndarray, shape (n,)
        Loss factors Im(lambda^2) / Re(lambda^2) [-].
    f_std, eta_std : ndarray, optional
        Standard deviations [Hz], [-].
    zeta : ndarray, optional
        Viscous damping ratios [-].
    mpc : ndarray, optional
        Modal phase collinearity [-].
    shapes : ndarray, shape (n_dof, n), optional
        Complex shapes at ``dofs`` (used for MAC pairing).
    dofs : sequence of str, optional
        Labels of the shape rows.
    label : str
        Name used in table headers ("test", "updated model").
    """

    f_hz: Any
    eta: Any
    f_std: Any = None
    eta_std: Any = None
    zeta: Any = None
    mpc: Any = None
    shapes: Any = None
    dofs: Sequence[str] | None = None
    label: str = ""

    def __post_init__(self) -> None:
        self.f_hz = np.asarray(self.f_hz, dtype=float).reshape(-1)
        n = self.f_hz.size
        self.eta = np.asarray(self.eta, dtype=float).reshape(-1)
        for name in ("f_std", "eta_std", "zeta", "mpc"):
            v = getattr(self, name)
            setattr(self, name, np.full(n, np.nan) if v is None else np.asarray(v, dtype=float).reshape(-1))

    @property
    def n(self) -> int:
        """Number of modes."""
        return self.f_hz.size

    @classmethod
    def from_table(cls, table: Any, label: str = "") -> "ModeSet":
        """From an :class:`ematk.modal.ModalTable` (or anything with f_hz and eta)."""

        def opt(name):
            try:
                v = getattr(table, name)
            except (AttributeError, ValueError, TypeError):
                return None
            return None if v is None else np.asarray(v)

        return cls(
            f_hz=table.f_hz,
            eta=table.eta,
            f_std=opt("f_std"),
            eta_std=opt("eta_std"),
            zeta=opt("zeta"),
            mpc=opt("mpc"),
            shapes=opt("shapes"),
            dofs=None if getattr(table, "dofs", None) is None else [str(d) for d in table.dofs],
            label=label,
        )


@dataclass
class ParameterRow:
    """One identified parameter.

    Attributes
    ----------
    name : str
        Parameter name (e.g. "kbar").
    value : float
        Best value [unit of the parameter].
    stderr : float or None
        Standard error from the covariance [same unit].
    initial : float or None
        Start value.
    vary : bool
        Whether it was identified (False = fixed).
    ci : tuple of float or None
        Confidence interval (lower, upper).
    ci_level : float or None
        Probability of the interval (e.g. 0.95).
    truth : float or None
        Known true value (simulated data only).
    unit : str
        Unit label ("-" for non-dimensional).
    description : str
        What the parameter is.
    ci_method : str
        How ``ci`` was obtained (e.g. "value ± 1.96 std. error",
        "profile likelihood (lmfit.conf_interval)").
    """

    name: str
    value: float
    stderr: float | None = None
    initial: float | None = None
    vary: bool = True
    ci: tuple[float, float] | None = None
    ci_level: float | None = None
    truth: float | None = None
    unit: str = "-"
    description: str = ""
    ci_method: str = ""


@dataclass
class ComparisonInputs:
    """Everything the comparison report shows.

    Attributes
    ----------
    test : ematk.FRF
        Measured FRFs (all channels, with coherence when known).
    source : str
        Test file name.
    channel : tuple of str
        (response, reference) of the overlay FRFs.
    initial, updated : ematk.FRF or None
        Model FRFs of the same channel(s) at the start and updated values.
    test_modes : ModeSet or None
        Modes identified from the test.
    model_modes : ModeSet or None
        Modes of the updated model (shapes at the test DOFs for MAC).
    initial_modes : ModeSet or None
        Modes of the initial model.
    mac : ndarray (n_test, n_model) or None
        MAC between test and model modes.
    params : list of ParameterRow
        Identified parameters.
    correlation : (list of str, ndarray) or None
        Names and correlation matrix of the varied parameters.
    bands : list of (str, BandMetrics initial, BandMetrics updated)
        FRF residuals per band.
    stabilization : object or None
        Stabilization-diagram data (see :func:`plots.plot_stabilization`).
    shape_x : ndarray or None
        Positions [m] of the model mode shapes.
    shape_u, shape_w : ndarray (n_x, n_model) or None
        Model eigenfunctions U_r(x), W_r(x) [-] of every model mode.
    rejected_impacts : list of dict
        Impacts excluded from the averages (keys: point, impact, reason).
    method : str
        Modal estimator used on the test.
    model_description : str
        Short description of the model (beam, supports).
    fit_summary : list of (str, str)
        Goodness of fit and run facts (nfev, wall time, success ...).
    warnings : list of str
        Warnings to show prominently (unidentifiable parameters ...).
    notes : list of str
        Extra paragraphs (e.g. that the data are simulated).
    window_tau : float or None
        Exponential window of the test FRFs [s]; the test loss factors in
        ``test_modes`` are then the corrected ones, and the test modal table
        shows ``zeta`` of the corrected pole (``sin(arctan(eta) / 2)``)
        instead of ``test_modes.zeta`` (which is as fitted).
    all_initial, all_updated : ematk.FRF or None
        Model FRFs at every test channel (for the all-channel overview).
    update_band : (float, float) or None
        Band of the update [Hz]; the real/imaginary overlay is drawn over it.
    """

    test: Any
    source: str = ""
    channel: tuple[str, str] | None = None
    initial: Any = None
    updated: Any = None
    test_modes: ModeSet | None = None
    model_modes: ModeSet | None = None
    initial_modes: ModeSet | None = None
    mac: Any = None
    params: list = field(default_factory=list)
    correlation: tuple | None = None
    bands: list = field(default_factory=list)
    stabilization: Any = None
    shape_x: Any = None
    shape_u: Any = None
    shape_w: Any = None
    rejected_impacts: list = field(default_factory=list)
    method: str = ""
    model_description: str = ""
    fit_summary: list = field(default_factory=list)
    warnings: list = field(default_factory=list)
    notes: list = field(default_factory=list)
    window_tau: float | None = None
    all_initial: Any = None
    all_updated: Any = None
    update_band: tuple[float, float] | None = None


# ------------------------------------------------------------------ sections
def _description_section(inp: ComparisonInputs) -> Section:
    t = inp.test
    f = np.asarray(t.f)
    rows = [
        ["file", inp.source],
        ["FRF kind", t.kind],
        ["frequency lines", f"{f.size} lines, {fmt(f[0])} – {fmt(f[-1])} Hz"],
        ["line spacing", f"{fmt(np.median(np.diff(f)))} Hz" if f.size > 1 else "–"],
        ["responses", ", ".join(str(d) for d in t.response)],
        ["references", ", ".join(str(d) for d in t.reference)],
    ]
    meta = dict(getattr(t, "metadata", {}) or {})
    for key, val in meta.items():
        if key in ("nodes", "rejected_impacts", "rejected", "impacts"):
            continue
        if isinstance(val, str) and _is_blank(val):
            continue  # "NONE" / empty fields of the file carry no information
        if isinstance(val, (str, int, float, np.integer, np.floating, bool)):
            rows.append([str(key), fmt(val) if not isinstance(val, str) else val])
    nodes = meta.get("nodes")
    blocks: list = [Table(["item", "value"], rows, caption="Test description", name="test_description")]
    if isinstance(nodes, dict) and nodes:
        node_rows = [
            [str(k), *[fmt(c) for c in list(v)[:3]]] for k, v in sorted(nodes.items(), key=lambda kv: int(kv[0]))
        ]
        blocks.append(
            Table(["node", "x [m]", "y [m]", "z [m]"], node_rows, caption="Test geometry", name="geometry")
        )
    for note in inp.notes:
        blocks.append(Paragraph(note, "note"))
    # data quality
    if t.coherence is not None:
        labels = [f"{r}/{q}" for r in t.response for q in t.reference]
        summ = coherence_summary(t.f, np.asarray(t.coherence).reshape(t.n_f, -1), labels)
        blocks.append(
            Table(
                ["channel", "mean coherence", "min coherence", "f at min [Hz]", "lines < 0.9"],
                [
                    [s["channel"], fmt(s["mean"], 3), fmt(s["min"], 3), fmt(s["f_at_min"]),
                     f"{100 * s['share_below']:.1f} %"]
                    for s in summ
                ],
                caption="Data quality: ordinary coherence per channel",
                name="coherence_summary",
            )
        )
        blocks.append(
            FigureBlock("coherence", plots.plot_coherence(t, title="Ordinary coherence").figure,
                        "Ordinary coherence of every measured channel (dotted: 0.9).")
        )
    else:
        blocks.append(Paragraph("The file holds no coherence: data quality cannot be assessed from it.", "warn"))
    if inp.rejected_impacts:
        keys = []
        for r in inp.rejected_impacts:
            for k in r:
                if k not in keys:
                    keys.append(k)
        blocks.append(
            Table(keys, [[fmt(r.get(k)) if not isinstance(r.get(k), str) else r.get(k) for k in keys]
                         for r in inp.rejected_impacts],
                  caption=f"Rejected impacts ({len(inp.rejected_impacts)})", name="rejected_impacts")
        )
    else:
        blocks.append(Paragraph(_rejected_count_text(meta)))
    return Section("Test description and data quality", blocks)


def _is_blank(value: str) -> bool:
    """True for placeholder text fields ("NONE", "none", "", whitespace)."""
    return value.strip().upper() in ("", "NONE")


def _rejected_count_text(meta: dict) -> str:
    """Sentence on rejected impacts when the file lists none individually.

    The UFF processing line of :mod:`ematk.io` records only their number
    (``metadata["n_rejected_impacts"]``, from ``rejected=N``).
    """
    n = meta.get("n_rejected_impacts")
    try:
        n = None if n is None or isinstance(n, bool) else int(n)
    except (TypeError, ValueError):
        n = None
    if n is None or n < 0:
        return "Rejected impacts: none recorded in the file's metadata (neither a list nor a count)."
    if n == 0:
        return "No impacts were rejected during acquisition (count recorded in the FRF file)."
    return (f"{n} impact{'s were' if n != 1 else ' was'} rejected during acquisition "
            "(details not in the FRF file).")


def _modal_test_section(inp: ComparisonInputs) -> Section:
    blocks: list = []
    if inp.stabilization is not None:
        sel = None if inp.test_modes is None else inp.test_modes.f_hz
        res = plots.plot_stabilization(inp.stabilization, frf=inp.test, selected_f_hz=sel,
                                       title=f"Stabilization diagram ({inp.method})")
        blocks.append(FigureBlock("stabilization", res.figure,
                                  "Poles against model order; vertical lines: automatically selected modes."))
    m = inp.test_modes
    if m is not None and m.n:
        corrected = inp.window_tau is not None
        # eta in test_modes is window-corrected when window_tau is set; show
        # zeta of the same corrected pole (zeta = sin(arctan(eta) / 2), the
        # viscous ratio of lambda^2 = omega_r^2 (1 + i eta)), not the fitted one
        zeta = _zeta_from_eta(m.eta) if corrected else m.zeta
        na_used: set[str] = set()

        def cell(v: float, digits: int, column: str) -> str:
            if v is None or not math.isfinite(float(v)):
                na_used.add(column)
                return "n/a"
            return fmt(v, digits)

        rows = [
            [r + 1, fmt(m.f_hz[r], 5), cell(m.f_std[r], 2, "σ(f)"), fmt(m.eta[r], 3),
             cell(m.eta_std[r], 2, "σ(η)"), cell(zeta[r], 3, "ζ"), cell(m.mpc[r], 3, "MPC")]
            for r in range(m.n)
        ]
        cap = f"Modes identified from the test ({inp.method})"
        if corrected:
            cap += (f"; η corrected for the exponential window (τ = {inp.window_tau:g} s) and ζ of the same "
                    "corrected pole, ζ = sin(arctan(η)/2)")
        else:
            cap += "; no exponential-window correction (none recorded or given)"
        blocks.append(Table(["mode", "f [Hz]", "σ(f) [Hz]", "η [-]", "σ(η) [-]", "ζ [-]", "MPC [-]"], rows,
                            caption=cap, name="test_modes"))
        notes = []
        std_na = sorted(na_used & {"σ(f)", "σ(η)"})
        if std_na:
            notes.append(
                f"n/a in {' and '.join(std_na)}: the modal estimator gave no standard deviation for these "
                "modes. PolyMAX without the nonlinear LSFD refinement (the default; 'ematk report --refine' "
                "estimates them from the LSFD covariance) and peak picking have no uncertainty model, and a "
                "jackknife needs enough data groups per mode."
            )
        other_na = sorted(na_used - {"σ(f)", "σ(η)"})
        if other_na:
            notes.append(f"n/a in {' and '.join(other_na)}: not provided by the modal estimator for these modes.")
        for text in notes:
            blocks.append(Paragraph(text, "note"))
    else:
        blocks.append(Paragraph("No test modes were identified.", "warn"))
    return Section("Modal identification of the test", blocks)


def _zeta_from_eta(eta: np.ndarray) -> np.ndarray:
    """Viscous ratio [-] of ``lambda^2 = omega_r^2 (1 + i eta)``: ``sin(arctan(eta) / 2)`` (NaN stays NaN)."""
    from ..modal.poles import hysteretic_to_viscous

    eta = np.asarray(eta, dtype=float)
    return np.asarray(hysteretic_to_viscous(np.ones_like(eta), eta)[1], dtype=float)


def _frf_section(inp: ComparisonInputs) -> Section:
    blocks: list = []
    if inp.channel is None:
        return Section("FRF: test versus model", [Paragraph("No model FRF to compare.", "warn")])
    resp, ref = inp.channel
    traces, labels = [inp.test.select([resp], [ref])], ["test"]
    for frf, lab in ((inp.initial, "initial model"), (inp.updated, "updated model")):
        if frf is not None:
            traces.append(frf)
            labels.append(lab)
    kind = inp.test.kind
    ub = inp.update_band
    for style, what, rng in (
        ("realimag", "real and imaginary parts (Fig. 4b,c / 5 style)"
         + (f", over the update band {ub[0]:.0f}–{ub[1]:.0f} Hz" if ub else ""), ub),
        ("magphase", "magnitude and phase", None),
    ):
        sub = traces if rng is None else [t.band(*rng) for t in traces]
        res = plots.plot_frf_overlay(sub, labels, kind=kind, style=style, title=f"{kind} {resp}/{ref}")
        blocks.append(FigureBlock(f"frf_{style}", res.figure,
                                  f"Test (+) against the initial and the updated model, {resp}/{ref}: {what}."))
    if inp.all_updated is not None and inp.test.n_out * inp.test.n_in > 1:
        models = [m for m in (inp.all_initial, inp.all_updated) if m is not None]
        labels = ["test"] + (["initial model"] if inp.all_initial is not None else []) + ["updated model"]
        res = plots.plot_frf_channels([inp.test, *models], labels, title="All measured channels")
        blocks.append(FigureBlock("frf_channels", res.figure,
                                  "Magnitude of every measured channel: test (+), initial and updated model."))
    return Section("FRF: test versus initial and updated model", blocks)


def _modal_comparison_section(inp: ComparisonInputs) -> Section:
    t, m = inp.test_modes, inp.model_modes
    if t is None or m is None or not t.n or not m.n:
        return Section("Modal comparison", [Paragraph("Test or model modes missing.", "warn")])
    pairs = pair_modes(t.f_hz, m.f_hz, inp.mac)
    paired_model = {j for _, j in pairs}
    rows = []
    for i, j in pairs:
        macv = np.nan if inp.mac is None else float(np.asarray(inp.mac)[i, j])
        rows.append([
            f"{i + 1} ↔ {j + 1}", fmt(t.f_hz[i], 5), fmt(m.f_hz[j], 5),
            fmt(percent_difference(m.f_hz[j], t.f_hz[i]), percent=True),
            fmt(t.eta[i], 3), fmt(m.eta[j], 3),
            fmt(percent_difference(m.eta[j], t.eta[i]), percent=True), fmt(macv, 3),
        ])
    blocks: list = [
        Table(["test ↔ model", "f test [Hz]", "f model [Hz]", "Δf", "η test [-]", "η model [-]", "Δη", "MAC"],
              rows, caption="Test modes beside the updated model's (Table 2 style: f, η), paired by MAC and "
                            "frequency; Δ = (model − test) / test", name="modal_comparison")
    ]
    unpaired_t = [i for i in range(t.n) if i not in {p[0] for p in pairs}]
    if unpaired_t:
        blocks.append(Paragraph("Test modes without a model partner: "
                                + ", ".join(f"{i + 1} ({fmt(t.f_hz[i])} Hz)" for i in unpaired_t)))
    band_hi = float(np.max(inp.test.f))
    model_only = [j for j in range(m.n) if j not in paired_model and m.f_hz[j] <= band_hi]
    if model_only:
        blocks.append(Paragraph("Model modes in the test band without a test partner (not excited, not "
                                "observed at the measured points, or not identified): "
                                + ", ".join(f"{j + 1} ({fmt(m.f_hz[j])} Hz)" for j in model_only)))
    if inp.initial_modes is not None and inp.initial_modes.n:
        im = inp.initial_modes
        rows = [[j + 1, fmt(im.f_hz[j], 5), fmt(im.eta[j], 3),
                 fmt(m.f_hz[j], 5) if j < m.n else "–", fmt(m.eta[j], 3) if j < m.n else "–"]
                for j in range(im.n)]
        blocks.append(Table(["model mode", "f initial [Hz]", "η initial [-]", "f updated [Hz]", "η updated [-]"],
                            rows, caption="Model modes before and after updating", name="model_modes"))
    return Section("Modal comparison (Table 2 style)", blocks)


def _param_section(inp: ComparisonInputs) -> Section:
    blocks: list = [Paragraph(w, "warn") for w in inp.warnings]
    if inp.model_description:
        blocks.append(Paragraph(inp.model_description))
    if inp.params:
        level = next((p.ci_level for p in inp.params if p.ci_level), None)
        ci_head = f"{int(round(100 * level))} % CI" if level else "confidence interval"
        has_truth = any(p.truth is not None for p in inp.params)
        head = ["parameter", "unit", "initial", "identified", "std. error", "rel. std. error", ci_head]
        if has_truth:
            head += ["true value", "error"]
        rows = []
        for p in inp.params:
            rel = (100 * p.stderr / abs(p.value)) if (p.stderr is not None and p.value) else None
            ci = "–" if p.ci is None else f"[{fmt(p.ci[0])}, {fmt(p.ci[1])}]"
            row = [p.name if p.vary else f"{p.name} (fixed)", p.unit, fmt(p.initial), fmt(p.value, 5),
                   fmt(p.stderr, 3), "–" if rel is None or not math.isfinite(rel) else f"{rel:.2f} %", ci]
            if has_truth:
                row += [fmt(p.truth, 5), fmt(percent_difference(p.value, p.truth), percent=True)
                        if p.truth is not None else "–"]
            rows.append(row)
        methods = sorted({p.ci_method for p in inp.params if p.ci is not None and p.ci_method})
        cap = "Identified support parameters" + (f"; confidence intervals: {', '.join(methods)}" if methods else "")
        blocks.append(Table(head, rows, caption=cap, name="parameters"))
    if inp.correlation is not None:
        names, c = inp.correlation
        c = np.asarray(c, dtype=float)
        blocks.append(Table(["", *names], [[n, *[fmt(v, 3) for v in c[i]]] for i, n in enumerate(names)],
                            caption="Correlation matrix of the identified parameters", name="correlation"))
    if inp.fit_summary:
        blocks.append(Table(["item", "value"], [[k, v] for k, v in inp.fit_summary],
                            caption="Fit summary", name="fit_summary"))
    return Section("Identified support parameters", blocks)


def _residual_section(inp: ComparisonInputs) -> Section:
    if not inp.bands:
        return Section("Residuals by band", [Paragraph("No band residuals computed.", "warn")])
    rows = []
    names, vals = [], []
    for name, b0, b1 in inp.bands:
        b0 = b0 if isinstance(b0, BandMetrics) else None
        rows.append([name, b1.n_lines, fmt(None if b0 is None else b0.residual, 3), fmt(b1.residual, 3),
                     fmt(None if b0 is None else b0.frac, 3), fmt(b1.frac, 3),
                     fmt(None if b0 is None else b0.log_mag_rms, 3), fmt(b1.log_mag_rms, 3)])
        names.append(name)
        vals.append([np.nan if b0 is None else b0.residual, b1.residual])
    blocks: list = [
        Table(["band", "lines", "residual initial", "residual updated", "FRAC initial", "FRAC updated",
               "log|H| RMS initial [dec]", "log|H| RMS updated [dec]"], rows,
              caption="FRF residuals by band: ||H_model − H_test|| / ||H_test||, FRAC and RMS log-magnitude error",
              name="residuals"),
        FigureBlock("residuals", plots.plot_residuals(names, vals, ["initial model", "updated model"],
                                                      title="Normalised FRF residual by band").figure,
                    "Normalised complex FRF residual per band, initial and updated model."),
    ]
    return Section("Residuals by band", blocks)


def _shapes_section(inp: ComparisonInputs) -> Section:
    if inp.shape_x is None or inp.shape_w is None:
        return Section("Model mode shapes", [Paragraph("Model mode shapes not available.", "warn")])
    m = inp.model_modes
    t = inp.test_modes
    pairs = pair_modes(t.f_hz, m.f_hz, inp.mac) if (t is not None and m is not None and t.n and m.n) else []
    modes = sorted({j for _, j in pairs}) or list(range(min(6, np.asarray(inp.shape_w).shape[1])))
    modes = modes[:9]
    x = np.asarray(inp.shape_x)
    labels = [f"r = {j + 1}" + (f", {m.f_hz[j]:.1f} Hz" if m is not None else "") for j in modes]
    shapes = {"U": np.asarray(inp.shape_u)[:, modes], "W": np.asarray(inp.shape_w)[:, modes]}
    blocks: list = [
        Paragraph("Updated model's eigenfunctions of the paired modes, normalised by Eq. 23 and then rotated "
                  "so that each mode's largest entry is real and 1 (Fig. 8 style; real parts shown)."),
        FigureBlock("mode_shapes", plots.plot_mode_shapes(x, shapes, labels, normalize=True,
                                                          title="Model mode shapes U(x), W(x)").figure,
                    "Axial U(x) and transverse W(x) eigenfunctions of the updated model."),
        FigureBlock("complex_plane", plots.plot_complex_plane(
            {"w": shapes["W"], "u": shapes["U"]}, labels,
            title="Eigenfunction values in the complex plane (Fig. 11 style)").figure,
            "Imaginary against real part of W (o) and U (+) along the beam: a straight line is a normal "
            "mode, an ellipse a complex mode."),
    ]
    return Section("Model mode shapes of the paired modes", blocks)


def comparison_document(inp: ComparisonInputs, title: str | None = None) -> ReportData:
    """The test-versus-model report for the given inputs.

    Parameters
    ----------
    inp : ComparisonInputs
        Data to show.
    title : str, optional
        Report title (default "Test versus model: <source>").

    Returns
    -------
    ReportData
        Sections: test description and data quality; modal identification;
        FRF overlays; modal comparison; identified parameters; residuals by
        band; model mode shapes.
    """
    sections = [
        _description_section(inp),
        _modal_test_section(inp),
        _frf_section(inp),
        _modal_comparison_section(inp),
        _param_section(inp),
        _residual_section(inp),
        _shapes_section(inp),
    ]
    return ReportData(title or f"Test versus model: {inp.source}", sections,
                      subtitle=inp.model_description or inp.source)
