"""CMIF and peak picking with half-power bandwidth."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import rel_err, separated

from ematk.errors import FitError
from ematk.modal import cmif, make_modes, noise_level, peak_picking, synthetic_frf
from ematk.modal.peaks import detect_modes, prepare

F = np.linspace(50.0, 400.0, 701)


def test_cmif_matches_per_line_svd_and_rank():
    truth = separated()
    frf = synthetic_frf(F, make_modes(truth.f_hz, np.array([[1.0, 0.8, 0.5], [0.6, -0.7, 1.0],
                                                            [0.3, 0.9, -0.8]]),
                                      eta=truth.eta, reference_index=[0, 1, 2]), kind="accelerance")
    s = cmif(frf)
    assert s.shape == (F.size, 3)
    ref = np.array([np.linalg.svd(frf.data[i], compute_uv=False) for i in range(0, F.size, 50)])
    assert np.allclose(s[::50], ref)
    assert np.all(np.diff(s, axis=1) <= 0)
    # at a resonance the first singular value dominates (one mode)
    i = np.argmin(np.abs(F - 100.0))
    assert s[i, 0] > 20 * s[i, 1]


def test_sdof_half_power_exact_for_hysteretic_receptance():
    truth = make_modes([100.0], np.ones((1, 1)), eta=0.02)
    f = np.linspace(80.0, 120.0, 2001)  # 50 lines per half-power band
    for kind in ("receptance", "accelerance"):  # converted to receptance internally
        tab = peak_picking(synthetic_frf(f, truth, kind=kind))
        assert rel_err(tab.f_hz, 100.0)[0] < 1e-6
        assert rel_err(tab.eta, 0.02)[0] < 1e-3
        assert np.allclose(tab.residues, truth.residues, rtol=1e-3)


def test_sdof_half_power_viscous_mobility():
    truth = make_modes([100.0], np.ones((1, 1)), zeta=0.01)
    f = np.linspace(80.0, 120.0, 2001)
    tab = peak_picking(synthetic_frf(f, truth, kind="accelerance"), damping="viscous")
    assert rel_err(tab.f_n_hz, 100.0)[0] < 1e-5
    assert rel_err(tab.zeta, 0.01)[0] < 2e-3


@pytest.mark.parametrize("kind", ["receptance", "mobility", "accelerance"])
def test_mdof_peak_picking(kind):
    truth = separated()
    frf = synthetic_frf(F, truth, kind=kind, noise=0.0)
    # 0.5 Hz lines: the 100 Hz mode (eta 0.01) has 2 lines per half-power band, below the limit of 3
    with pytest.warns(UserWarning, match="mode at 100 Hz has only 2 lines"):
        tab = peak_picking(frf)
    assert list(tab.extra["under_resolved"]) == [True, False, False]
    pairs = tab.pair(truth)
    assert len(pairs) == 3
    ia, ib = map(list, zip(*pairs))
    # measured: f within 0.05 %, eta within 4.6 % (coarse: 2-30 lines per band)
    assert rel_err(tab.f_hz[ia], truth.f_hz[ib]).max() < 1e-3
    assert rel_err(tab.eta[ia], truth.eta[ib]).max() < 0.06


def test_noise_level_and_detection():
    truth = separated()
    frf = synthetic_frf(F, truth, kind="accelerance", noise=0.02, seed=4)
    clean = synthetic_frf(F, truth, kind="accelerance")
    sigma = noise_level(frf.data - clean.data)
    rms = np.sqrt(np.mean(np.abs(clean.data) ** 2, axis=0))
    assert np.allclose(sigma / rms, 0.02, rtol=0.1)
    # noise on top of the resolved FRF barely changes the estimate
    assert np.allclose(noise_level(frf.data) / rms, 0.02, rtol=0.3)
    idx = detect_modes(prepare(frf, None, "receptance"))
    assert np.allclose(F[idx], truth.f_hz, atol=1.0)  # no noise peak detected


def test_no_peak_raises():
    f = np.linspace(10.0, 20.0, 50)
    frf = synthetic_frf(f, make_modes([100.0], np.ones((1, 1)), eta=0.01), kind="receptance")
    with pytest.raises(FitError):
        peak_picking(frf)


def test_nonuniform_grid_from_50hz():
    truth = separated()
    f = np.geomspace(50.0, 400.0, 900)
    tab = peak_picking(synthetic_frf(f, truth, kind="mobility"))
    pairs = tab.pair(truth)
    assert len(pairs) == 3
    ia, ib = map(list, zip(*pairs))
    assert rel_err(tab.f_hz[ia], truth.f_hz[ib]).max() < 1e-3
    assert rel_err(tab.eta[ia], truth.eta[ib]).max() < 0.06
    assert tab.synthesis_error < 0.1


def test_under_resolved_peak_warns_with_frequency_and_lines():
    """1 Hz lines, eta 0.005 at 100.3 Hz: 0.5 true lines per half-power band, eta 1.5-3.8x too large."""
    truth = make_modes([100.3], np.ones((1, 1)), eta=0.005)
    f = np.arange(50.0, 150.0, 1.0)
    with pytest.warns(UserWarning, match=r"100\.\d Hz has only [0-9.]+ lines per half-power bandwidth"):
        tab = peak_picking(synthetic_frf(f, truth, kind="accelerance"))
    assert tab.eta[0] > 1.4 * 0.005  # the bias the warning is about
    assert tab.extra["under_resolved"][0]
    assert tab.extra["lines_per_bandwidth"][0] < 3


def test_resolved_peak_does_not_warn():
    truth = make_modes([100.0], np.ones((1, 1)), eta=0.02)
    f = np.linspace(80.0, 120.0, 401)  # 20 lines per half-power band
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        tab = peak_picking(synthetic_frf(f, truth, kind="accelerance"))
    assert not tab.extra["under_resolved"][0]
    assert tab.extra["lines_per_bandwidth"][0] == pytest.approx(20.0, rel=0.05)


def test_measured_1hz_lines_warn_for_every_mode():
    """meas_point_1 (pyuff): 1 Hz lines, eta ~ 0.001-0.005: every peak has < 3 lines per band."""
    from pathlib import Path

    from ematk.io import read_csv_frf

    path = Path(__file__).resolve().parents[2] / ".." / "shared" / "data" / "pyuff" / "meas_point_1.txt"
    frf = read_csv_frf(path, f0=0.0, df=1.0, kind="accelerance")
    with pytest.warns(UserWarning, match="lines per half-power bandwidth") as rec:
        tab = peak_picking(frf, (5.0, 1000.0))
    assert tab.n_modes >= 5
    assert np.all(tab.extra["under_resolved"])
    assert len([w for w in rec if "lines per half-power bandwidth" in str(w.message)]) == tab.n_modes


def test_short_band_message_names_the_band():
    truth = make_modes([100.0], np.ones((1, 1)), eta=0.02)
    frf = synthetic_frf(np.linspace(99.0, 101.0, 4), truth, kind="accelerance")
    with pytest.raises(FitError, match=r"whole FRF \(99\.\.101 Hz\)"):
        peak_picking(frf)
    with pytest.raises(FitError, match=r"band 99\.5\.\.100\.5 Hz"):
        peak_picking(synthetic_frf(F, truth, kind="accelerance"), (99.5, 100.5))
