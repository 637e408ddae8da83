"""Averaged FRFs of one run of impacts: :func:`estimate_frf` and its :class:`AcquisitionResult`."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import DataError
from ..frf import FRF
from ..windows import WINDOW_KEY, correct_exponential_window, window_metadata
from .estimators import ESTIMATORS, _check_estimator, cross_spectra, estimate_h
from .gates import GateSettings, ImpactCheck, check_impacts
from .mass_loading import correct_mass_loading
from .records import as_records, pulse_extent
from .windows import exponential_window, force_window

__all__ = ["AcquisitionResult", "estimate_frf"]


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
            # the canonical window form of ematk.windows (the exponential window is applied to force
            # and response alike), plus the force window
            WINDOW_KEY: window_metadata(
                None if tau is None else float(tau),
                force="rectangular with half-cosine tapers" if taper > 0 else "rectangular",
                force_taper_s=taper / fs,
                force_window_length_s=None if force_window_length is None else float(force_window_length),
                note=(
                    "loss factors identified from this FRF include 2/(omega tau) from the "
                    "exponential window; correct them with ematk.acquire.correct_exponential_window"
                )
                if tau is not None
                else "",
            ),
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
