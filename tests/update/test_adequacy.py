"""Noise floor, chi-square in its units and the model-adequacy verdict (issue 14 items 2-3).

The test data come from models other than the fitted one (a frequency-dependent
mount, shifted supports, another accelerometer mass), except case (i), which
checks the floor and the chi-square's distribution on the fitted model's own
FRFs with noise of exactly the floor's variance.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from scipy.stats import chi2 as chi2_dist

from ematk import FRF
from ematk.beam import exact_loaded_frf_array, paper_setup
from ematk.update import PaperBeamBuilder, update
from ematk.update.adequacy import chi2_stats
from ematk.update.noise import REL_VAR_FLOOR, noise_floor

L = 0.9144
X_SUP = (0.05, L - 0.05)
X_FORCE = 0.3
X_RESP = (0.1, 0.6)
TRUTH = {"kbar": 45.0, "R": 7.0, "gamma": 0.12}
N_AVG = 8
BAND = (20.0, 1500.0)
F = np.arange(20.0, 1500.0, 2.0)
TAU = 0.2
MASS = 0.004


def _with_floor_noise(h, seed, n_avg=N_AVG):
    """H1 estimate and coherence from ``n_avg`` simulated averages of ``h`` with output noise.

    Random input spectra ``X_k`` and output noise ``N_k`` (5 % of the channel's
    median level, so the coherence dips at antiresonances), ``Y_k = h X_k + N_k``;
    ``H1 = G_xy / G_xx`` and ``coh = |G_xy|^2 / (G_xx G_yy)`` from the averages,
    as an analyser computes them: the noise is that of a real H1 estimate.
    """
    rng = np.random.default_rng(seed)
    shape = (n_avg,) + h.shape

    def cn(shape):
        return (rng.standard_normal(shape) + 1j * rng.standard_normal(shape)) / np.sqrt(2)

    x = cn((n_avg, h.shape[0], 1, 1))
    s_n = 0.05 * np.median(np.abs(h), axis=0, keepdims=True)
    y = h[None] * x + s_n[None] * cn(shape)
    gxx = np.mean(np.abs(x) ** 2, axis=0)
    gxy = np.mean(np.conj(x) * y, axis=0)
    gyy = np.mean(np.abs(y) ** 2, axis=0)
    return gxy / gxx, np.abs(gxy) ** 2 / (gxx * gyy)


def _frf(h, g2, meta=None):
    md = {"averages": N_AVG}
    md.update(meta or {})
    return FRF(F, h, [f"{3 + j}Z+" for j in range(len(X_RESP))], ["1Z+"], kind="accelerance", coherence=g2,
               metadata=md)


def _builder(mass=MASS):
    return PaperBeamBuilder(x_force=X_FORCE, x_response=list(X_RESP), x_supports=X_SUP, window_tau=TAU,
                            accelerometer_mass=mass)


def _exact(values, f, x_supports=X_SUP, mass=MASS):
    """The exact beam called directly (not through the builder)."""
    sysm = paper_setup(values["kbar"], values["R"], values["gamma"], theta_deg=45.0, x_supports=x_supports)
    return exact_loaded_frf_array(sysm, f, [X_FORCE], list(X_RESP), kind="accelerance", exp_window_tau=TAU,
                                  accelerometer_mass=mass)


def _fit(frf, start=None):
    b = _builder()
    p = b.default_params()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return update(frf, b, p, band=BAND, global_stage=None,
                      start={k: v * 1.03 for k, v in (start or TRUTH).items()}, progress=False, modal_table=False)


# ------------------------------------------------------------------ the floor
def test_floor_is_per_component_h1_variance():
    h = np.full((4, 1, 1), 2.0 + 0j)
    g2 = np.array([0.5, 0.9, 0.99, 1.0])[:, None, None]
    fl = noise_floor(h, g2, 10)
    expected = (1 - g2) / (2 * (10 - 2) * g2) * 4.0  # n_eff = n_avg - 2
    expected[3] = REL_VAR_FLOOR * 4.0  # coherence 1: floored
    np.testing.assert_allclose(fl.var, expected, rtol=1e-12)
    assert fl.source == "coherence" and fl.n_floored == 1


def test_fallback_estimates_relative_noise_from_the_data():
    h0 = _exact(TRUTH, F)
    rng = np.random.default_rng(3)
    sig = 0.01  # per component, relative
    h = h0 * (1 + sig * (rng.standard_normal(h0.shape) + 1j * rng.standard_normal(h0.shape)))
    fl = noise_floor(h)
    assert fl.source == "fallback"
    np.testing.assert_allclose(fl.rel_sigma, sig, rtol=0.2)


def test_chi2_at_the_truth_follows_its_distribution():
    h0 = _exact(TRUTH, F)
    red = []
    for seed in range(6):
        h, g2 = _with_floor_noise(h0, seed)
        fl = noise_floor(h, g2, N_AVG)
        st = chi2_stats([F], [h0], [h], [fl.var], 0)
        red.append(st["chi2_reduced"])
        dof = st["dof"]
        # |dH|^2 / sigma^2 per line has the variance (n-1)/(n-3) times that of chi-square (module notes)
        assert abs(st["chi2_reduced"] - 1.0) < 4 * np.sqrt(2.0 / dof * (N_AVG - 1) / (N_AVG - 3))
    # the floor is right: the mean over seeds is 1 within a few standard errors
    assert abs(np.mean(red) - 1.0) < 4 * np.sqrt(2.0 / dof * (N_AVG - 1) / (N_AVG - 3) / len(red))


# ------------------------------------------------------------ the verdicts
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_own_model_is_adequate(seed):
    h, g2 = _with_floor_noise(_exact(TRUTH, F), 100 + seed)
    r = _fit(_frf(h, g2))
    assert r.noise_source == "coherence"
    assert r.adequate is True, r.adequacy["reasons"]
    assert abs(r.chi2_reduced - 1.0) < 4 * np.sqrt(2.0 / r.chi2_dof * (N_AVG - 1) / (N_AVG - 3))
    assert all(b["chi2"] <= chi2_dist.ppf(0.999, b["dof"]) * 1.5 for b in r.chi2_bands)
    for k, v in TRUTH.items():
        assert abs(r.values[k] - v) < 5 * r.stderr[k] + 1e-3 * v
    d = r.to_dict()
    assert d["noise_source"] == "coherence" and d["adequate"] is True


def test_frequency_dependent_mount_is_inadequate():
    edges = np.geomspace(F[0], F[-1] + 1.0, 31)
    h0 = np.empty((F.size, len(X_RESP), 1), complex)
    for a, b in zip(edges[:-1], edges[1:]):
        sel = (F >= a) & (F < b)
        if not np.any(sel):
            continue
        fc = np.sqrt(a * b)
        vals = {"kbar": 45.0 * (fc / 100) ** 0.08, "R": 7.0, "gamma": 0.12 * (fc / 100) ** 0.1}
        h0[sel] = _exact(vals, F[sel])
    h, g2 = _with_floor_noise(h0, 7)
    r = _fit(_frf(h, g2), start={"kbar": 48.0, "R": 7.0, "gamma": 0.14})
    assert r.adequate is False
    checks = r.adequacy["checks"]
    assert (not checks["chi2"]["ok"]) or (not checks["band_split"]["ok"])
    assert any("inadequate" in w for w in r.warnings)
    assert "WARNING" in r.fit_report()
    assert not r.adequacy["checks"]["accelerometer_mass"]["suspect"]  # a wrong mount law is not a sensor mass


def test_shifted_supports_are_inadequate():
    h, g2 = _with_floor_noise(_exact(TRUTH, F, x_supports=(X_SUP[0] + 0.005, X_SUP[1] - 0.005)), 11)
    r = _fit(_frf(h, g2))
    assert r.adequate is False
    assert not any("accelerometer mass error" in w for w in r.warnings)


def test_wrong_accelerometer_mass_is_named():
    """Data with a 6 g sensor, model told 4 g: sound parameters, and the warning names the mass."""
    h, g2 = _with_floor_noise(_exact(TRUTH, F, mass=0.006), 13)
    r = _fit(_frf(h, g2))
    for k, v in TRUTH.items():
        assert abs(r.values[k] / v - 1) < 0.01, r.values
    assert r.adequate is False
    m = r.adequacy["checks"]["accelerometer_mass"]
    assert m["suspect"] and m["best_kg"] == pytest.approx(0.006, rel=0.01)
    assert any("accelerometer mass error" in w for w in r.warnings)


def test_adequacy_survives_the_store_dict():
    h, g2 = _with_floor_noise(_exact(TRUTH, F), 21)
    r = _fit(_frf(h, g2))
    from ematk.update import UpdateResult

    back = UpdateResult.from_dict(r.to_dict())
    assert back.adequate is r.adequate is True
    assert back.chi2_reduced == pytest.approx(r.chi2_reduced) and back.chi2_dof == r.chi2_dof
    assert back.noise_source == "coherence" and len(back.chi2_bands) == len(r.chi2_bands)
    assert back.adequacy["checks"]["band_split"]["ok"] is True
