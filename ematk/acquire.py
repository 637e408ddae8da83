"""Averaged FRFs from raw impact-hammer and accelerometer records.

The functions here turn time records of a roving-accelerometer (or roving
hammer) impact test into the averaged FRFs, ordinary coherence and per-impact
quality verdicts that a modal engineer trusts:

* trigger / pulse detection on the force channel (:func:`detect_trigger`,
  :func:`pulse_extent`);
* a force window (rectangular with half-cosine tapers around the pulse,
  :func:`force_window`) and an exponential window (:func:`exponential_window`)
  applied to *both* channels, with the damping correction it needs
  (:func:`correct_exponential_window`, :func:`exponential_window_added_eta`);
* the H1, H2 and Hv estimators and the ordinary coherence from spectra of all
  impacts at once (:func:`cross_spectra`, :func:`estimate_h`);
* quality gates per impact (:func:`check_impacts`): double hits, overload /
  clipping, too little force spectrum in the band (hammer-tip roll-off) and
  response not decayed by the end of the record;
* the accelerometer mass-loading correction (:func:`correct_mass_loading`);
* :func:`estimate_frf`, which chains all of the above and returns an
  :class:`AcquisitionResult` holding an :class:`ematk.FRF`.

Conventions
-----------
Time dependence ``e^{+i omega t}``.  Spectra are ``numpy.fft.rfft`` of the
sampled records; the FRF is the ratio ``X / F`` of response and force spectra
(any common scaling cancels).  Cross spectra are ``G_fx = mean(conj(F) X)``.

Exponential window and damping
------------------------------
A free decay ``x(t) = sum_r c_r exp(i p_r t)`` (pole ``p_r`` in the upper half
plane, ``p_r = omega_r sqrt(1 + i eta_r)`` so that ``p_r^2 = lambda_r^2 =
omega_r^2 (1 + i eta_r)``) multiplied by ``w(t) = exp(-(t - t0) / tau)`` becomes
``sum_r c_r' exp(i (p_r + i / tau) t)``: every pole moves up by ``1 / tau``.
Because ``exp(-(t - t0)/tau) = exp(-(t - s)/tau) exp(-(s - t0)/tau)``, windowing
force *and* response with the same exponential gives exactly the FRF of the
windowed impulse response ``h(t) exp(-t / tau)`` (the constant
``exp(t0 / tau)`` cancels).  For a lightly damped mode ``Im p_r = omega_r
eta_r / 2 = zeta_r omega_r``, so the window adds

* a viscous damping ratio ``zeta_added = 1 / (omega_r tau)``, and
* a hysteretic loss factor ``eta_added = 2 / (omega_r tau)``.

:func:`correct_exponential_window` removes the shift exactly
(``p_r = p_r' - i / tau``), not only to first order.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .errors import DataError
from .frf import FRF

__all__ = [
    "ESTIMATORS",
    "GateSettings",
    "ImpactCheck",
    "AcquisitionResult",
    "as_records",
    "detect_trigger",
    "pulse_extent",
    "force_window",
    "exponential_window",
    "exponential_window_added_eta",
    "correct_exponential_window",
    "cross_spectra",
    "estimate_h",
    "check_impacts",
    "correct_mass_loading",
    "estimate_frf",
]

#: Names of the FRF estimators.
ESTIMATORS: tuple[str, ...] = ("H1", "H2", "Hv")


# --------------------------------------------------------------------------- shapes
def as_records(force: Any, response: Any) -> tuple[np.ndarray, np.ndarray]:
    """Bring force and response records to the shapes used internally.

    Parameters
    ----------
    force : array_like, shape (n_samples,) or (n_impacts, n_samples)
        Force records [N].
    response : array_like, shape (n_samples,), (n_impacts, n_samples) or (n_impacts, n_channels, n_samples)
        Response records (e.g. acceleration [m/s^2]).

    Returns
    -------
    force : ndarray, shape (n_impacts, n_samples)
    response : ndarray, shape (n_impacts, n_channels, n_samples)

    Raises
    ------
    DataError
        If the shapes do not agree or the data are not finite.
    """
    f = np.asarray(force, dtype=float)
    x = np.asarray(response, dtype=float)
    if f.ndim == 1:
        f = f[None, :]
    if f.ndim != 2:
        raise DataError(f"force records must have shape (n_impacts, n_samples), got {f.shape}")
    if x.ndim == 1:
        x = x[None, None, :]
    elif x.ndim == 2:
        x = x[:, None, :]
    if x.ndim != 3:
        raise DataError(
            f"response records must have shape (n_impacts, n_channels, n_samples), got {x.shape}"
        )
    if x.shape[0] != f.shape[0] or x.shape[2] != f.shape[1]:
        raise DataError(
            f"force records {f.shape} and response records {x.shape} disagree in impacts or samples"
        )
    if f.shape[1] < 8:
        raise DataError(f"records have only {f.shape[1]} samples")
    if not (np.all(np.isfinite(f)) and np.all(np.isfinite(x))):
        raise DataError("time records contain NaN or Inf")
    return f, x


# --------------------------------------------------------------------------- trigger
def detect_trigger(force: np.ndarray, level: float = 0.05) -> np.ndarray:
    """Index of the first sample whose magnitude reaches ``level`` times the peak.

    Parameters
    ----------
    force : ndarray, shape (n_impacts, n_samples)
        Force records [N].
    level : float
        Trigger level as a fraction of each impact's peak ``max|f|`` [-].

    Returns
    -------
    ndarray of int, shape (n_impacts,)
        Trigger sample of each impact.
    """
    a = np.abs(np.atleast_2d(force))
    thr = level * a.max(axis=1, keepdims=True)
    return np.argmax(a >= thr, axis=1)


def pulse_extent(force: np.ndarray, level: float = 0.05) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Main force pulse of each impact: start, peak and end samples.

    The pulse is the contiguous run of samples around the largest ``|f|``
    whose magnitude is at least ``level`` times that peak.

    Parameters
    ----------
    force : ndarray, shape (n_impacts, n_samples)
        Force records [N].
    level : float
        Fraction of the peak that delimits the pulse [-].

    Returns
    -------
    start, peak, end : ndarray of int, shape (n_impacts,)
        First sample of the pulse, sample of the peak, and one past the last
        sample of the pulse.
    """
    a = np.abs(np.atleast_2d(force))
    n = a.shape[1]
    peak = np.argmax(a, axis=1)
    thr = level * a[np.arange(a.shape[0]), peak]
    below = a < thr[:, None]
    idx = np.arange(n)[None, :]
    after = below & (idx > peak[:, None])
    end = np.where(after.any(axis=1), np.argmax(after, axis=1), n)
    before = below & (idx < peak[:, None])
    last_before = n - 1 - np.argmax(before[:, ::-1], axis=1)
    start = np.where(before.any(axis=1), last_before + 1, 0)
    return start, peak, end


# --------------------------------------------------------------------------- windows
def force_window(
    n_samples: int,
    start: np.ndarray | int,
    stop: np.ndarray | int,
    taper: int = 0,
) -> np.ndarray:
    """Rectangular force window with half-cosine tapers outside ``[start, stop)``.

    Parameters
    ----------
    n_samples : int
        Record length [samples].
    start, stop : int or ndarray of int, shape (n_impacts,)
        First sample with weight 1 and one past the last sample with weight 1.
    taper : int
        Length of each half-cosine taper [samples]; 0 gives a rectangular window.

    Returns
    -------
    ndarray, shape (n_impacts, n_samples)
        Window values in 0..1.
    """
    start = np.atleast_1d(np.asarray(start, dtype=float))
    stop = np.atleast_1d(np.asarray(stop, dtype=float))
    idx = np.arange(n_samples, dtype=float)[None, :]
    inside = (idx >= start[:, None]) & (idx < stop[:, None])
    w = inside.astype(float)
    if taper > 0:
        # distance (in samples) outside the flat part
        d_lo = start[:, None] - idx
        d_hi = idx - (stop[:, None] - 1.0)
        d = np.maximum(d_lo, d_hi)
        ramp = (d > 0) & (d <= taper)
        w = np.where(ramp, 0.5 * (1.0 + np.cos(np.pi * d / (taper + 1.0))), w)
    return w


def exponential_window(n_samples: int, fs: float, tau: float, t0: np.ndarray | float = 0.0) -> np.ndarray:
    """Exponential window ``w(t) = exp(-(t - t0) / tau)``.

    The window is not clipped to 1 before ``t0``: applied to force and
    response alike it then shifts every pole by exactly ``i / tau`` (see the
    module notes).  In a record with a short pre-trigger the values before
    ``t0`` exceed 1 only slightly (``exp(t_pre / tau)``).

    Parameters
    ----------
    n_samples : int
        Record length [samples].
    fs : float
        Sample rate [Hz].
    tau : float
        Time constant [s], > 0.
    t0 : float or ndarray, shape (n_impacts,)
        Start time of the decay [s] (usually the trigger time).

    Returns
    -------
    ndarray, shape (n_t0, n_samples)
    """
    if not tau > 0:
        raise DataError(f"exponential window time constant must be > 0 s, got {tau!r}")
    t = np.arange(n_samples) / float(fs)
    t0 = np.atleast_1d(np.asarray(t0, dtype=float))
    return np.exp(-(t[None, :] - t0[:, None]) / tau)


def exponential_window_added_eta(f_hz: Any, tau: float) -> np.ndarray:
    """First-order loss factor added by an exponential window, ``2 / (omega tau)``.

    Parameters
    ----------
    f_hz : array_like
        Natural frequency [Hz].
    tau : float
        Window time constant [s].

    Returns
    -------
    ndarray
        Added hysteretic loss factor [-] (the added viscous ratio is half of it).
    """
    return 2.0 / (2.0 * np.pi * np.asarray(f_hz, dtype=float) * tau)


def correct_exponential_window(f_hz: Any, eta: Any, tau: float | None) -> tuple[np.ndarray, np.ndarray]:
    """Remove the decay added by an exponential window from modal parameters.

    The apparent eigenvalue ``lambda'^2 = omega'^2 (1 + i eta')`` identified
    from windowed FRFs has the pole ``p' = sqrt(lambda'^2)`` (Im > 0); the
    true pole is ``p = p' - i / tau`` and ``lambda^2 = p^2``.  To first order
    this is ``eta = eta' - 2 / (omega tau)`` with ``omega`` unchanged.

    Parameters
    ----------
    f_hz : array_like
        Apparent natural frequency ``omega' / 2 pi`` [Hz].
    eta : array_like
        Apparent loss factor ``Im(lambda'^2) / Re(lambda'^2)`` [-].
    tau : float or None
        Exponential window time constant [s]; None returns the input unchanged.

    Returns
    -------
    f_hz, eta : ndarray
        Corrected natural frequency [Hz] and loss factor [-].  A negative
        corrected loss factor means the window was shorter than the decay
        it is meant to correct could resolve; it is returned as computed.
    """
    f_hz = np.asarray(f_hz, dtype=float)
    eta = np.asarray(eta, dtype=float)
    if tau is None:
        return f_hz.copy(), eta.copy()
    if not tau > 0:
        raise DataError(f"exponential window time constant must be > 0 s, got {tau!r}")
    w = 2.0 * np.pi * f_hz
    lam2 = w**2 * (1.0 + 1j * eta)
    p = np.sqrt(lam2)
    p = np.where(p.imag < 0, -p, p)
    p_true = p - 1j / tau
    lam2_true = p_true**2
    w_true = np.sqrt(lam2_true.real)
    return w_true / (2.0 * np.pi), lam2_true.imag / lam2_true.real


# --------------------------------------------------------------------------- spectra
def cross_spectra(
    force_spectra: np.ndarray, response_spectra: np.ndarray, use: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Averaged auto and cross spectra over impacts.

    Parameters
    ----------
    force_spectra : ndarray, shape (n_impacts, n_f)
        Force spectra (rfft of the windowed force records).
    response_spectra : ndarray, shape (n_impacts, n_channels, n_f)
        Response spectra.
    use : ndarray of bool, shape (n_impacts,), optional
        Impacts to average (default all).

    Returns
    -------
    gff : ndarray, shape (n_f,)
        ``mean |F|^2``.
    gxx : ndarray, shape (n_channels, n_f)
        ``mean |X|^2``.
    gfx : ndarray, shape (n_channels, n_f)
        ``mean conj(F) X``.
    """
    F = force_spectra
    X = response_spectra
    if use is not None:
        F = F[use]
        X = X[use]
    if F.shape[0] == 0:
        raise DataError("no impact left to average")
    gff = np.mean(np.abs(F) ** 2, axis=0)
    gxx = np.mean(np.abs(X) ** 2, axis=0)
    gfx = np.mean(np.conj(F)[:, None, :] * X, axis=0)
    return gff, gxx, gfx


def estimate_h(
    gff: np.ndarray, gxx: np.ndarray, gfx: np.ndarray, estimator: str = "H1"
) -> tuple[np.ndarray, np.ndarray]:
    """FRF estimate and ordinary coherence from averaged spectra.

    * ``H1 = G_fx / G_ff`` (unbiased by response noise),
    * ``H2 = G_xx / G_xf`` with ``G_xf = conj(G_fx)`` (unbiased by force noise),
    * ``Hv``: total least squares per line and channel, the eigenvector of
      the smallest eigenvalue ``mu`` of ``[[G_ff, G_fx], [G_xf, G_xx]]``,
      which gives ``Hv = G_fx / (G_ff - mu)``; it assumes equal noise power
      on both channels in the units of the records and lies between H1 and H2.

    Parameters
    ----------
    gff : ndarray, shape (n_f,)
    gxx, gfx : ndarray, shape (n_channels, n_f)
        Outputs of :func:`cross_spectra`.
    estimator : {"H1", "H2", "Hv"}

    Returns
    -------
    h : ndarray, shape (n_channels, n_f), complex
        FRF estimate [response unit / force unit].
    coherence : ndarray, shape (n_channels, n_f)
        ``|G_fx|^2 / (G_ff G_xx)`` [-] (NaN where a spectrum is exactly zero).
    """
    est = _check_estimator(estimator)
    gff = np.asarray(gff, dtype=float)[None, :]
    with np.errstate(divide="ignore", invalid="ignore"):
        coh = np.abs(gfx) ** 2 / (gff * gxx)
        if est == "H1":
            h = gfx / gff
        elif est == "H2":
            h = gxx / np.conj(gfx)
        else:
            half = 0.5 * (gff - gxx)
            mu = 0.5 * (gff + gxx) - np.sqrt(half**2 + np.abs(gfx) ** 2)
            h = gfx / (gff - mu)
    return h, np.clip(coh, 0.0, 1.0)


def _check_estimator(estimator: str) -> str:
    for e in ESTIMATORS:
        if str(estimator).lower() == e.lower():
            return e
    raise DataError(f"estimator must be one of {ESTIMATORS}, got {estimator!r}")


# --------------------------------------------------------------------------- gates
@dataclass(frozen=True)
class GateSettings:
    """Thresholds of the per-impact quality gates.

    Parameters
    ----------
    trigger_level : float
        Fraction of the peak force that delimits the main pulse [-].
    double_hit_level : float
        A second force pulse whose magnitude exceeds this fraction of the
        main peak is a double hit [-]: either outside the main pulse, or
        inside it as a second local maximum separated from the first by a
        valley below half the smaller of the two.
    double_hit_guard : float
        Time after the end (and before the start) of the main pulse that is
        not searched for a second pulse [s] (filter ringing).
    full_scale_force, full_scale_response : float or None
        Input range of the force channel [N] and of the response channels
        [response unit]; samples with ``|x| >= clip_fraction * full_scale``
        count as overloaded.  None: rely on the flat-top test only.
    clip_fraction : float
        Fraction of full scale regarded as overload [-].
    flat_top_samples : int
        At least this many samples equal (within ``flat_top_tol``) to the
        channel's extreme magnitude mean the signal was clipped [-].  A
        clean record with continuous-valued noise has a single extreme
        sample; with coarsely quantised data raise this number.
    flat_top_tol : float
        Relative tolerance of the flat-top test [-].
    rolloff_db : float
        Largest acceptable drop of the force auto spectrum within the gate
        band, ``10 log10(max / min)`` [dB].
    rolloff_smoothing : float
        The force auto spectrum is smoothed by a moving average over this
        fraction of the band's lines before the roll-off test, so that the
        random scatter of a single noisy spectrum is not taken for roll-off [-].
    band : tuple of float or None
        Band ``(f_min, f_max)`` [Hz] of the roll-off test; None uses the FRF
        band (lines above 0 Hz).
    decay_db : float
        Largest acceptable level of the (windowed) response in the last
        ``tail_fraction`` of the record, RMS relative to the peak [dB].  A
        tail within ``noise_factor`` of the noise floor (pre-trigger RMS,
        times the window there) passes: it holds no undecayed response.
    noise_factor : float
        Tail RMS up to this multiple of the noise floor counts as noise [-].
    tail_fraction : float
        Fraction of the record used by the decay test [-].
    """

    trigger_level: float = 0.05
    double_hit_level: float = 0.10
    double_hit_guard: float = 0.5e-3
    full_scale_force: float | None = None
    full_scale_response: float | None = None
    clip_fraction: float = 0.999
    flat_top_samples: int = 2
    flat_top_tol: float = 1e-9
    rolloff_db: float = 20.0
    rolloff_smoothing: float = 0.02
    band: tuple[float, float] | None = None
    decay_db: float = -40.0
    tail_fraction: float = 0.05
    noise_factor: float = 2.0

    def to_dict(self) -> dict:
        """Plain dict of the settings."""
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in self.__dict__.items()}

    @classmethod
    def from_dict(cls, d: dict) -> "GateSettings":
        """Inverse of :meth:`to_dict`."""
        d = dict(d)
        if d.get("band") is not None:
            d["band"] = tuple(float(v) for v in d["band"])
        return cls(**d)


@dataclass(frozen=True)
class ImpactCheck:
    """Verdict of the quality gates on one impact.

    Parameters
    ----------
    index : int
        Impact index in the input records [-].
    accepted : bool
        True when no gate failed.
    reasons : tuple of str
        One human-readable reason per failed gate (empty when accepted).
    codes : tuple of str
        Machine-readable gate names of the failures: ``"double_hit"``,
        ``"overload"``, ``"force_rolloff"``, ``"not_decayed"``, ``"no_trigger"``.
    trigger_s : float
        Trigger time [s].
    peak_force : float
        Peak force magnitude [N].
    pulse_s : float
        Duration of the main pulse above the trigger level [s].
    rolloff_db : float
        Force-spectrum drop in the gate band [dB].
    tail_db : float
        Worst response tail level relative to the peak [dB].
    """

    index: int
    accepted: bool
    reasons: tuple[str, ...]
    codes: tuple[str, ...]
    trigger_s: float
    peak_force: float
    pulse_s: float
    rolloff_db: float
    tail_db: float

    def to_dict(self) -> dict:
        """Plain dict (lists instead of tuples)."""
        d = dict(self.__dict__)
        d["reasons"] = list(self.reasons)
        d["codes"] = list(self.codes)
        return d

    @classmethod
    def from_dict(cls, d: dict) -> "ImpactCheck":
        """Inverse of :meth:`to_dict`."""
        d = dict(d)
        d["reasons"] = tuple(str(v) for v in d["reasons"])
        d["codes"] = tuple(str(v) for v in d["codes"])
        d["index"] = int(d["index"])
        d["accepted"] = bool(d["accepted"])
        return cls(**d)


def _clipped(x: np.ndarray, full_scale: float | None, settings: GateSettings) -> tuple[np.ndarray, np.ndarray]:
    """Per-record overload test; x has shape (..., n_samples). Returns (flag, count)."""
    a = np.abs(x)
    if full_scale is not None:
        n_fs = np.sum(a >= settings.clip_fraction * float(full_scale), axis=-1)
        fs_flag = n_fs >= 1
    else:
        n_fs = np.zeros(a.shape[:-1], dtype=int)
        fs_flag = np.zeros(a.shape[:-1], dtype=bool)
    top = a.max(axis=-1, keepdims=True)
    n_flat = np.sum(a >= top * (1.0 - settings.flat_top_tol), axis=-1)
    flat_flag = (n_flat >= settings.flat_top_samples) & (top[..., 0] > 0)
    return fs_flag | flat_flag, np.maximum(n_fs, np.where(flat_flag, n_flat, 0))


def _smooth_lines(p: np.ndarray, fraction: float) -> np.ndarray:
    """Moving average along the last axis over ``fraction`` of its length (>= 1 line)."""
    n = p.shape[-1]
    k = max(1, int(round(fraction * n)))
    if k == 1:
        return p
    c = np.cumsum(np.concatenate([np.zeros(p.shape[:-1] + (1,)), p], axis=-1), axis=-1)
    lo = np.clip(np.arange(n) - k // 2, 0, n)
    hi = np.clip(lo + k, 0, n)
    lo = hi - k
    lo = np.clip(lo, 0, n)
    return (c[..., hi] - c[..., lo]) / (hi - lo)


def check_impacts(
    force: np.ndarray,
    response_windowed: np.ndarray,
    force_spectra: np.ndarray,
    f: np.ndarray,
    fs: float,
    settings: GateSettings,
    band: tuple[float, float],
    response: np.ndarray | None = None,
    exp_window: np.ndarray | None = None,
) -> list[ImpactCheck]:
    """Run the quality gates on every impact.

    Parameters
    ----------
    force : ndarray, shape (n_impacts, n_samples)
        Raw force records [N] (double-hit and overload tests).
    response_windowed : ndarray, shape (n_impacts, n_channels, n_samples)
        Response after the exponential window, if any (decay test).
    force_spectra : ndarray, shape (n_impacts, n_f)
        Spectra of the windowed force (roll-off test).
    f : ndarray, shape (n_f,)
        Frequency lines [Hz].
    fs : float
        Sample rate [Hz].
    settings : GateSettings
        Thresholds.
    band : tuple of float
        Roll-off band ``(f_min, f_max)`` [Hz].
    response : ndarray, optional
        Raw response records (overload test, noise floor); defaults to
        ``response_windowed``.
    exp_window : ndarray, shape (n_impacts, n_samples), optional
        Exponential window applied to ``response_windowed`` (scales the
        pre-trigger noise floor to the tail).

    Returns
    -------
    list of ImpactCheck
    """
    n_imp, n = force.shape
    raw_resp = response_windowed if response is None else response
    start, peak, end = pulse_extent(force, settings.trigger_level)
    a = np.abs(force)
    pk = a[np.arange(n_imp), peak]
    guard = int(round(settings.double_hit_guard * fs))
    idx = np.arange(n)[None, :]
    outside = (idx >= (end + guard)[:, None]) | (idx < (start - guard)[:, None])
    second = np.where(outside, a, 0.0)
    second_idx = np.argmax(second, axis=1)
    second_val = second[np.arange(n_imp), second_idx]
    with np.errstate(divide="ignore", invalid="ignore"):
        second_rel = np.where(pk > 0, second_val / pk, 0.0)
    # a second hit so close that the force never drops below the trigger level in between:
    # two significant local maxima inside the pulse separated by a valley below half the smaller
    for i in range(n_imp):
        lo_i, hi_i = int(start[i]), int(end[i])
        seg = a[i, lo_i:hi_i]
        if seg.size < 3 or pk[i] <= 0:
            continue
        is_max = np.flatnonzero((seg[1:-1] >= seg[:-2]) & (seg[1:-1] > seg[2:])) + 1
        is_max = is_max[seg[is_max] > settings.double_hit_level * pk[i]]
        for k0, k1 in zip(is_max[:-1], is_max[1:]):
            if seg[k0:k1].min() < 0.5 * min(seg[k0], seg[k1]):
                other = k1 if seg[k1] < seg[k0] else k0
                rel = seg[other] / pk[i]
                if rel > second_rel[i]:
                    second_rel[i] = rel
                    second_idx[i] = lo_i + other
    double = second_rel > settings.double_hit_level

    clip_f, n_clip_f = _clipped(force, settings.full_scale_force, settings)
    clip_x, n_clip_x = _clipped(raw_resp, settings.full_scale_response, settings)
    clip_x_any = clip_x.any(axis=1)

    lo, hi = band
    sel = (f >= lo) & (f <= hi) & (f > 0)
    if not np.any(sel):
        raise DataError(f"force roll-off band {lo:g}..{hi:g} Hz holds no frequency line")
    pff = _smooth_lines(np.abs(force_spectra[:, sel]) ** 2, settings.rolloff_smoothing)
    with np.errstate(divide="ignore"):
        drop = 10.0 * np.log10(pff.max(axis=1) / np.maximum(pff.min(axis=1), 1e-300))
    rolloff = drop > settings.rolloff_db

    n_tail = max(1, int(round(settings.tail_fraction * n)))
    tail = np.sqrt(np.mean(response_windowed[..., -n_tail:] ** 2, axis=-1))
    top = np.abs(response_windowed).max(axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        tail_db = 20.0 * np.log10(np.where(top > 0, tail / top, 1.0))
    # noise floor from the pre-trigger part (before the pulse and its flanks) of the raw
    # response, scaled by the RMS of the exponential window over the tail: a tail that is
    # only noise is decayed, whatever its level relative to the peak
    margin = np.maximum(end - start, int(round(0.5e-3 * fs)) + 1)
    pre_end = start - margin
    pre_mask = idx < pre_end[:, None]
    n_pre = pre_mask.sum(axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        pre_rms = np.sqrt(np.sum(np.where(pre_mask[:, None, :], raw_resp**2, 0.0), axis=-1)
                          / np.maximum(n_pre, 1)[:, None])
    if exp_window is not None:
        w_tail = np.sqrt(np.mean(exp_window[:, -n_tail:] ** 2, axis=-1))
    else:
        w_tail = np.ones(n_imp)
    noise_tail = np.where((n_pre >= 16)[:, None], pre_rms * w_tail[:, None], 0.0)
    above_noise = tail > settings.noise_factor * noise_tail
    undecayed = (tail_db > settings.decay_db) & above_noise
    worst_tail = tail_db.max(axis=1)
    not_decayed = undecayed.any(axis=1)
    no_force = pk <= 0

    checks = []
    for i in range(n_imp):
        reasons: list[str] = []
        codes: list[str] = []
        if no_force[i]:
            codes.append("no_trigger")
            reasons.append("no force pulse in the record")
        if double[i]:
            dt = (second_idx[i] - peak[i]) / fs * 1e3
            codes.append("double_hit")
            reasons.append(
                f"double hit: second force pulse of {100 * second_rel[i]:.0f} % of the peak "
                f"at {dt:+.1f} ms from the main pulse (limit {100 * settings.double_hit_level:.0f} %)"
            )
        if clip_f[i] or clip_x_any[i]:
            chans = [str(c) for c in np.flatnonzero(clip_x[i])]
            where = []
            if clip_f[i]:
                where.append(f"force ({n_clip_f[i]} samples)")
            if chans:
                where.append("response channel " + ", ".join(chans))
            codes.append("overload")
            reasons.append("overload / clipping at full scale or flat top: " + "; ".join(where))
        if rolloff[i]:
            codes.append("force_rolloff")
            reasons.append(
                f"force spectrum drops {drop[i]:.1f} dB within {lo:g}..{hi:g} Hz "
                f"(limit {settings.rolloff_db:g} dB): hammer tip too soft for the band"
            )
        if not_decayed[i]:
            codes.append("not_decayed")
            reasons.append(
                f"response not decayed: last {100 * settings.tail_fraction:g} % of the record at "
                f"{worst_tail[i]:.1f} dB of the peak (limit {settings.decay_db:g} dB); "
                "use a longer record or an exponential window"
            )
        checks.append(
            ImpactCheck(
                index=i,
                accepted=not codes,
                reasons=tuple(reasons),
                codes=tuple(codes),
                trigger_s=float(start[i] / fs),
                peak_force=float(pk[i]),
                pulse_s=float((end[i] - start[i]) / fs),
                rolloff_db=float(drop[i]),
                tail_db=float(worst_tail[i]),
            )
        )
    return checks


# --------------------------------------------------------------------------- mass loading
def correct_mass_loading(accelerance: Any, mass: Any, point_accelerance: Any = None) -> np.ndarray:
    """Remove the inertia of a (roving) accelerometer from measured accelerances.

    With an accelerometer of mass ``m_a`` at response point j the structure
    feels ``F_k - m_a a_j``, so ``A_meas,jk = A_jk / (1 + m_a A_jj)``.  The
    correction is ``A_jk = A_meas,jk (1 + m_a A_jj)``; for a driving point
    (j = k, ``A_jj = A_jk``) it reduces to ``A = A_meas / (1 - m_a A_meas)``.

    Assumptions: the accelerometer is a rigid point mass acting only in its
    measurement direction (no rotary inertia, no cross-axis mass), the FRF is
    an accelerance [m/s^2/N] in SI units, and the force is measured between
    hammer and structure (the hammer mass plays no role).

    Parameters
    ----------
    accelerance : array_like, shape (n_f, ...)
        Measured accelerance [m/s^2/N].
    mass : float or array_like broadcastable to ``accelerance``
        Accelerometer mass [kg] (e.g. one value per response channel).
    point_accelerance : array_like, optional
        Measured driving-point accelerance ``A_meas,jj`` at the accelerometer
        position [m/s^2/N]; None means ``accelerance`` *is* a driving point.

    Returns
    -------
    ndarray
        Accelerance of the bare structure [m/s^2/N].
    """
    a = np.asarray(accelerance, dtype=complex)
    m = np.asarray(mass, dtype=float)
    if np.any(m < 0):
        raise DataError("accelerometer mass must be >= 0 kg")
    if point_accelerance is None:
        return a / (1.0 - m * a)
    ajj_meas = np.asarray(point_accelerance, dtype=complex)
    ajj = ajj_meas / (1.0 - m * ajj_meas)
    return a * (1.0 + m * ajj)


# --------------------------------------------------------------------------- result
@dataclass(frozen=True)
class AcquisitionResult:
    """Averaged FRFs and the verdicts behind them.

    Parameters
    ----------
    frf : FRF
        FRF of the chosen estimator with ordinary coherence, shape
        ``(n_f, n_channels, 1)``; its metadata hold averages, estimator,
        windows and the rejected impacts with their reasons.
    h1, h2, hv : ndarray, shape (n_f, n_channels, 1)
        All three estimates on the same lines (same units as ``frf.data``).
    checks : tuple of ImpactCheck
        Quality verdict of every impact.
    gff : ndarray, shape (n_f,)
        Averaged force auto spectrum of the accepted impacts [N^2] (rfft scaling).
    gxx : ndarray, shape (n_f, n_channels)
        Averaged response auto spectra.
    tau : float or None
        Exponential window time constant [s] (None: no exponential window).
    """

    frf: FRF
    h1: np.ndarray
    h2: np.ndarray
    hv: np.ndarray
    checks: tuple[ImpactCheck, ...]
    gff: np.ndarray
    gxx: np.ndarray
    tau: float | None = None
    settings: GateSettings = field(default_factory=GateSettings)

    @property
    def accepted(self) -> list[int]:
        """Indices of the impacts used in the average."""
        return [c.index for c in self.checks if c.accepted]

    @property
    def rejected(self) -> dict[int, tuple[str, ...]]:
        """Rejected impact index -> reasons."""
        return {c.index: c.reasons for c in self.checks if not c.accepted}

    @property
    def n_averages(self) -> int:
        """Number of impacts averaged."""
        return len(self.accepted)

    def correct_loss_factors(self, f_hz: Any, eta: Any) -> tuple[np.ndarray, np.ndarray]:
        """Modal parameters identified from :attr:`frf` corrected for the exponential window.

        See :func:`correct_exponential_window`.
        """
        return correct_exponential_window(f_hz, eta, self.tau)

    def to_dict(self) -> dict:
        """Plain nested dict (FRF via :meth:`FRF.to_dict`)."""
        return {
            "frf": self.frf.to_dict(),
            "h1": np.array(self.h1),
            "h2": np.array(self.h2),
            "hv": np.array(self.hv),
            "checks": [c.to_dict() for c in self.checks],
            "gff": np.array(self.gff),
            "gxx": np.array(self.gxx),
            "tau": self.tau,
            "settings": self.settings.to_dict(),
        }

    @classmethod
    def from_dict(cls, d: dict) -> "AcquisitionResult":
        """Inverse of :meth:`to_dict`."""
        return cls(
            frf=FRF.from_dict(d["frf"]),
            h1=np.asarray(d["h1"]),
            h2=np.asarray(d["h2"]),
            hv=np.asarray(d["hv"]),
            checks=tuple(ImpactCheck.from_dict(c) for c in d["checks"]),
            gff=np.asarray(d["gff"]),
            gxx=np.asarray(d["gxx"]),
            tau=None if d.get("tau") is None else float(d["tau"]),
            settings=GateSettings.from_dict(d["settings"]),
        )


# --------------------------------------------------------------------------- main entry
def estimate_frf(
    force: Any,
    response: Any,
    fs: float,
    *,
    pre_trigger: float | None = None,
    pre_trigger_samples: int | None = None,
    estimator: str = "H1",
    tau: float | None = None,
    force_window_length: float | None = None,
    force_taper: float = 0.5e-3,
    force_lead: float = 2e-3,
    f_min: float = 0.0,
    f_max: float | None = None,
    gates: GateSettings | None = None,
    reject: bool = True,
    accelerometer_mass: float | Sequence[float] | None = None,
    driving_point: Sequence[bool] | bool | None = None,
    response_dofs: Sequence[Any] | None = None,
    reference_dof: Any = "1Z+",
    kind: str = "accelerance",
    units: dict | None = None,
    metadata: dict | None = None,
) -> AcquisitionResult:
    """Averaged FRFs and coherence from impact records.

    Steps: trigger and pulse detection on the force; force window (flat over
    the pulse, half-cosine tapers) and, when ``tau`` is given, the same
    exponential window on force and response starting at the trigger; rfft of
    all impacts at once; quality gates; averaging of the accepted impacts;
    H1/H2/Hv and ordinary coherence; optional mass-loading correction of
    driving-point channels.

    Parameters
    ----------
    force : array_like, shape (n_impacts, n_samples)
        Force records [N].
    response : array_like, shape (n_impacts, n_samples) or (n_impacts, n_channels, n_samples)
        Response records, e.g. acceleration [m/s^2].
    fs : float
        Sample rate [Hz].
    pre_trigger : float, optional
        Pre-trigger time of the records [s] (the nominal trigger position).
        Recorded in the metadata; when given, an impact whose pulse starts
        at the first sample (no pre-trigger data) raises DataError.  The
        windows always start from the *detected* pulse start of each impact.
    pre_trigger_samples : int, optional
        Same as ``pre_trigger`` in samples (give one or neither).
    estimator : {"H1", "H2", "Hv"}
        Estimator of :attr:`AcquisitionResult.frf`.
    tau : float, optional
        Exponential window time constant [s]; None for no exponential window.
    force_window_length : float, optional
        Length of the flat part of the force window from the pulse start [s];
        default: the detected pulse plus twice its duration (at least 2 ms).
    force_taper : float
        Length of each half-cosine taper of the force window [s].
    force_lead : float
        Flat part of the force window before the pulse start [s] (at least
        one pulse length): keeps the pre-ringing of the analyser's
        anti-aliasing filter; limited by the pre-trigger.
    f_min, f_max : float
        FRF band [Hz]; ``f_max`` defaults to ``fs / 2``.
    gates : GateSettings, optional
        Quality-gate thresholds.
    reject : bool
        Exclude impacts that fail a gate (default True).  With False every
        impact is averaged and the verdicts are only reported.
    accelerometer_mass : float or sequence of float, optional
        Accelerometer mass per response channel [kg] for the mass-loading
        correction (only ``kind="accelerance"``).
    driving_point : bool or sequence of bool, optional
        Which channels are driving points (the only ones the correction can
        be applied to without the point accelerance of the accelerometer
        position).  Required with ``accelerometer_mass``.
    response_dofs : sequence of str or DOF, optional
        Response DOF per channel (default ``"2Z+", "3Z+", ...``).
    reference_dof : str or DOF
        Force DOF.
    kind : {"accelerance", "mobility", "receptance"}
        Kind of the resulting FRF (what the response records measure).
    units, metadata : dict, optional
        Passed to :class:`ematk.FRF` (metadata are extended).

    Returns
    -------
    AcquisitionResult

    Raises
    ------
    DataError
        Bad shapes, a bad estimator, or no impact left after the gates
        (the message lists the reasons).
    """
    est = _check_estimator(estimator)
    fs = float(fs)
    if not fs > 0:
        raise DataError(f"sample rate must be > 0 Hz, got {fs!r}")
    f_rec, x_rec = as_records(force, response)
    n_imp, n_ch, n = x_rec.shape
    settings = gates or GateSettings()
    if pre_trigger is not None and pre_trigger_samples is not None:
        raise DataError("give pre_trigger [s] or pre_trigger_samples, not both")
    pre_s = pre_trigger if pre_trigger is not None else (
        None if pre_trigger_samples is None else pre_trigger_samples / fs
    )

    start, peak, end = pulse_extent(f_rec, settings.trigger_level)
    # trigger = start of the main pulse (robust against noise spikes above the level
    # elsewhere in the record, unlike the first crossing of detect_trigger)
    trig = start
    pulse = end - start
    # flat part: from force_lead (at least one pulse length) before the pulse start, so that the
    # sub-threshold flanks and the filter pre-ringing keep weight 1, to the end of the window length
    margin = np.maximum(pulse, int(round(force_lead * fs)) + 1)
    w_start = np.maximum(start - margin, 0)
    if force_window_length is None:
        flat = np.maximum(3 * pulse, int(round(2e-3 * fs)))
        stop = start + flat
    else:
        stop = start + int(round(force_window_length * fs))
    taper = int(round(force_taper * fs))
    w_force = force_window(n, w_start, np.minimum(stop, n), taper)
    f_win = f_rec * w_force
    x_win = x_rec
    w_exp = None
    if tau is not None:
        w_exp = exponential_window(n, fs, float(tau), trig / fs)
        f_win = f_win * w_exp
        x_win = x_rec * w_exp[:, None, :]

    f_all = np.fft.rfftfreq(n, 1.0 / fs)
    F = np.fft.rfft(f_win, axis=-1)
    X = np.fft.rfft(x_win, axis=-1)
    hi = fs / 2.0 if f_max is None else float(f_max)
    keep = (f_all >= f_min) & (f_all <= hi)
    if not np.any(keep):
        raise DataError(f"FRF band {f_min:g}..{hi:g} Hz holds no line (fs = {fs:g} Hz, n = {n})")
    f_lines = f_all[keep]
    band = settings.band or (max(float(f_lines[0]), float(f_all[1])), float(f_lines[-1]))
    checks = check_impacts(f_rec, x_win, F, f_all, fs, settings, band, response=x_rec, exp_window=w_exp)
    if pre_s is not None and np.any(trig == 0):
        bad = [int(i) for i in np.flatnonzero(trig == 0)]
        raise DataError(f"impacts {bad} trigger at the first sample: no pre-trigger data")
    use = np.array([c.accepted for c in checks]) if reject else np.ones(n_imp, dtype=bool)
    if not np.any(use):
        why = "; ".join(f"impact {c.index}: {' | '.join(c.reasons)}" for c in checks)
        raise DataError(f"all {n_imp} impacts were rejected by the quality gates: {why}")

    gff, gxx, gfx = cross_spectra(F[:, keep], X[:, :, keep], use)
    hs = {}
    coh = None
    for e in ESTIMATORS:
        h, c = estimate_h(gff, gxx, gfx, e)
        hs[e] = h
        coh = c
    if accelerometer_mass is not None:
        if kind != "accelerance":
            raise DataError("the mass-loading correction needs kind='accelerance'")
        if driving_point is None:
            raise DataError("give driving_point (which channels are driving points) with accelerometer_mass")
        dp = np.broadcast_to(np.asarray(driving_point, dtype=bool), (n_ch,))
        m = np.broadcast_to(np.asarray(accelerometer_mass, dtype=float), (n_ch,))
        for e in ESTIMATORS:
            hs[e] = np.where(dp[:, None], correct_mass_loading(hs[e], m[:, None]), hs[e])

    def to3(h: np.ndarray) -> np.ndarray:
        return np.ascontiguousarray(np.moveaxis(h, 0, 1)[:, :, None])

    if response_dofs is None:
        response_dofs = [f"{k + 2}Z+" for k in range(n_ch)]
    meta = dict(metadata or {})
    meta.update(
        {
            "estimator": est,
            "averages": int(np.sum(use)),
            "impacts": int(n_imp),
            "sample_rate_hz": fs,
            "n_samples": int(n),
            "pre_trigger_s": pre_s,
            "window": {
                "force": "rectangular with half-cosine tapers" if taper > 0 else "rectangular",
                "force_taper_s": taper / fs,
                "force_window_length_s": None if force_window_length is None else float(force_window_length),
                "response": "exponential" if tau is not None else "none",
                "exponential_tau_s": None if tau is None else float(tau),
                "exponential_on_force": tau is not None,
                "note": (
                    "loss factors identified from this FRF include 2/(omega tau) from the "
                    "exponential window; correct them with ematk.acquire.correct_exponential_window"
                )
                if tau is not None
                else "",
            },
            "rejected_impacts": [
                {"index": c.index, "codes": list(c.codes), "reasons": list(c.reasons)}
                for c in checks
                if not c.accepted
            ],
            "rejection_applied": bool(reject),
            "mass_loading_corrected": accelerometer_mass is not None,
        }
    )
    frf = FRF(
        f_lines,
        to3(hs[est]),
        response=list(response_dofs),
        reference=[reference_dof],
        kind=kind,
        coherence=to3(coh),
        units=units,
        metadata=meta,
    )
    return AcquisitionResult(
        frf=frf,
        h1=to3(hs["H1"]),
        h2=to3(hs["H2"]),
        hv=to3(hs["Hv"]),
        checks=tuple(checks),
        gff=gff,
        gxx=np.ascontiguousarray(gxx.T),
        tau=None if tau is None else float(tau),
        settings=settings,
    )
