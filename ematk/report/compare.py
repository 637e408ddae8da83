"""Test-versus-model comparison helpers used by the report (pure numpy).

* :func:`pair_modes` pairs test and model modes by frequency and, when
  given, MAC (one-to-one assignment, Hungarian algorithm).
* :func:`percent_difference` ``100 (model - test) / test``.
* :func:`band_metrics` normalised residual and FRAC of a model FRF against a
  test FRF in frequency bands.  The residual is the update's one definition,
  :func:`ematk.update.diagnostics.band_residuals` (:data:`RESIDUAL_LABEL`),
  on the update's bands by default, so the report and ``ematk update`` show
  the same number for the same band and channels.
* :func:`coherence_summary` mean / minimum coherence per channel and the
  share of lines below a threshold.

Examples
--------
>>> import numpy as np
>>> from ematk.report.compare import pair_modes
>>> pair_modes([10.0, 20.0, 30.0], [19.5, 31.0, 9.9, 45.0])
[(0, 2), (1, 0), (2, 1)]
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import DataError

__all__ = [
    "RESIDUAL_LABEL",
    "pair_modes",
    "percent_difference",
    "BandMetrics",
    "band_metrics",
    "default_bands",
    "coherence_summary",
]


def pair_modes(
    f_test: Any,
    f_model: Any,
    mac: Any = None,
    *,
    max_rel_df: float = 0.15,
    min_mac: float = 0.3,
    mac_weight: float = 1.0,
) -> list[tuple[int, int]]:
    """One-to-one pairing of test and model modes.

    The cost of pairing test mode i with model mode j is
    ``|f_model_j - f_test_i| / f_test_i + mac_weight (1 - MAC_ij)`` (the MAC
    term only when ``mac`` is given), minimised over all one-to-one
    assignments (:func:`scipy.optimize.linear_sum_assignment`).  Pairs with
    a relative frequency difference above ``max_rel_df`` or a MAC below
    ``min_mac`` are dropped.

    Parameters
    ----------
    f_test : array_like, shape (n_t,)
        Test natural frequencies [Hz] (> 0).
    f_model : array_like, shape (n_m,)
        Model natural frequencies [Hz].
    mac : array_like, shape (n_t, n_m), optional
        MAC between test and model shapes [-].
    max_rel_df : float
        Largest accepted ``|df| / f_test`` [-].
    min_mac : float
        Smallest accepted MAC [-] (used only with ``mac``).
    mac_weight : float
        Weight of ``1 - MAC`` against the relative frequency difference [-].

    Returns
    -------
    list of (int, int)
        ``(i_test, j_model)`` sorted by test index.
    """
    from ..modal.pairing import pair_modes as _pair

    ft = np.asarray(f_test, dtype=float).reshape(-1)
    fm = np.asarray(f_model, dtype=float).reshape(-1)
    if ft.size == 0 or fm.size == 0:
        return []
    if np.any(~np.isfinite(ft)) or np.any(ft <= 0):
        raise DataError("test frequencies must be finite and > 0 Hz to pair modes")
    if mac is not None and np.shape(mac) != (ft.size, fm.size):
        raise DataError(f"MAC must have shape ({ft.size}, {fm.size}), got {np.shape(mac)}")
    # the one pairing of ematk (modal/pairing.py): Hungarian with dummy partners, so a mode is
    # never forced onto a far partner just because the other set has fewer modes
    pairs = _pair(ft, fm, mac=mac, rel_tol=max_rel_df, mac_min=min_mac, mac_weight=mac_weight).pairs
    return sorted((int(i), int(j)) for i, j in pairs)


def percent_difference(model: Any, test: Any) -> np.ndarray:
    """``100 (model - test) / test`` [%], NaN where test is 0 or NaN."""
    m = np.asarray(model, dtype=float)
    t = np.asarray(test, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(t != 0, 100.0 * (m - t) / t, np.nan)


#: What the report calls "residual per band" (the definition of :func:`ematk.update.diagnostics.band_residuals`).
RESIDUAL_LABEL = "normalised residual ||H_model − H_test|| / ||H_test|| per band (2-norm over the band's lines)"


@dataclass
class BandMetrics:
    """FRF agreement in one band.

    Attributes
    ----------
    f_min, f_max : float
        Band limits [Hz]; the band holds ``f_min <= f < f_max`` (the last band of a contiguous
        run also ``f = f_max``), as :func:`ematk.update.diagnostics.band_residuals`.
    n_lines : int
        Number of test lines in the band.
    residual : float
        ``||H_model - H_test|| / ||H_test||`` over the band's lines (and channels) [-]:
        :func:`ematk.update.diagnostics.band_residuals` (:data:`RESIDUAL_LABEL`).
    frac : float
        Frequency response assurance criterion
        ``|H_t^H H_m|^2 / ((H_t^H H_t)(H_m^H H_m))`` over the band [-], 1 for identical shape.
    log_mag_rms : float
        RMS of ``log10 |H_model| - log10 |H_test|`` [decades].
    """

    f_min: float
    f_max: float
    n_lines: int
    residual: float
    frac: float
    log_mag_rms: float


def default_bands(f_min: float, f_max: float, n: int = 4) -> list[tuple[float, float]]:
    """``n`` bands of equal width on a log scale between f_min and f_max [Hz]."""
    lo = max(float(f_min), 1e-3)
    edges = np.geomspace(lo, float(f_max), n + 1)
    return [(float(a), float(b)) for a, b in zip(edges[:-1], edges[1:])]


def _runs(bands: Sequence[tuple[float, float]]) -> list[list[int]]:
    """Indices of ``bands`` grouped into runs of contiguous bands (each ending where the next starts)."""
    runs: list[list[int]] = []
    for i, (lo, hi) in enumerate(bands):
        if not float(lo) < float(hi):
            raise DataError(f"band_metrics: band {lo!r}-{hi!r} Hz needs f_min < f_max")
        if runs and float(bands[runs[-1][-1]][1]) == float(lo):
            runs[-1].append(i)
        else:
            runs.append([i])
    return runs


def band_metrics(
    f_test: Any,
    h_test: Any,
    f_model: Any,
    h_model: Any,
    bands: Sequence[tuple[float, float]] | None = None,
) -> list[BandMetrics]:
    """Residual, FRAC and log-magnitude error of a model FRF per band.

    The residual is :func:`ematk.update.diagnostics.band_residuals` (the update's definition and
    band convention: ``[f_min, f_max)``, the last band of a contiguous run closed).  The model is
    interpolated (real and imaginary parts, linearly) onto the test lines when the grids differ;
    lines where either FRF is not finite are left out.

    Parameters
    ----------
    f_test : array_like, shape (n_f,)
        Test frequency [Hz].
    h_test : array_like, shape (n_f,) or (n_f, n_out, n_in)
        Complex test FRF; with several channels the band values pool them (as the update does).
    f_model : array_like, shape (n_m,)
        Model frequency [Hz].
    h_model : array_like, shape (n_m,) or (n_m, n_out, n_in)
        Complex model FRF (same kind, unit and channels).
    bands : sequence of (float, float), optional
        Band limits [Hz].  Default: the update's bands (octaves, powers of two times 1 Hz,
        covering the test lines), so the numbers are those of ``ematk update`` on the same lines.

    Returns
    -------
    list of BandMetrics
        One per band (a band without a test line gets NaN metrics); with the default bands,
        one per non-empty octave.
    """
    from ..update.diagnostics import band_residuals

    ft = np.asarray(f_test, dtype=float)
    ht = np.asarray(h_test, dtype=complex)
    fm = np.asarray(f_model, dtype=float)
    hm = np.asarray(h_model, dtype=complex)
    if ht.ndim == 1:
        ht = ht[:, None, None]
    if hm.ndim == 1:
        hm = hm[:, None, None]
    if ft.ndim != 1 or fm.ndim != 1 or ht.ndim != 3 or hm.ndim != 3 or ft.size != ht.shape[0] \
            or fm.size != hm.shape[0] or ht.shape[1:] != hm.shape[1:]:
        raise DataError("band_metrics: f and H must have the same length (and H the same channels)")
    if fm.shape != ft.shape or not np.allclose(fm, ft):
        flat = hm.reshape(fm.size, -1)
        hm = np.stack([np.interp(ft, fm, c.real) + 1j * np.interp(ft, fm, c.imag) for c in flat.T],
                      axis=1).reshape((ft.size,) + hm.shape[1:])
    ok = np.isfinite(ft) & np.all(np.isfinite(ht) & np.isfinite(hm), axis=(1, 2))
    ft, ht, hm = ft[ok], ht[ok], hm[ok]
    if bands is None:
        if ft.size == 0:
            return []
        order = np.argsort(ft)
        ft, ht, hm = ft[order], ht[order], hm[order]
        bands = [(b["f_min"], b["f_max"]) for b in band_residuals(ft, hm, ht)]
    bands = [(float(a), float(b)) for a, b in bands]
    out: list[BandMetrics | None] = [None] * len(bands)
    for run in _runs(bands):
        edges = [bands[run[0]][0]] + [bands[i][1] for i in run]
        res = {(b["f_min"], b["f_max"]): b for b in band_residuals(ft, hm, ht, edges)} if ft.size else {}
        for i in run:
            lo, hi = bands[i]
            # the line selection of band_residuals (for FRAC and log|H| on the same lines)
            sel = (ft >= lo) & ((ft < hi) | ((hi == edges[-1]) & (ft <= hi)))
            b = res.get((lo, hi))
            if b is None or not np.any(sel):
                out[i] = BandMetrics(lo, hi, 0, np.nan, np.nan, np.nan)
                continue
            t, m = ht[sel].ravel(), hm[sel].ravel()
            den = float(np.vdot(t, t).real * np.vdot(m, m).real)
            frac = float(abs(np.vdot(t, m)) ** 2 / den) if den > 0 else np.nan
            with np.errstate(divide="ignore", invalid="ignore"):
                d = np.log10(np.abs(m)) - np.log10(np.abs(t))
            d = d[np.isfinite(d)]
            lm = float(np.sqrt(np.mean(d**2))) if d.size else np.nan
            out[i] = BandMetrics(lo, hi, int(b["n_lines"]), float(b["residual"]), frac, lm)
    return [b for b in out if b is not None]


def coherence_summary(
    f: Any,
    coherence: Any,
    labels: Sequence[str],
    threshold: float = 0.9,
    band: tuple[float, float] | None = None,
) -> list[dict]:
    """Per-channel coherence statistics.

    Parameters
    ----------
    f : array_like, shape (n_f,)
        Frequency [Hz].
    coherence : array_like, shape (n_f, n_channels)
        Ordinary coherence [-].
    labels : sequence of str
        Channel labels.
    threshold : float
        Coherence below which a line counts as poor [-].
    band : (float, float), optional
        Restrict to this band [Hz].

    Returns
    -------
    list of dict
        ``{"channel", "mean", "min", "f_at_min", "share_below"}`` per channel
        (share in [0, 1]).
    """
    f = np.asarray(f, dtype=float)
    c = np.asarray(coherence, dtype=float).reshape(f.size, -1)
    if c.shape[1] != len(labels):
        raise DataError(f"{c.shape[1]} coherence channels but {len(labels)} labels")
    sel = np.ones(f.size, bool) if band is None else (f >= band[0]) & (f <= band[1])
    if not np.any(sel):
        raise DataError("coherence band holds no line")
    fs, cs = f[sel], c[sel]
    idx = np.nanargmin(np.where(np.isfinite(cs), cs, np.inf), axis=0)
    rows = []
    for j, lab in enumerate(labels):
        col = cs[:, j]
        rows.append(
            {
                "channel": str(lab),
                "mean": float(np.nanmean(col)),
                "min": float(np.nanmin(col)),
                "f_at_min": float(fs[idx[j]]),
                "share_below": float(np.mean(col < threshold)),
            }
        )
    return rows
