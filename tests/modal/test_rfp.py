"""Rational fraction polynomial and global RFP on synthetic FRFs with known modes.

Noise is circular complex Gaussian with a standard deviation of the given
fraction of each FRF's RMS (in the FRF's own kind).  By default ``rfp`` /
``global_rfp`` refine the linear RFP poles by maximum likelihood
(``refine=True``, variable-projection LM of ``lsfd_arrays``).

Accuracy criterion (the issue's "f within 5e-4, eta within 3 % at 1 % noise
for every mode with a peak above the noise"), made principled with the
Cramér-Rao bound (``conftest.crb``, :func:`ematk.modal.crb.cramer_rao`, for
the FRFs the estimator uses: the driving point 1Z+/1Z+ for ``rfp``, all
three for ``global_rfp``): the target is asserted for every mode where the
data allow it -- the tolerance is at least ``ATTAIN_FACTOR = 4`` bound
standard deviations -- and for every mode the error must stay within
``EFFICIENT_FACTOR = 4.5`` bound standard deviations (an efficient
estimator).  Modes below "attainable" in these cases (no estimator can
meet the target there with confidence): separated system, rfp, the 300 Hz
mode in receptance and mobility (both grids) and in accelerance on the
log grid (grfp: receptance on the log grid); heavy-damping system, rfp:
mode 3 (eta 0.2; CRB sigma_f/f = 9.2e-4 mobility, 3.8e-4 accelerance) and
mode 2 in mobility (1.6e-4); grfp: mode 3 in mobility (1.9e-4).  Measured
rms error / CRB over 30 draws (heavy system, test_efficient_over_draws):
refined rfp 0.76-1.16, refined grfp 0.82-1.34; the linear RFP
(``refine=False``) reaches 3.0 in eta of the eta-0.2 mode.  Over all the
per-draw cases below the largest error is 2.9 bound standard deviations.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import (
    PHI3,
    assert_std_matches_scatter,
    assert_target_or_efficient,
    attainable,
    close_pair,
    crb,
    heavy,
    rel_err,
    separated,
)

from ematk import FRF
from ematk.errors import FitError
from ematk.modal import (
    forsythe,
    global_rfp,
    lambda2_from_f_eta,
    make_modes,
    rfp,
    synthetic_frf,
)

F_SEP = np.linspace(50.0, 400.0, 701)  # grid starting at 50 Hz
KINDS = ("receptance", "mobility", "accelerance")


def fast(fn, *args, **kw):
    """An estimator call without the jackknife (accuracy tests do not use the std)."""
    return fn(*args, n_groups=0, **kw)


def errors(table, truth, attr="eta"):
    """Relative errors of f and ``attr`` in the truth's mode order."""
    pairs = sorted(table.pair(truth), key=lambda p: p[1])
    assert len(pairs) == truth.n_modes, (table.f_hz, truth.f_hz)
    ia = [i for i, _ in pairs]
    ib = [j for _, j in pairs]
    ef = rel_err(table.f_hz[ia], truth.f_hz[ib])
    ed = rel_err(getattr(table, attr)[ia], getattr(truth, attr)[ib])
    return ef, ed


# ------------------------------------------------------------------ basics
def test_forsythe_orthonormal_and_recurrence():
    rng = np.random.default_rng(0)
    x = np.sort(rng.uniform(-1, 1, 200))
    w = rng.uniform(0.5, 2.0, 200)
    q, a, b = forsythe(x, w, 12)
    gram = q.T @ (w[:, None] * q)
    assert np.allclose(gram, np.eye(13), atol=1e-12)
    # three-term recurrence reproduces the next polynomial
    for k in range(1, 12):
        lhs = x * q[:, k]
        rhs = b[k + 1] * q[:, k + 1] + a[k] * q[:, k] + b[k] * q[:, k - 1]
        assert np.allclose(lhs, rhs, atol=1e-10)
    # symmetric variant: orthonormal over the mirrored set, parity of k
    xp = np.linspace(0.1, 1.0, 100)
    qs, as_, _ = forsythe(xp, np.ones(100), 9, symmetric=True)
    assert np.all(as_ == 0)
    full = np.vstack([qs, qs * (-1.0) ** np.arange(10)])  # q_k(-x) = (-1)^k q_k(x)
    assert np.allclose(full.T @ full, 2 * np.eye(10), atol=1e-12)


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("damping", ["hysteretic", "viscous"])
def test_exact_recovery_without_noise(kind, damping):
    truth = separated(damping)
    frf = synthetic_frf(F_SEP, truth, kind=kind)
    for tab in (fast(rfp, frf, n_modes=3, damping=damping, response="2Z+", reference="1Z+"),
                fast(global_rfp, frf, n_modes=3, damping=damping)):
        ef, ed = errors(tab, truth, "eta" if damping == "hysteretic" else "zeta")
        assert ef.max() < 1e-9 and ed.max() < 1e-7, (ef, ed)
        assert tab.damping == damping
        assert tab.synthesis_error < 1e-8
    # residues of the global fit are the truth's
    tab = fast(global_rfp, frf, n_modes=3, damping=damping)
    assert np.allclose(tab.residues, truth.residues, rtol=1e-6, atol=1e-9 * np.abs(truth.residues).max())


def test_nonuniform_grid_and_out_of_band_modes():
    # modes at 60 (below the band), 100, 180, 300, 520 Hz (above); band 80..400 Hz
    phi = np.array([[0.7, 1.0, 0.8, 0.5, 0.9], [1.0, 0.6, -0.7, 1.0, -0.4], [0.2, 0.3, 0.9, -0.8, 1.0]])
    truth = make_modes([60.0, 100.0, 180.0, 300.0, 520.0], phi, eta=[0.02, 0.01, 0.03, 0.05, 0.02])
    f = np.geomspace(80.0, 400.0, 600)
    frf = synthetic_frf(f, truth, kind="accelerance", noise=0.0)
    inband = truth.select([1, 2, 3])
    # residual (extra numerator) terms alone absorb the out-of-band modes
    # approximately: the 60 Hz mode is strong and only 20 Hz below the band
    tab = fast(global_rfp, frf, n_modes=3, n_residual=2, n_extra=0)
    ef, ed = errors(tab, inband)
    assert ef.max() < 3e-3 and ed.max() < 0.02, (ef, ed)
    assert ef.max() > 1e-4  # measured 0.17 % / 1 %: the approximation is visible
    assert tab.lower_residual is not None and tab.upper_residual is not None
    # two extra model modes capture them exactly (poles outside the band are dropped)
    tab = fast(global_rfp, frf, n_modes=3, n_extra=2)
    ef, ed = errors(tab, inband)
    assert ef.max() < 1e-9 and ed.max() < 1e-8, (ef, ed)
    # too many extra modes: the energy criterion still keeps the physical ones
    tab = fast(global_rfp, frf, n_modes=3, n_extra=4)
    ef, ed = errors(tab, inband)
    assert ef.max() < 1e-9 and ed.max() < 1e-8, (ef, ed)


# ------------------------------------------------------ accuracy with noise
@pytest.mark.parametrize("grid", ["uniform_from_50hz", "log_spaced"])
@pytest.mark.parametrize("kind", KINDS)
def test_separated_modes_1pct_noise(kind, grid):
    """Target where attainable (CRB), within 4.5 CRB stds everywhere (measured max 2.7)."""
    truth = separated()
    f = F_SEP if grid == "uniform_from_50hz" else np.geomspace(50.0, 400.0, 600)
    b_rfp = crb(truth, f, kind, 0.01, ("1Z+", "1Z+"))
    b_grfp = crb(truth, f, kind, 0.01)
    # the 300 Hz mode (eta 0.05) is out of reach of the driving point alone except in
    # accelerance on the uniform grid (module docstring); the others always in reach
    assert np.all(attainable(b_rfp)[:2]) and np.all(attainable(b_grfp)[:2])
    for seed in range(3):
        frf = synthetic_frf(f, truth, kind=kind, noise=0.01, seed=seed)
        for tab, bound in ((fast(rfp, frf, n_modes=3, response="1Z+", reference="1Z+"), b_rfp),
                           (fast(global_rfp, frf, n_modes=3), b_grfp)):
            assert tab.extra["refined"], tab.extra["refine_note"]
            ef, ed = errors(tab, truth)
            assert_target_or_efficient(ef, ed, bound)
            # residual = the noise: 1 % of the RMS of each FRF
            assert 0.009 < tab.synthesis_error < 0.011


def test_close_modes_1pct_apart():
    truth = close_pair()
    f = np.linspace(150.0, 400.0, 1001)
    b_rfp = crb(truth, f, "accelerance", 0.01, ("1Z+", "1Z+"))
    b_grfp = crb(truth, f, "accelerance", 0.01)
    assert np.all(attainable(b_rfp)) and np.all(attainable(b_grfp))
    for seed in range(3):
        frf = synthetic_frf(f, truth, kind="accelerance", noise=0.01, seed=seed)
        for tab, bound in ((fast(rfp, frf, n_modes=3, response="1Z+", reference="1Z+"), b_rfp),
                           (fast(global_rfp, frf, n_modes=3), b_grfp)):
            ef, ed = errors(tab, truth)
            assert ef.max() < 5e-4 and ed.max() < 0.03, (ef, ed)
            assert_target_or_efficient(ef, ed, bound)
        # global fit separates the shapes of the pair
        g = fast(global_rfp, frf, n_modes=3)
        pairs = g.pair(truth)
        mac = g.mac(truth)
        assert min(mac[i, j] for i, j in pairs) > 0.999


@pytest.mark.parametrize("kind", ["mobility", "accelerance"])
def test_heavy_damping(kind):
    """eta 0.1/0.15/0.2: target where attainable, else within 4.5 CRB stds (measured max 2.3)."""
    truth = heavy()
    f = np.linspace(20.0, 700.0, 681)
    b_rfp = crb(truth, f, kind, 0.01, ("1Z+", "1Z+"))
    b_grfp = crb(truth, f, kind, 0.01)
    # which modes the data put within reach (module docstring)
    expect_rfp = [True, False, False] if kind == "mobility" else [True, True, False]
    expect_grfp = [True, True, False] if kind == "mobility" else [True, True, True]
    assert list(attainable(b_rfp)) == expect_rfp, b_rfp.f_rel_std
    assert list(attainable(b_grfp)) == expect_grfp, b_grfp.f_rel_std
    for seed in range(3):
        frf = synthetic_frf(f, truth, kind=kind, noise=0.01, seed=seed)
        tab = fast(global_rfp, frf, n_modes=3)
        ef, ed = errors(tab, truth)
        assert_target_or_efficient(ef, ed, b_grfp)
        t1 = rfp(frf, n_modes=3, response="1Z+", reference="1Z+")
        ef, ed = errors(t1, truth)
        assert_target_or_efficient(ef, ed, b_rfp)
        # the reported (ML) standard deviations cover the errors and are close to the bound
        pairs = sorted(t1.pair(truth), key=lambda p: p[1])
        for i, j in pairs:
            assert abs(t1.f_hz[i] - truth.f_hz[j]) < 4 * t1.f_std[i], (t1.f_hz, t1.f_std)
        ia = [i for i, _ in pairs]
        assert np.all(np.abs(t1.f_std[ia] / b_rfp.f_std - 1) < 0.3), t1.f_std[ia] / b_rfp.f_std


@pytest.mark.parametrize("kind", ["mobility", "accelerance"])
def test_efficient_over_draws(kind):
    """rms error over 30 draws / CRB, heavy-damping system, 1 % noise.

    Measured (seeds 200-229), f / eta per mode:
    mobility rfp 0.86 0.80 1.05 / 1.13 1.11 0.82, grfp 0.92 0.85 0.98 / 0.88 1.29 1.09;
    accelerance rfp 1.16 1.13 0.76 / 0.96 0.86 0.92, grfp 0.86 1.34 1.06 / 0.93 0.82 1.14.
    Linear RFP (refine=False) for comparison: mobility rfp eta of mode 3 2.98,
    grfp 2.89; accelerance rfp 1.52, grfp 1.74.  30 draws estimate the rms
    to +-13 % (1 sigma): the limit 1.5 is the brief's "~1.5" for an efficient
    estimator.
    """
    truth = heavy()
    f = np.linspace(20.0, 700.0, 681)
    for meth, bound in (("rfp", crb(truth, f, kind, 0.01, ("1Z+", "1Z+"))), ("grfp", crb(truth, f, kind, 0.01))):
        fs, es = [], []
        for seed in range(30):
            frf = synthetic_frf(f, truth, kind=kind, noise=0.01, seed=200 + seed)
            if meth == "rfp":
                tab = fast(rfp, frf, n_modes=3, response="1Z+", reference="1Z+")
            else:
                tab = fast(global_rfp, frf, n_modes=3)
            assert tab.extra["refined"], tab.extra["refine_note"]
            fs.append(tab.f_hz)
            es.append(tab.eta)
        rf = np.sqrt(np.mean((np.array(fs) - truth.f_hz) ** 2, axis=0)) / bound.f_std
        re = np.sqrt(np.mean((np.array(es) - truth.eta) ** 2, axis=0)) / bound.eta_std
        assert np.all(rf < 1.5) and np.all(re < 1.5), (meth, rf, re)
        assert np.all(rf > 0.6) and np.all(re > 0.6), (meth, rf, re)  # not better than the bound
        # every mode, attainable or not: the draws meeting the target are at least as many
        # as an unbiased Gaussian estimator at 1.5 x the bound would give, less 3 binomial
        # sigmas (e.g. the mobility eta-0.2 mode, target = 0.55 bound sigmas in f: >= 2 of 30)
        ef = np.abs(np.array(fs) / truth.f_hz - 1)
        ed = np.abs(np.array(es) / truth.eta - 1)
        for err, tol, rel_std in ((ef, 5e-4, bound.f_rel_std), (ed, 0.03, bound.eta_rel_std)):
            p = np.array([math.erf(tol / (1.5 * sd * math.sqrt(2.0))) for sd in rel_std])
            need = 30 * p - 3 * np.sqrt(30 * p * (1 - p))
            assert np.all(np.sum(err < tol, axis=0) >= need), (meth, np.sum(err < tol, axis=0), need)


def test_viscous_model_on_viscous_data():
    """Viscous model (zeta) on viscous data; CRB of the viscous model (all attainable)."""
    truth = separated("viscous")
    b_rfp = crb(truth, F_SEP, "accelerance", 0.01, ("1Z+", "1Z+"))
    b_grfp = crb(truth, F_SEP, "accelerance", 0.01)
    assert np.all(attainable(b_rfp, attr="zeta")) and np.all(attainable(b_grfp, attr="zeta"))
    for seed in range(3):
        frf = synthetic_frf(F_SEP, truth, kind="accelerance", noise=0.01, seed=seed)
        for tab, bound in ((fast(global_rfp, frf, n_modes=3, damping="viscous"), b_grfp),
                           (fast(rfp, frf, n_modes=3, damping="viscous", response="1Z+", reference="1Z+"),
                            b_rfp)):
            assert tab.extra["refined"], tab.extra["refine_note"]
            ef, ez = errors(tab, truth, "zeta")
            assert ef.max() < 5e-4 and ez.max() < 0.03, (ef, ez)
            assert_target_or_efficient(ef, ez, bound, attr="zeta")
            en = rel_err(np.sort(tab.f_n_hz), truth.f_n_hz)
            assert en.max() < 5e-4
            assert np.all(en < 4.5 * bound.f_n_std / truth.f_n_hz)


@pytest.mark.parametrize("noise,f_tol,eta_tol", [(0.005, 2e-4, 0.015), (0.05, 1e-3, 0.05)])
def test_noise_levels(noise, f_tol, eta_tol):
    """Fixed tolerances as before; every mode also within 4.5 CRB stds (measured max 2.7)."""
    truth = separated()
    bound = crb(truth, F_SEP, "accelerance", noise)
    assert np.all(attainable(bound, f_tol, eta_tol))
    for seed in range(3):
        frf = synthetic_frf(F_SEP, truth, kind="accelerance", noise=noise, seed=seed)
        ef, ed = errors(fast(global_rfp, frf, n_modes=3), truth)
        assert ef.max() < f_tol and ed.max() < eta_tol, (ef, ed)
        assert_target_or_efficient(ef, ed, bound, f_tol=f_tol, eta_tol=eta_tol)


# --------------------------------------------------------- uncertainty
@pytest.mark.parametrize("method", ["rfp", "grfp", "rfp_linear", "grfp_linear"])
def test_std_matches_scatter_over_draws(method):
    """Reported f_std / eta_std vs the scatter over 40 draws, within a factor 2.

    Refined (default): the ML covariance; linear (refine=False): the ML
    covariance plus the distance to the ML poles (linear_uncertainty).  Measured ratio (median reported std /
    scatter) f / eta per mode: rfp 0.83 0.97 1.00 / 0.81 0.89 1.00, grfp
    0.94 1.22 1.02 / 0.92 1.03 0.93; rfp_linear 1.01 0.91 1.07 / 1.11 0.81
    1.03, grfp_linear 1.13 1.00 1.02 / 1.04 0.92 0.89.
    """
    truth = separated()
    f = np.linspace(50.0, 400.0, 501)
    refine = not method.endswith("_linear")
    fs, es, fstd, estd = [], [], [], []
    for seed in range(40):
        frf = synthetic_frf(f, truth, kind="accelerance", noise=0.01, seed=1000 + seed)
        if method.startswith("rfp"):
            tab = rfp(frf, n_modes=3, response="1Z+", reference="1Z+", refine=refine)
        else:
            tab = global_rfp(frf, n_modes=3, refine=refine)
        assert tab.n_modes == 3
        assert tab.extra["refined"] is refine
        fs.append(tab.f_hz)
        es.append(tab.eta)
        fstd.append(tab.f_std)
        estd.append(tab.eta_std)
    # within a factor 2 of the scatter
    assert_std_matches_scatter(fs, fstd)
    assert_std_matches_scatter(es, estd)


def test_refinement_falls_back_to_linear_poles(monkeypatch):
    """A numerical failure of the selection falls back to the fixed-order ML update; a failed or
    implausible update keeps the linear RFP poles (with the linear-estimator standard deviations)."""
    import importlib

    from ematk.modal import rational

    lsfd_mod = importlib.import_module("ematk.modal.lsfd")  # the package's lsfd is the function
    sel_mod = importlib.import_module("ematk.modal.selection")

    truth = separated()
    frf = synthetic_frf(F_SEP, truth, kind="accelerance", noise=0.01, seed=5)
    lin = rfp(frf, n_modes=3, response="1Z+", reference="1Z+", refine=False)
    assert lin.extra["refined"] is False and lin.method == "rfp"
    assert np.all(np.isfinite(lin.f_std) & (lin.f_std > 0))  # linear_uncertainty
    assert np.all(lin.extra["snr"] > 6) and not np.any(lin.extra["pair"])
    ml = rfp(frf, n_modes=3, response="1Z+", reference="1Z+")
    assert ml.extra["refined"] is True and ml.method == "rfp" and ml.extra["refine_note"] == ""
    np.testing.assert_allclose(ml.extra["rfp_f_hz"], lin.f_hz, rtol=1e-12)
    assert not np.allclose(ml.lambda2, lin.lambda2, rtol=1e-9)

    def linalg_boom(*args, **kwargs):
        raise np.linalg.LinAlgError("singular on purpose")

    monkeypatch.setattr(sel_mod, "select_modes", linalg_boom)
    fb = rfp(frf, n_modes=3, response="1Z+", reference="1Z+")  # the fixed-order update
    assert fb.extra["refined"] is True and fb.n_modes == 3
    np.testing.assert_allclose(fb.f_hz, ml.f_hz, rtol=1e-5)
    # a pole update that moves a pole by more than MAX_SHIFT_STD stds is rejected
    monkeypatch.setattr(rational, "MAX_SHIFT_STD", 1e-3)
    tab = rfp(frf, n_modes=3, response="1Z+", reference="1Z+")
    assert tab.extra["refined"] is False and "standard deviations" in tab.extra["refine_note"]
    np.testing.assert_allclose(tab.lambda2, lin.lambda2, rtol=1e-12)
    np.testing.assert_allclose(tab.f_std, lin.f_std, rtol=1e-12)
    monkeypatch.setattr(rational, "MAX_SHIFT_STD", 10.0)

    # a FitError of the update is reported, not raised
    def boom(*args, **kwargs):
        raise FitError("diverged on purpose")

    monkeypatch.setattr(lsfd_mod, "lsfd_arrays", boom)
    tab = global_rfp(frf, n_modes=3, n_groups=0)
    assert tab.extra["refined"] is False and "diverged on purpose" in tab.extra["refine_note"]
    np.testing.assert_allclose(tab.lambda2, fast(global_rfp, frf, n_modes=3, refine=False).lambda2, rtol=1e-12)


# ------------------------------------------------------------- errors
def test_rfp_rejects_matrix_and_short_band():
    truth = separated()
    frf = synthetic_frf(F_SEP, truth, kind="accelerance")
    with pytest.raises(FitError, match="one FRF"):
        rfp(frf, n_modes=3)
    with pytest.raises(FitError):
        rfp(frf, band=(99.0, 101.0), n_modes=3, response="1Z+", reference="1Z+")


def test_default_n_modes_from_peaks_and_measured_like_extra_poles():
    truth = separated()
    frf = synthetic_frf(F_SEP, truth, kind="accelerance", noise=0.01, seed=3)
    tab = global_rfp(frf)  # modes counted from the CMIF peaks
    assert tab.n_modes == 3
    tab2 = global_rfp(frf, n_modes=3, n_extra=3)
    ef, ed = errors(tab2, truth)
    assert ef.max() < 5e-4 and ed.max() < 0.03


def test_zero_hz_line_and_kind_conversion():
    truth = separated()
    f = np.linspace(0.0, 400.0, 801)  # includes 0 Hz: dropped for the receptance form
    frf = synthetic_frf(f, truth, kind="accelerance")
    tab = global_rfp(frf, band=(40.0, 400.0), n_modes=3)
    ef, ed = errors(tab, truth)
    assert ef.max() < 1e-8 and ed.max() < 1e-6
    rec = FRF(frf.f[1:], frf.to_kind("receptance").data[1:], frf.response, frf.reference, kind="receptance")
    tab_r = global_rfp(rec, band=(40.0, 400.0), n_modes=3)
    assert np.allclose(tab_r.lambda2, tab.lambda2, rtol=1e-8)
    assert PHI3.shape == (3, 3)


def test_poles_within_one_line_are_merged_keeping_the_better_fit():
    """One mode whose frequency differs by 0.6 line between FRFs (roving-mass-like).

    FRFs 1, 2 have the 300 Hz mode at 300.0 Hz, FRF 3 at 300.6 Hz (1 Hz
    lines).  Without merging, global RFP returned 180 / 300 / 300.6 Hz and
    skipped the 100 Hz mode; the pair is now merged (keeping 300.0 Hz, the
    better fit of the three FRFs) before the strongest modes are chosen.
    """
    from ematk.modal import rational
    from ematk.modal.peaks import prepare

    f = np.arange(50.0, 400.0, 1.0)
    t1 = make_modes([100.0, 180.0, 300.0], PHI3, eta=[0.01, 0.01, 0.002])
    t2 = make_modes([100.0, 180.0, 300.6], PHI3, eta=[0.01, 0.01, 0.002])
    d = np.concatenate([synthetic_frf(f, t1, kind="accelerance", noise=0.002, seed=1).data[:, :2, :1],
                        synthetic_frf(f, t2, kind="accelerance", noise=0.002, seed=2).data[:, 2:, :1]], axis=1)
    frf = FRF(f, d, ["1Z+", "2Z+", "3Z+"], ["1Z+"], kind="accelerance")
    tab = global_rfp(frf, None, 3, refine=False)  # the merge acts on the linear RFP poles
    assert rel_err(np.sort(tab.f_hz), t1.f_hz).max() < 1e-5, tab.f_hz
    # the ML fit of the selection (n_modes=3: at most 3 modes) fits one common pole to the
    # inconsistent FRFs; FRF 3 (300.6 Hz) has the largest residual and the least weight, so the
    # pole is the 300.0 Hz of FRFs 1-2 (measured 299.99999995; the fixed-order update gave
    # 300.025); 100 and 180 Hz move < 2e-5
    ml = np.sort(global_rfp(frf, None, 3).f_hz)
    assert ml.size == 3 and rel_err(ml[:2], t1.f_hz[:2]).max() < 2e-5 and 299.99 < ml[2] < 300.1, ml
    # the merge itself, on the known poles
    prep = prepare(frf, None, "receptance")
    H = prep.data.reshape(prep.f.size, -1)
    lam2 = np.append(t1.lambda2, t2.lambda2[2])
    lam2 = lam2[np.argsort(lam2.real)]
    merged = rational._merge_close(lam2, prep.omega, H, prep.weight, "hysteretic")
    np.testing.assert_allclose(merged, t1.lambda2, rtol=1e-12)
    # poles two lines apart are both kept (they can be two modes)
    lam2 = np.append(t1.lambda2, lambda2_from_f_eta(302.0, 0.002))
    lam2 = lam2[np.argsort(lam2.real)]
    assert rational._merge_close(lam2, prep.omega, H, prep.weight, "hysteretic").size == 4


def test_grfp_measured_fig4_no_split_pair():
    """Simulated Fig. 4 set, 20-1000 Hz, 3 modes: one pole per mode (once split into 872.85 + 873.65 Hz)."""
    from pathlib import Path

    from ematk.io import read_frf

    frf = read_frf(Path(__file__).resolve().parents[2] / "measurements" / "beam_fig4_frf.uff")
    tab = global_rfp(frf, (20.0, 1000.0), 3)
    f = np.sort(tab.f_hz)
    assert f.size == 3
    assert np.all(np.diff(f) > 1.0), f  # 1 Hz lines
    import json

    truth = json.loads((Path(__file__).resolve().parents[2] / "measurements" / "truth.json").read_text())
    f_true = np.asarray(truth["modes_bare_structure"]["f_hz"])
    f_860 = f_true[np.argmin(np.abs(f_true - 870.0))]  # the well-separated mode below 1 kHz (860.2 Hz)
    assert np.sum(np.abs(f - f_860) < 2.0) == 1, (f, f_860)
