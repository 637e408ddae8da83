"""ematk.update.curves: support curves with bands and ISO 10846 rows, against closed forms, a
Monte-Carlo propagation and coverage over draws."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.stats import norm

from ematk.beam import Beam
from ematk.beam.laws import FractionalLaw, HystereticLaw, MaxwellLaw, ViscousLaw, stiffness_levels
from ematk.errors import DataError
from ematk.update.curves import curve_frequencies, iso10846_rows, nominal_third_octave, support_curve

BEAM = Beam.paper()
S = BEAM.flexural_stiffness_scale
Z = norm.ppf(0.975)


def _arr(x):
    return np.asarray(x, float)


def test_hysteretic_curve_and_delta_band_equal_the_closed_form():
    k0, gamma = 45.0 * S, 0.12
    law = HystereticLaw(k0, gamma)
    s_ln, s_g = 0.02, 0.004  # sd of ln k0 and of gamma
    f = np.array([10.0, 100.0, 1000.0, 3000.0])
    out = support_curve(law, np.diag([s_ln**2, s_g**2]), ["k0", "gamma"], BEAM, f, cov_space="log")
    assert out["missing_params"] == [] and out["method"] == "delta"
    np.testing.assert_allclose(out["kbar"], 45.0, rtol=1e-12)
    np.testing.assert_allclose(out["eta"], gamma, rtol=1e-12)
    np.testing.assert_allclose(out["k_t_n_per_m"], k0 * np.hypot(1, gamma), rtol=1e-12)
    # ln kbar = ln k0 - ln(EI/L^3) is linear in ln k0: the band is exact
    np.testing.assert_allclose(_arr(out["kbar_ci95"]), [[45 * np.exp(-Z * s_ln), 45 * np.exp(Z * s_ln)]] * 4,
                               rtol=1e-8)
    np.testing.assert_allclose(_arr(out["eta_ci95"]), [[gamma - Z * s_g, gamma + Z * s_g]] * 4, rtol=1e-8)
    # ln|k| = ln k0 + ln(1 + gamma^2)/2: first order in gamma
    s_lnk = np.hypot(s_ln, gamma / (1 + gamma**2) * s_g)
    np.testing.assert_allclose(_arr(out["k_t_ci95"])[:, 0], k0 * np.hypot(1, gamma) * np.exp(-Z * s_lnk), rtol=1e-7)
    # the same covariance in natural units (var k0 = (k0 s_ln)^2) gives the same delta band
    nat = support_curve(law, np.diag([(k0 * s_ln) ** 2, s_g**2]), ["k0", "gamma"], BEAM, f)
    np.testing.assert_allclose(nat["kbar_ci95"], out["kbar_ci95"], rtol=1e-8)
    # and log10 space: sd of log10 k0 = s_ln / ln 10
    l10 = support_curve(law, np.diag([(s_ln / np.log(10)) ** 2, s_g**2]), ["k0", "gamma"], BEAM, f,
                        cov_space="log10")
    np.testing.assert_allclose(l10["kbar_ci95"], out["kbar_ci95"], rtol=1e-8)


def test_viscous_curve_closed_form_and_missing_and_ignored_names():
    law = ViscousLaw(2.0e5, 30.0)
    f = np.array([20.0, 200.0, 2000.0])
    w = 2 * np.pi * f
    cov = np.diag([1e6, 4.0])
    out = support_curve(law, cov, ["k0", "x1"], BEAM, f, R=3.0)
    np.testing.assert_allclose(out["kbar"], 2.0e5 / S, rtol=1e-12)
    np.testing.assert_allclose(out["eta"], w * 30.0 / 2.0e5, rtol=1e-12)
    np.testing.assert_allclose(out["k_l_n_per_m"], 3.0 * np.abs(2.0e5 + 1j * w * 30.0), rtol=1e-12)
    assert out["missing_params"] == ["c"] and out["ignored_params"] == ["x1"]
    # no variance on c: the eta band of k0 alone is eta * (1 -+ z sd(ln k0)) to first order
    e = _arr(out["eta"])
    half = 0.5 * np.diff(_arr(out["eta_ci95"]), axis=1)[:, 0]
    np.testing.assert_allclose(half, Z * e * 1e3 / 2.0e5, rtol=1e-4)


def test_bad_covariance_is_a_data_error_naming_it():
    law = HystereticLaw(1e5, 0.1)
    with pytest.raises(DataError, match="cov must be"):
        support_curve(law, np.eye(3), ["k0", "gamma"], BEAM, [100.0])
    with pytest.raises(DataError, match="symmetric"):
        support_curve(law, [[1.0, 2.0], [0.0, 1.0]], ["k0", "gamma"], BEAM, [100.0])
    with pytest.raises(DataError, match="method"):
        support_curve(law, np.eye(2), ["k0", "gamma"], BEAM, [100.0], method="bootstrap")


def _fractional():
    return FractionalLaw(k0=40.0 * S, d=3.0, tau=2e-4, alpha=0.45)


def _frac_cov(law, rel=0.01):
    """A correlated covariance of (k0, d, tau, alpha) in natural units, ~rel relative sd."""
    sd = np.array([law.k0, law.d - 1.0, law.tau, law.alpha]) * rel
    corr = np.array([[1.0, 0.5, -0.3, 0.1], [0.5, 1.0, 0.2, -0.4], [-0.3, 0.2, 1.0, 0.3], [0.1, -0.4, 0.3, 1.0]])
    return corr * sd[:, None] * sd[None, :], ["k0", "d", "tau", "alpha"]


def test_monte_carlo_check_agrees_with_the_delta_method_for_a_small_covariance():
    law = _fractional()
    cov, names = _frac_cov(law)
    f = np.geomspace(20.0, 3500.0, 7)
    d = support_curve(law, cov, names, BEAM, f)
    m = support_curve(law, cov, names, BEAM, f, method="mc", n_draws=4000, seed=3)
    assert m["method"] == "monte_carlo" and m["n_rejected"] == 0 and d["missing_params"] == ["gamma0"]
    for key, ref in (("kbar_ci95", "kbar"), ("eta_ci95", "eta"), ("k_t_ci95", "k_t_n_per_m")):
        wd = np.diff(_arr(d[key]), axis=1)[:, 0]
        wm = np.diff(_arr(m[key]), axis=1)[:, 0]
        assert np.all(wd > 0)
        # percentile noise of 4000 draws is ~2 % of a width; the linearisation error is far below
        np.testing.assert_allclose(wm, wd, rtol=0.08, err_msg=key)
        mid_d = _arr(d[key]).mean(axis=1)
        mid_m = _arr(m[key]).mean(axis=1)
        assert np.all(np.abs(mid_m - mid_d) < 0.1 * wd), key
        np.testing.assert_allclose(m[ref], d[ref], rtol=1e-12)


def test_delta_band_covers_the_truth_in_95_percent_of_draws():
    truth = _fractional()
    cov, names = _frac_cov(truth, rel=0.02)
    f = np.array([30.0, 150.0, 600.0, 2500.0])
    ref = support_curve(truth, np.zeros((4, 4)), names, BEAM, f)
    rng = np.random.default_rng(11)
    n, hits = 400, {k: np.zeros(f.size) for k in ("kbar", "eta", "k_t_n_per_m")}
    keys = {"kbar": "kbar_ci95", "eta": "eta_ci95", "k_t_n_per_m": "k_t_ci95"}
    draws = rng.multivariate_normal(truth.to_vector()[:4], cov, size=n)
    for theta in draws:
        est = truth.with_vector(np.append(theta, 0.0))
        out = support_curve(est, cov, names, BEAM, f)
        for k, ck in keys.items():
            lo, hi = _arr(out[ck]).T
            t = _arr(ref[k])
            hits[k] += (lo <= t) & (t <= hi)
    for k, h in hits.items():
        cover = h / n
        # binomial sd of a 95 % coverage over 400 draws: 1.1 %; 3.3 sd either side
        assert np.all((cover > 0.914) & (cover < 0.986)), (k, cover)


def test_iso_level_of_a_constant_stiffness_is_20_lg_k_exactly():
    k0, gamma = 7.5e5, 0.2
    law = HystereticLaw(k0, gamma)
    rows = iso10846_rows(law, np.diag([1e8, 1e-4]), ["k0", "gamma"], BEAM, 20.0, 3500.0)
    assert rows
    L = 20 * np.log10(k0 * np.hypot(1.0, gamma))
    np.testing.assert_allclose([r["L_k_db"] for r in rows], L, rtol=0, atol=1e-10)
    np.testing.assert_allclose([r["eta"] for r in rows], gamma, rtol=1e-12)
    np.testing.assert_allclose([r["k_t_n_per_m"] for r in rows], k0 * np.hypot(1, gamma), rtol=1e-10)
    # L_k band: dL/d k0 = 20 / (k0 ln 10), dL/d gamma = 20 gamma / ((1 + gamma^2) ln 10)
    sd = 20 / np.log(10) * np.hypot(1e4 / k0, gamma / (1 + gamma**2) * 1e-2)
    np.testing.assert_allclose([r["L_k_ci95"] for r in rows], [[L - Z * sd, L + Z * sd]] * len(rows), rtol=1e-8)


def test_iso_bands_follow_iec_61260_and_lie_fully_inside_the_range():
    law = _fractional()
    cov, names = _frac_cov(law)
    rows = iso10846_rows(law, cov, names, BEAM, 90.0, 1130.0)
    c = _arr([r["f_centre_hz"] for r in rows])
    # 100 Hz band (89.1-112.2 Hz) starts below 90 Hz; 1250 Hz band (1122-1413 Hz) ends above 1130 Hz
    np.testing.assert_allclose(c, 1000.0 * 10.0 ** (np.arange(-9, 1) / 10.0), rtol=1e-14)
    assert [r["f_nominal_hz"] for r in rows] == [125, 160, 200, 250, 315, 400, 500, 630, 800, 1000]
    lo, hi = _arr([r["f_lo_hz"] for r in rows]), _arr([r["f_hi_hz"] for r in rows])
    np.testing.assert_allclose(lo, c * 10 ** -0.05, rtol=1e-14)
    np.testing.assert_allclose(hi, c * 10 ** 0.05, rtol=1e-14)
    np.testing.assert_allclose(hi[:-1], lo[1:], rtol=1e-14)  # contiguous
    assert lo[0] >= 90.0 and hi[-1] <= 1130.0
    # the level is beam.laws.stiffness_levels' band-power mean
    _, L = stiffness_levels(law, c[0], c[-1], "power")
    np.testing.assert_allclose([r["L_k_db"] for r in rows], L, rtol=0, atol=1e-12)
    # Monte-Carlo check of the dB band
    mc = iso10846_rows(law, cov, names, BEAM, 90.0, 1130.0, method="mc", n_draws=3000, seed=5)
    wd = np.diff([r["L_k_ci95"] for r in rows], axis=1)[:, 0]
    wm = np.diff([r["L_k_ci95"] for r in mc], axis=1)[:, 0]
    np.testing.assert_allclose(wm, wd, rtol=0.1)
    assert iso10846_rows(law, cov, names, BEAM, 100.0, 120.0) == []  # no band fits


def test_nominal_labels_and_default_axis():
    c = 1000.0 * 10.0 ** (np.arange(-17, 11) / 10.0)
    want = [20, 25, 31.5, 40, 50, 63, 80, 100, 125, 160, 200, 250, 315, 400, 500, 630, 800, 1000, 1250, 1600,
            2000, 2500, 3150, 4000, 5000, 6300, 8000, 10000]
    np.testing.assert_allclose(nominal_third_octave(c), want, rtol=1e-12)
    f = curve_frequencies(np.linspace(0.0, 5000.0, 4001), band=(20.0, 3500.0), n_points=50)
    assert f[0] == pytest.approx(20.0) and f[-1] == pytest.approx(3500.0) and f.size == 50
    np.testing.assert_allclose(np.diff(np.log(f)), np.log(3500 / 20) / 49, rtol=1e-10)
    out = support_curve(MaxwellLaw(1e5, (5e4,), (1e-3,)), np.diag([1e6, 1e6, 1e-10]),
                        ["k0", "k_arms[0]", "tau_arms[0]"], BEAM, band=(10.0, 1000.0), n_points=30)
    assert len(out["f_hz"]) == 30 and out["f_hz"][0] == pytest.approx(10.0)
    with pytest.raises(DataError):
        curve_frequencies(None)


def test_names_in_any_order_and_truncation_at_a_bound():
    law = _fractional()
    cov, names = _frac_cov(law)
    f = np.array([50.0, 500.0])
    ref = support_curve(law, cov, names, BEAM, f)
    perm = [2, 0, 3, 1]
    got = support_curve(law, cov[np.ix_(perm, perm)], [names[i] for i in perm], BEAM, f)
    np.testing.assert_allclose(got["kbar_ci95"], ref["kbar_ci95"], rtol=1e-12)
    np.testing.assert_allclose(got["eta_ci95"], ref["eta_ci95"], rtol=1e-12)
    # gamma0 = 0 sits on its bound: the Monte-Carlo check truncates (rejects about half the draws),
    # so its eta band starts at the bound's curve, where the delta band goes below it
    c5 = np.zeros((5, 5))
    c5[4, 4] = 0.01**2
    mc = support_curve(law, c5, names + ["gamma0"], BEAM, f, method="mc", n_draws=2000, seed=1)
    dl = support_curve(law, c5, names + ["gamma0"], BEAM, f)
    assert 800 < mc["n_rejected"] < 1200
    lo_mc, lo_dl = np.asarray(mc["eta_ci95"])[:, 0], np.asarray(dl["eta_ci95"])[:, 0]
    assert np.all(lo_mc >= np.asarray(mc["eta"]) - 1e-12) and np.all(lo_dl < np.asarray(dl["eta"]))
