"""H1/H2/Hv, coherence, windows and corrections on synthetic systems with known truth."""

from __future__ import annotations

import numpy as np
import pytest

from ematk import acquire as A
from ematk.errors import DataError
from ematk.windows import window_tau_from_metadata

from ._synth import Modal, example_system, impacts

FS = 4096.0


def _band_error(h: np.ndarray, exact: np.ndarray, sel: np.ndarray) -> float:
    """RMS of the complex error relative to the RMS of the exact FRF over the band."""
    return float(np.sqrt(np.mean(np.abs(h[sel] - exact[sel]) ** 2) / np.mean(np.abs(exact[sel]) ** 2)))


def test_h1_converges_with_averages():
    m = example_system()
    rng = np.random.default_rng(7)
    force, resp, info = impacts(m, 64, rng, force_noise=1e-4, response_noise=3e-3)
    n = force.shape[1]
    errs, pred = [], []
    for n_avg in (1, 4, 16, 64):
        r = A.estimate_frf(force[:n_avg], resp[:n_avg], FS, pre_trigger=0.01, f_max=1600)
        assert r.n_averages == n_avg
        exact = m.accelerance(r.frf.f).T
        sel = r.frf.f >= 20
        errs.append([_band_error(r.h1[:, c, 0], exact[:, c], sel) for c in range(2)])
        # white response noise sigma per sample gives |dX|^2 = sigma^2 n per line, so
        # E|H1 - A|^2 = sigma^2 n / (n_avg Gff) (force noise is 30x smaller and neglected)
        var = info["sigma_resp"][None, :] ** 2 * n / (n_avg * r.gff[sel, None])
        pred.append(np.sqrt(np.mean(var, axis=0) / np.mean(np.abs(exact[sel]) ** 2, axis=0)))
    errs, pred = np.array(errs), np.array(pred)
    # error decreases at every step (about 1/sqrt(n_avg), i.e. halves per step)
    assert np.all(np.diff(errs, axis=0) < 0), errs
    assert np.all(errs[0] / errs[-1] > 4.0), errs
    # and matches the noise prediction (no bias left): within 25 % at every n_avg
    np.testing.assert_allclose(errs, pred, rtol=0.25)
    assert np.all(errs[-1] < 0.015), errs


def test_h1_h2_hv_bias_under_noise():
    """Response noise: H1 unbiased, |H2| > |H1|; force noise: H2 unbiased; Hv in between."""
    m = example_system()
    rng = np.random.default_rng(3)
    force, resp, _ = impacts(m, 40, rng, response_noise=2e-2)
    r = A.estimate_frf(force, resp, FS, pre_trigger=0.01, f_max=1600)
    exact = m.accelerance(r.frf.f).T
    sel = r.frf.f >= 20
    e1 = _band_error(r.h1[:, 0, 0], exact[:, 0], sel)
    e2 = _band_error(r.h2[:, 0, 0], exact[:, 0], sel)
    assert e1 < 0.5 * e2
    mag1, mag2, magv = (np.abs(h[sel, 0, 0]) for h in (r.h1, r.h2, r.hv))
    assert np.all(mag1 <= magv * (1 + 1e-12)) and np.all(magv <= mag2 * (1 + 1e-12))

    # force noise over the whole record (no force window): H1 biased low by
    # Gff_true / (Gff_true + Gnn), H2 unbiased
    force, resp, _ = impacts(m, 40, np.random.default_rng(4), force_noise=2e-2)
    r = A.estimate_frf(force, resp, FS, pre_trigger=0.01, f_max=1600, force_window_length=1.0,
                       gates=A.GateSettings(double_hit_level=0.5))
    exact = m.accelerance(r.frf.f).T
    ratio1 = np.abs(r.h1[sel, 0, 0] / exact[sel, 0])
    ratio2 = np.abs(r.h2[sel, 0, 0] / exact[sel, 0])
    bias1, bias2 = np.median(ratio1) - 1, np.median(ratio2) - 1
    assert bias1 < -0.05, bias1
    assert abs(bias2) < 0.2 * abs(bias1), (bias1, bias2)
    # the force window removes most of that noise: H1 bias then below 1 %
    r = A.estimate_frf(force, resp, FS, pre_trigger=0.01, f_max=1600,
                       gates=A.GateSettings(double_hit_level=0.5))
    assert abs(np.mean(np.abs(r.h1[sel, 0, 0] / exact[sel, 0])) - 1) < 0.01


def test_hv_is_total_least_squares():
    """Hv equals the smallest-eigenvector solution of the 2x2 spectral matrix per line."""
    rng = np.random.default_rng(0)
    F = rng.standard_normal((6, 5)) + 1j * rng.standard_normal((6, 5))
    X = (2 - 1j) * F[:, None, :] + 0.3 * (rng.standard_normal((6, 1, 5)) + 1j * rng.standard_normal((6, 1, 5)))
    gff, gxx, gfx = A.cross_spectra(F, X)
    hv, _ = A.estimate_h(gff, gxx, gfx, "Hv")
    for k in range(5):
        G = np.array([[gff[k], gfx[0, k]], [np.conj(gfx[0, k]), gxx[0, k]]])
        vals, vecs = np.linalg.eigh(G)
        v = vecs[:, 0]
        assert np.isclose(hv[0, k], -v[0] / v[1], rtol=1e-10)


def test_coherence_drops_at_antiresonances():
    m = example_system()
    force, resp, info = impacts(m, 10, np.random.default_rng(11), force_noise=1e-4, response_noise=3e-3)
    r = A.estimate_frf(force, resp, FS, pre_trigger=0.01, f_max=1600)
    f = r.frf.f
    a = np.abs(m.accelerance(f)[0])  # driving point: anti-resonance between each pair of modes
    anti = [i for i in range(1, f.size - 1) if a[i] < a[i - 1] and a[i] < a[i + 1]]
    assert len(anti) == 3
    coh = r.frf.coherence[:, 0, 0]
    peaks = [int(np.argmin(np.abs(f - fn))) for fn in m.f_n]
    assert np.all(coh[peaks] > 0.999), coh[peaks]
    assert np.all(coh[anti] < 0.9), coh[anti]
    # quantitatively: coherence follows signal / (signal + noise) with the response noise
    # sigma^2 n per line and the signal |A|^2 Gff
    sig = a**2 * r.gff
    pred = sig / (sig + info["sigma_resp"][0] ** 2 * force.shape[1])
    sel = f > 20
    assert np.mean(np.abs(coh[sel] - pred[sel])) < 0.05
    assert np.all(coh[sel & (pred > 0.95)] > 0.9)
    assert np.all(pred[anti] < 0.9)


def test_coherence_drops_above_tip_rolloff_and_gate_rejects_soft_tip():
    m = example_system()
    # soft tip: 3 ms pulse, spectrum zeros from 1.5 / T = 500 Hz on
    force, resp, _ = impacts(m, 10, np.random.default_rng(5), duration=3e-3, force_noise=1e-3,
                             response_noise=1e-3)
    r = A.estimate_frf(force, resp, FS, pre_trigger=0.01, f_max=1600, reject=False)
    f = r.frf.f
    coh = r.frf.coherence[:, 0, 0]
    low = (f > 20) & (f < 400)
    high = f > 1200
    assert np.median(coh[low]) > 0.99
    assert np.median(coh[high]) < 0.8
    # every impact fails the roll-off gate over 0..1600 Hz, none over 20..400 Hz
    assert all("force_rolloff" in c.codes for c in r.checks)
    ok = A.estimate_frf(force, resp, FS, pre_trigger=0.01, f_max=400,
                        gates=A.GateSettings(band=(20.0, 400.0)))
    assert ok.rejected == {}
    with pytest.raises(DataError, match="force spectrum drops"):
        A.estimate_frf(force, resp, FS, pre_trigger=0.01, f_max=1600)


def _fit_pole(f: np.ndarray, h: np.ndarray, f_lo: float, f_hi: float) -> complex:
    """Single-mode rational fit h ~ (c0 + c1 w + c2 w^2) / (w^2 + b1 w + b0); pole p (Im > 0, Re > 0)."""
    sel = (f >= f_lo) & (f <= f_hi)
    w0 = 2 * np.pi * 0.5 * (f_lo + f_hi)
    w = 2 * np.pi * f[sel] / w0
    y = h[sel]
    # y w^2 = -b1 w y - b0 y + c0 + c1 w + c2 w^2
    M = np.column_stack([-w * y, -y, np.ones_like(w), w, w**2])
    sol, *_ = np.linalg.lstsq(M, y * w**2, rcond=None)
    roots = np.roots([1.0, sol[0], sol[1]]) * w0
    p = roots[np.argmin(np.abs(roots - w0))]
    assert p.imag > 0 and f_lo < p.real / (2 * np.pi) < f_hi
    return complex(p)


def _eta_f(p: complex) -> tuple[float, float]:
    lam2 = p**2
    return float(np.sqrt(lam2.real) / (2 * np.pi)), float(lam2.imag / lam2.real)


def test_exponential_window_correction_recovers_loss_factor():
    # lightly damped: the 120 Hz mode decays by only exp(-1.5) in the 1 s record
    m = Modal(np.array([120.0, 310.0, 640.0, 1150.0]), np.array([0.002, 0.003, 0.002, 0.002]),
              example_system().residue)
    force, resp, _ = impacts(m, 10, np.random.default_rng(2), pad=8, force_noise=1e-4, response_noise=1e-4)
    with pytest.raises(DataError, match="not decayed"):
        A.estimate_frf(force, resp, FS, pre_trigger=0.01, f_max=1600)
    tau = 0.25
    r = A.estimate_frf(force, resp, FS, pre_trigger=0.01, f_max=1600, tau=tau)
    assert r.rejected == {}
    win = r.frf.metadata["window"]
    assert win["type"] == "exponential" and win["exponential_tau_s"] == tau  # the canonical form only
    assert not {"response", "tau_s", "tau", "exponential_on_force"} & set(win)
    assert window_tau_from_metadata(r.frf.metadata) == tau
    eta_true = m.eta_true()
    f_true = m.f_true()
    for k, (lo, hi) in enumerate([(100, 140), (285, 335), (600, 680), (1090, 1210)]):
        f_app, eta_app = _eta_f(_fit_pole(r.frf.f, r.h1[:, 0, 0], lo, hi))
        f_cor, eta_cor = r.correct_loss_factors(f_app, eta_app)
        bias = eta_app / eta_true[k] - 1
        assert bias > 0.2, (k, bias)  # the window's 2/(omega tau) is large here
        assert abs(eta_cor / eta_true[k] - 1) < 0.05, (k, eta_cor, eta_true[k])
        assert abs(f_cor / f_true[k] - 1) < 1e-3
        # first-order formula agrees with the exact correction to O(eta^2)
        assert abs((eta_app - A.exponential_window_added_eta(f_app, tau)) - eta_cor) < 1e-3 * eta_true[k] + 1e-5


def test_correct_exponential_window_exact_shift():
    f_hz = np.array([62.0, 294.0, 1453.0])
    eta = np.array([0.02, 0.07, 0.003])
    tau = 0.3
    p = 2 * np.pi * f_hz * np.sqrt(1 + 1j * eta)
    lam2_app = (p + 1j / tau) ** 2
    f_app = np.sqrt(lam2_app.real) / (2 * np.pi)
    eta_app = lam2_app.imag / lam2_app.real
    f_c, eta_c = A.correct_exponential_window(f_app, eta_app, tau)
    np.testing.assert_allclose(f_c, f_hz, rtol=1e-12)
    np.testing.assert_allclose(eta_c, eta, rtol=1e-10)
    # first order: added eta = 2/(omega tau)
    np.testing.assert_allclose(eta_app - eta, 2 / (2 * np.pi * f_hz * tau), rtol=0.05)
    f_same, eta_same = A.correct_exponential_window(f_hz, eta, None)
    np.testing.assert_array_equal(eta_same, eta)


def test_mass_loading_correction_two_dof():
    """Exact 2-DOF chain with an accelerometer mass added at DOF 0 (driving point) or 1 (cross)."""
    k1, k2, m1, m2, g = 4e5, 2e5, 1.0, 0.5, 0.02
    ma = 0.05
    f = np.linspace(5, 200, 400)
    w = 2 * np.pi * f

    def accel(madd):
        K = np.array([[k1 + k2, -k2], [-k2, k2]]) * (1 + 1j * g)
        Mm = np.diag([m1 + madd[0], m2 + madd[1]])
        H = np.linalg.inv(K[None] - w[:, None, None] ** 2 * Mm[None])
        return -(w**2)[:, None, None] * H

    bare = accel((0.0, 0.0))
    loaded0 = accel((ma, 0.0))
    np.testing.assert_allclose(A.correct_mass_loading(loaded0[:, 0, 0], ma), bare[:, 0, 0], rtol=1e-9)
    loaded1 = accel((0.0, ma))
    # cross point A_10 with the accelerometer at 1 needs the point accelerance A_11 (measured, loaded)
    corr = A.correct_mass_loading(loaded1[:, 1, 0], ma, point_accelerance=loaded1[:, 1, 1])
    np.testing.assert_allclose(corr, bare[:, 1, 0], rtol=1e-9)
    assert not np.allclose(loaded1[:, 1, 0], bare[:, 1, 0], rtol=1e-3)


def test_estimate_frf_mass_loading_option():
    m = example_system()
    force, resp, _ = impacts(m, 3, np.random.default_rng(1))
    r0 = A.estimate_frf(force, resp, FS, pre_trigger=0.01, f_max=1600)
    r1 = A.estimate_frf(force, resp, FS, pre_trigger=0.01, f_max=1600, accelerometer_mass=[0.01, 0.01],
                        driving_point=[True, False])
    np.testing.assert_allclose(r1.h1[:, 0, 0], A.correct_mass_loading(r0.h1[:, 0, 0], 0.01))
    np.testing.assert_array_equal(r1.h1[:, 1, 0], r0.h1[:, 1, 0])
    assert r1.frf.metadata["mass_loading_corrected"] is True
    with pytest.raises(DataError, match="driving_point"):
        A.estimate_frf(force, resp, FS, accelerometer_mass=0.01)


def test_trigger_pulse_and_windows():
    n = 200
    x = np.zeros((2, n))
    x[0, 50:60] = np.sin(np.pi * np.arange(1, 11) / 11)
    x[1, 20:25] = -3 * np.sin(np.pi * np.arange(1, 6) / 6)
    trig = A.detect_trigger(x, 0.05)
    start, peak, end = A.pulse_extent(x, 0.05)
    np.testing.assert_array_equal(trig, [50, 20])
    np.testing.assert_array_equal(start, [50, 20])
    np.testing.assert_array_equal(end, [60, 25])
    w = A.force_window(n, np.array([40, 10]), np.array([80, 40]), taper=5)
    assert np.all(w[0, 40:80] == 1) and np.all(w[0, :34] == 0) and np.all(w[0, 86:] == 0)
    assert np.all(np.diff(w[0, 34:41]) > 0) and np.all(np.diff(w[0, 79:86]) < 0)
    e = A.exponential_window(n, 100.0, 0.5, t0=0.2)
    np.testing.assert_allclose(e[0, 20], 1.0)
    np.testing.assert_allclose(e[0, 70], np.exp(-1.0))


def test_bad_inputs():
    with pytest.raises(DataError, match="disagree"):
        A.estimate_frf(np.zeros((2, 100)), np.zeros((3, 100)), 1000.0)
    with pytest.raises(DataError, match="estimator"):
        A.estimate_frf(np.ones((2, 100)), np.ones((2, 100)), 1000.0, estimator="H3")
    with pytest.raises(DataError, match="NaN"):
        A.estimate_frf(np.full((2, 100), np.nan), np.ones((2, 100)), 1000.0)
    with pytest.raises(DataError, match="> 0 s"):
        A.correct_exponential_window(100.0, 0.01, -1.0)
