"""Cramér-Rao bound of modal parameters (ematk.modal.crb) against independent references.

(a) A finite-difference Fisher information on the full parameter vector
(ln omega_r^2, ln eta_r, real and imaginary parts of every residue and
residual term), built from :func:`ematk.modal.synth.modal_frf_array` (not
the LSFD basis) and inverted without the projection trick: the marginal
bound agrees with the variable-projection one to < 1e-6 (measured < 2e-8).

(b) Monte Carlo: the ML estimator (lsfd_arrays with refine=True) over 60
noisy draws scatters as the bound predicts for the weak, heavily damped
mode of ``conftest.heavy()`` (eta 0.2 at 420 Hz, mobility and
accelerance driving point, 1 % noise); measured std/CRB 0.86-1.09 in f
and eta (accepted range [0.7, 1.4]: 60 draws give the sample std to
+-9 % (1 sigma)).

(c) The bound scales as noise^1 and as 1/sqrt(n_FRF) for repeated
identical FRFs.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import heavy, separated

from ematk.errors import DataError, FitError
from ematk.frf import KIND_POWER
from ematk.modal import synthetic_frf
from ematk.modal.crb import cramer_rao, noise_std_from_level
from ematk.modal.lsfd import lsfd_arrays
from ematk.modal.poles import f_eta_from_lambda2
from ematk.modal.synth import modal_frf_array

F_HEAVY = np.linspace(20.0, 700.0, 681)


def fd_marginal_cov(f, truth, kind, sig, damping, lower, upper, h=1e-6):
    """Full Fisher information by central differences of modal_frf_array; marginal pole block."""
    omega = 2 * np.pi * f
    m = truth.n_modes
    res0 = np.array(truth.residues)
    n_out, n_in = res0.shape[1:]
    lam2 = np.array(truth.lambda2)
    u0 = np.log(lam2.real)
    v0 = np.log(lam2.imag / lam2.real)
    zero = np.zeros((n_out, n_in), complex)

    # parameter vector: u, v, Re/Im residues, Re/Im L, Re/Im U
    def unpack(p):
        u, v = p[:m], p[m:2 * m]
        k = 2 * m
        nr = m * n_out * n_in
        res = (p[k:k + nr] + 1j * p[k + nr:k + 2 * nr]).reshape(m, n_out, n_in)
        k += 2 * nr
        lo = up = None
        if lower:
            lo = (p[k:k + n_out * n_in] + 1j * p[k + n_out * n_in:k + 2 * n_out * n_in]).reshape(n_out, n_in)
            k += 2 * n_out * n_in
        if upper:
            up = (p[k:k + n_out * n_in] + 1j * p[k + n_out * n_in:k + 2 * n_out * n_in]).reshape(n_out, n_in)
        return np.exp(u) * (1 + 1j * np.exp(v)), res, lo, up

    p0 = np.concatenate([u0, v0, res0.real.ravel(), res0.imag.ravel()]
                        + [zero.real.ravel(), zero.imag.ravel()] * (int(lower) + int(upper)))

    def model(p):
        lam, res, lo, up = unpack(p)
        H = modal_frf_array(omega, lam, res, kind, damping, lo, up)
        H = H * (np.sqrt(2.0) / sig)[None]  # unit-variance real and imaginary parts
        return np.concatenate([H.real.ravel(), H.imag.ravel()])

    # steps: relative for the log parameters, scaled to the residue size for the linear ones
    steps = np.full(p0.size, h)
    steps[2 * m:] = h * np.abs(res0).max()
    Jf = np.empty((model(p0).size, p0.size))
    for i in range(p0.size):  # loop over parameters (test reference, not over lines)
        e = np.zeros(p0.size)
        e[i] = steps[i]
        Jf[:, i] = (model(p0 + e) - model(p0 - e)) / (2 * steps[i])
    F = Jf.T @ Jf
    d = np.sqrt(np.diag(F))
    cov = np.linalg.inv(F / np.outer(d, d)) / np.outer(d, d)
    return cov[:2 * m, :2 * m]


@pytest.mark.parametrize(
    "case,kind,damping,pair",
    [
        ("heavy", "mobility", "hysteretic", ("1Z+", "1Z+")),
        ("heavy", "accelerance", "hysteretic", None),
        ("separated_viscous", "receptance", "viscous", ("2Z+", "1Z+")),
    ],
)
def test_matches_finite_difference_full_fisher(case, kind, damping, pair):
    truth = heavy() if case == "heavy" else separated("viscous")
    f = F_HEAVY if case == "heavy" else np.linspace(50.0, 400.0, 351)
    resp, ref = (None, None) if pair is None else ([pair[0]], [pair[1]])
    crb = cramer_rao(f, truth, kind, noise_level=0.01, damping=damping, response=resp, reference=ref)
    sig = noise_std_from_level(f, truth, 0.01, kind, response=resp, reference=ref)
    sub = truth if pair is None else _subset(truth, resp, ref)
    cov_fd = fd_marginal_cov(f, sub, kind, sig, damping, True, True)
    rel = np.abs(cov_fd - crb.cov).max() / np.abs(np.diag(crb.cov)).max()
    assert rel < 1e-6, rel
    np.testing.assert_allclose(np.sqrt(np.diag(cov_fd)), np.sqrt(np.diag(crb.cov)), rtol=1e-6)
    assert crb.model_error < 1e-10
    # first-order propagation of the log parameters
    sd = np.sqrt(np.diag(cov_fd))
    m = truth.n_modes
    np.testing.assert_allclose(crb.f_std, 0.5 * truth.f_hz * sd[:m], rtol=1e-6)
    np.testing.assert_allclose(crb.eta_std, truth.eta * sd[m:], rtol=1e-6)


def _subset(truth, resp, ref):
    io_ = [truth.response.index(r) for r in resp]
    ii = [truth.reference.index(r) for r in ref]
    return truth.replace(residues=truth.residues[:, io_][:, :, ii], response=resp, reference=ref,
                         shapes=None, dofs=None)


@pytest.mark.parametrize("kind", ["mobility", "accelerance"])
def test_ml_scatter_matches_bound_heavy_mode(kind):
    """60 draws; the ML (variable-projection) estimate of the eta 0.2 mode scatters as the CRB."""
    truth = heavy()
    f = F_HEAVY
    crb = cramer_rao(f, truth, kind, noise_level=0.01, response=["1Z+"], reference=["1Z+"])
    fs, es = [], []
    for seed in range(60):
        H = synthetic_frf(f, truth, kind=kind, noise=0.01, seed=500 + seed).data[:, :1, :1]
        out = lsfd_arrays(f, H, truth.lambda2, kind=kind, refine=True)
        fi, ei = f_eta_from_lambda2(out["lambda2"])
        fs.append(fi)
        es.append(ei)
    fs, es = np.array(fs), np.array(es)
    rf = fs.std(0, ddof=1) / crb.f_std
    re = es.std(0, ddof=1) / crb.eta_std
    # the weak heavily damped mode (and the others, for information)
    assert 0.75 < rf[2] < 1.3 and 0.75 < re[2] < 1.3, (rf, re)  # measured 0.86-1.09
    assert np.all((rf > 0.6) & (rf < 1.6)) and np.all((re > 0.6) & (re < 1.6)), (rf, re)
    # no bias beyond the scatter: mean error within 4 standard errors
    assert np.all(np.abs(fs.mean(0) - truth.f_hz) < 4 * crb.f_std / np.sqrt(60))


def test_scales_with_noise_and_number_of_frfs():
    truth = heavy()
    f = F_HEAVY
    a = cramer_rao(f, truth, "accelerance", noise_level=0.01)
    b = cramer_rao(f, truth, "accelerance", noise_level=0.03)
    np.testing.assert_allclose(b.f_std, 3 * a.f_std, rtol=1e-10)
    np.testing.assert_allclose(b.eta_std, 3 * a.eta_std, rtol=1e-10)
    np.testing.assert_allclose(b.cov, 9 * a.cov, rtol=1e-8, atol=1e-14 * np.abs(a.cov).max())
    # an explicit noise_std equals the level form
    sig = noise_std_from_level(f, truth, 0.01, "accelerance")
    c = cramer_rao(f, truth, "accelerance", sig)
    np.testing.assert_allclose(c.f_std, a.f_std, rtol=1e-12)
    # scalar noise_std: one FRF measured twice (two identical rows) halves the variance
    one = _subset(truth, ["1Z+"], ["1Z+"])
    two = one.replace(residues=np.repeat(one.residues, 2, axis=1), response=["1Z+", "1Z+"],
                      shapes=None, dofs=None)
    s1 = cramer_rao(f, one, "accelerance", 1e-3)
    s2 = cramer_rao(f, two, "accelerance", 1e-3)
    np.testing.assert_allclose(s2.f_std, s1.f_std / np.sqrt(2), rtol=1e-8)
    np.testing.assert_allclose(s2.eta_std, s1.eta_std / np.sqrt(2), rtol=1e-8)


def test_nuisance_parameters_only_increase_the_bound():
    """SDOF receptance: the bound with the modal constant and eta free is at least the
    known-A, known-eta bound ``1 / sqrt(sum_l |dH/d omega_r|^2 / (sigma^2 / 2))`` written
    out directly, and (symmetric resonance, weak coupling) within 2x of it.
    """
    from ematk.modal import make_modes

    t = make_modes([100.0], np.array([[1.0]]), eta=[0.02])
    df = 0.05
    f = np.arange(60.0, 140.0, df)
    sig = 1e-9
    crb = cramer_rao(f, t, "receptance", sig, lower_residual=False, upper_residual=False)
    w = 2 * np.pi * f
    wr = 2 * np.pi * 100.0
    A = t.residues[0, 0, 0]
    # known A and eta: dH/d omega_r = -2 omega_r (1 + i eta) A / D^2
    D = wr**2 * (1 + 0.02j) - w**2
    info = np.sum(np.abs(2 * wr * (1 + 0.02j) * A / D**2) ** 2) / (sig**2 / 2)
    f_std_known = 1 / np.sqrt(info) / (2 * np.pi)
    assert f_std_known <= crb.f_std[0] < 2 * f_std_known, (f_std_known, crb.f_std)


def test_errors_name_the_problem():
    truth = heavy()
    with pytest.raises(DataError, match="exactly one"):
        cramer_rao(F_HEAVY, truth, "accelerance")
    with pytest.raises(DataError, match="exactly one"):
        cramer_rao(F_HEAVY, truth, "accelerance", 1.0, noise_level=0.01)
    with pytest.raises(DataError, match="shape"):
        cramer_rao(F_HEAVY, truth, "accelerance", np.ones(4))
    with pytest.raises(DataError, match="> 0"):
        cramer_rao(F_HEAVY, truth, "accelerance", 0.0)
    with pytest.raises(DataError, match="kind"):
        cramer_rao(F_HEAVY, truth, "velocity", 1.0)
    with pytest.raises(DataError, match="residues"):
        cramer_rao(F_HEAVY, truth.replace(residues=None), "accelerance", 1.0)
    with pytest.raises(FitError, match="lines"):
        cramer_rao(F_HEAVY[:5], truth, "accelerance", 1.0)
    assert KIND_POWER["accelerance"] == 2


def test_noise_std_from_level_is_the_synthetic_noise():
    """The bound's noise convention against the noise ``synthetic_frf`` actually adds:
    E|n|^2 = sigma^2 per FRF (complex), each of Re and Im sigma^2 / 2, independent."""
    truth = heavy()
    f = F_HEAVY
    sig = noise_std_from_level(f, truth, 0.01, "mobility")
    clean = synthetic_frf(f, truth, kind="mobility").data
    n = np.stack([synthetic_frf(f, truth, kind="mobility", noise=0.01, seed=900 + k).data - clean
                  for k in range(30)])  # (30, n_f, n_out, n_in)
    m = n.shape[0] * n.shape[1]  # 20 430 samples per FRF: the variance to +-0.7 % (1 sigma)
    np.testing.assert_allclose(np.mean(np.abs(n) ** 2, axis=(0, 1)) / sig**2, 1.0, atol=0.025)
    np.testing.assert_allclose(np.mean(n.real**2, axis=(0, 1)) / sig**2, 0.5, atol=0.02)
    np.testing.assert_allclose(np.mean(n.imag**2, axis=(0, 1)) / sig**2, 0.5, atol=0.02)
    corr = np.mean(n.real * n.imag, axis=(0, 1)) / sig**2
    assert np.all(np.abs(corr) < 4 * 0.5 / np.sqrt(m)), corr
