"""Per-impact quality gates: double hits, overload / clipping, force roll-off, undecayed response."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import DataError
from .records import pulse_extent

__all__ = ["GateSettings", "ImpactCheck", "check_impacts"]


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
