"""Isolator identification on data of another model (issue 14): builder choices, law choice,
adequacy on Timoshenko/fractional data, the window's finite-record floor, the sandwich covariance.

The test data come from the FE model with Timoshenko theory and a fractional law on a fine mesh
(48 elements) with the supports 1 mm off the declared positions; the identification model is the
exact Euler solver (paper mode) or the FE fallback on a coarser mesh (16 elements).  A short band
(30-500 Hz, 4 Hz lines, two channels) keeps every fit to a few seconds.
"""

from __future__ import annotations

import numpy as np
import pytest

from ematk import FRF
from ematk.beam import BeamSystem, FractionalLaw, law_setup, timoshenko
from ematk.beam.components import Beam
from ematk.beam.fe import fe_frf_array
from ematk.update._blas import single_blas_thread
from ematk.update.covariance import honest_covariance, line_clusters, sandwich_covariance
from ematk.update.identification import identify_supports
from ematk.update.isolator import IsolatorBuilder, _exact_is_general, select_lines
from ematk.update.noise import leakage_relative, leakage_variance

L = 0.9144
X_DECL = (0.05, L - 0.05)
X_TRUE = (0.051, L - 0.051)
X_FORCE = 0.0
X_RESP = (0.1, 0.6)
F = np.arange(30.0, 500.0, 4.0)
N_AVG = 8
BEAM = Beam.paper()
K0 = 40.0 * BEAM.flexural_stiffness_scale
TRUE_LAW = FractionalLaw(K0, 1.6, 2.0e-4, 0.45)


def _truth(f=F):
    _, sup = law_setup(TRUE_LAW, 7.0, 45.0, BEAM, X_TRUE)
    sysm = BeamSystem(BEAM, sup, theory=timoshenko())
    with single_blas_thread():  # batched tiny solves: BLAS threads only thrash on a loaded machine
        return np.asarray(fe_frf_array(sysm, f, [X_FORCE], list(X_RESP), n_elements=48, kind="accelerance"))


def _noisy(h, seed, rel=0.004):
    """FRF with complex noise of the H1 floor for coherence g2 (``rel`` per component)."""
    rng = np.random.default_rng(seed)
    n_eff = N_AVG - 2
    g2 = 1.0 / (1.0 + 2 * n_eff * rel**2)
    noise = rel * np.abs(h) * (rng.standard_normal(h.shape) + 1j * rng.standard_normal(h.shape))
    return h + noise, np.full(h.shape, g2)


def _frf(data, coh):
    nodes = {1: [X_FORCE, 0, 0], 3: [X_RESP[0], 0, 0], 6: [X_RESP[1], 0, 0]}
    return FRF(F, data, ["3Z+", "6Z+"], ["1Z+"], kind="accelerance", coherence=coh,
               metadata={"averages": N_AVG, "nodes": nodes})


@pytest.fixture(scope="module")
def data():
    h = _truth()
    d, coh = _noisy(h, 3)
    return _frf(d, coh)


def test_paper_model_on_timoshenko_fractional_data_is_not_adequate(data):
    res = identify_supports(data, theory="euler", support_law="hysteretic", fixed_positions=True,
                            x_supports=X_DECL, n_starts=4)
    assert res.support_law == "hysteretic" and res.beam_theory == "euler"
    assert res.adequate is False
    assert res.update.chi2_reduced > 3.0
    assert res.report().startswith("WARNING: model not adequate")


def test_sound_model_recovers_the_curve_and_positions(data):
    res = identify_supports(data, theory="timoshenko", support_law="fractional", x_supports=X_DECL, n_elements=16,
                            n_starts=4)
    assert res.adequate is True, res.adequacy["reasons"]
    # the positions move from the declared ones towards the true ones (1 mm inward)
    assert abs(res.x_supports_m[0] - X_TRUE[0]) < 0.5e-3
    assert abs(res.x_supports_m[1] - X_TRUE[1]) < 0.5e-3
    # the identified storage stiffness is within 3 of its stated standard deviations of the truth along the
    # whole curve (one draw; a simultaneous statement).  Measured with the exact solver: |z| <= 2.0, relative
    # error 3e-4; with the diagonal-only covariance combination of before: |z| up to 5.4.
    curve = res.support_curve
    f_c = np.asarray(curve["f_hz"])
    kb_true = TRUE_LAW.k(2 * np.pi * f_c).real / BEAM.flexural_stiffness_scale
    lo, hi = np.asarray(curve["kbar_ci95"]).T
    z = (np.asarray(curve["kbar"]) - kb_true) / ((hi - lo) / (2 * 1.959964))
    assert np.max(np.abs(z)) < 3.0
    rel = np.abs(np.asarray(curve["kbar"]) - kb_true) / kb_true
    assert rel.max() < 3e-3


def test_auto_prefers_a_frequency_dependent_law_on_fractional_data(data):
    res = identify_supports(data, theory="timoshenko", support_law="auto", candidates=("hysteretic", "fractional"),
                            x_supports=X_DECL, n_elements=16, n_starts=4, adequacy=False)
    scores = {s["law"]: s for s in res.law_scores}
    assert set(scores) == {"hysteretic", "fractional"}
    assert scores["fractional"]["bic"] < scores["hysteretic"]["bic"]
    assert res.support_law == "fractional" and scores["fractional"]["chosen"]
    d = res.to_dict()
    for key in ("support_law", "beam_theory", "adequate", "adequacy", "x_supports_m", "params", "law_scores",
                "support_curve", "iso10846"):
        assert key in d


def test_builder_matches_the_fe_truth_at_the_true_values():
    b = IsolatorBuilder(x_force=[X_FORCE], x_response=list(X_RESP), theory="timoshenko", law="fractional",
                        x_supports=X_DECL, n_elements=48)
    vals = {"kbar": 40.0, "d": 1.6, "tau": 2.0e-4, "alpha": 0.45, "R": 7.0, "theta": 45.0,
            "x1": X_TRUE[0], "x2": X_TRUE[1]}
    h = b(vals, F)
    ref = _truth()
    # the same FE mesh (FE fallback) to rounding, or the exact (dynamic stiffness) solver to the 48-element
    # mesh's discretisation error below 500 Hz
    tol = 2e-3 if _exact_is_general() else 1e-9
    assert np.max(np.abs(h - ref) / np.abs(ref)) < tol
    J, names = b.law_jacobian(["kbar", "d", "tau", "alpha", "R"])
    assert names == ["k0", "d", "tau", "alpha", "gamma0"]
    assert J[0, 0] == pytest.approx(BEAM.flexural_stiffness_scale)
    assert np.all(J[4] == 0)


def test_select_lines_keeps_every_peak():
    h = _truth(np.arange(30.0, 500.0, 1.0))
    f = np.arange(30.0, 500.0, 1.0)
    m = select_lines(f, h, 200)
    assert m.sum() < 0.6 * f.size
    mag = np.abs(h).sum(axis=(1, 2))
    from scipy.signal import find_peaks

    peaks, _ = find_peaks(20 * np.log10(mag), prominence=3.0)
    assert np.all(m[peaks])


def test_leakage_floor_is_the_window_envelope_at_the_record_end():
    f = np.arange(0.0, 100.0, 1.0)  # T = 1 s
    assert leakage_relative(f, 0.2) == pytest.approx(np.exp(-5.0))
    assert leakage_relative(f, None) == 0.0
    v = leakage_variance(np.array([3 + 4j]), 0.01)
    assert v[0] == pytest.approx(0.5 * 1e-4 * 25)


def test_sandwich_covers_correlated_errors_where_fisher_does_not():
    """Straight-line fit with AR(1) errors along 'frequency': 95 % intervals over 400 draws.

    The sandwich is not exact with clusters only ~2 correlation lengths long (the blocks' edges cut
    correlated neighbours), but it is much nearer the nominal level than the Fisher covariance.
    """
    rng = np.random.default_rng(0)
    n = 400
    x = np.linspace(-1, 1, n)
    J = np.stack([np.ones(n), x], axis=1)
    lab = line_clusters(x, 24)
    cover_s = cover_f = 0
    n_draw = 400
    for _ in range(n_draw):
        e = np.empty(n)
        e[0] = rng.standard_normal()
        for i in range(1, n):  # AR(1), rho = 0.9: unit-variance whitening assumed, but correlated
            e[i] = 0.9 * e[i - 1] + np.sqrt(1 - 0.81) * rng.standard_normal()
        beta, *_ = np.linalg.lstsq(J, e, rcond=None)
        r = e - J @ beta
        cs, cf = sandwich_covariance(J, r, lab)
        ch = honest_covariance(cs, cf)
        cover_s += abs(beta[1]) <= 1.96 * np.sqrt(ch[1, 1])
        cover_f += abs(beta[1]) <= 1.96 * np.sqrt(cf[1, 1])
    # measured: 78 % (blocks of 17 lines against a correlation length of ~10 lines) against 36 % for Fisher
    assert cover_s / n_draw >= 0.72
    assert cover_f / n_draw < 0.5
    assert cover_s - cover_f > 0.3 * n_draw


def test_paper_model_on_the_committed_measurements_is_not_adequate():
    """measurements/: a Timoshenko FE with fractional mounts off the declared positions, through the
    time-domain hammer chain (engineer vtest).  The paper's model must not pass."""
    from pathlib import Path

    import ematk

    meas = Path(__file__).resolve().parents[2] / "measurements"
    frf = ematk.read_frf(meas / "beam_fig4_frf.uff")
    res = identify_supports(frf, theory="euler", support_law="hysteretic", fixed_positions=True, n_fit_lines=300,
                            global_stage=None, band_split=0)
    assert res.adequate is False
    assert res.update.chi2_reduced > 5.0


def test_candidates_and_sub_bands_on_two_cores_give_the_same_result(data, monkeypatch):
    """The candidate laws after the first and the band-split refits in a forked child: the same numbers."""
    import os

    from ematk.update import parallel

    kw = dict(theory="timoshenko", support_law="auto", candidates=("hysteretic", "viscous", "fractional"),
              x_supports=X_DECL, n_elements=16, n_starts=2, bands="never")
    monkeypatch.setenv("EMATK_WORKERS", "1")
    one = identify_supports(data, parallel_candidates=False, **kw)
    monkeypatch.delenv("EMATK_WORKERS")
    monkeypatch.setattr(parallel, "_others_running", lambda: 0.0)  # an idle core, whatever the load
    forks = []
    orig = parallel.ForkedCall._start

    def start(self):
        orig(self)
        forks.append(self.forked)

    monkeypatch.setattr(parallel.ForkedCall, "_start", start)
    two = identify_supports(data, parallel_candidates=True, **kw)
    if hasattr(os, "fork") and parallel._n_cpus() >= 2:
        assert len(forks) == 2 and all(forks)  # the candidates, and the chosen law's band split
    assert [s["law"] for s in two.law_scores] == [s["law"] for s in one.law_scores]
    for a, b in zip(one.law_scores, two.law_scores):
        assert b["chi2"] == pytest.approx(a["chi2"], rel=1e-12)
    assert two.support_law == one.support_law and two.adequate == one.adequate
    for n, p in one.params.items():
        assert two.params[n]["value"] == pytest.approx(p["value"], rel=1e-12)
        assert two.params[n]["stderr"] == pytest.approx(p["stderr"], rel=1e-9)
    subs1 = one.adequacy["checks"]["band_split"]["sub_bands"]
    subs2 = two.adequacy["checks"]["band_split"]["sub_bands"]
    assert len(subs2) == len(subs1) == 2
    for s1, s2 in zip(subs1, subs2):
        assert (s2["f_min"], s2["f_max"]) == (s1["f_min"], s1["f_max"])
        for k, v in s1["values"].items():
            assert s2["values"][k] == pytest.approx(v, rel=1e-12)
