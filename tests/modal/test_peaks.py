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
    tab = peak_picking(frf)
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
