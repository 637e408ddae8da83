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

from ..errors import EmatkError
from . import plots
from .compare import RESIDUAL_LABEL, BandMetrics, coherence_summary, pair_modes, percent_difference
from .html import FigureBlock, Paragraph, ReportData, Section, Table

__all__ = ["ModeSet", "ParameterRow", "ComparisonInputs", "comparison_document", "fmt", "FIGURE_STEMS",
           "ISOLATOR_KEYS", "isolator_sections"]

#: Names of every figure the comparison document can hold (the PNG file stems of the report).
FIGURE_STEMS: tuple[str, ...] = (
    "coherence", "stabilization", "frf_realimag", "frf_magphase", "frf_channels", "residuals",
    "mode_shapes", "complex_plane", "support_curve", "support_magnitude",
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
    shapes : ndarray, shape (n, n_dof), optional
        Complex shapes at ``dofs``, one row per mode (ematk's mode-shape layout; used for
        MAC pairing).  An array that fits only (n_dof, n) (the layout before issue 12) is
        read that way with a :class:`DeprecationWarning`; a square one as (n, n_dof) with a
        :class:`FutureWarning` (:func:`ematk.modal.shape_layout.mode_rows`).
    dofs : sequence of str, optional
        Labels of the shape rows.
    label : str
        Name used in table headers ("test", "updated model").
    layout : {None, "modes_points", "points_modes"}
        Layout of the ``shapes`` given (None: see ``shapes``; ``"points_modes"``: (n_dof, n),
        transposed); ``"modes_points"`` after construction (the stored rows).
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
    layout: str | None = None

    def __post_init__(self) -> None:
        self.f_hz = np.asarray(self.f_hz, dtype=float).reshape(-1)
        n = self.f_hz.size
        self.eta = np.asarray(self.eta, dtype=float).reshape(-1)
        for name in ("f_std", "eta_std", "zeta", "mpc"):
            v = getattr(self, name)
            setattr(self, name, np.full(n, np.nan) if v is None else np.asarray(v, dtype=float).reshape(-1))
        if self.shapes is not None:
            from ..modal.shape_layout import mode_rows

            self.shapes = mode_rows(self.shapes, "shapes", layout=self.layout, n_modes=n,
                                    n_points=None if self.dofs is None else len(self.dofs), func="ModeSet")
            self.layout = "modes_points"  # what the stored array is now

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
            # a ModalTable's shapes are (n_dof, n_modes): one row per mode here
            shapes=None if opt("shapes") is None else opt("shapes").T,
            dofs=None if getattr(table, "dofs", None) is None else [str(d) for d in table.dofs],
            label=label,
            layout="modes_points",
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
    shape_u, shape_w : ndarray (n_model, n_x) or None
        Model eigenfunctions U_r(x), W_r(x) [-] of every model mode, one row per mode
        (``Modes.shapes(x)``'s layout; an array that fits only (n_x, n_model) is read that
        way with a :class:`DeprecationWarning`, a square one as (n_model, n_x) with a
        :class:`FutureWarning`).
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
    shape_layout : {None, "modes_points", "points_modes"}
        Layout of ``shape_u`` / ``shape_w`` (None: see ``shape_u``).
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
    shape_layout: str | None = None

    def __post_init__(self) -> None:
        if self.shape_x is None:
            return
        from ..modal.shape_layout import mode_rows

        n_x = np.asarray(self.shape_x).size
        for name in ("shape_u", "shape_w"):
            v = getattr(self, name)
            if v is not None:
                setattr(self, name, mode_rows(v, name, layout=self.shape_layout, n_points=n_x,
                                              func="ComparisonInputs"))
        self.shape_layout = "modes_points"  # what the stored arrays are now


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
    chan = f" ({inp.channel[0]}/{inp.channel[1]})" if inp.channel else ""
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
              caption=f"FRF residuals by band{chan}: {RESIDUAL_LABEL} (the definition and bands of ematk "
                      "update, ematk.update.diagnostics.band_residuals), FRAC and RMS log-magnitude error",
              name="residuals"),
        FigureBlock("residuals", plots.plot_residuals(names, vals, ["initial model", "updated model"],
                                                      ylabel="||H_m − H_t|| / ||H_t|| [-]",
                                                      title="Normalised FRF residual by band").figure,
                    f"{RESIDUAL_LABEL[0].upper() + RESIDUAL_LABEL[1:]}{chan}, initial and updated model."),
    ]
    return Section("Residuals by band", blocks)


def _shapes_section(inp: ComparisonInputs) -> Section:
    if inp.shape_x is None or inp.shape_w is None:
        return Section("Model mode shapes", [Paragraph("Model mode shapes not available.", "warn")])
    m = inp.model_modes
    t = inp.test_modes
    pairs = pair_modes(t.f_hz, m.f_hz, inp.mac) if (t is not None and m is not None and t.n and m.n) else []
    modes = sorted({j for _, j in pairs}) or list(range(min(6, np.asarray(inp.shape_w).shape[0])))
    modes = modes[:9]
    x = np.asarray(inp.shape_x)
    labels = [f"r = {j + 1}" + (f", {m.f_hz[j]:.1f} Hz" if m is not None else "") for j in modes]
    shapes = {"U": np.asarray(inp.shape_u)[modes], "W": np.asarray(inp.shape_w)[modes]}  # (n, n_x)
    blocks: list = [
        Paragraph("Updated model's eigenfunctions of the paired modes, normalised by Eq. 23 and then rotated "
                  "so that each mode's largest entry is real and 1 (Fig. 8 style; real parts shown)."),
        FigureBlock("mode_shapes", plots.plot_mode_shapes(x, shapes, labels, normalize=True, layout="modes_points",
                                                          title="Model mode shapes U(x), W(x)").figure,
                    "Axial U(x) and transverse W(x) eigenfunctions of the updated model."),
        FigureBlock("complex_plane", plots.plot_complex_plane(
            {"w": shapes["W"], "u": shapes["U"]}, labels, layout="modes_points",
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


# ------------------------------------------------------------------ isolator (ematk update --json)
#: Keys of the ``ematk update --json`` object the isolator sections read (issue 14); an older object
#: without some of them still renders, and says what is missing.
ISOLATOR_KEYS: tuple[str, ...] = (
    "support_law", "beam_theory", "adequate", "x_supports_m", "params", "support_curve", "iso10846",
    "adequacy", "chi2_bands", "chi2_reduced", "law_scores",
)


def _num(x: Any) -> float | None:
    try:
        v = float(x)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def _missing(result: Any, keys: Sequence[str]) -> list[str]:
    return [k for k in keys if not isinstance(result, dict) or result.get(k) is None]


def _missing_note(keys: Sequence[str]) -> Paragraph:
    return Paragraph(f"Not in this result: {', '.join(keys)} (written by an older ematk update, or not "
                     "computed); the parts that need them are not shown.", "warn")


def _law_text(law: Any) -> str:
    if isinstance(law, dict):
        name = str(law.get("law", law.get("name", "?")))
        pars = ", ".join(f"{k} = {fmt(v) if not isinstance(v, list) else '[' + ', '.join(fmt(x) for x in v) + ']'}"
                         for k, v in law.items() if k not in ("law", "name"))
        return f"{name} ({pars})" if pars else name
    return "–" if law is None else str(law)


def _truth_curve(truth: Any, curve: Any, beam: Any) -> tuple[dict | None, str]:
    """``({f_hz, kbar, eta, k_t_n_per_m, label}, note)`` of a truth dict (truth.json forms), or (None, why)."""
    if not isinstance(truth, dict):
        return None, "no truth given"
    sup = truth.get("supports") if isinstance(truth.get("supports"), dict) else {}
    for holder in (truth, sup):
        for key in ("support_curve", "curve", "truth_curve"):
            c = holder.get(key)
            if isinstance(c, dict):
                f = c.get("f_hz", c.get("f_centre_hz"))
                if f is not None:
                    return {**c, "f_hz": f, "label": "truth"}, f"truth curve ({key})"
    if truth.get("f_hz") is not None:
        return {**truth, "label": "truth"}, "truth curve"
    from ..beam import Beam
    from ..beam.laws import (
        HystereticLaw,
        eta_curve,
        k_magnitude,
        kbar_curve,
        law_from_dict,
        third_octave_centres,
    )

    b = beam
    bd = truth.get("beam")
    if b is None and isinstance(bd, dict) and all(k in bd for k in ("E_Pa", "rho_kg_m3", "L_m", "A_m2", "I_m4")):
        b = Beam(float(bd["E_Pa"]), float(bd["rho_kg_m3"]), float(bd["L_m"]), float(bd["A_m2"]), float(bd["I_m4"]))
    b = Beam.paper() if b is None else b
    law = None
    for holder in (truth, sup):
        for key in ("law", "support_law", "transverse_law"):
            d = holder.get(key)
            if isinstance(d, dict) and "law" in d:
                try:
                    law = law_from_dict(d)
                except EmatkError as exc:
                    return None, f"truth law not readable: {exc}"
                break
        if law is not None:
            break
    if law is None and _num(sup.get("kbar")) is not None:
        law = HystereticLaw.from_kbar(float(sup["kbar"]), _num(sup.get("gamma")) or 0.0, b)
    if law is None:
        return None, "the truth holds neither a curve nor a law"
    f_c = np.asarray((curve or {}).get("f_hz") or [20.0, 3500.0], dtype=float)
    f_c = f_c[np.isfinite(f_c) & (f_c > 0)]
    lo, hi = (float(f_c.min()), float(f_c.max())) if f_c.size else (20.0, 3500.0)
    f = third_octave_centres(lo, hi) if hi > lo else np.array([lo])
    return ({"f_hz": f, "kbar": kbar_curve(law, f, b), "eta": eta_curve(law, f), "k_t_n_per_m": k_magnitude(law, f),
             "label": "truth"}, f"truth law {law.name} at the one-third-octave centres")


def _model_section(result: dict) -> Section:
    blocks: list = []
    miss = _missing(result, ("beam_theory", "support_law", "x_supports_m", "adequate", "chi2_reduced"))
    if miss:
        blocks.append(_missing_note(miss))
    adequate = result.get("adequate")
    adequacy = result.get("adequacy") if isinstance(result.get("adequacy"), dict) else {}
    reasons = [str(r) for r in (adequacy.get("reasons") or [])]
    if adequate is True:
        blocks.append(Paragraph("Model adequate: the fit is within the noise floor in every band, the sub-band "
                                "parameters agree within their errors and no parameter ran off (see below)."))
    elif adequate is False:
        blocks.append(Paragraph("WARNING: the model is NOT adequate for these data; its parameters and curves "
                                "describe the best fit of a wrong model and their bands do not cover the error "
                                "of the model.", "warn"))
        blocks.extend(Paragraph(f"WARNING: {r}", "warn") for r in reasons)
    else:
        blocks.append(Paragraph("No adequacy verdict in this result.", "warn"))
    xs = result.get("x_supports_m") or []
    rows = [
        ["beam theory", str(result.get("beam_theory") or "–")],
        ["support law", _law_text(result.get("law") if isinstance(result.get("law"), dict)
                                  else result.get("support_law"))],
        ["support positions", ", ".join(f"x{i + 1} = {fmt(x, 5)} m" for i, x in enumerate(xs)) or "–"],
        ["adequate", "–" if adequate is None else fmt(bool(adequate))],
        ["reduced chi-square (noise-floor units, ≈ 1 when the model fits)", fmt(result.get("chi2_reduced"))],
        ["degrees of freedom", fmt(result.get("chi2_dof"))],
        ["noise floor", str(result.get("noise_source") or adequacy.get("noise_source") or "–")],
    ]
    blocks.append(Table(["item", "value"], rows, caption="Isolator model and adequacy", name="isolator_model"))
    bands = result.get("chi2_bands")
    if isinstance(bands, list) and bands:
        brow = []
        for b in bands:
            b = b if isinstance(b, dict) else {}
            dof = _num(b.get("dof"))
            lim = _num(b.get("limit"))
            brow.append([fmt(b.get("frf")), f"{fmt(b.get('f_min'))} – {fmt(b.get('f_max'))}",
                         fmt(b.get("chi2_reduced")), fmt(b.get("dof")),
                         fmt(None if lim is None or not dof else lim / dof),
                         "ok" if b.get("ok") is True else ("ABOVE the floor" if b.get("ok") is False else "–")])
        blocks.append(Table(["FRF", "band [Hz]", "chi² / dof", "dof", "limit / dof", "verdict"], brow,
                            caption="Chi-square per band in units of the file's noise floor (the H1 variance); "
                                    "about 1 when the model fits, above the limit = the model misses the data "
                                    "there", name="chi2_bands"))
    elif "chi2_bands" not in miss:
        blocks.append(_missing_note(["chi2_bands"]))
    params = result.get("params")
    if isinstance(params, dict) and params:
        prow = []
        for n, p in params.items():
            p = p if isinstance(p, dict) else {"value": p}
            v, s = _num(p.get("value")), _num(p.get("stderr"))
            rel = f"{100 * s / abs(v):.2f} %" if (v and s is not None) else "–"
            prow.append([n, fmt(v, 5), fmt(s, 3), rel])
        kind = result.get("stderr_kind")
        blocks.append(Table(["parameter", "value", "std. error", "rel. std. error"], prow,
                            caption="Identified parameters (value ± standard error"
                                    + (f": {kind}" if kind else " of the update") + ")",
                            name="isolator_params"))
    return Section("Isolator identification: model and adequacy", blocks)


def _law_section(result: dict) -> Section:
    scores = result.get("law_scores")
    if not isinstance(scores, list) or not scores:
        return Section("Support law comparison", [_missing_note(["law_scores"])])
    bics = [_num((s or {}).get("bic")) for s in scores if isinstance(s, dict)]
    best = min((b for b in bics if b is not None), default=None)
    rows = []
    for s in scores:
        s = s if isinstance(s, dict) else {}
        bic = _num(s.get("bic"))
        rows.append([str(s.get("law", "?")), fmt(s.get("n_params")), fmt(s.get("chi2"), 6),
                     fmt(s.get("chi2_reduced")), fmt(bic, 6),
                     fmt(None if bic is None or best is None else bic - best, 6), "chosen" if s.get("chosen") else ""])
    return Section("Support law comparison", [
        Table(["law", "parameters", "chi²", "chi² / dof", "BIC", "ΔBIC", ""], rows,
              caption="Candidate support laws fitted to the same data: chi-square against the noise floor and "
                      "the Bayesian information criterion BIC = chi² + n_params ln(n_values) (lower is better; "
                      "ΔBIC above about 10 is strong evidence against a law)",
              name="law_scores")])


def _curve_section(result: dict, truth: Any, beam: Any) -> Section:
    curve = result.get("support_curve")
    if not isinstance(curve, dict) or curve.get("f_hz") is None:
        return Section("Support curves", [_missing_note(["support_curve"])])
    from .plots.support import curve_arrays

    try:
        c = curve_arrays(curve)
    except EmatkError as exc:
        return Section("Support curves", [Paragraph(f"The support curve cannot be drawn: {exc}", "warn")])
    level = _num(curve.get("level")) or 0.95
    tc, tnote = _truth_curve(truth, curve, beam) if truth is not None else (None, "")
    blocks: list = []
    miss = [k for k in ("kbar", "kbar_ci95", "eta", "eta_ci95", "k_t_n_per_m", "k_t_ci95") if k not in c]
    if miss:
        blocks.append(_missing_note([f"support_curve.{k}" for k in miss]))
    f = c["f_hz"]
    method = {"delta": "delta method", "monte_carlo": "Monte-Carlo"}.get(str(curve.get("method")), "")
    band_txt = f"{round(100 * level)} % bands" + (f" ({method})" if method else "")
    blocks.append(FigureBlock("support_curve", plots.plot_support_curve(
        curve, truth=tc, level=level, title="Identified support curve").figure,
        f"kbar(f) = Re k_t* L³/(EI) and η(f) = Im k*/Re k* from {fmt(f.min())} to {fmt(f.max())} Hz with "
        f"{band_txt}" + (f"; circles: {tnote}" if tc else "") + "."))
    iso = result.get("iso10846") if isinstance(result.get("iso10846"), list) else None
    blocks.append(FigureBlock("support_magnitude", plots.plot_stiffness_magnitude(
        curve, iso_rows=iso, truth=tc, level=level, title="Dynamic stiffness |k_t*(f)|").figure,
        f"|k_t*(f)| [N/m] with {band_txt}" + ("; steps: one-third-octave band levels 10^(L_k/20)" if iso else "")
        + "."))
    if truth is not None and tc is None:
        blocks.append(Paragraph(f"Truth not shown: {tnote}.", "warn"))
    if tc is not None:
        blocks.append(_truth_table(c, tc, tnote))
    return Section("Support curves", blocks)


def _interp_log(f: np.ndarray, fq: np.ndarray, y: np.ndarray | None) -> np.ndarray:
    if y is None:
        return np.full(fq.shape, np.nan)
    ok = np.isfinite(y)
    if np.count_nonzero(ok) < 2:
        return np.full(fq.shape, np.nan)
    out = np.interp(np.log(fq), np.log(f[ok]), y[ok])
    return np.where((fq >= f[ok].min() * (1 - 1e-9)) & (fq <= f[ok].max() * (1 + 1e-9)), out, np.nan)


def _truth_table(c: dict, tc: dict, tnote: str) -> Table:
    f = c["f_hz"]
    ft = np.asarray(tc["f_hz"], dtype=float)
    cols = {}
    for key in ("kbar", "eta"):
        ci = c.get(f"{key}_ci95")
        cols[key] = (_interp_log(f, ft, c.get(key)),
                     _interp_log(f, ft, None if ci is None else ci[:, 0]),
                     _interp_log(f, ft, None if ci is None else ci[:, 1]),
                     np.asarray(tc.get(key), dtype=float) if tc.get(key) is not None else np.full(ft.shape, np.nan))
    rows = []
    for j, fj in enumerate(ft):
        row = [fmt(fj, 4)]
        for key in ("kbar", "eta"):
            v, lo, hi, t = (a[j] for a in cols[key])
            inside = "–" if not (np.isfinite(lo) and np.isfinite(hi) and np.isfinite(t)) else (
                "yes" if lo <= t <= hi else "NO")
            row += [fmt(v), f"[{fmt(lo)}, {fmt(hi)}]", fmt(t), inside]
        rows.append(row)
    return Table(["f [Hz]", "k̄ identified", "k̄ 95 % band", "k̄ truth", "in band", "η identified", "η 95 % band",
                  "η truth", "in band"], rows,
                 caption=f"Identified curve beside the truth ({tnote}); identified values interpolated in log f",
                 name="truth_comparison")


def _iso_section(result: dict) -> Section:
    rows_in = result.get("iso10846")
    if not isinstance(rows_in, list):
        return Section("ISO 10846 dynamic transfer stiffness", [_missing_note(["iso10846"])])
    if not rows_in:
        return Section("ISO 10846 dynamic transfer stiffness", [
            Paragraph("No one-third-octave band lies fully inside the fitted range.", "warn")])
    rows = []
    for r in rows_in:
        r = r if isinstance(r, dict) else {}
        Lci = r.get("L_k_ci95") or [None, None]
        eci = r.get("eta_ci95") or [None, None]
        L = _num(r.get("L_k_db"))
        rows.append([fmt(r.get("f_nominal_hz")), f"{fmt(r.get('f_lo_hz'))} – {fmt(r.get('f_hi_hz'))}",
                     "–" if L is None else f"{L:.2f}",
                     "–" if _num(Lci[0]) is None or _num(Lci[1]) is None else f"[{Lci[0]:.2f}, {Lci[1]:.2f}]",
                     fmt(r.get("k_t_n_per_m")), fmt(r.get("eta")), f"[{fmt(eci[0])}, {fmt(eci[1])}]"])
    return Section("ISO 10846 dynamic transfer stiffness", [
        Table(["band [Hz] (nominal)", "edges [Hz]", "L_k [dB re 1 N/m]", "L_k 95 % band [dB]", "|k_t| [N/m]",
               "η [-]", "η 95 % band"], rows,
              caption="Per one-third-octave band (IEC 61260-1 base-10 bands, only those fully inside the fitted "
                      "range): dynamic transfer stiffness level L_k = 10 lg(<|k_t|²>/(1 N/m)²) over the band and "
                      "the mean loss factor η", name="iso10846")])


def isolator_sections(result: Any, *, truth: Any = None, beam: Any = None) -> list[Section]:
    """Report sections of an isolator identification, rendered from the ``ematk update --json`` object.

    Parameters
    ----------
    result : dict
        The ``ematk update --json`` object.  Read: ``beam_theory``, ``support_law`` (name or law
        dict), ``x_supports_m``, ``adequate``, ``adequacy`` (``reasons``), ``chi2_reduced``,
        ``chi2_dof``, ``noise_source``, ``chi2_bands``, ``params``, ``law_scores``
        ``[{law, n_params, chi2, bic, chosen}]``, ``support_curve`` (see
        :func:`ematk.update.curves.support_curve`) and ``iso10846`` rows
        (:func:`ematk.update.curves.iso10846_rows`).  Missing keys (an older object) make the
        section say what is missing; nothing raises.
    truth : dict, optional
        A ``truth.json`` object: a curve (``support_curve`` / ``curve`` with ``f_hz``, ``kbar``,
        ``eta``, ``k_t_n_per_m``, at the top level or under ``supports``), or a law dict
        (``law``) evaluated at the one-third-octave centres, or the old ``supports``
        ``{kbar, gamma}``; overlaid on the curves and tabulated beside them.
    beam : ematk.beam.Beam, optional
        Beam for a truth law's kbar (default: ``truth["beam"]``, else the paper's beam).

    Returns
    -------
    list of Section
        Model and adequacy; support law comparison; support curves; ISO 10846 table.
    """
    if not isinstance(result, dict):
        return [Section("Isolator identification", [Paragraph(
            f"No ematk update result to show (got {type(result).__name__}).", "warn")])]
    return [_model_section(result), _law_section(result), _curve_section(result, truth, beam), _iso_section(result)]
