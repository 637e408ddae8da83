"""Shared synthetic systems with known modes for the modal-estimation tests."""

from __future__ import annotations

import numpy as np
import pytest

from ematk.modal import make_modes

#: three DOF shapes used by most tests (well conditioned, no node at DOF 1)
PHI3 = np.array([[1.0, 0.8, 0.5], [0.6, -0.7, 1.0], [0.3, 0.9, -0.8]])


def separated(damping: str = "hysteretic"):
    """3 well separated modes, 100/180/300 Hz; eta 0.01/0.03/0.05 or zeta 0.005/0.015/0.025."""
    if damping == "hysteretic":
        return make_modes([100.0, 180.0, 300.0], PHI3, eta=[0.01, 0.03, 0.05])
    return make_modes([100.0, 180.0, 300.0], PHI3, zeta=[0.005, 0.015, 0.025])


def close_pair():
    """Two modes 1 % apart (200 and 202 Hz, eta 0.005) plus one at 320 Hz."""
    phi = np.array([[1.0, 0.7, 0.5], [0.5, -1.0, 1.0], [-0.6, 0.4, 0.8]])
    return make_modes([200.0, 202.0, 320.0], phi, eta=[0.005, 0.005, 0.02])


def heavy():
    """Heavy damping: 100/250/420 Hz with eta 0.1/0.15/0.2."""
    return make_modes([100.0, 250.0, 420.0], PHI3, eta=[0.1, 0.15, 0.2])


@pytest.fixture
def phi3():
    return PHI3.copy()


def rel_err(est: np.ndarray, true: np.ndarray) -> np.ndarray:
    """Relative error |est/true - 1| (elementwise)."""
    return np.abs(np.asarray(est) / np.asarray(true) - 1.0)


def peak_snr(truth, f, kind: str, noise: float, pair: tuple[int, int] | None = None) -> np.ndarray:
    """Peak signal-to-noise ratio of each mode [-] (shared by the RFP and PolyMAX tests).

    The peak of a mode's own term, ``|A_r| / |Im lambda_r^2| * omega_r^p``
    (``p`` = 0, 1, 2 for receptance, mobility, accelerance; hysteretic
    modal constants ``A_r``), over the noise standard deviation
    ``noise * RMS`` of the clean FRF in that kind (the noise model of
    :func:`ematk.modal.synthetic_frf`).  ``pair=(j, k)`` gives the ratio in
    FRF ``(j, k)``; ``None`` the largest over all FRFs.
    """
    from ematk.modal import synthetic_frf

    clean = synthetic_frf(f, truth, kind=kind).data
    rms = np.sqrt(np.mean(np.abs(clean) ** 2, axis=0))
    p = {"receptance": 0, "mobility": 1, "accelerance": 2}[kind]
    w = 2 * np.pi * truth.f_hz
    pk = np.abs(truth.modal_constants) / np.abs(truth.lambda2.imag)[:, None, None] * (w**p)[:, None, None]
    snr = pk / (noise * rms)[None]
    if pair is not None:
        return snr[:, pair[0], pair[1]]
    return snr.reshape(truth.n_modes, -1).max(axis=1)


def assert_std_matches_scatter(values, stds, factor: float = 2.0) -> tuple[np.ndarray, np.ndarray]:
    """Reported standard deviations agree with the scatter over repeated noisy draws.

    ``values`` and ``stds`` are ``(n_draws, n_modes)``; the median reported std of each
    mode must lie within ``factor`` of the sample standard deviation of its estimates.
    Returns the ratios (for messages).
    """
    values, stds = np.asarray(values), np.asarray(stds)
    ratio = np.median(stds, 0) / values.std(0, ddof=1)
    assert np.all((ratio > 1 / factor) & (ratio < factor)), ratio
    return ratio


#: the issue's accuracy target at 1 % noise: relative f error and relative eta error
F_TARGET, ETA_TARGET = 5e-4, 0.03

#: a mode's target is "attainable" when the target is at least this many Cramér-Rao
#: standard deviations: an efficient estimator (measured rms/CRB <= 1.2 here) then
#: misses it with probability < 1e-3 per mode and draw (|error| > 3.3 of its sigma)
ATTAIN_FACTOR = 4.0

#: per-draw bound of the error of an efficient estimator in CRB standard deviations
#: (4.5 sigma of an estimator at 1.1 x the bound: two-sided probability ~ 1e-4)
EFFICIENT_FACTOR = 4.5


def crb(truth, f, kind: str, noise: float, pair: tuple[str, str] | None = None, damping: str | None = None):
    """Cramér-Rao bound (:func:`ematk.modal.crb.cramer_rao`) of ``truth`` for the
    noise of ``synthetic_frf(f, truth, kind=kind, noise=noise)``; ``pair`` =
    (response, reference) labels for a single-FRF estimator, ``None`` all FRFs.
    Lines at f <= 0 are dropped (as the estimators with a lower residual do)."""
    from ematk.modal.crb import cramer_rao, noise_std_from_level

    kw = {} if pair is None else dict(response=[pair[0]], reference=[pair[1]])
    sig = noise_std_from_level(f, truth, noise, kind, **kw)  # RMS over all lines of the synthesis
    return cramer_rao(f, truth, kind, sig, damping=damping, **kw)


def attainable(bound, f_tol: float = F_TARGET, eta_tol: float = ETA_TARGET, attr: str = "eta") -> np.ndarray:
    """Modes whose target the data allow: ``ATTAIN_FACTOR`` CRB stds within the tolerances."""
    d_rel = bound.eta_rel_std if attr == "eta" else bound.zeta_std / bound.zeta
    return (ATTAIN_FACTOR * bound.f_rel_std < f_tol) & (ATTAIN_FACTOR * d_rel < eta_tol)


def assert_target_or_efficient(ef, ed, bound, attr: str = "eta", f_tol: float = F_TARGET,
                               eta_tol: float = ETA_TARGET) -> np.ndarray:
    """Relative errors ``ef``, ``ed`` (matched to the truth's mode order) meet the target
    where :func:`attainable`, and are within ``EFFICIENT_FACTOR`` bound stds for every mode.
    Returns the attainable mask."""
    ok = attainable(bound, f_tol, eta_tol, attr)
    d_rel = bound.eta_rel_std if attr == "eta" else bound.zeta_std / bound.zeta
    assert np.all(ef[ok] < f_tol) and np.all(ed[ok] < eta_tol), (ef, ed, ok)
    assert np.all(ef < EFFICIENT_FACTOR * bound.f_rel_std), (ef / bound.f_rel_std)
    assert np.all(ed < EFFICIENT_FACTOR * d_rel), (ed / d_rel)
    return ok
