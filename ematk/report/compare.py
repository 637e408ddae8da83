"""Test-versus-model comparison helpers used by the report (pure numpy).

* :func:`pair_modes` pairs test and model modes by frequency and, when
  given, MAC (one-to-one assignment, Hungarian algorithm).
* :func:`percent_difference` ``100 (model - test) / test``.
* :func:`band_metrics` normalised residual and FRAC of a model FRF against a
  test FRF in frequency bands.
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
    from scipy.optimize import linear_sum_assignment

    ft = np.asarray(f_test, dtype=float).reshape(-1)
    fm = np.asarray(f_model, dtype=float).reshape(-1)
    if ft.size == 0 or fm.size == 0:
        return []
    if np.any(~np.isfinite(ft)) or np.any(ft <= 0):
        raise DataError("test frequencies must be finite and > 0 Hz to pair modes")
    rel = np.abs(fm[None, :] - ft[:, None]) / ft[:, None]
    rel = np.where(np.isfinite(rel), rel, 1e6)
    cost = rel.copy()
    m = None
    if mac is not None:
        m = np.asarray(mac, dtype=float)
        if m.shape != (ft.size, fm.size):
            raise DataError(f"MAC must have shape ({ft.size}, {fm.size}), got {m.shape}")
        cost = cost + mac_weight * (1.0 - np.nan_to_num(m, nan=0.0))
    allowed = rel <= max_rel_df
    limit = max_rel_df
    if m is not None:
        allowed &= np.nan_to_num(m, nan=0.0) >= min_mac
        limit = max_rel_df + mac_weight * (1.0 - min_mac)
    # square problem with dummy partners: leaving a mode unpaired costs `limit`, so a mode is
    # never forced onto a far partner just because the other set has fewer modes
    nt, nm = cost.shape
    big = 1e6
    full = np.full((nt + nm, nm + nt), big)
    full[:nt, :nm] = np.where(allowed, cost, big)
    full[:nt, nm:] = limit
    full[nt:, :nm] = limit
    full[nt:, nm:] = 0.0
    rows, cols = linear_sum_assignment(full)
    pairs = [(int(i), int(j)) for i, j in zip(rows, cols) if i < nt and j < nm and allowed[i, j]]
    return sorted(pairs)


def percent_difference(model: Any, test: Any) -> np.ndarray:
    """``100 (model - test) / test`` [%], NaN where test is 0 or NaN."""
    m = np.asarray(model, dtype=float)
    t = np.asarray(test, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(t != 0, 100.0 * (m - t) / t, np.nan)


@dataclass
class BandMetrics:
    """FRF agreement in one band.

    Attributes
    ----------
    f_min, f_max : float
        Band limits [Hz].
    n_lines : int
        Number of test lines in the band.
    residual : float
        ``||H_model - H_test|| / ||H_test||`` over the band (2-norm) [-].
    frac : float
        Frequency response assurance criterion
        ``|H_t^H H_m|^2 / ((H_t^H H_t)(H_m^H H_m))`` [-], 1 for identical shape.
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


def band_metrics(
    f_test: Any,
    h_test: Any,
    f_model: Any,
    h_model: Any,
    bands: Sequence[tuple[float, float]],
) -> list[BandMetrics]:
    """Residual, FRAC and log-magnitude error of a model FRF per band.

    The model is interpolated (real and imaginary parts, linearly) onto the
    test lines when the grids differ.

    Parameters
    ----------
    f_test, h_test : array_like, shape (n_f,)
        Test frequency [Hz] and complex FRF.
    f_model, h_model : array_like, shape (n_m,)
        Model frequency [Hz] and complex FRF (same kind and unit).
    bands : sequence of (float, float)
        Band limits [Hz].

    Returns
    -------
    list of BandMetrics
        One per band with at least one test line (others get NaN metrics).
    """
    ft = np.asarray(f_test, dtype=float)
    ht = np.asarray(h_test, dtype=complex)
    fm = np.asarray(f_model, dtype=float)
    hm = np.asarray(h_model, dtype=complex)
    if ft.shape != ht.shape or fm.shape != hm.shape:
        raise DataError("band_metrics: f and H must have the same length")
    if fm.shape != ft.shape or not np.allclose(fm, ft):
        hm = np.interp(ft, fm, hm.real) + 1j * np.interp(ft, fm, hm.imag)
    out = []
    for lo, hi in bands:
        sel = (ft >= lo) & (ft <= hi) & np.isfinite(ht) & np.isfinite(hm)
        n = int(np.count_nonzero(sel))
        if n == 0:
            out.append(BandMetrics(float(lo), float(hi), 0, np.nan, np.nan, np.nan))
            continue
        t, m = ht[sel], hm[sel]
        nt = np.linalg.norm(t)
        res = float(np.linalg.norm(m - t) / nt) if nt > 0 else np.nan
        den = float(np.vdot(t, t).real * np.vdot(m, m).real)
        frac = float(abs(np.vdot(t, m)) ** 2 / den) if den > 0 else np.nan
        with np.errstate(divide="ignore", invalid="ignore"):
            d = np.log10(np.abs(m)) - np.log10(np.abs(t))
        d = d[np.isfinite(d)]
        lm = float(np.sqrt(np.mean(d**2))) if d.size else np.nan
        out.append(BandMetrics(float(lo), float(hi), n, res, frac, lm))
    return out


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
