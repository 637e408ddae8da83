"""The non-parametric ``bands`` support law as an identification candidate (issue 14 items 1, 4).

Data of another model: the FE model (Timoshenko, 48 elements, the law at every line) with a
two-arm generalised Maxwell mount (a smooth curve none of the parametric candidates is) and the
supports 1 mm off the declared positions; the identification model is ematk's exact solver with a
``bands`` law on its own knots (5 a decade).  A short band (30-500 Hz, 4 Hz lines, two channels)
keeps each fit to a few seconds.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from ematk import FRF
from ematk.beam import BeamSystem, HystereticLaw, law_setup, timoshenko
from ematk.beam.components import Beam
from ematk.beam.fe import fe_frf_array
from ematk.beam.laws import MaxwellLaw
from ematk.beam.laws.library import second_difference_penalty
from ematk.errors import UpdateError
from ematk.update._blas import single_blas_thread
from ematk.update.covariance import effective_dof
from ematk.update.identification import default_bands_knots, identify_supports
from ematk.update.isolator import BANDS_CURVATURE_SD, IsolatorBuilder, bands_knots

L = 0.9144
X_DECL = (0.05, L - 0.05)
X_TRUE = (0.051, L - 0.051)
X_RESP = (0.1, 0.6)
F = np.arange(30.0, 500.0, 4.0)
N_AVG = 8
BEAM = Beam.paper()
S = BEAM.flexural_stiffness_scale
# two relaxation arms, loss peaks near 120 Hz and 900 Hz: kbar 40 -> 55 over the band, eta 0.05-0.1
TRUE_LAW = MaxwellLaw(40.0 * S, (8.0 * S, 10.0 * S), (1.0 / (2 * np.pi * 120.0), 1.0 / (2 * np.pi * 900.0)))


def _truth(law, f=F):
    _, sup = law_setup(law, 7.0, 45.0, BEAM, X_TRUE)
    sysm = BeamSystem(BEAM, sup, theory=timoshenko())
    with single_blas_thread():
        return np.asarray(fe_frf_array(sysm, f, [0.0], list(X_RESP), n_elements=48, kind="accelerance"))


def _frf(law, seed, rel=0.004):
    h = _truth(law)
    rng = np.random.default_rng(seed)
    g2 = 1.0 / (1.0 + 2 * (N_AVG - 2) * rel**2)
    d = h + rel * np.abs(h) * (rng.standard_normal(h.shape) + 1j * rng.standard_normal(h.shape))
    nodes = {1: [0.0, 0, 0], 3: [X_RESP[0], 0, 0], 6: [X_RESP[1], 0, 0]}
    return FRF(F, d, ["3Z+", "6Z+"], ["1Z+"], kind="accelerance", coherence=np.full(h.shape, g2),
               metadata={"averages": N_AVG, "nodes": nodes})


@pytest.fixture(scope="module")
def maxwell_data():
    return _frf(TRUE_LAW, 5)


def test_bands_recovers_a_maxwell_mount_from_fe_data_within_its_intervals(maxwell_data):
    res = identify_supports(maxwell_data, support_law="bands", x_supports=X_DECL, n_starts=4)
    assert res.support_law == "bands"
    assert res.law.name == "bands"
    # fits to the noise floor: adequate, chi2/dof about 1 (the hysteretic start is far off: > 10)
    scores = {s["law"]: s for s in res.law_scores}
    assert scores["hysteretic"]["chi2_reduced"] > 10.0
    assert scores["bands"]["chi2_reduced"] < 1.5
    assert res.adequate is True, res.adequacy["reasons"]
    # the effective number of parameters is the hat matrix's trace: at most the raw count, above the
    # unpenalised null space (2 lines + R + x1 + x2)
    assert 6.0 < scores["bands"]["n_params"] <= scores["bands"]["n_params_raw"] + 1e-9
    # the curve within its stated 95 % band along the knot range (one draw: |z| < 3 simultaneously) and close
    curve = res.support_curve
    f_c = np.asarray(curve["f_hz"])
    inside = (f_c >= F[0]) & (f_c <= F[-1])
    kk = TRUE_LAW.k(2 * np.pi * f_c[inside])
    for key, true in (("kbar", kk.real / S), ("eta", kk.imag / kk.real)):
        v = np.asarray(curve[key])[inside]
        lo, hi = np.asarray(curve[f"{key}_ci95"])[inside].T
        z = (v - true) / ((hi - lo) / (2 * 1.959964))
        assert np.max(np.abs(z)) < 3.0, (key, np.max(np.abs(z)))
    kb = np.asarray(curve["kbar"])[inside]
    assert np.max(np.abs(kb / (kk.real / S) - 1)) < 0.01
    assert abs(res.params["R"]["value"] - 7.0) < 3 * res.params["R"]["stderr"] + 0.02
    assert abs(res.x_supports_m[0] - X_TRUE[0]) < 0.5e-3


def test_auto_keeps_the_parametric_law_on_its_own_family_even_when_bands_is_fitted():
    data = _frf(HystereticLaw(45.0 * S, 0.12), 7)
    res = identify_supports(data, support_law="auto", candidates=("hysteretic",), bands="always",
                            x_supports=X_DECL, n_starts=4)
    scores = {s["law"]: s for s in res.law_scores}
    assert set(scores) == {"hysteretic", "bands"}
    # bands fits as well but pays for its effective parameters: the BIC keeps the hysteretic law
    assert scores["bands"]["chi2"] <= scores["hysteretic"]["chi2"] + 1.0
    assert scores["bands"]["bic"] > scores["hysteretic"]["bic"]
    assert res.support_law == "hysteretic" and scores["hysteretic"]["chosen"]


def _builder(fk):
    return IsolatorBuilder(x_force=[0.0], x_response=list(X_RESP), x_supports=X_DECL, law="bands", f_knots=fk)


def test_penalty_rows_are_curvature_priors_and_the_effective_dof_is_the_hat_trace():
    fk = bands_knots(30.0, 3000.0, 3.0)  # 7 knots, log-even
    b = _builder(fk)
    kb, eb = b.bands_names
    n = len(fk)
    assert n == 7
    x = np.log10(fk)
    # a power law (ln kbar linear in log f) and a log-linear loss factor cost nothing
    vals = {k: math.log(45.0) + 0.08 * math.log(10) * (xi - 2) for k, xi in zip(kb, x)}
    vals.update({e: 0.1 + 0.02 * (xi - 2) for e, xi in zip(eb, x)})
    assert np.allclose(b.penalty_residual(vals), 0.0, atol=1e-12)
    # a parabola in log f with second derivative 2c: each interior row is 2c / s (one unit at 2c = s)
    c = 0.5 * BANDS_CURVATURE_SD["kb"]
    vals.update({k: c * xi**2 for k, xi in zip(kb, x)})
    r = b.penalty_residual(vals)
    assert r.shape == (2 * (n - 2),)
    assert np.allclose(r[: n - 2], 1.0) and np.allclose(r[n - 2:], 0.0, atol=1e-12)
    # effective dof against the hat matrix built directly, on a random linear problem
    names = list(kb) + list(eb) + ["R"]
    P = b.penalty_matrix(names)
    rng = np.random.default_rng(0)
    J = rng.standard_normal((60, len(names))) * np.r_[np.full(2 * n, 0.3), 5.0]
    C = np.linalg.inv(J.T @ J + P.T @ P)
    hat = J @ C @ J.T
    assert effective_dof(C, P.T @ P) == pytest.approx(np.trace(hat), rel=1e-10)
    # limits: no penalty -> every parameter; a huge one -> the null space of D (2 per curve) + R
    assert effective_dof(np.linalg.inv(J.T @ J), 0 * P.T @ P) == pytest.approx(len(names))
    Pb = 1e4 * P
    Cb = np.linalg.inv(J.T @ J + Pb.T @ Pb)
    assert effective_dof(Cb, Pb.T @ Pb) == pytest.approx(5.0, abs=1e-3)
    # the rows are the library's second differences on log10 f
    D = second_difference_penalty(x)
    assert np.allclose(P[: n - 2, :n] * BANDS_CURVATURE_SD["kb"], D)


def test_law_and_exact_jacobian_of_the_log_knot_map():
    fk = bands_knots(30.0, 3000.0, 3.0)
    b = _builder(fk)
    kb, eb = b.bands_names
    rng = np.random.default_rng(1)
    vals = {k: math.log(40.0) + 0.1 * rng.standard_normal() for k in kb}
    vals.update({e: 0.1 + 0.02 * rng.standard_normal() for e in eb})
    law = b.law(vals)
    assert law.name == "bands" and np.allclose(law.f_knots, fk)
    assert np.allclose(np.asarray(law.k_knots) / S, [math.exp(vals[k]) for k in kb])
    names = list(kb) + list(eb) + ["R"]
    J, vec_names = b.law_jacobian(names, vals)
    assert vec_names == law.vector_names()
    v0 = law.to_vector()
    for j, nm in enumerate(names):
        h = 1e-6
        v = dict(vals)
        if nm in v:
            v[nm] += h
        fd = (b.law(v).to_vector() - v0) / h
        assert np.allclose(J[:, j], fd, rtol=1e-4, atol=1e-6 * np.max(np.abs(v0)))
    # start values: another law's curve sampled at the knots
    st = b.bands_start(HystereticLaw(45.0 * S, 0.12), {"R": 6.0, "x1": 0.05})
    assert np.allclose([st[k] for k in kb], math.log(45.0)) and np.allclose([st[e] for e in eb], 0.12)
    assert st["R"] == 6.0 and st["x1"] == 0.05
    p = b.default_params()
    assert set(kb) | set(eb) | {"R", "x1", "x2"} <= {n for n, q in p.items() if q.vary}


def test_bad_bands_input_is_an_update_error(maxwell_data):
    with pytest.raises(UpdateError, match="at least 3 knots"):
        _builder([100.0, 200.0])
    with pytest.raises(UpdateError, match="strictly increasing"):
        _builder([100.0, 300.0, 200.0])
    with pytest.raises(UpdateError, match="> 0 Hz"):
        _builder([0.0, 100.0, 200.0])
    with pytest.raises(UpdateError, match="needs its knots"):
        _ = IsolatorBuilder(x_force=[0.0], x_response=list(X_RESP), law="bands").law_param_names
    with pytest.raises(UpdateError, match="0 < f_lo < f_hi"):
        bands_knots(500.0, 100.0)
    with pytest.raises(UpdateError, match="outside the fitted lines"):
        identify_supports(maxwell_data, support_law="bands", x_supports=X_DECL, f_knots=[10.0, 100.0, 400.0])
    with pytest.raises(UpdateError, match="bands must be one of"):
        identify_supports(maxwell_data, bands="sometimes")
    with pytest.raises(UpdateError, match="support law must be one of"):
        IsolatorBuilder(x_force=[0.0], x_response=list(X_RESP), law="splines")


def test_default_knots_start_below_the_lowest_resonance_and_cover_the_band(maxwell_data):
    f = np.asarray(maxwell_data.f)
    fk = default_bands_knots(f, np.asarray(maxwell_data.data))
    assert fk.size >= 3 and fk[0] >= f[0] and fk[-1] == pytest.approx(f[-1])
    # 5 a decade above the lowest resonance / 1.5 (one wider first interval down to the lowest line)
    assert np.all(np.diff(np.log10(fk[1:])) <= 1.0 / 5.0 + 1e-9)
    from ematk.update.start import pick_peaks

    fp, eta = pick_peaks(f, np.asarray(maxwell_data.data), n_max=40)
    assert fk[1] <= fp[eta < 0.3].min()


def test_a_loss_factor_knot_at_zero_is_not_a_runaway():
    from ematk.update.adequacy import runaway

    b = _builder(bands_knots(30.0, 3000.0, 3.0))
    p = b.default_params()
    vals = {n: q.value for n, q in p.items()}
    vals["eb_0"] = 0.0  # a Maxwell arm's loss vanishes at low frequency: the physical value 0
    assert runaway(p, vals, None)["ok"]
    vals["kb_0"] = p["kb_0"].max  # the storage stiffness at the edge of its box is one
    assert runaway(p, vals, None)["at_bound"] == ["kb_0"]


def test_the_identification_bands_law_follows_an_analytic_mount_at_the_window_frequency():
    # the windowed data see k(omega - i/tau_w); a bands curve sampled from an analytic (Maxwell) mount,
    # continued to first order, matches it there to second order; the frozen continuation k(Re omega) misses
    # -(i/tau_w) dk/domega (about -(1/(omega tau_w)) d ln k'/d ln omega in the loss factor)
    from ematk.beam.laws import BandsLaw
    from ematk.beam.laws.library import ContinuedBandsLaw

    fk = np.geomspace(20.0, 5000.0, 60)
    frozen = BandsLaw.from_law(TRUE_LAW, fk)
    cont = ContinuedBandsLaw(frozen.f_knots, frozen.k_knots, frozen.eta_knots)
    f = np.geomspace(60.0, 2000.0, 50)
    w = 2 * np.pi * f - 1j / 0.2
    exact = TRUE_LAW.k(w)
    err_c = np.abs(cont.k(w) - exact) / np.abs(exact)
    err_f = np.abs(frozen.k(w) - exact) / np.abs(exact)
    assert err_f.max() > 3e-4
    assert err_c.max() < 0.1 * err_f.max()
    # on the real axis it is the bands law itself, and it serialises as one
    np.testing.assert_allclose(cont.k(2 * np.pi * f), frozen.k(2 * np.pi * f), rtol=1e-15)
    assert cont.to_dict()["law"] == "bands"
    b = _builder(bands_knots(30.0, 3000.0, 3.0))
    assert isinstance(b.law(b.bands_start(TRUE_LAW)), ContinuedBandsLaw)


def test_continuation_term_is_the_causal_minus_frozen_reading():
    # a storage power law k' ~ f^s with constant eta: delta eta = sigma s (1 + eta^2) / omega and
    # delta k' / k' = -sigma s eta / omega at each knot (first order in sigma / omega)
    from ematk.beam.laws.library import BandsLaw
    from ematk.update.identification import continuation_covariance

    s, eta0, sigma = 0.08, 0.12, 5.0
    fk = np.geomspace(20.0, 2000.0, 11)
    law = BandsLaw(tuple(fk), tuple(1e5 * (fk / 100.0) ** s), tuple(np.full(fk.size, eta0)))
    names = law.vector_names()
    M = continuation_covariance(law, names, sigma)
    d = np.sqrt(np.diag(M))
    w = 2 * np.pi * fk
    i_eta = [names.index(f"eta_knots[{i}]") for i in range(fk.size)]
    i_k = [names.index(f"k_knots[{i}]") for i in range(fk.size)]
    np.testing.assert_allclose(d[i_eta][1:-1], sigma * s * (1 + eta0**2) / w[1:-1], rtol=1e-3)
    np.testing.assert_allclose(d[i_k][1:-1] / np.asarray(law.k_knots)[1:-1], sigma * s * eta0 / w[1:-1], rtol=1e-3)
    # one fully correlated direction (the reading is one unknown, not one per knot)
    assert np.linalg.matrix_rank(M, tol=1e-12 * np.max(np.abs(M))) == 1
    assert np.all(continuation_covariance(law, names, 0.0) == 0.0)


def test_bands_is_not_chosen_when_it_does_not_reach_the_floor_either():
    # a 6 g sensor declared as 4 g: no mount curve explains that; the flexible curve must not absorb it
    from ematk.update import identify_supports
    from ematk.virtual_test import virtual_fig4_frf

    frf = virtual_fig4_frf(theory="timoshenko", sensor_mass_kg=0.006, declared_sensor_mass_kg=0.004, seed=261)
    r = identify_supports(frf, candidates=("hysteretic",), n_fit_lines=400)
    sb = [s for s in r.law_scores if s["law"] == "bands"]
    assert sb and sb[0]["dropped"] and "not adequate" in sb[0]["dropped"]
    assert r.support_law == "hysteretic" and r.adequate is False
    kb = r.params["kbar"]
    assert abs(kb["value"] - 45.0) < 1.96 * kb["stderr"]  # virtual_fig4_frf's default mounts: kbar 45
