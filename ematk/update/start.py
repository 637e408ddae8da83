"""Start values of the paper beam's parameters from the measured FRF.

Resonance peaks are picked from the test (:func:`pick_peaks`: peak
frequencies and half-power loss factors) and matched by the rigid-body
frequencies of the paper's Section 5 for supports at any position
(:func:`rigid_body_start`, with the rigid-bar matrices of
:func:`ematk.beam.rigid.rigid_body_matrices`).  No model FRF is evaluated.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from ..errors import UpdateError

__all__ = ["pick_peaks", "find_peaks_prominence", "rigid_body_start", "apply_start"]


def find_peaks_prominence(x: np.ndarray, prominence: float) -> np.ndarray:
    """Indices of the peaks of ``x`` of prominence ``>= prominence``: ``scipy.signal.find_peaks(x, prominence=...)[0]``.

    The same definitions as scipy's (a peak is a sample or the middle of a flat run, left index on
    ties, higher than both neighbours; its prominence is its height over the higher of the lowest
    points on either side before a higher sample or the end), in numpy: importing
    :mod:`scipy.signal` costs about a second, more than the rest of the peak picking.

    Parameters
    ----------
    x : ndarray, shape (n,)
        Real samples (any unit, no NaN).
    prominence : float
        Least prominence (unit of ``x``).

    Returns
    -------
    ndarray of int
        Peak indices, increasing.
    """
    x = np.asarray(x, dtype=float).ravel()
    n = x.size
    if n < 3:
        return np.zeros(0, dtype=np.intp)
    # runs of equal samples: a peak is a run higher than the runs on both sides
    start = np.flatnonzero(np.concatenate([[True], x[1:] != x[:-1]]))
    end = np.concatenate([start[1:] - 1, [n - 1]])
    v = x[start]
    inner = np.arange(1, start.size - 1)
    is_peak = (v[inner - 1] < v[inner]) & (v[inner + 1] < v[inner])
    r = inner[is_peak]
    peaks = (start[r] + end[r]) // 2
    keep = np.zeros(peaks.size, dtype=bool)
    for j, p in enumerate(peaks):  # a loop over the peaks, not the lines
        hp = x[p]
        hi_l = np.flatnonzero(x[:p] > hp)
        hi_r = np.flatnonzero(x[p + 1:] > hp)
        lo = hi_l[-1] + 1 if hi_l.size else 0
        up = p + 1 + hi_r[0] if hi_r.size else n
        keep[j] = hp - max(x[lo:p + 1].min(), x[p:up].min()) >= prominence
    return peaks[keep]


def pick_peaks(
    f: np.ndarray, data: np.ndarray, n_max: int = 12, prominence_db: float = 3.0, weight: np.ndarray | None = None
):
    """Resonance peaks of a (multi-channel) FRF by peak picking.

    Peaks of the channel-summed magnitude ``sum |H|`` whose prominence exceeds
    ``prominence_db`` are kept; the loss factor of each is estimated from its
    half-power bandwidth ``eta ~ (f_hi - f_lo) / f_peak`` (NaN where a
    half-power point is not found within the neighbouring valleys).

    Parameters
    ----------
    f : ndarray, shape (n_f,)
        Frequency lines [Hz].
    data : ndarray, complex, shape (n_f, n_out, n_in) or (n_f,)
        FRF values (any kind; accelerance works best for peak picking).
    n_max : int
        Largest number of peaks returned (lowest frequencies first).
    prominence_db : float
        Minimum prominence [dB] of a peak (after 3-line smoothing of the dB curve).
    weight : ndarray, optional
        Per-line weights (e.g. from the coherence), shape of ``data``; lines
        below 0.2 times the median weight are bridged by interpolation.

    Returns
    -------
    f_peak : ndarray
        Peak frequencies [Hz], increasing.
    eta : ndarray
        Half-power loss-factor estimates [-] (NaN where undetermined).
    """
    f = np.asarray(f, dtype=float)
    mag = np.abs(np.asarray(data)).reshape(f.size, -1).sum(axis=1)
    mag = np.maximum(mag, np.finfo(float).tiny)
    if weight is not None:
        # drop low-coherence lines (noise spikes) by interpolating over them
        w = np.asarray(weight, dtype=float).reshape(f.size, -1).mean(axis=1)
        good = w >= 0.2 * np.median(w)
        if good.sum() >= 3:
            mag = np.exp(np.interp(f, f[good], np.log(mag[good])))
    db = 20 * np.log10(mag)
    db = np.convolve(np.pad(db, 1, mode="edge"), np.ones(3) / 3, mode="valid")  # 3-line smoothing
    idx = find_peaks_prominence(db, prominence_db)
    idx = np.sort(idx)[:n_max]
    if idx.size == 0:
        return np.zeros(0), np.zeros(0)
    eta = np.full(idx.size, np.nan)
    for j, i in enumerate(idx):  # loop over a handful of peaks, not frequency lines
        half = mag[i] / np.sqrt(2.0)
        left = np.flatnonzero(mag[:i] < half)
        right = np.flatnonzero(mag[i:] < half)
        if left.size and right.size:
            a, b = left[-1], i + right[0]
            # linear interpolation of the crossing points
            fa = np.interp(half, [mag[a], mag[a + 1]], [f[a], f[a + 1]])
            fb = np.interp(half, [mag[b], mag[b - 1]], [f[b], f[b - 1]])
            eta[j] = (fb - fa) / f[i]
    return f[idx], eta


def rigid_body_start(
    f_peaks: Sequence[float],
    mass: float,
    L: float,
    EI: float,
    theta_deg: float = 45.0,
    x_supports: Sequence[float] | None = None,
    R_range: tuple[float, float] = (1.0, 100.0),
) -> tuple[float, float]:
    """Start values of ``kbar`` and ``R`` from the lowest measured resonances.

    The three rigid-body frequencies
    (:func:`ematk.beam.rigid.rigid_body_frequencies`) scale with ``sqrt(k_t)`` and their
    ratios depend on ``R`` only, so ``R`` follows from the ratios of the
    lowest measured peaks and ``k_t`` from their level (least squares on
    ``ln f``).  With fewer than three peaks, the lowest peak is taken as the
    transverse translation mode and ``R`` as the geometric centre of
    ``R_range``.  Valid while the supports are soft compared with the beam
    (``kbar`` up to about 10-100); a stiffer system only gives a rough start
    for the global stage.

    Parameters
    ----------
    f_peaks : sequence of float
        Measured resonance frequencies [Hz], increasing.
    mass : float
        Beam mass [kg].
    L : float
        Beam length [m].
    EI : float
        Bending stiffness [N m^2].
    theta_deg : float
        Support inclination [deg].
    x_supports : (float, float), optional
        Support positions [m]; default ``(0, L)``.
    R_range : (float, float)
        Search range of ``R`` [-].

    Returns
    -------
    kbar, R : float
        Non-dimensional support stiffness ``k_t L^3 / EI`` [-] and stiffness ratio [-].
    """
    from ..beam.rigid import rigid_body_frequencies

    fp = np.sort(np.asarray(f_peaks, dtype=float))
    fp = fp[fp > 0][:3]
    if fp.size == 0:
        raise UpdateError("no resonance peak to derive rigid-body start values from")
    kt_unit = EI / L**3  # kbar = 1
    if fp.size < 3:
        R = float(np.sqrt(R_range[0] * R_range[1]))
        f_hat = rigid_body_frequencies(mass, L, kt_unit, R, theta_deg, x_supports)
        # the transverse translation mode: the middle one for the symmetric set-up
        kbar = (fp[0] / f_hat[1]) ** 2
        return float(kbar), R
    Rs = np.geomspace(R_range[0], R_range[1], 200)
    best = (np.inf, 1.0, 1.0)
    lf = np.log(fp)
    for R in Rs:  # 200 tiny 3x3 eigenproblems
        lh = np.log(np.maximum(rigid_body_frequencies(mass, L, kt_unit, R, theta_deg, x_supports), 1e-12))
        c = np.mean(lf - lh)
        err = float(np.sum((lf - lh - c) ** 2))
        if err < best[0]:
            best = (err, float(R), float(np.exp(2 * c)))
    return best[2], best[1]


def apply_start(
    start: str | Mapping[str, float] | None,
    builder: Any,
    f: np.ndarray,
    data: np.ndarray,
    weight: np.ndarray | None,
    params: Any,
) -> dict[str, float]:
    """Take the start values and write them into ``params`` (varied, unconstrained ones, clipped to bounds).

    Parameters
    ----------
    start : "auto", mapping or None
        ``"auto"``: ``builder.start_values(f, data, weight)`` when the builder
        has it (:meth:`ematk.update.PaperBeamBuilder.start_values`: peaks and
        rigid-body formulas); a mapping: these values; None: keep ``params``.
    builder : ModelBuilder
        Model builder of the first test FRF.
    f : ndarray, shape (n_f,)
        Band-limited lines [Hz] of the first test FRF.
    data : ndarray, complex, shape (n_f, n_out, n_in)
        Its measured values.
    weight : ndarray or None
        Its per-line weights [-].
    params : lmfit.Parameters
        Modified in place.

    Returns
    -------
    dict
        The start values taken ``{name: value}`` (before clipping).
    """
    start_vals: dict[str, float] = {}
    if start == "auto":
        if hasattr(builder, "start_values"):
            start_vals = dict(builder.start_values(f, data, weight))
    elif isinstance(start, Mapping):
        start_vals = {k: float(v) for k, v in start.items()}
    elif start is not None:
        raise UpdateError(f"start must be 'auto', a mapping or None, got {start!r}")
    for n, v in start_vals.items():
        if n in params and params[n].vary and not params[n].expr:
            params[n].value = float(np.clip(v, params[n].min, params[n].max))
    return start_vals
