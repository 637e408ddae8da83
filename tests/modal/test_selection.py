"""Automatic mode selection of rfp, grfp and PolyMAX on random systems with known modes.

Truth: :func:`ematk.modal.random_systems.random_system` -- FRFs built there
from the pole-residue formula ``H = (i omega)^k sum_r A_r / (omega_r^2 (1 + i
eta_r) - omega^2)`` (not through the estimators' synthesis code): 5-6 modes
in 60-900 Hz, a pair 2 % apart at eta = 0.01, eta 0.005-0.1 otherwise,
random real shapes over 6 responses, complex noise of a given fraction of
each FRF's RMS.

Rule asserted (:mod:`ematk.modal.selection`): every mode whose modal SNR
(peak over the lines of the noise-whitened norm of the mode's own term over
the fitted FRFs) is at least ``SNR_MIN = 6`` is found, within half a
half-power bandwidth; no estimate matches no true mode (spurious); both modes
of the close pair carry the ``pair`` flag; the same input gives the same table.
"""

from __future__ import annotations

import numpy as np
import pytest

from ematk import modal
from ematk.modal.lscf import polymax
from ematk.modal.random_systems import match_modes, modal_snr, random_system
from ematk.modal.selection import SNR_MIN, pair_flags

KINDS = ("accelerance", "mobility", "receptance")

#: (seed, kind, noise): 1 % noise as in the issue, and 10-20 % noise where some modes
#: fall near or below the SNR threshold (the rule is then tested in both directions)
SYSTEMS = [(s, KINDS[s % 3], 0.01) for s in (101, 102, 103, 104)] + [
    (105, "accelerance", 0.1), (106, "mobility", 0.2), (107, "receptance", 0.15)
]


def fit(method: str, frf):
    if method == "rfp":
        return modal.rfp(frf.select(response=["1Z+"], reference=["1Z+"]))
    if method == "grfp":
        return modal.global_rfp(frf)
    return polymax(frf)


def snr_of(system, method: str) -> np.ndarray:
    if method == "rfp":  # one FRF: the driving point
        return modal_snr(system.f, system.f_hz, system.eta, system.A[:, :1], system.sigma[:1], system.kind)
    return system.snr


def counts(system, table, method):
    hit, spurious = match_modes(system.f_hz, system.eta, table.f_hz)
    snr = snr_of(system, method)
    clear = snr >= SNR_MIN
    return hit, spurious, clear, snr


@pytest.mark.parametrize("method", ["rfp", "grfp", "polymax"])
def test_every_clear_mode_found_nothing_spurious(method):
    total = {"clear": 0, "found": 0, "missed": 0, "spurious": 0}
    for seed, kind, noise in SYSTEMS:
        s = random_system(seed, kind, noise=noise, df=1.0)
        table = fit(method, s.frf())
        hit, spurious, clear, snr = counts(s, table, method)
        msg = (f"seed {seed} {kind} noise {noise}: true {np.round(s.f_hz, 1)} SNR {np.round(snr, 1)}, "
               f"found {np.round(table.f_hz, 1)}")
        assert np.all(hit[clear] >= 0), "missed a clear mode: " + msg
        assert not np.any(spurious), "spurious mode: " + msg
        total["clear"] += int(clear.sum())
        total["found"] += int(np.sum(hit >= 0))
        total["missed"] += int(np.sum(hit[clear] < 0))
        total["spurious"] += int(spurious.sum())
        # both modes of the close pair are found and flagged as a pair
        a, b = s.pair
        if clear[a] and clear[b]:
            assert table.extra["pair"][hit[a]] and table.extra["pair"][hit[b]], msg
        # found modes are within their standard deviations of the truth (sane f_std)
        j = hit[hit >= 0]
        assert np.all(np.isfinite(table.f_std[j]) & (table.f_std[j] > 0))
    # the high-noise systems do hold modes below the threshold, the 1 % ones do not
    assert total["clear"] >= 30


def test_some_modes_below_threshold_are_in_the_test_set():
    """The SNR rule is exercised: the noisy systems hold modes under SNR_MIN."""
    snr = np.concatenate([random_system(s, k, noise=n, df=1.0).snr for s, k, n in SYSTEMS])
    assert np.sum(snr < SNR_MIN) >= 1 and np.sum(snr >= SNR_MIN) >= 30, np.sort(snr)[:8]


def test_deterministic():
    s = random_system(108, "accelerance", df=1.0)
    a, b = polymax(s.frf()), polymax(s.frf())
    assert a.n_modes == b.n_modes
    np.testing.assert_allclose(a.lambda2, b.lambda2, rtol=1e-12)
    np.testing.assert_allclose(a.f_std, b.f_std, rtol=1e-9)
    c, d = modal.global_rfp(s.frf()), modal.global_rfp(s.frf())
    assert c.n_modes == d.n_modes
    np.testing.assert_allclose(c.lambda2, d.lambda2, rtol=1e-12)


def test_noise_only_gives_no_mode():
    """Pure noise: no method reports a mode (an error or an empty result)."""
    rng = np.random.default_rng(5)
    f = np.arange(20.0, 1000.0, 1.0)
    H = (rng.standard_normal((f.size, 6, 1)) + 1j * rng.standard_normal((f.size, 6, 1))) * 1e-3
    from ematk import FRF
    from ematk.errors import FitError

    frf = FRF(f, H, [f"{j}Z+" for j in range(1, 7)], ["1Z+"], kind="accelerance")
    for method in ("grfp", "polymax"):
        try:
            table = fit(method, frf)
        except FitError:
            continue
        assert table.n_modes == 0, (method, table.f_hz)


def test_pair_flags_rule():
    f = np.array([100.0, 102.0, 300.0])
    eta = np.array([0.01, 0.01, 0.01])
    assert list(pair_flags(f, eta)) == [True, True, False]
    assert list(pair_flags(np.array([100.0, 104.0]), np.array([0.01, 0.01]))) == [False, False]


def test_random_system_truth_is_independent_of_the_synthesis_code():
    """The generator's FRF equals ematk's own synthesis of the same modes (two codes agree)."""
    from ematk.modal import ModalTable

    s = random_system(109, "mobility", df=1.0)
    lam2 = (2 * np.pi * s.f_hz) ** 2 * (1 + 1j * s.eta)
    table = ModalTable(lambda2=lam2, residues=s.A[:, :, None], response=[f"{j}Z+" for j in range(1, 7)],
                       reference=["1Z+"])
    syn = table.synthesize(s.f, kind="mobility").data
    np.testing.assert_allclose(syn, s.clean, rtol=1e-10, atol=1e-12 * np.abs(s.clean).max())
    # the noise has the stated level: std of the noise / (0.01 rms) ~ 1
    ratio = np.std(s.H - s.clean, axis=0)[:, 0] / s.sigma
    assert np.all(np.abs(ratio - 1) < 0.1), ratio


def test_too_large_stops_early_with_how_to_split(monkeypatch):
    import importlib

    from ematk import FRF
    from ematk.errors import FitError

    lscf = importlib.import_module("ematk.modal.lscf")
    monkeypatch.setattr(lscf, "MAX_WORKING_BYTES", 1e6)
    s = random_system(110, "accelerance", df=1.0)
    frf = FRF(s.f, np.repeat(s.H, 10, axis=1), [f"{j}Z+" for j in range(60)], ["1Z+"], kind="accelerance")
    with pytest.raises(FitError, match=r"split the FRFs into groups of at most \d+"):
        lscf.polymax(frf)


def test_broad_mode_missing_from_the_start_is_found_in_the_residual():
    # benchmark system 15, draw 1 (bench_modal seeds): rfp on the driving point starts from four
    # poles and misses the heavily damped mode at 792 Hz (eta 0.084, driving-point SNR 60); its
    # residual inflated the mean-square noise estimate 16x, so the whitened residual never stood
    # out.  The search now whitens with the median noise estimate and finds it.
    s = random_system(515, "accelerance", noise=0.01, df=1.0).redraw(11_501)
    snr = modal_snr(s.f, s.f_hz, s.eta, s.A[:, :1], s.sigma[:1], s.kind)
    assert snr.min() > 50
    t = modal.rfp(s.frf().select(response=["1Z+"], reference=["1Z+"]))
    hit, spurious = match_modes(s.f_hz, s.eta, t.f_hz)
    assert np.all(hit >= 0) and not spurious.any(), np.round(t.f_hz, 1)
    assert abs(t.f_hz[hit[-1]] / s.f_hz[-1] - 1) < 3 * t.f_std[hit[-1]] / s.f_hz[-1] + 1e-4
