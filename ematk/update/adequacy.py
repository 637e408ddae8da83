"""Is the fitted model adequate for the data?  Chi-square against the noise
floor, band-split consistency and runaway detection.

Three checks, each a reason in :attr:`ematk.update.UpdateResult.adequacy`:

``chi2``
    The chi-square of the complex residual in units of the noise floor
    (:mod:`ematk.update.noise`), ``sum |H_m - H_t|^2 / sigma^2`` over ``2 n``
    real values, overall (``dof = 2 n - n_params``) and per octave band (the
    bands of :func:`~ematk.update.diagnostics.band_residuals`, ``dof = 2 n``
    of the band; the lowest octaves merged until a band holds
    :data:`MIN_BAND_LINES` lines).  A band fails when its chi-square exceeds both the 0.999
    quantile of the chi-square distribution for its dof *and*
    :data:`CHI2_FACTOR` times its dof: the floor is itself an estimate
    (coherence from ``n_avg`` averages, biased high for few averages; the
    fallback from the data), so a statistically significant excess of a few
    tens of per cent over many thousands of values is not by itself evidence
    of a wrong model.
``band_split``
    kbar, R, gamma (the varied parameters) refitted on sub-bands split at
    the geometric middle of the modes in the band, from the full-band optimum
    (a few evaluations, noise-weighted least squares), with errors from the
    noise floor (scaled by the sub-band's reduced chi-square when that
    exceeds 1).  Sub-band values that differ by more than
    :data:`SPLIT_Z` combined standard errors, ``|d| / sqrt(s1^2 + s2^2)``,
    mean the parameters depend on frequency: the model is not the data's.
``runaway``
    The optimum at a bound (within 1e-3 of the search box in the unit
    coordinates of :class:`~ematk.update.objectives.ParameterSpace`), or kbar
    more than :data:`RUNAWAY_FACTOR` from the rigid-body start *together with*
    a failed chi-square or band-split check (the rigid-body formulas
    underestimate stiff mounts, so a distant optimum that fits to the noise
    is no runaway).
``accelerometer_mass``
    When the chi-square check fails and the model has a roving-accelerometer
    mass: the chi-square with that mass scaled (0 ... 3 x, other parameters
    kept); a drop to near the floor names the sensor mass as the likely cause in
    the warning (a mass error biases the resonances of the loaded responses but
    barely the support parameters).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from .covariance import (
    CLUSTERS_PER_PARAM,
    N_CLUSTERS_MIN,
    bias_covariance,
    honest_covariance,
    line_clusters,
    line_index,
    sandwich_covariance,
)
from .objectives import ParameterSpace, convert_kind
from .parallel import ForkedCall

__all__ = ["CHI2_QUANTILE", "CHI2_FACTOR", "CHI2_FACTOR_FALLBACK", "SPLIT_Z", "RUNAWAY_FACTOR", "chi2_stats",
           "band_split", "runaway", "mass_check", "assess"]

CHI2_QUANTILE = 0.999
CHI2_FACTOR = 2.0
#: Practical factor with the fallback floor (one relative level per channel from the data, which misses
#: the local rise of the relative noise at antiresonances): only gross excesses count.
CHI2_FACTOR_FALLBACK = 10.0
MASS_FACTORS = (0.0, 0.5, 0.75, 1.5, 2.0, 3.0)
MASS_SUSPECT_DROP = 0.1
MASS_SUSPECT_LEVEL = 5.0
SPLIT_Z = 4.0
RUNAWAY_FACTOR = 5.0
BOUND_TOL = 1e-3
#: Parameters whose lower bound 0 is a physical value, not an edge of the search box (the bands law's loss
#: factor at a knot: a mount whose loss vanishes at low frequency, e.g. a Maxwell arm, reaches it): at that
#: bound they are not a runaway.
PHYSICAL_ZERO_PREFIXES = ("eb_",)


def _octave_edges(f: np.ndarray) -> np.ndarray:
    lo = max(float(f[0]), 1e-3)
    k0 = int(np.floor(np.log2(lo)))
    k1 = int(np.ceil(np.log2(max(float(f[-1]), lo) * (1 + 1e-12))))
    edges = [2.0**k for k in range(k0, k1 + 1)]
    edges[0] = min(edges[0], float(f[0]))
    return np.asarray(edges, dtype=float)


#: Least number of lines of a chi-square band: the lowest octaves (a few lines each) are merged upwards
#: until they hold this many (a test on a handful of lines judges the floor's own estimation error).
MIN_BAND_LINES = 16


def _merged_edges(f: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """Octave edges with bands of fewer than :data:`MIN_BAND_LINES` lines merged into their upper neighbour."""
    counts = np.histogram(f, bins=edges)[0]
    keep = [edges[0]]
    acc = 0
    for k in range(len(counts)):
        acc += counts[k]
        if acc >= MIN_BAND_LINES or k == len(counts) - 1:
            keep.append(edges[k + 1])
            acc = 0
    if len(keep) > 2 and np.count_nonzero((f >= keep[-2]) & (f <= keep[-1])) < MIN_BAND_LINES:
        keep.pop(-2)  # a short top band joins the one below
    return np.asarray(keep, dtype=float)


def chi2_stats(f_l: Sequence[np.ndarray], model_l: Sequence[np.ndarray], data_l: Sequence[np.ndarray],
               var_l: Sequence[np.ndarray], n_params: int, factor: float = CHI2_FACTOR) -> dict[str, Any]:
    """Chi-square of the complex residual in units of the noise floor, overall and per octave band.

    Parameters
    ----------
    f_l : list of ndarray
        Lines [Hz] of each test FRF in the fitted band.
    model_l, data_l : list of ndarray, complex, (n_f, n_out, n_in)
        Model and measured FRFs at those lines.
    var_l : list of ndarray
        Variance of Re and of Im of each value (:func:`ematk.update.noise.noise_floor`).
    n_params : int
        Number of fitted parameters.
    factor : float
        Practical factor of the band limits (:data:`CHI2_FACTOR`; :data:`CHI2_FACTOR_FALLBACK`
        with the fallback floor).

    Returns
    -------
    dict
        ``chi2``, ``dof`` (real values minus parameters), ``chi2_reduced``,
        ``n_values`` (real values) and ``bands``: one dict per octave band and
        test FRF with ``frf``, ``f_min``, ``f_max`` [Hz], ``chi2``, ``dof``,
        ``chi2_reduced``, ``limit`` (the band's chi-square limit) and ``ok``.
    """
    from scipy.special import gammaincinv  # scipy.stats.chi2.ppf without importing scipy.stats (1 s)

    total, n_values, bands = 0.0, 0, []
    for i, (f, m, d, v) in enumerate(zip(f_l, model_l, data_l, var_l)):
        z = np.abs(np.asarray(m) - np.asarray(d)) ** 2 / np.asarray(v)
        ok = np.isfinite(z)
        total += float(np.sum(z[ok]))
        n_values += 2 * int(ok.sum())
        per_line = np.sum(np.where(ok, z, 0.0), axis=(1, 2))
        n_line = 2 * np.sum(ok, axis=(1, 2))
        edges = _merged_edges(f, _octave_edges(f))
        for a, b in zip(edges[:-1], edges[1:]):
            sel = (f >= a) & ((f < b) | ((b == edges[-1]) & (f <= b)))
            dof = int(n_line[sel].sum())
            if dof == 0:
                continue
            c = float(per_line[sel].sum())
            limit = max(float(2 * gammaincinv(dof / 2, CHI2_QUANTILE)), factor * dof)
            bands.append({"frf": i, "f_min": float(a), "f_max": float(b), "chi2": c, "dof": dof,
                          "chi2_reduced": c / dof, "limit": limit, "ok": bool(c <= limit)})
    dof = max(n_values - int(n_params), 1)
    return {"chi2": total, "dof": dof, "chi2_reduced": total / dof, "n_values": n_values, "bands": bands}


def _split_edges(f_lo: float, f_hi: float, mode_f: np.ndarray | None, n_split: int) -> np.ndarray:
    """Sub-band edges [Hz]: log-equal splits of the span of the modes in the band (of the band without modes)."""
    a, b = f_lo, f_hi
    if mode_f is not None:
        mf = np.asarray(mode_f, dtype=float)
        mf = mf[(mf >= f_lo) & (mf <= f_hi)]
        if mf.size >= 2:
            a, b = float(mf[0]), float(mf[-1])
    inner = np.geomspace(a, b, n_split + 1)[1:-1]
    return np.concatenate([[f_lo], inner, [f_hi]])


def band_split(builders, kinds, f_l, d_l, var_l, values: Mapping[str, float], params, var_names: Sequence[str],
               n_split: int = 2, max_nfev: int = 25, mode_f: np.ndarray | None = None,
               leak_eps: float = 0.0, parallel: bool = True) -> dict[str, Any]:
    """Refit the varied parameters on ``n_split`` sub-bands and compare them.

    Noise-weighted least squares (:func:`scipy.optimize.least_squares`) on
    ``(H_m - H_t) / sigma`` (Re and Im), from ``values``, in the relative
    coordinates ``p / p_best``, within the parameters' bounds.

    Returns
    -------
    dict
        ``edges_hz``, ``sub_bands`` (per sub-band: ``values``, ``stderr``,
        ``names`` and ``cov`` (their covariance, natural units, or None), ``chi2_reduced``, ``nfev``), ``z`` (``{name: largest |d| / sqrt(s1^2 + s2^2)}``
        over sub-band pairs), ``ok`` and ``nfev`` (total evaluations).
    """
    from scipy.optimize import least_squares

    f_all = np.concatenate([np.asarray(f) for f in f_l])
    edges = _split_edges(float(f_all.min()), float(f_all.max()), mode_f, n_split)
    p0 = np.array([float(values[n]) for n in var_names])
    scale = np.where(p0 != 0, np.abs(p0), 1.0)
    lo = np.array([params[n].min for n in var_names], dtype=float) / scale
    hi = np.array([params[n].max for n in var_names], dtype=float) / scale
    x0 = np.clip(p0 / scale, lo + 1e-12 * np.abs(lo), hi - 1e-12 * np.abs(hi))

    def sub_fit(k: int) -> dict[str, Any] | None:
        """The refit on sub-band ``k`` (None: too few lines in it)."""
        a, b = edges[k], edges[k + 1]
        sel_l = [(f >= a) & ((f < b) | (k == n_split - 1)) for f in f_l]
        if not all(np.count_nonzero(s) >= 3 for s in sel_l if s.size):
            return None
        counter = [0]

        def res(x, sel_l=sel_l, counter=counter):
            counter[0] += 1
            vals = dict(values)
            vals.update({n: float(v) for n, v in zip(var_names, x * scale)})
            if "gamma2" in vals and params["gamma2"].expr == "gamma":
                vals["gamma2"] = vals["gamma"]
            out = []
            for bld, kind, f, d, v, s in zip(builders, kinds, f_l, d_l, var_l, sel_l):
                if not np.any(s):
                    continue
                h = convert_kind(np.asarray(bld(vals, f[s]), dtype=complex), f[s], getattr(bld, "kind", kind), kind)
                r = (h - d[s]) / np.sqrt(v[s])
                out.append(np.concatenate([r.real.ravel(), r.imag.ravel()]))
            return np.concatenate(out)

        sol = least_squares(res, x0, bounds=(lo, hi), max_nfev=max_nfev, x_scale="jac")
        dof = max(sol.fun.size - len(var_names), 1)
        red = float(np.sum(sol.fun**2) / dof)
        J = sol.jac
        try:
            # the same stated covariance as the full-band fit: cluster-robust over blocks of contiguous lines,
            # at least the noise-floor one in every direction (a bias correlated along frequency, e.g. the
            # window's finite record, moves a sub-band's parameters more than independent noise would)
            shapes = [d[s].shape for d, s in zip(d_l, sel_l) if np.any(s)]
            f_sub = np.concatenate([f[s] for f, s in zip(f_l, sel_l) if np.any(s)])
            g = max(N_CLUSTERS_MIN, CLUSTERS_PER_PARAM * len(var_names))
            cs, cf = sandwich_covariance(J, sol.fun, line_clusters(f_sub, g)[line_index(shapes)])
            cov = honest_covariance(cs, cf)
            if leak_eps > 0:  # the window's finite-record bias, coherent over each block of lines
                bias = [leak_eps * d[s] / np.sqrt(v[s]) for d, v, s in zip(d_l, var_l, sel_l) if np.any(s)]
                brow = np.concatenate([np.concatenate([b.real.ravel(), b.imag.ravel()]) for b in bias])
                cov = cov + bias_covariance(J, np.nan_to_num(brow), line_clusters(f_sub, g)[line_index(shapes)])
            se = np.sqrt(np.maximum(np.diag(cov), 0.0)) * scale
            cov_nat = (cov * np.outer(scale, scale)).tolist()
        except np.linalg.LinAlgError:
            se = np.full(len(var_names), np.nan)
            cov_nat = None
        return {"f_min": float(a), "f_max": float(b),
                "values": {n: float(v) for n, v in zip(var_names, sol.x * scale)},
                "stderr": {n: float(s) for n, s in zip(var_names, se)},
                "names": list(var_names), "cov": cov_nat,
                "chi2_reduced": red, "nfev": int(counter[0])}

    # the sub-bands are independent refits: the first half in a forked child on an idle second core
    # (:class:`~ematk.update.parallel.ForkedCall`; one after the other without one), the same values
    n_child = n_split // 2 if parallel else 0
    theirs: list = []
    if n_child:
        with ForkedCall(lambda: [sub_fit(k) for k in range(n_child)]) as child:
            mine = [sub_fit(k) for k in range(n_child, n_split)]
            theirs = child.result()
    else:
        mine = [sub_fit(k) for k in range(n_split)]
    subs = [sb for sb in theirs + mine if sb is not None]
    nfev_total = sum(sb["nfev"] for sb in subs)
    z = {}
    for n in var_names:
        zmax = 0.0
        for i in range(len(subs)):
            for j in range(i + 1, len(subs)):
                d = subs[i]["values"][n] - subs[j]["values"][n]
                s = np.hypot(subs[i]["stderr"][n], subs[j]["stderr"][n])
                if np.isfinite(s) and s > 0:
                    zmax = max(zmax, abs(d) / s)
        z[n] = float(zmax)
    ok = bool(len(subs) < 2 or all(v <= SPLIT_Z for v in z.values()))
    return {"edges_hz": [float(e) for e in edges], "sub_bands": subs, "z": z, "ok": ok, "nfev": nfev_total}


def runaway(params, values: Mapping[str, float], start_values: Mapping[str, float] | None) -> dict[str, Any]:
    """Optimum at a bound of the search box, or kbar far from the rigid-body start."""
    at_bound = []
    try:
        space = ParameterSpace(params)
        x = space.from_values(values)
        at_bound = [n for n, xi in zip(space.names, x) if (xi < BOUND_TOL and not n.startswith(PHYSICAL_ZERO_PREFIXES))
                    or xi > 1.0 - BOUND_TOL]
    except Exception:  # noqa: BLE001 - parameters without finite bounds: no box to be at
        at_bound = []
    ratio = None
    if start_values and "kbar" in start_values and "kbar" in values and start_values["kbar"] > 0:
        ratio = float(values["kbar"]) / float(start_values["kbar"])
    far = ratio is not None and (ratio > RUNAWAY_FACTOR or ratio < 1.0 / RUNAWAY_FACTOR)
    return {"at_bound": at_bound, "kbar_over_start": ratio, "far_from_start": bool(far),
            "ok": bool(not at_bound and not far)}


def mass_check(builders, kinds, f_l, d_l, var_l, values: Mapping[str, float], chi2_red: float) -> dict | None:
    """Would another accelerometer mass explain the residual?  ``None`` without mass loading.

    The chi-square per value at the fitted parameters with the mass scaled by
    each of :data:`MASS_FACTORS` (one model evaluation each); ``suspect`` when
    the best of them lowers it below :data:`MASS_SUSPECT_DROP` times the
    declared mass's *and* below :data:`MASS_SUSPECT_LEVEL` (the mass alone
    explains the data nearly to the floor: any wrong model improves a little
    with some other mass, which names nothing).
    """
    import copy

    m0 = float(getattr(builders[0], "accelerometer_mass", 0.0) or 0.0)
    if m0 <= 0:
        return None
    rows = []
    for fac in MASS_FACTORS:
        tot, n = 0.0, 0
        for bld, kind, f, d, v in zip(builders, kinds, f_l, d_l, var_l):
            b2 = copy.copy(bld)
            b2.accelerometer_mass = m0 * fac
            h = convert_kind(np.asarray(b2(values, f), dtype=complex), f, getattr(bld, "kind", kind), kind)
            z = np.abs(h - d) ** 2 / v
            ok = np.isfinite(z)
            tot += float(np.sum(z[ok]))
            n += 2 * int(ok.sum())
        rows.append((fac, tot / max(n, 1)))
    fac, best = min(rows, key=lambda r: r[1])
    return {"declared_kg": m0, "best_kg": m0 * fac, "chi2_reduced_best": best,
            "chi2_reduced_declared": float(chi2_red),
            "suspect": bool(best < MASS_SUSPECT_DROP * chi2_red and best < MASS_SUSPECT_LEVEL),
            "scan": [[m0 * a, c] for a, c in rows], "nfev": len(rows) * len(builders)}


def assess(chi2: Mapping[str, Any], split: Mapping[str, Any] | None, run: Mapping[str, Any],
           noise_source: str, mass: Mapping[str, Any] | None = None) -> tuple[bool, dict[str, Any], list[str]]:
    """Combine the checks: ``(adequate, adequacy dict, warning lines)``."""
    msgs = []
    if mass is not None and mass["suspect"]:
        msgs.append(
            "residual pattern consistent with an accelerometer mass error at the response points: "
            f"chi2/dof {mass['chi2_reduced_best']:.3g} with {1e3 * mass['best_kg']:.3g} g against "
            f"{mass['chi2_reduced_declared']:.3g} with the declared {1e3 * mass['declared_kg']:.3g} g "
            "(check the sensor mass; the other checks below may follow from it)"
        )
    bad = [b for b in chi2["bands"] if not b["ok"]]
    if bad:
        worst = max(bad, key=lambda b: b["chi2_reduced"])
        msgs.append(
            f"model inadequate: chi-square above the noise floor ({noise_source}) in {len(bad)} of "
            f"{len(chi2['bands'])} bands (worst {worst['f_min']:.0f}-{worst['f_max']:.0f} Hz: "
            f"chi2/dof = {worst['chi2_reduced']:.3g})"
        )
    if split is not None and not split["ok"]:
        zs = ", ".join(f"{n} z = {z:.1f}" for n, z in split["z"].items() if z > SPLIT_Z)
        vals = "; ".join(
            f"{s['f_min']:.0f}-{s['f_max']:.0f} Hz: " + ", ".join(f"{n} {v:.4g}" for n, v in s["values"].items())
            for s in split["sub_bands"]
        )
        msgs.append(f"model inadequate: parameters differ between sub-bands ({zs}; {vals})")
    # far from the rigid-body start alone is no runaway: the rigid-body formulas underestimate stiff
    # mounts (kbar of hundreds); it counts when the fit is also poor against the floor or across bands
    run = dict(run)
    run["ok"] = bool(not run["at_bound"] and not (run.get("far_from_start") and (msgs or bad)))
    if not run["ok"]:
        parts = []
        if run["at_bound"]:
            parts.append("at a bound: " + ", ".join(run["at_bound"]))
        if run["kbar_over_start"] is not None and not (
            1.0 / RUNAWAY_FACTOR <= run["kbar_over_start"] <= RUNAWAY_FACTOR
        ):
            parts.append(f"kbar {run['kbar_over_start']:.3g} x the rigid-body start")
        msgs.append("model inadequate: runaway optimum (" + "; ".join(parts) + ")")
    checks = {
        "chi2": {"ok": not bad, "chi2_reduced": chi2["chi2_reduced"], "dof": chi2["dof"],
                 "bands_failed": [[b["f_min"], b["f_max"]] for b in bad]},
        "band_split": None if split is None else {"ok": split["ok"], "z": dict(split["z"]),
                                                   "edges_hz": list(split["edges_hz"]),
                                                   "sub_bands": [dict(s) for s in split["sub_bands"]]},
        "runaway": dict(run),
        "accelerometer_mass": None if mass is None else dict(mass),
    }
    adequate = bool(not msgs)
    return adequate, {"adequate": adequate, "noise_source": noise_source, "checks": checks, "reasons": msgs}, msgs
