"""circle and peak tables carry the modal SNR and pair flags of rfp/grfp/polymax (same meaning)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from conftest import PHI3

from ematk.modal import circle_fit, make_modes, peak_picking, synthetic_frf
from ematk.modal.random_systems import modal_snr, random_system
from ematk.modal.selection import pair_flags

F = np.arange(40.0, 420.0, 0.25)


@pytest.mark.parametrize("method", [peak_picking, circle_fit])
@pytest.mark.parametrize(("seed", "df"), [(500, 1.0), (501, 0.5)])
def test_snr_and_pair_match_the_truth(method, seed, df):
    # 5 modes (one pair 2 % apart at eta 0.01), 6 responses, 1 % noise, mobility; both methods
    # resolve every mode of these two systems.  The estimated SNR (residues by linear LSFD at
    # the method's poles, noise std the smallest of the residual and the model-free
    # second-difference estimates) against the modal SNR of the truth (true noise std);
    # the pair flags against the same rule applied to the true modes.
    s = random_system(seed, "mobility", n_modes=5, noise=0.01, df=df)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # peak picking: under-resolved bandwidths
        tab = method(s.frf())
    assert tab.extra["snr"].shape == tab.extra["pair"].shape == (tab.n_modes,)
    assert tab.extra["pair"].dtype == bool
    assert tab.n_modes == s.f_hz.size
    assert np.all(np.abs(tab.f_hz / s.f_hz - 1) < 0.5 * s.eta)
    truth = modal_snr(s.f, s.f_hz, s.eta, s.A, s.sigma, s.kind)
    # measured: peak picking 0.78-0.99 of the truth (its poles are the least accurate),
    # circle fit 0.95-1.01
    assert np.all(np.abs(tab.extra["snr"] / truth - 1) < 0.3), (tab.extra["snr"], truth)
    assert list(tab.extra["pair"]) == list(pair_flags(s.f_hz, s.eta))
    assert np.all(tab.extra["pair"][list(s.pair)])


def test_circle_flags_a_resolved_close_pair():
    # two modes 3 % apart at eta 0.02 (1.5 half-power bandwidths apart) and a lone mode
    truth = make_modes([150.0, 154.5, 300.0], PHI3, eta=[0.02, 0.02, 0.02])
    frf = synthetic_frf(F, truth, kind="receptance", noise=0.01, seed=4)
    tab = circle_fit(frf, f_hz=[150.0, 154.5, 300.0])
    assert tab.n_modes == 3
    assert list(tab.extra["pair"]) == [True, True, False]
    assert np.all(tab.extra["snr"] > 20)


def test_peak_picking_on_the_measured_beam_has_snr_and_pair():
    # the three measured accelerances (1 Hz lines): the six modes of test_measured_selection,
    # none a close pair (>= 30 % apart), every one far above the SNR rule (measured 1.1e3-2.4e4)
    from test_measured import combined, read_points
    from test_measured_selection import BAND, F_REF

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # 1-2 lines per half-power bandwidth
        tab = peak_picking(combined(read_points()), BAND)
    assert tab.n_modes == F_REF.size
    assert np.all(np.abs(tab.f_hz / F_REF - 1) < 5e-4)
    assert np.all(tab.extra["snr"] > 100)
    assert not np.any(tab.extra["pair"])
