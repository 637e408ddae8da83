"""Campaign report: ``summary.csv`` (one flat row per file) and a self-contained ``summary.html``.

The HTML page has no external resource: the figures are PNG images inline as
base64 ``data:`` URIs (matplotlib, Agg canvas, imported on first use), the
style sheet is inline, and every file name and message is HTML-escaped.

It shows

* a table of the files (status, identified values with standard errors,
  FRAC, warnings or the error message) with the outliers flagged;
* the identified support curves kbar(f) = Re k_t L^3 / (E I) and eta(f) of
  every file over its fitted band, overlaid: the paper's constant-hysteretic
  model gives flat lines (kbar and gamma over the band); an update object
  that carries ``support_curve`` ``{"f_hz", "kbar", "eta"}`` is drawn as that
  curve instead, and the 95 % bands (``kbar_ci95``, ``eta_ci95``) of the
  median file (:func:`median_curve_index`) are shaded;
* a control chart per identified parameter and per stiffness level ``L_k``
  at the one-third-octave centres :data:`~ematk.campaign.results.LK_CENTRES_HZ`
  that the files' ``iso10846`` rows hold: the value of each file with its
  standard error, the centre line and the +-3 sigma limits.  Centre and sigma
  are robust (median and 1.4826 x median absolute deviation of the
  campaign's own values), so an outlier cannot widen the limits enough to
  hide itself; values beyond the limits are outliers.

``summary.csv`` has the same quantities as flat columns
(:func:`ematk.campaign.results.flat_row`).
"""

from __future__ import annotations

import base64
import csv
import html
import io
import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..io._atomic import write_text
from .results import LK_CENTRES_HZ, flat_row, iso_levels, lk_key, quantity

__all__ = [
    "MAD_TO_SIGMA",
    "control_limits",
    "curves_figure",
    "find_outliers",
    "lk_names",
    "median_curve_index",
    "param_names",
    "summary_csv_text",
    "summary_html",
    "joint_html",
    "write_joint",
    "write_reports",
]

#: sigma = 1.4826 MAD for normally distributed values.
MAD_TO_SIGMA = 1.482602218505602
_KEY_FIRST = ("kbar", "R", "gamma")
#: Smallest robust sigma relative to |median| (round-off is not scatter).
SIGMA_FLOOR_REL = 1e-9
#: Fewest values for which control limits are computed.
MIN_FOR_LIMITS = 3


def _finite(x) -> float | None:
    try:
        x = float(x)
    except (TypeError, ValueError):
        return None
    return x if math.isfinite(x) else None


def param_names(rows: Sequence[Mapping[str, Any]]) -> list[str]:
    """Identified parameter names over all rows: kbar, R, gamma first, then the others in order seen."""
    seen: dict[str, None] = {}
    for r in rows:
        for n in (r.get("params") or {}):
            seen.setdefault(n, None)
    return [n for n in _KEY_FIRST if n in seen] + [n for n in seen if n not in _KEY_FIRST]


def lk_names(rows: Sequence[Mapping[str, Any]], centres: Sequence[float] = LK_CENTRES_HZ) -> list[str]:
    """``L_k`` columns (:func:`~ematk.campaign.results.lk_key`) of the ``centres`` [Hz] that some row holds."""
    have = set()
    for r in rows:
        if r.get("status") != "error":
            have.update(iso_levels(r))
    return [lk_key(c) for c in centres if any(abs(c - h) <= 1e-6 * c for h in have)]


def _value(row: Mapping[str, Any], name: str, key: str = "value") -> float | None:
    return quantity(row, name, key)


def control_limits(values: Sequence[float], k: float = 3.0) -> tuple[float, float, float, float] | None:
    """Robust control limits: ``(centre, sigma, lower, upper)`` with centre = median, sigma = 1.4826 MAD.

    Parameters
    ----------
    values : sequence of float
        The campaign's values of one quantity (non-finite ones are ignored).
    k : float
        Width of the limits in sigma (default 3).

    Returns
    -------
    tuple or None
        None with fewer than :data:`MIN_FOR_LIMITS` finite values.  sigma is
        at least :data:`SIGMA_FLOOR_REL` x |median|.
    """
    v = np.asarray([x for x in values if x is not None and math.isfinite(x)], dtype=float)
    if v.size < MIN_FOR_LIMITS:
        return None
    centre = float(np.median(v))
    sigma = MAD_TO_SIGMA * float(np.median(np.abs(v - centre)))
    # relative differences below 1e-9 are round-off, not scatter (identical files give sigma = 0)
    sigma = max(sigma, SIGMA_FLOOR_REL * abs(centre))
    return centre, sigma, centre - k * sigma, centre + k * sigma


def find_outliers(rows: Sequence[Mapping[str, Any]], names: Sequence[str] | None = None,
                  k: float = 3.0) -> dict[int, list[str]]:
    """``{row index: [quantity names outside the robust +-k sigma limits]}``.

    The quantities are the identified parameters and the ``L_k`` columns (:func:`lk_names`)
    unless ``names`` are given.  Only rows with a result (status ``ok`` or ``inadequate``)
    take part.  A value is an outlier when ``|value - median| > k sigma`` (see
    :func:`control_limits`; sigma is at least 1e-9 |median|).
    """
    names = param_names(rows) + lk_names(rows) if names is None else list(names)
    out: dict[int, list[str]] = {}
    for n in names:
        idx = [i for i, r in enumerate(rows) if r.get("status") != "error" and _value(r, n) is not None]
        lim = control_limits([_value(rows[i], n) for i in idx], k)
        if lim is None:
            continue
        centre, sigma = lim[0], lim[1]
        for i in idx:
            if abs(_value(rows[i], n) - centre) > k * sigma:
                out.setdefault(i, []).append(n)
    return out


# ----------------------------------------------------------------------------------------- CSV
def summary_csv_text(rows: Sequence[Mapping[str, Any]], outliers: Mapping[int, Sequence[str]] | None = None) -> str:
    """``summary.csv`` content: one flat row per file (:func:`ematk.campaign.results.flat_row`).

    Columns: ``file, status, success, fit_ok, adequate, <p>, <p>_stderr`` for
    every identified parameter ``p``, ``L_k_<f>Hz_db, L_k_<f>Hz_db_stderr`` [dB re 1 N/m]
    for the one-third-octave centres of :func:`lk_names`, ``frac, frac_min, redchi,
    chi2_reduced, nfev, wall_time_s, band_min_hz, band_max_hz, window_tau_s,
    accelerometer_mass_kg, x1_m, x2_m, support_law, beam_theory, n_warnings, outlier,
    error, input_sha256, options_sha256, path``.  Empty cells for missing values.
    """
    names = param_names(rows)
    lks = lk_names(rows)
    outliers = find_outliers(rows, names + lks) if outliers is None else outliers
    flat = [flat_row(r, names, lks, outliers.get(i, ())) for i, r in enumerate(rows)]
    header = list(flat_row({}, names, lks))
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)

    def cell(x):
        if x is None:
            return ""
        if isinstance(x, bool):
            return "true" if x else "false"
        if isinstance(x, float):
            return repr(x) if math.isfinite(x) else ""
        return x

    for line in flat:
        w.writerow([cell(line[k]) for k in header])
    return buf.getvalue()


# ---------------------------------------------------------------------------------------- figures
def _png(fig) -> str:
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(fig)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=96)
    return base64.b64encode(buf.getvalue()).decode("ascii")


def support_curve(row: Mapping[str, Any]) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """``(f_hz, kbar, eta)`` of one row: its ``support_curve``, else kbar and gamma flat over ``band_hz``."""
    sc = row.get("support_curve")
    if isinstance(sc, Mapping) and sc.get("f_hz") is not None:
        f = np.asarray(sc.get("f_hz"), dtype=float)
        kb = np.asarray(sc.get("kbar") if sc.get("kbar") is not None else np.full(f.shape, np.nan), dtype=float)
        eta = np.asarray(sc.get("eta") if sc.get("eta") is not None else np.full(f.shape, np.nan), dtype=float)
        if f.ndim == 1 and f.size and kb.shape == f.shape and eta.shape == f.shape:
            return f, kb, eta
    band = row.get("band_hz") or []
    kbar = _value(row, "kbar")
    if kbar is None:
        kbar = _finite((row.get("fixed") or {}).get("kbar"))
    gamma = _value(row, "gamma")
    if gamma is None:
        gamma = _finite((row.get("fixed") or {}).get("gamma"))
    if len(band) != 2 or _finite(band[0]) is None or _finite(band[1]) is None or kbar is None:
        return None
    f = np.array([float(band[0]), float(band[1])])
    return f, np.full(2, kbar), np.full(2, np.nan if gamma is None else gamma)


def _band(row: Mapping[str, Any], key: str, f: np.ndarray) -> np.ndarray | None:
    sc = row.get("support_curve")
    if not isinstance(sc, Mapping) or sc.get(key) is None:
        return None
    try:
        b = np.array(sc.get(key), dtype=float)
    except (TypeError, ValueError):
        return None
    return b if b.shape == (f.size, 2) else None


def median_curve_index(rows: Sequence[Mapping[str, Any]]) -> int | None:
    """Index of the median file: the row (with a result and a ``support_curve`` with ``kbar_ci95``)
    whose median kbar over its curve is the (lower) median of those files' medians; None if none."""
    cand = []
    for i, r in enumerate(rows):
        if r.get("status") == "error":
            continue
        c = support_curve(r)
        if c is None or _band(r, "kbar_ci95", c[0]) is None or not np.any(np.isfinite(c[1])):
            continue
        cand.append((float(np.nanmedian(c[1])), i))
    if not cand:
        return None
    cand.sort()
    return cand[(len(cand) - 1) // 2][1]


def _curves_png(rows) -> str | None:
    fig = curves_figure(rows)
    return None if fig is None else _png(fig)


def curves_figure(rows: Sequence[Mapping[str, Any]]):
    """The support-curve overlay of the summary page (a matplotlib Figure, or None without curves).

    Axes ``(kbar, eta)``: one line per file with a result (:func:`support_curve`), the median
    file's (:func:`median_curve_index`) drawn thicker with its 95 % bands shaded.
    """
    from matplotlib.figure import Figure

    curves = [(i, support_curve(r)) for i, r in enumerate(rows) if r.get("status") != "error"]
    curves = [(i, c) for i, c in curves if c is not None]
    if not curves:
        return None
    med = median_curve_index(rows)
    fig = Figure(figsize=(9, 5.5), layout="constrained")
    ax_k, ax_e = fig.subplots(2, 1, sharex=True)
    for i, (f, kb, eta) in curves:
        style = {"lw": 2.2 if i == med else 1.2, "marker": "|" if f.size == 2 else None,
                 "label": f"#{i + 1}" + (" (median file)" if i == med else ""), "zorder": 3 if i == med else 2}
        (line,) = ax_k.plot(f, kb, **style)
        ax_e.plot(f, eta, color=line.get_color(), **style)
        if i == med:
            for ax, key in ((ax_k, "kbar_ci95"), (ax_e, "eta_ci95")):
                b = _band(rows[i], key, f)
                if b is not None:
                    ax.fill_between(f, b[:, 0], b[:, 1], color=line.get_color(), alpha=0.25, lw=0,
                                    label=f"#{i + 1} 95 % band", zorder=1)
    if any(c[0].size > 2 for _, c in curves):
        ax_k.set_xscale("log")
    ax_k.set_ylabel(r"$\bar k(f) = \mathrm{Re}\,k_t L^3/EI$ [-]")
    ax_e.set_ylabel(r"$\eta(f)$ [-]")
    ax_e.set_xlabel("f [Hz]")
    for ax in (ax_k, ax_e):
        ax.grid(True, alpha=0.3)
    if len(curves) <= 20:
        ax_k.legend(fontsize=7, ncol=min(len(curves) + 1, 10), loc="best")
    return fig


def _control_png(rows, names, limits) -> str | None:
    from matplotlib.figure import Figure

    names = [n for n in names if any(_value(r, n) is not None for r in rows if r.get("status") != "error")]
    if not names:
        return None
    fig = Figure(figsize=(9, (2.3 if len(names) <= 4 else 1.7) * len(names) + 0.6), layout="constrained")
    axes = np.atleast_1d(fig.subplots(len(names), 1, sharex=True))
    for ax, n in zip(axes, names):
        idx = [i for i, r in enumerate(rows) if r.get("status") != "error" and _value(r, n) is not None]
        x = np.array([i + 1 for i in idx])
        y = np.array([_value(rows[i], n) for i in idx])
        se = np.array([_value(rows[i], n, "stderr") or 0.0 for i in idx])
        ax.errorbar(x, y, yerr=se, fmt="o", ms=4, color="C0", ecolor="0.6", capsize=2)
        lim = limits.get(n)
        if lim is not None:
            centre, sigma, lo, hi = lim
            ax.axhline(centre, color="k", lw=1, label="median")
            ax.axhline(lo, color="C3", ls="--", lw=1, label=r"median $\pm 3\sigma$")
            ax.axhline(hi, color="C3", ls="--", lw=1)
            bad = np.abs(y - centre) > 3 * sigma
            if bad.any():
                ax.plot(x[bad], y[bad], "x", color="C3", ms=10, mew=2, label="outlier")
            ax.legend(fontsize=7, loc="best")
        else:
            ax.set_title(f"{n}: no control limits (fewer than {MIN_FOR_LIMITS} results)", fontsize=8)
        ax.set_ylabel(n.replace("_db", " [dB]") if n.startswith("L_k_") else n, fontsize=8)
        ax.grid(True, alpha=0.3)
    from matplotlib.ticker import MaxNLocator

    axes[-1].xaxis.set_major_locator(MaxNLocator(integer=True))
    axes[-1].set_xlim(0.5, len(rows) + 0.5)
    axes[-1].set_xlabel("file #")
    return _png(fig)


# ------------------------------------------------------------------------------------------- HTML
_CSS = """
body{font-family:sans-serif;margin:1.5em;color:#222}
table{border-collapse:collapse;font-size:0.85em}
th,td{border:1px solid #bbb;padding:3px 6px;text-align:left;vertical-align:top}
th{background:#eee} td.num{text-align:right;font-family:monospace}
tr.error td{background:#fde2e2} tr.inadequate td{background:#fff3cd}
td.outlier{background:#f8b4b4 !important;font-weight:bold} span.outlier{color:#a00;font-weight:bold}
.small{font-size:0.8em;color:#555}
"""


def _fmt(x: float | None, digits: int = 6) -> str:
    return "" if x is None else f"{x:.{digits}g}"


def summary_html(rows: Sequence[Mapping[str, Any]], *, title: str = "ematk batch campaign",
                 options: Mapping[str, Any] | None = None, joint: Mapping[str, Any] | None = None) -> str:
    """Self-contained HTML campaign report (see the module docstring)."""
    e = html.escape
    names = param_names(rows)
    charted = names + lk_names(rows)
    outliers = find_outliers(rows, charted)
    limits = {}
    for n in charted:
        limits[n] = control_limits([_value(r, n) for r in rows if r.get("status") != "error"])
    counts = {s: sum(r.get("status") == s for r in rows) for s in ("ok", "inadequate", "error")}
    parts = [
        "<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">', f"<title>{e(title)}</title>",
        f"<style>{_CSS}</style></head><body>", f"<h1>{e(title)}</h1>",
        f"<p>{len(rows)} files: {counts['ok']} ok, {counts['inadequate']} inadequate (fit not adequate), "
        f"{counts['error']} error; {len(outliers)} with an outlier value.</p>",
    ]
    if options:
        opt = ", ".join(f"{k}={v!r}" for k, v in options.items())
        parts.append(f'<p class="small">update options: {e(opt)}</p>')
    # table
    head = ["#", "file", "status"] + [f"{n} &plusmn; stderr" for n in names] + ["FRAC min", "nfev",
                                                                                "band [Hz]", "notes"]
    parts.append("<h2>Files</h2><table><tr>" + "".join(f"<th>{h}</th>" for h in head) + "</tr>")
    for i, r in enumerate(rows):
        status = str(r.get("status", ""))
        flagged = set(outliers.get(i, ()))
        cells = [f'<td class="num">{i + 1}</td>', f"<td>{e(str(r.get('file', '')))}</td>", f"<td>{e(status)}</td>"]
        for n in names:
            v, s = _value(r, n), _value(r, n, "stderr")
            txt = "" if v is None else _fmt(v) + ("" if s is None else f" &plusmn; {_fmt(s, 3)}")
            if n in flagged:
                cells.append(f'<td class="num outlier" title="outside median &plusmn; 3 sigma">{txt} '
                             "&#9888; outlier</td>")
            else:
                cells.append(f'<td class="num">{txt}</td>')
        band = r.get("band_hz") or []
        band_txt = f"{_fmt(_finite(band[0]), 5)}&ndash;{_fmt(_finite(band[1]), 5)}" if len(band) == 2 else ""
        cells += [f'<td class="num">{_fmt(_finite(r.get("frac_min")), 5)}</td>',
                  f'<td class="num">{e(str(r.get("nfev", "")))}</td>', f'<td class="num">{band_txt}</td>']
        if status == "error":
            notes = e(str(r.get("error", "")))
        else:
            other = [n for n in outliers.get(i, ()) if n not in names]  # L_k levels (not in this table)
            notes = "<br>".join([f'<span class="outlier">&#9888; outlier: {e(n)}</span>' for n in other]
                                + [e(str(w)) for w in (r.get("warnings") or [])])
        cells.append(f'<td class="small">{notes}</td>')
        parts.append(f'<tr class="{e(status)}">' + "".join(cells) + "</tr>")
    parts.append("</table>")
    # figures
    curves = _curves_png(rows)
    if curves:
        parts.append("<h2>Identified support curves</h2>"
                     '<p class="small">kbar(f) = Re k<sub>t</sub> L<sup>3</sup>/(EI) and the loss factor '
                     "&eta;(f) per file (labels = file #) over its fitted band; the constant-hysteretic model "
                     "gives flat lines; shaded: the 95 % bands of the median file (median kbar).</p>"
                     f'<img alt="support curves" src="data:image/png;base64,{curves}">')
    chart = _control_png(rows, charted, limits)
    if chart:
        lk_txt = (" L_k_&lt;f&gt;Hz_db is the dynamic transfer stiffness level 20 lg(|k<sub>t</sub>|/1 N/m) [dB] of "
                  "the one-third-octave band at f (ISO 10846 rows of the update)." if len(charted) > len(names) else "")
        parts.append("<h2>Control chart</h2>"
                     '<p class="small">Value &plusmn; standard error per file; centre line = median, limits = '
                     "median &plusmn; 3&sigma; with the robust &sigma; = 1.4826 &times; median absolute deviation "
                     f"of the campaign's values (an outlier does not widen its own limits).{lk_txt}</p>"
                     f'<img alt="control chart" src="data:image/png;base64,{chart}">')
        rows_lim = "".join(
            f"<tr><td>{e(n)}</td><td class='num'>{_fmt(lim[0])}</td><td class='num'>{_fmt(lim[1], 3)}</td>"
            f"<td class='num'>{_fmt(lim[2])}</td><td class='num'>{_fmt(lim[3])}</td></tr>"
            for n, lim in limits.items() if lim is not None)
        if rows_lim:
            parts.append("<table><tr><th>quantity</th><th>median</th><th>robust &sigma;</th>"
                         "<th>lower limit</th><th>upper limit</th></tr>" + rows_lim + "</table>")
    if joint is not None:
        parts.append(joint_html(joint))
    parts.append("</body></html>")
    return "\n".join(parts) + "\n"


def joint_html(joint: Mapping[str, Any]) -> str:
    """The "Joint identification" section of the summary page (:func:`ematk.campaign.joint.joint_estimate`)."""
    e = html.escape
    parts = ["<h2>Joint identification</h2>",
             '<p class="small">Two-stage random-effects model (as in meta-analysis): test i gives '
             "&theta;<sub>i</sub> = &mu; + b<sub>i</sub> + e<sub>i</sub>, mount-to-mount offsets b<sub>i</sub> ~ "
             "N(0, T), measurement error e<sub>i</sub> ~ N(0, C<sub>i</sub>); &mu; and T by REML, offsets = BLUPs. "
             "Q = Cochran's test of T = 0 (p-value), I&sup2; = share of the scatter between tests that is not "
             "measurement noise.</p>"]
    if joint.get("error"):
        parts.append(f"<p>{e(str(joint['error']))}</p>")
    else:
        names = list(joint.get("names") or [])
        space = joint.get("space") or {}
        parts.append(f"<p>{joint.get('n_tests')} tests pooled ({e(str(joint.get('source')))}, support law "
                     f"{e(str(joint.get('support_law') or 'not given'))}); multivariate Q = {_fmt(joint['Q_multivariate']['Q'], 4)} "
                     f"on {joint['Q_multivariate']['df']} dof, p = {_fmt(joint['Q_multivariate']['p'], 3)}.</p>")
        head = ["parameter", "space", "&mu; &plusmn; stderr", "95 % interval", "between-test SD (REML)",
                "between-test SD (DL)", "median within-test SD", "Q", "p (T = 0)", "I&sup2;"]
        parts.append("<table><tr>" + "".join(f"<th>{h}</th>" for h in head) + "</tr>")
        for n in names:
            lo, hi = joint["mu_ci95"][n]
            sp = str(space.get(n, "natural"))
            mu_txt = f"{_fmt(joint['mu'][n])} &plusmn; {_fmt(joint['mu_stderr'][n], 3)}"
            if n in (joint.get("mu_natural") or {}):
                mu_txt += f" (exp: {_fmt(joint['mu_natural'][n])})"
            cells = [e(n), e("ln" if sp == "log" else sp), mu_txt, f"{_fmt(lo)} &ndash; {_fmt(hi)}",
                     _fmt(joint["between_sd"][n], 3), _fmt(joint["between_sd_dl"][n], 3),
                     _fmt(joint["within_sd_median"][n], 3), _fmt(joint["Q"][n], 4),
                     _fmt(joint["p_homogeneity"][n], 3), f"{100 * joint['I2'][n]:.0f} %"]
            parts.append("<tr>" + "".join(f'<td class="num">{c}</td>' for c in cells) + "</tr>")
        parts.append("</table><h3>Per-test offsets (BLUP &plusmn; prediction SD)</h3><table><tr><th>file</th>"
                     + "".join(f"<th>{e(n)}: estimate</th><th>{e(n)}: offset</th>" for n in names) + "</tr>")
        for o in joint.get("offsets") or []:
            cells = [f"<td>{e(str(o['file']))}</td>"]
            for n in names:
                cells.append(f'<td class="num">{_fmt(o["estimate"][n])} &plusmn; {_fmt(o["estimate_stderr"][n], 3)}</td>')
                cells.append(f'<td class="num">{_fmt(o["offset"][n], 4)} &plusmn; {_fmt(o["offset_stderr"][n], 3)}</td>')
            parts.append("<tr>" + "".join(cells) + "</tr>")
        parts.append("</table>")
    excl = joint.get("excluded") or []
    if excl:
        parts.append('<p class="small">Not pooled: ' + "; ".join(
            f"{e(str(x['file']))} ({e(str(x['reason']))})" for x in excl) + "</p>")
    return "\n".join(parts)


def _json_clean(x: Any) -> Any:
    if isinstance(x, Mapping):
        return {str(k): _json_clean(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_json_clean(v) for v in x]
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x


def write_joint(rows: Sequence[Mapping[str, Any]], out_dir: str | os.PathLike, **kwargs: Any) -> dict[str, Any]:
    """Joint identification of the rows (:func:`ematk.campaign.joint.joint_estimate`), written atomically
    to ``out_dir/joint.json``; returns the result with its path under ``joint_json`` (non-finite numbers
    become null)."""
    import json

    from .joint import joint_estimate

    result = _json_clean(joint_estimate(rows, **kwargs))
    path = write_text(Path(out_dir) / "joint.json", json.dumps(result, indent=1, allow_nan=False) + "\n")
    result["joint_json"] = os.fspath(path)
    return result


def write_reports(rows: Sequence[Mapping[str, Any]], out_dir: str | os.PathLike,
                  options: Mapping[str, Any] | None = None, joint: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """Write ``summary.csv`` and ``summary.html`` atomically into ``out_dir``.

    Returns
    -------
    dict
        ``summary_csv``, ``summary_html`` (paths) and ``outliers``
        ``[{"file", "params"}]`` for the campaign summary.
    """
    out = Path(out_dir)
    outliers = find_outliers(rows)
    csv_path = write_text(out / "summary.csv", summary_csv_text(rows, outliers))
    html_path = write_text(out / "summary.html", summary_html(rows, options=options, joint=joint))
    return {
        "summary_csv": os.fspath(csv_path),
        "summary_html": os.fspath(html_path),
        "outliers": [{"file": rows[i].get("file"), "params": p} for i, p in sorted(outliers.items())],
    }
