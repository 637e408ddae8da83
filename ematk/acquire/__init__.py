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
Windowing force and response with ``exp(-(t - t0) / tau)`` moves every pole
up by ``i / tau``: it adds a loss factor ``2 / (omega_r tau)``.  The theory and the
exact correction are in :mod:`ematk.windows` (re-exported here).

Modules
-------
* :mod:`~ematk.acquire.records` -- record shapes, trigger and pulse detection;
* :mod:`~ematk.acquire.windows` -- force and exponential windows;
* :mod:`~ematk.acquire.estimators` -- H1 / H2 / Hv and coherence from averaged spectra;
* :mod:`~ematk.acquire.gates` -- per-impact quality gates;
* :mod:`~ematk.acquire.mass_loading` -- accelerometer mass-loading correction;
* :mod:`~ematk.acquire.estimate` -- :func:`estimate_frf` for one run of impacts;
* :mod:`~ematk.acquire.runs` -- UFF / CSV time files to runs, every run to one FRF
  (what ``ematk frf`` and the report chain use).
"""

from __future__ import annotations

from .estimate import AcquisitionResult, estimate_frf
from .estimators import ESTIMATORS, _check_estimator, cross_spectra, estimate_h  # noqa: F401  (private, kept)
from .gates import GateSettings, ImpactCheck, check_impacts
from .mass_loading import correct_mass_loading
from .records import as_records, detect_trigger, pulse_extent
from .runs import csv_to_runs, estimate_runs, frf_output_records, nodes_from_records, records_to_runs
from .windows import (
    correct_exponential_window,
    exponential_window,
    exponential_window_added_eta,
    force_window,
)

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
    "records_to_runs",
    "csv_to_runs",
    "nodes_from_records",
    "estimate_runs",
    "frf_output_records",
]
