"""The whole chain on a lab file: import, modal fit, model update, report.

:func:`run_report` is what ``ematk report TEST_FILE`` runs:

1. import the measured FRFs with :func:`ematk.io.read_frf` (geometry,
   coherence and metadata as the file holds them);
2. fit the test's modes (PolyMAX with automatic pole selection, or RFP);
3. update the paper's beam model (:class:`ematk.update.PaperBeamBuilder`,
   exact direct solution) to every measured channel with
   :func:`ematk.update.update` (data-driven start, multi-start, polish);
4. compare: test modes beside the updated model's paired by MAC and
   frequency, FRF residuals per band, model mode shapes;
5. write the HTML report (and PDF) with :func:`ematk.report.build_report`.

The result (:class:`ReportRun`) holds the report paths, the update result,
the test's modal table and the content (:class:`ComparisonInputs`).
"""

from __future__ import annotations

import functools
import math
import time
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import DataError, FitError
from .compare import band_metrics, pair_modes
from .content import FIGURE_STEMS, ComparisonInputs, ModeSet, ParameterRow, comparison_document
from .html import ReportFiles, build_report, check_report_outputs

__all__ = ["ReportRun", "run_report", "MODELS", "UPDATE_F_MAX", "fit_test_modes", "rejected_impacts_from_metadata"]

#: Default upper frequency of the model update [Hz] (the supports govern the low modes).
UPDATE_F_MAX = 1000.0

#: Models known to ``--model``: beam preset, default support positions ("fig4" = 0.05 m inside each end).
MODELS: dict[str, dict[str, Any]] = {
    "paper": {"printed": False, "supports": "fig4",
              "text": "paper beam (Beam.paper(): E = 206.8 GPa, rho = 7850 kg/m^3, L = 0.9144 m, "
                      "25.4 x 50.8 mm, the 25.4 mm side bending) on two opposing inclined viscoelastic supports "
                      "(Eq. 34 sense), exact direct solution"},
    "paper-ends": {"printed": False, "supports": "ends",
                   "text": "paper beam (Beam.paper()) with the supports at the ends, exact direct solution"},
    "paper-printed": {"printed": True, "supports": "fig4",
                      "text": "paper beam with the printed constants (E = 207 GPa, L = 0.914 m) on two opposing "
                              "inclined supports, exact direct solution"},
}

_PARAM_INFO = {
    "kbar": ("-", "support stiffness k_t L^3 / (E I)"),
    "R": ("-", "stiffness ratio k_l / k_t"),
    "gamma": ("-", "support loss factor"),
    "gamma2": ("-", "loss factor of the second support"),
    "theta": ("deg", "support inclination"),
    "x1": ("m", "position of support 1"),
    "x2": ("m", "position of support 2"),
    "E": ("Pa", "Young's modulus"),
    "rho": ("kg/m^3", "density"),
}


@dataclass
class ReportRun:
    """Outcome of :func:`run_report`.

    Attributes
    ----------
    files : ReportFiles
        Paths written (HTML, PNGs, optional PDF).
    inputs : ComparisonInputs
        The report content (arrays and tables).
    update : ematk.update.UpdateResult
        The model update.
    test_table : ematk.modal.ModalTable
        Modes identified from the test.
    timings : dict
        Wall time of each stage [s].
    accelerometer_mass : float
        Roving accelerometer mass [kg] the model was loaded with (0: none).
    accelerometer_mass_source : str
        Where it came from: ``"option"``, ``"file"`` or ``"none"``.
    """

    files: ReportFiles
    inputs: ComparisonInputs
    update: Any
    test_table: Any
    timings: dict = field(default_factory=dict)
    accelerometer_mass: float = 0.0
    accelerometer_mass_source: str = "none"
    isolator: dict | None = None

    def to_dict(self) -> dict:
        """JSON-friendly summary (NaN -> None)."""

        def num(x):
            try:
                v = float(x)
            except (TypeError, ValueError):
                return None
            return v if math.isfinite(v) else None

        t, m = self.inputs.test_modes, self.inputs.model_modes
        pairs = pair_modes(t.f_hz, m.f_hz, self.inputs.mac) if (t is not None and m is not None) else []
        return {
            "report": str(self.files.html),
            "pdf": None if self.files.pdf is None else str(self.files.pdf),
            "pngs": [str(p) for p in self.files.pngs],
            "test_file": self.inputs.source,
            "method": self.inputs.method,
            "success": bool(getattr(self.update, "success", False)),
            "fit_ok": not bool(getattr(self.update, "poor_fit", False)),
            "poor_fit": bool(getattr(self.update, "poor_fit", False)),
            "nfev": int(getattr(self.update, "nfev", 0)),
            "params": {p.name: {"value": num(p.value), "stderr": num(p.stderr), "vary": bool(p.vary)}
                       for p in self.inputs.params},
            "frac": num(getattr(self.update, "frac_mean", float("nan"))),
            "modes": [
                {"f_test_hz": num(t.f_hz[i]), "eta_test": num(t.eta[i]), "f_model_hz": num(m.f_hz[j]),
                 "eta_model": num(m.eta[j]),
                 "mac": None if self.inputs.mac is None else num(np.asarray(self.inputs.mac)[i, j])}
                for i, j in pairs
            ],
            "warnings": list(self.inputs.warnings),
            "window_tau_s": num(self.inputs.window_tau),
            "accelerometer_mass_kg": num(self.accelerometer_mass),
            "accelerometer_mass_source": self.accelerometer_mass_source,
            "timings_s": {k: num(v) for k, v in self.timings.items()},
            # the isolator identification, as ematk update --json gives it (issue 14)
            **({} if self.isolator is None else {"isolator": self.isolator}),
        }

    def summary(self) -> str:
        """Human-readable summary (returned, not printed)."""
        lines = [f"report: {self.files.html}"]
        if self.files.pdf is not None:
            lines.append(f"pdf:    {self.files.pdf}")
        lines.append(f"pngs:   {len(self.files.pngs)} figures in {self.files.html.parent}")
        tau = self.inputs.window_tau
        lines.append("  exponential window: none" if tau is None else
                     f"  exponential window: tau = {tau:g} s (model FRFs at omega - i/tau)")
        if self.accelerometer_mass > 0:
            lines.append(f"  accelerometer mass: {self.accelerometer_mass:g} kg at each response point "
                         f"(from the {self.accelerometer_mass_source})")
        else:
            lines.append(f"  accelerometer mass: none ({self.accelerometer_mass_source})")
        if getattr(self.update, "poor_fit", False):
            lines.append("  POOR FIT: FRAC below the threshold in the update band (see the warnings)")
        for p in self.inputs.params:
            if p.vary:
                se = "" if p.stderr is None or not math.isfinite(p.stderr) else f" +- {p.stderr:.3g}"
                lines.append(f"  {p.name:6s} = {p.value:.5g}{se}")
        t, m = self.inputs.test_modes, self.inputs.model_modes
        if t is not None and m is not None:
            pairs = pair_modes(t.f_hz, m.f_hz, self.inputs.mac)
            lines.append(f"  {len(pairs)} of {t.n} test modes paired with the updated model")
        for w in self.inputs.warnings:
            lines.append(f"  warning: {w}")
        lines.append(f"  total time {sum(self.timings.values()):.1f} s")
        return "\n".join(lines)


def _load_test(path: Path, window_tau: float | None, read_frf: Any) -> Any:
    """Measured FRFs of a lab file; raw impact records (UFF 58 time data) are averaged first.

    For a time-record file the FRFs are estimated with :mod:`ematk.acquire`
    (H1, quality gates; exponential window of ``window_tau`` [s] when given),
    so that the rejected impacts and the window are in the FRF's metadata.
    """
    from ..errors import DataError as _DataError

    try:
        return read_frf(path)
    except _DataError as exc:
        if "function type" not in str(exc) or path.suffix.lower() not in (".uff", ".unv"):
            raise
        first_error = exc
    from ..acquire import estimate_runs, nodes_from_records, records_to_runs
    from ..errors import EmatkError as _EmatkError
    from ..io import read_uff

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)  # unsupported datasets were reported by read_frf
            records = read_uff(path)
        runs = records_to_runs(records, str(path))
        frf, _results = estimate_runs(runs, tau=window_tau, estimator="H1", f_max=None, pre_trigger=None)
    except _EmatkError as exc:
        hint = ""
        if window_tau is None and "not decayed" in str(exc):
            hint = ("; the responses have not decayed within the records: give the exponential window "
                    "to apply, e.g. --window-tau 0.2 (the simulated test in measurements/ used 0.2 s)")
        raise _DataError(f"{first_error}; read as raw impact records instead: {exc}{hint}") from exc
    meta = dict(frf.metadata or {})
    meta.setdefault("nodes", nodes_from_records(records))
    meta["source"] = str(path)
    meta["estimated_from"] = "raw impact records (ematk.acquire, H1)"
    return frf.replace(metadata=meta)


def rejected_impacts_from_metadata(metadata: dict) -> list[dict]:
    """Rejected impacts listed in an FRF's metadata, as rows of plain values.

    Accepts ``metadata["rejected_impacts"]`` (or ``"rejected"``) as a list of
    dicts, or as a dict ``{channel: [impact records]}``, and the per-run
    lists of :mod:`ematk.acquire` (``metadata["runs"][i]["rejected_impacts"]``
    with ``index``, ``codes``, ``reasons``).
    """
    runs = metadata.get("runs")
    if isinstance(runs, (list, tuple)) and any(isinstance(r, dict) and r.get("rejected_impacts") for r in runs):
        rows = []
        for run in runs:
            for it in run.get("rejected_impacts") or []:
                rows.append({
                    "responses": ", ".join(map(str, run.get("responses", []))),
                    "reference": str(run.get("reference", "")),
                    "impact": int(it.get("index", -1)) + 1,
                    "reason": "; ".join(map(str, it.get("reasons") or it.get("codes") or [])),
                })
        return rows
    raw = None
    for key in ("rejected_impacts", "rejected"):
        if key in metadata:
            raw = metadata[key]
            break
    if raw is None:
        return []
    rows: list[dict] = []
    if isinstance(raw, dict):
        for channel, items in raw.items():
            for it in items if isinstance(items, (list, tuple)) else [items]:
                row = {"channel": str(channel)}
                row.update(it if isinstance(it, dict) else {"impact": it})
                rows.append(row)
    elif isinstance(raw, (list, tuple)):
        for it in raw:
            rows.append(dict(it) if isinstance(it, dict) else {"impact": it})
    return [{str(k): (v if isinstance(v, (str, int, float)) else str(v)) for k, v in r.items()} for r in rows]


def fit_test_modes(
    frf: Any, band: tuple[float, float], method: str = "polymax", refine: bool = False
) -> tuple[Any, Any]:
    """Modes of the test in a band: ``(ModalTable, stabilization data or None)``.

    Parameters
    ----------
    frf : ematk.FRF
        Measured FRFs.
    band : (float, float)
        Band [Hz].
    method : {"polymax", "rfp"}
        PolyMAX with automatic selection of physical poles (and its
        stabilization diagram), or global RFP (common poles of all FRFs,
        number of modes from the CMIF peaks).
    refine : bool
        PolyMAX only: nonlinear LSFD refinement and residual passes.
    """
    from ..modal.estimate import estimate_modes

    if method == "polymax":
        table = estimate_modes(frf, "polymax", band, refine=refine)
        return table, table.diagram
    if method == "rfp":
        return estimate_modes(frf, "grfp", band), None
    raise FitError(f"unknown modal method {method!r} (polymax or rfp)")


def _x_supports(model: str, L: float, meta: dict, given: Sequence[float] | None) -> tuple[float, float]:
    if given is not None:
        return float(given[0]), float(given[1])
    for key in ("x_supports", "support_positions"):
        if key in meta:
            v = np.asarray(meta[key], dtype=float).reshape(-1)
            if v.size == 2:
                return float(v[0]), float(v[1])
    if MODELS[model]["supports"] == "fig4":
        from ..update import fig4_supports

        return fig4_supports(L)
    return 0.0, L


def _overlay_channel(frf: Any, response: str | None, reference: str | None) -> tuple[str, str]:
    resp = [str(d) for d in frf.response]
    refs = [str(d) for d in frf.reference]
    if response is not None and reference is not None:
        frf.select([response], [reference])  # raises DataError naming the DOF if absent
        return str(response), str(reference)
    ref = reference or refs[0]
    if response is not None:
        return str(response), str(ref)
    # the paper's Fig. 4 channel: transverse response nearest x = 0.1 m
    nodes = {int(k): v for k, v in (frf.metadata.get("nodes") or {}).items()}
    cand = [(abs(float(nodes[d.node][0]) - 0.1), str(d)) for d in frf.response
            if d.direction == "Z" and d.node in nodes]
    return (min(cand)[1] if cand else resp[0]), str(ref)


def fit_band(frf: Any, band: Sequence[float] | None) -> tuple[tuple[float, float], Any]:
    """The band [Hz] of a report's modal fit and the FRF cut to it.

    Parameters
    ----------
    frf : FRF
        The test.
    band : (float, float), optional
        Requested band [Hz]; default every line above 0 Hz (clipped to the file's lines).

    Returns
    -------
    ((float, float), FRF)
        The band actually used and ``frf.band(*band)``.
    """
    f = np.asarray(frf.f)
    lo = float(f[f > 0][0]) if np.any(f > 0) else float(f[0])
    fband = (max(lo, float(band[0])), min(float(f[-1]), float(band[1]))) if band else (lo, float(f[-1]))
    if fband[0] >= fband[1]:
        raise DataError(f"band {band} does not overlap the file's {f[0]:g}..{f[-1]:g} Hz")
    return fband, frf.band(*fband)


def run_report(
    test_file: str | Path,
    *,
    model: str = "paper",
    out_dir: str | Path | None = None,
    pdf: bool = False,
    method: str = "polymax",
    band: tuple[float, float] | None = None,
    x_supports: Sequence[float] | None = None,
    vary: Sequence[str] | None = None,
    theory: str = "timoshenko",
    support_law: str = "auto",
    fixed_positions: bool = False,
    response: str | None = None,
    reference: str | None = None,
    conf_interval: bool = False,
    progress: bool = False,
    name: str = "report",
    update_band: tuple[float, float] | None = None,
    window_tau: float | None = None,
    refine: bool = False,
    accelerometer_mass: float | None = None,
    read_options: dict | None = None,
    frf: Any = None,
) -> ReportRun:
    """Import a lab file, fit its modes, update the model and write the report.

    ``read_options`` go to :func:`ematk.io.read_frf` (``strict``, ``max_bytes``).

    Parameters
    ----------
    test_file : str or Path
        Lab file with measured FRFs (any format :func:`ematk.io.read_frf`
        reads), with node coordinates [m] (beam axis X; Z transverse, X axial).
    model : {"paper", "paper-ends", "paper-printed"}
        Model to update (see :data:`MODELS`).
    out_dir : str or Path, optional
        Output directory; default ``./ematk-report-<file stem>``.
    pdf : bool
        Also write the PDF.
    method : {"polymax", "rfp"}
        Modal estimator of the test.
    band : (float, float), optional
        Band [Hz] of the modal fit and the update; default all lines above 0 Hz.
    x_supports : (float, float), optional
        Support positions [m]; default from the file's metadata
        (``"x_supports"``) or the model (0.05 m inside each end for "paper").
    vary : sequence of str, optional
        Parameters to identify (default as ``ematk update``: the law's, R and the positions).
    theory, support_law, fixed_positions
        As ``ematk update`` (:func:`ematk.update.identify_supports`): Timoshenko, ``auto``, fitted
        positions by default.
    response, reference : str, optional
        Channel of the FRF overlays (default: transverse response nearest
        x = 0.1 m, the paper's Fig. 4 point 3, and the first reference).
    conf_interval : bool
        Profile-likelihood intervals with :func:`lmfit.conf_interval`; otherwise
        the intervals are value +- 1.96 standard errors.
    progress : bool
        Progress bars of the update.
    name : str
        File stem of the HTML/PDF.
    update_band : (float, float), optional
        Band [Hz] of the model update; default the fit band (as ``ematk update``).
    window_tau : float, optional
        Time constant [s] of the exponential window the test FRFs were
        estimated with (default: from the file's metadata, else none).  The
        test's loss factors are then corrected for it
        (:func:`ematk.acquire.correct_exponential_window`) and the model
        FRFs are compared and updated as the same window sees them,
        evaluated exactly at ``omega - i / tau``
        (:class:`ematk.update.PaperBeamBuilder` ``window_tau``).
    refine : bool
        PolyMAX with nonlinear LSFD refinement and residual passes (finds
        close modes, much slower); default the PolyMAX poles with linear LSFD.
    accelerometer_mass : float, optional
        Mass [kg] of the roving accelerometer, loading each response point
        of the model (:class:`ematk.update.PaperBeamBuilder`
        ``accelerometer_mass``); default: from the file's metadata
        (``accelerometer_mass_kg``, UFF 58 ID line 4 ``sensor_mass_kg=``),
        else 0 (no loading).
    frf : ematk.FRF, optional
        The FRFs of ``test_file`` when the caller has already read them (``ematk report
        --model auto`` reads the file once to choose the report); default: read ``test_file``.

    Returns
    -------
    ReportRun
    """
    from .. import beam as bm
    from ..io import read_frf
    from ..update import (
        UpdateWarning,
        accelerometer_mass_from_metadata,
        window_tau_from_metadata,
    )

    if model not in MODELS:
        raise DataError(f"unknown model {model!r}; choose from {sorted(MODELS)}")
    if accelerometer_mass is not None and not (
        math.isfinite(float(accelerometer_mass)) and float(accelerometer_mass) >= 0
    ):
        raise DataError(f"accelerometer mass must be >= 0 kg, got {accelerometer_mass!r}")
    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    path = Path(test_file)
    out = Path(out_dir) if out_dir is not None else Path.cwd() / f"ematk-report-{path.stem}"
    # before any work: no output name (HTML, PDF, any figure's PNG) may be the input file
    check_report_outputs(out, name=name, pdf=pdf, stems=FIGURE_STEMS, inputs=[path])
    if frf is None:
        frf = _load_test(path, window_tau, functools.partial(read_frf, **(read_options or {})))
    if frf.n_f < 10:
        raise DataError(f"{path}: only {frf.n_f} frequency lines")
    timings["import"] = time.perf_counter() - t0

    fband, test = fit_band(frf, band)

    # ---- modal fit of the test
    t1 = time.perf_counter()
    table, diagram = fit_test_modes(test, fband, method, refine=refine)
    timings["modal fit"] = time.perf_counter() - t1

    # ---- model update
    t2 = time.perf_counter()
    beam = bm.Beam.paper(printed=MODELS[model]["printed"])
    xs = _x_supports(model, float(beam.L), frf.metadata, x_supports)
    tau = window_tau if window_tau is not None else window_tau_from_metadata(frf.metadata or {})
    # the model FRFs as the test's exponential window sees them (exactly, at omega - i / tau)
    if accelerometer_mass is not None:
        m_a = float(accelerometer_mass)
        mass_source = "option"
    else:
        m_file = accelerometer_mass_from_metadata(frf.metadata or {})
        m_a, mass_source = (0.0, "none") if m_file is None else (m_file, "file")
    if update_band is None:
        uband = fband  # as ematk update: the whole band
    else:
        uband = (max(fband[0], float(update_band[0])), min(fband[1], float(update_band[1])))
    if uband[0] >= uband[1]:
        raise DataError(f"update band {update_band} does not overlap the fit band {fband}")
    from ..update.identification import identify_supports

    with warnings.catch_warnings():
        # the update's warnings are returned in res.warnings and shown in the report and summary
        warnings.simplefilter("ignore", UpdateWarning)
        # the identification of ematk update (same function, same defaults)
        iso = identify_supports(
            test, theory=theory, support_law=support_law, fixed_positions=fixed_positions, x_supports=xs,
            band=uband, window_tau=tau, use_file_window=False, accelerometer_mass=m_a, use_file_mass=False,
            vary=None if vary is None else list(vary), progress=progress, beam=beam,
        )
    res = iso.update
    builder = iso.builder
    base_builder = builder.with_window(None)  # modes and systems: the structure's own
    params = res.params
    xs = tuple(iso.x_supports_m)
    iso_record = iso.to_json_dict()
    timings["update"] = time.perf_counter() - t2

    # ---- comparison
    t3 = time.perf_counter()
    values = dict(res.values)
    init_values = {k: float(params[k].value) for k in params}
    init_values.update({k: float(v) for k, v in res.start_values.items() if k in init_values})
    for k in params:
        if params[k].expr:  # tied parameters (gamma2 = gamma) follow their expression
            init_values[k] = init_values.get(params[k].expr, init_values[k])
    resp, ref = _overlay_channel(test, response, reference)
    f_t = np.asarray(test.f)
    h_init = np.asarray(builder(init_values, f_t))
    h_upd = np.asarray(res.model_frf[0].data) if res.model_frf else np.asarray(builder(values, f_t))
    init_frf = test.replace(data=h_init, coherence=None)
    upd_frf = test.replace(data=h_upd, coherence=None)
    chan_init = init_frf.select([resp], [ref])
    chan_upd = upd_frf.select([resp], [ref])

    test_modes = ModeSet.from_table(table, "test")
    if tau is not None:
        from ..acquire import correct_exponential_window

        f_c, eta_c = correct_exponential_window(test_modes.f_hz, test_modes.eta, tau)
        test_modes.f_hz, test_modes.eta = np.asarray(f_c), np.asarray(eta_c)
    f_max = fband[1]
    # the structure's own modes (laws at the complex eigenvalue), comparable with the test's modal fit
    from ..update._blas import single_blas_thread

    with single_blas_thread():  # small dense eigenproblems: BLAS threads only thrash (7.2 s vs 11.1 s, load 1.9)
        m_upd = base_builder.structure_modes(values, f_max * 1.2)
        m_init = base_builder._modes(init_values, f_max * 1.2)  # the start model: laws frozen at f_ref (cheap)
    model_modes, model_idx = _model_modes(m_upd, base_builder, f_max * 1.2)
    initial_modes, _ = _model_modes(m_init, base_builder, f_max * 1.2)
    mac = None
    if test_modes.shapes is not None and model_modes.shapes is not None:
        ts = _shapes_on(test_modes, [str(d) for d in test.response])
        if ts is not None:
            from ..modal import mac as _mac

            mac = _mac(ts, model_modes.shapes, layout="modes_points")
    L = float(beam.L)
    x = np.linspace(0.0, L, int(round(L / 0.005)) + 1)  # 5 mm resolution, as Fig. 11
    U, W, _S = _mode_shapes(m_upd, x, model_idx)
    h_t = test.get(resp, ref)
    # residual per band: the update's definition, bands and lines (ematk.update.diagnostics.band_residuals)
    ub = (f_t > 0) & (f_t >= uband[0]) & (f_t <= uband[1])
    bm0 = band_metrics(f_t[ub], h_t[ub], f_t[ub], chan_init.data[ub, 0, 0])
    bm1 = band_metrics(f_t[ub], h_t[ub], f_t[ub], chan_upd.data[ub, 0, 0])
    band_rows = [(f"{b.f_min:.0f}–{b.f_max:.0f} Hz", x0, x1) for b, x0, x1 in zip(bm1, bm0, bm1)]

    params_rows = _param_rows(res, params, init_values, conf_interval)
    corr = None
    if len(res.var_names) > 1 and np.all(np.isfinite(res.correl)):
        corr = (list(res.var_names), np.asarray(res.correl))
    fit_summary = [
        ("success", str(res.success)),
        ("message", str(res.message)),
        ("objective", " + ".join(res.objective)),
        ("modal fit band", f"{fband[0]:.1f} – {fband[1]:.1f} Hz"),
        ("update band", f"{uband[0]:.1f} – {uband[1]:.1f} Hz"),
        ("exponential window", "none" if tau is None else f"tau = {tau:g} s (test loss factors corrected; "
                                                          "model FRFs evaluated at omega - i/tau)"),
        ("fitted channels", ", ".join(f"{r}/{q}" for r in test.response for q in test.reference)),
        ("support positions", f"x1 = {xs[0]:.4f} m, x2 = {xs[1]:.4f} m"),
        ("accelerometer mass", f"{m_a:g} kg at each response point (from the {mass_source})" if m_a > 0
         else f"none ({mass_source}); model without mass loading"),
        ("fit quality", "poor: FRAC below the threshold in the update band" if res.poor_fit else "ok"),
        ("model evaluations", f"{res.nfev} (" + ", ".join(f"{k} {v}" for k, v in res.nfev_stages.items()) + ")"),
        ("update wall time", f"{res.wall_time:.2f} s"),
        ("reduced chi-square", f"{res.redchi:.4g}"),
        ("mean FRAC", f"{res.frac_mean:.4f}"),
        ("sensitivity condition number", f"{res.sensitivity_condition:.3g}"),
        ("start values (data-driven)", ", ".join(f"{k} = {v:.4g}" for k, v in res.start_values.items()) or "–"),
    ]
    meta = frf.metadata or {}
    notes = []
    if tau is None:
        notes.append("No exponential window is recorded for these FRFs and none was given (--window-tau). "
                     "If they were estimated with one, the test loss factors and the identified gamma include "
                     "its added decay 2 / (omega_r tau); rerun with the window's time constant.")
    if tau is not None:
        notes.append(f"The test FRFs were estimated with an exponential window (tau = {tau:g} s), which adds "
                     "about 2 / (omega_r tau) to every loss factor.  The test modal table shows loss factors "
                     "corrected for it; the model FRFs in the overlays, residuals and the update are computed "
                     "as the same window sees them (exactly, at the complex frequency omega - i/tau), the model "
                     "modes are those of the structure.")
    if base_builder.system(values).is_frequency_dependent:
        how = ("complete below the table's upper frequency (argument-principle count)" if getattr(m_upd, "complete", False)
               else "their completeness is not verified")
        notes.append("Model modes: roots of the nonlinear eigenproblem with the support laws evaluated at the "
                     f"complex eigenvalue, exact eigen-solution; {how}.  The initial model's modes have the laws "
                     "frozen at the lowest resonance.")
    else:
        for label, m in (("updated", m_upd), ("initial", m_init)):
            if not m.complete:
                notes.append(f"WARNING: the completeness count of the {label} model's exact eigen-solution did "
                             "not agree (roots may be missing or duplicated); treat its mode table with care.")
        if all(m.complete for m in (m_upd, m_init)):
            notes.append("Model modes: exact eigen-solution, complete below the table's upper frequency "
                         "(Wittrick-Williams and argument-principle counts agree).")
    if meta.get("simulated") or "simulat" in str(meta.get("description", "")).lower():
        notes.append("These data are simulated (virtual hammer test), not a physical measurement.")
    inputs = ComparisonInputs(
        test=test, source=str(path), channel=(resp, ref), initial=chan_init, updated=chan_upd,
        test_modes=test_modes, model_modes=model_modes, initial_modes=initial_modes, mac=mac,
        params=params_rows, correlation=corr, bands=band_rows, stabilization=diagram,
        shape_x=x, shape_u=np.asarray(U), shape_w=np.asarray(W), shape_layout="modes_points",
        rejected_impacts=rejected_impacts_from_metadata(meta),
        method={"polymax": "PolyMAX", "rfp": "RFP"}[method],
        model_description=MODELS[model]["text"], fit_summary=fit_summary,
        warnings=list(res.warnings), notes=notes, window_tau=tau,
        all_initial=init_frf, all_updated=upd_frf, update_band=uband,
    )
    doc = comparison_document(inputs)
    try:
        from .content import isolator_sections
    except ImportError:  # pragma: no cover
        isolator_sections = None
    if isolator_sections is not None:
        doc.sections.extend(isolator_sections(iso_record))
    timings["comparison"] = time.perf_counter() - t3
    t4 = time.perf_counter()
    files = build_report(doc, out, name=name, pdf=pdf, inputs=[path])
    timings["write"] = time.perf_counter() - t4
    return ReportRun(files=files, inputs=inputs, update=res, test_table=table, timings=timings, isolator=iso_record,
                     accelerometer_mass=m_a, accelerometer_mass_source=mass_source)


def _model_modes(md: Any, builder: Any, f_max: float) -> tuple[ModeSet, np.ndarray]:
    """Elastic and rigid-body modes with f > 0 up to f_max, shapes at the builder's response DOFs."""
    f_hz = np.asarray(md.f_hz, dtype=float)
    idx = np.flatnonzero((f_hz > 0) & (f_hz <= f_max))
    U, W, S = _mode_shapes(md, builder.x_response, idx)  # (n_modes, n_x)
    comp = {"u": U, "w": W, "slope": S}
    shp = np.stack([comp[d][:, o] for o, d in enumerate(builder.response_dir)], axis=1)  # (n_modes, n_out)
    shp = shp * builder.response_sign[None, :]
    return ModeSet(f_hz[idx], np.asarray(md.eta, dtype=float)[idx], shapes=shp, label="model",
                   layout="modes_points"), idx


def _mode_shapes(md: Any, x: Any, idx: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """U, W, slope of modes ``idx`` at positions x [m], each (n_modes, n_x)."""
    U, W, S = md.shapes(np.atleast_1d(np.asarray(x, dtype=float)))
    return tuple(np.asarray(a)[idx] for a in (U, W, S))


def _shapes_on(modes: ModeSet, dofs: list[str]) -> np.ndarray | None:
    shapes = np.asarray(modes.shapes)  # (n_modes, n_dof)
    if modes.dofs is None:
        return shapes if shapes.shape[1] == len(dofs) else None
    have = [str(d) for d in modes.dofs]
    if not all(d in have for d in dofs):
        return None
    return shapes[:, [have.index(d) for d in dofs]]


def _param_rows(res: Any, params: Any, init_values: dict, conf_interval: bool) -> list[ParameterRow]:
    rows = []
    for name in params:
        p = res.params[name]
        unit, desc = _PARAM_INFO.get(name, ("-", ""))
        if p.expr:
            continue
        se = res.stderr.get(name) if p.vary else None
        se = None if se is None or not math.isfinite(float(se)) else float(se)
        ci, level, how = None, None, ""
        if p.vary:
            if conf_interval and res.conf_intervals and name in res.conf_intervals:
                probs = res.conf_intervals[name]
                lows = [v for pr, v in probs[: len(probs) // 2]]
                highs = [v for pr, v in probs[len(probs) // 2 + 1:]]
                if lows and highs:
                    ci, level = (float(lows[0]), float(highs[-1])), float(probs[0][0])
                    how = "profile likelihood (lmfit.conf_interval)"
            if ci is None and se is not None:
                ci, level = (float(p.value) - 1.96 * se, float(p.value) + 1.96 * se), 0.95
                how = "value ± 1.96 std. error"
        rows.append(ParameterRow(name, float(p.value), se, initial=init_values.get(name), vary=bool(p.vary),
                                 ci=ci, ci_level=level, unit=unit, description=desc, ci_method=how))
    return rows

