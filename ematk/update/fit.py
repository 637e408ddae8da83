"""The entry points: :func:`update` (fit model parameters to measured FRFs) and
:func:`sweep` (the objective on a parameter grid).

:func:`update` validates the inputs and band-limits the data
(:func:`_prepare`), takes the start values (:mod:`ematk.update.start` through
the builder), runs the stages (:mod:`ematk.update.stages`), the diagnostics
(:mod:`ematk.update.diagnostics`) and assembles the
:class:`~ematk.update.result.UpdateResult`.
"""

from __future__ import annotations

import copy
import time
import warnings
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import DataError, UpdateError
from ..frf import FRF
from . import stages as _stages
from .adequacy import CHI2_FACTOR, CHI2_FACTOR_FALLBACK, assess, chi2_stats, mass_check, runaway
from .adequacy import band_split as run_band_split
from .covariance import (
    CLUSTERS_PER_PARAM,
    N_CLUSTERS_MIN,
    bias_covariance,
    honest_covariance,
    jacobian,
    line_clusters,
    line_index,
    sandwich_covariance,
)
from .diagnostics import (
    FRAC_POOR_FIT,
    UpdateWarning,
    band_residuals,
    frac,
    identifiability_warnings,
    poor_fit_warning,
    sensitivity_svd,
)
from .noise import averages_from_metadata, leakage_relative, leakage_variance, noise_floor
from .objectives import Problem, ValuesCostJob, coherence_weights, convert_kind
from .parallel import ForkWorker
from .result import ParameterSweep, UpdateResult
from .stages import _map, _progress, polish
from .stages import global_stage as run_global_stage
from .start import apply_start

if TYPE_CHECKING:  # pragma: no cover
    from concurrent.futures import Executor  # annotations only (concurrent.futures + logging: 6 ms)

    import lmfit

__all__ = ["update", "sweep"]


def _as_list(x) -> list:
    if isinstance(x, (list, tuple)):
        return list(x)
    return [x]


def _band_mask(f: np.ndarray, band) -> np.ndarray:
    if band is None:
        return np.ones(f.size, dtype=bool)
    bands = [band] if np.ndim(band) == 1 else list(band)
    mask = np.zeros(f.size, dtype=bool)
    for b in bands:
        lo, hi = float(b[0]), float(b[1])
        if lo >= hi:
            raise UpdateError(f"band {lo:g}..{hi:g} Hz is empty (lower bound not below upper bound)")
        mask |= (f >= lo) & (f <= hi)
    return mask


def update(
    test: FRF | Sequence[FRF],
    model_builder: Any,
    params: lmfit.Parameters | None = None,
    *,
    objective: str | Sequence[str] = "complex",
    band: Sequence[float] | Sequence[Sequence[float]] | None = None,
    weights: np.ndarray | Sequence[np.ndarray] | None = None,
    coherence_weighting: bool = True,
    modal_test: Any = None,
    modal_weights: tuple[float, float, float] = (1.0, 1.0, 1.0),
    start: str | Mapping[str, float] | None = "auto",
    global_stage: str | None = "multistart",
    n_starts: int = 32,
    n_local: int = 1,
    n_lines_global: int = 128,
    de_options: Mapping[str, Any] | None = None,
    executor: Executor | None = None,
    seed: int | None = 0,
    max_nfev: int | None = None,
    progress: bool = True,
    conf_interval: bool = False,
    conf_sigmas: Sequence[float] = (1.0, 2.0),
    corr_threshold: float = 0.95,
    cond_threshold: float = 1e3,
    modal_f_max: float | None = None,
    modal_table: bool = True,
    frac_threshold: float = FRAC_POOR_FIT,
    adequacy: bool = True,
    band_split: int = 2,
    split_max_nfev: int = 6,
    leakage_floor: bool = False,
    lines: Sequence[np.ndarray] | np.ndarray | None = None,
    runaway_reference: Mapping[str, float] | None = None,
    model_frf_lines: str = "all",
    split_mode_f: Sequence[float] | None = None,
) -> UpdateResult:
    """Fit model parameters to measured FRFs.

    Parameters
    ----------
    test : ematk.FRF or sequence of ematk.FRF
        Measured FRF(s); several are fitted at once (their residuals are
        stacked, each normalised by its number of values).
    model_builder : ModelBuilder or sequence of ModelBuilder
        Model at the test's DOFs (one for all tests, or one per test FRF),
        e.g. :class:`PaperBeamBuilder` or ``PaperBeamBuilder.from_frf(frf)``.
    params : lmfit.Parameters, optional
        Parameters with bounds/vary/expressions; default
        ``model_builder.default_params()``.  Not modified.
    objective : str or sequence of str
        ``"complex"`` (default), ``"noise"``, ``"logmag"``, ``"modal"`` or several.
        ``"complex"`` and ``"logmag"`` are relative: the complex difference is
        divided by the measured magnitude at each line.  ``"noise"`` divides it by
        the noise floor's standard deviation (the chi-square; see
        :mod:`ematk.update.noise`).
    band : (f_min, f_max) or sequence of them, optional
        Frequency band(s) [Hz] fitted (union); default all lines above 0 Hz
        (a 0 Hz line is never fitted).
    weights : ndarray or sequence of ndarray, optional
        Extra real weights [-] broadcastable to each test's data shape.
    coherence_weighting : bool
        Weight lines by ``sqrt(gamma^2 / (1 - gamma^2))`` when the test has
        coherence.
    modal_test : ModalTable or mapping, optional
        Modal target for ``"modal"``: attributes/keys ``f_hz`` [Hz], ``eta``
        [-] and optionally ``shapes`` at the first test's response DOFs.  A
        mapping (or any object but a :class:`~ematk.modal.ModalTable`) gives
        ``shapes`` as (n_modes, n_dof), one row per mode (ematk's mode-shape
        layout), or with the key ``layout="points_modes"`` as (n_dof, n_modes);
        without that key, shapes that fit only (n_dof, n_modes) are read that way
        with a :class:`DeprecationWarning` (the layout before issue 12), square ones
        (n_modes = n_dof) as (n_modes, n_dof) with a :class:`FutureWarning`.  A
        ``ModalTable``'s ``shapes`` are its own (n_dof, n_modes) and are read so.
    modal_weights : (float, float, float)
        Weights of the frequency, loss-factor and 1-MAC residuals [-].
    start : "auto", mapping or None
        ``"auto"``: data-driven start values from ``model_builder.start_values``
        (peaks + rigid-body formulas) when available; a mapping gives start
        values explicitly; None keeps ``params``' values.
    global_stage : {"multistart", "de", None}
        Global search before the polish (see module docstring).
    n_starts : int
        Quasi-random (Sobol) candidates of the multi-start [-].
    n_local : int
        Best candidates refined by local least squares [-].
    n_lines_global : int
        Lines per FRF of the cheap global-stage objective [-].
    de_options : mapping, optional
        Extra arguments of :func:`scipy.optimize.differential_evolution`.
    executor : concurrent.futures.Executor, optional
        Runs multi-start candidates / local refinements / DE populations in
        parallel (the builder must then be picklable for process executors).
    seed : int or None
        Seed of the quasi-random candidates and DE.
    max_nfev : int, optional
        Evaluation limit of the polish (default ``200 (n_var + 1)``).
    progress : bool
        Show tqdm progress bars (only for stages lasting more than 1 s).
    conf_interval : bool
        Also compute :func:`lmfit.conf_interval` (profile likelihood; costly).
    conf_sigmas : sequence of float
        Sigma levels of the confidence intervals.
    corr_threshold : float
        Warn when a |correlation| exceeds this [-].
    cond_threshold : float
        Warn when the relative sensitivity's condition number exceeds this [-].
    modal_f_max : float, optional
        Upper frequency [Hz] of the result's modal table (default top of the band).
    modal_table : bool
        Compute the updated model's modal table (one eigen-solution).
    frac_threshold : float
        FRAC [-] below which the fit is poor (default :data:`FRAC_POOR_FIT`
        = 0.9): when the smallest FRAC of any fitted channel in the band is
        lower, the result has ``poor_fit = True`` and ``success = False``
        and a warning is added (also issued as :class:`UpdateWarning`).
    adequacy : bool
        Judge the model against the noise floor (:mod:`ematk.update.adequacy`):
        chi-square per band, band-split consistency, runaway; sets
        ``UpdateResult.adequate`` / ``adequacy`` (and a warning per failed check).
        The noise floor (:mod:`ematk.update.noise`) and the chi-square are
        computed in any case.
    band_split : int
        Number of sub-bands of the band-split check (0 or 1: no band split).
    split_max_nfev : int
        Iteration limit of each sub-band refit (scipy ``least_squares`` ``max_nfev``).
    leakage_floor : bool
        Add the finite-record bias of a windowed estimate to the noise floor
        (:func:`ematk.update.noise.leakage_relative`: ``exp(-T / tau)`` relative,
        ``T = 1 / df``, when the builder has an exponential window ``window_tau``).
        Default False here (the FRFs of a model have no finite record);
        :func:`ematk.update.identify_supports` (measured data) turns it on.
    lines : ndarray of bool or sequence of them, optional
        Mask over the band-limited lines of each test FRF (after ``band``): only
        these lines are fitted (e.g. :func:`ematk.update.select_lines`, to
        bound the cost); the chi-square and adequacy use the same lines.
    model_frf_lines : {"all", "fit"}
        Lines of the result's model FRFs: every line above 0 Hz (default), or
        the fitted lines only (NaN elsewhere; one cheap evaluation).
    runaway_reference : mapping, optional
        Start values the runaway check compares with (default the start values
        taken here), e.g. the rigid-body start of an earlier stage.
    split_mode_f : sequence of float, optional
        Model natural frequencies [Hz] that place the band-split edges (default:
        the modes of the first builder at the optimum).

    Returns
    -------
    UpdateResult

    Raises
    ------
    UpdateError
        Inconsistent input (no varying parameter, empty band, missing modal
        target, non-finite model output ...).
    """
    t0 = time.perf_counter()
    if model_frf_lines not in ("all", "fit"):
        raise UpdateError(f"model_frf_lines must be 'all' or 'fit', got {model_frf_lines!r}")
    tests, builders, params, objective, f_l, d_l, w_l, k_l, modal = _prepare(
        test, model_builder, params, objective, band, weights, coherence_weighting, modal_test, modal_weights
    )

    # ------------------------------------------------------------ noise floor
    floors = []
    for t, d, b in zip(tests, d_l, builders):
        mask = _band_mask(t.f, band) & (t.f > 0)
        coh = None if t.coherence is None else np.broadcast_to(np.asarray(t.coherence), t.shape)[mask]
        fl = noise_floor(d, coh, averages_from_metadata(t.metadata))
        # the uniform bound exp(-T / tau): the per-resonance decay rate from the peaks' widths is not reliable
        # where lightly damped peaks are a few lines wide (measured on measurements/: it under-floors 2-4 kHz)
        eps = leakage_relative(t.f[mask], getattr(b, "window_tau", None)) if leakage_floor else 0.0
        if eps > 0:
            fl.var = fl.var + leakage_variance(d, eps)
            fl.note += (f"; plus the finite-record bias of the exponential window, exp(-T/tau) = {eps:.3g} "
                        "relative (T = 1/df), as eps^2 |H|^2 / 2 per component")
            fl.extra["leakage_relative"] = eps
        floors.append(fl)
    var_l = [np.where(np.asarray(d) != 0, fl.var, np.nan) for d, fl in zip(d_l, floors)]
    if lines is not None:
        sel_l = [np.asarray(m, dtype=bool) for m in _as_list(lines)] if not isinstance(lines, np.ndarray) \
            else [np.asarray(lines, dtype=bool)]
        if len(sel_l) != len(f_l) or any(m.shape != f.shape for m, f in zip(sel_l, f_l)):
            raise UpdateError("lines must be one boolean mask per test FRF over its band-limited lines")
        if not all(np.count_nonzero(m) >= 3 for m in sel_l):
            raise UpdateError("lines selects fewer than 3 lines of a test FRF")
        f_l = [f[m] for f, m in zip(f_l, sel_l)]
        d_l = [d[m] for d, m in zip(d_l, sel_l)]
        w_l = [w[m] for w, m in zip(w_l, sel_l)]
        var_l = [v[m] for v, m in zip(var_l, sel_l)]
    else:
        sel_l = None

    # ---------------------------------------------------------- start values
    t_stage = time.perf_counter()
    start_vals = apply_start(start, builders[0], f_l[0], d_l[0], w_l[0], params)

    problem = Problem(builders, f_l, d_l, w_l, k_l, objective, params, modal, noise_var=var_l)
    var_names = [n for n, p in params.items() if p.vary and not p.expr]
    if not var_names:
        raise UpdateError("no parameter varies: set vary=True on at least one parameter")
    nfev_stages = {"global": 0, "local": 0, "polish": 0, "diagnostics": 0, "final": 0}
    time_stages: dict[str, float] = {}
    wmsgs: list[str] = []

    # ---------------------------------------------------------- global stage
    if global_stage is not None:
        nfev_stages.update(
            run_global_stage(
                problem, params, global_stage, n_starts=n_starts, n_local=n_local,
                n_lines_global=n_lines_global, de_options=de_options, executor=executor, seed=seed,
                progress=progress,
            )
        )

    time_stages["start+global"] = time.perf_counter() - t_stage
    t_stage = time.perf_counter()

    # ---------------------------------------------------------------- polish
    worker = ForkWorker(problem.residual)  # the second core for the polish's and the covariance's Jacobians
    try:
        res, ci, n_polish, msgs = polish(
            problem, params, len(var_names), max_nfev=max_nfev, progress=progress,
            conf_interval=conf_interval, conf_sigmas=conf_sigmas, worker=worker,
        )
        best = res.params
        values = {n: float(p.value) for n, p in best.items()}
        if problem.objective == ("noise",):
            point = {n: values[n] for n in var_names}
            steps = {n: 1e-7 for n in ("x1", "x2") if n in var_names}
            J, r0, n_d = _jacobian_on(worker, problem, point, var_names, abs_steps=steps)
    finally:
        worker.close()
    nfev_stages.update(n_polish)
    wmsgs.extend(msgs)

    time_stages["polish"] = time.perf_counter() - t_stage
    t_stage = time.perf_counter()

    # ----------------------------------------------------------- diagnostics
    cov = cov_f = cov_s = None
    stderr_kind = "lmfit (scaled by the reduced chi-square of the objective)"
    if problem.objective == ("noise",):
        # one Jacobian for the sensitivity SVD and the sandwich covariance (computed above, with the polish's worker)
        scale = np.array([abs(values[n]) if values[n] != 0 else 1.0 for n in var_names])
        _, s, Vt = np.linalg.svd(J * scale[None, :], full_matrices=False)
        f_all = np.concatenate(f_l)
        g = max(N_CLUSTERS_MIN, CLUSTERS_PER_PARAM * len(var_names))
        rows = line_index([d.shape for d in d_l])
        clus = line_clusters(f_all, g)[rows]
        # rows after the data are a regularised law's prior (bands): curvature of the posterior, not data scores
        Jp = J[rows.size:]
        J, r0 = J[:rows.size], r0[:rows.size]
        cov_s, cov_f = sandwich_covariance(J, r0, clus, prior=Jp.T @ Jp if Jp.size else None)
        cov = honest_covariance(cov_s, cov_f)
        eps = float(floors[0].extra.get("leakage_relative", 0.0))
        if eps > 0:  # the window's finite-record bias is coherent over a peak's lines: its own term
            bias = [eps * d / np.sqrt(v) for d, v in zip(d_l, var_l)]
            brow = np.concatenate([np.concatenate([b.real.ravel(), b.imag.ravel()]) for b in bias])
            cov = cov + bias_covariance(J, np.nan_to_num(brow), clus)
        cov = 0.5 * (cov + cov.T)
        stderr_kind = (f"sandwich (cluster-robust over {min(g, f_all.size)} blocks of contiguous lines), "
                       "at least the noise-floor (Fisher) covariance in every direction")
    else:
        s, Vt, n_d = sensitivity_svd(problem.residual, values, var_names)
    nfev_stages["diagnostics"] = n_d
    cond, correl, stderr, msgs = identifiability_warnings(
        s, Vt, var_names, best, res, corr_threshold, cond_threshold
    )
    if cov is not None:
        sd = np.sqrt(np.maximum(np.diag(cov), 0.0))
        stderr = {n: float(v) for n, v in zip(var_names, sd)}
        with np.errstate(divide="ignore", invalid="ignore"):
            correl = cov / np.outer(sd, sd)
        for n in var_names:
            best[n].stderr = stderr[n]
    wmsgs.extend(msgs)

    # ----------------------------------------------------- goodness of fit
    model_frfs = []
    model_bands = []
    for i_t, (t, b) in enumerate(zip(tests, builders)):
        if model_frf_lines == "fit":  # the model at the fitted lines only (NaN elsewhere): one cheap evaluation
            pos = _band_mask(t.f, band) & (t.f > 0)
            if sel_l is not None:
                pos[np.flatnonzero(pos)[~sel_l[i_t]]] = False
        else:
            pos = t.f > 0
        h = np.full(t.shape, np.nan + 0j)
        h[pos] = convert_kind(np.asarray(b(values, t.f[pos]), dtype=complex), t.f[pos],
                              getattr(b, "kind", t.kind), t.kind)
        nfev_stages["final"] += 1
        if model_frf_lines == "fit":
            hb = h[pos]
        else:
            hb = h[_band_mask(t.f, band) & pos]
            hb = hb if sel_l is None else hb[sel_l[i_t]]
        model_bands.append(hb)
        meta = {"source": "ematk.update", "model": repr(b), "params": {k: float(v) for k, v in values.items()}}
        nodes = t.metadata.get("nodes")
        if nodes is not None:
            meta["nodes"] = nodes
        model_frfs.append(FRF(t.f, h, t.response, t.reference, kind=t.kind, metadata=meta))
    fracs = [frac(m, d) for m, d in zip(model_bands, d_l)]
    bres = [band_residuals(f, m, d) for f, m, d in zip(f_l, model_bands, d_l)]
    mt = None
    if modal_table and hasattr(builders[0], "modal_table"):
        try:
            mt = builders[0].modal_table(values, modal_f_max or float(max(f[-1] for f in f_l)))
        except (ImportError, AttributeError, TypeError) as exc:
            wmsgs.append(f"modal table of the updated model not available: {exc}")
    poor_fit, msg = poor_fit_warning(fracs, frac_threshold)
    if msg is not None:
        wmsgs.append(msg)

    # ------------------------------------------------------------ adequacy
    sources = sorted({fl.source for fl in floors})
    noise_source = sources[0] if len(sources) == 1 else "mixed"
    chi2 = chi2_stats(f_l, model_bands, d_l, var_l, len(var_names),
                      CHI2_FACTOR_FALLBACK if noise_source != "coherence" else CHI2_FACTOR)
    adequate, adequacy_d = None, None
    if adequacy:
        split = None
        if band_split and band_split > 1:
            mode_f = None if split_mode_f is None else np.asarray(split_mode_f, dtype=float)
            if mode_f is None and hasattr(builders[0], "modes"):
                try:
                    mode_f = np.asarray(builders[0].modes(values, float(max(f[-1] for f in f_l)))[0])
                except (ImportError, AttributeError, TypeError, ValueError):
                    mode_f = None
            # the support positions are geometry, not a property that could depend on frequency: held at the
            # full-band optimum in the sub-band refits (fewer columns, and no ill-posed sub-band positions)
            split_names = [n for n in var_names if n not in ("x1", "x2")] or list(var_names)
            split = run_band_split(builders, k_l, f_l, d_l, var_l, values, best, split_names, int(band_split),
                                   split_max_nfev, mode_f,
                                   leak_eps=float(floors[0].extra.get("leakage_relative", 0.0)))
            nfev_stages["adequacy"] = split["nfev"]
        run = runaway(best, values, start_vals if runaway_reference is None else runaway_reference)
        mass = None
        if not all(b["ok"] for b in chi2["bands"]):
            mass = mass_check(builders, k_l, f_l, d_l, var_l, values, chi2["chi2_reduced"])
            if mass is not None:
                nfev_stages["adequacy"] = nfev_stages.get("adequacy", 0) + mass["nfev"]
        adequate, adequacy_d, msgs = assess(chi2, split, run, noise_source, mass)
        adequacy_d["noise"] = [fl.note for fl in floors]
        wmsgs.extend(msgs)
    nfev_total = sum(nfev_stages.values())
    time_stages["diagnostics+final"] = time.perf_counter() - t_stage

    for w in wmsgs:
        warnings.warn(w, UpdateWarning, stacklevel=2)

    return UpdateResult(
        params=best,
        values=values,
        stderr=stderr,
        var_names=var_names,
        correl=correl,
        success=bool(res.success and res.errorbars and not poor_fit),
        poor_fit=bool(poor_fit),
        message=str(res.message),
        objective=objective,
        chisqr=float(res.chisqr),
        redchi=float(res.redchi),
        frac=fracs,
        band_residuals=bres,
        model_frf=model_frfs,
        modal_table=mt,
        nfev=int(nfev_total),
        nfev_stages=nfev_stages,
        wall_time=time.perf_counter() - t0,
        time_stages=time_stages,
        start_values=start_vals,
        warnings=wmsgs,
        sensitivity_condition=cond,
        conf_intervals=ci,
        minimizer_result=res,
        chi2_reduced=float(chi2["chi2_reduced"]),
        chi2_dof=int(chi2["dof"]),
        chi2_total=float(chi2["chi2"]),
        chi2_bands=chi2["bands"],
        noise_source=noise_source,
        adequate=adequate,
        adequacy=adequacy_d,
        covariance=cov,
        covariance_fisher=cov_f,
        covariance_sandwich=cov_s,
        stderr_kind=stderr_kind,
    )


def _jacobian_on(worker: ForkWorker, problem: Problem, point: Mapping[str, float], names: Sequence[str],
                 rel_step: float = 1e-6, abs_steps: Mapping[str, float] | None = None):
    """:func:`ematk.update.covariance.jacobian` of ``problem.residual`` (the same steps and arithmetic), its
    ``n + 1`` evaluations on ``worker`` (two cores)."""
    base = {n: float(point[n]) for n in names}
    pts, hs = [base], []
    for n in names:
        p = base[n]
        h = (abs_steps or {}).get(n) or (rel_step * abs(p) if p != 0 else rel_step)
        v = dict(base)
        v[n] = p + h
        pts.append(v)
        hs.append(h)
    if not _stages.JACOBIAN_WORKERS:  # the reference: one after the other
        return jacobian(problem.residual, problem.values, point, names, rel_step=rel_step, abs_steps=abs_steps)
    out = worker.map([problem.values(v) for v in pts])
    r0 = np.asarray(out[0])
    cols = [(np.asarray(r) - r0) / h for r, h in zip(out[1:], hs)]
    return np.stack(cols, axis=1), r0, len(pts)


def _prepare(test, model_builder, params, objective, band, weights, coherence_weighting, modal_test, modal_weights):
    """Validate the inputs of :func:`update` / :func:`sweep`; band-limit data and build weights."""
    tests = _as_list(test)
    if not tests or not all(isinstance(t, FRF) for t in tests):
        raise UpdateError("test must be an ematk.FRF or a list of them")
    builders = _as_list(model_builder)
    if len(builders) == 1 and len(tests) > 1:
        builders = builders * len(tests)
    if len(builders) != len(tests):
        raise UpdateError(f"{len(builders)} model builders for {len(tests)} test FRFs")
    for b in builders:
        if not callable(b):
            raise UpdateError(f"model builder {b!r} is not callable")
    if params is None:
        if not hasattr(builders[0], "default_params"):
            raise UpdateError("params not given and the model builder has no default_params()")
        params = builders[0].default_params()
    params = copy.deepcopy(params)
    objective = (objective,) if isinstance(objective, str) else tuple(objective)
    bad = set(objective) - {"complex", "noise", "logmag", "modal"}
    if bad or not objective:
        raise UpdateError(f"objective terms must be 'complex', 'noise', 'logmag' or 'modal', got {objective}")
    user_w = _as_list(weights) if weights is not None else [None] * len(tests)
    if len(user_w) == 1 and len(tests) > 1:
        user_w = user_w * len(tests)

    f_l, d_l, w_l, k_l = [], [], [], []
    for i, (t, uw) in enumerate(zip(tests, user_w)):
        mask = _band_mask(t.f, band) & (t.f > 0)  # a 0 Hz line carries no dynamic information
        if not np.any(mask):
            raise UpdateError(f"band {band} holds no line of test FRF {i} ({t.f[0]:g}..{t.f[-1]:g} Hz)")
        d = np.asarray(t.data)[mask]
        w = coherence_weights(t.coherence[mask] if (coherence_weighting and t.coherence is not None) else None,
                              d.shape)
        if uw is not None:
            uw = np.asarray(uw, dtype=float)
            try:
                w = w * np.broadcast_to(uw[mask] if uw.ndim and uw.shape[0] == t.n_f else uw, d.shape)
            except ValueError as exc:
                raise UpdateError(f"weights for test FRF {i} do not broadcast to {d.shape}") from exc
        if not np.all(np.isfinite(d)):
            w = np.where(np.isfinite(d), w, 0.0)
            d = np.where(np.isfinite(d), d, 0.0)
        f_l.append(t.f[mask])
        d_l.append(d)
        w_l.append(w)
        k_l.append(t.kind)

    modal = None
    if "modal" in objective:
        if modal_test is None:
            raise UpdateError("objective 'modal' needs modal_test (a ModalTable with f_hz and eta)")
        modal = _modal_target(modal_test, modal_weights, len(tests[0].response))

    return tests, builders, params, objective, f_l, d_l, w_l, k_l, modal


def sweep(
    test: FRF | Sequence[FRF],
    model_builder: Any,
    grid: Mapping[str, Sequence[float]],
    params: lmfit.Parameters | None = None,
    *,
    objective: str | Sequence[str] = "complex",
    band: Sequence[float] | Sequence[Sequence[float]] | None = None,
    weights: np.ndarray | Sequence[np.ndarray] | None = None,
    coherence_weighting: bool = True,
    modal_test: Any = None,
    modal_weights: tuple[float, float, float] = (1.0, 1.0, 1.0),
    executor: Executor | None = None,
    progress: bool = True,
) -> ParameterSweep:
    """Evaluate the update objective on a full grid of parameter values.

    Useful to look at the cost landscape (identifiability, local minima)
    before or after :func:`update`.  Grid points are independent, so an
    :class:`concurrent.futures.Executor` spreads them over threads,
    processes or a cluster (builder must be picklable for processes).

    Parameters
    ----------
    test, model_builder, params, objective, band, weights, coherence_weighting, modal_test, modal_weights
        As for :func:`update`.
    grid : mapping
        ``{name: values}``; the other parameters keep their values in
        ``params`` (expressions are re-evaluated at every point).
    executor : concurrent.futures.Executor, optional
        Parallel map over grid points.
    progress : bool
        tqdm progress bar (shown after 1 s).

    Returns
    -------
    ParameterSweep
    """
    t0 = time.perf_counter()
    tests, builders, params, objective, f_l, d_l, w_l, k_l, modal = _prepare(
        test, model_builder, params, objective, band, weights, coherence_weighting, modal_test, modal_weights
    )
    names = list(grid)
    for n in names:
        if n not in params:
            raise UpdateError(f"sweep parameter {n!r} is not in params ({list(params)})")
        if params[n].expr:
            raise UpdateError(f"sweep parameter {n!r} is an expression ({params[n].expr!r})")
    axes = [np.atleast_1d(np.asarray(grid[n], dtype=float)) for n in names]
    if any(a.size == 0 for a in axes):
        raise UpdateError("every sweep axis needs at least one value")
    problem = Problem(builders, f_l, d_l, w_l, k_l, objective, params, modal)
    mesh = np.meshgrid(*axes, indexing="ij")
    points = [{n: float(m.flat[i]) for n, m in zip(names, mesh)} for i in range(mesh[0].size)]
    job = ValuesCostJob(problem)
    costs = [c for c, _ in _progress(_map(executor, job, points), len(points), "update sweep", progress)]
    return ParameterSweep(names, axes, np.array(costs).reshape(mesh[0].shape), len(points), time.perf_counter() - t0)


def _modal_target(modal_test: Any, modal_weights, n_response: int) -> dict[str, Any]:
    """The modal target: f_hz, eta and shapes (n_modes, n_response) or None (see ``update(modal_test=)``)."""
    from ..modal import ModalTable
    from ..modal.shape_layout import mode_rows

    def get(name):
        if isinstance(modal_test, Mapping):
            return modal_test.get(name)
        return getattr(modal_test, name, None)

    f_hz = get("f_hz")
    eta = get("eta")
    if f_hz is None or eta is None:
        raise UpdateError("modal_test needs f_hz [Hz] and eta [-]")
    shapes = get("shapes")
    if shapes is not None:
        shapes = np.asarray(shapes)
        # a ModalTable documents its own layout, (n_dof, n_modes); anything else follows ematk's
        layout = "points_modes" if isinstance(modal_test, ModalTable) else get("layout")
        if shapes.ndim != 2:
            raise UpdateError(f"modal_test shapes must be (n_modes={np.size(f_hz)}, n_dof={n_response}), "
                              f"got {shapes.shape}")
        try:
            shapes = mode_rows(shapes, "modal_test shapes", layout=layout, n_modes=np.size(f_hz),
                               n_points=n_response, func="update")
        except DataError as exc:
            raise UpdateError(str(exc)) from exc
    return {
        "f_hz": np.asarray(f_hz, dtype=float),
        "eta": np.asarray(eta, dtype=float),
        "shapes": shapes,
        "weights": tuple(float(w) for w in modal_weights),
        "builder": 0,
    }
