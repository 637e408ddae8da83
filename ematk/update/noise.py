"""The noise floor of a measured FRF: the variance of each line's estimate.

Coherence and averages (``noise_source = "coherence"``)
--------------------------------------------------------
For the H1 estimate ``H1 = G_xy / G_xx`` from ``n_avg`` averages with noise
``n`` on the output only, ``H1 = H + sum(conj(X) N) / sum(|X|^2)``.  Given the
input spectra, the error is a complex circular Gaussian with
``E|dH|^2 = G_nn / (n_avg G_xx)``; with ``gamma^2 = |H|^2 G_xx / (|H|^2 G_xx + G_nn)``,
``G_nn / G_xx = |H|^2 (1 - gamma^2) / gamma^2``, so

* the complex value has ``E|dH|^2 = (1 - gamma^2) / (n_avg gamma^2) |H|^2``;
* its real and imaginary parts (and its radial and tangential parts) each have
  half of it, ``var(Re) = var(Im) = (1 - gamma^2) / (2 n_avg gamma^2) |H|^2``.

This is Bendat & Piersol's normalised random error of ``|H1|``,
``eps = sqrt(1 - gamma^2) / (|gamma| sqrt(2 n_avg))`` (the radial part), and
their phase error ``sigma_phi = eps`` rad (the tangential part) - the same
first-order result.  :func:`noise_floor` returns the per-component variance
``sigma^2`` of Re and of Im; a chi-square is then ``sum |r|^2 / sigma^2`` over
``2 n`` real values.  ``|H|`` and ``gamma^2`` are the measured ones:
``(1 - gamma^2) / gamma^2 |H1|^2 = (G_yy - |G_xy|^2 / G_xx) / G_xx``, the
residual output power over the input power of the same averages, which stays
smooth through antiresonances.

Where the coherence is not significantly above that of noise alone (below
the 95 % point ``1 - 0.05^(1 / (n_avg - 1))`` of the coherence estimate of an
output that is noise only; 0.35 for 8 averages), the measured value may be all
noise and the first-order formula no longer holds: its variance is at least
``|H|^2 / 2`` per component (the value's own size).

Because that plug-in variance comes from the same ``n_avg`` averages (its
residual power has ``2 (n_avg - 1)`` real degrees of freedom), ``|dH|^2 /
sigma^2`` is not chi-square but ``n_avg / (n_avg - 2)`` times an
``F(2, 2 (n_avg - 1))`` variable: with the formula's ``n_avg`` its mean is
``n_avg / (n_avg - 2)`` (1.33 for 8 averages), not 1.  :func:`noise_floor`
therefore uses ``n_eff = n_avg - 2`` in place of ``n_avg`` (at least 1), which
makes the chi-square per value 1 on average; its variance is then
``(n_avg - 1) / (n_avg - 3)`` times the chi-square's, which the band limits of
:mod:`ematk.update.adequacy` absorb through their factor 2.  Coherence of exactly 1 (noise-free
simulated data) would give zero variance: the variance is floored at
``REL_VAR_FLOOR |H|^2`` (a relative standard deviation of 1e-4 per
component); a floored line is counted in ``n_floored``.

Fallback without coherence or averages (``noise_source = "fallback"``)
-----------------------------------------------------------------------
With coherence but no averages, the variance is the larger of one
proportional to ``(1 - gamma^2) / gamma^2 |H|^2`` (the shape above, its scale
``1 / (2 n_avg)`` estimated from the data as below) and the relative level
below (conservative: noise the coherence does not see, e.g. on the input, is
not taken for model error).  Without coherence, the
noise is estimated from the data themselves, per channel, as a
*relative* level (noise proportional to ``|H|``, as with a constant
coherence): the second difference ``d_k = H_{k-1} - 2 H_k + H_{k+1}`` of
the complex FRF, divided by ``sqrt(w_{k-1} + 4 w_k + w_{k+1})`` with the
variance shape ``w_k = s_k^2``, ``s_k = max(|H_k|, running median of |H|)``
(the noise does not fall below the local level in antiresonances), removes a smooth FRF to second order
and has unit variance per component for white noise of variance ``sigma_rel^2 w``.  Its scale is
taken robustly (1.4826 x the median absolute value over the Re and Im parts,
so resonances and a few outliers do not count) - an upper estimate where the
lines are coarse against the peak widths (curvature left).  Degrees of
freedom of the estimate: ``0.37 x 2 (n_lines - 2) / 3`` (the median's
efficiency times the independent real second differences).  The variance is
``sigma_rel^2 w_k`` per component.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = ["REL_VAR_FLOOR", "NoiseFloor", "noise_floor", "averages_from_metadata", "leakage_relative",
           "leakage_variance"]

#: Smallest variance per real component, relative to ``|H|^2`` [-] (a relative standard deviation of 1e-4).
REL_VAR_FLOOR = 1e-8

_MAD_EFFICIENCY = 0.37  # asymptotic efficiency of the median absolute deviation (Gaussian)


@dataclass
class NoiseFloor:
    """Variance of each line's FRF estimate.

    Attributes
    ----------
    var : ndarray, float, shape (n_f, n_out, n_in)
        Variance of the real part and (equally) of the imaginary part of each
        value, in the FRF's units squared.
    source : str
        ``"coherence"`` (coherence and averages) or ``"fallback"`` (from the data).
    n_avg : int or None
        Number of averages used.
    n_floored : int
        Values whose variance was raised to :data:`REL_VAR_FLOOR` ``|H|^2``.
    rel_sigma : ndarray or None
        Fallback only: relative standard deviation per component, per channel (n_out, n_in) [-].
    dof : float or None
        Fallback only: effective degrees of freedom of each channel's estimate [-].
    note : str
        One line describing how the floor was obtained.
    """

    var: np.ndarray
    source: str
    n_avg: int | None = None
    n_floored: int = 0
    rel_sigma: np.ndarray | None = None
    dof: float | None = None
    note: str = ""
    extra: dict[str, Any] = field(default_factory=dict)


def averages_from_metadata(metadata) -> int | None:
    """Number of averages recorded in FRF metadata (``metadata["averages"]``), or None."""
    if not metadata or metadata.get("averages") is None:
        return None
    try:
        n = int(metadata["averages"])
    except (TypeError, ValueError):
        return None
    return n if n >= 1 else None


def noise_floor(data: np.ndarray, coherence: np.ndarray | None = None, n_avg: int | None = None) -> NoiseFloor:
    """Variance of Re and of Im of each FRF value (see the module notes).

    Parameters
    ----------
    data : ndarray, complex, shape (n_f, n_out, n_in)
        Measured FRF (any kind, SI units).
    coherence : ndarray, optional
        Ordinary coherence gamma^2 [-] with the shape of ``data``.
    n_avg : int, optional
        Number of averages of the estimate [-].

    Returns
    -------
    NoiseFloor
    """
    data = np.asarray(data, dtype=complex)
    mag2 = np.abs(data) ** 2
    floor = REL_VAR_FLOOR * mag2
    if coherence is not None and n_avg:  # the H1 variance
        g2 = np.clip(np.nan_to_num(np.asarray(coherence, dtype=float), nan=0.0), 1e-6, 1.0)
        g2 = np.broadcast_to(g2, data.shape)
        n_eff = max(int(n_avg) - 2, 1)
        var = (1.0 - g2) / (2.0 * n_eff * g2) * mag2
        # a coherence not significantly above that of noise alone (95 % point of the noise-only coherence
        # estimate, 1 - 0.05^(1 / (n_avg - 1))): the value may be all noise, its own size is its scale
        g2_noise = 1.0 - 0.05 ** (1.0 / max(int(n_avg) - 1, 1))
        insig = g2 < g2_noise
        var = np.where(insig, np.maximum(var, 0.5 * mag2), var)
        low = var < floor
        var = np.where(low, floor, var)
        note = (f"H1 variance (1 - coh^2) / (2 n_eff coh^2) |H|^2 per component, n_avg = {int(n_avg)}, "
                f"n_eff = n_avg - 2 = {n_eff}")
        if np.any(insig):
            note += (f"; {int(insig.sum())} values with coherence below the noise-only level {g2_noise:.3g} "
                     "at least |H|^2 / 2")
        if np.any(low):
            note += f"; {int(low.sum())} values floored at {REL_VAR_FLOOR:g} |H|^2"
        return NoiseFloor(var, "coherence", int(n_avg), int(low.sum()), note=note, extra={"n_eff": n_eff})
    shaped = coherence is not None
    if shaped:  # coherence without averages: the coherence gives the shape, the data the scale (1 / (2 n_avg))
        g2 = np.broadcast_to(np.clip(np.nan_to_num(np.asarray(coherence, dtype=float), nan=0.0), 1e-6, 1.0),
                             data.shape)
        var_c, rel_c, dof = _scaled(data, np.maximum((1.0 - g2) / g2 * mag2, floor), floor)
        var_r, rel, _ = _scaled(data, _local_scale(np.abs(data)) ** 2, floor)
        var = np.maximum(var_c, var_r)
        n_est = 1.0 / (2.0 * np.median(rel_c) ** 2)
        note = ("coherence without averages: the larger of a variance of shape (1 - coh^2) / coh^2 |H|^2 "
                f"(n_avg ~ {n_est:.3g}) and a relative level, both scaled from second differences of the complex "
                f"FRF (robust MAD, ~{dof:.0f} dof per channel)")
    else:
        var, rel, dof = _scaled(data, _local_scale(np.abs(data)) ** 2, floor)
        note = ("no coherence/averages: relative noise per channel from second differences of the complex FRF "
                f"(robust MAD scale, ~{dof:.0f} dof per channel)")
    return NoiseFloor(var, "fallback", None, int(np.sum(var <= floor)), rel_sigma=rel, dof=float(dof), note=note,
                      extra={"coherence_shaped": bool(shaped)})


def _scaled(data: np.ndarray, w: np.ndarray, floor: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """Variance ``sigma^2 w`` with the per-channel scale ``sigma`` from second differences (robust)."""
    n_f = data.shape[0]
    if n_f < 5:
        rel = np.full(data.shape[1:], 0.01)
        dof = 0.0
    else:
        d2 = data[:-2] - 2.0 * data[1:-1] + data[2:]
        with np.errstate(divide="ignore", invalid="ignore"):
            q = d2 / np.sqrt(w[:-2] + 4.0 * w[1:-1] + w[2:])
        q = np.where(np.isfinite(q), q, np.nan)
        parts = np.concatenate([q.real, q.imag], axis=0)
        rel = 1.4826 * np.nanmedian(np.abs(parts), axis=0)
        rel = np.where(np.isfinite(rel) & (rel > 0), rel, 0.01)
        dof = _MAD_EFFICIENCY * 2.0 * (n_f - 2) / 3.0
    return np.maximum(rel[None] ** 2 * w, floor), rel, float(dof)


def _local_scale(mag: np.ndarray) -> np.ndarray:
    """``max(|H|, running median of |H|)`` over about 1/50 of the lines (at least 5) along axis 0.

    The fallback's noise is relative to this level: proportional to ``|H|`` at
    resonances, not falling below the local level in antiresonances (where an
    output noise floor dominates).
    """
    n_f = mag.shape[0]
    k = max(2, n_f // 100)
    pad = np.pad(mag, [(k, k)] + [(0, 0)] * (mag.ndim - 1), mode="edge")
    win = np.lib.stride_tricks.sliding_window_view(pad, 2 * k + 1, axis=0)
    return np.maximum(mag, np.median(win, axis=-1))


def leakage_relative(f: np.ndarray, window_tau: float | None, data: np.ndarray | None = None):
    """Relative bias [-] of a windowed FRF estimate from the finite record: ``exp(-T / tau)``, ``T = 1 / df``.

    The exponential window ``exp(-t / tau)`` makes the response decay at least
    at the rate ``1 / tau``; the record of length ``T`` (the line spacing of the
    FRF is ``df = 1 / T``) cuts the windowed response where its envelope is at
    most ``exp(-T / tau)`` of its start.  The spectrum of the cut-off tail of a
    decaying mode is, relative to the mode's full spectrum, at most that factor
    (exactly that at the resonance of a mode whose own damping is negligible
    against the window's): a bias of the H1 estimate that no coherence sees
    (it is the same in every average) and that the model, which windows
    ``H(omega - i / tau)`` over an infinite record, does not have.  It matters
    at lightly damped resonances, where the random error is smallest.

    Parameters
    ----------
    f : ndarray
        Frequency lines [Hz] (equally spaced; the median spacing is used).
    window_tau : float or None
        Exponential window time constant [s]; None: no window, no such floor (0).

    data : ndarray, complex, (n_f, ...), optional
        The measured FRF at ``f``: the decay rate of each line is then that of
        its nearest resonance (in log f), ``sigma = max(1 / tau, pi eta_p f_p)``
        from the peak's half-power loss factor ``eta_p``
        (:func:`ematk.update.pick_peaks`, which contains the window's
        ``2 / (omega tau)``; a half-power band narrower than 3 lines counts as
        unresolved, ``sigma = 1 / tau``), and the factor is ``exp(-sigma T)`` per
        line: a well-damped mode has decayed long before the record ends.

    Returns
    -------
    float or ndarray
        ``exp(-1 / (df tau))`` [-] (0 without a window or with fewer than 2
        lines), or per line ``(n_f,)`` with ``data``.
    """
    f = np.asarray(f, dtype=float)
    if window_tau is None or f.size < 2:
        return 0.0
    df = float(np.median(np.diff(f)))
    if not (np.isfinite(df) and df > 0):
        return 0.0
    T = 1.0 / df
    if data is None:
        return float(np.exp(-T / float(window_tau)))
    from .start import pick_peaks

    sigma = np.full(f.size, 1.0 / float(window_tau))
    pos = f > 0
    fp, eta = pick_peaks(f[pos], np.asarray(data)[pos], n_max=60)
    if fp.size:
        # a half-power band within 3 lines is not resolved (it cannot look narrower than ~2 lines):
        # such a peak decays at least at 1 / tau, no faster is known
        resolved = np.isfinite(eta) & (eta > 0) & (eta * fp >= 3.0 * df)
        s_p = np.where(resolved, np.pi * np.where(resolved, eta, 0.0) * fp, 0.0)
        s_p = np.maximum(s_p, 1.0 / float(window_tau))
        lf = np.log(np.where(pos, f, fp[0]))
        near = np.argmin(np.abs(lf[:, None] - np.log(fp)[None, :]), axis=1)
        sigma = s_p[near]
    return np.exp(-sigma * T)


def leakage_variance(data: np.ndarray, eps: float) -> np.ndarray:
    """Variance per Re/Im component of a complex bias of magnitude ``eps |H|``: ``eps^2 |H|^2 / 2``.

    Parameters
    ----------
    data : ndarray, complex
        Measured FRF values.
    eps : float
        Relative bias [-] (:func:`leakage_relative`).
    """
    data = np.asarray(data)
    e = np.asarray(eps, dtype=float)
    if e.ndim:
        e = e.reshape((-1,) + (1,) * (data.ndim - 1))
    return 0.5 * e**2 * np.abs(data) ** 2
