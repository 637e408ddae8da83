"""Circle fit (Kennedy-Pancu / Ewins), hysteretic and viscous variants."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import assert_std_matches_scatter, rel_err, separated

from ematk import FRF
from ematk.errors import FitError
from ematk.modal import circle_fit, fit_circle, make_modes, synthetic_frf

F = np.linspace(50.0, 400.0, 701)  # grid starting at 50 Hz
KINDS = ("receptance", "mobility", "accelerance")


def errs(tab, truth, attr="eta"):
    pairs = tab.pair(truth)
    assert len(pairs) == truth.n_modes, tab.f_hz
    ia, ib = zip(*pairs)
    return rel_err(tab.f_hz[list(ia)], truth.f_hz[list(ib)]), rel_err(
        getattr(tab, attr)[list(ia)], getattr(truth, attr)[list(ib)])


def test_taubin_circle_exact_and_noisy():
    th = np.linspace(0.3, 2.0, 12)  # short arc
    c0, r0 = 2.0 - 1.0j, 0.7
    z = c0 + r0 * np.exp(1j * th)
    c, r = fit_circle(z)
    assert abs(c - c0) < 1e-12 and abs(r - r0) < 1e-12
    rng = np.random.default_rng(0)
    c, r = fit_circle(z + 0.003 * (rng.standard_normal(12) + 1j * rng.standard_normal(12)))
    assert abs(c - c0) < 0.02 and abs(r - r0) < 0.02
    with pytest.raises(FitError):
        fit_circle(z[:2])


def test_sdof_hysteretic_exact_modal_constant_and_offset():
    # SDOF receptance A/(lambda^2 - omega^2) + B: the circle is exact
    truth = make_modes([120.0], np.array([[1.0]]), eta=0.02, modal_mass=0.5)
    f = np.linspace(100.0, 140.0, 161)
    B = 3e-7 - 1e-7j
    frf = synthetic_frf(f, truth, kind="receptance", upper_residual=np.array([[B]]))
    tab = circle_fit(frf)
    assert rel_err(tab.f_hz, truth.f_hz).max() < 1e-9
    assert rel_err(tab.eta, truth.eta).max() < 1e-7
    assert np.allclose(tab.residues, truth.residues, rtol=1e-6)
    assert abs(tab.extra["offset"][0, 0, 0] - B) < 1e-6 * abs(truth.residues[0, 0, 0] / truth.lambda2[0].imag)
    assert tab.extra["eta_pair_scatter"][0] < 1e-7  # every pair gives the same eta


def test_sdof_viscous_mobility_circle_exact():
    truth = make_modes([80.0], np.array([[1.0]]), zeta=0.01)
    f = np.linspace(60.0, 100.0, 201)
    frf = synthetic_frf(f, truth, kind="accelerance")
    tab = circle_fit(frf, damping="viscous")
    assert tab.damping == "viscous"
    assert rel_err(tab.f_n_hz, truth.f_n_hz).max() < 1e-8
    assert rel_err(tab.zeta, truth.zeta).max() < 1e-6
    assert np.allclose(tab.residues, truth.residues, rtol=1e-5)


@pytest.mark.parametrize("kind", KINDS)
def test_mdof_no_noise_neighbour_correction(kind):
    truth = separated()
    frf = synthetic_frf(F, truth, kind=kind).select(["1Z+"], ["1Z+"])
    ef, ed = errs(circle_fit(frf), truth)
    assert ef.max() < 1e-7 and ed.max() < 1e-4, (ef, ed)
    # classic independent SDOF fits (n_pass=1) are biased by the neighbours: measured
    # 0.06 % in f and 9 % in eta for the 300 Hz mode
    ef1, ed1 = errs(circle_fit(frf, n_pass=1), truth)
    assert ed1.max() > 0.03


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("damping", ["hysteretic", "viscous"])
def test_one_percent_noise(kind, damping):
    truth = separated(damping)
    attr = "eta" if damping == "hysteretic" else "zeta"
    for seed in range(3):
        frf = synthetic_frf(F, truth, kind=kind, noise=0.01, seed=seed)
        ef, ed = errs(circle_fit(frf, damping=damping), truth, attr)
        # measured max over 5 seeds: f 0.02 %, eta 2.1 % (receptance, weak 300 Hz mode)
        assert ef.max() < 3e-4 and ed.max() < 0.03, (ef, ed)


def test_nonuniform_grid_and_synthesis_error():
    truth = separated()
    f = np.geomspace(50.0, 400.0, 500)
    frf = synthetic_frf(f, truth, kind="accelerance", noise=0.01, seed=2)
    tab = circle_fit(frf)
    ef, ed = errs(tab, truth)
    assert ef.max() < 3e-4 and ed.max() < 0.03, (ef, ed)
    # the re-synthesised FRFs differ from the data by about the noise (1 % of RMS)
    assert 0.008 < tab.synthesis_error < 0.012


def test_std_against_scatter():
    truth = separated()
    fs, es, fstd, estd = [], [], [], []
    for seed in range(30):
        frf = synthetic_frf(F, truth, kind="accelerance", noise=0.01, seed=500 + seed)
        tab = circle_fit(frf.select(["1Z+"], ["1Z+"]))
        fs.append(tab.f_hz)
        es.append(tab.eta)
        fstd.append(tab.f_std)
        estd.append(tab.eta_std)
    # within a factor 2 of the scatter (jackknife over the points of each circle;
    # measured ratios 0.75-1.15 for f, 0.88-1.0 for eta)
    assert_std_matches_scatter(fs, fstd)
    assert_std_matches_scatter(es, estd)


def test_under_resolved_raises():
    truth = make_modes([100.0, 200.0], np.eye(2)[:1], eta=0.0005)  # 0.05 Hz bandwidth
    f = np.arange(50.0, 250.0, 1.0)
    frf = synthetic_frf(f, truth, kind="accelerance")
    with pytest.raises(FitError, match="not resolved"):
        circle_fit(frf)


def test_given_frequencies_and_band():
    truth = separated()
    frf = synthetic_frf(F, truth, kind="mobility")
    tab = circle_fit(frf, band=(150.0, 220.0), f_hz=[181.0])
    assert tab.n_modes == 1 and abs(tab.f_hz[0] / 180.0 - 1) < 1e-3
    assert isinstance(frf, FRF)


def test_birge_ratio_scales_only_inconsistent_estimates():
    """The FRFs' estimates of one mode are combined with the PDG scale factor: 1 when they agree
    within their stds, sqrt(chi2 / (n - 1)) when they scatter more (hand-computed)."""
    from ematk.modal.circle import _birge

    assert _birge([1.0, 1.1, 0.9], [0.2, 0.2, 0.2], 1.0) == 1.0  # chi2 = 0.5 < n - 1
    # chi2 = (1^2 + 1^2 + 0) / ... : values 0, 2, 1 with std 0.5 about 1 -> chi2 = 4 + 4 + 0 = 8, n - 1 = 2
    assert abs(_birge([0.0, 2.0, 1.0], [0.5, 0.5, 0.5], 1.0) - 2.0) < 1e-12
    assert _birge([1.0], [0.1], 1.0) == 1.0  # one estimate: nothing to compare
    assert _birge([1.0, np.nan, 3.0], [1.0, 1.0, np.inf], 1.0) == 1.0  # non-finite ones are left out
